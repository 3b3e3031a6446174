"""Newell-style Bezier patch text: the .bpt format and Newell's indexed tea-set format.

.bpt (blank lines are ignored everywhere)::

    N              the number of patches
    m n            per patch: its degrees, m in u and n in v,
    x y z          then (m+1)(n+1) control points, one per line, row-major:
    ...            the point on line k = i (n+1) + j (from 0) is P_ij, i = 0..m along u

Newell's indexed format (teapot.txt, teacup.txt, teaspoon.txt)::

    N              the number of patches
    a,b,...,p      per patch: 16 comma-separated 1-based vertex indices of a bicubic
                   net, row-major as above (index k = 4 i + j is P_ij)
    V              the number of vertices
    x,y,z          V vertices

`read_bpt` tells the two apart by content, not by suffix: in Newell's format the line
after the patch count holds commas, in .bpt it holds the two degrees. `read_newell`
reads only Newell's format.

Each patch becomes a Face with one polynomial Patch (weights 1) on [0, 1]^2 and, as its
one outer trim loop, the boundary of [0, 1]^2 counter-clockwise. Patches are kept as
given: collapsed edges (the teapot's lid knob and bottom centre repeat one vertex) are
legitimate geometry. Neither format says which side is outside, so faces are not
flagged `reversed`; in Newell's teapot, dS/du x dS/dv points into the pot.
"""

from __future__ import annotations

import math
import os
import uuid
from pathlib import Path

import numpy as np

from illustrator import MAX_DEGREE
from illustrator.errors import InputFileError
from illustrator.scene import Body, CurveSegment, Face, ParameterMap, Patch, Scene, TrimLoop

from .text_files import read_text

# The corners of [0, 1]^2 counter-clockwise: the trim loop of an untrimmed patch.
UNIT_SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])

NEWELL_NET = 16  # vertex indices per patch in Newell's format: a bicubic 4 x 4 net


class _Lines:
    """The file's non-blank lines with their 1-based line numbers, read front to back."""

    def __init__(self, path: Path, text: str):
        self.path = path
        self.items = [(k, s.strip()) for k, s in enumerate(text.splitlines(), 1) if s.strip()]
        self.pos = 0

    def error(self, line: int, message: str) -> InputFileError:
        return InputFileError(f"{self.path}, line {line}: {message}")

    def next(self, what: str) -> tuple[int, str]:
        if self.pos == len(self.items):
            last = self.items[-1][0]
            raise InputFileError(f"{self.path}: the file is truncated: it ends at line {last}, "
                                 f"where {what} should follow")
        self.pos += 1
        return self.items[self.pos - 1]

    def expect_end(self, what: str) -> None:
        if self.pos < len(self.items):
            line, text = self.items[self.pos]
            raise self.error(line, f"unexpected '{text[:40]}' after {what}: the count is wrong "
                                   "or the file holds something else")

    def count(self, what: str) -> tuple[int, int]:
        """A line holding one integer >= 1; returns (line number, value)."""
        line, text = self.next(what)
        try:
            value = int(text)
        except ValueError:
            raise self.error(line, f"expected {what} (one integer), found '{text[:40]}'") from None
        if value < 1:
            raise self.error(line, f"{what} must be at least 1, found {value}")
        return line, value

    def point(self, what: str, separator: str | None) -> np.ndarray:
        """A line holding x, y, z: three finite numbers split by `separator`."""
        line, text = self.next(what)
        fields = text.split(separator)
        if len(fields) != 3:
            raise self.error(line, f"expected {what} as three numbers x y z, found '{text[:40]}'")
        try:
            xyz = [float(f) for f in fields]
        except ValueError:
            raise self.error(line, f"{what} is not three numbers: '{text[:40]}'") from None
        if not all(math.isfinite(c) for c in xyz):
            raise self.error(line, f"{what} is not finite: '{text[:40]}'")
        return np.array(xyz)


def patch_face(points: np.ndarray, body: int) -> Face:
    """An untrimmed Bezier face from control points (m+1, n+1, 3), P_ij at [i, j]."""
    homogeneous = np.concatenate([points, np.ones(points.shape[:2] + (1,))], axis=2)
    patch = Patch(homogeneous, ParameterMap(0.0, 1.0), ParameterMap(0.0, 1.0))
    corners = np.column_stack([UNIT_SQUARE, np.ones(4)])
    sides = [CurveSegment(np.stack([corners[k], corners[(k + 1) % 4]]), ParameterMap(0.0, 1.0))
             for k in range(4)]
    return Face(patches=[patch], loops=[TrimLoop(sides, is_outer=True)], surface_type="bezier",
                body=body)


def _scene(path: Path, nets: list[np.ndarray]) -> Scene:
    return Scene(faces=[patch_face(p, 0) for p in nets], bodies=[Body(path.stem)],
                 source=str(path))


def _read_bpt_nets(lines: _Lines) -> list[np.ndarray]:
    _, count = lines.count("the number of patches")
    nets = []
    for k in range(1, count + 1):
        line, text = lines.next(f"the degrees 'm n' of patch {k} of {count}")
        try:
            m, n = (int(f) for f in text.split())
        except ValueError:
            raise lines.error(line, f"expected the degrees of patch {k} as two integers 'm n', "
                                    f"found '{text[:40]}'") from None
        if not (1 <= m <= MAX_DEGREE and 1 <= n <= MAX_DEGREE):
            raise lines.error(line, f"the degrees of patch {k} must be between 1 and "
                                    f"{MAX_DEGREE}, found {m} {n}")
        size = (m + 1) * (n + 1)
        points = [lines.point(f"control point {c} of {size} of patch {k}", None)
                  for c in range(1, size + 1)]
        nets.append(np.array(points).reshape(m + 1, n + 1, 3))
    lines.expect_end(f"the {count} patches the file announces")
    return nets


def _read_newell_nets(lines: _Lines) -> list[np.ndarray]:
    _, count = lines.count("the number of patches")
    tables = []
    for k in range(1, count + 1):
        line, text = lines.next(f"the vertex indices of patch {k} of {count}")
        fields = text.split(",")
        try:
            indices = [int(f) for f in fields]
        except ValueError:
            raise lines.error(line, f"expected {NEWELL_NET} comma-separated vertex indices for "
                                    f"patch {k}, found '{text[:40]}'") from None
        if len(indices) != NEWELL_NET:
            raise lines.error(line, f"expected {NEWELL_NET} vertex indices for patch {k}, "
                                    f"found {len(indices)}")
        tables.append((line, k, indices))
    _, vertex_count = lines.count("the number of vertices")
    vertices = np.array([lines.point(f"vertex {v} of {vertex_count}", ",")
                         for v in range(1, vertex_count + 1)])
    lines.expect_end(f"the {vertex_count} vertices the file announces")
    for line, k, indices in tables:
        bad = [i for i in indices if not 1 <= i <= vertex_count]
        if bad:
            raise lines.error(line, f"patch {k} refers to vertex {bad[0]}, but the vertices "
                                    f"are numbered 1 to {vertex_count}")
    return [vertices[np.array(indices) - 1].reshape(4, 4, 3) for _, _, indices in tables]


def read_bpt(path) -> Scene:
    """The patches of a .bpt file, or of a file in Newell's indexed format (told apart by
    content), as one body named after the file."""
    path = Path(path)
    lines = _Lines(path, read_text(path))
    newell = len(lines.items) > 1 and "," in lines.items[1][1]
    return _scene(path, _read_newell_nets(lines) if newell else _read_bpt_nets(lines))


def read_newell(path) -> Scene:
    """The patches of a file in Newell's indexed format (teapot.txt and its kin)."""
    path = Path(path)
    return _scene(path, _read_newell_nets(_Lines(path, read_text(path))))


def write_bpt(scene_or_patches, path) -> None:
    """Write a Scene's patches (or a list of Patch) as .bpt, atomically: the file appears
    complete or not at all. Numbers are written in shortest round-trip form, so reading
    the file back gives the same control points exactly. Raises ValueError for rational
    patches (.bpt holds no weights) or when there is nothing to write."""
    if isinstance(scene_or_patches, Scene):
        patches = [p for f in scene_or_patches.faces for p in f.patches]
    else:
        patches = list(scene_or_patches)
    if not patches:
        raise ValueError("nothing to write: no patches")
    out = [f"{len(patches)}\n"]
    for k, patch in enumerate(patches):
        h = np.asarray(patch.control_points, dtype=np.float64)
        w = h[..., 3]
        if not np.all(w == w.flat[0]):
            raise ValueError(f"patch {k} is rational (unequal weights): .bpt cannot hold it")
        m, n = h.shape[0] - 1, h.shape[1] - 1
        out.append(f"{m} {n}\n")
        for x, y, z in (h[..., :3] / w[..., None]).reshape(-1, 3).tolist():
            out.append(f"{x!r} {y!r} {z!r}\n")
    path = Path(path)
    temporary = path.with_name(f".{path.name}.{uuid.uuid4().hex[:8]}.tmp")
    try:
        with open(temporary, "x", encoding="ascii", newline="\n") as f:
            f.writelines(out)
        os.replace(temporary, path)
    finally:
        temporary.unlink(missing_ok=True)
