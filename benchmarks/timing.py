"""Shared pieces of the micro-benchmarks: a calibrated median per call, and the machine header."""

from __future__ import annotations

import os
import platform
import sys
import time

import numpy as np


def calibrate(fn, seconds: float) -> int:
    """How many calls of ``fn`` take about ``seconds``."""
    n, elapsed = 1, 0.0
    while True:
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        elapsed = time.perf_counter() - t0
        if elapsed >= seconds / 4 or n >= 1 << 24:
            return max(1, int(n * seconds / max(elapsed, 1e-9)))
        n *= 4


def median_us(fn, per_call: int, repeats: int, seconds: float) -> tuple[float, float, float]:
    """(median, min, max) microseconds per item of ``fn``, which handles ``per_call`` items per call."""
    fn()  # warm-up: compilation or cache load
    calls = calibrate(fn, seconds)
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        samples.append((time.perf_counter() - t0) / (calls * per_call) * 1e6)
    s = np.array(samples)
    return float(np.median(s)), float(s.min()), float(s.max())


def machine_lines(versions: str) -> list[str]:
    """The header every benchmark prints: command, CPU, Python with ``versions``, load at start."""
    cpu = platform.processor() or "?"
    try:
        with open("/proc/cpuinfo") as f:
            names = [ln.split(":", 1)[1].strip() for ln in f if ln.startswith("model name")]
        if names:
            cpu = names[0]
    except OSError:
        pass
    load = ", ".join(f"{v:.2f}" for v in os.getloadavg())
    return [
        f"command    : {' '.join([os.path.basename(sys.executable)] + sys.argv)}",
        f"cpu        : {cpu} ({os.cpu_count()} logical cores, {len(os.sched_getaffinity(0))} usable)",
        f"python     : {platform.python_version()}   numpy {np.__version__}   {versions}",
        f"load avg   : {load} (1, 5, 15 min) at start",
    ]
