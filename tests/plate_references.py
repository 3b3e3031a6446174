"""The plates kept as reference images in tests/data/plate_*.png, and how they are
compared. Regenerate them, on purpose only, after a change meant to alter plates:

    python tests/data/make_plate_references.py

(and look at them before committing)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import importers
from illustrator.materials import Finish, Material
from illustrator.stage import Ground
from renderers.plate import PlateOptions, render

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"
SIZE = dict(width=96, height=72)

# A plate matches its reference when the mean difference over all channels is at most
# MEAN_TOLERANCE (of 255) and at most OUTLIER_SHARE of the channels differ by more than
# CHANNEL_TOLERANCE: rounding on another machine may move an edge sample across an
# outline, which changes a few edge pixels a lot and nothing else.
MEAN_TOLERANCE = 0.5
CHANNEL_TOLERANCE = 3
OUTLIER_SHARE = 0.01


def _bracket():
    return render(importers.load(ROOT / "samples" / "bracket.step"), "iso",
                  options=PlateOptions(**SIZE))


def _mirror_ground():
    from plate_scenes import scene, sphere

    red = scene(sphere(center=(0.0, 0.0, 2.0)), [((0.85, 0.2, 0.15), None)])
    return render(red, "iso", options=PlateOptions(
        **SIZE, ground=Ground(material=Material(Finish.MIRROR))))


CASES = {"bracket": _bracket, "mirror_ground": _mirror_ground}


def reference_path(name: str) -> Path:
    return DATA / f"plate_{name}.png"


def difference(image: np.ndarray, reference: np.ndarray) -> tuple[float, float]:
    """(mean difference in 1/255, share of channels off by more than CHANNEL_TOLERANCE)."""
    diff = np.abs(image.astype(np.int32) - reference.astype(np.int32))
    return float(diff.mean()), float(np.mean(diff > CHANNEL_TOLERANCE))
