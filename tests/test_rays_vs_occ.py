"""scene.intersect against OpenCASCADE's IntCurvesFace_ShapeIntersector on every shared
STEP file: 10,000 rays per file, half from random origins in the grown bounding box in
random directions, half aimed from outside at random points of faces drawn uniformly
(so that small faces are hit too). The first-hit face must be OCC's (ties on shared
edges, coincident faces and tolerance bands excepted, see
`illustrator.bench.ray_checks.occ_agreement`), and t must agree within 1e-9 of the model
size. Where our hit is nearer than OCC's and lies on its face by OCC's own point/face
distance, OCC missed it; those are counted, not failed (the report lists them)."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import SHARED_DATA

rc = pytest.importorskip("illustrator.bench.ray_checks")

RANDOM_RAYS = 5_000
AIMED_RAYS = 5_000

STEP_FILES = sorted(p.name for p in (SHARED_DATA / "step").glob("*.st*p")) if SHARED_DATA.is_dir() else []

# Confirmed kernel failures of the t bound alone (reported to the kernel's owner): the
# hit lies 1e-10 to 5e-10 of the size off the face (OCC's point/face distance; for the
# screw also the exact root by mpmath), so t is off by more than 1e-9 of the size,
# on plain cylinders (2x1 patches) as on degree-13x1 B-spline faces. The first-hit face
# must still agree on these files; the t check is an expected failure, strictly: once
# it passes, the test fails and asks for the entry to go.
KNOWN_T_ERRORS = {
    "M6-1x12-countersunk-screw.step": "faces 8, 9 (B-spline 13x1): t off by 2.2e-9 of the size",
    "eight_cyl.stp": "faces 6, 15 (cylinder): t off by 1.2e-9 of the size",
    "kicad_c_elec_6.3x7.7.step": "face 29 (cylinder): t off by 3.1e-9 of the size",
    "nist_ftc_10_asme1_ap242-e2.stp": "face 194 (cylinder): t off by 2.0e-9 of the size",
}


def params():
    if not STEP_FILES:
        return [pytest.param(None, marks=pytest.mark.skip(reason="../shared/data not present"))]
    return STEP_FILES


@pytest.mark.requires_shared_data
@pytest.mark.parametrize("name", params())
def test_first_hits_agree_with_occ(name, shared_data):
    model = rc.occ_model(shared_data / "step" / name)
    rng = np.random.default_rng(sum(map(ord, name)))
    o1, d1 = rc.random_rays(model.scene, RANDOM_RAYS, rng)
    o2, d2 = rc.aimed_rays(model, AIMED_RAYS, rng)
    report = rc.occ_agreement(model, np.concatenate([o1, o2]), np.concatenate([d1, d2]))
    print(f"{name}: {report.summary()}")
    assert report.rays >= 9_900  # a face or two may yield no sample point inside its trims
    assert report.both_hit > 0.3 * report.rays
    assert report.occ_failed <= 0.001 * report.rays
    t_only = [r for r in report.disagreements if r["reason"] == "t differs on one face"]
    others = [r for r in report.disagreements if r["reason"] != "t differs on one face"]
    shown = "\n".join(map(str, others[:5]))
    assert not others, f"{name}: {report.summary()}\n{shown}"
    if name in KNOWN_T_ERRORS:
        if not t_only:
            pytest.fail(f"known t error fixed, remove {name} from KNOWN_T_ERRORS")
        pytest.xfail(KNOWN_T_ERRORS[name])
    shown = "\n".join(map(str, t_only[:5]))
    assert not t_only, f"{name}: {report.summary()}\n{shown}"
