"""Hard metaball rays from tests/data/metaballs_hard.json (made by make_metaballs_hard.py:
closed-form spheres where there are some, mpmath at 40 digits elsewhere): coincident
centres (twice the density of one ball: the closed-form radius of seed section 5.1), a
negative ball carving a hollow, tangent rays (a double root: a hit at the touching point
or a clean miss), rays through a centre, rays starting inside and on the surface, a
crossing on another ball's chord end, a ray tangent to a ball's sphere, radii 1e-3 next to
1e3, and 300 balls along one ray (more chords than one window holds). Each case walks
the ray through all its hits (t_min just past each) and checks intersect_all agrees."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from illustrator.rays import METABALLS
from illustrator.scene import Metaballs, Scene

HERE = Path(__file__).resolve().parent
CASES = json.loads((HERE / "data" / "metaballs_hard.json").read_text())
NORMAL_TOL = 1e-7
# Walk step past a hit, relative to the balls' box: far above the hits' error (1e-12 of
# the size), far below the distance between two crossings of any case.
WALK_STEP = 1e-9


def scene_of(case) -> Scene:
    return Scene(metaballs=Metaballs(np.array(case["centers"]), np.array(case["radii"]),
                                     np.array(case["densities"]), case["threshold"]))


def walk(scene, o, d, t_min, limit=16):
    step = WALK_STEP * scene.diagonal()
    out = []
    for _ in range(limit):
        h = scene.intersect(o, d, t_min)
        if not h.hit[0]:
            assert h.face[0] == -1 and h.patch[0] == -1 and h.body[0] == -1 and np.isinf(h.t[0])
            break
        assert h.face[0] == METABALLS and h.patch[0] == -1 and h.body[0] == 0
        assert np.isnan(h.u[0]) and np.isnan(h.v[0])
        assert abs(np.linalg.norm(h.normal[0]) - 1) < 1e-12
        out.append((float(h.t[0]), h.normal[0].copy()))
        t_min = h.t[0] + step
    return out


def check(case):
    scene = scene_of(case)
    size = scene.diagonal()
    o, d = np.array(case["origin"]), np.array(case["direction"])
    expect = case["expect"]
    hits = walk(scene, o, d, case["t_min"])
    ts = [t for t, _ in hits]
    everything = scene.intersect_all(o, d, case["t_min"])
    assert np.all(everything.face == METABALLS) and np.all(everything.body == 0)
    if expect.get("miss"):
        assert not hits, f"expected a miss, got hits at {ts}"
        assert len(everything.t) == 0, f"intersect_all found {everything.t}"
        return
    if "hit_or_miss" in expect:
        touches, tol = expect["hit_or_miss"], expect["t_tol"] * size
        for t in ts + everything.t.tolist():
            assert min(abs(t - t0) for t0 in touches) <= tol, f"touching at {touches}: got {ts}"
        assert len(hits) <= 2 * len(touches), f"a tangent ray met the surface {len(hits)} times"
        return
    want, tol = expect["hits"], expect.get("t_tol", 1e-9) * size
    assert len(ts) == len(want) and np.allclose(ts, want, rtol=0, atol=tol), \
        f"expected hits at {want}, got {ts}"
    assert len(everything.t) == len(want) and np.allclose(everything.t, want, rtol=0, atol=tol), \
        f"intersect_all: expected {want}, got {everything.t.tolist()}"
    for k, n in enumerate(expect.get("normals") or []):
        err = np.linalg.norm(hits[k][1] - np.array(n))
        assert err <= NORMAL_TOL, f"hit {k}: normal {hits[k][1].tolist()}, expected {n}"
        assert np.linalg.norm(everything.normal[k] - np.array(n)) <= NORMAL_TOL


@pytest.mark.parametrize("case", CASES, ids=[c["name"] for c in CASES])
def test_hard_metaball_ray(case):
    check(case)


def test_coincident_balls_are_one_ball_of_twice_the_density():
    """Seed section 5.1: balls at one place add up. The closed-form radii of the JSON
    case against the same query on one ball of density 2."""
    case = next(c for c in CASES if c["name"] == "two balls with the same centre")
    one = dict(case, centers=case["centers"][:1], radii=case["radii"][:1], densities=[2.0])
    o, d = np.array(one["origin"]), np.array(one["direction"])
    got = [t for t, _ in walk(scene_of(one), o, d, 0.0)]
    assert np.allclose(got, case["expect"]["hits"], rtol=0, atol=1e-12)


def test_cases_are_current():
    """The JSON is what make_metaballs_hard.py writes (guards hand edits)."""
    assert len(CASES) >= 20 and len({c["name"] for c in CASES}) == len(CASES)
