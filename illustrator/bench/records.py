"""One bench measurement, and the two ways `illustrate bench` prints them."""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from typing import TextIO


@dataclass(frozen=True)
class Record:
    """Time next to the error reached: median microseconds per item over repeats, the
    largest error against the oracle (None for the oracle itself), mean iterations per
    item (None where a method has none), and items with a wrong number of roots."""

    suite: str
    case: str
    method: str
    n: int
    median_us: float
    max_error: float | None
    iterations: float | None
    mismatches: int = 0
    # Suite-specific measurements (e.g. trim deviation of an import), printed as extra
    # columns and JSON keys.
    extra: dict = field(default_factory=dict)


def as_flat_dict(r: Record) -> dict:
    d = asdict(r)
    d.update(d.pop("extra"))
    return d


def write_json_lines(records: list[Record], out: TextIO) -> None:
    for r in records:
        out.write(json.dumps(as_flat_dict(r)) + "\n")


def _cell(value) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return "inf" if math.isinf(value) else f"{value:.3g}"
    return str(value)


def write_table(records: list[Record], out: TextIO) -> None:
    header = ["suite", "case", "method", "n", "median_us", "max_error", "iterations", "mismatches"]
    for r in records:
        header += [k for k in r.extra if k not in header]
    flat = [as_flat_dict(r) for r in records]
    rows = [[_cell(d.get(h)) for h in header] for d in flat]
    widths = [max(len(h), *(len(row[i]) for row in rows)) for i, h in enumerate(header)]
    for line in [header, *rows]:
        out.write("  ".join(cell.ljust(w) for cell, w in zip(line, widths)).rstrip() + "\n")
