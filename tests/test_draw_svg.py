"""SVG output conventions (DESIGN.md "Output conventions", issue 5): the reader of
tests/svg_reading.py checked on its own, then our drawings read back through it: the
documented point mapping, viewBox, width/height, metadata, precision, classes,
stylesheet, and atomic writing."""

from __future__ import annotations

import math
import os
import re

import cadquery as cq
import numpy as np
import pytest

import renderers.atomic_file as atomic_file
from illustrator.drawing import draw
from illustrator.errors import InputFileError
from svg_reading import PathSyntaxError, Segment, parse_path, point_set_distance, read_svg

# ----------------------------------------------------------------- the reader itself


def test_reader_parses_every_command_absolute_and_relative():
    sp = parse_path("M1,2 l3 0 H 10 v-2 h-1 V 5 C 1 1 2 2 3 3 s 1 1 2 2 Q 0 0 1 1 t 1 1 z")
    segs = sp[0].segments
    assert [s.kind for s in segs] == ["L", "L", "L", "L", "L", "C", "C", "Q", "Q", "L"]
    assert np.allclose(segs[0].end, [4, 2]) and np.allclose(segs[1].end, [10, 2])
    assert np.allclose(segs[2].end, [10, 0]) and np.allclose(segs[3].end, [9, 0])
    assert np.allclose(segs[4].end, [9, 5])
    # S reflects the previous second control point about the current point.
    assert np.allclose(segs[6].points[0], 2 * segs[5].end - segs[5].points[1])
    assert np.allclose(segs[6].end, [5, 5])
    assert np.allclose(segs[8].points[0], 2 * segs[7].end - segs[7].points[0])
    assert sp[0].closed and np.allclose(segs[-1].end, [1, 2])


def test_reader_implicit_lineto_after_moveto_and_exponents():
    segs = parse_path("m 1e1 -2.5E-1 2 0 .5.5")[0].segments
    assert np.allclose(segs[0].start, [10, -0.25]) and np.allclose(segs[0].end, [12, -0.25])
    assert np.allclose(segs[1].end, [12.5, 0.25])


def test_reader_arc_flags_without_separators():
    segs = parse_path("M 5 0 A5 5 0 010 5")[0].segments
    assert segs[0].kind == "A" and segs[0].large_arc is False and segs[0].sweep is True
    assert np.allclose(segs[0].end, [0, 5])


@pytest.mark.parametrize("bad", ["L 1 2", "M 1", "M 1 2 A 1 1 0 2 0 3 3", "M 1 2 X 3"])
def test_reader_rejects_bad_path_data(bad):
    with pytest.raises(PathSyntaxError):
        parse_path(bad)


@pytest.mark.parametrize("large,sweep,centre", [(0, 1, (0, 0)), (1, 0, (0, 0)),
                                                (0, 0, (5, 5)), (1, 1, (5, 5))])
def test_arc_endpoint_to_centre_conversion(large, sweep, centre):
    """From (5, 0) to (0, 5) with radius 5: the small arc with positive sweep turns
    about (0, 0); the four flag combinations pick the two centres and both arcs."""
    seg = parse_path(f"M 5 0 A 5 5 0 {large} {sweep} 0 5")[0].segments[0]
    c, rx, ry, phi, theta1, dtheta = seg.arc_centre()
    assert np.allclose(c, centre, atol=1e-12) and rx == ry == 5
    assert abs(dtheta) == pytest.approx(1.5 * math.pi if large else 0.5 * math.pi)
    assert (dtheta > 0) == bool(sweep)
    pts = seg.sample(101)
    assert np.allclose(np.linalg.norm(pts - centre, axis=1), 5)
    assert np.allclose(pts[0], [5, 0]) and np.allclose(pts[-1], [0, 5])


def test_arc_rotated_ellipse_and_radius_correction():
    # An ellipse with radii 4 and 2 rotated 30 degrees about (1, 1): go half way round.
    phi = math.radians(30)
    R = np.array([[math.cos(phi), -math.sin(phi)], [math.sin(phi), math.cos(phi)]])
    p = lambda t: np.array([1, 1]) + R @ np.array([4 * math.cos(t), 2 * math.sin(t)])  # noqa: E731
    a, b = p(0.3), p(0.3 + math.pi)
    seg = Segment("A", a, (b,), (4, 2), 30, False, True)
    pts = seg.sample(50)
    truth = np.array([p(0.3 + t) for t in np.linspace(0, math.pi, 20001)])
    assert point_set_distance(pts, truth).max() < 1e-6 + 4 * math.pi / 20000
    # Radii too small to span the ends are scaled up (F.6.6): a half circle.
    seg = parse_path("M 0 0 A 1 1 0 0 1 10 0")[0].segments[0]
    c, rx, ry, *_ = seg.arc_centre()
    assert np.allclose(c, [5, 0]) and rx == pytest.approx(5)


# ------------------------------------------------------------------- our drawings

@pytest.fixture(scope="module")
def box_drawing():
    return draw(cq.Workplane().box(10, 20, 30), view="iso", hidden=True)


def box_vertices():
    return np.array([[x, y, z] for x in (-5, 5) for y in (-10, 10) for z in (-15, 15)])


@pytest.mark.parametrize("scale", [1.0, 2.5])
def test_model_points_map_by_the_metadata_view(box_drawing, scale):
    """Every path vertex is a box corner mapped by x = scale (P - o).right,
    y = -scale (P - o).up, with the view read from the document alone."""
    svg = read_svg(box_drawing.svg(scale=scale))
    assert svg.view["scale"] == scale
    corners = svg.project(box_vertices())
    ends = np.array([p for path in svg.paths for s in path.segments for p in (s.start, s.end)])
    assert point_set_distance(ends, corners).max() <= box_drawing.lines.tolerance * scale
    # And all 8 corners are drawn (hidden lines on).
    assert point_set_distance(corners, ends).max() <= box_drawing.lines.tolerance * scale


def test_metadata_view_is_an_orthonormal_right_handed_frame(box_drawing):
    svg = read_svg(box_drawing.svg())
    v = svg.view
    assert set(v) >= {"right", "up", "direction", "origin", "scale"}
    r, u, d = (np.asarray(v[k]) for k in ("right", "up", "direction"))
    assert np.allclose([r @ r, u @ u, d @ d], 1) and abs(r @ u) < 1e-12 and abs(u @ d) < 1e-12
    assert np.allclose(np.cross(r, u), -d)
    assert np.allclose(d, np.array([-1, 1, -1]) / math.sqrt(3))
    assert len(v["origin"]) == 3 and svg.tolerance > 0


def test_viewbox_fits_the_drawing_with_a_margin(box_drawing):
    svg = read_svg(box_drawing.svg())
    x, y, w, h = svg.view_box
    pts = svg.samples()
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    margins = [lo[0] - x, lo[1] - y, x + w - hi[0], y + h - hi[1]]
    size = max(hi - lo)
    assert min(margins) > 0.01 * size, margins
    assert max(margins) < 0.2 * size, margins


def test_width_and_height_in_mm_match_the_viewbox(box_drawing):
    for scale in (1.0, 2.0):
        svg = read_svg(box_drawing.svg(scale=scale))
        assert svg.width.endswith("mm") and svg.height.endswith("mm")
        # One user unit is one mm on paper: the model at `scale` mm per model unit.
        assert float(svg.width[:-2]) == pytest.approx(svg.view_box[2], rel=1e-6)
        assert float(svg.height[:-2]) == pytest.approx(svg.view_box[3], rel=1e-6)


def test_coordinates_have_limited_precision():
    # A model that makes irrational coordinates everywhere: an oblique cylinder.
    drawing = draw(cq.Workplane("XY").cylinder(20, 5), view="1,2,3")
    text = drawing.svg()
    svg = read_svg(text)
    numbers = [m for p in svg.paths for m in re.findall(r"-?\d+\.?\d*", p.d)]
    digits = max(len(n.split(".")[1]) if "." in n else 0 for n in numbers)
    # The tolerance is 1e-5 of the diagonal (~2.2e-4): a tenth of it needs 5 decimals.
    assert digits <= 6, f"{digits} decimals"
    assert not re.search(r"\d{12,}", " ".join(p.d for p in svg.paths))
    for key in ("viewBox", "width", "height"):
        assert not re.search(r"\.\d{8,}", svg.root.get(key)), svg.root.get(key)


def test_classes_groups_and_bodies():
    a = cq.Workplane().box(30, 10, 10).val()
    b = cq.Workplane().box(10, 30, 10).translate((0, 0, 3)).val()
    svg = read_svg(draw(cq.Compound.makeCompound([a, b]), view="iso", hidden=True).svg())
    kinds = {"edge", "smooth", "silhouette", "boundary", "intersection"}
    for p in svg.paths:
        vis = [c for c in p.classes if c in ("visible", "hidden")]
        assert len(vis) == 1 and vis[0] in p.group_classes, (p.classes, p.group_classes)
        assert len([c for c in p.classes if c in kinds]) == 1, p.classes
        assert p.body is not None
    assert {p.body for p in svg.paths} == {0, 1}
    assert svg.select("visible") and svg.select("hidden") and svg.select("intersection")
    # Hidden group first, so visible lines are painted over hidden ones.
    groups = [g.get("class") for g in svg.root.iter() if g.tag.endswith("}g")]
    assert groups.index("hidden") < groups.index("visible")


def test_smooth_edges_classed_smooth_only_when_asked():
    shape = cq.Workplane().box(20, 20, 10).edges("|Z").fillet(3)
    plain = read_svg(draw(shape, view="iso").svg())
    smooth = read_svg(draw(shape, view="iso", smooth=True).svg())
    assert not plain.select("smooth")
    assert smooth.select("visible", "smooth")


def test_stylesheet_present_with_iso_128_styles(box_drawing):
    svg = read_svg(box_drawing.svg())
    css = re.sub(r"\s+", " ", svg.stylesheet)
    for cls in ("visible", "hidden"):
        assert re.search(rf"\.{cls}\s*{{[^}}]*stroke-width", css), cls
    assert re.search(r"\.hidden\s*{[^}]*stroke-dasharray", css)
    assert "fill: none" in css
    wide = float(re.search(r"\.visible\s*{[^}]*stroke-width:\s*([\d.]+)", css).group(1))
    narrow = float(re.search(r"\.hidden\s*{[^}]*stroke-width:\s*([\d.]+)", css).group(1))
    assert wide == pytest.approx(2 * narrow)


def test_save_writes_what_svg_returns(box_drawing, tmp_path):
    out = tmp_path / "box.svg"
    box_drawing.save(out)
    assert out.read_text(encoding="utf-8") == box_drawing.svg()
    assert [p.name for p in tmp_path.iterdir()] == ["box.svg"]


def test_save_into_a_missing_directory_leaves_nothing(box_drawing, tmp_path):
    with pytest.raises(OSError):
        box_drawing.save(tmp_path / "missing" / "box.svg")
    assert list(tmp_path.iterdir()) == []


def test_save_with_unknown_suffix_refused(box_drawing, tmp_path):
    with pytest.raises(InputFileError, match="png"):
        box_drawing.save(tmp_path / "box.png")
    assert list(tmp_path.iterdir()) == []


def test_failed_write_leaves_no_partial_file_and_keeps_the_old_one(box_drawing, tmp_path, monkeypatch):
    out = tmp_path / "box.svg"
    out.write_text("old drawing")

    real_fdopen = os.fdopen

    class Failing:
        def __init__(self, f):
            self.f = f

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.f.close()
            return False

        def write(self, text):
            self.f.write(text[: len(text) // 2])
            raise OSError(28, "No space left on device")

    monkeypatch.setattr(atomic_file.os, "fdopen", lambda fd, *a, **k: Failing(real_fdopen(fd, *a, **k)))
    with pytest.raises(OSError):
        box_drawing.save(out)
    assert [p.name for p in tmp_path.iterdir()] == ["box.svg"]
    assert out.read_text() == "old drawing"


def test_failed_rename_leaves_no_temporary(box_drawing, tmp_path, monkeypatch):
    def refuse(src, dst):
        raise PermissionError(13, "Permission denied", str(dst))

    monkeypatch.setattr(atomic_file.os, "replace", refuse)
    with pytest.raises(OSError):
        box_drawing.save(tmp_path / "box.svg")
    assert list(tmp_path.iterdir()) == []


def test_output_parses_as_xml_with_the_svg_namespace(box_drawing):
    import xml.etree.ElementTree as ET
    root = ET.fromstring(box_drawing.svg().encode())
    assert root.tag == "{http://www.w3.org/2000/svg}svg"
    meta = [e for e in root if e.tag.endswith("metadata")]
    assert len(meta) == 1


def test_empty_view_gives_an_empty_valid_drawing_and_a_warning():
    """Issue 5: nothing to see gives an empty but valid drawing and a warning. (Views
    are orthographic with the origin at the model's centre, so an empty scene is the one
    way to see nothing.)"""
    from illustrator.scene import Scene

    with pytest.warns(UserWarning):
        drawing = draw(Scene(), view="iso")
    svg = read_svg(drawing.svg())
    assert svg.paths == [] and svg.view_box[2] > 0 and svg.view



def _visible_length(drawing) -> float:
    """Total chord length of the visible segments (enough to compare two drawings)."""
    total = 0.0
    for chain in drawing.lines.chains:
        if chain.visible:
            for seg in chain.segments:
                pts = seg[:, :2] / seg[:, 2:]
                total += float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())
    return total


def test_metaballs_hide_lines_and_their_leaving_out_is_said():
    """Seen from behind and above, the metaball cup of samples/teapot_cup.toml stands in
    front of the teapot's body: it hides part of the body's outline, and the drawing warns that the balls'
    own outlines are not drawn (not silently partial)."""
    import dataclasses
    from pathlib import Path

    import importers

    scene = importers.load(Path(__file__).parent.parent / "samples" / "teapot_cup.toml")
    with pytest.warns(UserWarning, match="metaballs are not drawn"):
        with_cup = draw(scene, view="0,-1,-0.3")
    bare = dataclasses.replace(scene, metaballs=None)
    without_cup = draw(bare, view="0,-1,-0.3")
    assert _visible_length(with_cup) < 0.9 * _visible_length(without_cup)


def _edge_on_arc(angle: float) -> np.ndarray:
    """A unit circle's arc from angle 0 to `angle` (< pi) as a rational quadratic
    (w x, w y, w), seen edge-on: its y squashed to 0, so it runs along the x axis."""
    w = np.cos(angle / 2)
    mid = np.array([np.cos(angle / 2), np.sin(angle / 2)]) / w
    points = np.array([[1.0, 0.0], mid, [np.cos(angle), np.sin(angle)]])
    points[:, 1] = 0.0
    weights = np.array([1.0, w, 1.0])
    return np.column_stack([points * weights[:, None], weights])


def test_flat_pieces_are_written_as_lines_out_and_back():
    from illustrator.path_pieces import Line, flat_lines, path_pieces

    # Angle 0 to 2.5 rad, seen edge-on: x runs from 1 down to cos(2.5) = -0.80, monotonic.
    lines = flat_lines(_edge_on_arc(2.5), 1e-3)
    assert [type(p) for p in lines] == [Line]
    assert lines[0].end == pytest.approx([np.cos(2.5), 0.0])
    # A rational cubic on the x axis that runs out to its far end and back: x(t) turns at
    # its middle. Lines go out to the turn (within the tolerance) and back.
    weights = np.array([1.0, 2.0, 2.0, 1.0])
    xs = np.array([0.0, 3.0, 3.0, 1.0])
    cubic = np.column_stack([xs * weights, np.zeros(4), weights])
    lines = flat_lines(cubic, 1e-3)
    assert len(lines) == 2 and lines[-1].end == pytest.approx([1.0, 0.0])
    s = np.linspace(0.0, 1.0, 2001)
    b = np.stack([(1 - s) ** 3, 3 * s * (1 - s) ** 2, 3 * s * s * (1 - s), s ** 3], axis=1)
    turn = ((b @ (xs * weights)) / (b @ weights)).max()
    assert lines[0].end[0] == pytest.approx(turn, abs=1e-3)
    # Off the line by more than a tenth of the tolerance: not flat, fitted as before.
    bent = cubic.copy()
    bent[1, 1] = 1e-3 * weights[1]
    assert flat_lines(bent, 1e-3) is None
    assert all(type(p).__name__ == "Cubic" for p in path_pieces(bent, 1e-3))
