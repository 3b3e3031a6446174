"""Build the CadQuery sample parts of illustrator and write them as STEP files.

    python samples/make_samples.py              # rewrite samples/*.step
    python samples/make_samples.py --out DIR    # write them into DIR instead

Each part is a function that returns CadQuery geometry; all dimensions are in mm and
are named constants just above the function that uses them, so the script doubles as a
description of the parts:

- bracket.step          an L-bracket: bend fillets, rounded corners, counterbored and
                        countersunk holes and a passage with rounded rims;
- shaft.step            a stepped shaft: chamfered ends and shoulders, fillets in the
                        shoulders' inner corners, a keyway with rounded ends, a
                        round-bottomed ring groove;
- interpenetrating.step a block and a pin passing through it, two separate solids (not
                        fused) in a named, coloured assembly.

The geometry is the same on every run; the STEP header's time stamp is not. Each file
is written to a temporary name first and renamed when complete, so a failed run leaves
no half-written STEP behind.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

import cadquery as cq

HERE = Path(__file__).resolve().parent

# --- bracket -------------------------------------------------------------------------
# Base plate along +X (bolted down), upright plate along +Z (bolted to a wall at x = 0);
# the part is symmetric about y = 0.
BRACKET_THICKNESS = 8.0
BRACKET_WIDTH = 50.0  # along Y, both plates
BRACKET_BASE_LENGTH = 70.0  # along X, from the back of the upright
BRACKET_HEIGHT = 60.0  # along Z, from the bottom of the base
BEND_INNER_RADIUS = 4.0
# The outer bend radius is inner + thickness so that the bend has constant thickness.
BEND_OUTER_RADIUS = BEND_INNER_RADIUS + BRACKET_THICKNESS
CORNER_RADIUS = 8.0  # free corners of both plates, seen face-on
# Base plate: two counterbored holes for M5 socket head cap screws.
BASE_HOLE_X = 48.0
BASE_HOLE_Y = 15.0  # +- from the middle
M5_CLEARANCE_DIAMETER = 5.5
M5_CBORE_DIAMETER = 10.0
M5_CBORE_DEPTH = 5.5
# Upright plate: two countersunk holes for M5 flat head screws, driven from the back
# (x = 0), and one plain through hole in the middle, e.g. for a cable or a shaft.
UPRIGHT_HOLE_Z = 42.0
UPRIGHT_HOLE_Y = 15.0  # +- from the middle
M5_CSK_DIAMETER = 10.4
CSK_ANGLE = 90.0  # degrees, included angle of the countersink
UPRIGHT_PASSAGE_Z = 27.0
UPRIGHT_PASSAGE_DIAMETER = 12.0
PASSAGE_EDGE_RADIUS = 1.0  # the passage's two rims are rounded so as not to chafe a cable


def bracket() -> cq.Workplane:
    """An L-bracket of constant thickness with holes in both plates."""
    t, w = BRACKET_THICKNESS, BRACKET_WIDTH
    base = cq.Workplane("XY").box(BRACKET_BASE_LENGTH, w, t, centered=(False, True, False))
    upright = cq.Workplane("XY").box(t, w, BRACKET_HEIGHT, centered=(False, True, False))
    part = base.union(upright)

    # The bend: the concave edge where the plates meet, and the convex edge behind it.
    part = part.edges("|Y").edges(cq.selectors.NearestToPointSelector((t, 0, t))).fillet(BEND_INNER_RADIUS)
    part = part.edges("|Y").edges(cq.selectors.NearestToPointSelector((0, 0, 0))).fillet(BEND_OUTER_RADIUS)
    # The free corners: the base's end (x = max), the upright's top (z = max).
    part = part.edges("|Z").edges(">X").fillet(CORNER_RADIUS)
    part = part.edges("|X").edges(">Z").fillet(CORNER_RADIUS)

    # Holes are cut last: fillets are easier to select before the holes add edges.
    # A hole is bored along the workplane's -normal from the workplane's origin.
    base_top = cq.Plane(origin=(0, 0, t), xDir=(1, 0, 0), normal=(0, 0, 1))
    part = (part.copyWorkplane(cq.Workplane(base_top))
            .pushPoints([(BASE_HOLE_X, -BASE_HOLE_Y), (BASE_HOLE_X, BASE_HOLE_Y)])
            .cboreHole(M5_CLEARANCE_DIAMETER, M5_CBORE_DIAMETER, M5_CBORE_DEPTH))
    # On the upright's back face, local x is world Z and local y is world Y.
    upright_back = cq.Plane(origin=(0, 0, 0), xDir=(0, 0, 1), normal=(-1, 0, 0))
    part = (part.copyWorkplane(cq.Workplane(upright_back))
            .pushPoints([(UPRIGHT_HOLE_Z, -UPRIGHT_HOLE_Y), (UPRIGHT_HOLE_Z, UPRIGHT_HOLE_Y)])
            .cskHole(M5_CLEARANCE_DIAMETER, M5_CSK_DIAMETER, CSK_ANGLE))
    part = (part.copyWorkplane(cq.Workplane(upright_back))
            .center(UPRIGHT_PASSAGE_Z, 0)
            .hole(UPRIGHT_PASSAGE_DIAMETER))
    rims = [e for e in part.edges().vals()
            if e.geomType() == "CIRCLE" and abs(e.radius() - UPRIGHT_PASSAGE_DIAMETER / 2) < 1e-6]
    return part.newObject(rims).fillet(PASSAGE_EDGE_RADIUS)


# --- shaft ---------------------------------------------------------------------------
# Sections from x = 0 along +X, each (diameter, length): a journal, the keyed body, a
# locating collar, and a second journal carrying a ring groove.
SHAFT_SECTIONS = [(20.0, 25.0), (28.0, 60.0), (36.0, 8.0), (22.0, 35.0)]
SHAFT_CHAMFER = 1.0  # 45 degrees, on the two ends and on every convex shoulder edge
SHOULDER_FILLET = 0.8  # in the concave corner of every shoulder (a stress relief)
# The keyway is milled into the body (second section) with an end mill of the key's
# width, so its ends are half circles; sizes as for an 8 x 7 parallel key.
KEYWAY_WIDTH = 8.0
KEYWAY_DEPTH = 4.0  # below the body's top line
KEYWAY_LENGTH = 40.0  # overall, rounded ends included
# The mill's cutting volume reaches this far above the body so that it leaves the
# cylinder cleanly instead of ending on its surface.
KEYWAY_CLEARANCE = 2.0
# A round-bottomed groove (a torus cut) on the last journal, this far from its end.
GROOVE_RADIUS = 1.0
GROOVE_FROM_END = 8.0


def shaft_shoulders() -> list[tuple[float, float, float]]:
    """(x, smaller radius, larger radius) of each step between two sections."""
    steps, x = [], 0.0
    for (d0, length), (d1, _) in zip(SHAFT_SECTIONS, SHAFT_SECTIONS[1:]):
        x += length
        steps.append((x, min(d0, d1) / 2, max(d0, d1) / 2))
    return steps


def circular_edges(part: cq.Workplane, x: float, radius: float) -> cq.Workplane:
    """The part's circular edges of `radius` about the X axis in the plane at `x`
    (CadQuery's string selectors cannot tell apart two circles in one plane)."""
    tol = 1e-6
    edges = [e for e in part.edges().vals()
             if e.geomType() == "CIRCLE" and abs(e.Center().x - x) < tol and abs(e.radius() - radius) < tol]
    return part.newObject(edges)


def shaft() -> cq.Workplane:
    """A stepped shaft along +X with chamfers, shoulder fillets, a keyway and a groove."""
    part = cq.Workplane("YZ").circle(SHAFT_SECTIONS[0][0] / 2).extrude(SHAFT_SECTIONS[0][1])
    for diameter, length in SHAFT_SECTIONS[1:]:
        part = part.faces(">X").workplane().circle(diameter / 2).extrude(length)

    length = sum(s[1] for s in SHAFT_SECTIONS)
    part = circular_edges(part, 0.0, SHAFT_SECTIONS[0][0] / 2).chamfer(SHAFT_CHAMFER)
    part = circular_edges(part, length, SHAFT_SECTIONS[-1][0] / 2).chamfer(SHAFT_CHAMFER)
    for x, small, large in shaft_shoulders():
        part = circular_edges(part, x, large).chamfer(SHAFT_CHAMFER)
        part = circular_edges(part, x, small).fillet(SHOULDER_FILLET)

    body_start = SHAFT_SECTIONS[0][1]
    body_diameter, body_length = SHAFT_SECTIONS[1]
    floor_z = body_diameter / 2 - KEYWAY_DEPTH
    mill = (cq.Workplane("XY", origin=(body_start + body_length / 2, 0, floor_z))
            .slot2D(KEYWAY_LENGTH, KEYWAY_WIDTH)
            .extrude(KEYWAY_DEPTH + KEYWAY_CLEARANCE))
    part = part.cut(mill)

    # The groove's tube is centred on the journal's surface: half of it is cut away.
    groove = cq.Solid.makeTorus(SHAFT_SECTIONS[-1][0] / 2, GROOVE_RADIUS,
                                pnt=cq.Vector(length - GROOVE_FROM_END, 0, 0), dir=cq.Vector(1, 0, 0))
    return part.cut(cq.Workplane().add(groove))


# --- interpenetrating bodies ---------------------------------------------------------
# A block centred on the origin and a pin along Y through it, raised so that it also
# breaks through the block's top face: the intersection curves are arcs on the block's
# sides and straight lines on its top. The two are separate solids, as in CadQuery
# issue #593 ("two boxes crossing"), where hidden-line removal must decide visibility
# between bodies that share no topology.
BLOCK_SIZE = (60.0, 40.0, 30.0)  # along X, Y, Z
PIN_DIAMETER = 28.0
PIN_LENGTH = 70.0  # along Y, longer than the block so that it comes out on both sides
PIN_AXIS_Z = 6.0  # above the block's centre
BLOCK_NAME, BLOCK_COLOR = "block", (0.20, 0.40, 0.80)
PIN_NAME, PIN_COLOR = "pin", (0.85, 0.45, 0.10)


def interpenetrating() -> cq.Assembly:
    """A block and a pin crossing it, as an assembly of two named, coloured parts."""
    block = cq.Workplane("XY").box(*BLOCK_SIZE)
    pin = (cq.Workplane("XZ", origin=(0, PIN_LENGTH / 2, PIN_AXIS_Z))
           .circle(PIN_DIAMETER / 2).extrude(PIN_LENGTH))
    assembly = cq.Assembly(name="interpenetrating")
    assembly.add(block, name=BLOCK_NAME, color=cq.Color(*BLOCK_COLOR))
    assembly.add(pin, name=PIN_NAME, color=cq.Color(*PIN_COLOR))
    return assembly


# --- writing -------------------------------------------------------------------------
SAMPLES = {"bracket.step": bracket, "shaft.step": shaft, "interpenetrating.step": interpenetrating}


def write_step(model: cq.Workplane | cq.Assembly, path: Path) -> None:
    """Write `model` to `path` through a temporary file in the same directory, renamed
    into place only once the export has succeeded.

    A single part goes out as a one-part assembly named after the file: a plain STEP
    export would name it "Open CASCADE STEP translator 7.9 1", and the body's name is
    what a drawing's per-body class is made from."""
    if not isinstance(model, cq.Assembly):
        model = cq.Assembly(model, name=path.stem)
    # The process id keeps two runs writing into one directory apart.
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.partial.step")
    try:
        model.export(str(tmp), exportType="STEP")
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description="Build illustrator's CadQuery sample parts "
                                     "and write them as STEP files.")
    parser.add_argument("--out", type=Path, default=HERE, metavar="DIR",
                        help="directory to write into (default: the samples directory)")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    for name, build in SAMPLES.items():
        path = args.out / name
        write_step(build(), path)
        print(f"{path} ({path.stat().st_size // 1024} KB)")


if __name__ == "__main__":
    main()
