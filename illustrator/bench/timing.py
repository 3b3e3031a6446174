"""Median wall time of a call: in microseconds per item, or in seconds with the result
(of runs that time themselves too), alone or in turn with the calls it is compared
with; and a way to hold a multi-threaded call to one core."""

from __future__ import annotations

import contextlib
import os
import statistics
import time
from collections.abc import Callable, Sequence


def median_us(call: Callable[[], object], items: int, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return statistics.median(times) / items * 1e6


def median_run(run: Callable[[], tuple[object, float]], repeats: int,
               below: float = float("inf")) -> tuple[object, float]:
    """(the first run's result, the median of the runs' seconds): `run` returns (result,
    seconds) and is run `repeats` times, or once if that run took `below` seconds or
    more (a long one need not be repeated to be measured)."""
    return paired_medians([run], repeats, below)[0]


def paired_medians(runs: Sequence[Callable[[], tuple[object, float]]], rounds: int,
                   below: float = float("inf")) -> list[tuple[object, float]]:
    """(each run's first result, the median of its seconds), the runs taken in turn,
    `rounds` times: a method compared with another is timed in the same stretches of
    the machine's time as the other. These virtual machines change speed for seconds at
    a time (a sphere's rays took 93 ms or 125 ms a batch in streaks, in one process):
    two methods timed one after the other could each land in a different streak, and
    their ratio moved by a third. A run whose first pass took `below` seconds or more
    is not repeated (long enough to average the noise over)."""
    firsts = [run() for run in runs]
    seconds = [[first[1]] for first in firsts]
    for _ in range(max(1, rounds) - 1):
        for k, run in enumerate(runs):
            if firsts[k][1] < below:
                seconds[k].append(run()[1])
    return [(first[0], statistics.median(s)) for first, s in zip(firsts, seconds)]


def wall(call: Callable[[], object]) -> tuple[object, float]:
    """(the call's result, its wall seconds)."""
    start = time.perf_counter()
    result = call()
    return result, time.perf_counter() - start


def timed(call: Callable[[], object], repeats: int) -> tuple[object, float]:
    """(the first call's result, median wall seconds of the calls) over `repeats` calls."""
    return median_run(lambda: wall(call), repeats)


def _threads() -> list[int]:
    """The ids of this process's threads (Linux), the kernel's pool workers included."""
    try:
        return [int(tid) for tid in os.listdir("/proc/self/task")]
    except OSError:
        return [0]


def _pin(cpus) -> None:
    for tid in _threads():
        try:
            os.sched_setaffinity(tid, cpus)
        except OSError:  # a thread that ended meanwhile
            pass


@contextlib.contextmanager
def one_core():
    """Run the block with every thread of this process on one CPU (Linux): a batch that
    spreads over all cores then shares one. The kernel's worker threads outlive the
    calls that started them, so the calling thread alone is not enough: its workers
    would go on running on the other cores. Does nothing elsewhere."""
    if not hasattr(os, "sched_setaffinity"):
        yield False
        return
    saved = os.sched_getaffinity(0)
    _pin({min(saved)})
    try:
        yield True
    finally:
        _pin(saved)
