"""The hidden-line drawing of a plate's view laid over its shading.

The lines are our own (illustrator.hlr, the same chains `illustrate draw` writes),
flattened to polylines and drawn with Pillow's ImageDraw into a coverage mask at
OVERSAMPLING times the plate's resolution, then box-filtered down: anti-aliased lines
with no dependency beyond the Pillow that writes the PNG. Compositing the SVG through
cairosvg instead would need Cairo, a system library that is no dependency of ours, to
draw the very same curves.
"""

from __future__ import annotations

import numpy as np
from PIL import Image, ImageDraw

from illustrator.hlr import HiddenLines
from illustrator.path_pieces import evaluate

from .camera import Camera

# Mask resolution per plate pixel: enough for smooth edges of lines about a pixel wide.
OVERSAMPLING = 4

# Visible outlines this fraction of the image's smaller side wide (1.3 px at 600 px): thin
# enough to leave the shading readable, as a drawing's wide lines over a photograph.
LINE_WIDTH = 0.0022

# Polyline points per pixel of a segment's projected length (and at least 2, at most
# MAX_POINTS): flat to a small part of a pixel for curves bent like a part's fillets.
POINTS_PER_PIXEL = 0.5
MAX_POINTS = 400

INK = np.array([20.0, 22.0, 26.0])


def _polyline(segment: np.ndarray, camera: Camera) -> np.ndarray:
    ends = camera.to_pixels(evaluate(segment, np.linspace(0.0, 1.0, 9)))
    length = np.linalg.norm(np.diff(ends, axis=0), axis=1).sum()
    count = int(np.clip(length * POINTS_PER_PIXEL, 2, MAX_POINTS))
    return camera.to_pixels(evaluate(segment, np.linspace(0.0, 1.0, count)))


def lay_over(image: np.ndarray, lines: HiddenLines, camera: Camera) -> np.ndarray:
    """The 8-bit image (H, W, 3) with the visible lines drawn over it."""
    h, w = image.shape[:2]
    mask = Image.new("L", (w * OVERSAMPLING, h * OVERSAMPLING), 0)
    pen = ImageDraw.Draw(mask)
    width = max(1, round(LINE_WIDTH * min(w, h) * OVERSAMPLING))
    for chain in lines.chains:
        if not chain.visible:
            continue
        points = np.concatenate([_polyline(s, camera) for s in chain.segments]) * OVERSAMPLING
        pen.line([tuple(p) for p in points], fill=255, width=width, joint="curve")
    cover = np.asarray(mask.resize((w, h), Image.Resampling.BOX), dtype=np.float64)[..., None] / 255.0
    return np.rint(image * (1.0 - cover) + INK * cover).astype(np.uint8)
