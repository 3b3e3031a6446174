"""Plates of known scenes match their stored reference images within the tolerance
stated in plate_references.py; regenerated only on purpose (issue 6, Tests)."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from plate_references import (CASES, CHANNEL_TOLERANCE, MEAN_TOLERANCE, OUTLIER_SHARE,
                              difference, reference_path)


@pytest.mark.parametrize("name", sorted(CASES))
def test_plate_matches_its_reference(name):
    reference = np.asarray(Image.open(reference_path(name)).convert("RGB"))
    image = CASES[name]().image
    assert image.shape == reference.shape
    mean, outliers = difference(image, reference)
    assert mean <= MEAN_TOLERANCE and outliers <= OUTLIER_SHARE, (
        f"{name}: mean difference {mean:.2f}/255, {outliers:.2%} of channels off by more "
        f"than {CHANNEL_TOLERANCE}/255 (regenerate with tests/data/make_plate_references.py "
        "only if the change is meant)")


def test_the_tolerance_notices_a_change():
    """A plate one step of shading off everywhere, or with a region changed, fails."""
    reference = np.asarray(Image.open(reference_path("bracket")).convert("RGB"))
    brighter = np.clip(reference.astype(int) + 1, 0, 255)
    assert difference(brighter, reference)[0] > MEAN_TOLERANCE
    patched = reference.copy()
    patched[20:40, 30:50] = 255 - patched[20:40, 30:50]
    assert difference(patched, reference)[1] > OUTLIER_SHARE
