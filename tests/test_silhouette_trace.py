"""Contour tracing on single patches with known answers (illustrator/silhouettes.py):
a sphere's contour in direction d is the great circle perpendicular to d, so the
contour curves of all its patches together are that circle, each stretch of it found
once (a curve traced twice is drawn twice and chained back and forth), and none of them
is a walk along a collapsed side (the poles, where g vanishes: drawn as dots)."""

from __future__ import annotations

import cadquery as cq
import numpy as np
import pytest

import importers
from illustrator import silhouettes
from illustrator.view import View

RADIUS = 7.0


@pytest.fixture(scope="module")
def sphere_patches():
    scene = importers.load(cq.Workplane().sphere(RADIUS).val())
    return [p.control_points for f in scene.faces for p in f.patches]


def _contour_polylines(H, direction):
    """The patch's traced contour curves and its iso-line contours, as 3D polylines."""
    g = silhouettes.contour_coefficients(H, direction)
    traced, iso = silhouettes.trace_patch(g, float(np.max(np.abs(H))) ** 3)
    s = np.linspace(0.0, 1.0, 257)
    sides = [np.column_stack([np.full_like(s, value), s] if axis == "s" else [s, np.full_like(s, value)])
             for axis, value in iso]
    return ([np.array([silhouettes.patch_jet(H, *p)[0] for p in c]) for c in traced],
            [np.array([silhouettes.patch_jet(H, *p)[0] for p in c]) for c in sides])


def _extent(c):
    return np.max(np.linalg.norm(c - c[0], axis=1))


def _length(c):
    return np.sum(np.linalg.norm(np.diff(c, axis=0), axis=1))


@pytest.mark.parametrize("view", ["front", "top", "iso", "1,2,3"])
def test_sphere_contour_is_the_great_circle_once(sphere_patches, view):
    d = View.named(view).direction
    length, degenerate, sides_seen = 0.0, 0, set()
    for H in sphere_patches:
        traced, sides = _contour_polylines(H, d)
        for c in traced:
            assert np.abs(c @ d).max() <= 1e-6 * RADIUS  # on the great circle
            degenerate += _extent(c) <= 1e-6 * RADIUS
            length += _length(c)
        for c in sides:
            # A collapsed side (a pole) has g = 0 but is a point, no line; a side
            # shared by two patches is one line (face_silhouettes drops both).
            key = tuple(sorted(tuple(np.round(p, 6)) for p in (c[0], c[len(c) // 2], c[-1])))
            if _extent(c) <= 1e-9 * RADIUS or key in sides_seen:
                continue
            sides_seen.add(key)
            assert np.abs(c @ d).max() <= 1e-6 * RADIUS
            length += _length(c)
    assert degenerate == 0, "traced curves along a collapsed side (a pole)"
    # Polylines through contour points are a little shorter than the circle.
    assert 2 * np.pi * RADIUS * (1 - 1e-3) <= length <= 2 * np.pi * RADIUS * (1 + 1e-9)


def test_closed_loop_inside_a_patch_is_found_once():
    """A contour that reaches no side of the square is seeded from the inner grid lines
    and traced once: g = (s - 1/2)^2 + (t - 1/2)^2 - 1/16, the circle of radius 1/4."""
    square = np.array([0.25, -0.25, 0.25])  # (s - 1/2)^2 in Bernstein form, degree 2
    g = np.add.outer(square, square) - 1 / 16
    traced, iso = silhouettes.trace_patch(g, reference=1.0)
    assert len(traced) == 1 and not iso
    r = np.linalg.norm(traced[0] - 0.5, axis=1)
    assert np.abs(r - 0.25).max() <= 1e-9
    assert np.linalg.norm(traced[0][0] - traced[0][-1]) <= 1e-12  # closed


def test_contour_touching_a_corner_only_is_no_line():
    """g = s + t vanishes in the square only at the corner (0, 0), where the roots of two
    sides meet: the trace from there leaves the square at once. It is no contour line,
    and in particular not the whole side s = 0 or t = 0 (a spurious silhouette along a
    B-spline knot line, boxed_sphere.step iso)."""
    g = np.array([[0.0, 1.0], [1.0, 2.0]])
    traced, iso = silhouettes.trace_patch(g, reference=1.0)
    assert traced == [] and iso == []


def test_contour_along_an_inner_iso_line_is_that_iso_line():
    """g = (s - 1/3)(1 + t) vanishes on the iso-line s = 1/3 (a cylinder's generator
    inside a patch): found as that iso-line, exactly."""
    s_factor = np.array([-1 / 3, 2 / 3])  # s - 1/3, degree 1
    t_factor = np.array([1.0, 2.0])  # 1 + t, degree 1
    g = np.outer(s_factor, t_factor)
    traced, iso = silhouettes.trace_patch(g, reference=1.0)
    assert traced == []
    assert len(iso) == 1 and iso[0][0] == "s" and abs(iso[0][1] - 1 / 3) <= 1e-12
