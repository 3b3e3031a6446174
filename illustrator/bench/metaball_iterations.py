"""Bezier clipping iterations per metaball hit (the seed reports about 2.0), of a plate's
primary rays cast at the scene's metaballs alone (the kernel's MetaballField, as
metaball_rays.py casts them for `bench rays`, so that patches' iterations do not count),
in two measures:

- `per_hit`: everything the kernel counts for a ray that hits (metaballs.hpp): the
  clipping steps and splits on every section the ray passes before the hit whose
  control polygon crosses the threshold, and on the section of the hit;
- `in_hit_section`: those of the section holding the hit alone, the root's own
  convergence: each hit ray cast again from the start of that section (the last chord
  end or chord middle before the hit, where the kernel cuts sections), so the walk
  begins there. Rays whose second hit differs from the first (a start that rounding
  moved across a section end) are left out and counted.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from illustrator.rays import build_metaball_field
from illustrator.scene import Metaballs, Scene

# A second cast agrees with the first if its hit lies this close, relative to the
# scene's diagonal: both polish the same root to rounding.
SAME_HIT = 1e-9


@dataclass(frozen=True)
class MetaballIterations:
    hits: int
    per_hit: float
    in_hit_section: float
    recast_differs: int  # hit rays left out of in_hit_section


def section_starts(balls: Metaballs, origins: np.ndarray, directions: np.ndarray,
                   t_hit: np.ndarray) -> np.ndarray:
    """The last section end (a chord's entry, middle or exit) before each ray's hit
    (unit directions: t is length along the ray)."""
    rel = balls.centers[None, :, :] - origins[:, None, :]
    middle = np.einsum("nkj,nj->nk", rel, directions)  # unit directions
    p2 = np.einsum("nkj,nkj->nk", rel, rel) - middle ** 2
    half = np.sqrt(np.maximum(balls.radii[None, :] ** 2 - p2, 0.0))
    crossed = p2 < balls.radii[None, :] ** 2
    ends = np.stack([middle - half, middle, middle + half], axis=2)
    ends = np.where(crossed[..., None] & (ends < t_hit[:, None, None]), ends, -np.inf)
    return ends.reshape(len(t_hit), -1).max(axis=1)


def measure(scene: Scene, origins: np.ndarray, directions: np.ndarray) -> MetaballIterations | None:
    """The iterations of these rays (unit directions) on the scene's metaballs; None
    without metaballs or hits."""
    balls = scene.metaballs
    if balls is None or not len(balls.radii):
        return None
    field = build_metaball_field(balls)
    n = len(origins)
    t, _, iterations = field.intersect(origins, directions, np.zeros(n), np.full(n, np.inf))
    met = np.flatnonzero(np.isfinite(t))
    if not met.size:
        return None
    o, d, t = origins[met], directions[met], t[met]
    start = np.maximum(section_starts(balls, o, d, t), 0.0)
    t_again, _, again = field.intersect(o, d, start, np.full(len(met), np.inf))
    same = np.abs(t_again - t) <= SAME_HIT * max(scene.diagonal(), np.finfo(float).tiny)
    return MetaballIterations(len(met), float(iterations[met].mean()),
                              float(again[same].mean()) if same.any() else float("nan"),
                              int(np.count_nonzero(~same)))
