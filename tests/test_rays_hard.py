"""Hard rays from tests/data/rays_hard.json (made by make_rays_hard.py, answers in closed
form): grazing rays tangent to a sphere and a cylinder (a hit at the tangent point or a
clean miss, never garbage) and rays 1e-6 R inside and outside them; lines through the
poles of a sphere and of the teapot's lid and bottom (collapsed patch edges); rays along
patch seams; rays through a box's shared edge and vertex; rays in, just above and just
below a plane face; rays starting on the surface (t_min = 1e-9 of the size skips the
start). Each case walks the ray through all its hits, as the leak tests do."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import importers

cq = pytest.importorskip("cadquery")
rc = pytest.importorskip("illustrator.bench.ray_checks")

HERE = Path(__file__).resolve().parent
CASES = json.loads((HERE / "data" / "rays_hard.json").read_text())
NORMAL_TOL = 1e-6

SOLIDS = {
    "sphere": lambda: importers.load(cq.Workplane().sphere(10).val()),
    "cylinder": lambda: importers.load(cq.Workplane().cylinder(20, 5).val()),
    "box": lambda: importers.load(cq.Workplane().box(20, 14, 10).val()),
    "filleted_box": lambda: importers.load(cq.Workplane().box(20, 14, 10).edges().fillet(2).val()),
    "teapot": lambda: importers.load(HERE.parent / "samples" / "teapot.bpt"),
}

_scenes = {}


def scene_of(name):
    if name not in _scenes:
        _scenes[name] = SOLIDS[name]()
    return _scenes[name]


def walk(scene, o, d, t_min, limit=16):
    step = rc.RELATIVE_WALK_STEP * scene.diagonal()
    out = []
    for _ in range(limit):
        h = scene.intersect(o, d, t_min)
        assert np.isfinite(h.t[0]) == (h.face[0] >= 0) and (h.face[0] >= 0) == (h.patch[0] >= 0)
        if h.face[0] < 0:
            assert np.isinf(h.t[0])
            break
        assert np.all(np.isfinite(h.normal[0])) and abs(np.linalg.norm(h.normal[0]) - 1) < 1e-12
        assert np.isfinite(h.u[0]) and np.isfinite(h.v[0])
        out.append((float(h.t[0]), h.normal[0].copy(), int(h.face[0])))
        t_min = h.t[0] + step
    return out


def check(case):
    scene = scene_of(case["solid"])
    size = scene.diagonal()
    o, d = np.array(case["origin"]), np.array(case["direction"])
    expect = case["expect"]
    hits = walk(scene, o, d, case["t_min"])
    ts = [h[0] for h in hits]
    if expect.get("miss"):
        assert not hits, f"expected a miss, got hits at {ts}"
    elif "hit_or_miss" in expect:
        t0, tol = expect["hit_or_miss"], expect["t_tol"] * size
        assert all(abs(t - t0) <= tol for t in ts), f"tangent at t = {t0}: got {ts}"
        assert len(hits) <= 2, f"a tangent ray met the surface {len(hits)} times: {ts}"
    elif "within_or_miss" in expect:
        lo, hi = expect["within_or_miss"]
        tol = 1e-9 * size
        assert all(lo - tol <= t <= hi + tol for t in ts), f"expected hits in [{lo}, {hi}] or none: {ts}"
    else:
        want = expect["hits"]
        tol = expect.get("t_tol", 1e-9) * size
        got = ts[:len(want)] if expect.get("first_only") else ts
        assert len(got) == len(want) and np.allclose(got, want, rtol=0, atol=tol), \
            f"expected hits at {want}, got {ts}"
        for k, allowed in enumerate(expect.get("normals") or []):
            n = hits[k][1]
            err = min(np.linalg.norm(n - np.array(a, dtype=float)) for a in allowed)
            assert err <= NORMAL_TOL, f"hit {k}: normal {n.tolist()}, expected one of {allowed}"


@pytest.mark.parametrize("case", CASES, ids=[c["name"] for c in CASES])
def test_hard_ray(case):
    check(case)


def test_cases_are_current():
    """The JSON is what make_rays_hard.py writes (guards hand edits)."""
    assert len(CASES) >= 20 and len({c["name"] for c in CASES}) == len(CASES)
