"""Median wall time of a call, in microseconds per item."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable


def median_us(call: Callable[[], object], items: int, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return statistics.median(times) / items * 1e6
