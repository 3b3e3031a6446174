"""The rays bench's reference on overlapping faces: abc_00000050 has two faces on one
cylinder that overlap (faces 2 and 35); a ray through the overlap meets both at one t,
and either may be named first. Naming the other one than OCC is a tie
(`coincident_faces`), not a mismatch; a different face at a different depth stays one."""

import numpy as np
import pytest

from conftest import SHARED_DATA

occ_rays = pytest.importorskip("illustrator.bench.occ_rays")

from illustrator.bench.ray_compare import SAME_SURFACE, score  # noqa: E402
from illustrator.bench.ray_grid import primary_rays  # noqa: E402

ABC = SHARED_DATA / "step" / "abc_00000050_80d90bfdd2e74e709956122a_step_000.step"
# Rays of the bench's 1024 x 1024 grid through the overlap (found in its OCC sample).
OVERLAP_RAYS = [618921, 625061, 740796, 825907]


@pytest.mark.requires_shared_data
@pytest.mark.skipif(not ABC.is_file(), reason="../shared/data not present")
def test_overlapping_faces_are_a_tie_not_a_mismatch():
    import importers

    scene = importers.load(ABC)
    grid = primary_rays(scene.bounding_box(), 1024)
    o, d = grid.origins[OVERLAP_RAYS], grid.directions[OVERLAP_RAYS]
    model = occ_rays.read_model(ABC)
    timed = occ_rays.occ_first_hits(model, o, d)
    occ = timed.probe
    # The calls' own cost from Python is timed beside them, and the intersector's time
    # is net of it.
    assert 0 < timed.call_seconds < timed.seconds
    assert timed.query_seconds == pytest.approx(timed.seconds - timed.call_seconds)
    hits = scene.intersect(o, d)
    ours = occ_rays.Probe(hits.t, hits.face, hits.normal)
    diagonal = scene.diagonal()
    # Both faces are met at one t on every one of these rays.
    every = scene.intersect_all(o, d)
    for i in range(len(o)):
        at = every.of_ray(i)
        first = every.t[at] <= every.t[at][0] * (1 + 1e-12)
        assert {2, 35} <= set(every.face[at][first])
    assert set(ours.face) | set(occ.face) <= {2, 35}
    # Whichever of the two each names, ours scored against OCC's is no mismatch.
    other = occ_rays.Probe(hits.t, np.where(hits.face == 2, 35, 2), hits.normal)
    for probe in (ours, other):
        resolved = occ_rays.coincident_faces(model, occ, probe, o, d, SAME_SURFACE * diagonal)
        assert score(probe, resolved, diagonal).mismatches == 0
    # Our hit claimed on a face OCC does not meet there stays a mismatch.
    wrong = occ_rays.Probe(hits.t, np.full(len(o), 4), hits.normal)
    assert score(wrong, occ_rays.coincident_faces(model, occ, wrong, o, d, SAME_SURFACE * diagonal),
                 diagonal).mismatches == len(o)
