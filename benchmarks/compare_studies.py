"""Whether two ``coopik study`` folders hold the same numbers: the check behind "sde is unchanged".

For every job folder of the first study (a folder with a ``trajectory.csv``), the second must
hold the same job with a ``trajectory.csv`` equal line by line (the same text of every number;
coopik 0.1 ended lines with CRLF, later versions with LF, which is counted apart) and a ``metrics.csv`` equal in every
column both files have except the wall times and the row checksums (``time``, ``crc32``,
``trajectory_crc32``). Jobs only the second study has (e.g. a newer algorithm's column) are
ignored. It prints the counts and the first differences; it asserts nothing.

Run:  python benchmarks/compare_studies.py OLD_STUDY_DIR NEW_STUDY_DIR
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

IGNORED = ("time", "crc32", "trajectory_crc32")  # differ from run to run by nature


def _metrics_equal(a: Path, b: Path) -> bool:
    with open(a, newline="") as fa, open(b, newline="") as fb:
        rows_a, rows_b = list(csv.DictReader(fa)), list(csv.DictReader(fb))
    if len(rows_a) != len(rows_b):
        return False
    if not rows_a:
        return True
    columns = [c for c in rows_a[0] if c in rows_b[0] and c not in IGNORED]
    return all(x[c] == y[c] for x, y in zip(rows_a, rows_b) for c in columns)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old", type=Path)
    parser.add_argument("new", type=Path)
    args = parser.parse_args()
    jobs = sorted(p.parent.relative_to(args.old) for p in args.old.rglob("trajectory.csv"))
    same_trajectory = same_metrics = same_bytes = 0
    differences = []
    for job in jobs:
        old, new = args.old / job, args.new / job
        if not (new / "trajectory.csv").exists():
            differences.append(f"{job}: missing in {args.new}")
            continue
        old_bytes, new_bytes = (old / "trajectory.csv").read_bytes(), (new / "trajectory.csv").read_bytes()
        same_bytes += old_bytes == new_bytes
        if old_bytes.splitlines() == new_bytes.splitlines():
            same_trajectory += 1
        else:
            differences.append(f"{job}: trajectory.csv differs")
        if _metrics_equal(old / "metrics.csv", new / "metrics.csv"):
            same_metrics += 1
        else:
            differences.append(f"{job}: metrics.csv differs")
    print(f"{len(jobs)} jobs in {args.old}")
    print(f"trajectory.csv identical line by line: {same_trajectory}/{len(jobs)} (byte for byte: {same_bytes})")
    print(f"metrics.csv identical but {', '.join(IGNORED)}: {same_metrics}/{len(jobs)}")
    for line in differences[:20]:
        print("  " + line)
    print("SAME" if not differences else f"DIFFERENT ({len(differences)} differences)")


if __name__ == "__main__":
    main()
