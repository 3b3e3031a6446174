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
