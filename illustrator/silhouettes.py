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

from . import bernstein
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


def _basis(n: int, s: float) -> np.ndarray:
    """Bernstein basis of degree n at s."""
    k = np.arange(n + 1)
    return np.array([math.comb(n, i) for i in k], dtype=np.float64) * s ** k * (1 - s) ** (n - k)


def iso_curve(H: np.ndarray, axis: str, value: float) -> np.ndarray:
    """The patch's iso-curve s = value (axis 's') or t = value, homogeneous (k, 4): exact."""
    if axis == "s":
        return np.einsum("i,ijc->jc", _basis(H.shape[0] - 1, value), H)
    return np.einsum("j,ijc->ic", _basis(H.shape[1] - 1, value), H)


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
            i32([f for f, _ in chosen]),
            np.ascontiguousarray([maps(p.u_map) for _, p in chosen], dtype=np.float64).reshape(-1, 3),
            np.ascontiguousarray([maps(p.v_map) for _, p in chosen], dtype=np.float64).reshape(-1, 3),
            np.ascontiguousarray([TRIM_EPS * abs(p.u_map.hi - p.u_map.lo) for _, p in chosen], dtype=np.float64),
            np.ascontiguousarray([TRIM_EPS * abs(p.v_map.hi - p.v_map.lo) for _, p in chosen], dtype=np.float64))
    return scene._curved_patches


@dataclass
class Silhouettes:
    """(face, homogeneous 3D segment (k, 4)) for every silhouette piece, and how many
    traced cubics stayed farther than the tolerance from the contour at the kernel's
    refinement limits (singular contour points, or a contour at rounding level)."""

    segments: list[tuple[int, np.ndarray]]
    over_tolerance: int
    worst_error: float  # model units, at the middle of the worst of those cubics


def silhouette_segments(scene: Scene, view, tolerance: float) -> Silhouettes:
    """Silhouette pieces of the scene's curved faces in the view."""
    from .rays import ray_scene

    if scene.patch_count == 0:
        return Silhouettes([], 0, 0.0)
    cp = curved_patches(scene)
    if not cp.patches:
        return Silhouettes([], 0, 0.0)
    cubics, cubic_patch, iso, iso_patch, over, worst = ray_scene(scene).silhouettes(
        cp.points, cp.first, cp.m, cp.n, cp.face, cp.u_maps, cp.v_maps, cp.eps_u, cp.eps_v,
        np.ascontiguousarray(view.direction, dtype=np.float64), float(tolerance))
    out = []
    iso_lines = _iso_segments(cp, iso, iso_patch, tolerance)
    homogeneous = np.concatenate([cubics, np.ones(cubics.shape[:2] + (1,))], axis=2)
    # Per patch, its iso-lines first, then its traced cubics: consecutive pieces of one
    # contour stay consecutive for the chaining.
    cubic_bounds = np.searchsorted(cubic_patch, np.arange(len(cp.patches) + 1))
    for k, (face, _) in enumerate(cp.patches):
        out += [(face, seg) for seg in iso_lines.get(k, ())]
        out += [(face, seg) for seg in homogeneous[cubic_bounds[k]:cubic_bounds[k + 1]]]
    return Silhouettes(out, int(over), float(worst))


def _iso_segments(cp: CurvedPatches, iso: np.ndarray, iso_patch: np.ndarray,
                  tolerance: float) -> dict[int, list[np.ndarray]]:
    """Exact iso-curve pieces by patch. Pieces shorter than the tolerance (a contour
    running into a pole) are dropped, and so are repeats of one iso-line found from two
    patches of its face."""
    out: dict[int, list[np.ndarray]] = {}
    claimed: dict[tuple, tuple] = {}  # line key -> (patch, axis, value) that drew it
    ends_seen: set[tuple] = set()
    for (axis_code, value, lo, hi), k in zip(iso, iso_patch):
        face, patch = cp.patches[k]
        axis = "s" if axis_code == 0 else "t"
        owner = (patch.u_map if axis == "s" else patch.v_map).to_owner(value)
        other = patch.v_map if axis == "s" else patch.u_map
        key = (face, axis, round(float(owner), ISO_KEY_DECIMALS), round(float(other.lo), ISO_KEY_DECIMALS),
               round(float(other.hi), ISO_KEY_DECIMALS))
        line = (k, axis_code, value)
        if claimed.setdefault(key, line) != line:
            continue
        curve = iso_curve(patch.control_points, axis, value)
        piece = np.column_stack([bernstein.restrict(curve[:, c], lo, hi) for c in range(4)])
        p = piece[:, :3] / piece[:, 3:]
        if np.max(np.linalg.norm(p - p[0], axis=1)) <= tolerance:
            continue
        ends = tuple(sorted(tuple(np.round(q / tolerance).astype(np.int64)) for q in (p[0], p[-1])))
        if (face, ends) in ends_seen:
            continue
        ends_seen.add((face, ends))
        out.setdefault(int(k), []).append(piece)
    return out
