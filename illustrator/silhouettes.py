"""Silhouettes (contour generators) of curved faces in an orthographic view (DESIGN.md,
"Silhouettes").

On a rational patch H(s, t) (homogeneous), the contour for the view direction d is the
zero set of g(s, t) = det[E, H, H_s, H_t] with E = (d, 0): a polynomial of degree
(3m - 1, 3n - 1) in Bernstein form. The kernel (kernel/contour.hpp) forms it, traces it
on [0, 1]^2 from its roots on the patch's sides (and from sign changes inside, for
closed loops), cuts it to the face's trim loops and writes it as 3D cubic Hermite
segments within the drawing tolerance, for all curved patches of the scene at once on
all cores. Where the contour is an iso-parametric line (a cylinder or cone seen from the
side) the kernel says which, and it is written here exactly, as the patch's own
iso-curve.

Python decides what is traced: the patches of curved faces that are not flat, gathered
once per scene (they do not depend on the view).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _kernel
from .bernstein import basis
from .lines import SILHOUETTE, Lines
from .scene import MapKind, Scene

# Patches whose control points lie within this fraction of their size of one plane have
# no contour (a plane seen at any angle), so they are skipped.
FLATNESS = 1e-12

# Trim tests treat points this close (relative to the face's parameter range) to a loop
# as inside: a silhouette ending on an edge ends on it, not short of it.
TRIM_EPS = 1e-9

# Iso-lines found from two patches of a face (at a seam: u = 0 and u = 2 pi, or the
# shared side of two patches) are one line when their parameters agree to this many
# decimals.
ISO_KEY_DECIMALS = 9

_MAP_CODES = {MapKind.LINEAR: 0, MapKind.HALF_ANGLE: 1, MapKind.LOGARITHMIC: 2}


def flat_nets(nets: list[np.ndarray]) -> np.ndarray:
    """Per net, are all its control points on one plane (within FLATNESS of the net's
    size)? Nets of one shape are tested together, by one batched SVD."""
    out = np.zeros(len(nets), dtype=bool)
    by_shape: dict[tuple, list[int]] = {}
    for k, H in enumerate(nets):
        by_shape.setdefault(H.shape, []).append(k)
    for shape, members in by_shape.items():
        H = np.stack([nets[k] for k in members])
        p = (H[..., :3] / H[..., 3:]).reshape(len(members), -1, 3)
        centred = p - p.mean(axis=1, keepdims=True)
        size = np.abs(centred).max(axis=(1, 2))
        smallest = np.linalg.svd(centred, compute_uv=False)[:, -1]
        out[members] = (size == 0.0) | (smallest <= FLATNESS * size * math.sqrt(p.shape[1]))
    return out


@dataclass(frozen=True)
class CurvedPatches:
    """The scene's patches that can have a contour (non-flat patches of faces that are
    not planes), flattened for the kernel. Built once per scene."""

    patches: list  # (face index, Patch)
    points: np.ndarray  # (total, 4) homogeneous control points
    first: np.ndarray  # row of each patch's first control point
    m: np.ndarray
    n: np.ndarray
    face: np.ndarray
    body: np.ndarray  # of each patch's face
    u_maps: np.ndarray  # (k, 3): lo, hi, kind
    v_maps: np.ndarray
    eps_u: np.ndarray  # trim-test slack in the face's parameters
    eps_v: np.ndarray


def curved_patches(scene: Scene) -> CurvedPatches:
    """The scene's CurvedPatches, gathered on first use and kept on the scene."""
    if scene._curved_patches is None:
        curved = [(index, patch) for index, face in enumerate(scene.faces) if face.surface_type != "plane"
                  for patch in face.patches]
        flat = flat_nets([patch.control_points for _, patch in curved])
        chosen = [item for item, skip in zip(curved, flat) if not skip]
        i32 = lambda values: np.ascontiguousarray(values, dtype=np.int32)  # noqa: E731
        maps = lambda m: (m.lo, m.hi, _MAP_CODES[m.kind])  # noqa: E731
        sizes = [(p.degree[0] + 1) * (p.degree[1] + 1) for _, p in chosen]
        scene._curved_patches = CurvedPatches(
            chosen,
            np.ascontiguousarray(np.concatenate([p.control_points.reshape(-1, 4) for _, p in chosen])
                                 if chosen else np.zeros((0, 4))),
            i32(np.concatenate([[0], np.cumsum(sizes)[:-1]]) if chosen else []),
            i32([p.degree[0] for _, p in chosen]), i32([p.degree[1] for _, p in chosen]),
            i32([f for f, _ in chosen]), np.array([scene.faces[f].body for f, _ in chosen], dtype=np.int64),
            np.ascontiguousarray([maps(p.u_map) for _, p in chosen], dtype=np.float64).reshape(-1, 3),
            np.ascontiguousarray([maps(p.v_map) for _, p in chosen], dtype=np.float64).reshape(-1, 3),
            np.ascontiguousarray([TRIM_EPS * abs(p.u_map.hi - p.u_map.lo) for _, p in chosen], dtype=np.float64),
            np.ascontiguousarray([TRIM_EPS * abs(p.v_map.hi - p.v_map.lo) for _, p in chosen], dtype=np.float64))
    return scene._curved_patches


@dataclass
class Silhouettes:
    """The silhouette pieces as Lines (kind silhouette, own = their face), and how many
    traced cubics stayed farther than the tolerance from the contour at the kernel's
    refinement limits (singular contour points, or a contour at rounding level)."""

    lines: Lines
    over_tolerance: int
    worst_error: float  # model units, at the middle of the worst of those cubics


def silhouette_segments(scene: Scene, view, tolerance: float) -> Silhouettes:
    """Silhouette pieces of the scene's curved faces in the view. Per patch, its
    iso-lines come first, then its traced cubics: consecutive pieces of one contour stay
    consecutive for the chaining."""
    from .rays import ray_scene

    cp = curved_patches(scene) if scene.patch_count else None
    if cp is None or not cp.patches:
        return Silhouettes(Lines.of_nets([], SILHOUETTE), 0, 0.0)
    cubics, cubic_patch, iso, iso_patch, over, worst = ray_scene(scene).silhouettes(
        cp.points, cp.first, cp.m, cp.n, cp.face, cp.u_maps, cp.v_maps, cp.eps_u, cp.eps_v,
        np.ascontiguousarray(view.direction, dtype=np.float64), float(tolerance))
    iso_nets, iso_of = _iso_segments(cp, iso, iso_patch, tolerance)
    cubic_nets = np.concatenate([cubics, np.ones(cubics.shape[:2] + (1,))], axis=2)
    nets = iso_nets + [cubic_nets]
    patch = np.concatenate([iso_of, cubic_patch.astype(np.int64)])
    is_cubic = np.repeat([0, 1], [len(iso_of), len(cubic_patch)])
    rows = np.concatenate([group.reshape(-1, 4) for group in nets]) if nets else np.zeros((0, 4))
    size = np.concatenate([np.full(len(group), group.shape[1], dtype=np.int64) for group in nets])
    first = np.concatenate([[0], np.cumsum(size)[:-1]]).astype(np.int64)
    order = np.lexsort((np.arange(len(patch)), is_cubic, patch))
    patch = patch[order]
    lines = Lines(np.ascontiguousarray(rows), first[order], size[order],
                  np.full(len(order), SILHOUETTE, dtype=np.int64), cp.body[patch], cp.face.astype(np.int64)[patch],
                  np.full((len(order), 2), -1, dtype=np.int64))
    return Silhouettes(lines, int(over), float(worst))


def _owner_parameters(maps: np.ndarray, s: np.ndarray) -> np.ndarray:
    """ParameterMap.to_owner of rows of maps (lo, hi, kind code) at s, all at once."""
    lo, hi, kind = maps[:, 0], maps[:, 1], maps[:, 2]
    out = lo + (hi - lo) * s
    log = kind == _MAP_CODES[MapKind.LOGARITHMIC]
    a, b = np.exp(lo[log]), np.exp(hi[log])
    out[log] = np.log(a + (b - a) * s[log])
    half = kind == _MAP_CODES[MapKind.HALF_ANGLE]
    m, h = 0.5 * (lo[half] + hi[half]), 0.5 * (hi[half] - lo[half])
    out[half] = m + 2.0 * np.arctan(np.tan(0.5 * h) * (2.0 * s[half] - 1.0))
    return out


def _first_of_each(keys: np.ndarray) -> np.ndarray:
    """For each row of keys, the index of the first row equal to it. A stable sort of the
    rows puts each group's first row at the group's start (np.unique on rows takes
    several times as long)."""
    if not len(keys):
        return np.zeros(0, dtype=np.int64)
    order = np.lexsort(keys.T[::-1])
    ordered = keys[order]
    starts = np.concatenate([[True], np.any(ordered[1:] != ordered[:-1], axis=1)])
    out = np.empty(len(keys), dtype=np.int64)
    out[order] = order[starts][np.cumsum(starts) - 1]
    return out


def _iso_segments(cp: CurvedPatches, iso: np.ndarray, iso_patch: np.ndarray,
                  tolerance: float) -> tuple[list[np.ndarray], np.ndarray]:
    """Exact iso-curve pieces (the patch's own iso-curve restricted to [lo, hi]), as
    stacks of nets of one size, and the patch of each (in the order of the stacks).
    Pieces shorter than the tolerance (a contour running into a pole) are dropped, and
    so are repeats of one iso-line found from two patches of its face (at a seam: u = 0
    and u = 2 pi, or the shared side of two patches): the first patch that found a line
    draws all of its pieces."""
    if not len(iso):
        return [], np.zeros(0, dtype=np.int64)
    k = iso_patch.astype(np.int64)
    axis, value, lo, hi = iso[:, 0].astype(np.int64), iso[:, 1], iso[:, 2], iso[:, 3]
    on_s = (axis == 0)[:, None]
    owner = _owner_parameters(np.where(on_s, cp.u_maps[k], cp.v_maps[k]), value)
    other = np.where(on_s, cp.v_maps[k], cp.u_maps[k])
    key = np.column_stack([cp.face[k], axis, np.round(owner, ISO_KEY_DECIMALS),
                           np.round(other[:, 0], ISO_KEY_DECIMALS), np.round(other[:, 1], ISO_KEY_DECIMALS)])
    claimer = _first_of_each(key)
    keep = (k == k[claimer]) & (axis == axis[claimer]) & (value == value[claimer])
    # The pieces, by patch shape and axis: the iso-curve's net, then its restriction.
    m, n = cp.m.astype(np.int64)[k], cp.n.astype(np.int64)[k]
    pieces, rows_of = [], []
    for shape in np.unique(np.column_stack([m, n, axis])[keep], axis=0):
        mk, nk, ax = (int(x) for x in shape)
        pick = np.flatnonzero(keep & (m == mk) & (n == nk) & (axis == ax))
        H = cp.points[cp.first[k[pick]].astype(np.int64)[:, None] + np.arange((mk + 1) * (nk + 1))]
        H = H.reshape(len(pick), mk + 1, nk + 1, 4)
        if ax == 0:
            curves = np.einsum("gi,gijc->gjc", basis(mk, value[pick]), H)
        else:
            curves = np.einsum("gj,gijc->gic", basis(nk, value[pick]), H)
        pieces.append(_kernel.restrict_batch(np.ascontiguousarray(curves), np.ascontiguousarray(lo[pick]),
                                             np.ascontiguousarray(hi[pick])))
        rows_of.append(pick)
    # Short pieces dropped; of pieces with the same ends on one face, the first kept.
    picked = np.concatenate(rows_of)
    p = [piece[..., :3] / piece[..., 3:] for piece in pieces]
    long = np.concatenate([np.linalg.norm(q - q[:, :1], axis=2).max(axis=1) > tolerance for q in p])
    ends = np.concatenate([np.stack([q[:, 0], q[:, -1]], axis=1) for q in p])
    ends = np.round(ends / tolerance).astype(np.int64)
    # Each piece's ends in lexicographic order: a piece and its reverse have one key.
    a, b = ends[:, 0], ends[:, 1]
    differ = b - a
    b_first = differ[np.arange(len(differ)), np.argmax(differ != 0, axis=1)] < 0
    low, high = np.where(b_first[:, None], b, a), np.where(b_first[:, None], a, b)
    # First in the kernel's order, among the long pieces.
    order = np.argsort(picked, kind="stable")
    survivors = order[long[order]]
    end_key = np.column_stack([cp.face[k[picked[survivors]]], low[survivors], high[survivors]])
    kept = survivors[_first_of_each(end_key) == np.arange(len(survivors))]
    chosen = np.zeros(len(picked), dtype=bool)
    chosen[kept] = True
    bounds = np.cumsum([0] + [len(r) for r in rows_of])
    stacks = [piece[chosen[a0:a1]] for piece, a0, a1 in zip(pieces, bounds[:-1], bounds[1:])]
    patches = np.concatenate([k[r[chosen[a0:a1]]] for r, a0, a1 in zip(rows_of, bounds[:-1], bounds[1:])])
    return stacks, patches
