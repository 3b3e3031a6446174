"""One bench measurement, and the two ways `illustrate bench` prints them."""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, fields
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


@dataclass(frozen=True)
class RayRecord(Record):
    """A Record with what the rays bench adds (None where a row has none):
    `rate`, items per second (1e6 / median_us, or what an outside program reports);
    `normal_error`, the largest angle in degrees between a method's surface normals and
    the oracle's; `triangles`, the size of the triangulation a method works on; `note`,
    a short remark (threads, sample sizes, what could not run). The table shows these
    columns only when some row has them."""

    rate: float | None = None
    normal_error: float | None = None
    triangles: int | None = None
    note: str | None = None


# Columns every table shows; the optional ones follow when some record has a value.
TABLE_COLUMNS = ["suite", "case", "method", "n", "median_us", "max_error", "iterations",
                 "mismatches"]
OPTIONAL_COLUMNS = [f.name for f in fields(RayRecord) if f.name not in TABLE_COLUMNS]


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
    header = TABLE_COLUMNS + [c for c in OPTIONAL_COLUMNS
                              if any(getattr(r, c, None) is not None for r in records)]
    rows = [[_cell(getattr(r, h, None)) for h in header] for r in records]
    widths = [max(len(h), *(len(row[i]) for row in rows)) for i, h in enumerate(header)]
    for line in [header, *rows]:
        out.write("  ".join(cell.ljust(w) for cell, w in zip(line, widths)).rstrip() + "\n")
