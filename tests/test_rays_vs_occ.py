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

# OCC's intersector takes 0.3 to 0.9 ms per ray on these (against ~0.02 ms elsewhere):
# 2,500 rays each (1,250 random, 1,250 aimed) keep the suite's budget; `illustrate bench
# ray-checks` runs the full 10,000 on every file through `ray_checks.occ_agreement`.
SLOW_FOR_OCC = {"voron0_Fly_Gemini_V2_Din_Mount_2pc.step", "voronhw_Daylight_Brackets_2020.step",
                "kicad_Hammond_1551USB1_35x20.stp", "voronhw_Hall_Effect_XY_Endstop.step",
                "11752.stp", "M6-1x12-countersunk-screw.step", "nist_ftc_10_asme1_ap242-e2.stp",
                "nist_ftc_07_asme1_ap242-e2.stp", "kicad_LQFP-48_7x7mm_Pitch0.5mm.step"}
KNOWN_T_ERRORS: dict[str, str] = {}  # none since the kernel's Newton polish of main@a9322e0


def params():
    if not STEP_FILES:
        return [pytest.param(None, marks=pytest.mark.skip(reason="../shared/data not present"))]
    return STEP_FILES


@pytest.mark.requires_shared_data
@pytest.mark.parametrize("name", params())
def test_first_hits_agree_with_occ(name, shared_data):
    model = rc.occ_model(shared_data / "step" / name)
    rng = np.random.default_rng(sum(map(ord, name)))
    share = 4 if name in SLOW_FOR_OCC else 1
    o1, d1 = rc.random_rays(model.scene, RANDOM_RAYS // share, rng)
    o2, d2 = rc.aimed_rays(model, AIMED_RAYS // share, rng)
    report = rc.occ_agreement(model, np.concatenate([o1, o2]), np.concatenate([d1, d2]))
    print(f"{name}: {report.summary()}")
    assert report.rays >= 0.99 * (RANDOM_RAYS + AIMED_RAYS) // share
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


# Rays whose first hit once differed from OCC's, found by `illustrate bench ray-checks`
# (file, origin, direction, what went wrong).
PINNED_RAYS = {
    "a cylinder's rim entry, judged by another body's hit": (
        "voronhw_Daylight_Brackets_2020.step",
        [-95.14892902930919, 5.846074012253588, 4.260496481406069],
        [-0.65524758776559, -0.6379973386262019, -0.4044873232046451],
        "cylinder 44 (body 0) entered within its tolerance of its edge, no neighbour near: "
        "the sense rule read a hit of body 2 and skipped it"),
}


@pytest.mark.requires_shared_data
@pytest.mark.parametrize("case", list(PINNED_RAYS))
def test_pinned_first_hit_agrees_with_occ(case, shared_data):
    name, o, d, why = PINNED_RAYS[case]
    model = rc.occ_model(shared_data / "step" / name)
    report = rc.occ_agreement(model, np.array([o]), np.array([d]))
    assert report.both_hit == 1 and not report.disagreements, f"{case} ({why}): {report.disagreements}"
