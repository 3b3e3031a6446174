"""`illustrate bench rays --quick` as a user runs it: the records it prints, not speeds."""

import json
import shutil
import subprocess
import sys
from importlib.util import find_spec
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
TEAPOT = REPO / "samples" / "teapot.bpt"
SHARED_STEP = REPO.parent / "shared" / "data" / "step"
SMALL_STEP = SHARED_STEP / "screw.step"
ILLUSTRATE = str(Path(sys.executable).with_name("illustrate"))

KEYS = {"suite", "case", "method", "n", "median_us", "max_error", "iterations", "mismatches",
        "rate", "vs_occ", "normal_error", "triangles", "note"}
QUICK_OCC_SAMPLE = 200  # rays.QUICK.occ_sample

NO_EMBREE = find_spec("embreex") is None
NO_POVRAY = shutil.which("povray") is None


# Benches run from the source checkout, where samples/ and ../shared/data are.
CHECKOUT = Path(__file__).resolve().parents[1]


def illustrate(*args):
    return subprocess.run([ILLUSTRATE, *args], capture_output=True, text=True, timeout=300,
                          cwd=CHECKOUT)


def inputs() -> list[str]:
    return [str(TEAPOT)] + ([str(SMALL_STEP)] if SMALL_STEP.is_file() else [])


@pytest.fixture(scope="module")
def records():
    done = illustrate("bench", "rays", "--quick", "--json", "--files", *inputs())
    assert done.returncode == 0, done.stderr
    return [json.loads(line) for line in done.stdout.splitlines()]


def rows(records, case, method_start):
    return [r for r in records if r["case"] == case and r["method"].startswith(method_start)]


def test_every_record_has_the_bench_keys(records):
    assert records
    for r in records:
        assert KEYS <= r.keys()
        assert r["suite"] == "rays"


def test_exact_rows_carry_rate_error_and_iterations(records):
    exact = rows(records, "teapot.bpt", "exact")
    assert exact
    assert exact[0]["n"] == 128 * 128  # all cores, all rays (one core: fewer rows)
    for r in exact:
        assert r["rate"] > 0 and r["median_us"] > 0
        assert r["max_error"] is not None and r["normal_error"] is not None
        assert r["iterations"] > 0
        assert "mpmath" in r["note"]


@pytest.mark.skipif(not SMALL_STEP.is_file(), reason="../shared/data/step not present")
def test_occ_reference_row_on_its_sample(records):
    (occ,) = rows(records, SMALL_STEP.name, "occ")
    assert occ["n"] == QUICK_OCC_SAMPLE and occ["rate"] > 0
    assert occ["max_error"] is None  # it is the reference
    for r in rows(records, SMALL_STEP.name, "exact"):
        assert r["max_error"] is not None
    # Every timed row of the file says how it compares with OCC's rate; OCC's own is 1.
    assert occ["vs_occ"] == pytest.approx(1.0)
    for r in rows(records, SMALL_STEP.name, ""):
        if r["rate"] is not None:
            assert r["vs_occ"] == pytest.approx(r["rate"] / occ["rate"])
    # The teapot has no OCC row to compare with.
    assert all(r["vs_occ"] is None for r in rows(records, "teapot.bpt", ""))


@pytest.mark.skipif(NO_EMBREE, reason="embreex not installed (pip install illustrator[bench])")
def test_embree_rows_name_their_triangles(records):
    embree = [r for r in records if r["method"].startswith("embree")]
    assert {r["case"] for r in embree} == {Path(f).name for f in inputs()}
    for r in embree:
        assert r["triangles"] > 0 and r["rate"] > 0
        assert r["max_error"] is not None


@pytest.mark.skipif(not NO_EMBREE, reason="embreex is installed")
def test_without_embree_the_rows_say_so(records):
    embree = [r for r in records if r["method"].startswith("embree")]
    assert embree and all("embreex not installed" in r["note"] for r in embree)


@pytest.mark.skipif(NO_POVRAY, reason="povray not installed (Debian: povray povray-examples)")
def test_povray_rows_for_one_and_two_threads(records):
    pov = rows(records, "teapot.pov", "povray")
    assert [r["method"].endswith(("(1 thread)", "(2 threads)")) for r in pov] == [True, True]
    assert all(r["rate"] > 0 and r["n"] > 0 for r in pov)


def test_metaball_rows_of_the_mixed_scene(records):
    """The seed's teapot and cup at the quick size: the balls alone (checked against
    mpmath) and the whole scene, each with iterations per ball hit."""
    alone, mixed = rows(records, "teapot_cup.toml", "metaballs alone") + \
        rows(records, "teapot_cup.toml", "patches and metaballs")
    for r in (alone, mixed):
        assert r["n"] == 256 * 192 and r["rate"] > 0 and r["iterations"] >= 2
    assert alone["max_error"] is not None and alone["max_error"] < 1e-12
    assert alone["normal_error"] < 1e-6 and "vs mpmath" in alone["note"]


def test_table_shows_rays_per_second():
    done = illustrate("bench", "rays", "--quick", "--size", "16", "--files", str(TEAPOT))
    assert done.returncode == 0, done.stderr
    header = done.stdout.splitlines()[0].split()
    assert header[:3] == ["suite", "case", "method"]
    assert {"rate", "normal_error"} <= set(header)


def test_missing_file_is_one_line_and_exit_2():
    done = illustrate("bench", "rays", "--quick", "--files", "no/such/model.step")
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "no/such/model.step" in done.stderr
    assert done.stdout == ""
