"""Small scenes for the plate tests: spheres of exact rational patches (OCC's sphere
converted by our importer) and flat bilinear patches, placed and coloured by hand."""

from __future__ import annotations

import copy

import cadquery as cq
import numpy as np

import importers
from illustrator.materials import Material
from illustrator.scene import Body, Face, ParameterMap, Patch, Scene

_SPHERE = None


def sphere(center=(0.0, 0.0, 0.0), radius: float = 1.0, body: int = 0) -> list[Face]:
    """The faces of a sphere of exact rational patches."""
    global _SPHERE
    if _SPHERE is None:
        _SPHERE = importers.load(cq.Workplane().sphere(1.0))
    faces = copy.deepcopy(_SPHERE.faces)
    c = np.asarray(center, dtype=np.float64)
    for face in faces:
        face.body = body
        for patch in face.patches:
            h = patch.control_points
            h[..., :3] = radius * h[..., :3] + c * h[..., 3:]
    return faces


def rectangle(corner, edge_u, edge_v, body: int) -> Face:
    """A flat parallelogram as one bilinear patch (its normal edge_u x edge_v)."""
    o, a, b = (np.asarray(x, dtype=np.float64) for x in (corner, edge_u, edge_v))
    points = np.array([[o, o + b], [o + a, o + a + b]])
    net = np.concatenate([points, np.ones((2, 2, 1))], axis=-1)
    return Face([Patch(net, ParameterMap(0.0, 1.0), ParameterMap(0.0, 1.0))], [], "plane", body)


def scene(faces: list[Face], bodies: list[tuple]) -> Scene:
    """A scene of the faces; bodies as (colour, material or None)."""
    return Scene(faces=faces, bodies=[Body(f"body {k}", c, m) for k, (c, m) in enumerate(bodies)])


def lambert_sphere(color=(0.8, 0.6, 0.4)) -> Scene:
    """A unit sphere at the origin, no highlight."""
    return scene(sphere(), [(color, Material(specular=0.0))])
