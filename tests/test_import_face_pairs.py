"""Which face pairs of two bodies go into the section (importers/occ_face_pairs.py):
pairs that only touch are decided from their surfaces, with no section; pairs that
may cross, or touch along a line that is no edge, are kept."""

from __future__ import annotations

import cadquery as cq
import pytest
from OCP.BRepBuilderAPI import BRepBuilderAPI_NurbsConvert

from importers.occ_contact import ON_EDGE_FACTOR
from importers.occ_face_pairs import BodyFaces, crossing_face_pairs
from importers.occ_shapes import PartInput, RELATIVE_APPROXIMATION_TOLERANCE, model_diagonal, scene_from_parts, walk_bodies


def nurbs(workplane):
    """The solid with every surface written as a B-spline, as some exporters do."""
    return cq.Workplane().add(cq.Shape.cast(BRepBuilderAPI_NurbsConvert(workplane.val().wrapped, True).Shape()))


def face_pairs(*solids):
    """crossing_face_pairs of the first two bodies, and the Scene's intersections."""
    parts = [PartInput(s.val().wrapped) for s in solids]
    scene = scene_from_parts(parts, intersections=True)
    bodies = list(walk_bodies(parts))
    distance = ON_EDGE_FACTOR * RELATIVE_APPROXIMATION_TOLERANCE * model_diagonal(parts)
    a, b = (BodyFaces(body.shape, scene.faces[body.face_offset:body.face_offset + body.faces.Extent()],
                      distance) for body in bodies[:2])
    return crossing_face_pairs(a, b), scene.intersections


plate = cq.Workplane("XY").box(20, 20, 4)
holed = plate.faces(">Z").workplane().center(-5, 5).hole(4)
bolt = cq.Workplane("XY").circle(2).extrude(10).translate((-5, 5, -5))
thin_bolt = cq.Workplane("XY").circle(1.5).extrude(10).translate((-5, 5, -5))
resting = cq.Workplane("XY").box(6, 8, 5).translate((2, -3, 4.5))


@pytest.mark.parametrize("convert", [lambda w: w, nurbs], ids=["analytic", "bspline"])
@pytest.mark.parametrize("pair", [(holed, bolt), (holed, thin_bolt), (plate, resting)],
                         ids=["bolt-in-hole", "clearance-hole", "resting"])
def test_touching_bodies_need_no_section(pair, convert):
    pairs, intersections = face_pairs(*(convert(s) for s in pair))
    assert pairs == []
    assert intersections == []


@pytest.mark.parametrize("convert", [lambda w: w, nurbs], ids=["analytic", "bspline"])
def test_a_bolt_through_a_solid_plate_is_sectioned(convert):
    pairs, intersections = face_pairs(convert(plate), convert(bolt))
    assert len(pairs) >= 2  # the bolt's side against the top and the bottom face
    assert len(intersections) >= 2


def test_a_cylinder_lying_on_a_plate_keeps_its_tangent_line_pair():
    # It touches the top face along a line that is no edge of either body: the section
    # decides, as it did before the pairs were filtered.
    lying = cq.Workplane("YZ").circle(2).extrude(10).translate((-5, 0, 4))
    pairs, _ = face_pairs(plate, lying)
    assert pairs
