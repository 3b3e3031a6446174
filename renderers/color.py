"""Colours of a plate. Users give colours as sRGB in [0, 1] (as CAD files and colour
pickers do); light adds up in linear RGB, so shading converts in, and the image is
encoded back to 8-bit sRGB (IEC 61966-2-1) at the end.
"""

from __future__ import annotations

import numpy as np

# Bodies with no colour of their own, in order: muted hues that stay apart from each
# other and from the grey ground, light enough to show shading.
PALETTE = (
    (0.62, 0.68, 0.76),  # blue-grey steel
    (0.80, 0.42, 0.32),  # terracotta
    (0.50, 0.66, 0.50),  # sage
    (0.86, 0.72, 0.44),  # sand
    (0.62, 0.50, 0.70),  # heather
    (0.42, 0.62, 0.70),  # teal
)

# Mirrors and glass tint what they show by their colour: unless told, barely.
CLEAR = (0.97, 0.98, 1.0)

# A studio backdrop: light at the top, a little darker at the bottom.
BACKGROUND_TOP = (0.96, 0.97, 0.99)
BACKGROUND_BOTTOM = (0.80, 0.83, 0.87)


def to_linear(srgb) -> np.ndarray:
    c = np.asarray(srgb, dtype=np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def to_srgb(linear) -> np.ndarray:
    c = np.clip(np.asarray(linear, dtype=np.float64), 0.0, 1.0)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1.0 / 2.4) - 0.055)


def to_bytes(linear) -> np.ndarray:
    """8-bit sRGB of linear colours, rounded to nearest."""
    return np.rint(to_srgb(linear) * 255.0).astype(np.uint8)

