"""Every STEP and IGES file of the shared data, and every STEP sample, converts exactly:
`importers.occ_check` finds our patches on OCC's surfaces, our trims on OCC's pcurves and
our edges on OCC's curves within 1e-9 (3D: of the bounding-box diagonal; trims: in
parameter space), patches that tile each face's UV bounds, closed loops oriented outer
counter-clockwise and holes clockwise, and OCC's face, edge and body counts."""

import warnings
from pathlib import Path

import numpy as np
import pytest

import importers
from conftest import SHARED_DATA, SKIP_REASON
from importers.occ_check import measure_scene, parts_of
from importers.occ_shapes import scene_from_parts

REPO = Path(__file__).resolve().parents[1]
MODEL_SUFFIXES = {".step", ".stp", ".iges", ".igs"}


def model_files(folder: Path, why_absent: str) -> list:
    """One test parameter per model file in `folder` (found at collection time), or one
    skipped parameter saying why there is none."""
    files = sorted(p for p in folder.rglob("*") if p.suffix.lower() in MODEL_SUFFIXES) \
        if folder.is_dir() else []
    if not files:
        return [pytest.param(None, marks=pytest.mark.skip(reason=why_absent), id="none")]
    return [pytest.param(p, id=p.name) for p in files]


def check_file(path: Path) -> None:
    parts = parts_of(path)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        scene = scene_from_parts(parts, source=str(path))
    report = measure_scene(parts, scene, samples_per_face=100, rng=np.random.default_rng(1))
    problems = report.problems()
    assert not problems, f"{path.name}: {len(problems)} problems, first: " + "; ".join(problems[:10])
    assert scene.faces and len(report.faces) == len(scene.faces)
    assert len(report.edges) == len(scene.edges)
    assert all(f.samples >= 100 for f in report.faces)
    # Every surface and curve in these files has an exact rational form: nothing may be
    # approximated, and so nothing is warned about.
    approximated = [i for i, f in enumerate(scene.faces) if f.conversion_error > 0]
    approximated_edges = [i for i, e in enumerate(scene.edges) if e.conversion_error > 0]
    assert not approximated and not approximated_edges, (approximated, approximated_edges)
    assert not [w for w in caught if "approximated" in str(w.message)]


@pytest.mark.parametrize("path", model_files(SHARED_DATA, SKIP_REASON))
def test_shared_file_converts_exactly(path):
    check_file(path)


@pytest.mark.parametrize("path", model_files(REPO / "samples", "no STEP samples in samples/"))
def test_sample_converts_exactly(path):
    check_file(path)


@pytest.mark.parametrize("path", model_files(REPO / "samples", "no STEP samples in samples/")[:1])
def test_load_dispatches_to_the_same_conversion(path):
    """importers.load(path) is what the measured conversion measured."""
    scene = importers.load(path)
    direct = scene_from_parts(parts_of(path))
    assert (len(scene.faces), len(scene.edges), len(scene.bodies), scene.patch_count) == \
        (len(direct.faces), len(direct.edges), len(direct.bodies), direct.patch_count)
    for a, b in zip(scene.faces, direct.faces):
        assert a.surface_type == b.surface_type
        for pa, pb in zip(a.patches, b.patches):
            np.testing.assert_array_equal(pa.control_points, pb.control_points)
