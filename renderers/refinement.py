"""Adaptive anti-aliasing: which pixels of a plate rendered at one sample per pixel
need more. A pixel is refined where it differs from a neighbour (4-neighbourhood) in
what its ray met (another body, the ground, the background), in depth by a jump (a
body's outline over itself), or in colour by a visible step (shadow edges, highlights,
reflections, creases). Smooth shading inside a surface is sampled once: more samples
there would average to the same colour.
"""

from __future__ import annotations

import numpy as np

# A colour step above this (sRGB, of 1) between neighbours is an edge worth smoothing:
# about four 8-bit levels, the smallest step an eye picks out on a smooth gradient.
COLOUR_STEP = 4.0 / 255.0

# A depth jump above this fraction of the scene's diagonal between neighbours is an
# outline, even where both sides are the same body and the same colour.
DEPTH_JUMP = 0.02


def refine(colour: np.ndarray, what: np.ndarray, depth: np.ndarray, diagonal: float) -> np.ndarray:
    """Flat indices of the pixels to sample again. colour (H, W, 3) sRGB in [0, 1],
    what (H, W) an id of what each pixel's ray met, depth (H, W) its distance."""
    marked = np.zeros(what.shape, dtype=bool)
    finite = np.where(np.isfinite(depth), depth, -1.0)
    jump = DEPTH_JUMP * diagonal
    for axis in (0, 1):
        a = [slice(None)] * 2
        b = [slice(None)] * 2
        a[axis], b[axis] = slice(None, -1), slice(1, None)
        a, b = tuple(a), tuple(b)
        edge = ((what[a] != what[b])
                | (np.abs(finite[a] - finite[b]) > jump)
                | (np.abs(colour[a] - colour[b]).max(axis=-1) > COLOUR_STEP))
        marked[a] |= edge
        marked[b] |= edge
    return np.flatnonzero(marked)
