"""POV-Ray scene files (.pov) written from our Scenes, for `illustrate bench plate`: the
same camera, lights and colours as our plate, so that the two images lie on each other
pixel for pixel.

- Camera: POV-Ray 3.7 sends the ray of pixel (i, j) through its centre, at screen
  coordinates x0 = (i + 0.5) / W - 0.5, y0 = 0.5 - (j + 0.5) / H, from
  `location + x0 right + y0 up` along `direction` (orthographic) or from `location`
  along `direction + x0 right + y0 up` (perspective). Our Camera (renderers/camera.py)
  casts the same rays when `right` and `up` are the view's unit vectors times the
  image's width and height (model units for orthographic, the plane at distance 1 for
  perspective) and `location` is where our ray through the image's centre starts.
  The vectors are given as they are (no look_at), so POV-Ray's left-handedness does not
  mirror anything.
- Patches: `bicubic_patch { type 1 }`, which POV-Ray subdivides into triangles when it
  parses the scene (BICUBIC_STEPS levels, as its own teapot example). POV-Ray takes
  polynomial bicubic patches only: rational, other-degree and trimmed ones are refused.
- Metaballs: `blob` (POV-Ray's field q (1 - r^2/R^2)^2: a different, fuller surface
  from the same centres, radii, strengths and threshold) or an `isosurface` of
  T - sum q C(r^2/R^2) with Wyvill's C, our surface exactly, found by POV-Ray's own
  root finder.
- Lights: a directional light becomes a `parallel` light far back along its direction;
  a point light fades with `fade_power 2` at `fade_distance` its distance from the
  model's centre (POV-Ray's 2 / (1 + (d/f)^2), ours (f/d)^2: equal there). A light
  without shadows is `shadowless`.
- Shading: Lambert with ambient and a Blinn-like highlight, `finish { ambient A diffuse 1
  specular w roughness 1/exponent }`, colours linear (`assumed_gamma 1`); the image is
  written with sRGB encoding (FILE_GAMMA) as ours is. Mirrors and glass are refused:
  the bench compares diffuse scenes.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from illustrator.lights import Light, LightKind
from illustrator.rays import needs_trimming
from illustrator.scene import Metaballs, Scene
from renderers.camera import Camera
from renderers.surfaces import DIFFUSE, Surfaces

# Subdivision levels of a bicubic patch (2^5 = 32 steps a side) and the flatness that
# ends it sooner: the values of POV-Ray's teapot example (teapot.inc).
BICUBIC_STEPS = 5
BICUBIC_FLATNESS = 1e-4

# A patch whose weights agree to this relative tolerance is polynomial (a constant
# weight divides out); POV-Ray has no rational patches.
WEIGHT_TOLERANCE = 1e-12

# The isosurface's root accuracy, as a fraction of the scene's diagonal: far below a
# pixel of any plate (16384 pixels a side span about 6e-5 of the diagonal).
ISOSURFACE_ACCURACY = 1e-6

# POV-Ray's isosurface steps by the largest slope of its function (max_gradient); the
# bound from the balls' largest slopes is exact, this margin keeps rounding from
# making it an underestimate (which would miss roots).
GRADIENT_MARGIN = 1.01

# Parallel lights stand this many diagonals back from the model's centre: behind
# everything that could shadow, as POV-Ray wants of a parallel light's location.
PARALLEL_LIGHT_DIAGONALS = 100.0

# POV-Ray's encoding of the written image: sRGB, as renderers/color.py encodes ours.
FILE_GAMMA = "File_Gamma=sRGB"

# Wyvill's field in x = r^2 / R^2 (C(x) = (1 - x)^2 (1 - 4x/9) for x <= 1, 0 beyond),
# as a POV-Ray function: select(a, b, c) is b where a < 0, else c.
_WYVILL = "#declare Wyvill = function(s) { select(s - 1, (1 - s) * (1 - s) * (1 - 4 * s / 9), 0) }"


class BallShape(enum.Enum):
    BLOB = "blob"
    ISOSURFACE = "isosurface"


class UnsupportedScene(ValueError):
    """A scene POV-Ray cannot be given as it is (rational or trimmed patches, mirrors)."""


@dataclass(frozen=True)
class Look:
    """Everything of a plate's look beside the geometry."""

    surfaces: Surfaces
    lights: tuple[Light, ...]
    ambient: float
    shadows: bool
    background: np.ndarray  # linear RGB, plain
    centre: np.ndarray  # where a point light's intensity is as stated


def _vec(v) -> str:
    return "<" + ", ".join(f"{float(c):.17g}" for c in v) + ">"


def _camera(camera: Camera) -> str:
    v = camera.view
    span_x, span_y = camera.width * camera.pixel, camera.height * camera.pixel
    if camera.perspective:
        kind, location = "perspective", camera.eye
    else:
        kind = "orthographic"
        location = (v.origin - camera.start * v.direction + camera.centre[0] * v.right
                    + camera.centre[1] * v.up)
    return (f"camera {{\n  {kind}\n  location {_vec(location)}\n  direction {_vec(v.direction)}\n"
            f"  right {_vec(span_x * v.right)}\n  up {_vec(span_y * v.up)}\n}}\n")


def _light(light: Light, look: Look, diagonal: float) -> str:
    colour = _vec([light.intensity] * 3)
    shadowless = "" if light.shadows and look.shadows else "\n  shadowless"
    if light.kind is LightKind.DIRECTIONAL:
        d = np.asarray(light.vector) / np.linalg.norm(light.vector)
        location = look.centre - PARALLEL_LIGHT_DIAGONALS * diagonal * d
        return (f"light_source {{\n  {_vec(location)} color rgb {colour}\n  parallel\n"
                f"  point_at {_vec(look.centre)}{shadowless}\n}}\n")
    reference = float(np.linalg.norm(np.asarray(light.vector) - look.centre))
    return (f"light_source {{\n  {_vec(light.vector)} color rgb {colour}\n  fade_power 2\n"
            f"  fade_distance {reference:.17g}{shadowless}\n}}\n")


def _texture(look: Look, surface: int) -> str:
    s = look.surfaces
    if s.finish[surface] != DIFFUSE:
        raise UnsupportedScene("the POV-Ray comparison takes diffuse surfaces only")
    return (f"#declare Surface{surface} = texture {{\n  pigment {{ color rgb {_vec(s.color[surface])} }}\n"
            f"  finish {{ ambient {look.ambient:.17g} diffuse 1 specular {s.specular[surface]:.17g} "
            f"roughness {1.0 / s.shininess[surface]:.17g} }}\n}}\n")


def _bicubic(points: np.ndarray) -> np.ndarray:
    """The (4, 4, 3) control points of a homogeneous patch POV-Ray can take."""
    if points.shape != (4, 4, 4):
        raise UnsupportedScene(f"POV-Ray takes bicubic patches only, not degree "
                               f"{points.shape[0] - 1}x{points.shape[1] - 1}")
    w = points[..., 3]
    if np.ptp(w) > WEIGHT_TOLERANCE * np.abs(w).max():
        raise UnsupportedScene("POV-Ray takes polynomial patches only, not rational ones")
    return points[..., :3] / w[..., None]


def _patches(scene: Scene) -> list[str]:
    out = []
    for index, face in enumerate(scene.faces):
        if needs_trimming(face):
            raise UnsupportedScene("POV-Ray's bicubic patches cannot be trimmed")
        for patch in face.patches:
            rows = "\n".join("  " + " ".join(_vec(p) for p in row)
                             for row in _bicubic(patch.control_points))
            out.append(f"bicubic_patch {{ type 1 flatness {BICUBIC_FLATNESS:g} "
                       f"u_steps {BICUBIC_STEPS} v_steps {BICUBIC_STEPS}\n{rows}\n"
                       f"  texture {{ Surface{index} }}\n}}\n")
    return out


def wyvill_slope_bound() -> float:
    """max over r of |d/dr C(r^2 / R^2)| times R: where 2 sqrt(x) (1 - x) (22 - 12 x) / 9
    peaks on [0, 1] (x = r^2 / R^2): at the root of its derivative's numerator
    30x^2 - 51x + 11 in [0, 1]."""
    x = (51.0 - np.sqrt(51.0 ** 2 - 4 * 30 * 11)) / 60.0
    return float(2.0 * np.sqrt(x) * (1.0 - x) * (22.0 - 12.0 * x) / 9.0)


def _metaballs(balls: Metaballs, shape: BallShape, texture: str, diagonal: float) -> str:
    if shape is BallShape.BLOB:
        spheres = "\n".join(f"  sphere {{ {_vec(c)}, {r:.17g}, strength {q:.17g} }}"
                            for c, r, q in zip(balls.centers, balls.radii, balls.densities))
        return f"blob {{\n  threshold {balls.threshold:.17g}\n{spheres}\n  texture {{ {texture} }}\n}}\n"
    terms = " + ".join(
        f"{q:.17g} * Wyvill(((x - {c[0]:.17g}) * (x - {c[0]:.17g}) + (y - {c[1]:.17g}) * "
        f"(y - {c[1]:.17g}) + (z - {c[2]:.17g}) * (z - {c[2]:.17g})) / {r * r:.17g})"
        for c, r, q in zip(balls.centers, balls.radii, balls.densities))
    gradient = GRADIENT_MARGIN * wyvill_slope_bound() * float(np.sum(np.abs(balls.densities) / balls.radii))
    lo = (balls.centers - balls.radii[:, None]).min(axis=0)
    hi = (balls.centers + balls.radii[:, None]).max(axis=0)
    return (f"{_WYVILL}\nisosurface {{\n  function {{ {balls.threshold:.17g} - ({terms}) }}\n"
            f"  threshold 0\n  contained_by {{ box {{ {_vec(lo)}, {_vec(hi)} }} }}\n"
            f"  max_gradient {gradient:.17g}\n  accuracy {ISOSURFACE_ACCURACY * diagonal:.17g}\n"
            f"  texture {{ {texture} }}\n}}\n")


def scene_text(scene: Scene, camera: Camera, look: Look, shape: BallShape) -> str:
    """The POV-Ray scene of our scene as our plate of it sees and lights it."""
    diagonal = max(scene.diagonal(), np.finfo(float).tiny)
    balls = scene.metaballs is not None and len(scene.metaballs.radii) > 0
    used = [*range(len(scene.faces))] + ([look.surfaces.metaballs] if balls else [])
    parts = ["#version 3.7;\n", "global_settings { assumed_gamma 1.0 ambient_light 1 }\n",
             f"background {{ color rgbt {_vec([*look.background, 1.0])} }}\n", _camera(camera)]
    parts += [_light(light, look, diagonal) for light in look.lights]
    parts += [_texture(look, s) for s in used]
    parts += _patches(scene)
    if balls:
        parts.append(_metaballs(scene.metaballs, shape, f"Surface{look.surfaces.metaballs}", diagonal))
    return "".join(parts)


def write_scene(path: Path, scene: Scene, camera: Camera, look: Look, shape: BallShape) -> Path:
    path.write_text(scene_text(scene, camera, look, shape))
    return path
