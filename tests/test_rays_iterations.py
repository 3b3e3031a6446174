"""Iteration counts on the teapot: primary rays of orthographic 384 x 384 grids (front,
top, iso views; the grid spans the model's diagonal). Measured when written: 5.4 (front),
6.3 (top), 6.7 (iso) clipping steps per hit ray, all patches the ray was tested against
included. Clipping converges quadratically at simple roots, so a hit needs a few steps
per patch; a regression to linear convergence (halving per step) would need about 23
steps per patch to reach the 1e-7 hand-over to Newton, so the bound below breaks."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import importers

TEAPOT = Path(__file__).resolve().parents[1] / "samples" / "teapot.bpt"
MEAN_BOUND = 10.0
GRID = 384


def primary_rays(scene, direction, n=GRID):
    lo, hi = scene.bounding_box()
    centre, size = 0.5 * (lo + hi), scene.diagonal()
    d = np.asarray(direction, dtype=float) / np.linalg.norm(direction)
    up = np.array([0.0, 0.0, 1.0]) if abs(d[2]) < 0.9 else np.array([0.0, 1.0, 0.0])
    right = np.cross(d, up)
    right /= np.linalg.norm(right)
    up = np.cross(right, d)
    g = ((np.arange(n) + 0.5) / n - 0.5) * size
    x, y = np.meshgrid(g, g)
    origins = centre - size * d + x.reshape(-1, 1) * right + y.reshape(-1, 1) * up
    return origins, np.broadcast_to(d, origins.shape).copy()


@pytest.mark.parametrize("view", {"front": (0, 1, 0), "top": (0, 0, -1), "iso": (-1, -1, -1)}.items(),
                         ids=["front", "top", "iso"])
def test_mean_iterations_per_hit_stay_small(view):
    name, direction = view
    scene = importers.load(TEAPOT)
    o, d = primary_rays(scene, direction)
    hits = scene.intersect(o, d)
    hit = hits.hit
    assert 0.1 < hit.mean() < 0.5
    mean = hits.iterations[hit].mean()
    print(f"teapot {name}: {hit.sum()} hits, {mean:.2f} iterations per hit ray, "
          f"max {hits.iterations.max()}")
    assert np.all(hits.iterations[hit] > 0)
    assert mean <= MEAN_BOUND, f"{name}: {mean:.2f} clipping steps per hit (bound {MEAN_BOUND})"
    # Misses are mostly culled by the BVH: they must cost far less than hits.
    assert hits.iterations[~hit].mean() < 0.25 * mean


# Rays leaving the teapot tangent to it (a double root at their start, which t_min
# excludes) took 154 clipping steps a ray when written, clipping converging linearly on
# the start; with the regions before t_min dropped, 21.
TANGENT_MEAN_BOUND = 40.0


def test_rays_leaving_tangent_to_the_surface_stay_cheap():
    scene = importers.load(TEAPOT)
    o, d = primary_rays(scene, (-1, -1, -1), 64)
    first = scene.intersect(o, d)
    on = first.hit
    start = o[on] + first.t[on, None] * d[on]
    normal = first.normal[on]
    pick = np.random.default_rng(1).normal(size=normal.shape)
    tangent = pick - np.sum(pick * normal, axis=1)[:, None] * normal
    tangent /= np.linalg.norm(tangent, axis=1)[:, None]
    diagonal = scene.diagonal()
    t_min = 1e-6 * diagonal
    hits = scene.intersect(start, tangent, t_min=t_min)
    mean = hits.iterations.mean()
    assert mean <= TANGENT_MEAN_BOUND, f"{mean:.1f} clipping steps per tangent ray (bound {TANGENT_MEAN_BOUND})"
    # The same lines cast from a diagonal behind, all hits: the first beyond t_min.
    behind = scene.intersect_all(start - diagonal * tangent, tangent)
    for i in range(len(start)):
        t = behind.t[behind.of_ray(i)] - diagonal
        t = t[t > t_min]
        expected = t.min() if len(t) else np.inf
        assert np.isfinite(expected) == hits.hit[i], f"ray {i}: expected t {expected}, got {hits.t[i]}"
        if hits.hit[i]:
            assert abs(hits.t[i] - expected) <= 1e-9 * diagonal, f"ray {i}: t {hits.t[i]} vs {expected}"
