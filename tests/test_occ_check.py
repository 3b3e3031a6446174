"""The measurement can fail: `importers.occ_check` finds each kind of damage done to a
correct Scene (a moved control point, a missing patch, a reversed or broken loop, a
moved edge, wrong faces of an edge, a missing face)."""

import copy
import dataclasses

import numpy as np
import pytest

cq = pytest.importorskip("cadquery")

import importers  # noqa: E402
from importers.occ_check import measure_scene, parts_of  # noqa: E402


@pytest.fixture(scope="module")
def part():
    return cq.Workplane().box(20, 16, 5).faces(">Z").workplane().hole(6).edges("|Z").fillet(2)


@pytest.fixture
def scene(part):
    return copy.deepcopy(importers.load(part))


def problems(part, scene):
    return measure_scene(parts_of(part), scene, rng=np.random.default_rng(5)).problems()


def holed_face(scene):
    return next(i for i, f in enumerate(scene.faces) if len(f.loops) == 2)


def test_intact_scene_passes(part, scene):
    assert problems(part, scene) == []


def test_moved_control_point(part, scene):
    cylinder = next(i for i, f in enumerate(scene.faces) if f.surface_type == "cylinder")
    scene.faces[cylinder].patches[0].control_points[1, 0, 0] += 1e-6
    found = problems(part, scene)
    assert any(f"face {cylinder} (cylinder): deviation" in p for p in found), found


def test_missing_patch(part, scene):
    cylinder = next(i for i, f in enumerate(scene.faces) if f.surface_type == "cylinder" and len(f.patches) > 1)
    del scene.faces[cylinder].patches[0]
    assert any("gap in the patch tiling" in p for p in problems(part, scene))


def test_reversed_hole(part, scene):
    face = scene.faces[holed_face(scene)]
    hole = face.loops[1]
    from importers.occ_shapes import reversed_segment

    face.loops[1] = dataclasses.replace(hole, segments=[reversed_segment(s) for s in reversed(hole.segments)])
    assert any("wrong sign" in p for p in problems(part, scene))


def test_moved_trim_point(part, scene):
    face = scene.faces[holed_face(scene)]
    face.loops[0].segments[0].control_points[0, 0] += 1e-7
    found = problems(part, scene)
    assert any("trim deviation" in p for p in found) and any("open by" in p for p in found), found


def test_missing_trim_segment(part, scene):
    face = scene.faces[holed_face(scene)]
    del face.loops[1].segments[0]
    assert any("do not follow the wire" in p for p in problems(part, scene))


def test_moved_edge(part, scene):
    scene.edges[3].segments[0].control_points[0, 2] += 1e-6
    assert any(p.startswith("edge 3: deviation") for p in problems(part, scene))


def test_wrong_edge_faces(part, scene):
    edge = scene.edges[0]
    scene.edges[0] = dataclasses.replace(edge, faces=(edge.faces[0],))
    assert any(p.startswith("edge 0: bounds faces") for p in problems(part, scene))


def test_missing_face(part, scene):
    del scene.faces[-1]
    assert any(p.startswith("faces: OCC has") for p in problems(part, scene))
