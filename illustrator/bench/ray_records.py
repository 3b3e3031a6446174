"""The records of `illustrate bench rays`: one per input and method, all with the same
extra columns."""

from __future__ import annotations

from dataclasses import replace

from .ray_compare import Score
from .records import Record

SUITE = "rays"


def ray_record(case: str, method: str, n: int, median_us: float | None,
               max_error: float | None = None, iterations: float | None = None,
               mismatches: int = 0, *, rate: float | None = None,
               normal_error: float | None = None, triangles: int | None = None,
               note: str | None = None) -> Record:
    """A record of this suite: every row has the same extra columns (None where it has
    no value): `rate` (rays per second), `vs_occ` (the rate over OCC's intersector's on
    the same input: with_speedup), `normal_error` (degrees), `triangles` (of the mesh a
    method casts at), `note` (threads, samples, what could not run)."""
    return Record(SUITE, case, method, n, median_us, max_error, iterations, mismatches,
                  extra={"rate": rate, "vs_occ": None, "normal_error": normal_error,
                         "triangles": triangles, "note": note})


def with_speedup(record: Record, occ_rate: float) -> Record:
    """The record with its rate over OCC's intersector's (`vs_occ`), if it has a rate."""
    rate = record.extra["rate"]
    return replace(record, extra={**record.extra, "vs_occ": rate / occ_rate if rate else None})


def with_scores(record: Record, s: Score, note: str) -> Record:
    """The record with the errors and mismatches of another scoring, and a note."""
    extra = {**record.extra, "normal_error": s.normal_error, "note": note}
    return replace(record, max_error=s.depth_error, mismatches=s.mismatches, extra=extra)


def timed_record(case: str, method: str, n: int, seconds: float, s: Score | None = None,
                 iterations: float | None = None, **extra) -> Record:
    """A record of n rays cast in `seconds`, scored by s (None: the reference itself)."""
    us = seconds / n * 1e6
    return ray_record(case, method, n, us, s.depth_error if s else None, iterations,
                      s.mismatches if s else 0, rate=1e6 / us,
                      normal_error=s.normal_error if s else None, **extra)


def missing_record(case: str, method: str, why: str) -> Record:
    """A method that cannot run here: no time (None), and why."""
    return ray_record(case, method, 0, None, note=why)
