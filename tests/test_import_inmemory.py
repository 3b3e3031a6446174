"""In-memory shapes load through `importers.load`: CadQuery Workplane, Shape and
Assembly, build123d Part and Solid, and a bare OCP TopoDS_Shape; a compound of two
placed solids gives two bodies with the placements applied."""

import math

import numpy as np
import pytest

cq = pytest.importorskip("cadquery")
bd = pytest.importorskip("build123d")

from OCP.Bnd import Bnd_Box  # noqa: E402
from OCP.BRep import BRep_Builder  # noqa: E402
from OCP.BRepBndLib import BRepBndLib  # noqa: E402
from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox  # noqa: E402
from OCP.gp import gp_Ax1, gp_Dir, gp_Pnt, gp_Trsf, gp_Vec  # noqa: E402
from OCP.TopLoc import TopLoc_Location  # noqa: E402
from OCP.TopoDS import TopoDS_Compound  # noqa: E402

import importers  # noqa: E402
from importers.occ_check import measure_scene, parts_of  # noqa: E402


def checked(obj):
    scene = importers.load(obj)
    report = measure_scene(parts_of(obj), scene, rng=np.random.default_rng(3))
    assert not report.problems(), report.problems()[:5]
    return scene


def box_shapes():
    """A 4 x 3 x 2 box, in every form we accept."""
    return {
        "cadquery Workplane": cq.Workplane().box(4, 3, 2),
        "cadquery Shape": cq.Workplane().box(4, 3, 2).val(),
        "cadquery Solid": cq.Solid.makeBox(4, 3, 2),
        "build123d Part": bd.Box(4, 3, 2),
        "build123d Solid": bd.Solid.make_box(4, 3, 2),
        "OCP TopoDS_Shape": BRepPrimAPI_MakeBox(4.0, 3.0, 2.0).Shape(),
    }


@pytest.mark.parametrize("kind", list(box_shapes()))
def test_box_loads(kind):
    scene = checked(box_shapes()[kind])
    assert len(scene.faces) == 6 and len(scene.edges) == 12 and len(scene.bodies) == 1
    assert {f.surface_type for f in scene.faces} == {"plane"}
    lo, hi = scene.bounding_box()
    assert hi - lo == pytest.approx([4, 3, 2], abs=1e-12)
    assert scene.source == type(box_shapes()[kind]).__name__


def test_workplane_with_several_solids():
    """A Workplane holding several solids on its stack: all of them, one body each."""
    wp = cq.Workplane().pushPoints([(0, 0), (10, 0), (0, 10)]).box(2, 2, 2, combine=False)
    assert len(wp.vals()) == 3
    scene = checked(wp)
    assert len(scene.bodies) == 3 and len(scene.faces) == 18


def placed(shape, rotation_deg: float, axis, offset):
    trsf = gp_Trsf()
    trsf.SetRotation(gp_Ax1(gp_Pnt(0, 0, 0), gp_Dir(*axis)), math.radians(rotation_deg))
    move = gp_Trsf()
    move.SetTranslation(gp_Vec(*offset))
    return shape.Moved(TopLoc_Location(move.Multiplied(trsf)))


def tight_box(shape) -> np.ndarray:
    box = Bnd_Box()
    BRepBndLib.AddOptimal_s(shape, box, False, False)
    xmin, ymin, zmin, xmax, ymax, zmax = box.Get()
    return np.array([[xmin, ymin, zmin], [xmax, ymax, zmax]])


def body_box(scene, body: int) -> np.ndarray:
    """Bounding box of a body's patch control points: for planar box faces the control
    points are the face corners, so this is the body's exact box."""
    pts = np.concatenate([p.control_points[..., :3].reshape(-1, 3) / p.control_points[..., 3].reshape(-1, 1)
                          for f in scene.faces if f.body == body for p in f.patches])
    return np.stack([pts.min(axis=0), pts.max(axis=0)])


def test_compound_of_two_placed_solids():
    box = BRepPrimAPI_MakeBox(4.0, 3.0, 2.0).Shape()
    first = placed(box, 30, (0, 0, 1), (10, -5, 1))
    second = placed(box, -50, (1, 1, 0), (-3, 7, 20))
    compound = TopoDS_Compound()
    builder = BRep_Builder()
    builder.MakeCompound(compound)
    builder.Add(compound, first)
    builder.Add(compound, second)
    scene = checked(compound)
    assert len(scene.bodies) == 2 and len(scene.faces) == 12 and len(scene.edges) == 24
    diagonal = scene.diagonal()
    for body, solid in enumerate((first, second)):
        np.testing.assert_allclose(body_box(scene, body), tight_box(solid), atol=1e-9 * diagonal)
    assert not np.allclose(body_box(scene, 0), body_box(scene, 1))


def test_cadquery_assembly_placements():
    assembly = (cq.Assembly()
                .add(cq.Workplane().box(4, 3, 2), name="a", loc=cq.Location((10, 0, 0), (0, 0, 1), 30))
                .add(cq.Workplane().box(4, 3, 2), name="b", loc=cq.Location((0, 0, 20), (1, 0, 0), 45)))
    scene = checked(assembly)
    assert len(scene.bodies) == 2
    compound = assembly.toCompound()
    for body, solid in enumerate(compound.Solids()):
        np.testing.assert_allclose(body_box(scene, body), tight_box(solid.wrapped),
                                   atol=1e-9 * scene.diagonal())
