"""What a scene file may say about its plate besides the geometry: lights, the ground
plane under the model, and the view. Options given to `plate` (or on the command line)
take precedence over these; what neither gives takes the renderer's defaults.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .errors import InputFileError
from .lights import Light
from .materials import Finish, Material

# A light warm grey, as a photographer's paper backdrop.
GROUND_COLOR = (0.86, 0.84, 0.80)


class StageError(InputFileError):
    """A ground or view that cannot be."""


@dataclass(frozen=True)
class Ground:
    """The plane under the model's bounding box (perpendicular to the world's up),
    seen from above only; it fades into the background away from the model."""

    color: tuple[float, float, float] = GROUND_COLOR
    material: Material = field(default_factory=Material)
    enabled: bool = True

    def __post_init__(self) -> None:
        if self.material.finish is Finish.GLASS:
            raise StageError("the ground can be diffuse or mirror, not glass")


@dataclass(frozen=True)
class ViewSetting:
    """A view as a user states it: a name or 'X,Y,Z' direction and up; perspective when
    `fov` (degrees across the image's width) is given. With `eye` and `target` the
    perspective camera stands there instead of being fitted to the model."""

    view: str = "iso"
    up: tuple[float, float, float] | None = None
    fov: float | None = None
    eye: tuple[float, float, float] | None = None
    target: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        if self.fov is not None and not (math.isfinite(self.fov) and 0 < self.fov < 180):
            raise StageError(f"the field of view must be between 0 and 180 degrees, got {self.fov!r}")
        if (self.eye is None) != (self.target is None):
            raise StageError("a view's eye and target come together")
        if self.eye is not None and self.fov is None:
            raise StageError("a view with an eye and a target is a perspective: give its fov")


@dataclass(frozen=True)
class Stage:
    lights: tuple[Light, ...] | None = None  # None: the default rig
    ground: Ground | None = None  # None: the renderer's default ground
    view: ViewSetting | None = None
