"""What a body's surface does with light: diffuse (Lambert + Blinn highlight), mirror
(reflects the scene, tinted by its colour) or glass (reflects and refracts by Fresnel's
law, Schlick's approximation, with its index of refraction). Colours live on Body and
Face; a material says how the colour is used.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

from .errors import InputFileError


class Finish(enum.Enum):
    DIFFUSE = "diffuse"
    MIRROR = "mirror"
    GLASS = "glass"


class MaterialError(InputFileError):
    """A material that cannot be: an unknown finish, a non-positive index of refraction."""


# Highlight weight and Blinn exponent per finish: a satin diffuse sheen, sharp highlights
# on polished mirrors and glass (where the sharp highlight is most of what shows of the
# light source itself).
DEFAULT_HIGHLIGHTS = {Finish.DIFFUSE: (0.25, 32.0), Finish.MIRROR: (0.6, 200.0),
                      Finish.GLASS: (0.8, 300.0)}

# Window glass; water is 1.33.
GLASS_IOR = 1.5


@dataclass(frozen=True)
class Material:
    finish: Finish = Finish.DIFFUSE
    ior: float = GLASS_IOR  # index of refraction (glass only)
    specular: float | None = None  # Blinn highlight weight in [0, 1] (default per finish)
    shininess: float | None = None  # Blinn exponent > 0 (default per finish)

    def __post_init__(self) -> None:
        if not isinstance(self.finish, Finish):
            object.__setattr__(self, "finish", finish_named(self.finish))
        if not (math.isfinite(self.ior) and self.ior > 0):
            raise MaterialError(f"index of refraction must be a positive number, got {self.ior!r}")
        if self.specular is not None and not 0.0 <= self.specular <= 1.0:
            raise MaterialError(f"specular must be in [0, 1], got {self.specular!r}")
        if self.shininess is not None and not (math.isfinite(self.shininess) and self.shininess > 0):
            raise MaterialError(f"shininess must be a positive number, got {self.shininess!r}")

    @property
    def highlight(self) -> tuple[float, float]:
        """(specular weight, Blinn exponent)."""
        weight, exponent = DEFAULT_HIGHLIGHTS[self.finish]
        return (weight if self.specular is None else self.specular,
                exponent if self.shininess is None else self.shininess)


def finish_named(name) -> Finish:
    try:
        return Finish(str(name).strip().lower())
    except ValueError:
        known = ", ".join(f.value for f in Finish)
        raise MaterialError(f"unknown material '{name}' (known: {known})") from None
