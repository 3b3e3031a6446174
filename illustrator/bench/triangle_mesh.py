"""Triangulations the rays bench casts rays at, with their vertex normals."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class TriangleMesh:
    """Vertices (k, 3), triangles (m, 3) of vertex indices wound counter-clockwise seen
    from outside, the face each triangle approximates (m,) in the reference's face
    numbering, and unit outward vertex normals (k, 3): interpolated over a triangle they
    give its shading normal."""

    vertices: np.ndarray
    triangles: np.ndarray
    face: np.ndarray
    normals: np.ndarray

    def __len__(self) -> int:
        return len(self.triangles)


def triangle_normals(vertices: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """(b - a) x (c - a) per triangle: outward, twice the area long."""
    a, b, c = (vertices[triangles[:, k]] for k in range(3))
    return np.cross(b - a, c - a)


def averaged_normals(vertices: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """At each vertex, the area-weighted mean of the normals of its triangles (zero for a
    vertex of zero-area triangles only)."""
    weighted = triangle_normals(vertices, triangles)
    normals = np.zeros_like(vertices)
    for k in range(3):
        np.add.at(normals, triangles[:, k], weighted)
    return normals


def _unit(v: np.ndarray) -> np.ndarray:
    length = np.linalg.norm(v, axis=1, keepdims=True)
    return np.divide(v, length, out=np.zeros_like(v), where=length > 0)


def piece_normals(vertices, triangles, surface_normals) -> np.ndarray:
    """Unit vertex normals of one face's piece: the surface's own normals where given and
    not zero (turned outward if the source has them the other way round), the averaged
    triangle normals elsewhere (a pole, a face without surface normals)."""
    averaged = averaged_normals(vertices, triangles)
    if surface_normals is None:
        return _unit(averaged)
    surface = _unit(np.asarray(surface_normals, dtype=np.float64))
    if np.einsum("ij,ij->", surface, averaged) < 0:
        surface = -surface
    given = np.linalg.norm(surface, axis=1) > 0
    return np.where(given[:, None], surface, _unit(averaged))


def mesh_of_pieces(pieces: list[tuple]) -> TriangleMesh:
    """One mesh of per-face pieces (vertices (k, 3), triangles (m, 3) indexing them, the
    face number, surface normals (k, 3) or None); no vertex is shared between pieces,
    so creases between faces stay sharp."""
    if not pieces:
        return TriangleMesh(np.zeros((0, 3)), np.zeros((0, 3), np.int32),
                            np.zeros(0, np.int32), np.zeros((0, 3)))
    offsets = np.cumsum([0] + [len(p[0]) for p in pieces[:-1]])
    vertices = np.concatenate([p[0] for p in pieces]).astype(np.float64)
    triangles = np.concatenate([p[1] + o for p, o in zip(pieces, offsets)]).astype(np.int32)
    face = np.concatenate([np.full(len(p[1]), p[2], dtype=np.int32) for p in pieces])
    normals = np.concatenate([piece_normals(*p[:2], p[3]) for p in pieces])
    return TriangleMesh(np.ascontiguousarray(vertices), np.ascontiguousarray(triangles),
                        face, np.ascontiguousarray(normals))
