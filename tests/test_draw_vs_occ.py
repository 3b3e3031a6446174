"""Every piece of a drawing checked by an independent ray cast through OpenCASCADE
(issue 5, Tests), on a representative subset of the shared STEP files.

The pieces are those `hidden_lines` classifies (the candidate lines split where their
visibility can change, then split again where samples disagree), with their model
points: the steps of `illustrator.hlr.hidden_lines` up to the drop of hidden lines
under visible ones. From each piece's midpoint a ray goes toward the eye through
`IntCurvesFace_ShapeIntersector`, loaded with the OCC shapes of
`importers.occ_check.parts_of(path)` (not our Scene, not our kernel).

A piece disagrees with the oracle if we call it visible and the oracle finds a face
farther than TOL from the point, or we call it hidden and the oracle finds no face
beyond START (hits nearer than START are the point's own faces). Hits between START
and TOL are within tolerance either way. A silhouette point lies on its face, where a
ray toward the eye grazes the face: hits on the face the point lies on, nearer than
GRAZE, are that grazing, not an occlusion.
"""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeVertex
from OCP.BRepExtrema import BRepExtrema_DistShapeShape
from OCP.gp import gp_Dir, gp_Lin, gp_Pnt

import importers
from illustrator import hlr
from illustrator.lines import KINDS
from illustrator.view import View
from importers.occ_check import parts_of
from occ_rays import OccRays, compound, diagonal

# Relative to the model's bounding-box diagonal.
START = 1e-7
TOL = 1e-4
GRAZE = 2e-2

# A representative subset (< 1 s to draw each in both views, every surface kind among
# them: planes, cylinders, cones, spheres, tori, B-splines; one and several bodies).
FILES = [
    "abstract_pca.step",
    "conical-surface.step",
    "eight_cyl.stp",
    "face_recognition_sample_part.stp",
    "io1-ug-214.stp",
    "red_cube_blue_cylinder.step",
    "revolved_sphere.step",
    "screw.step",
    "splinecage.stp",
    "dm1-pe-214.stp",
]
VIEWS = ["front", "iso"]

# Disagreement rate allowed per drawing: none beyond the tolerance.
MAX_DISAGREEMENTS = 0


def classified_pieces(scene, view):
    """(kind, visible, midpoint) of every classified piece, as hidden_lines finds them."""
    options = hlr.DrawOptions(hidden=True)
    tolerance = hlr.RELATIVE_DRAWING_TOLERANCE * scene.diagonal()
    cands = hlr.candidates(scene, view, options, tolerance)
    if not cands:
        return []
    pairs = hlr.overlapping_pairs(hlr._boxes(cands), tolerance)
    splits = hlr.split_parameters(cands, pairs, hlr.COINCIDENT_LINES * tolerance)[0]
    pieces = hlr.classify(scene, view, cands, splits)
    out = []
    for c, s0, s1, visible in zip(pieces.candidate.tolist(), pieces.s0, pieces.s1, pieces.visible.tolist()):
        mid = cands.points_at(c, np.array([0.5 * (s0 + s1)]))[0]
        out.append((KINDS[cands.kind[c]], visible, mid))
    return out


def _on_face(face, point, tol) -> bool:
    dist = BRepExtrema_DistShapeShape(BRepBuilderAPI_MakeVertex(gp_Pnt(*point)).Vertex(), face)
    return dist.IsDone() and dist.Value() <= tol


def oracle_hit(rays: OccRays, point, toward_eye, start, graze, on_face_tol, silhouette):
    """Distance to the nearest occluding face (inf if none)."""
    it = rays.intersector
    it.Perform(gp_Lin(gp_Pnt(*point), gp_Dir(*toward_eye)), start, 1e300)
    if not it.IsDone():
        return np.inf
    hits = sorted((it.WParameter(i), i) for i in range(1, it.NbPnt() + 1))
    for w, i in hits:
        if silhouette and w < graze and _on_face(it.Face(i), point, on_face_tol):
            continue
        return w
    return np.inf


def disagreements(path, view_name):
    scene = importers.load(path, intersections=True)
    lo, hi = scene.bounding_box()
    view = View.named(view_name).with_origin(0.5 * (lo + hi))
    shape = compound([p.shape for p in parts_of(path)])
    rays = OccRays(shape)
    diag = diagonal(shape)
    found = []
    pieces = classified_pieces(scene, view)
    for kind, visible, mid in pieces:
        w = oracle_hit(rays, mid, -view.direction, START * diag, GRAZE * diag, 1e-5 * diag,
                       kind == "silhouette")
        if visible and w > TOL * diag and np.isfinite(w):
            found.append((kind, "we: visible, OCC: hidden", mid, w / diag))
        elif not visible and not np.isfinite(w):
            found.append((kind, "we: hidden, OCC: visible", mid, None))
    return pieces, found


# Measured on helper-t at 5b29fa2 (pieces disagreeing / classified): the pieces called
# hidden have a ray toward the eye meeting a face beyond the grazing allowance, where
# OCC's intersector finds none; not yet explained.
KNOWN = {
    ("eight_cyl.stp", "front"): "2/118 (2 silhouettes, at x = +-190): silhouette pieces called hidden, OCC: visible",
}


def _case(f, v):
    reason = KNOWN.get((f, v))
    marks = [pytest.mark.xfail(strict=True, reason=f"{f} {v}: {reason}")] if reason else []
    return pytest.param(f, v, marks=marks, id=f"{f}-{v}")


CASES = [_case(f, v) for f in FILES for v in VIEWS]


@pytest.mark.requires_shared_data
@pytest.mark.parametrize("name,view", CASES)
def test_pieces_agree_with_occ_rays(shared_data, name, view):
    path = shared_data / "step" / name
    pieces, found = disagreements(path, view)
    assert pieces, "nothing drawn"
    kinds = Counter((k, why) for k, why, _, _ in found)
    examples = [(k, why, np.round(m, 4).tolist(), w) for k, why, m, w in found[:3]]
    assert len(found) <= MAX_DISAGREEMENTS, \
        f"{len(found)} of {len(pieces)} pieces disagree with OCC: {dict(kinds)}; e.g. {examples}"


@pytest.mark.requires_shared_data
@pytest.mark.parametrize("view", ["top", "right"])
def test_hammond_visible_lines_agree_with_occ_hlr(shared_data, view):
    """kicad_Hammond top and right, drawn as `illustrate bench draw` draws them, against
    OCC's HLRBRep_Algo: every visible line within the bench's threshold of one of OCC's
    (both draw the same visible lines there). Ray clipping that dropped regions by the
    ray's t-interval (01d0722) lost a hit here and drew a hidden silhouette visible,
    0.024 and 0.036 of the diagonal from any OCC line; the ray tests passed."""
    from illustrator.bench.drawings import DISAGREEMENT, OCC_DEFLECTION, compare, load
    from illustrator.bench.occ_hlr import occ_hidden_lines
    from illustrator.drawing import draw

    loaded = load(shared_data / "step" / "kicad_Hammond_1551USB1_35x20.stp", lambda *_: None, view)
    drawing = draw(loaded.scene, View.named(view), hidden=True, smooth=True)
    occ = occ_hidden_lines(loaded.compound, drawing.lines.view, OCC_DEFLECTION * loaded.scene.diagonal())
    found = compare(drawing.lines.chains, occ.lines).found["visible"]
    assert found.max <= DISAGREEMENT, f"a visible line {found.max:.3g} of the diagonal from OCC's, at {found.where}"


@pytest.mark.requires_shared_data
def test_boxed_sphere_blend_crease_is_hidden(shared_data):
    """boxed_sphere iso, the edge between a cylinder fillet and a B-spline corner blend
    at drawing point (-0.20, -5.64): a crease of 0.2 to 4 degrees along it (OCC calls it
    C0), too shallow for the bench's arbiter (5 degrees), which finds no line there.
    OCC's HLR draws a stretch of it visible; its own intersector, shot from the edge
    toward the eye, meets the fillet's cylinder in front at 0.12 to 0.14 of the
    diagonal. Every piece of it must be drawn hidden, and the oracle must agree."""
    path = shared_data / "step" / "boxed_sphere.step"
    scene = importers.load(path, intersections=True)
    lo, hi = scene.bounding_box()
    view = View.named("iso").with_origin(0.5 * (lo + hi))
    rays = OccRays(compound([p.shape for p in parts_of(path)]))
    diag = diagonal(rays.shape)
    where = np.array([-0.20, -5.64])
    near = [(visible, mid) for kind, visible, mid in classified_pieces(scene, view)
            if kind == "edge" and np.hypot(*(view.project_points(mid[None])[0] - where)) < 0.03]
    assert near, "no edge piece near the crease"
    assert not any(visible for visible, _ in near), "a piece of the crease drawn visible"
    for _, mid in near:
        # The edge lies on both of its faces: hits on them close by are those, no occluder.
        w = oracle_hit(rays, mid, -view.direction, START * diag, GRAZE * diag, 1e-5 * diag, True)
        assert 0.1 * diag < w < np.inf, f"OCC's intersector finds the first face at {w / diag:.3g} of the diagonal"
