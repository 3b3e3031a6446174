"""Median wall time of a call: in microseconds per item, or in seconds with the result;
and a way to hold a multi-threaded call to one core."""

from __future__ import annotations

import contextlib
import os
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


def timed(call: Callable[[], object], repeats: int) -> tuple[object, float]:
    """(the last call's result, median wall seconds of the calls) over `repeats` calls."""
    times, result = [], None
    for _ in range(max(1, repeats)):
        start = time.perf_counter()
        result = call()
        times.append(time.perf_counter() - start)
    return result, statistics.median(times)


@contextlib.contextmanager
def one_core():
    """Run the block with this thread, and the threads it starts, on one CPU (Linux):
    a batch that spreads over all cores then shares one. Does nothing elsewhere."""
    if not hasattr(os, "sched_setaffinity"):
        yield False
        return
    saved = os.sched_getaffinity(0)
    os.sched_setaffinity(0, {min(saved)})
    try:
        yield True
    finally:
        os.sched_setaffinity(0, saved)
