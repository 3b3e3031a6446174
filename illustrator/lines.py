"""Drawing lines as stacked arrays: the rational 3D segments a view's hidden-line pass
works on (model edges, body/body intersections, silhouettes), one table for all of them.

Line c is rows first[c] .. first[c] + size[c] - 1 of `points3` (w x, w y, w z, w), a
rational Bézier segment of degree size[c] - 1 on [0, 1]. The rows of a table need not be
in line order: selecting lines shares the rows. The kernel takes the same (points, first,
size) triple, so a table goes to it without copying; numpy gathers the nets of one size
with one fancy index (`by_size`), which replaces a Python loop over lines per step.

The model's edges and intersections do not depend on the view: `model_lines` builds
them once per scene and keeps them on it.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .scene import Scene

KINDS = ("edge", "smooth", "boundary", "intersection", "silhouette")
EDGE, SMOOTH, BOUNDARY, INTERSECTION, SILHOUETTE = range(len(KINDS))


def _int64(values) -> np.ndarray:
    return np.ascontiguousarray(values, dtype=np.int64)


@dataclass(frozen=True)
class Lines:
    """Rational 3D segments: line c is `net(c)`, of kind KINDS[kind[c]], on body[c];
    own[c] is the face a silhouette lies on (rays from it graze that face), -1 for none;
    leaving[c] the one or two faces an edge bounds, -1 padded ((n, 2)): a ray from the
    edge that meets one of them close by, leaving it, started inside the solid by the
    model's tolerance (hlr.hidden_at)."""

    points3: np.ndarray  # (N, 4)
    first: np.ndarray  # (n,) int64
    size: np.ndarray  # (n,) int64
    kind: np.ndarray  # (n,) int64, index into KINDS
    body: np.ndarray  # (n,) int64
    own: np.ndarray  # (n,) int64
    leaving: np.ndarray  # (n, 2) int64

    def __len__(self) -> int:
        return len(self.first)

    def net(self, c: int) -> np.ndarray:
        """Line c's homogeneous control points (size[c], 4)."""
        return self.points3[self.first[c]:self.first[c] + self.size[c]]

    def take(self, which):
        """The lines selected by a mask or by indices, in that order (rows shared; of the
        same class: Candidates keep their projections)."""
        return replace(self, first=self.first[which], size=self.size[which], kind=self.kind[which],
                       body=self.body[which], own=self.own[which], leaving=self.leaving[which])

    def by_size(self, which: np.ndarray):
        """Yields (positions in `which`, row indices (k, size)) for the lines `which` of
        each size: `points[rows]` stacks their nets, one fancy index per size."""
        sizes = self.size[which]
        for size in np.unique(sizes):
            pick = np.flatnonzero(sizes == size)
            yield pick, self.first[which[pick]][:, None] + np.arange(size)

    def points_at(self, c: int, s: np.ndarray) -> np.ndarray:
        """Cartesian 3D points (k, 3) of line c at parameters s, by de Casteljau (the
        kernel's, one coordinate at a time): what the kernel's batched queries evaluate."""
        from . import bernstein

        net = self.net(c)
        h = np.stack([bernstein.evaluate(net[:, k], s) for k in range(4)], axis=1)
        return h[:, :3] / h[:, 3:]

    @staticmethod
    def of_nets(nets: list[np.ndarray], kind, body=0, own=-1, leaving=-1) -> Lines:
        """Lines from a list of homogeneous nets (k_i, 4); kind, body, own and leaving per
        net or one for all."""
        n = len(nets)
        size = _int64([len(h) for h in nets])
        per_line = lambda values, shape: _int64(np.broadcast_to(values, shape))  # noqa: E731
        return Lines(np.ascontiguousarray(np.concatenate(nets) if n else np.zeros((0, 4)), dtype=np.float64),
                     _int64(np.concatenate([[0], np.cumsum(size)[:-1]]) if n else []), size,
                     per_line(kind, n), per_line(body, n), per_line(own, n), per_line(leaving, (n, 2)))

    @staticmethod
    def concat(parts: list[Lines]) -> Lines:
        """One table of the lines of all parts, in order (their rows stacked)."""
        offsets = np.concatenate([[0], np.cumsum([len(p.points3) for p in parts])[:-1]]).astype(np.int64)
        return Lines(np.concatenate([p.points3 for p in parts]),
                     np.concatenate([p.first + o for p, o in zip(parts, offsets)]),
                     *(np.concatenate([getattr(p, name) for p in parts])
                       for name in ("size", "kind", "body", "own", "leaving")))

    def projected(self, view) -> Candidates:
        """These lines with their exact projections in the view (all rows at once)."""
        return Candidates(*(getattr(self, name) for name in Lines.__dataclass_fields__),
                          view.project_homogeneous(self.points3))


@dataclass(frozen=True)
class Candidates(Lines):
    """A view's candidate lines: Lines and their exact projections, `points2` (N, 3)
    homogeneous (w x, w y, w) in the view plane, row for row."""

    points2: np.ndarray


def model_lines(scene: Scene) -> Lines:
    """The scene's drawing lines that do not depend on the view: its edges (sharp,
    smooth and free boundaries; seams are no drawing lines) and the curves where bodies
    pass through each other. Built once and kept on the scene."""
    key, lines = scene._model_lines
    if key != scene.content_key():
        nets, kind, body, leaving = [], [], [], []
        for edge in scene.edges:
            if edge.seam:
                continue
            code = BOUNDARY if len(edge.faces) == 1 else SMOOTH if edge.smooth else EDGE
            faces = (list(edge.faces[:2]) + [-1, -1])[:2]
            owner = scene.faces[edge.faces[0]].body if edge.faces else -1
            for seg in edge.segments:
                # An edge's own faces stay in the visibility test: where the ray runs
                # along one (a face seen edge-on), that face rightly hides what lies
                # behind it; they are asked only about grazes (hlr.hidden_at).
                nets.append(seg.control_points)
                kind.append(code)
                body.append(owner)
                leaving.append(faces)
        for edge in scene.intersections:
            owner = edge.bodies[0] if edge.bodies else -1
            for seg in edge.segments:
                nets.append(seg.control_points)
                kind.append(INTERSECTION)
                body.append(owner)
                leaving.append([-1, -1])
        lines = Lines.of_nets(nets, kind, body, leaving=np.reshape(leaving, (-1, 2)))
        scene._model_lines = (scene.content_key(), lines)
    return lines
