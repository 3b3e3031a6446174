"""Which faces of two bodies can cross: the face pairs a section of the bodies needs.

Two bodies' surfaces meet only where a face of one meets a face of the other, so their
section is the union of the sections of the face pairs whose boxes overlap: OCC's box
of each face, and the boxes of the face's patches in the Scene, which follow a curved
or slanted face much closer (the control points' boxes contain the patches). In an
assembly most of those pairs only touch (a part resting on another, a bolt in its hole),
and the touching pairs are the ones OCC's section is slow on: faces on one surface,
compared at every point, and B-spline copies of planes and cylinders, marched. The
surfaces alone decide most of them, with no section (`distance` is how far apart two
surfaces may be and still count as one: the contact distance of occ_contact.py):

- coincident: both faces lie on one plane, cylinder, cone, sphere or torus; what they
  have in common is a region of that surface bounded by their edges;
- apart: one face lies beyond `distance` on one side of the other's plane or sphere,
  or the two are coaxial cylinders (concentric spheres) of different radii;
- touching along an edge: a face on a plane, cylinder or cone lies on one side of the
  other face's plane and crosses that plane at an angle wherever it meets it, so every
  point the two have in common is on its boundary;
- cut along an edge: the face's surface cuts the plane face's plane in a circle or
  lines that meet the plane face only on its edges (occ_plane_cuts.py).

None of these has a point in common that is not on a model edge (within `distance`),
which is exactly what occ_contact leaves out of a section: leaving them out of the
section computes the same curves. B-spline and swept faces are recognised as analytic
surfaces (GeomConvert_SurfToAnaSurf), as exporters often write planes and cylinders so.
"""

from __future__ import annotations

import math

import numpy as np
from OCP.Bnd import Bnd_Box
from OCP.BRep import BRep_Tool
from OCP.BRepAdaptor import BRepAdaptor_Surface
from OCP.BRepBndLib import BRepBndLib
from OCP.GeomAbs import GeomAbs_SurfaceType as S
from OCP.GeomAdaptor import GeomAdaptor_Surface
from OCP.GeomConvert import GeomConvert_SurfToAnaSurf
from OCP.TopAbs import TopAbs_FACE
from OCP.TopExp import TopExp
from OCP.TopoDS import TopoDS
from OCP.TopTools import TopTools_IndexedMapOfShape

from .occ_plane_cuts import meets_only_edges, plane_cut, plane_edges
from .vectors import cross, dot, norm, scaled, sub, xyz

ELEMENTARY = (S.GeomAbs_Plane, S.GeomAbs_Cylinder, S.GeomAbs_Cone, S.GeomAbs_Sphere, S.GeomAbs_Torus)
CONVERTIBLE = (S.GeomAbs_BSplineSurface, S.GeomAbs_BezierSurface, S.GeomAbs_SurfaceOfRevolution,
               S.GeomAbs_SurfaceOfExtrusion)

# The contact distance is shared out among the approximations a decision rests on, so
# that together they stay within it: a B-spline face is taken for an elementary surface
# within this fraction of it (a plane cut may double that where the surface meets the
# plane at 30 degrees, the shallowest occ_plane_cuts accepts), and an axis may lean
# from normal or parallel by as much as moves the surface by this fraction over the
# faces' common box.
RECOGNITION_SHARE = 0.125
LEAN_SHARE = 0.125

# Patch boxes are compared in blocks of at most this many box pairs (numpy memory).
BOX_BLOCK = 1 << 20

# A face that touches a plane only along its edges must cross the plane there at an
# angle; the face may dip below the plane (box gaps, face tolerances) by at most this
# fraction of distance * sin(angle), so that a point where it meets the plane lies within
# `distance` of its boundary with a margin for the surface's curvature over that length.
DIP_FRACTION = 0.5


class BodyFaces:
    """One body's faces (TopExp.MapShapes order, as in the Scene) with their boxes and
    their patches' boxes, and, on demand, each face's surface as an elementary one where
    it is one, and a plane face's edges."""

    def __init__(self, shape, scene_faces: list, distance: float):
        faces = TopTools_IndexedMapOfShape()
        TopExp.MapShapes_s(shape, TopAbs_FACE, faces)
        self.distance = distance
        self.faces = [TopoDS.Face_s(faces.FindKey(k)) for k in range(1, faces.Extent() + 1)]
        self.boxes = []
        for face in self.faces:
            box = Bnd_Box()
            BRepBndLib.Add_s(face, box, False)
            self.boxes.append(box)
        self.patch_lo, self.patch_hi, self.patch_face = patch_boxes(scene_faces, distance)
        self.patch_start = np.searchsorted(self.patch_face, np.arange(len(self.faces) + 1))
        self.patch_points = [h[:, :3] / h[:, 3:] for h in
                             (p.control_points.reshape(-1, 4) for f in scene_faces for p in f.patches)]
        self._surfaces: dict[int, object] = {}
        self._edges: dict[int, list] = {}

    def surface(self, k: int):
        """The face's surface as an adaptor of elementary type, or None."""
        if k not in self._surfaces:
            self._surfaces[k] = elementary_surface(self.faces[k], RECOGNITION_SHARE * self.distance)
        return self._surfaces[k]

    def edges(self, k: int):
        """A plane face's edges as occ_plane_cuts sees them."""
        if k not in self._edges:
            self._edges[k] = plane_edges(self.faces[k], self.distance)
        return self._edges[k]


def elementary_surface(face, within: float):
    """The face's surface as an elementary surface (adaptor) within `within`, or None."""
    adaptor = BRepAdaptor_Surface(face, False)
    if adaptor.GetType() in ELEMENTARY:
        return adaptor
    if adaptor.GetType() not in CONVERTIBLE:
        return None
    converter = GeomConvert_SurfToAnaSurf(BRep_Tool.Surface_s(face))
    converted = converter.ConvertToAnalytical(within)
    if converted is None or converter.Gap() > within:
        return None
    adaptor = GeomAdaptor_Surface(converted)
    return adaptor if adaptor.GetType() in ELEMENTARY else None


def patch_boxes(scene_faces: list, distance: float):
    """Boxes (lo, hi: (P, 3)) of every patch of the faces, each grown by `distance`
    and its face's conversion error, and the face of each (P,)."""
    lo, hi, face = [], [], []
    for k, f in enumerate(scene_faces):
        margin = distance + f.conversion_error
        for patch in f.patches:
            h = patch.control_points.reshape(-1, 4)
            points = h[:, :3] / h[:, 3:]
            lo.append(points.min(axis=0) - margin)
            hi.append(points.max(axis=0) + margin)
            face.append(k)
    if not face:
        return np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0, dtype=np.int64)
    return np.array(lo), np.array(hi), np.array(face, dtype=np.int64)


def patch_face_pairs(a: BodyFaces, b: BodyFaces) -> set[tuple[int, int]]:
    """The pairs (face of a, face of b) with a patch box of each that overlap."""
    keep_a = _inside(a.patch_lo, a.patch_hi, b.patch_lo.min(axis=0, initial=np.inf),
                     b.patch_hi.max(axis=0, initial=-np.inf))
    keep_b = _inside(b.patch_lo, b.patch_hi, a.patch_lo.min(axis=0, initial=np.inf),
                     a.patch_hi.max(axis=0, initial=-np.inf))
    lo_a, hi_a, face_a = a.patch_lo[keep_a], a.patch_hi[keep_a], a.patch_face[keep_a]
    lo_b, hi_b, face_b = b.patch_lo[keep_b], b.patch_hi[keep_b], b.patch_face[keep_b]
    pairs = set()
    step = max(1, BOX_BLOCK // max(1, len(lo_b)))
    for start in range(0, len(lo_a), step):
        block = slice(start, start + step)
        meet = ((lo_a[block, None] <= hi_b[None]) & (lo_b[None] <= hi_a[block, None])).all(axis=-1)
        i, j = np.nonzero(meet)
        pairs.update(zip(face_a[block][i].tolist(), face_b[j].tolist()))
    return pairs


def _inside(lo, hi, box_lo, box_hi) -> np.ndarray:
    """Which boxes (lo, hi) overlap the box [box_lo, box_hi]."""
    return ((lo <= box_hi) & (hi >= box_lo)).all(axis=-1)


def crossing_face_pairs(a: BodyFaces, b: BodyFaces) -> list[tuple[int, int]]:
    """The pairs (face of a, face of b) whose boxes overlap and whose surfaces may have a
    point in common away from their edges."""
    return [(i, j) for i, j in sorted(patch_face_pairs(a, b))
            if not a.boxes[i].IsOut(b.boxes[j]) and not only_touch(a, i, b, j)]


def only_touch(a: BodyFaces, i: int, b: BodyFaces, j: int) -> bool:
    """Can faces a[i] and b[j] meet only on their edges (or not at all)?"""
    sa, sb = a.surface(i), b.surface(j)
    if sa is None and sb is None:
        return False
    distance = a.distance
    centre, extent, window = overlap(a.boxes[i], b.boxes[j], distance)
    slope = LEAN_SHARE * distance / max(extent, distance)
    if sa is not None and sb is not None and same_or_apart(sa, sb, distance, centre, slope):
        return True
    for own, own_faces, k, other, other_faces, m in ((sa, a, i, sb, b, j), (sb, b, j, sa, a, i)):
        if own is None:
            continue
        if own.GetType() == S.GeomAbs_Sphere and beyond_sphere(own.Sphere(), other_faces.boxes[m], distance):
            return True
        if own.GetType() != S.GeomAbs_Plane:
            continue
        plane = own.Plane()
        lo, hi = height_range(other_faces, m, plane, own_faces.boxes[k], 2.0 * distance)
        if lo > distance or hi < -distance:
            return True
        sine = crossing_sine(plane, other)
        dip = DIP_FRACTION * distance * sine
        if sine > 0 and (lo >= -dip or hi <= dip):
            return True
        if other is not None:
            cut = plane_cut(plane, other, distance, slope)
            if cut is not None and meets_only_edges(own_faces.faces[k], plane, own_faces.edges(k),
                                                    cut, distance, window):
                return True
    return False


def overlap(box_a: Bnd_Box, box_b: Bnd_Box, margin: float):
    """Centre and diagonal of the common part of two overlapping boxes, the region over
    which two surfaces are compared, and that part grown by `margin` as (lo, hi)."""
    a, b = box_a.Get(), box_b.Get()
    lo = [max(a[k], b[k]) for k in range(3)]
    hi = [min(a[k + 3], b[k + 3]) for k in range(3)]
    window = (tuple(v - margin for v in lo), tuple(v + margin for v in hi))
    return tuple((l + h) / 2 for l, h in zip(lo, hi)), math.dist(lo, hi), window


def same_or_apart(sa, sb, distance: float, centre, slope: float) -> bool:
    """Are the two elementary surfaces one surface within `distance` near `centre`, or
    do they have no point in common (coaxial cylinders, concentric spheres of different
    radii)? Axes count as parallel up to `slope`."""
    kind = sa.GetType()
    if kind != sb.GetType():
        return apart(sa, sb, distance, centre) or apart(sb, sa, distance, centre)
    if kind == S.GeomAbs_Plane:
        p, q = sa.Plane(), sb.Plane()
        n, m = xyz(p.Axis().Direction()), xyz(q.Axis().Direction())
        on_q = sub(centre, scaled(m, dot(m, sub(centre, xyz(q.Location())))))
        return norm(cross(n, m)) <= slope and abs(dot(n, sub(on_q, xyz(p.Location())))) <= distance
    if kind == S.GeomAbs_Cylinder:
        # Coaxial: of one radius they are one surface, else apart. Parallel: apart
        # unless the circles of their cross-section meet.
        p, q = sa.Cylinder(), sb.Cylinder()
        if norm(cross(xyz(p.Axis().Direction()), xyz(q.Axis().Direction()))) > slope:
            return False
        gap = math.dist(_on_axis(centre, p.Axis()), _on_axis(centre, q.Axis()))
        return (gap <= distance or gap > p.Radius() + q.Radius() + distance
                or gap < abs(p.Radius() - q.Radius()) - distance)
    if kind == S.GeomAbs_Cone:
        p, q = sa.Cone(), sb.Cone()
        return (same_axis(p.Axis(), q.Axis(), centre, slope, distance)
                and math.dist(xyz(p.Apex()), xyz(q.Apex())) <= distance
                and abs(abs(p.SemiAngle()) - abs(q.SemiAngle())) <= slope)
    if kind == S.GeomAbs_Sphere:
        # Concentric: of one radius they are one surface, else apart.
        return math.dist(xyz(sa.Sphere().Location()), xyz(sb.Sphere().Location())) <= distance
    if kind == S.GeomAbs_Torus:
        p, q = sa.Torus(), sb.Torus()
        return (same_axis(p.Axis(), q.Axis(), centre, slope, distance)
                and math.dist(xyz(p.Location()), xyz(q.Location())) <= distance
                and abs(p.MajorRadius() - q.MajorRadius()) <= distance
                and abs(p.MinorRadius() - q.MinorRadius()) <= distance)
    return False


def apart(sa, sb, distance: float, centre) -> bool:
    """Do a sphere `sa` and a cylinder `sb` (elementary adaptors) keep more than
    `distance` apart?"""
    if sa.GetType() != S.GeomAbs_Sphere or sb.GetType() != S.GeomAbs_Cylinder:
        return False
    sphere, cylinder = sa.Sphere(), sb.Cylinder()
    c = xyz(sphere.Location())
    gap = math.dist(c, _on_axis(c, cylinder.Axis()))
    return (gap - cylinder.Radius() > sphere.Radius() + distance
            or gap + sphere.Radius() < cylinder.Radius() - distance)


def _on_axis(point, axis):
    """The foot of `point` on the line of the gp_Ax1."""
    d, o = xyz(axis.Direction()), xyz(axis.Location())
    return tuple(o[k] + dot(sub(point, o), d) * d[k] for k in range(3))


def same_axis(p, q, centre, slope: float, distance: float) -> bool:
    """Do the axes (gp_Ax1) run within `distance` of each other near `centre`?"""
    if norm(cross(xyz(p.Direction()), xyz(q.Direction()))) > slope:
        return False
    return math.dist(_on_axis(centre, p), _on_axis(centre, q)) <= distance


def beyond_sphere(sphere, box: Bnd_Box, distance: float) -> bool:
    """Does the box lie wholly outside the sphere (gp_Sphere), or wholly inside it,
    clear by `distance`?"""
    c, r = xyz(sphere.Location()), sphere.Radius()
    x0, y0, z0, x1, y1, z1 = box.Get()
    lo, hi = (x0, y0, z0), (x1, y1, z1)
    near = math.sqrt(sum(max(lo[k] - c[k], 0.0, c[k] - hi[k]) ** 2 for k in range(3)))
    far = math.sqrt(sum(max(c[k] - lo[k], hi[k] - c[k]) ** 2 for k in range(3)))
    return near > r + distance or far < r - distance


def height_range(faces: BodyFaces, k: int, plane, near: Bnd_Box, margin: float) -> tuple[float, float]:
    """Lowest and highest signed distance from the plane (gp_Pln) of the control points
    of face k's patches whose boxes come within `margin` of the box `near` (the plane
    face's): the part of face k that can meet the plane face, and any point within
    `margin` of it, lies within those heights (the convex hull of a patch's control
    points contains it); (inf, -inf) if no patch comes near."""
    n, origin = np.array(xyz(plane.Axis().Direction())), np.array(xyz(plane.Location()))
    x0, y0, z0, x1, y1, z1 = near.Get()
    lo, hi = math.inf, -math.inf
    for p in range(faces.patch_start[k], faces.patch_start[k + 1]):
        patch_lo, patch_hi = faces.patch_lo[p], faces.patch_hi[p]
        if (patch_lo[0] > x1 + margin or patch_lo[1] > y1 + margin or patch_lo[2] > z1 + margin
                or patch_hi[0] < x0 - margin or patch_hi[1] < y0 - margin or patch_hi[2] < z0 - margin):
            continue
        heights = (faces.patch_points[p] - origin) @ n
        lo, hi = min(lo, float(heights.min())), max(hi, float(heights.max()))
    return lo, hi


def crossing_sine(plane, surface) -> float:
    """The least sine of the angle at which the surface (an adaptor, or None) can cross
    the plane: 0 where it can touch it tangentially (spheres, tori, unknown surfaces,
    a plane parallel to it, a cylinder or cone lying on it)."""
    if surface is None:
        return 0.0
    n = xyz(plane.Axis().Direction())
    kind = surface.GetType()
    if kind == S.GeomAbs_Plane:
        return norm(cross(n, xyz(surface.Plane().Axis().Direction())))
    if kind == S.GeomAbs_Cylinder:
        # Its normals are all perpendicular to the axis.
        return abs(dot(n, xyz(surface.Cylinder().Axis().Direction())))
    if kind == S.GeomAbs_Cone:
        # Its normals make the angle pi/2 - |semi-angle| with the axis.
        cone = surface.Cone()
        tilt = math.acos(min(1.0, abs(dot(n, xyz(cone.Axis().Direction())))))
        return abs(math.sin(tilt - (math.pi / 2 - abs(cone.SemiAngle()))))
    return 0.0
