"""Primary rays of the rays bench: an orthographic pixel grid over a model's box.

The view looks at the model from a little off the isometric direction (so that no ray
runs exactly along the axis-parallel edges and faces most parts have), with z up. The
square grid covers the box's projection with a small margin; pixel centres are the ray
origins, on a plane in front of the whole box.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import product

import numpy as np

# From where the model is seen (the rays run the other way): right, in front, above.
EYE_SIDE = np.array([1.0, -1.1, 0.9])
UP = np.array([0.0, 0.0, 1.0])

# The grid is this much wider than the box's projection, on each side, as a fraction of
# the projection's size: silhouettes stay inside the picture.
MARGIN = 0.02


@dataclass(frozen=True)
class RayGrid:
    """`size` x `size` rays, row by row: origins (n, 3), one unit direction (3,)."""

    origins: np.ndarray
    direction: np.ndarray
    size: int

    @property
    def directions(self) -> np.ndarray:
        return np.ascontiguousarray(np.broadcast_to(self.direction, self.origins.shape))

    def __len__(self) -> int:
        return len(self.origins)

    def every_row(self, stride: int) -> np.ndarray:
        """Indices of the rays of every `stride`-th row."""
        return np.arange(len(self)).reshape(self.size, self.size)[::stride].ravel()


def view_frame() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(direction, right, up): the rays' unit direction and the image axes."""
    direction = -EYE_SIDE / np.linalg.norm(EYE_SIDE)
    right = np.cross(direction, UP)
    right /= np.linalg.norm(right)
    return direction, right, np.cross(right, direction)


def primary_rays(box: np.ndarray, size: int) -> RayGrid:
    """The grid of `size` x `size` parallel rays over the box [min, max] (2, 3)."""
    lo, hi = np.asarray(box, dtype=np.float64)
    centre, diagonal = 0.5 * (lo + hi), float(np.linalg.norm(hi - lo))
    direction, right, up = view_frame()
    corners = np.array(list(product(*zip(lo, hi)))) - centre
    extent = max(np.ptp(corners @ right), np.ptp(corners @ up), np.finfo(float).tiny)
    width = extent * (1.0 + 2.0 * MARGIN)
    steps = ((np.arange(size) + 0.5) / size - 0.5) * width
    x, y = np.meshgrid(steps, -steps)  # first row at the top of the picture
    # Every box point is within half the diagonal of the centre: start a diagonal back.
    start = centre - diagonal * direction
    origins = start + x.reshape(-1, 1) * right + y.reshape(-1, 1) * up
    return RayGrid(np.ascontiguousarray(origins), direction, size)
