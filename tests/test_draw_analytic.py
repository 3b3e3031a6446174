"""Hidden-line drawings with known answers (issue 5, Tests): a box, a cylinder, a
sphere, a torus, a cylinder through a box, two boxes crossing (CadQuery #593).

Every assertion is on geometry read back from the SVG (tests/svg_reading.py): points
mapped through the documented view of `<metadata>`, path segments sampled densely,
compared with the analytic answer or with an independent OpenCASCADE ray cast."""

from __future__ import annotations

import math

import cadquery as cq
import numpy as np
import pytest

from drawing_checks import compare_with_oracle, dense_samples, robust_mask
from illustrator.drawing import draw
from occ_rays import OccRays, diagonal, edge_curves, sample_curve, section_curves, solids_of
from svg_reading import point_segment_distance, point_set_distance, read_svg


def svg_of(shape, view, **kw):
    drawing = draw(shape, view=view, **kw)
    return drawing, read_svg(drawing.svg())


def segment_set(svg, classes, vertices2, tol):
    """The drawn straight segments as sets of vertex indices (every end must be a
    vertex: a straight edge is one L, not split into pieces)."""
    out = []
    for path in svg.select(*classes):
        for seg in path.segments:
            assert seg.kind == "L", f"{classes}: a {seg.kind} segment where only lines belong: {path.d}"
            ends = []
            for p in (seg.start, seg.end):
                d = np.linalg.norm(vertices2 - p, axis=1)
                k = int(np.argmin(d))
                assert d[k] <= tol, f"segment end {p} is no vertex (nearest {d[k]:.3g} away): {path.d}"
                ends.append(k)
            out.append(frozenset(ends))
    return out


# ----------------------------------------------------------------------------- box

BOX = (10.0, 20.0, 30.0)


def box_vertices():
    a, b, c = (s / 2 for s in BOX)
    return np.array([[x, y, z] for x in (-a, a) for y in (-b, b) for z in (-c, c)])


def box_edges():
    v = box_vertices()
    return [frozenset((i, j)) for i in range(8) for j in range(i + 1, 8)
            if np.count_nonzero(v[i] != v[j]) == 1]


@pytest.fixture(scope="module")
def box_iso():
    return svg_of(cq.Workplane().box(*BOX), "iso", hidden=True)


def test_box_iso_nine_visible_edges_at_exact_positions(box_iso):
    drawing, svg = box_iso
    v = box_vertices()
    d = np.asarray(svg.view["direction"])
    far = int(np.argmax(v @ d))  # the vertex farthest from the eye: its edges are hidden
    expected = [e for e in box_edges() if far not in e]
    tol = drawing.lines.tolerance
    drawn = segment_set(svg, ("visible",), svg.project(v), tol)
    assert sorted(map(sorted, drawn)) == sorted(map(sorted, expected))
    assert len(drawn) == 9


def test_box_iso_three_hidden_edges(box_iso):
    drawing, svg = box_iso
    v = box_vertices()
    far = int(np.argmax(v @ np.asarray(svg.view["direction"])))
    drawn = segment_set(svg, ("hidden",), svg.project(v), drawing.lines.tolerance)
    assert sorted(map(sorted, drawn)) == sorted(map(sorted, [e for e in box_edges() if far in e]))
    assert all(p.has("edge") and p.has("body-0") for p in svg.paths)


def test_box_without_hidden_draws_no_hidden_path():
    _, svg = svg_of(cq.Workplane().box(*BOX), "iso")
    assert not svg.select("hidden") and len(svg.select("visible")) >= 2


def test_box_iso_paths_are_connected_chains(box_iso):
    """The visible lines form a graph with 4 odd vertices (the 3 outline corners joined
    to the near corner, and the near corner): 2 paths at the least; hidden: 2."""
    _, svg = box_iso
    for path in svg.paths:
        assert all(g == 0 for g in path.gaps()), path.d
        assert len(path.subpaths) == 1
    assert len(svg.select("visible")) == 2
    assert len(svg.select("hidden")) == 2


@pytest.mark.parametrize("view", ["front", "top", "right"])
def test_box_axis_views_are_rectangles(view):
    """Seen along an axis, a box is its outline rectangle: 4 edges, nothing doubled
    (the back edges lie under the front ones)."""
    drawing, svg = svg_of(cq.Workplane().box(*BOX), view, hidden=True)
    d = np.asarray(svg.view["direction"])
    p2 = svg.project(box_vertices())
    corners = np.unique(np.round(p2, 9), axis=0)
    assert len(corners) == 4
    pts = dense_samples(svg, (), 0.05)
    lo, hi = corners.min(axis=0), corners.max(axis=0)
    on_outline = np.minimum.reduce([np.abs(pts[:, 0] - lo[0]), np.abs(pts[:, 0] - hi[0]),
                                    np.abs(pts[:, 1] - lo[1]), np.abs(pts[:, 1] - hi[1])])
    assert on_outline.max() <= drawing.lines.tolerance
    length = sum(s.length_estimate() for p in svg.paths for s in p.segments)
    assert length == pytest.approx(2 * np.sum(hi - lo), rel=1e-6), "an edge drawn twice"
    assert not svg.select("hidden"), "hidden edges under visible ones are drawn once, as visible"
    assert abs(d @ d - 1) < 1e-12


# ------------------------------------------------------------------------ cylinder

RADIUS, LENGTH = 5.0, 20.0


@pytest.fixture(scope="module")
def cylinder_front():
    # Axis along Z, seen from the front (along +Y): a rectangle 2R x L.
    return svg_of(cq.Workplane("XY").cylinder(LENGTH, RADIUS), "front", hidden=True)


def test_cylinder_side_silhouettes_and_edges_at_exact_positions(cylinder_front):
    drawing, svg = cylinder_front
    tol = drawing.lines.tolerance
    h = LENGTH / 2
    sil = dense_samples(svg, ("silhouette",), 0.05)
    edges = dense_samples(svg, ("edge",), 0.05)
    # Silhouettes: the lines x = +-R for z in [-L/2, L/2] (SVG y = -z), both covered.
    lines = {"x=+R": (np.array([RADIUS, -h]), np.array([RADIUS, h])),
             "x=-R": (np.array([-RADIUS, -h]), np.array([-RADIUS, h]))}
    d = np.min([point_segment_distance(sil, *ab) for ab in lines.values()], axis=0)
    assert d.max() <= tol
    for name, (a, b) in lines.items():
        probe = a + np.linspace(0, 1, 101)[:, None] * (b - a)
        assert point_set_distance(probe, sil).max() <= 0.05, f"silhouette {name} not covered"
    # Edges: the end circles seen edge-on, the lines z = +-L/2 for x in [-R, R].
    ends = {"top": (np.array([-RADIUS, -h]), np.array([RADIUS, -h])),
            "bottom": (np.array([-RADIUS, h]), np.array([RADIUS, h]))}
    d = np.min([point_segment_distance(edges, *ab) for ab in ends.values()], axis=0)
    assert d.max() <= tol
    for name, (a, b) in ends.items():
        probe = a + np.linspace(0, 1, 101)[:, None] * (b - a)
        assert point_set_distance(probe, edges).max() <= 0.05, f"end circle {name} not covered"
    assert not svg.select("hidden"), "the back halves of the end circles lie under the front ones"


def test_cylinder_side_nothing_drawn_twice(cylinder_front):
    _, svg = cylinder_front
    length = sum(s.length_estimate() for p in svg.paths for s in p.segments)
    assert length == pytest.approx(2 * LENGTH + 4 * RADIUS, rel=1e-6)


def test_cylinder_side_edge_on_circles_are_lines(cylinder_front):
    _, svg = cylinder_front
    kinds = {s.kind for p in svg.select("edge") for s in p.segments}
    assert kinds == {"L"}


def test_no_degenerate_arcs_in_cylinder_views():
    """Arcs with a zero radius are lines in SVG (F.6.2), but a reader must special-case
    them; at least none may be of zero length."""
    for view in ("front", "iso", "top"):
        _, svg = svg_of(cq.Workplane("XY").cylinder(LENGTH, RADIUS), view)
        for p in svg.paths:
            for s in p.segments:
                assert np.linalg.norm(s.end - s.start) > 0 or s.kind != "A", (view, p.d)


def test_cylinder_top_is_one_closed_circle_of_arcs():
    drawing, svg = svg_of(cq.Workplane("XY").cylinder(LENGTH, RADIUS), "top", hidden=True)
    assert len(svg.paths) == 1, [p.d for p in svg.paths]
    path = svg.paths[0]
    assert path.is_closed(drawing.lines.tolerance)
    assert {s.kind for s in path.segments} == {"A"}
    pts = path.sample(65)
    r = np.linalg.norm(pts - svg.project([[0, 0, 0]])[0], axis=1)
    assert np.abs(r - RADIUS).max() <= drawing.lines.tolerance


def test_cylinder_iso_end_circles_are_elliptical_arcs():
    drawing, svg = svg_of(cq.Workplane("XY").cylinder(LENGTH, RADIUS), "iso")
    edges = svg.select("edge")
    assert edges and all(s.kind == "A" for p in edges for s in p.segments)
    # Every sample on a projected end circle: (P - c) in the plane z = +-L/2, |P - c| = R.
    view = svg.view
    right, up = np.asarray(view["right"]), np.asarray(view["up"])
    for p in edges:
        pts = p.sample(33)
        best = np.inf
        for z in (-LENGTH / 2, LENGTH / 2):
            th = np.linspace(0, 2 * np.pi, 20001)
            circle = np.stack([RADIUS * np.cos(th), RADIUS * np.sin(th), np.full_like(th, z)], 1)
            best = min(best, point_set_distance(pts, svg.project(circle)).max())
        assert best <= max(drawing.lines.tolerance, 2e-3), p.d
    sil = svg.select("silhouette")
    assert len(sil) == 2 and all(s.kind == "L" for p in sil for s in p.segments)
    assert abs(right @ up) < 1e-12


# -------------------------------------------------------------------------- sphere

SPHERE_R = 7.0
SPHERE_VIEWS = ["front", "top", "iso", "1,2,3"]


@pytest.fixture(scope="module")
def spheres():
    return {v: svg_of(cq.Workplane().sphere(SPHERE_R), v) for v in SPHERE_VIEWS}


def _sphere_xfail(view, what):
    known = {
        ("iso", "closed"): ("one closed path, but 18 cubics: traced steps are joined only within a "
                            "patch (the outline crosses the octants' sides) and within 1e-2 of the "
                            "tolerance (contour.hpp, kJoinFraction)"),
    }
    reason = known.get((view, what))
    return pytest.param(view, marks=pytest.mark.xfail(strict=True, reason=f"sphere {view}: {reason}")) \
        if reason else view


@pytest.mark.parametrize("view", [_sphere_xfail(v, "radius") for v in SPHERE_VIEWS])
def test_sphere_silhouette_points_at_radius(spheres, view):
    drawing, svg = spheres[view]
    pts = svg.samples(per_segment=33)
    assert len(pts) and all(p.has("silhouette") for p in svg.paths)
    r = np.linalg.norm(pts - svg.project([[0, 0, 0]])[0], axis=1)
    assert np.abs(r - SPHERE_R).max() <= drawing.lines.tolerance


@pytest.mark.parametrize("view", [_sphere_xfail(v, "coverage") for v in SPHERE_VIEWS])
def test_sphere_silhouette_covers_the_circle(spheres, view):
    drawing, svg = spheres[view]
    c = svg.project([[0, 0, 0]])[0]
    th = np.linspace(0, 2 * np.pi, 721)
    circle = c + SPHERE_R * np.stack([np.cos(th), np.sin(th)], axis=1)
    drawn = dense_samples(svg, ("silhouette",), 0.02)
    assert point_set_distance(circle, drawn).max() <= 0.05


@pytest.mark.parametrize("view", [_sphere_xfail(v, "closed") for v in SPHERE_VIEWS])
def test_sphere_silhouette_is_one_closed_path(spheres, view):
    drawing, svg = spheres[view]
    assert len(svg.paths) == 1
    assert svg.paths[0].is_closed(drawing.lines.tolerance)
    assert all(g == 0 for g in svg.paths[0].gaps())
    assert len(svg.paths[0].segments) <= 16


# --------------------------------------------------------------------------- torus

TORUS_R, TORUS_r = 10.0, 3.0
TORUS_VIEW = "0.3,1,-0.4"  # low enough that 41% of the inner contour is hidden


def torus_contour(d, n=20000):
    """Points where the torus normal is perpendicular to d, by dense sampling in u: for
    each u the two v with cos v (cos u dx + sin u dy) + sin v dz = 0."""
    u = np.linspace(0, 2 * np.pi, n)
    a = np.cos(u) * d[0] + np.sin(u) * d[1]
    branches = []
    for shift in (0.0, np.pi):
        v = np.arctan2(-a, d[2]) + shift
        rho = TORUS_R + TORUS_r * np.cos(v)
        branches.append(np.stack([rho * np.cos(u), rho * np.sin(u), TORUS_r * np.sin(v)], axis=1))
    return branches


def torus_hidden(points, toward_eye, t_min):
    """Does the ray P + t e (t > t_min) meet the torus? Roots of its quartic."""
    e = toward_eye / np.linalg.norm(toward_eye)
    out = np.zeros(len(points), dtype=bool)
    R2, r2 = TORUS_R ** 2, TORUS_r ** 2
    for k, p in enumerate(points):
        s = np.array([1.0, 2 * p @ e, p @ p + R2 - r2])  # |Q|^2 + R^2 - r^2 in t
        q = np.array([e[0] ** 2 + e[1] ** 2, 2 * (p[0] * e[0] + p[1] * e[1]), p[0] ** 2 + p[1] ** 2])
        poly = np.polysub(np.polymul(s, s), 4 * R2 * q)
        roots = np.roots(poly)
        real = roots[np.abs(roots.imag) < 1e-7].real
        out[k] = bool(np.any(real > t_min))
    return out


@pytest.fixture(scope="module")
def torus_drawing():
    return svg_of(cq.Solid.makeTorus(TORUS_R, TORUS_r), TORUS_VIEW)


def test_torus_outline_lies_on_the_analytic_contour(torus_drawing):
    drawing, svg = torus_drawing
    assert svg.paths and all(p.has("silhouette") for p in svg.paths), "a torus has no drawn edges"
    d = np.asarray(svg.view["direction"])
    contour = np.concatenate([svg.project(b) for b in torus_contour(d)])
    drawn = dense_samples(svg, ("visible",), 0.01)
    # Contour samples are < 2 pi 13 / 20000 = 0.004 apart: chord distance well below.
    assert point_set_distance(drawn, contour).max() <= 0.005


def _torus_contour_states(svg):
    d = np.asarray(svg.view["direction"])
    out = []
    for branch in torus_contour(d, 4000):
        hidden = torus_hidden(branch, -d, 1e-3)
        out.append((svg.project(branch), hidden))
    return out


def test_torus_visible_contour_is_drawn(torus_drawing):
    """Contour points that the quartic ray test finds visible are drawn visible."""
    drawing, svg = torus_drawing
    drawn = dense_samples(svg, ("visible",), 0.01)
    for p2, hidden in _torus_contour_states(svg):
        keep = ~hidden & robust_mask(hidden)
        gap = point_set_distance(p2[keep], drawn)
        assert gap.max() <= 0.01, f"visible contour not drawn near {p2[keep][np.argmax(gap)]}"


def test_torus_hidden_contour_is_not_drawn_visible(torus_drawing):
    drawing, svg = torus_drawing
    states = _torus_contour_states(svg)
    visible = np.concatenate([p2[~h] for p2, h in states])
    hidden = np.concatenate([p2[h & robust_mask(h, 5)] for p2, h in states])
    lone = hidden[point_set_distance(hidden, visible) > 0.05]  # not under a visible point
    drawn = dense_samples(svg, ("visible",), 0.01)
    assert len(lone) and point_set_distance(lone, drawn).min() > 0.01


# ------------------------------------------------------- bodies passing through bodies

def occ_hidden_of(shape, d):
    rays = OccRays(shape)
    eps = 1e-6 * diagonal(shape)
    return lambda pts: rays.nearest_hits(pts, -np.asarray(d), eps) < np.inf


def cylinder_silhouettes(d, radius, x0, x1, spacing):
    """The silhouette lines of the cylinder y^2 + z^2 = r^2, x in [x0, x1], seen along d:
    where the normal (0, cos t, sin t) is perpendicular to d."""
    t = math.atan2(-d[1], d[2])  # cos t dy + sin t dz = 0
    out = []
    for angle in (t, t + math.pi):
        n = max(8, int((x1 - x0) / spacing) + 1)
        x = np.linspace(x0, x1, n)
        out.append(np.stack([x, np.full(n, radius * math.cos(angle)),
                             np.full(n, radius * math.sin(angle))], axis=1))
    return out


def box_and_cylinder(fused: bool):
    box = cq.Workplane().box(20, 20, 20)
    cyl = cq.Workplane("YZ").cylinder(40, 5)  # axis X, x in [-20, 20]
    if fused:
        return box.union(cyl).val()
    return cq.Compound.makeCompound([box.val(), cyl.val()])


def oracle_lines(shape, d, spacing, extra=()):
    lines = [sample_curve(a, spacing) for _, a in edge_curves(shape)]
    lines += [sample_curve(a, spacing) for a in section_curves(solids_of(shape))]
    return lines + list(extra)


CROSSING_VIEWS = ["iso", "1,-2,1.3", "-0.7,0.4,-1", "2,1,-0.5"]


@pytest.mark.parametrize("fused", [False, True], ids=["separate", "fused"])
@pytest.mark.parametrize("view", CROSSING_VIEWS)
def test_cylinder_through_box_against_occ_rays(fused, view):
    shape = box_and_cylinder(fused)
    drawing, svg = svg_of(shape, view, hidden=True)
    d = np.asarray(svg.view["direction"])
    spacing = 0.05
    sil = [s[(s[:, 0] < -10) | (s[:, 0] > 10)] if fused else s
           for s in cylinder_silhouettes(d, 5.0, -20, 20, spacing)]
    # Fused: each silhouette line is two stubs; sampled apart so that neighbours differ.
    if fused:
        sil = [part for s in sil for part in (s[s[:, 0] < 0], s[s[:, 0] > 0])]
    lines = oracle_lines(shape, d, spacing, sil)
    result = compare_with_oracle(svg, lines, occ_hidden_of(shape, d), tol=0.1, check_hidden=True)
    assert not (result.missing_visible or result.false_visible or result.missing_hidden), result.summary()


@pytest.mark.parametrize("view", ["iso", "1,-2,1.3"])
def test_cylinder_through_separate_box_draws_intersection_curves(view):
    drawing, svg = svg_of(box_and_cylinder(False), view, hidden=True)
    inter = svg.select("intersection")
    assert inter, "no intersection curve drawn"
    assert all(s.kind == "A" for p in inter for s in p.segments), "intersection circles as arcs"
    # Both circles x = +-10, r = 5, drawn (visible or hidden) all the way round.
    th = np.linspace(0, 2 * np.pi, 361)
    drawn = dense_samples(svg, ("intersection",), 0.02)
    visible_other = dense_samples(svg, ("visible",), 0.02)
    for x in (-10.0, 10.0):
        circle = svg.project(np.stack([np.full_like(th, x), 5 * np.cos(th), 5 * np.sin(th)], 1))
        gap = np.minimum(point_set_distance(circle, drawn), point_set_distance(circle, visible_other))
        assert gap.max() <= 0.05, f"circle x={x} not drawn near {circle[np.argmax(gap)]}"


BOX_A = ((30.0, 10.0, 10.0), (0.0, 0.0, 0.0))
BOX_B = ((10.0, 30.0, 10.0), (0.0, 0.0, 3.0))


def crossing_boxes():
    """CadQuery issue #593: two boxes passing through each other, separate solids."""
    a = cq.Workplane().box(*BOX_A[0]).translate(BOX_A[1]).val()
    b = cq.Workplane().box(*BOX_B[0]).translate(BOX_B[1]).val()
    return cq.Compound.makeCompound([a, b])


@pytest.mark.parametrize("view", CROSSING_VIEWS)
def test_crossing_boxes_against_occ_rays(view):
    shape = crossing_boxes()
    drawing, svg = svg_of(shape, view, hidden=True)
    d = np.asarray(svg.view["direction"])
    lines = oracle_lines(shape, d, 0.05)
    result = compare_with_oracle(svg, lines, occ_hidden_of(shape, d), tol=0.1, check_hidden=True)
    assert not (result.missing_visible or result.false_visible or result.missing_hidden), result.summary()
    assert svg.select("intersection"), "the boxes' intersection lines are drawn"
    assert all(s.kind == "L" for p in svg.paths for s in p.segments)


def test_crossing_boxes_no_polyline_of_tiny_lines():
    """Every straight line drawn is a whole edge piece, not many tiny L: the segment
    count stays near the number of edge pieces."""
    drawing, svg = svg_of(crossing_boxes(), "iso", hidden=True)
    segs = [s for p in svg.paths for s in p.segments]
    lengths = np.array([s.length_estimate() for s in segs])
    assert len(segs) <= 3 * (24 + 12)
    assert lengths.min() > 0.2, f"tiny segment of length {lengths.min():.3g}"


def test_prepared_scene_is_drawn_alike_in_every_view():
    """`prepare` builds the ray scene and the curved patches once; drawings of the
    prepared scene reuse them and come out as drawings of a fresh scene do."""
    import importers
    from illustrator import prepare

    shape = cq.Workplane().box(20, 14, 10).faces(">Z").workplane().hole(6).val()
    prepared = prepare(importers.load(shape, intersections=True))
    structures = prepared._ray_scene, prepared._curved_patches
    assert all(s is not None for s in structures)
    for view in ("front", "iso", "top"):
        fresh = importers.load(shape, intersections=True)
        assert draw(prepared, view=view, hidden=True).svg() == draw(fresh, view=view, hidden=True).svg()
    assert (prepared._ray_scene, prepared._curved_patches) == structures
