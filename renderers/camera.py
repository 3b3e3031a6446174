"""Cameras of a plate: orthographic (the views of `illustrate draw`, pixel for pixel the
drawing's coordinates) or perspective, fitted to the model's bounding box.

Pixel coordinates run x right and y down from the image's top-left corner, a pixel's
centre at (i + 0.5, j + 0.5). An orthographic camera maps drawing coordinates (x, y) of
the view (see illustrator.view) to pixels by
    px = W / 2 + (x - centre_x) / pixel,   py = H / 2 - (y - centre_y) / pixel.
A perspective camera looks from `eye` along the view's direction; a pixel's ray passes
through the image plane at distance 1 at (px - W/2, H/2 - py) * pixel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from illustrator.view import View

# Empty border around the fitted model, as a fraction of the image's smaller side.
FIT_MARGIN = 0.06

# Orthographic rays start this many diagonals before the model's centre: outside it.
START_DIAGONALS = 2.0

# Bisection steps fitting a perspective eye's distance (2^-40 of the first bracket).
FIT_STEPS = 40


@dataclass(frozen=True)
class Camera:
    view: View  # origin: the model point drawn at drawing coordinates (0, 0)
    width: int
    height: int
    pixel: float  # orthographic: model units per pixel; perspective: on the plane at distance 1
    centre: tuple[float, float]  # orthographic: drawing coordinates of the image's centre
    eye: np.ndarray | None = None  # perspective only
    start: float = 0.0  # orthographic: how far before the origin rays start

    @property
    def perspective(self) -> bool:
        return self.eye is not None

    def rays(self, px: np.ndarray, py: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Origins and unit directions (n, 3) of the rays through pixel positions px, py."""
        x = (px - 0.5 * self.width) * self.pixel
        y = (0.5 * self.height - py) * self.pixel
        v = self.view
        if self.perspective:
            d = v.direction + x[:, None] * v.right + y[:, None] * v.up
            d /= np.linalg.norm(d, axis=1, keepdims=True)
            return np.broadcast_to(self.eye, d.shape).copy(), d
        x = x + self.centre[0]
        y = y + self.centre[1]
        o = (v.origin - self.start * v.direction) + x[:, None] * v.right + y[:, None] * v.up
        return o, np.broadcast_to(v.direction, o.shape).copy()

    def to_pixels(self, xy: np.ndarray) -> np.ndarray:
        """Drawing coordinates (n, 2) of the view to pixel positions (orthographic)."""
        px = 0.5 * self.width + (xy[:, 0] - self.centre[0]) / self.pixel
        py = 0.5 * self.height - (xy[:, 1] - self.centre[1]) / self.pixel
        return np.stack([px, py], axis=1)


def _corners(box: np.ndarray) -> np.ndarray:
    lo, hi = box
    return np.array([[(lo, hi)[i][0], (lo, hi)[j][1], (lo, hi)[k][2]]
                     for i in (0, 1) for j in (0, 1) for k in (0, 1)])


def _usable_fraction(width: int, height: int) -> float:
    return 1.0 - 2.0 * FIT_MARGIN * min(width, height) / max(width, height)


def orthographic(view: View, box: np.ndarray, width: int, height: int) -> Camera:
    """The view, its origin at the box's centre (as `draw` sets it), scaled so that the
    projected box fills the image but for the margin."""
    lo, hi = box
    view = view.with_origin(0.5 * (lo + hi))
    xy = view.project_points(_corners(box))
    low, high = xy.min(axis=0), xy.max(axis=0)
    extent = np.maximum(high - low, np.finfo(float).tiny)
    margin = 2.0 * FIT_MARGIN * min(width, height)
    pixel = max(extent[0] / max(width - margin, 1.0), extent[1] / max(height - margin, 1.0))
    if not pixel > 0:  # an empty or single-point box: any scale will do
        pixel = 1.0 / min(width, height)
    centre = 0.5 * (low + high)
    start = START_DIAGONALS * max(float(np.linalg.norm(hi - lo)), pixel)
    return Camera(view, width, height, pixel, (float(centre[0]), float(centre[1])), None, start)


def perspective(view: View, box: np.ndarray, width: int, height: int, fov_degrees: float) -> Camera:
    """Looking along the view's direction at the box's centre, from the nearest distance
    at which every corner of the box lies inside the image but for the margin."""
    lo, hi = box
    centre = 0.5 * (lo + hi)
    view = view.with_origin(centre)
    pixel = 2.0 * math.tan(math.radians(fov_degrees) / 2.0) / width
    half = np.array([0.5 * width, 0.5 * height]) * pixel * _usable_fraction(width, height)
    rel = _corners(box) - centre
    x, y, depth = rel @ view.right, rel @ view.up, rel @ view.direction
    radius = max(float(np.linalg.norm(hi - lo)) / 2.0, np.finfo(float).tiny)

    def fits(distance: float) -> bool:
        z = depth + distance
        return bool(np.all(z > 0) and np.all(np.abs(x) / z <= half[0])
                    and np.all(np.abs(y) / z <= half[1]))

    near, far = float(-depth.min()), radius / math.sin(math.atan(min(half))) + radius
    for _ in range(FIT_STEPS):
        mid = 0.5 * (near + far)
        near, far = (near, mid) if fits(mid) else (mid, far)
    return Camera(view, width, height, pixel, (0.0, 0.0), centre - far * view.direction)


def looking(eye, target, up, width: int, height: int, fov_degrees: float) -> Camera:
    """A perspective camera standing at `eye`, looking at `target`."""
    eye = np.asarray(eye, dtype=np.float64)
    view = View.orthographic(np.asarray(target, dtype=np.float64) - eye,
                             (0.0, 0.0, 1.0) if up is None else up, origin=target)
    pixel = 2.0 * math.tan(math.radians(fov_degrees) / 2.0) / width
    return Camera(view, width, height, pixel, (0.0, 0.0), eye)
