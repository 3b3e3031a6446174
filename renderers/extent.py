"""Where the model really is. The control points bound patches closely, but a metaball's
box (centre +- radius) can be far larger than its surface: a broad weak ball's surface
lies well inside its radius. Framing the view and laying the ground on such a box would
leave the model small and floating. So where there are metaballs the box is measured on
the surface itself, by grids of rays cast at it from its six sides; the ground then lies
under the lowest point the rays from below meet.
"""

from __future__ import annotations

import numpy as np

from illustrator.scene import Scene

# Rays per side of each probing grid: the box found is short of the true one by at most
# about the surface's sag over 1/PROBE_GRID of the box, which the view's margin covers.
PROBE_GRID = 64


def _grid(box: np.ndarray, axis: int, from_above: bool) -> tuple[np.ndarray, np.ndarray]:
    """Rays along `axis` over the box's face, from its low (or high) side inward."""
    lo, hi = box
    a, b = [k for k in range(3) if k != axis]
    s = (np.arange(PROBE_GRID) + 0.5) / PROBE_GRID
    u, v = np.meshgrid(lo[a] + s * (hi[a] - lo[a]), lo[b] + s * (hi[b] - lo[b]))
    origins = np.zeros((u.size, 3))
    origins[:, a], origins[:, b] = u.ravel(), v.ravel()
    span = hi[axis] - lo[axis]
    origins[:, axis] = hi[axis] + span if from_above else lo[axis] - span
    directions = np.zeros_like(origins)
    directions[:, axis] = -1.0 if from_above else 1.0
    return origins, directions


def _hit_points(scene: Scene, box: np.ndarray, axis: int, from_above: bool) -> np.ndarray:
    origins, directions = _grid(box, axis, from_above)
    hits = scene.intersect(origins, directions)
    met = np.isfinite(hits.t)
    return origins[met] + hits.t[met, None] * directions[met]


def model_box(scene: Scene) -> np.ndarray:
    """(2, 3) box of the model's surface: the control-point box of a scene of patches,
    the surface measured by rays where metaballs are in it."""
    box = scene.bounding_box()
    if scene.metaballs is None or not len(scene.metaballs.radii):
        return box
    points = [_hit_points(scene, box, axis, above) for axis in range(3) for above in (False, True)]
    points = np.concatenate(points)
    if scene.faces:
        points = np.concatenate([points, Scene(faces=scene.faces).bounding_box()])
    if not len(points):
        return box
    return np.stack([points.min(axis=0), points.max(axis=0)])

