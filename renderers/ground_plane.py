"""The ground: a plane perpendicular to the world's up just under the model's bounding
box, visible from above only, fading into the background away from the model (a
photographer's backdrop, not a horizon). Intersected analytically, beside the scene.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# The plane lies this fraction of the diagonal under the box: a model's flat bottom
# would otherwise meet it at the same depth and the two would fight for each pixel; a
# gap far below a pixel still reads as contact.
GROUND_GAP = 1e-4

# The ground is fully itself within FADE_START diagonals of the model's centre (measured
# in the plane) and fully background beyond FADE_END: enough for the contact shadow and
# the model's reflection, gone before the image's corners.
FADE_START = 0.45
FADE_END = 1.3


@dataclass(frozen=True)
class GroundPlane:
    point: np.ndarray  # on the plane, under the model's centre
    normal: np.ndarray  # unit, the world's up
    fade_start: float
    fade_end: float

    @staticmethod
    def under(box: np.ndarray, up) -> "GroundPlane":
        n = np.asarray(up, dtype=np.float64)
        n = n / np.linalg.norm(n)
        lo, hi = box
        diagonal = max(float(np.linalg.norm(hi - lo)), np.finfo(float).tiny)
        corners = np.array([[(lo, hi)[i][0], (lo, hi)[j][1], (lo, hi)[k][2]]
                            for i in (0, 1) for j in (0, 1) for k in (0, 1)])
        centre = 0.5 * (lo + hi)
        height = (corners @ n).min() - GROUND_GAP * diagonal
        point = centre - (centre @ n - height) * n
        return GroundPlane(point, n, FADE_START * diagonal, FADE_END * diagonal)

    def intersect(self, origins: np.ndarray, directions: np.ndarray) -> np.ndarray:
        """t of each ray's crossing from above (inf where it does not come down on it)."""
        above = (origins - self.point) @ self.normal
        down = directions @ self.normal
        with np.errstate(divide="ignore", invalid="ignore"):
            t = -above / down
        return np.where((above > 0) & (down < 0), t, np.inf)

    def fade(self, points: np.ndarray) -> np.ndarray:
        """0 where the ground shows fully, 1 where only the background does (smoothstep)."""
        rel = points - self.point
        r = np.linalg.norm(rel - np.outer(rel @ self.normal, self.normal), axis=1)
        s = np.clip((r - self.fade_start) / (self.fade_end - self.fade_start), 0.0, 1.0)
        return s * s * (3.0 - 2.0 * s)
