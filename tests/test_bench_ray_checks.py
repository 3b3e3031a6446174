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
