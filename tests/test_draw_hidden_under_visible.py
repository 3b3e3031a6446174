"""A hidden line lying under a visible one is not drawn (issue 5, Deliver 1), also where
the two are different model lines that coincide in the drawing (illustrator/line_cover.py).

Known answer: a shaft along x with a keyway of rounded ends cut into its top. Seen from
the front (along y) or from the top (along z), each rounded end's edge on the shaft is
symmetric about the plane y = 0: its far half projects exactly onto its near half, which
is visible. Read back from the SVG, hidden lines may touch visible ones only where they
meet them (a few samples at their ends), never run along them."""

from __future__ import annotations

import cadquery as cq
import numpy as np
import pytest

from illustrator.drawing import draw
from svg_reading import point_set_distance, read_svg

SHAFT_R, SHAFT_L = 10.0, 80.0
KEY_LENGTH, KEY_WIDTH, KEY_DEPTH = 30.0, 8.0, 4.0

# Samples per path segment, and the share of hidden samples allowed near visible lines
# (ends of hidden lines where they meet visible ones: under 1.5% measured here; a
# hidden copy of a visible line put 17-26% of the samples there).
PER_SEGMENT = 65
MAX_SHARE_UNDER = 0.02


@pytest.fixture(scope="module")
def keyed_shaft():
    shaft = cq.Workplane("YZ").circle(SHAFT_R).extrude(SHAFT_L)
    key = (cq.Workplane("XY").workplane(offset=SHAFT_R - KEY_DEPTH).center(SHAFT_L / 2, 0)
           .slot2D(KEY_LENGTH, KEY_WIDTH).extrude(2 * KEY_DEPTH))
    return shaft.cut(key).val()


@pytest.mark.parametrize("view", ["front", "top"])
def test_keyway_end_far_halves_not_drawn_hidden_under_near_halves(keyed_shaft, view):
    drawing = draw(keyed_shaft, view, hidden=True, smooth=True)
    svg = read_svg(drawing.svg())
    visible = svg.samples("visible", per_segment=PER_SEGMENT)
    hidden = svg.samples("hidden", per_segment=PER_SEGMENT)
    if len(hidden) == 0:
        return
    under = point_set_distance(hidden, visible) <= 2 * drawing.lines.tolerance
    assert np.mean(under) <= MAX_SHARE_UNDER, f"{np.mean(under):.1%} of the hidden samples lie on visible lines"



def test_coinciding_hidden_lines_drawn_once():
    """A cylinder (radius 5, length 20, axis z) cut into a front and a back half along
    the plane y = 0, both behind a plate that hides them. Seen from the front, the
    halves' edges at x = +-5 and z = +-10, their silhouettes (on those same edges) and
    the curves where the halves touch all lie on one rectangle, which is drawn hidden
    once: 60 units of hidden line (a line drawn twice shows its dashes out of step)."""
    plate = cq.Workplane().box(40, 2, 40).translate((0, -20, 0))
    cylinder = cq.Workplane().cylinder(20, 5)
    halves = [cylinder.intersect(cq.Workplane().box(20, 10, 30).translate((0, y, 0))).val() for y in (-5, 5)]
    drawing = draw(cq.Compound.makeCompound([plate.val(), *halves]), "front", hidden=True)
    svg = read_svg(drawing.svg())
    hidden = svg.select("hidden")
    length = sum(np.sum(np.linalg.norm(np.diff(p.sample(65), axis=0), axis=1)) for p in hidden)
    assert abs(length - 60.0) <= 0.01 * 60.0, f"{length:.2f} units of hidden line in {len(hidden)} paths"
