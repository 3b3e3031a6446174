"""`illustrate bench plate --quick` as a user runs it (at a tiny size): the records it
prints and that they are sane, not speeds."""

import math
import shutil

import pytest

from bench_runs import illustrate, json_records, rows

NO_POVRAY = shutil.which("povray") is None

WIDTH, HEIGHT = 64, 48
KEYS = {"suite", "case", "method", "n", "median_us", "max_error", "iterations", "mismatches",
        "note"}
PLATE_KEYS = {"seconds", "rays", "primary_rate", "shadow_rate", "secondary_rate", "shading_s",
              "refined"}
POVRAY_KEYS = {"seconds", "trace_s", "rays", "ratio", "ratio_trace", "mask_diff", "mask_px", "mad"}
METABALL_CASES = ("teapot_cup.toml", "water_drop.toml")

# At 64x48 the model covers a few hundred pixels; a camera off by a pixel, or a surface
# that is not ours, changes a large share of them along the silhouettes (the blob of
# the teapot and cup: about 4% at 256x192), while POV-Ray's isosurface of our field and
# its subdivided bicubic patches agree with ours but for a few.
SAME_SURFACE_MASK_DIFF = 0.05
# Shading models differ (POV-Ray's highlight, its normals): mean differences of a few
# 8-bit steps; a wrong light or colour makes tens.
SAME_LOOK_MAD = 12.0


@pytest.fixture(scope="module")
def records():
    return json_records("plate", "--quick", "--size", f"{WIDTH}x{HEIGHT}")


def test_every_record_has_the_bench_keys(records):
    assert records
    for r in records:
        assert KEYS <= r.keys()
        assert r["suite"] == "plate"


@pytest.mark.parametrize("case", ["teapot_cup.toml", "water_drop.toml", "bracket.step"])
def test_plates_with_default_and_one_sample(case, records):
    plates = [r for r in rows(records, case, "ours") if "no ground" not in r["method"]]
    assert [r["method"].split(" spp")[0] for r in plates] == ["ours 4", "ours 1"]
    for r in plates:
        assert PLATE_KEYS <= r.keys()
        assert r["n"] == WIDTH * HEIGHT
        assert r["seconds"] > 0 and r["build_s"] >= 0
        assert math.isclose(r["median_us"], r["seconds"] / r["n"] * 1e6)
        assert r["rays"] >= r["n"]  # a primary ray per pixel at least, and shadow rays
        assert r["primary_rate"] > 0 and r["shadow_rate"] > 0
        assert r["secondary_rate"] is None  # no mirror or glass in these scenes
        assert 0.0 <= r["refined"] <= 1.0
    assert plates[1]["refined"] == 0.0  # one sample: nothing to refine
    if case in METABALL_CASES:
        # Bezier clipping needs at least one step a hit, and converges in a handful.
        assert all(1.0 <= r["iterations"] < 20.0 for r in plates)
        # The hit's own section is part of what a hit ray costs.
        assert all(1.0 <= r["hit_section"] <= r["iterations"] for r in plates)
    else:
        assert all(r["iterations"] is None and r["hit_section"] is None for r in plates)


@pytest.mark.parametrize("case", ["teapot.bpt", *METABALL_CASES])
def test_our_comparison_plates(case, records):
    ours = rows(records, case, "ours 1 spp no ground")
    assert ours and all(r["seconds"] > 0 and r["rays"] >= r["n"] for r in ours)


@pytest.mark.skipif(NO_POVRAY, reason="povray not installed: the POV-Ray rows only say why")
@pytest.mark.parametrize("case,shapes", [("teapot.bpt", ("bicubic_patch",)),
                                         ("teapot_cup.toml", ("blob", "isosurface")),
                                         ("water_drop.toml", ("blob", "isosurface"))])
def test_povray_renders_the_same_scene(case, shapes, records):
    povray = rows(records, case, "povray")
    assert sorted({r["method"].split()[1] for r in povray}) == sorted(shapes)
    assert {r["method"].split("(")[1] for r in povray} >= {"1 thread)"}
    for r in povray:
        assert POVRAY_KEYS <= r.keys()
        assert r["seconds"] >= r["trace_s"] > 0 and r["rays"] >= r["n"]
        assert r["ratio"] is None or r["ratio"] > 0
        assert 0.0 <= r["mask_diff"] <= 1.0
        assert len(r["mad"]) == 3
        if not r["method"].startswith("povray blob"):  # our surface, our camera
            assert r["mask_diff"] <= SAME_SURFACE_MASK_DIFF, r
            assert max(r["mad"]) <= SAME_LOOK_MAD, r


@pytest.mark.skipif(not NO_POVRAY, reason="povray is installed: its rows are measured")
def test_without_povray_the_rows_say_why(records):
    povray = [r for r in records if r["method"].startswith("povray")]
    assert povray and all("not installed" in r["note"] for r in povray)


@pytest.mark.parametrize("args", [["--size", "0x5"], ["--out", "/nonexistent/folder"]])
def test_bad_options_exit_2_with_one_line(args):
    done = illustrate("bench", "plate", "--quick", *args)
    assert done.returncode == 2
    assert len(done.stderr.strip().splitlines()) == 1
    assert done.stdout == ""
