"""The benchmarks' one timing rule: the median wall time of repeated calls (after an optional
warm-up call for JIT compilation and caches)."""

from __future__ import annotations

import statistics
import time


def median_time(function, repeats: int = 9, warm_up: bool = False) -> float:
    """Median of ``repeats`` wall times [s] of ``function()``."""
    if warm_up:
        function()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return statistics.median(times)
