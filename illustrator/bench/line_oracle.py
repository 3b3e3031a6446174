"""Is there a line at this drawing point? An arbiter for disagreements, independent of
both drawings: OpenCASCADE's ray/shape intersector (IntCurvesFace_ShapeIntersector)
shoots two rays along the view, a small step to either side of the point across the
line, and compares what they meet, surface by surface in depth order.

A line (edge, silhouette or crease) separates the two rays wherever the surfaces they
meet stop being one smooth surface: a different number of surfaces, a depth the two
hits' surface does not predict (their mean tangent plane, from one ray to the other),
normals apart by more than a few degrees, or another body (where
two parts' faces lie flush, the edge of one on the face of the other is a line of the
assembly). The first rank where
the two disagree says what is there: rank 0 (the first surface along the view) a visible
line, a deeper rank a hidden one, no rank no line at all.
"""

from __future__ import annotations

import math

import numpy as np

from illustrator.view import View

# Step to either side of the point, and the depth mismatch that counts as a jump,
# as fractions of the drawing's diagonal; normals farther apart than CREASE_DEGREES
# make a crease.
SIDE_STEP = 5e-5
DEPTH_JUMP = 5e-5
CREASE_DEGREES = 5.0

# Hits of one ray closer than this (fraction of the diagonal) are one surface (two
# bodies' coincident faces, a ray through a shared edge).
SAME_HIT = 1e-7

VISIBLE, HIDDEN, NONE = "visible", "hidden", "none"


class Arbiter:
    """Rays through one shape in one view."""

    def __init__(self, shape, view: View, diagonal: float):
        from OCP.IntCurvesFace import IntCurvesFace_ShapeIntersector

        from OCP.TopAbs import TopAbs_FACE, TopAbs_SOLID
        from OCP.TopExp import TopExp_Explorer

        self.view, self.diagonal = view, diagonal
        self.intersector = IntCurvesFace_ShapeIntersector()
        self.intersector.Load(shape, SAME_HIT * diagonal)
        # The body of each face, by the face's hash (its TShape and location).
        self.body_of = {}
        solids = TopExp_Explorer(shape, TopAbs_SOLID)
        body = 0
        while solids.More():
            faces = TopExp_Explorer(solids.Current(), TopAbs_FACE)
            while faces.More():
                self.body_of[hash(faces.Current())] = body
                faces.Next()
            body += 1
            solids.Next()

    def hits(self, point2: np.ndarray) -> list[tuple[float, np.ndarray, np.ndarray, frozenset]]:
        """(depth, point, unit normal, bodies) of every surface the view's ray through the
        drawing point meets, nearest the eye first; hits at one depth are one, of all
        their bodies."""
        from OCP.BRepAdaptor import BRepAdaptor_Surface
        from OCP.gp import gp_Dir, gp_Lin, gp_Pnt, gp_Vec

        v = self.view
        start = v.origin + point2[0] * v.right + point2[1] * v.up
        self.intersector.Perform(gp_Lin(gp_Pnt(*start), gp_Dir(*v.direction)), -math.inf, math.inf)
        found = []
        for i in range(1, self.intersector.NbPnt() + 1):
            face = self.intersector.Face(i)
            surface = BRepAdaptor_Surface(face)
            p, du, dv = gp_Pnt(), gp_Vec(), gp_Vec()
            surface.D1(self.intersector.UParameter(i), self.intersector.VParameter(i), p, du, dv)
            n = np.cross([du.X(), du.Y(), du.Z()], [dv.X(), dv.Y(), dv.Z()])
            length = np.linalg.norm(n)
            found.append((self.intersector.WParameter(i), np.array([p.X(), p.Y(), p.Z()]),
                          n / length if length > 0 else n,
                          frozenset([self.body_of.get(hash(face), -1)])))
        found.sort(key=lambda h: h[0])
        merged = []
        for h in found:
            if merged and h[0] - merged[-1][0] <= SAME_HIT * self.diagonal:
                merged[-1] = (*merged[-1][:3], merged[-1][3] | h[3])
            else:
                merged.append(h)
        return merged

    def _continues(self, a, b) -> bool:
        """Whether hits a and b (of the two rays) lie on one smooth surface."""
        (ta, pa, na, bodies_a), (tb, pb, nb, bodies_b) = a, b
        if bodies_a != bodies_b:
            return False
        if abs(float(np.dot(na, nb))) < math.cos(math.radians(CREASE_DEGREES)):
            return False
        d = self.view.direction
        # The two hits' mean tangent plane: where b's ray meets it, from a (b's start is
        # a's shifted across the line), is third-order accurate in the step, where one
        # hit's own plane is second-order; a surface seen at a grazing angle (near its
        # outline) curves fast in depth, and a single plane takes that for a jump.
        mean = na + nb if float(np.dot(na, nb)) >= 0.0 else na - nb
        mean = mean / np.linalg.norm(mean)
        facing = float(np.dot(mean, d))
        if abs(facing) < 1e-12:
            return False  # a grazing hit: the ray runs along a silhouette
        shift = (pb - tb * d) - (pa - ta * d)
        predicted = ta - float(np.dot(mean, shift)) / facing
        return abs(predicted - tb) <= DEPTH_JUMP * self.diagonal

    def line_at(self, point2, across2) -> str:
        """VISIBLE, HIDDEN or NONE: what separates the two sides of the drawing point,
        `across2` a unit vector across the line in the drawing."""
        step = SIDE_STEP * self.diagonal * np.asarray(across2, dtype=float)
        left, right = self.hits(np.asarray(point2) - step), self.hits(np.asarray(point2) + step)
        for rank in range(max(len(left), len(right))):
            if rank >= len(left) or rank >= len(right) or not self._continues(left[rank], right[rank]):
                return VISIBLE if rank == 0 else HIDDEN
        return NONE


def across(vertices: np.ndarray, has_next: np.ndarray, point2) -> np.ndarray:
    """Unit normal in the drawing, at its vertex nearest the point, of the densified
    polylines (vertices, and whether each one runs on to the next)."""
    k = int(np.argmin(np.linalg.norm(vertices - np.asarray(point2), axis=1)))
    lo = k - 1 if k > 0 and has_next[k - 1] else k
    hi = k + 1 if has_next[k] else k
    tangent = vertices[hi] - vertices[lo]
    norm = np.linalg.norm(tangent)
    if norm == 0:
        return np.array([1.0, 0.0])
    return np.array([-tangent[1], tangent[0]]) / norm
