"""The CSV plumbing of the path and pose files: their data rows read, and rows of floats written exactly."""

from __future__ import annotations

import csv
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path

import numpy as np

__all__ = ["is_number", "data_rows", "write_rows"]


def is_number(text: str) -> bool:
    """Whether a cell holds a number."""
    try:
        float(text)
    except ValueError:
        return False
    return True


def data_rows(
    path: Path,
    kind: str,
    fail: Callable[[str], Exception],
    invalid: Callable[[int, str], Exception | None],
) -> Iterator[tuple[int, list[str]]]:
    """Yield ``(line, cells)`` of each row of a CSV file, its cells stripped; blank and ``#`` lines skipped.

    Args:
        path: the file.
        kind: what the file holds, for the messages (``"path"``: "path file not found").
        fail: the exception to raise for a message about the whole file (missing, unreadable,
            not UTF-8).
        invalid: called with the line and the message where the file stops being valid CSV;
            the exception it returns is raised, and with None the rows simply end there.

    Raises:
        Exception: what ``fail`` or ``invalid`` return.
    """
    if not path.is_file():
        raise fail(f"{kind} file not found" + (" (it is a folder)" if path.is_dir() else ""))
    try:
        handle = path.open(newline="", encoding="utf-8-sig")  # utf-8-sig drops a spreadsheet's BOM
    except OSError as err:
        raise fail(f"cannot read the {kind} file: {err}") from None
    with handle:
        reader = csv.reader(handle)
        try:
            for cells in reader:
                cells = [c.strip() for c in cells]
                if any(cells) and not cells[0].startswith("#"):
                    yield reader.line_num, cells
        except csv.Error as err:
            error = invalid(reader.line_num, f"not valid CSV: {err}")
            if error is not None:
                raise error from None
        except UnicodeDecodeError as err:
            raise fail(f"not a UTF-8 text file: {err}") from None


def write_rows(path: Path, header: Sequence[str] | None, table: np.ndarray) -> Path:
    """Write ``table``'s rows as CSV under ``header`` (None: no header row); returns ``path``."""
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        if header is not None:
            writer.writerow(header)
        # repr() of a float round-trips exactly, so what is saved reloads bit for bit.
        writer.writerows([[repr(float(v)) for v in row] for row in table])
    return path
