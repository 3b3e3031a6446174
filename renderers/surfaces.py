"""What each surface of a scene looks like, as arrays a batch of hits indexes: surface
ids 0 .. F-1 are the scene's faces, F the metaballs, F + 1 the ground plane.

A face's colour is its own (CAD files colour faces), else its body's, else the body's
place in the palette; mirrors and glass default to clear. Everything is linear RGB.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from illustrator.materials import Finish, Material
from illustrator.scene import Body, Scene
from illustrator.stage import Ground

from .color import CLEAR, PALETTE, to_linear

FINISH_CODES = {Finish.DIFFUSE: 0, Finish.MIRROR: 1, Finish.GLASS: 2}
DIFFUSE, MIRROR, GLASS = (FINISH_CODES[f] for f in (Finish.DIFFUSE, Finish.MIRROR, Finish.GLASS))


@dataclass(frozen=True)
class Surfaces:
    color: np.ndarray  # (S, 3) linear
    finish: np.ndarray  # (S,) FINISH_CODES
    ior: np.ndarray  # (S,)
    specular: np.ndarray  # (S,) highlight weight
    shininess: np.ndarray  # (S,) Blinn exponent
    body: np.ndarray  # (S,) body index (-1: the ground)
    metaballs: int  # surface id of the metaballs
    ground: int  # surface id of the ground

    @property
    def has_glass(self) -> bool:
        return bool(np.any(self.finish == GLASS))


def _body(scene: Scene, index: int) -> Body:
    return scene.bodies[index] if 0 <= index < len(scene.bodies) else Body()


def _look(body: Body, index: int, face_color=None) -> tuple[tuple, Material]:
    material = body.material or Material()
    default = PALETTE[index % len(PALETTE)] if material.finish is Finish.DIFFUSE else CLEAR
    return face_color or body.color or default, material


def surfaces(scene: Scene, ground: Ground | None) -> Surfaces:
    looks, bodies = [], []
    for face in scene.faces:
        looks.append(_look(_body(scene, face.body), face.body, face.color))
        bodies.append(face.body)
    balls_body = scene.metaballs.body if scene.metaballs is not None else -1
    looks.append(_look(_body(scene, balls_body), max(balls_body, 0)))
    bodies.append(balls_body)
    g = ground or Ground()
    looks.append((g.color, g.material))
    bodies.append(-1)
    highlights = np.array([m.highlight for _, m in looks], dtype=np.float64)
    return Surfaces(
        color=to_linear(np.array([c for c, _ in looks], dtype=np.float64)),
        finish=np.array([FINISH_CODES[m.finish] for _, m in looks], dtype=np.int8),
        ior=np.array([m.ior for _, m in looks], dtype=np.float64),
        specular=highlights[:, 0], shininess=highlights[:, 1],
        body=np.array(bodies, dtype=np.int32),
        metaballs=len(scene.faces), ground=len(scene.faces) + 1)
