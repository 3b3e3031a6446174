"""The curves suite of ``illustrate bench kernel``: curve/curve intersection, time per pair
next to the error reached, for our kernel (batched and one call per pair) and OCC.

Error (``max_error``): the largest, over the pairs, Hausdorff distance in parameter space
(max of |s - s*|, |t - t*|) between a method's points and the reference points (s*, t*);
a missed or a spurious point makes it large, infinite if one side has no point at all.
No family has overlapping curves, so a pair with an overlap reported counts as infinite.
The reference: for random families, every point either method reports, polished by
mpmath at 50 digits and kept if it is an intersection (``curve_truth``); for the touch
family, the exactly known touch; for near-parallel curves, no point at all; for the
small-angle crossings, the one crossing, polished by mpmath.

Time (``median_us``, per pair): for one call per pair, and for OCC, the median over the
pairs; for the batch, the median over repeats of the batch's time divided by its pairs.
"""

from __future__ import annotations

import math
import time

import numpy as np

from .. import _kernel
from ..curves import DEFAULT_TOLERANCE, intersect_curves
from .curve_cases import near_parallel_pairs, random_pairs, small_angle_pairs, tangent_pairs
from .curve_reference import MpCurve, polish
from .curve_truth import parameter_distance, true_intersections
from .occ_oracle import occ_bezier, occ_intersect_bezier
from .records import Record

BATCH_REPEATS = 5


def _families(quick: bool):
    """(case, P, Q, reference or None to compute it from the methods' points)."""
    def size(full, fast):
        return fast if quick else full

    yield ("random cubic pairs", *random_pairs(size(1000, 60), 3, 3, False, seed=301), None)
    yield ("rational quadratic pairs", *random_pairs(size(500, 30), 2, 2, True, seed=302), None)
    yield ("degree 18 vs cubic", *random_pairs(size(100, 6), 18, 3, True, seed=303), None)
    P, Q, touch = tangent_pairs(size(300, 20), seed=304)
    yield ("tangent", P, Q, [touch[k:k + 1] for k in range(len(P))])
    # About 40 ms a pair for us: clipping needs O(1/sqrt(gap)) steps (see the kernel).
    P, Q = near_parallel_pairs(size(10, 2), gap=1e-9, seed=305)
    yield ("near parallel (offset 1e-9)", P, Q, [np.zeros((0, 2))] * len(P))
    P, Q = small_angle_pairs(size(50, 5), slope=1e-6, seed=306)
    crossings = []
    for p, q in zip(P, Q):
        c = polish(MpCurve(p), MpCurve(q), 0.5, 0.5)
        crossings.append(np.array([[c.s, c.t]]))
    yield ("small angle crossing (slope 1e-6)", P, Q, crossings)


def _batched(P, Q):
    tol = np.full(len(P), DEFAULT_TOLERANCE)
    times, out = [], None
    for _ in range(BATCH_REPEATS):
        start = time.perf_counter()
        out = _kernel.intersect_curves_batch(P, Q, tol)
        times.append(time.perf_counter() - start)
    s, t, _, offsets, _, overlap_offsets, iterations = out
    points = [np.stack([s[a:b], t[a:b]], axis=1) for a, b in zip(offsets[:-1], offsets[1:])]
    overlapping = np.diff(overlap_offsets) > 0
    return points, overlapping, float(np.median(times)) / len(P), float(np.mean(iterations))


def _single_calls(P, Q):
    points, overlapping, times, iterations = [], [], [], []
    for p, q in zip(P, Q):
        start = time.perf_counter()
        r = intersect_curves(p, q)
        times.append(time.perf_counter() - start)
        points.append(np.stack([r.s, r.t], axis=1))
        overlapping.append(len(r.overlaps) > 0)
        iterations.append(r.iterations)
    return points, overlapping, float(np.median(times)), float(np.mean(iterations))


def _occ(P, Q):
    points, overlapping, times = [], [], []
    for p, q in zip(P, Q):
        r = occ_intersect_bezier(occ_bezier(p), occ_bezier(q))
        times.append(r.seconds)
        points.append(np.stack([r.s, r.t], axis=1))
        overlapping.append(len(r.overlaps) > 0)
    return points, overlapping, float(np.median(times)), None


def curves_suite(quick: bool) -> list[Record]:
    """Benchmark records, one per family and method (see the module docstring)."""
    records = []
    for case, P, Q, reference in _families(quick):
        runs = {"illustrator batched": _batched(P, Q),
                "illustrator single call": _single_calls(P, Q),
                "OCC Geom2dAPI_InterCurveCurve": _occ(P, Q)}
        if reference is None:
            reference = [true_intersections(P[k], Q[k], np.concatenate(
                [runs["illustrator single call"][0][k], runs["OCC Geom2dAPI_InterCurveCurve"][0][k]]),
                polyline=False) for k in range(len(P))]
        for method, (points, overlapping, seconds, iterations) in runs.items():
            error = max(math.inf if o else parameter_distance(p, r)
                        for p, o, r in zip(points, overlapping, reference))
            records.append(Record(suite="curves", case=case, method=method, n=len(P),
                                  median_us=seconds * 1e6, max_error=error, iterations=iterations))
    return records
