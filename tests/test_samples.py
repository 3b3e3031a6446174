"""The CadQuery sample parts (samples/make_samples.py and the STEP files it wrote): they
load, hold the features they are there to exercise, and the script reproduces them."""

from __future__ import annotations

import collections
import importlib.util
import math
import subprocess
import sys
from pathlib import Path

import pytest
from OCP.BRepAdaptor import BRepAdaptor_Surface
from OCP.BRepAlgoAPI import BRepAlgoAPI_Common
from OCP.BRepBndLib import BRepBndLib
from OCP.BRepGProp import BRepGProp
from OCP.Bnd import Bnd_Box
from OCP.GProp import GProp_GProps
from OCP.IFSelect import IFSelect_RetDone
from OCP.STEPControl import STEPControl_Reader
from OCP.TopAbs import TopAbs_FACE, TopAbs_SOLID
from OCP.TopExp import TopExp_Explorer
from OCP.TopoDS import TopoDS

import importers

SAMPLES = Path(__file__).resolve().parents[1] / "samples"
SCRIPT = SAMPLES / "make_samples.py"

# Geometry read back from a file written by the same script must agree to rounding.
REPRODUCTION_TOLERANCE = 1e-9
# The importer reads colours from STEP's reals; CadQuery's colour passes through OCC's
# sRGB/linear conversion on the way out, which costs a few units in the 9th digit.
COLOR_TOLERANCE = 1e-6
# OCC integrates volumes of exact analytic faces by Gauss quadrature: close, not exact.
VOLUME_RELATIVE_TOLERANCE = 1e-6


def load_script():
    """The sample script as a module, for its dimensions (it needs CadQuery)."""
    pytest.importorskip("cadquery")
    spec = importlib.util.spec_from_file_location("make_samples", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def occ_solids(path: Path) -> list:
    """The solids of a STEP file as OCC reads it, without our importer."""
    reader = STEPControl_Reader()
    assert reader.ReadFile(str(path)) == IFSelect_RetDone
    reader.TransferRoots()
    solids, explorer = [], TopExp_Explorer(reader.OneShape(), TopAbs_SOLID)
    while explorer.More():
        solids.append(explorer.Current())
        explorer.Next()
    return solids


def faces_of(shape) -> list:
    found, explorer = [], TopExp_Explorer(shape, TopAbs_FACE)
    while explorer.More():
        found.append(TopoDS.Face_s(explorer.Current()))
        explorer.Next()
    return found


def volume(shape) -> float:
    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(shape, props)
    return props.Mass()


def exact_box(shape) -> list[float]:
    """The bounding box from the exact geometry (no triangulation, no tolerance gap)."""
    box = Bnd_Box()
    BRepBndLib.AddOptimal_s(shape, box, False, False)
    return list(box.Get())


def signature(path: Path) -> list[tuple]:
    """Per solid: the surface type and box of each face in OCC's order, and the volume.
    Face boxes catch a moved inner feature that leaves the solid's box alone."""
    return [([(BRepAdaptor_Surface(f).GetType(), exact_box(f)) for f in faces_of(s)], volume(s))
            for s in occ_solids(path)]


# Expected faces by surface type in each committed sample, counted from make_samples.py.
# Types not listed are not checked (planes, for instance, follow from the rest).
EXPECTED = {
    "bracket.step": {
        # 2 bend fillets + 4 rounded corners, 2 x 2 counterbore walls (hole, counterbore),
        # 2 countersunk holes' bores, 1 passage: every fillet of a straight edge is a
        # cylinder, every hole wall is one.
        "cylinder": 13,
        "cone": 2,  # the two countersinks
        "torus": 2,  # the passage's rounded rims (fillets of circular edges)
    },
    "shaft.step": {
        # 4 sections, the last one cut in two by the groove; 2 half-round keyway ends.
        "cylinder": 7,
        "cone": 5,  # chamfers: 2 ends, 3 convex shoulder edges
        "torus": 4,  # 3 shoulder fillets (concave corners) and the groove
    },
    "interpenetrating.step": {"plane": 8, "cylinder": 1},  # block's 6 + pin's 2 end caps
}
BODY_NAMES = {"bracket.step": ["bracket"], "shaft.step": ["shaft"],
              "interpenetrating.step": ["block", "pin"]}


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_sample_loads_with_its_features(name):
    path = SAMPLES / name
    scene = importers.load(path)
    assert [b.name for b in scene.bodies] == BODY_NAMES[name]
    assert scene.edges
    solids = occ_solids(path)
    assert len(scene.faces) == sum(len(faces_of(s)) for s in solids)
    counts = collections.Counter(f.surface_type for f in scene.faces)
    assert {kind: counts[kind] for kind in EXPECTED[name]} == EXPECTED[name]
    # Analytic surfaces throughout: nothing had to be approximated.
    assert max(f.conversion_error for f in scene.faces) == 0.0


def test_sample_files_are_small():
    for name in EXPECTED:
        assert (SAMPLES / name).stat().st_size < 500_000, name


# Smooth (tangent, G1) edges that are not seams, counted from make_samples.py: a drawing
# treats them apart from sharp edges, so the samples must have them where intended.
EXPECTED_SMOOTH_EDGES = {
    # every fillet is tangent to its two neighbours: 2 bend fillets, 4 rounded corners,
    # the passage's 2 rounded rims
    "bracket.step": 2 * (2 + 4 + 2),
    # 3 shoulder fillets, and the keyway's 2 round ends each tangent to its 2 side walls
    # (chamfers and the groove meet their neighbours at an angle)
    "shaft.step": 2 * 3 + 2 * 2,
    "interpenetrating.step": 0,
}


@pytest.mark.parametrize("name", sorted(EXPECTED_SMOOTH_EDGES))
def test_smooth_edges_where_the_part_has_fillets(name):
    scene = importers.load(SAMPLES / name)
    smooth = [e for e in scene.edges if e.smooth and not e.seam]
    assert len(smooth) == EXPECTED_SMOOTH_EDGES[name]


def test_interpenetrating_names_and_colours():
    script = load_script()
    scene = importers.load(SAMPLES / "interpenetrating.step")
    expected = [(script.BLOCK_NAME, script.BLOCK_COLOR), (script.PIN_NAME, script.PIN_COLOR)]
    assert [b.name for b in scene.bodies] == [n for n, _ in expected]
    for body, (_, color) in zip(scene.bodies, expected):
        assert body.color == pytest.approx(color, abs=COLOR_TOLERANCE)
    for face in scene.faces:  # every face carries its body's colour
        assert face.color == scene.bodies[face.body].color


def test_interpenetrating_bodies_overlap_by_the_expected_volume():
    """The two solids share volume (they are not fused, and not merely touching): the
    block's slice of the pin, a disc cut by the block's top, times the block's depth."""
    script = load_script()
    block, pin = occ_solids(SAMPLES / "interpenetrating.step")
    common = BRepAlgoAPI_Common(block, pin)
    assert common.IsDone()
    r = script.PIN_DIAMETER / 2
    d = script.BLOCK_SIZE[2] / 2 - script.PIN_AXIS_Z  # from the pin's axis to the top
    assert 0 < d < r  # the pin breaks through the top
    cap = r * r * math.acos(d / r) - d * math.sqrt(r * r - d * d)  # circular segment
    expected = (math.pi * r * r - cap) * script.BLOCK_SIZE[1]
    assert volume(common.Shape()) == pytest.approx(expected, rel=VOLUME_RELATIVE_TOLERANCE)


def test_script_reproduces_the_committed_files(tmp_path):
    pytest.importorskip("cadquery")
    run = subprocess.run([sys.executable, str(SCRIPT), "--out", str(tmp_path)],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(EXPECTED)  # no partial files
    for name in EXPECTED:
        fresh, committed = signature(tmp_path / name), signature(SAMPLES / name)
        assert len(fresh) == len(committed), name
        for (faces, vol), (faces0, vol0) in zip(fresh, committed):
            assert [kind for kind, _ in faces] == [kind for kind, _ in faces0], name
            for (_, box), (_, box0) in zip(faces, faces0):
                assert box == pytest.approx(box0, abs=REPRODUCTION_TOLERANCE), name
            assert vol == pytest.approx(vol0, rel=REPRODUCTION_TOLERANCE), name
        fresh_bodies = importers.load(tmp_path / name).bodies
        assert fresh_bodies == importers.load(SAMPLES / name).bodies, name


def test_failed_write_leaves_no_partial_file(tmp_path):
    import cadquery as cq

    script = load_script()
    target = tmp_path / "part.step"
    target.mkdir()  # the rename onto a directory fails after the export succeeded
    with pytest.raises(OSError):
        script.write_step(cq.Workplane().box(1, 1, 1), target)
    assert list(tmp_path.iterdir()) == [target]
