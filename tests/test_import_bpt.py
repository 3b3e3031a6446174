"""Newell-style Bezier patch files: the tea set loads with the patch counts SOURCES.md
states, both formats agree, the ordering convention holds, writing round-trips exactly,
and bad files fail with one sentence naming the file and the line."""

import os
from pathlib import Path

import numpy as np
import pytest

import importers
from illustrator import bernstein
from illustrator.errors import InputFileError
from illustrator.scene import MapKind, ParameterMap, Patch, Scene
from importers.bpt import read_bpt, read_newell, write_bpt

# de Casteljau on values of order 1..4: a few ulps.
EVAL_TOL = 1e-14

# Patch counts stated in ../shared/data/SOURCES.md ("Bezier patch data").
TEA_SET = [("teapot.bpt", 32), ("teapot.txt", 32), ("teacup.txt", 26), ("teaspoon.txt", 16)]

# SOURCES.md: the teapot's lid knob (patches 21-24) and bottom centre (29-32), counted from
# 1, repeat one vertex along a whole row of their nets.
COLLAPSED_PATCHES = [21, 22, 23, 24, 29, 30, 31, 32]


def evaluate(patch: Patch, u: float, v: float) -> np.ndarray:
    """S(u, v) of a rational patch, by de Casteljau along v for each row, then along u."""
    h = patch.control_points
    rows = np.array([[bernstein.evaluate(h[i, :, c], v) for c in range(4)]
                     for i in range(h.shape[0])])
    point = np.array([bernstein.evaluate(rows[:, c], u) for c in range(4)])
    return point[:3] / point[3]


def write(tmp_path: Path, text: str, name: str = "case.bpt") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def bpt_text(nets) -> str:
    """.bpt text of control nets (m+1, n+1, 3), written the straightforward way."""
    out = [f"{len(nets)}"]
    for net in nets:
        out.append(f"{net.shape[0] - 1} {net.shape[1] - 1}")
        out += [" ".join(repr(float(c)) for c in p) for p in net.reshape(-1, 3)]
    return "\n".join(out) + "\n"


@pytest.mark.parametrize("name,count", TEA_SET)
def test_tea_set_patch_counts(shared_data, name, count):
    scene = read_bpt(shared_data / "bezier" / name)
    assert scene.patch_count == len(scene.faces) == count
    assert [b.name for b in scene.bodies] == [Path(name).stem]
    for face in scene.faces:
        (patch,) = face.patches
        assert face.surface_type == "bezier" and face.body == 0 and not face.reversed
        assert patch.control_points.shape == (4, 4, 4)
        assert np.all(patch.control_points[..., 3] == 1.0)
        assert patch.u_map == patch.v_map == ParameterMap(0.0, 1.0, MapKind.LINEAR)


def test_teapot_formats_agree(shared_data):
    bpt = read_bpt(shared_data / "bezier" / "teapot.bpt")
    newell = read_newell(shared_data / "bezier" / "teapot.txt")
    # Both files list each net row-major in the same order, so no reordering is needed.
    for a, b in zip(bpt.faces, newell.faces, strict=True):
        np.testing.assert_array_equal(a.patches[0].control_points, b.patches[0].control_points)


def test_read_bpt_detects_newell_format(shared_data):
    path = shared_data / "bezier" / "teacup.txt"
    for a, b in zip(read_bpt(path).faces, read_newell(path).faces, strict=True):
        np.testing.assert_array_equal(a.patches[0].control_points, b.patches[0].control_points)


@pytest.mark.parametrize("name", ["teapot.bpt", "teapot.txt"])
def test_collapsed_patches_load_unchanged(shared_data, name):
    faces = read_bpt(shared_data / "bezier" / name).faces
    for k in COLLAPSED_PATCHES:
        row = faces[k - 1].patches[0].control_points[0]
        assert np.all(row == row[0]), f"patch {k}"
    others = [f for k, f in enumerate(faces, 1) if k not in COLLAPSED_PATCHES]
    assert all(np.ptp(f.patches[0].control_points[0, :, :3], axis=0).max() > 0 for f in others)


def test_row_major_order_with_u_along_rows(tmp_path):
    # Degrees 1 x 2: point k of the file is P_ij with k = 3 i + j; tag each point by k.
    points = [(k, 10.0 + k, 20.0 + k) for k in range(6)]
    text = "1\n1 2\n" + "".join(f"{x} {y} {z}\n" for x, y, z in points)
    h = read_bpt(write(tmp_path, text)).faces[0].patches[0].control_points
    assert h.shape == (2, 3, 4)
    for i in range(2):
        for j in range(3):
            assert tuple(h[i, j, :3]) == points[3 * i + j]


def test_bilinear_patch_evaluates_to_hand_formula(tmp_path):
    # P_ij = (i, j, i j): S(u, v) = (u, v, u v) exactly.
    scene = read_bpt(write(tmp_path, "1\n1 1\n0 0 0\n0 1 0\n1 0 0\n1 1 1\n"))
    patch = scene.faces[0].patches[0]
    for u, v in [(0.3, 0.7), (0.5, 0.5), (0.9, 0.1)]:
        np.testing.assert_allclose(evaluate(patch, u, v), [u, v, u * v], atol=EVAL_TOL)


def test_teapot_corners_and_edge_midpoints_on_surface(shared_data):
    for face in read_bpt(shared_data / "bezier" / "teapot.bpt").faces:
        patch = face.patches[0]
        p = patch.control_points[..., :3]
        for u, v in [(0, 0), (1, 0), (0, 1), (1, 1)]:
            np.testing.assert_allclose(evaluate(patch, u, v), p[3 * u, 3 * v], atol=EVAL_TOL)
        # The middle of a cubic edge is (P0 + 3 P1 + 3 P2 + P3) / 8: along j at u = 0 ...
        np.testing.assert_allclose(evaluate(patch, 0.0, 0.5),
                                   (p[0, 0] + 3 * p[0, 1] + 3 * p[0, 2] + p[0, 3]) / 8, atol=EVAL_TOL)
        # ... and along i at v = 0.
        np.testing.assert_allclose(evaluate(patch, 0.5, 0.0),
                                   (p[0, 0] + 3 * p[1, 0] + 3 * p[2, 0] + p[3, 0]) / 8, atol=EVAL_TOL)


def test_boundary_loop_is_the_unit_square_counter_clockwise(shared_data):
    for face in read_bpt(shared_data / "bezier" / "teaspoon.txt").faces:
        (loop,) = face.loops
        assert loop.is_outer and len(loop.segments) == 4
        ends = []
        for seg in loop.segments:
            assert seg.degree == 1 and seg.control_points.shape == (2, 3)
            assert np.all(seg.control_points[:, 2] == 1.0)
            ends.append(seg.control_points[:, :2])
        for a, b in zip(ends, ends[1:] + ends[:1]):
            np.testing.assert_array_equal(a[1], b[0])  # closed: each side starts where the last ended
        corners = np.array([e[0] for e in ends])
        assert {tuple(c) for c in corners} == {(0, 0), (1, 0), (0, 1), (1, 1)}
        # Straight sides: the loop is its polygon, and the shoelace area is exact.
        x, y = corners[:, 0], corners[:, 1]
        area = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
        assert area == 1.0


def test_round_trip_of_the_teapot_is_exact(shared_data, tmp_path):
    scene = read_bpt(shared_data / "bezier" / "teapot.bpt")
    write_bpt(scene, tmp_path / "copy.bpt")
    again = read_bpt(tmp_path / "copy.bpt")
    for a, b in zip(scene.faces, again.faces, strict=True):
        np.testing.assert_array_equal(a.patches[0].control_points, b.patches[0].control_points)


def test_round_trip_of_awkward_numbers_and_degrees_is_exact(tmp_path):
    rng = np.random.default_rng(7)
    nets = [rng.standard_normal((3, 5, 3)) * 10.0 ** rng.integers(-300, 300, (3, 5, 3)),
            np.array([[[0.1 + 0.2, -0.0, 1 / 3], [1e-310, 2.0 ** 60, -7.0]],
                      [[np.pi, -np.e, 1e300], [5e-324, -1.5, 0.0]]])]
    scene = read_bpt(write(tmp_path, bpt_text(nets)))
    write_bpt([f.patches[0] for f in scene.faces], tmp_path / "copy.bpt")
    again = read_bpt(tmp_path / "copy.bpt")
    for net, face in zip(nets, again.faces, strict=True):
        got = face.patches[0].control_points[..., :3]
        np.testing.assert_array_equal(got, net)
        assert np.array_equal(np.signbit(got), np.signbit(net))  # -0.0 stays -0.0


def test_write_refuses_rational_patches_and_nothing(tmp_path):
    h = np.ones((2, 2, 4))
    h[0, 0, 3] = 2.0
    with pytest.raises(ValueError, match="rational"):
        write_bpt([Patch(h, ParameterMap(0, 1), ParameterMap(0, 1))], tmp_path / "r.bpt")
    with pytest.raises(ValueError, match="no patches"):
        write_bpt(Scene(), tmp_path / "e.bpt")
    assert not list(tmp_path.iterdir())


def test_failed_write_leaves_old_file_and_no_litter(tmp_path, monkeypatch):
    target = write(tmp_path, "old contents\n", "out.bpt")
    patch = Patch(np.ones((2, 2, 4)), ParameterMap(0, 1), ParameterMap(0, 1))

    def fail(*args):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", fail)
    with pytest.raises(OSError, match="disk full"):
        write_bpt([patch], target)
    assert target.read_text() == "old contents\n"
    assert [p.name for p in tmp_path.iterdir()] == ["out.bpt"]


def test_load_dispatches_bpt():
    samples = Path(__file__).resolve().parents[1] / "samples"
    assert importers.load(samples / "teapot.bpt").patch_count == 32
    assert importers.load(samples / "ground.bpt").patch_count == 1


def test_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="nope.bpt"):
        read_bpt(tmp_path / "nope.bpt")


def test_directory(tmp_path):
    with pytest.raises(InputFileError, match="directory"):
        read_bpt(tmp_path)


@pytest.mark.parametrize("text", ["", "\n  \n"])
def test_empty_file(tmp_path, text):
    with pytest.raises(InputFileError, match="empty"):
        read_bpt(write(tmp_path, text))


def test_not_text(tmp_path):
    path = tmp_path / "binary.bpt"
    path.write_bytes(b"2\n\xff\xfe\x00\x01")
    with pytest.raises(InputFileError, match="not a text file"):
        read_bpt(path)


# (.bpt text, the line the message must name, a phrase it must hold)
BAD_BPT = [
    ("two\n", 1, "number of patches"),
    ("0\n", 1, "at least 1"),
    ("1\n3\n", 2, "two integers"),
    ("1\n1 x\n", 2, "two integers"),
    ("1\n0 1\n0 0 0\n1 1 1\n", 2, "between 1 and"),
    ("1\n1 1\n0 0 0\n0 1 0\n1 0 0 5\n1 1 1\n", 5, "three numbers"),
    ("1\n1 1\n0 0 0\n0 1 0\n1 zero 0\n1 1 1\n", 5, "not three numbers"),
    ("1\n1 1\n0 0 0\n\n0 1 0\n1 0 nan\n1 1 1\n", 6, "not finite"),
    ("1\n1 1\n0 0 0\n0 1 0\n1 0 0\n1 1 1\n1 1\n", 7, "count is wrong"),
]


@pytest.mark.parametrize("text,line,phrase", BAD_BPT)
def test_bad_bpt_names_file_and_line(tmp_path, text, line, phrase):
    with pytest.raises(InputFileError, match=rf"case\.bpt, line {line}: .*{phrase}"):
        read_bpt(write(tmp_path, text))


def test_truncated_bpt(shared_data, tmp_path):
    lines = (shared_data / "bezier" / "teapot.bpt").read_text().splitlines()
    cut = len(lines) // 2
    with pytest.raises(InputFileError, match=rf"truncated: it ends at line {cut}"):
        read_bpt(write(tmp_path, "\n".join(lines[:cut]) + "\n"))


def test_patch_count_too_large(tmp_path):
    with pytest.raises(InputFileError, match=r"ends at line 6, where the degrees 'm n' of patch 2"):
        read_bpt(write(tmp_path, "2\n1 1\n0 0 0\n0 1 0\n1 0 0\n1 1 1\n"))


NET = ",".join(str(k) for k in range(1, 17))
VERTICES = "".join(f"{k},0,0\n" for k in range(16))

# (Newell text, the line the message must name, a phrase it must hold)
BAD_NEWELL = [
    (f"1\n{NET},17\n16\n{VERTICES}", 2, "indices for patch 1, found 17"),
    (f"1\n{NET.replace('5', 'five')}\n16\n{VERTICES}", 2, "comma-separated"),
    (f"1\n{NET.replace('16', '99')}\n16\n{VERTICES}", 2, "vertex 99"),
    (f"1\n{NET}\n16\n{VERTICES.replace('3,0,0', '3,0')}", 7, "three numbers"),
    (f"1\n{NET}\n16\n{VERTICES.replace('3,0,0', '3,inf,0')}", 7, "not finite"),
    (f"2\n{NET}\n16\n{VERTICES}", 3, "indices for patch 2, found 1"),
    (f"1\n{NET}\n15\n{VERTICES}", 19, "count is wrong"),
]


@pytest.mark.parametrize("text,line,phrase", BAD_NEWELL)
def test_bad_newell_names_file_and_line(tmp_path, text, line, phrase):
    with pytest.raises(InputFileError, match=rf"case\.txt, line {line}: .*{phrase}"):
        read_newell(write(tmp_path, text, "case.txt"))


def test_truncated_newell(tmp_path):
    with pytest.raises(InputFileError, match=r"truncated: .*vertex 11 of 16"):
        read_newell(write(tmp_path, f"1\n{NET}\n16\n" + "".join(VERTICES.splitlines(True)[:10]),
                          "case.txt"))
