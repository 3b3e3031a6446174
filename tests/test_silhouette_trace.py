"""Contour tracing with known answers (the kernel's tracer, illustrator/silhouettes.py):
a sphere's contour in direction d is the great circle perpendicular to d, so the
contour curves of all its patches together are that circle, each stretch of it found
once (a curve traced twice is drawn twice and chained back and forth), and none of them
is a walk along a collapsed side (the poles, where g vanishes: drawn as dots)."""

from __future__ import annotations

import cadquery as cq
import numpy as np
import pytest

import importers
from illustrator import bernstein, silhouettes
from illustrator.view import View

RADIUS = 7.0


TOLERANCE = 1e-6  # of the radius: the drawing's default is 1e-4 of the diagonal


@pytest.fixture(scope="module")
def sphere_scene():
    return importers.load(cq.Workplane().sphere(RADIUS).val())


def _polyline(segment, samples=65):
    """A homogeneous 3D Bezier segment (k, 4) sampled as a 3D polyline."""
    s = np.linspace(0.0, 1.0, samples)
    h = np.stack([bernstein.evaluate(segment[:, c], s) for c in range(4)], axis=1)
    return h[:, :3] / h[:, 3:]


def _extent(c):
    return np.max(np.linalg.norm(c - c[0], axis=1))


def _length(c):
    return np.sum(np.linalg.norm(np.diff(c, axis=0), axis=1))


@pytest.mark.parametrize("view", ["front", "top", "iso", "1,2,3"])
def test_sphere_contour_is_the_great_circle_once(sphere_scene, view):
    """The kernel's traced contour and exact iso-line pieces of all patches together."""
    d = View.named(view).direction
    tolerance = TOLERANCE * RADIUS
    pieces = silhouettes.silhouette_segments(sphere_scene, View.named(view), tolerance).lines
    length = 0.0
    for segment in (pieces.net(k) for k in range(len(pieces))):
        c = _polyline(segment)
        assert np.abs(c @ d).max() <= tolerance  # in the great circle's plane
        assert np.abs(np.linalg.norm(c, axis=1) - RADIUS).max() <= tolerance  # on the sphere
        assert _extent(c) > tolerance, "a piece along a collapsed side (a pole): a dot"
        length += _length(c)
    # Each stretch of the circle once: the pieces add up to its length, not more.
    assert 2 * np.pi * RADIUS * (1 - 1e-3) <= length <= 2 * np.pi * RADIUS * (1 + 1e-3)
