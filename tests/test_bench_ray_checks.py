"""`illustrate bench ray-checks` as a user runs it, at small counts: the records it
prints and what they must say on a sound part."""

import pytest

from bench_runs import CHECKOUT, illustrate, json_records

BRACKET = CHECKOUT / "samples" / "bracket.step"
pytest.importorskip("OCP")


def test_sound_part_has_no_mismatches():
    from illustrator.bench import ray_check_runs
    from illustrator.bench import ray_checks as rc

    counts = ray_check_runs.Counts(occ_rays=300, lines=5_000, boundary=10)
    records = ray_check_runs.file_records(BRACKET, counts)
    agreement, leaks = records[0], records[1:]
    assert agreement.method == "first hits vs OCC" and agreement.n == 300
    assert agreement.mismatches == 0, agreement.extra["note"]
    assert agreement.max_error < 1e-9  # t, as a fraction of the model size
    assert leaks and all(r.method.startswith("leaks, body ") for r in leaks)
    for r in leaks:
        assert r.extra["random_lines"] == 5_000
        assert r.extra["edge_lines"] > 0 and r.extra["vertex_lines"] > 0
        assert r.n == sum(r.extra[f"{k}_lines"] for k in rc.LINE_KINDS)
        assert r.mismatches == sum(r.extra[f"{k}_leaks"] for k in rc.LINE_KINDS)
        assert r.mismatches == 0, r.extra["note"]


def test_command_prints_a_record_per_check():
    records = json_records("ray-checks", "--quick", str(BRACKET))
    assert [r["method"] for r in records][0] == "first hits vs OCC"
    assert all(r["suite"] == "ray-checks" and r["case"] == "bracket.step" for r in records)
    assert all(r["mismatches"] == 0 for r in records)


@pytest.mark.parametrize("arg", ["missing.step", str(CHECKOUT / "samples" / "teapot.bpt")])
def test_bad_input_is_one_line_and_exit_2(arg):
    done = illustrate("bench", "ray-checks", arg)
    assert done.returncode == 2
    assert len(done.stderr.strip().splitlines()) == 1, done.stderr
    assert done.stdout == ""


class ScriptedScene:
    """A stand-in for Scene on one line along +x: its hits (t, entering), answered as
    the kernel answers a query (the nearest with t > t_min)."""

    def __init__(self, hits):
        self.hits = sorted(hits)

    def diagonal(self):
        return 10.0

    def intersect(self, origins, directions, t_min):
        from types import SimpleNamespace

        import numpy as np

        found = [next(((t, e) for t, e in self.hits if t > lo), (np.inf, False)) for lo in t_min]
        t = np.array([t for t, _ in found])
        normal = np.array([[-1.0 if e else 1.0, 0.0, 0.0] for _, e in found])
        return SimpleNamespace(t=t, hit=np.isfinite(t), normal=normal)


class Interval:
    """A stand-in for SolidSides: inside where lo < x < hi."""

    def __init__(self, lo, hi):
        self.lo, self.hi = lo, hi

    def inside(self, points):
        return (points[:, 0] > self.lo) & (points[:, 0] < self.hi)


@pytest.mark.parametrize("hits, inside, crossings", [
    # a seam: one entry found on both patches, 1e-12 apart
    ([(1.0, True), (1.0 + 1e-12, True), (3.0, False)], (1.0, 3.0), 2),
    # through a vertex: out through one face, in through two others 4e-13 later, inside
    # on both sides: two crossings
    ([(1.0, True), (2.0, False), (2.0 + 4e-13, True), (2.0 + 4e-13, True), (2.5, False)], (1.0, 2.5), 4),
    # out through a vertex, where another face's hit enters: inside before it, outside
    # after it: one crossing
    ([(1.0, True), (2.0, False), (2.0 + 1e-13, True)], (1.0, 2.0), 2),
    # two entries farther apart than the step (1e-6 here) are two, an odd count
    ([(1.0, True), (1.0 + 1e-5, True), (3.0, False)], (1.0, 3.0), 3),
])
def test_walk_counts_a_cluster_by_the_solids_sides(hits, inside, crossings):
    """The walk's step merges the hits of one crossing; where they cross in both senses
    (a vertex), the solid's sides tell one crossing from two."""
    import numpy as np

    from illustrator.bench import ray_checks as rc

    counts, _ = rc.walk_lines(ScriptedScene(hits), np.zeros((1, 3)), np.array([[1.0, 0.0, 0.0]]),
                              sides=Interval(*inside))
    assert counts[0] == crossings
