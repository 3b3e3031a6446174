"""Views: where the eye looks from, and the exact projection of model points and rational
curves onto the drawing plane (orthographic).

A view has unit vectors `right`, `up` and `direction` (from the eye into the scene,
right-handed: right x up = -direction) and an `origin`. A model point P is drawn at
    x = (P - origin) . right,   y = (P - origin) . up,
at depth (P - origin) . direction. The projection is affine, so a rational Bezier curve
(w P_k, w) projects to the rational curve (w x_k, w y_k, w) of the same degree: exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import InputFileError

# Named views: direction from the eye into the scene, and the up vector (third-angle,
# Z up, as CAD programs name them).
NAMED_VIEWS: dict[str, tuple[tuple[float, float, float], tuple[float, float, float]]] = {
    "front": ((0.0, 1.0, 0.0), (0.0, 0.0, 1.0)),
    "back": ((0.0, -1.0, 0.0), (0.0, 0.0, 1.0)),
    "top": ((0.0, 0.0, -1.0), (0.0, 1.0, 0.0)),
    "bottom": ((0.0, 0.0, 1.0), (0.0, -1.0, 0.0)),
    "left": ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
    "right": ((-1.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
    # Isometric from (+1, -1, +1): the usual CAD "iso" of a part's front-right-top.
    "iso": ((-1.0, 1.0, -1.0), (0.0, 0.0, 1.0)),
}

# An up vector within this angle (radians) of the view direction cannot orient a view.
MIN_UP_ANGLE = 1e-6


class ViewError(InputFileError):
    """A view that cannot be set up: unknown name, zero direction, up along direction."""


@dataclass(frozen=True)
class View:
    """An orthographic view."""

    direction: np.ndarray  # unit, from the eye into the scene
    up: np.ndarray  # unit, perpendicular to direction
    right: np.ndarray  # unit, right x up = -direction
    origin: np.ndarray  # model point drawn at (0, 0)

    @staticmethod
    def orthographic(direction, up=(0.0, 0.0, 1.0), origin=(0.0, 0.0, 0.0)) -> "View":
        d = np.asarray(direction, dtype=np.float64)
        if d.shape != (3,) or not np.all(np.isfinite(d)) or not np.any(d):
            raise ViewError(f"view direction must be three finite numbers, not all zero: {direction}")
        d = d / np.linalg.norm(d)
        u = np.asarray(up, dtype=np.float64)
        if u.shape != (3,) or not np.all(np.isfinite(u)) or not np.any(u):
            raise ViewError(f"up vector must be three finite numbers, not all zero: {up}")
        u = u / np.linalg.norm(u)
        if abs(np.dot(u, d)) > math.cos(MIN_UP_ANGLE):
            # Looking along the up vector (e.g. "top" with Z up): take the next axis.
            u = np.array([0.0, 1.0, 0.0]) if abs(d[1]) < 0.9 else np.array([1.0, 0.0, 0.0])
        up_ = u - np.dot(u, d) * d
        up_ /= np.linalg.norm(up_)
        right = np.cross(up_, -d)  # so that right x up = -d: x right, y up, eye toward +z
        return View(d, up_, right, np.asarray(origin, dtype=np.float64))

    @staticmethod
    def named(name: str, up=None, origin=(0.0, 0.0, 0.0)) -> "View":
        """A named view (front, back, top, bottom, left, right, iso) or 'X,Y,Z'."""
        key = name.strip().lower()
        if key in NAMED_VIEWS:
            direction, default_up = NAMED_VIEWS[key]
        else:
            try:
                direction = tuple(float(x) for x in key.split(","))
            except ValueError:
                direction = ()
            if len(direction) != 3:
                known = ", ".join(NAMED_VIEWS)
                raise ViewError(f"unknown view '{name}': use one of {known}, or X,Y,Z")
            default_up = (0.0, 0.0, 1.0)
        return View.orthographic(direction, default_up if up is None else up, origin)

    def with_origin(self, origin) -> "View":
        return View(self.direction, self.up, self.right, np.asarray(origin, dtype=np.float64))

    def project_points(self, points) -> np.ndarray:
        """(n, 3) model points to (n, 2) drawing coordinates."""
        rel = np.asarray(points, dtype=np.float64) - self.origin
        return np.stack([rel @ self.right, rel @ self.up], axis=-1)

    def depth(self, points) -> np.ndarray:
        return (np.asarray(points, dtype=np.float64) - self.origin) @ self.direction

    def project_homogeneous(self, control_points) -> np.ndarray:
        """(k, 4) homogeneous 3D control points to (k, 3) homogeneous 2D: exact."""
        h = np.asarray(control_points, dtype=np.float64)
        w = h[:, 3:]
        rel = h[:, :3] - w * self.origin
        return np.concatenate([rel @ self.right[:, None], rel @ self.up[:, None], w], axis=1)

    def as_metadata(self, scale: float = 1.0) -> dict:
        return {"right": self.right.tolist(), "up": self.up.tolist(),
                "direction": self.direction.tolist(), "origin": self.origin.tolist(),
                "scale": scale}
