"""Ray casting a triangulation with Embree, through the embreex binding (optional).

Embree works in single precision: the mesh and the ray origins are moved so that the
model's centre is at the origin before rounding, which keeps the rounding of depths near
1e-7 of the model's size, far below the coarsest triangulation's error and below the
finest one's. embreex's `run` traces on one thread (it holds the GIL).
"""

from __future__ import annotations

import numpy as np

from .ray_compare import Probe
from .triangle_mesh import TriangleMesh, triangle_normals

try:
    from embreex import mesh_construction, rtcore_scene
    MISSING = None
except ImportError as error:  # the `bench` extra is not installed
    mesh_construction = rtcore_scene = None
    MISSING = f"embreex not installed ({error})"

EMBREE_THREADS = 1


class EmbreeCaster:
    """One mesh in an Embree scene, the BVH built on construction."""

    def __init__(self, mesh: TriangleMesh, centre: np.ndarray):
        if MISSING:
            raise RuntimeError(MISSING)
        self.mesh = mesh
        self.centre = np.asarray(centre, dtype=np.float64)
        self.scene = rtcore_scene.EmbreeScene()
        vertices = np.ascontiguousarray(mesh.vertices - self.centre, dtype=np.float32)
        self._geometry = mesh_construction.TriangleMesh(self.scene, vertices, mesh.triangles)
        probe = np.zeros((1, 3), dtype=np.float32)
        self.scene.run(probe, probe + np.float32([0, 0, 1]))  # commits the scene: builds the BVH

    def rays(self, origins: np.ndarray, directions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Rays in the caster's single-precision frame (what `cast` takes)."""
        return (np.ascontiguousarray(origins - self.centre, dtype=np.float32),
                np.ascontiguousarray(directions, dtype=np.float32))

    def cast(self, origins32: np.ndarray, directions32: np.ndarray) -> dict:
        return self.scene.run(origins32, directions32, output=1)

    def probe(self, raw: dict) -> Probe:
        """Embree's answer as first hits: depth, face of the triangle, and the vertex
        normals interpolated at the hit (the triangle's own normal where they vanish)."""
        prim = raw["primID"].astype(np.int64)
        hit = prim >= 0
        t = np.where(hit, raw["tfar"].astype(np.float64), np.inf)
        face = np.where(hit, self.mesh.face[np.maximum(prim, 0)], -1)
        tri = self.mesh.triangles[np.maximum(prim, 0)]
        u = raw["u"].astype(np.float64)[:, None]
        v = raw["v"].astype(np.float64)[:, None]
        n = self.mesh.normals
        normal = (1.0 - u - v) * n[tri[:, 0]] + u * n[tri[:, 1]] + v * n[tri[:, 2]]
        flat = triangle_normals(self.mesh.vertices, tri)
        length = np.linalg.norm(normal, axis=1, keepdims=True)
        normal = np.where(length > 0, normal, flat)
        normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), np.finfo(float).tiny)
        normal[~hit] = 0.0
        return Probe(t, face, normal)
