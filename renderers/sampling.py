"""Where in each pixel the rays of a plate go: one sample at the centre, or N samples
stratified in both directions (N-rooks: each of N columns and each of N rows of the
pixel holds one sample, jittered inside its cell) — good anti-aliasing of edges in any
direction for any N, not only squares.

The jitter is a hash of (seed, pixel, sample) (SplitMix64's finaliser), not a generator's
stream: a pixel's samples are the same on every run whatever else is rendered with it,
so chunking and adaptive refinement do not change the image.
"""

from __future__ import annotations

import numpy as np

SEED = 20250612

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)


def _uniform(keys: np.ndarray) -> np.ndarray:
    """Uniform numbers in [0, 1) from uint64 keys (SplitMix64; uint64 arithmetic wraps)."""
    z = keys * _GOLDEN + _GOLDEN
    z = (z ^ (z >> np.uint64(30))) * _MIX1
    z = (z ^ (z >> np.uint64(27))) * _MIX2
    z = z ^ (z >> np.uint64(31))
    return (z >> np.uint64(11)).astype(np.float64) * 2.0 ** -53


def pixel_samples(pixels: np.ndarray, width: int, samples: int,
                  seed: int = SEED) -> tuple[np.ndarray, np.ndarray]:
    """Pixel positions (px, py), each (len(pixels) * samples,), of the samples of the
    pixels given by flat index (row * width + column), pixel after pixel."""
    pixels = np.asarray(pixels, dtype=np.int64)
    column = (pixels % width).astype(np.float64)
    row = (pixels // width).astype(np.float64)
    if samples == 1:
        return column + 0.5, row + 0.5
    base = (np.uint64((seed << 40) % (1 << 64))
            + pixels.astype(np.uint64)[:, None] * np.uint64(3 * samples))
    k = np.arange(samples, dtype=np.uint64)
    strata_x = np.argsort(_uniform(base + k), axis=1)  # a permutation per pixel
    jitter_x = _uniform(base + np.uint64(samples) + k)
    jitter_y = _uniform(base + np.uint64(2 * samples) + k)
    px = column[:, None] + (strata_x + jitter_x) / samples
    py = row[:, None] + (np.arange(samples) + jitter_y) / samples
    return px.reshape(-1), py.reshape(-1)
