"""`illustrate bench draw`: the quick run end to end, OCC's projected axes, and the line
distance it reports. It measures; nothing here asserts a speed."""

import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest

from illustrator.bench.line_distance import Polylines, agreement, distances_to
from illustrator.view import View

ILLUSTRATE = str(Path(sys.executable).with_name("illustrate"))
REPOSITORY = Path(__file__).resolve().parents[1]

# Box [0, 10] x [0, 20] x [0, 30]: seen in iso from (+1, -1, +1), the corner (0, 20, 0)
# is the one hidden, with its three edges.
BOX = (10.0, 20.0, 30.0)
HIDDEN_CORNER = (0.0, 20.0, 0.0)


# Benches run from the source checkout, where samples/ and ../shared/data are.
CHECKOUT = Path(__file__).resolve().parents[1]

def test_quick_json(tmp_path):
    done = subprocess.run([ILLUSTRATE, "bench", "draw", "--quick", "--json", "--out", str(tmp_path)],
                          capture_output=True, text=True, timeout=300, cwd=CHECKOUT)
    assert done.returncode == 0, done.stderr
    records = [json.loads(line) for line in done.stdout.splitlines()]
    assert {r["method"] for r in records} == {"front", "iso"}
    assert "bracket.step" in {r["case"] for r in records}
    for r in records:
        assert r["suite"] == "draw"
        assert r["paths"] > 0 and r["cq_paths"] > 0 and r["bytes"] > 0 and r["cq_bytes"] > 0
        assert r["ours_s"] >= r["draw_s"] > 0 and r["cq_s"] > 0 and r["hlr_s"] > 0
        assert 0 <= r["vis_p99"] <= r["vis_max"] and 0 <= r["hid_p99"] <= r["hid_max"]
        assert r["mismatches"] == (r["vis_max"] > 1e-3) + (r["hid_max"] > 1e-3)
    # Every disagreeing case left both drawings in the folder.
    for r in records:
        if r["mismatches"]:
            stem = f"{Path(r['case']).stem}-{r['method']}"
            assert (tmp_path / f"{stem}-ours.svg").is_file() and (tmp_path / f"{stem}-occ.svg").is_file()


def test_bad_view_is_a_usage_error():
    done = subprocess.run([ILLUSTRATE, "bench", "draw", "--views", "sideways"],
                          capture_output=True, text=True, timeout=120, cwd=tempfile.gettempdir())
    assert done.returncode == 2
    assert "sideways" in done.stderr and "Traceback" not in done.stderr


def box_shape():
    cadquery = pytest.importorskip("cadquery")
    return cadquery.Workplane().box(*BOX, centered=False).val().wrapped


def test_occ_projection_is_our_drawing_plane():
    """OCC's projected (x, y) with our projector are our drawing's (x, y), and its
    hidden lines are the ones behind the box in our view."""
    from illustrator.bench.occ_hlr import occ_hidden_lines

    view = View.named("iso").with_origin((1.0, 2.0, 3.0))
    occ = occ_hidden_lines(box_shape(), view, 1e-4)
    corners = np.array([(x, y, z) for x in (0, BOX[0]) for y in (0, BOX[1]) for z in (0, BOX[2])])
    drawn = view.project_points(corners)
    ends = lambda lines: np.array([p[i] for p in lines for i in (0, -1)])  # noqa: E731
    assert len(occ.lines["visible"]) == 9 and len(occ.lines["hidden"]) == 3
    for name in ("visible", "hidden"):
        assert distances_to(ends(occ.lines[name]), Polylines.of([drawn], 1.0)).max() < 1e-9
    hidden_corner = view.project_points([HIDDEN_CORNER])[0]
    assert all(min(np.linalg.norm(p[0] - hidden_corner), np.linalg.norm(p[-1] - hidden_corner)) < 1e-9
               for p in occ.lines["hidden"])


def test_agreement_finds_an_offset_line_and_where():
    square = np.array([(0, 0), (1, 0), (1, 1), (0, 1), (0, 0)], dtype=float)
    extra = np.array([(0.5, 0.5), (0.5, 0.6)])
    spacing = 1e-3
    ours = Polylines.of([square, extra], spacing)
    theirs = Polylines.of([square + (0, 1e-4)], spacing)
    found = agreement(ours, theirs, ours, theirs, diagonal=1.0, threshold=1e-3)
    assert found.side == "ours"
    assert found.max == pytest.approx(0.5, abs=spacing)
    assert np.linalg.norm(np.subtract(found.where, (0.5, 0.5))) < 0.2
    # The arbiter looks at the middle of the extra line (all of it is over the threshold).
    assert np.linalg.norm(np.subtract(found.probe, (0.5, 0.55))) < 2 * spacing
    # The square alone agrees within its offset, however it is sampled.
    same = agreement(Polylines.of([square], spacing), theirs, Polylines.of([square], spacing), theirs, 1.0, 1e-3)
    assert same.max == pytest.approx(1e-4, rel=1e-6) and same.over == 0.0


def test_probe_is_the_middle_of_the_stretch_over_the_threshold():
    """Our line runs on 0.5 past the other drawing's: the worst sample is its far end,
    and the stretch over the threshold ends a threshold's length short of where the
    lines meet: its middle is the probe."""
    spacing, threshold = 1e-3, 1e-2
    ours = Polylines.of([np.array([(2.0, 0.0), (3.0, 0.0)])], spacing)
    theirs = Polylines.of([np.array([(2.5, 0.0), (3.0, 0.0)])], spacing)
    found = agreement(ours, theirs, ours, theirs, diagonal=1.0, threshold=threshold)
    assert found.side == "ours" and found.where == pytest.approx((2.0, 0.0))
    assert found.probe == pytest.approx((2.0 + 0.5 * (0.5 - threshold), 0.0), abs=2 * spacing)


def test_arbiter_finds_no_line_near_a_cylinders_outline():
    """A cylinder seen from the side, a point where its side turns away at 3 degrees from
    the eye (0.004 of the diagonal inside the outline, far more than the rays' step): the
    surface curves so fast in depth there that a single tangent plane's prediction
    misses the other ray's hit by more than the depth jump; the two hits' mean plane
    does not, and there is no line there."""
    cadquery = pytest.importorskip("cadquery")
    from illustrator.bench.line_oracle import NONE, VISIBLE, Arbiter

    radius, height = 5.0, 20.0
    shape = cadquery.Workplane().cylinder(height, radius).val().wrapped
    view = View.named("front").with_origin((0.0, 0.0, 0.0))
    diagonal = float(np.linalg.norm([2 * radius, 2 * radius, height]))
    arbiter = Arbiter(shape, view, diagonal)
    facing = np.sin(np.radians(3.0))
    x = radius * np.sqrt(1.0 - facing ** 2)
    point = view.project_points([(x, 0.0, 0.0)])[0]
    across = (1.0, 0.0)
    assert arbiter.line_at(point, across) == NONE
    outline = view.project_points([(radius, 0.0, 0.0)])[0]
    assert arbiter.line_at(outline, across) == VISIBLE


def test_distance_to_nothing_is_infinite():
    assert np.isinf(distances_to(np.zeros((3, 2)), Polylines.of([], 1.0))).all()


def test_arbiter_finds_the_box_lines():
    """The rays that arbitrate disagreements: a visible edge, a hidden edge, and a face's
    middle where there is no line, on the box in iso."""
    from illustrator.bench.line_oracle import HIDDEN, NONE, VISIBLE, Arbiter

    view = View.named("iso").with_origin((5.0, 10.0, 15.0))
    arbiter = Arbiter(box_shape(), view, float(np.linalg.norm(BOX)))

    def at(a, b):
        p, q = view.project_points([a, b])
        t = (q - p) / np.linalg.norm(q - p)
        return arbiter.line_at(0.5 * (p + q), (-t[1], t[0]))

    assert at((10, 0, 30), (10, 20, 30)) == VISIBLE  # the top front edge
    assert at((0, 20, 0), (0, 20, 30)) == HIDDEN  # the vertical edge at the hidden corner
    p = view.project_points([(10, 5, 20)])[0]  # inside the face x = 10, leaving through x = 0
    assert arbiter.line_at(p, (1.0, 0.0)) == NONE


def test_arbiter_sees_where_flush_parts_meet():
    """Two boxes side by side with flush tops, seen from the top: the joint is a line of
    the assembly though the surface runs on smoothly."""
    cadquery = pytest.importorskip("cadquery")
    from illustrator.bench.drawings import compound_of
    from illustrator.bench.line_oracle import NONE, VISIBLE, Arbiter
    from importers.occ_shapes import PartInput

    a = cadquery.Workplane().box(10, 10, 10, centered=False).val().wrapped
    b = cadquery.Workplane().box(20, 10, 10, centered=False).translate((0, 10, 0)).val().wrapped
    view = View.named("top").with_origin((0.0, 0.0, 0.0))
    arbiter = Arbiter(compound_of([PartInput(a), PartInput(b)]), view, 30.0)
    joint, inside = view.project_points([(5, 10, 10), (15, 15, 10)])
    assert arbiter.line_at(joint, (0.0, 1.0)) == VISIBLE
    assert arbiter.line_at(inside, (0.0, 1.0)) == NONE


def hang_on_b(keys, report):
    """Watchdog work: 'a' done, 'b' hangs, 'c' fails; run again, the items left."""
    import time

    for key in keys:
        report(key, "step", f"working on {key}")
        if key == "b":
            time.sleep(60)
        if key == "c":
            report(key, "failed", "broken")
            continue
        report(key, "done", key.upper())


def test_watchdog_gives_up_a_hung_item_and_goes_on():
    from illustrator.bench.watchdog import Failure, watched

    results = dict(watched(hang_on_b, (), ["a", "b", "c", "d"], timeout=5.0))
    assert results["a"] == "A" and results["d"] == "D"
    assert results["b"] == Failure("working on b", "no answer in 5 s")
    assert isinstance(results["c"], Failure) and results["c"].reason == "broken"


def crash_on_a(keys, report):
    import os

    for key in keys:
        report(key, "step", "crashing" if key == "a" else "fine")
        if key == "a":
            os._exit(3)
        report(key, "done", key)


def test_watchdog_survives_a_crash():
    from illustrator.bench.watchdog import Failure, watched

    results = dict(watched(crash_on_a, (), ["a", "b"], timeout=30.0))
    assert results["a"] == Failure("crashing", "the process died (exit code 3)")
    assert results["b"] == "b"
