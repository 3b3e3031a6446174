"""Metaball rays of the seed's mixed scene (samples/teapot_cup.toml: Newell's teapot and
a cup of four metaballs, one of them negative), for `illustrate bench rays` and the
plate bench.

Primary rays: an orthographic `width` x `height` grid over the scene's box, seen from the
rays bench's view (`ray_grid.view_frame`). Two records:

- `metaballs alone`: the rays against the balls' field only (the kernel's MetaballField):
  rays per second, and `iterations` = mean Bezier clipping iterations per ball hit (the
  seed reports about 2.0; counted as roots.hpp counts them, every clipping pass including
  the one that finds the interval converged, plus one per section split at its control
  polygon's peak). Its `max_error` is the depth error, relative to the scene's diagonal,
  of a sample of the ball hits against mpmath (the exact field sum bisected at 30
  digits in a bracket around the hit), `normal_error` the normals' error in degrees;
- `patches and metaballs`: the same rays through `Scene.intersect` (the patches' BVH and
  the balls'), rays per second; `iterations` per ball hit counted on the rays whose
  nearest hit is a ball (their ball work in the mixed query is the same: the balls are
  searched up to the nearest patch hit).
"""

from __future__ import annotations

import os
from dataclasses import replace
from pathlib import Path

import mpmath
import numpy as np

import importers

from ..rays import METABALLS, build_metaball_field
from ..scene import Metaballs
from .inputs import SAMPLES
from .metaball_field import field_along_ray, field_gradient
from .ray_grid import view_frame
from .ray_records import timed_record
from .records import Record
from .timing import timed

TEAPOT_CUP = SAMPLES / "teapot_cup.toml"
CHECK_SEED = 6
# The mpmath check brackets each hit by this fraction of the diagonal either side; the
# kernel's hits are within rounding (1e-14) of the root, the field's other crossings far
# outside.
CHECK_BRACKET = 1e-9
CHECK_DIGITS = 30


def grid(box: np.ndarray, width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """(origins (width * height, 3), unit direction (3,)): pixel centres row by row on a
    plane in front of the box, the picture covering the box's projection."""
    lo, hi = np.asarray(box, dtype=np.float64)
    centre, diagonal = 0.5 * (lo + hi), float(np.linalg.norm(hi - lo))
    direction, right, up = view_frame()
    pixel = diagonal / min(width, height)
    xs = (np.arange(width) + 0.5 - 0.5 * width) * pixel
    ys = (0.5 * height - np.arange(height) - 0.5) * pixel
    x, y = np.meshgrid(xs, ys)
    origins = centre - diagonal * direction + x.reshape(-1, 1) * right + y.reshape(-1, 1) * up
    return np.ascontiguousarray(origins), direction


def check_ball_hits(balls: Metaballs, origins, direction, t, normal, diagonal: float,
                    sample: int) -> tuple[float, float, int]:
    """(largest depth error / diagonal, largest normal error in degrees, hits compared)
    of a random sample of ball hits, against the exact field bisected by mpmath inside
    a bracket of CHECK_BRACKET * diagonal around each hit. A hit with no sign change in
    its bracket counts as an error of the bracket's size."""
    hit = np.flatnonzero(np.isfinite(t))
    rng = np.random.default_rng(CHECK_SEED)
    chosen = rng.choice(hit, size=min(sample, len(hit)), replace=False) if len(hit) else hit
    depth, angle = 0.0, 0.0
    with mpmath.workdps(CHECK_DIGITS):
        for i in chosen:
            o, h = origins[i], CHECK_BRACKET * diagonal
            a, b = mpmath.mpf(t[i]) - h, mpmath.mpf(t[i]) + h
            ga = field_along_ray(balls, o, direction, a)
            if mpmath.sign(ga) == mpmath.sign(field_along_ray(balls, o, direction, b)):
                depth = max(depth, CHECK_BRACKET)
                continue
            for _ in range(3 * CHECK_DIGITS):
                m = (a + b) / 2
                gm = field_along_ray(balls, o, direction, m)
                if mpmath.sign(gm) == mpmath.sign(ga):
                    a, ga = m, gm
                else:
                    b = m
            depth = max(depth, float(abs((a + b) / 2 - t[i])) / diagonal)
            grad = field_gradient(balls, o + float((a + b) / 2) * direction)
            exact = -grad / np.linalg.norm(grad)
            between = np.arctan2(np.linalg.norm(np.cross(exact, normal[i])), exact @ normal[i])
            angle = max(angle, float(np.degrees(between)))
    return depth, angle, len(chosen)


def records(width: int, height: int, repeats: int, sample: int,
            path: Path = TEAPOT_CUP) -> list[Record]:
    """The two records (module docstring) for the scene at `path`."""
    scene = importers.load(path)
    origins, direction = grid(scene.bounding_box(), width, height)
    directions = np.ascontiguousarray(np.broadcast_to(direction, origins.shape))
    n = len(origins)
    lo, hi = np.zeros(n), np.full(n, np.inf)
    field = build_metaball_field(scene.metaballs)
    (t, normal, iterations), seconds = timed(lambda: field.intersect(origins, directions, lo, hi),
                                             repeats)
    ball = np.isfinite(t)
    depth, angle, compared = check_ball_hits(scene.metaballs, origins, direction, t, normal,
                                             scene.diagonal(), sample)
    cores = os.cpu_count() or 1
    case, size = path.name, f"{width}x{height}"
    alone = timed_record(
        case, f"metaballs alone ({cores} threads)", n, seconds,
        iterations=float(iterations[ball].mean()) if ball.any() else None,
        note=f"{size}; {int(ball.sum())} ball hits; errors: {compared} hits vs mpmath")
    alone = replace(alone, max_error=depth, extra={**alone.extra, "normal_error": angle})
    scene.intersect(origins[:1], directions[:1])  # builds the BVHs, untimed
    hits, seconds = timed(lambda: scene.intersect(origins, directions), repeats)
    front = hits.face == METABALLS
    mixed = timed_record(
        case, f"patches and metaballs ({cores} threads)", n, seconds,
        iterations=float(iterations[front].mean()) if front.any() else None,
        note=f"{size}; {int(hits.hit.sum())} hits, {int(front.sum())} on balls "
             "(iterations: per ball hit)")
    return [alone, mixed]
