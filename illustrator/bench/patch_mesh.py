"""Triangulations of an untrimmed patch scene (a Bezier patch file such as the teapot)
by uniform sampling: each patch evaluated on a (steps + 1)^2 grid of its [0, 1]^2
domain, each grid cell split into two triangles; the vertex normals are the patch's own
(du x dv), averaged triangle normals only where those vanish (the lid's pole)."""

from __future__ import annotations

import numpy as np

from ..bernstein import basis
from ..scene import Scene
from .triangle_mesh import TriangleMesh, mesh_of_pieces

# A du x dv shorter than this fraction of the patch's longest counts as none: at a
# collapsed edge (a pole) it is rounding noise of no direction.
DEGENERATE_NORMAL = 1e-9


def bernstein_derivative_matrix(degree: int, s: np.ndarray) -> np.ndarray:
    """d/ds B_i^degree(s): degree (B_{i-1}^{degree-1} - B_i^{degree-1})."""
    if degree == 0:
        return np.zeros((len(s), 1))
    lower = np.pad(basis(degree - 1, s), ((0, 0), (1, 1)))
    return degree * (lower[:, :-1] - lower[:, 1:])


def sample_patch(control_points: np.ndarray, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """Points and du x dv normals (not unit), each (steps + 1, steps + 1, 3), of a
    rational patch on a uniform grid, indexed [u step, v step]."""
    s = np.linspace(0.0, 1.0, steps + 1)
    m, n = control_points.shape[0] - 1, control_points.shape[1] - 1
    bu, bv = basis(m, s), basis(n, s)
    du, dv = bernstein_derivative_matrix(m, s), bernstein_derivative_matrix(n, s)
    h = np.einsum("ai,ijc,bj->abc", bu, control_points, bv)
    hu = np.einsum("ai,ijc,bj->abc", du, control_points, bv)
    hv = np.einsum("ai,ijc,bj->abc", bu, control_points, dv)
    w = h[..., 3:]
    # w^2 times the derivatives of the Cartesian point: the same directions.
    su = hu[..., :3] * w - h[..., :3] * hu[..., 3:]
    sv = hv[..., :3] * w - h[..., :3] * hv[..., 3:]
    return h[..., :3] / w, np.cross(su, sv)


def grid_triangles(steps: int, reversed_: bool) -> np.ndarray:
    """Two triangles per cell of a (steps + 1)^2 vertex grid, wound so that their normal
    is the patch's du x dv (or its opposite for a reversed face)."""
    index = np.arange((steps + 1) ** 2).reshape(steps + 1, steps + 1)
    p00, p10 = index[:-1, :-1].ravel(), index[1:, :-1].ravel()
    p11, p01 = index[1:, 1:].ravel(), index[:-1, 1:].ravel()
    triangles = np.concatenate([np.stack([p00, p10, p11], 1), np.stack([p00, p11, p01], 1)])
    return triangles[:, ::-1] if reversed_ else triangles


def triangulate_patches(scene: Scene, steps: int) -> TriangleMesh:
    """The scene's patches sampled `steps` x `steps` cells each (trims are not applied:
    for patch files, whose faces are whole patches)."""
    pieces = []
    for f_index, face in enumerate(scene.faces):
        triangles = grid_triangles(steps, face.reversed)
        for patch in face.patches:
            points, normals = sample_patch(patch.control_points, steps)
            length = np.linalg.norm(normals, axis=-1)
            normals[length <= DEGENERATE_NORMAL * length.max()] = 0.0
            pieces.append((points.reshape(-1, 3), triangles, f_index, normals.reshape(-1, 3)))
    return mesh_of_pieces(pieces)
