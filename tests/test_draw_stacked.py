"""Stacked lines (illustrator/stacked_lines.py): candidates that are one curve in the
drawing are intersected once, through a representative, and must draw as they did when
each was intersected on its own.

Known answers on small nets, and drawings of stacked geometry (plates with holes seen
from above, a bracket seen from the front) compared with the same drawings made with
grouping off: visible and hidden lines within the drawing tolerance of each other."""

from __future__ import annotations

from math import comb
from pathlib import Path

import cadquery as cq
import numpy as np
import pytest

import importers
from illustrator import hlr, stacked_lines
from illustrator.lines import EDGE, SILHOUETTE, Candidates
from illustrator.view import View
from scipy.spatial import cKDTree

SAMPLES = Path(__file__).resolve().parents[1] / "samples"


def candidates(nets: list[np.ndarray], kinds: list[int] | None = None) -> Candidates:
    """Candidates of the given 2D homogeneous nets (w x, w y, w); 3D rows unused."""
    sizes = np.array([len(n) for n in nets])
    first = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    points2 = np.concatenate(nets).astype(np.float64)
    n = len(nets)
    kinds = np.array(kinds if kinds is not None else [EDGE] * n)
    return Candidates(np.zeros((len(points2), 4)), first, sizes, kinds, np.zeros(n, dtype=np.int64),
                      np.full(n, -1), np.full((n, 2), -1), points2)


ARC = np.array([[1.0, 0.0, 1.0], [1.0, 1.0, 1.0], [0.0, 1.0, 1.0]]) * np.array([[1.0], [0.5 ** 0.5], [1.0]])


def test_copies_of_a_curve_group_either_way_round_and_others_stay_apart():
    shifted = ARC + np.array([1e-3, 0.0, 0.0]) * ARC[:, 2:]
    c = candidates([ARC, ARC[::-1], shifted, ARC.copy()])
    g = stacked_lines.stacked_groups(c, tolerance=1e-5)
    assert g.reps.tolist() == [0, 2]
    assert g.group.tolist() == [0, 0, 1, 0]
    assert g.flipped[1] != g.flipped[0] and g.flipped[3] == g.flipped[0]


def test_silhouettes_are_not_grouped():
    c = candidates([ARC, ARC.copy()], [SILHOUETTE, SILHOUETTE])
    assert stacked_lines.stacked_groups(c, tolerance=1e-5).trivial


def test_members_take_their_representatives_splits_reversed_where_they_run_back():
    c = candidates([ARC, ARC[::-1]])
    g = stacked_lines.stacked_groups(c, tolerance=1e-5)
    owners, values = g.splits(np.array([0, 0, 0]), np.array([0.0, 0.25, 1.0]))
    assert owners.tolist() == [0, 0, 0, 1, 1, 1]
    assert values.tolist() == [0.0, 0.25, 1.0, 1.0, 0.75, 0.0]


def test_members_overlap_end_to_end_and_inherit_their_representatives_overlaps():
    line = np.array([[0.0, 2.0, 1.0], [1.0, 2.0, 1.0]])
    c = candidates([ARC, ARC[::-1], line, line.copy()])
    g = stacked_lines.stacked_groups(c, tolerance=1e-5)
    rows = g.overlaps(np.array([[0.0, 0.1, 0.2, 1.0, 0.3, 0.4]]))  # rep 0 on rep 1
    # A row maps a0 -> b0 and a1 -> b1: written with a0 <= a1, each map is one tuple.
    got = {tuple(r) if r[1] <= r[2] else (r[0], r[2], r[1], r[3], r[5], r[4]) for r in rows.tolist()}
    assert (0.0, 0.1, 0.2, 2.0, 0.3, 0.4) in got and (0.0, 0.1, 0.2, 3.0, 0.3, 0.4) in got
    assert (1.0, 0.8, 0.9, 2.0, 0.4, 0.3) in got and (1.0, 0.8, 0.9, 3.0, 0.4, 0.3) in got
    assert (0.0, 0.0, 1.0, 1.0, 1.0, 0.0) in got  # the arc and its reversed copy
    assert (2.0, 0.0, 1.0, 3.0, 0.0, 1.0) in got  # the two lines
    assert len(rows) == 6


def _lines(scene, view: View, grouped: bool, monkeypatch) -> dict:
    """Dense samples of the drawing's visible and hidden lines, with stacked lines
    grouped however few pairs the view has, or not at all."""
    if grouped:
        monkeypatch.setattr(hlr, "STACK_MIN_PAIRS", 0)
    else:
        monkeypatch.setattr(hlr, "stacked_groups",
                            lambda c, tol, boxes=None: stacked_lines.StackedGroups(np.arange(len(c)), np.arange(len(c)),
                                                                        np.zeros(len(c), dtype=bool)))
    drawn = hlr.hidden_lines(scene, view, hlr.DrawOptions(hidden=True))
    monkeypatch.undo()
    out = {True: [], False: []}
    t = np.linspace(0.0, 1.0, 33)
    for chain in drawn.chains:
        for seg in chain.segments:
            n = len(seg) - 1
            basis = np.array([[comb(n, i) * s ** i * (1 - s) ** (n - i) for i in range(n + 1)] for s in t])
            h = basis @ seg
            out[chain.visible].append(h[:, :2] / h[:, 2:])
    return {k: np.concatenate(v) if v else np.zeros((0, 2)) for k, v in out.items()}, drawn.tolerance


def _plates():
    plate = cq.Workplane("XY").box(40, 30, 4).faces(">Z").workplane().rarray(12, 10, 3, 2).hole(4)
    return plate.union(plate.translate((0, 0, 10))).union(plate.translate((0, 0, -10)))


@pytest.mark.parametrize("case, view", [("plates", "top"), ("plates", "front"), ("bracket", "front"),
                                        ("bracket", "top"), ("bracket", "iso")])
def test_grouped_drawings_match_drawings_made_line_by_line(case, view, monkeypatch):
    scene = importers.load(_plates().val() if case == "plates" else SAMPLES / "bracket.step", intersections=True)
    grouped, tol = _lines(scene, View.named(view), True, monkeypatch)
    alone, _ = _lines(scene, View.named(view), False, monkeypatch)
    for visible in (True, False):
        a, b = grouped[visible], alone[visible]
        assert len(a) and len(b) or not (len(a) or len(b)), f"{case} {view}: one drawing has no lines"
        if len(a):
            far = max(cKDTree(b).query(a[::8])[0].max(), cKDTree(a).query(b[::8])[0].max())
            assert far <= tol, f"{case} {view} {'visible' if visible else 'hidden'}: {far / tol:.1f} tolerances apart"
