"""What a Scene holds, counted: the facts `illustrate info` prints."""

from __future__ import annotations

from collections import Counter
from dataclasses import asdict, dataclass

import numpy as np

from .scene import Scene


@dataclass(frozen=True)
class BodySummary:
    name: str | None
    color: tuple[float, float, float] | None
    faces: int


@dataclass(frozen=True)
class SceneSummary:
    source: str | None
    bodies: list[BodySummary]
    faces_by_type: dict[str, int]
    patches: int
    patch_degrees: dict[str, int]  # "3x3" -> count
    rational_patches: int
    edges: int
    smooth_edges: int
    seam_edges: int
    trim_segments: int
    metaballs: int
    bounding_box: list[list[float]]  # [min xyz, max xyz]
    diagonal: float
    worst_conversion_error: float  # largest recorded on a face or edge; 0 if all exact
    approximated_faces: int

    def as_dict(self) -> dict:
        return asdict(self)


def summarize(scene: Scene) -> SceneSummary:
    faces_per_body = Counter(f.body for f in scene.faces)
    degrees = Counter(f"{p.degree[0]}x{p.degree[1]}" for f in scene.faces for p in f.patches)
    rational = sum(1 for f in scene.faces for p in f.patches
                   if not np.all(p.control_points[..., 3] == 1.0))
    errors = [f.conversion_error for f in scene.faces] + [e.conversion_error for e in scene.edges]
    box = scene.bounding_box()
    return SceneSummary(
        source=scene.source,
        bodies=[BodySummary(b.name, b.color, faces_per_body.get(i, 0))
                for i, b in enumerate(scene.bodies)],
        faces_by_type=dict(Counter(f.surface_type for f in scene.faces).most_common()),
        patches=scene.patch_count,
        patch_degrees=dict(degrees.most_common()),
        rational_patches=rational,
        edges=len(scene.edges),
        smooth_edges=sum(1 for e in scene.edges if e.smooth and not e.seam),
        seam_edges=sum(1 for e in scene.edges if e.seam),
        trim_segments=sum(len(l.segments) for f in scene.faces for l in f.loops),
        metaballs=0 if scene.metaballs is None else len(scene.metaballs.radii),
        bounding_box=box.tolist(),
        diagonal=scene.diagonal(),
        worst_conversion_error=max(errors, default=0.0),
        approximated_faces=sum(1 for f in scene.faces if f.conversion_error > 0),
    )


def _color(c) -> str:
    if c is None:
        return "-"
    return "#" + "".join(f"{round(255 * min(max(v, 0.0), 1.0)):02x}" for v in c)


def _counts(counts: dict[str, int]) -> str:
    return ", ".join(f"{k} {v}" for k, v in counts.items()) or "-"


def format_summary(s: SceneSummary) -> str:
    """The summary as aligned text lines."""
    lo, hi = s.bounding_box
    fmt = lambda v: " ".join(f"{x:.6g}" for x in v)  # noqa: E731
    error = ("exact (no approximated geometry)" if s.worst_conversion_error == 0
             else f"{s.worst_conversion_error:.3g} on {s.approximated_faces} approximated face(s)")
    lines = [
        f"source      {s.source or '-'}",
        f"bodies      {len(s.bodies)}",
    ]
    for i, b in enumerate(s.bodies):
        lines.append(f"  {i:>3}  {b.name or '(unnamed)'}  {_color(b.color)}  {b.faces} faces")
    lines += [
        f"faces       {sum(s.faces_by_type.values())}: {_counts(s.faces_by_type)}",
        f"patches     {s.patches} ({s.rational_patches} rational): {_counts(s.patch_degrees)}",
        f"trims       {s.trim_segments} segments",
        f"edges       {s.edges} ({s.smooth_edges} smooth, {s.seam_edges} seams)",
    ]
    if s.metaballs:
        lines.append(f"metaballs   {s.metaballs}")
    lines += [
        f"bounds      min {fmt(lo)}  max {fmt(hi)}",
        f"diagonal    {s.diagonal:.6g}",
        f"conversion  {error}",
    ]
    return "\n".join(lines)
