"""Lights of a plate: directional (the sun: parallel rays, no falloff) and point lights
(falloff with the square of the distance, normalised so that intensity 1 lights the
model's centre as a directional light of intensity 1 would). Both cast ray-traced
shadows unless told not to.

The command line writes lights as `KIND:X,Y,Z[:INTENSITY]` separated by ';', e.g.
`directional:-1,1,-2:0.8;point:40,-40,80:0.5`: for a directional light X,Y,Z is the
direction the light travels (from the light into the scene, as a view's direction), for
a point light its position.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

from .errors import InputFileError


class LightKind(enum.Enum):
    DIRECTIONAL = "directional"
    POINT = "point"


class LightError(InputFileError):
    """A light that cannot be: unknown kind, zero direction, bad intensity."""


@dataclass(frozen=True)
class Light:
    kind: LightKind
    vector: tuple[float, float, float]  # directional: direction of travel; point: position
    intensity: float = 1.0
    shadows: bool = True

    def __post_init__(self) -> None:
        v = tuple(float(x) for x in self.vector)
        if len(v) != 3 or not all(math.isfinite(x) for x in v):
            raise LightError(f"a light needs three finite coordinates, got {self.vector!r}")
        if self.kind is LightKind.DIRECTIONAL and not any(v):
            raise LightError("a directional light's direction must not be zero")
        if not (math.isfinite(self.intensity) and self.intensity >= 0):
            raise LightError(f"light intensity must be a number >= 0, got {self.intensity!r}")
        object.__setattr__(self, "vector", v)

    @staticmethod
    def directional(direction, intensity: float = 1.0, shadows: bool = True) -> "Light":
        return Light(LightKind.DIRECTIONAL, tuple(direction), intensity, shadows)

    @staticmethod
    def point(position, intensity: float = 1.0, shadows: bool = True) -> "Light":
        return Light(LightKind.POINT, tuple(position), intensity, shadows)


# The default rig, in the view's frame (right, up the world's up, back toward the eye):
# a key light from the upper left behind the viewer, steep enough to lay a contact
# shadow close under the model, and a weak fill from the right that casts none (a second
# shadow would only muddy the first, and costs a ray per pixel).
KEY_FROM = (-0.6, 1.0, 0.5)
KEY_INTENSITY = 0.85
FILL_FROM = (0.8, 0.3, 0.6)
FILL_INTENSITY = 0.3


def default_lights(view_direction, right, world_up) -> list[Light]:
    """Key and fill lights placed relative to the view, so that every view is lit."""
    up = np.asarray(world_up, dtype=np.float64)
    up = up / np.linalg.norm(up)
    back = -np.asarray(view_direction, dtype=np.float64)
    back = back - np.dot(back, up) * up  # the horizontal direction toward the eye
    if np.linalg.norm(back) < 1e-9:  # looking straight down or up
        back = np.cross(up, right)
    back /= np.linalg.norm(back)
    side = np.cross(up, back)  # the viewer's right, horizontally

    def arriving(frm) -> np.ndarray:
        toward = frm[0] * side + frm[1] * up + frm[2] * back
        return -toward / np.linalg.norm(toward)

    return [Light.directional(arriving(KEY_FROM), KEY_INTENSITY),
            Light.directional(arriving(FILL_FROM), FILL_INTENSITY, shadows=False)]


def parse_lights(text: str) -> list[Light]:
    """Lights from the command line's `KIND:X,Y,Z[:INTENSITY];...` ('none': no lights)."""
    if text.strip().lower() == "none":
        return []
    lights = []
    for spec in filter(None, (s.strip() for s in text.split(";"))):
        parts = spec.split(":")
        kinds = ", ".join(k.value for k in LightKind)
        if len(parts) not in (2, 3):
            raise LightError(f"light '{spec}': expected KIND:X,Y,Z[:INTENSITY] with KIND one "
                             f"of {kinds}")
        try:
            kind = LightKind(parts[0].strip().lower())
        except ValueError:
            raise LightError(f"light '{spec}': unknown kind '{parts[0]}' (known: {kinds})") from None
        try:
            vector = tuple(float(x) for x in parts[1].split(","))
            intensity = float(parts[2]) if len(parts) == 3 else 1.0
        except ValueError:
            raise LightError(f"light '{spec}': X,Y,Z and INTENSITY must be numbers") from None
        if len(vector) != 3:
            raise LightError(f"light '{spec}': expected three coordinates X,Y,Z")
        lights.append(Light(kind, vector, intensity))
    if not lights:
        raise LightError("--lights: no lights given (write 'none' for none)")
    return lights
