"""The curves bench suite: the records ``illustrate bench kernel`` prints, in quick mode."""

from __future__ import annotations

import math

from illustrator.bench.curves import curves_suite
from illustrator.bench.records import as_flat_dict

KEYS = {"suite", "case", "method", "n", "median_us", "max_error", "iterations", "mismatches"}
METHODS = {"illustrator batched", "illustrator single call", "OCC Geom2dAPI_InterCurveCurve"}


def test_quick_curves_suite_records():
    records = [as_flat_dict(r) for r in curves_suite(quick=True)]
    cases = {r["case"] for r in records}
    assert len(records) == len(cases) * len(METHODS)
    for r in records:
        assert set(r) == KEYS and r["suite"] == "curves" and r["method"] in METHODS
        assert r["n"] > 0 and r["median_us"] > 0
        assert (r["iterations"] is None) == r["method"].startswith("OCC")
    ours = {(r["case"], r["method"]): r["max_error"] for r in records
            if r["method"].startswith("illustrator")}
    # Crossings of random pairs are found by us to nearly full precision.
    for case in ("random cubic pairs", "rational quadratic pairs", "degree 18 vs cubic"):
        for method in ("illustrator batched", "illustrator single call"):
            assert ours[case, method] <= 1e-12
    assert all(not math.isnan(e) for e in ours.values())
