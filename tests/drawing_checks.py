"""Geometry checks of drawings against oracles, shared by the drawing tests.

`compare_with_oracle` takes a drawing (parsed SVG), the 3D lines that should be drawn
(dense samples: model edges, section curves, analytic silhouettes) and a per-point
visibility oracle, and counts, in the drawing plane:

- missing visible: oracle-visible points (away from visibility changes) that no
  visible path passes within `tol` of;
- false visible: dense samples of visible paths farther than `tol` from every
  oracle-visible point;
- missing hidden (with hidden lines drawn): oracle-hidden points (away from changes,
  and not under an oracle-visible point) that no hidden path passes near.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from svg_reading import SvgDrawing, point_set_distance

# Neighbours on each side of a point that must share its oracle state for the point to
# count (points next to a visibility change are left to the tolerance).
ROBUST_NEIGHBOURS = 2


def dense_samples(svg: SvgDrawing, classes: tuple[str, ...], spacing: float) -> np.ndarray:
    pts = []
    for path in svg.select(*classes):
        for seg in path.segments:
            n = max(5, int(np.ceil(seg.length_estimate() / spacing)) + 1)
            pts.append(seg.sample(n))
    return np.concatenate(pts) if pts else np.zeros((0, 2))


def robust_mask(states: np.ndarray, k: int = ROBUST_NEIGHBOURS) -> np.ndarray:
    n = len(states)
    ok = np.ones(n, dtype=bool)
    for shift in range(1, k + 1):
        ok[shift:] &= states[shift:] == states[:-shift]
        ok[:-shift] &= states[:-shift] == states[shift:]
    return ok


@dataclass
class OracleComparison:
    tol: float
    visible_points: int = 0
    hidden_points: int = 0
    missing_visible: list = field(default_factory=list)  # 2D points
    false_visible: list = field(default_factory=list)
    missing_hidden: list = field(default_factory=list)

    def summary(self) -> str:
        def few(points):
            return [np.round(p, 3).tolist() for p in points[:4]]
        return (f"tol {self.tol:.3g}: {len(self.missing_visible)} of {self.visible_points} "
                f"visible points not drawn {few(self.missing_visible)}; "
                f"{len(self.false_visible)} drawn visible samples not visible "
                f"{few(self.false_visible)}; {len(self.missing_hidden)} of {self.hidden_points} "
                f"hidden points not drawn hidden {few(self.missing_hidden)}")


def compare_with_oracle(svg: SvgDrawing, lines3d: list[np.ndarray], hidden_of, tol: float,
                        check_hidden: bool) -> OracleComparison:
    """hidden_of(points (n, 3)) -> bool (n,): the oracle."""
    spacing = tol / 2
    result = OracleComparison(tol)
    vis2, hid2 = [], []
    for pts in lines3d:
        h = np.asarray(hidden_of(pts), dtype=bool)
        p2 = svg.project(pts)
        robust = robust_mask(h)
        vis2.append((p2[~h], p2[~h & robust]))
        hid2.append(p2[h & robust])
    all_visible = np.concatenate([a for a, _ in vis2]) if vis2 else np.zeros((0, 2))
    robust_visible = np.concatenate([b for _, b in vis2]) if vis2 else np.zeros((0, 2))
    robust_hidden = np.concatenate(hid2) if hid2 else np.zeros((0, 2))
    drawn_visible = dense_samples(svg, ("visible",), spacing)
    result.visible_points = len(robust_visible)
    result.hidden_points = len(robust_hidden)
    if len(robust_visible):
        far = (point_set_distance(robust_visible, drawn_visible) > tol) if len(drawn_visible) \
            else np.ones(len(robust_visible), dtype=bool)
        result.missing_visible = list(robust_visible[far])
    if len(drawn_visible):
        far = (point_set_distance(drawn_visible, all_visible) > tol) if len(all_visible) \
            else np.ones(len(drawn_visible), dtype=bool)
        result.false_visible = list(drawn_visible[far])
    if check_hidden and len(robust_hidden):
        # Hidden points under a visible line are drawn once, as visible.
        under = point_set_distance(robust_hidden, all_visible) <= tol if len(all_visible) \
            else np.zeros(len(robust_hidden), dtype=bool)
        candidates = robust_hidden[~under]
        drawn_hidden = dense_samples(svg, ("hidden",), spacing)
        if len(candidates):
            far = point_set_distance(candidates, drawn_hidden) > tol if len(drawn_hidden) \
                else np.ones(len(candidates), dtype=bool)
            result.missing_hidden = list(candidates[far])
    return result
