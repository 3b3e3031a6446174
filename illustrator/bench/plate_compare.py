"""How far POV-Ray's image of a scene is from our plate of it, pixel for pixel (the two
cameras cast the same ray through each pixel's centre: povray_scenes.py).

- `mask_diff`: of the pixels that either image covers (the model, not the background),
  the fraction the other does not cover. The coverage mask is the comparison of the
  geometry: which rays meet the surface. Ours comes from our rays through the pixel
  centres, POV-Ray's from the alpha of its image (+UA: the background is transparent).
  POV-Ray's triangulated bicubic patches and its isosurface root finder, or a
  different surface (a `blob`), move the silhouettes and leave differing pixels along
  them.
- `mad`: the mean absolute difference per channel (R, G, B; 8-bit sRGB steps) over the
  pixels both cover: the shading, which differs by the models (POV-Ray's specular
  highlight is not our Blinn term; its normals on triangles are interpolated, on an
  isosurface estimated from the function) as well as by the geometry.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from illustrator.scene import Scene
from renderers.camera import Camera
from renderers.sampling import pixel_samples


@dataclass(frozen=True)
class ImageDifference:
    mask_diff: float  # differing pixels / pixels either covers
    mask_pixels: int  # differing pixels
    mad: tuple[float, float, float]  # over pixels both cover; NaN if none


def pixel_centre_rays(camera: Camera) -> tuple[np.ndarray, np.ndarray]:
    """Origins and directions of the camera's rays through every pixel's centre, row by row."""
    return camera.rays(*pixel_samples(np.arange(camera.width * camera.height), camera.width, 1))


def coverage(scene: Scene, camera: Camera) -> np.ndarray:
    """(height, width) bool: our rays through the pixel centres that meet the model."""
    origins, directions = pixel_centre_rays(camera)
    return np.isfinite(scene.intersect(origins, directions).t).reshape(camera.height, camera.width)


def read_rgba(path: Path) -> np.ndarray:
    from PIL import Image

    with Image.open(path) as image:
        return np.asarray(image.convert("RGBA"))


def difference(ours: np.ndarray, our_mask: np.ndarray, theirs_rgba: np.ndarray) -> ImageDifference:
    """Our (h, w, 3) uint8 plate and coverage against another renderer's (h, w, 4) image."""
    if theirs_rgba.shape[:2] != ours.shape[:2]:
        raise ValueError(f"images of different sizes: {theirs_rgba.shape[:2]} and {ours.shape[:2]}")
    their_mask = theirs_rgba[..., 3] > 0
    either = our_mask | their_mask
    differ = int(np.count_nonzero(our_mask != their_mask))
    both = our_mask & their_mask
    if both.any():
        delta = np.abs(ours[both].astype(np.float64) - theirs_rgba[..., :3][both])
        mad = tuple(float(x) for x in delta.mean(axis=0))
    else:
        mad = (float("nan"),) * 3
    return ImageDifference(differ / max(int(np.count_nonzero(either)), 1), differ, mad)
