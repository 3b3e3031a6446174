"""`illustrate bench kernel`: the kernel's suites, each timed against an oracle."""

from __future__ import annotations

from collections.abc import Callable

from illustrator.bench.curves import curves_suite
from illustrator.bench.records import Record
from illustrator.bench.roots import FULL, QUICK, roots_suite, sweep_suite


def _sized(suite: Callable) -> Callable[[bool], list[Record]]:
    return lambda quick: suite(QUICK if quick else FULL)


# name -> suite(quick) -> records.
SUITES: dict[str, Callable[[bool], list[Record]]] = {
    "roots": _sized(roots_suite),
    "curves": curves_suite,
    "sweep": _sized(sweep_suite),
}


def run(names: list[str], quick: bool) -> list[Record]:
    records = []
    for name in names:
        records.extend(SUITES[name](quick))
    return records
