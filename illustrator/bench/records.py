"""One bench measurement, and the two ways `illustrate bench` prints them."""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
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


def write_json_lines(records: list[Record], out: TextIO) -> None:
    for r in records:
        out.write(json.dumps(asdict(r)) + "\n")


def _cell(value) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return "inf" if math.isinf(value) else f"{value:.3g}"
    return str(value)


def write_table(records: list[Record], out: TextIO) -> None:
    header = ["suite", "case", "method", "n", "median_us", "max_error", "iterations", "mismatches"]
    rows = [[_cell(getattr(r, h)) for h in header] for r in records]
    widths = [max(len(h), *(len(row[i]) for row in rows)) for i, h in enumerate(header)]
    for line in [header, *rows]:
        out.write("  ".join(cell.ljust(w) for cell, w in zip(line, widths)).rstrip() + "\n")
