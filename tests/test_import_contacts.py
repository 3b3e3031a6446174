"""Body intersections: where bodies pass through each other the section curves are
drawing lines; where they merely touch, the contact outline lies on model edges and is
left out (importers/occ_contact.py)."""

from __future__ import annotations

import cadquery as cq

import importers


def assembly(*solids):
    return cq.Compound.makeCompound([s.val() for s in solids])


def test_resting_and_flush_bodies_give_no_section_curves():
    base = cq.Workplane("XY").box(20, 20, 4)
    resting = cq.Workplane("XY").box(6, 8, 5).translate((2, -3, 4.5))  # on the top face
    flush = cq.Workplane("XY").box(5, 20, 4).translate((12.5, 0, 0))  # against a side
    bolt = cq.Workplane("XY").circle(2).extrude(10).translate((-5, 5, -5))
    holed = base.faces(">Z").workplane().center(-5, 5).hole(4)  # the bolt fits its hole
    for parts in ((base, resting), (base, flush), (holed, bolt)):
        scene = importers.load(assembly(*parts), intersections=True)
        assert scene.intersections == [], [len(e.segments) for e in scene.intersections]


def test_interpenetrating_bodies_keep_their_section_curves():
    a = cq.Workplane("XY").box(10, 10, 10)
    b = cq.Workplane("XY").box(10, 10, 10).translate((5, 5, 5))
    scene = importers.load(assembly(a, b), intersections=True)
    assert len(scene.intersections) >= 3
    cylinder = cq.Workplane("XY").circle(3).extrude(20).translate((0, 0, -10))
    scene = importers.load(assembly(a, cylinder), intersections=True)
    assert len(scene.intersections) >= 2
