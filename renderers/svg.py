"""Vector drawings as SVG (DESIGN.md "Output conventions").

User units are model units in the view plane: a model point P is drawn at
x = scale (P - origin).right, y = -scale (P - origin).up (SVG's y grows downward), and a
`<metadata>` element holds that view as JSON so others can map points back. Lines are
written as exact lines, quadratic and cubic Beziers and elliptical arcs where the
projected curve is one, fitted cubics within the drawing tolerance elsewhere; one
`<path>` per chain, classed by visibility, line kind and body, under an ISO 128-style
stylesheet a user can override.
"""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import svgwrite

from illustrator.hlr import HiddenLines
from illustrator.path_pieces import Arc, Cubic, Line, Quadratic, evaluate_segments, path_pieces

from .atomic_file import write_atomically

# ISO 128-20 line types: continuous wide for visible outlines (01.2), dashed narrow for
# hidden ones (02.1, dashes 12 d and gaps 3 d with d the width), continuous narrow for
# tangent edges (01.1). Widths in mm, the 2:1 ratio of the standard's 0.5 / 0.25 group.
STYLESHEET = """
path { fill: none; stroke: #000; stroke-linecap: round; stroke-linejoin: round; }
.visible { stroke-width: 0.5; }
.visible.smooth { stroke-width: 0.25; }
.hidden { stroke-width: 0.25; stroke-dasharray: 3 0.75; stroke: #444; }
.silhouette { }
.intersection { }
"""

# Margin around the drawing, as a fraction of its larger side.
MARGIN = 0.05

# Samples per segment for the drawing's bounds (the arcs and cubics stay within the
# control polygons, but those can stick out far; samples bound the curves tightly).
BOUND_SAMPLES = 17


@dataclass(frozen=True)
class SvgOptions:
    scale: float = 1.0  # drawing units per model unit
    unit: str = "mm"  # the unit of width/height (STEP and IGES models are in mm)


def _decimals(tolerance: float, scale: float) -> int:
    """Digits after the point so that rounding stays a tenth of the tolerance."""
    step = max(tolerance * scale / 10.0, 1e-15)
    return max(0, min(15, math.ceil(-math.log10(step))))


def _fmt(value: float, decimals: int) -> str:
    text = f"{value:.{decimals}f}"
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def path_data(chain_segments, tolerance: float, scale: float, decimals: int) -> str:
    """SVG path data of one chain (segments in drawing coordinates, y up)."""
    def xy(p):
        return f"{_fmt(scale * p[0], decimals)} {_fmt(-scale * p[1], decimals)}"

    first = chain_segments[0]
    start = first[0, :2] / first[0, 2]
    parts = [f"M {xy(start)}"]
    for seg in chain_segments:
        for piece in path_pieces(seg, tolerance):
            if isinstance(piece, Line):
                parts.append(f"L {xy(piece.end)}")
            elif isinstance(piece, Quadratic):
                parts.append(f"Q {xy(piece.control)} {xy(piece.end)}")
            elif isinstance(piece, Cubic):
                parts.append(f"C {xy(piece.control1)} {xy(piece.control2)} {xy(piece.end)}")
            elif isinstance(piece, Arc):
                # y flips, so the rotation and the sweep direction flip too.
                rx, ry = piece.radii
                parts.append(f"A {_fmt(scale * rx, decimals)} {_fmt(scale * ry, decimals)} "
                             f"{_fmt(-piece.rotation_degrees, 6)} {int(piece.large_arc)} "
                             f"{int(not piece.sweep)} {xy(piece.end)}")
    return " ".join(parts)


def drawing_bounds(lines: HiddenLines) -> np.ndarray:
    segments = [seg for chain in lines.chains for seg in chain.segments]
    if not segments:
        return np.zeros((2, 2))
    allp = evaluate_segments(segments, np.linspace(0.0, 1.0, BOUND_SAMPLES)).reshape(-1, 2)
    return np.stack([allp.min(axis=0), allp.max(axis=0)])


def svg_document(lines: HiddenLines, options: SvgOptions = SvgOptions()) -> str:
    """The drawing as SVG text."""
    (x0, y0), (x1, y1) = drawing_bounds(lines) * options.scale
    size = max(x1 - x0, y1 - y0, 1e-12)
    m = MARGIN * size
    # In SVG coordinates y = -y_drawing: the box spans [-y1, -y0].
    box = (x0 - m, -y1 - m, (x1 - x0) + 2 * m, (y1 - y0) + 2 * m)
    decimals = _decimals(lines.tolerance, options.scale)
    f = lambda v: _fmt(v, decimals)  # noqa: E731
    dwg = svgwrite.Drawing(size=(f"{f(box[2])}{options.unit}", f"{f(box[3])}{options.unit}"),
                           viewBox=" ".join(f(v) for v in box), profile="full",
                           # No validation of every attribute as it is set: the values are
                           # ours, and checking them took a sixth of a large drawing's time.
                           debug=False)
    dwg.defs.add(dwg.style(STYLESHEET))
    groups = {}
    for visible in (True, False):
        name = "visible" if visible else "hidden"
        groups[visible] = dwg.g(class_=name)
    for chain in lines.chains:
        cls = f"{'visible' if chain.visible else 'hidden'} {chain.kind} body-{chain.body}"
        groups[chain.visible].add(dwg.path(d=path_data(chain.segments, lines.tolerance,
                                                        options.scale, decimals), class_=cls))
    # Hidden lines first, so that visible ones are painted over them.
    dwg.add(groups[False])
    dwg.add(groups[True])
    root = dwg.get_xml()
    meta = ET.Element("metadata")
    meta.text = json.dumps({"illustrator": {"view": lines.view.as_metadata(options.scale),
                                            "tolerance": lines.tolerance}})
    root.insert(0, meta)
    return '<?xml version="1.0" encoding="utf-8"?>\n' + ET.tostring(root, encoding="unicode")


def write_svg(lines: HiddenLines, path, options: SvgOptions = SvgOptions()) -> None:
    """Write the drawing to `path` atomically: a temporary file renamed into place."""
    target = Path(path)
    if not target.parent.is_dir():
        raise FileNotFoundError(2, "the directory does not exist", str(target.parent))
    text = svg_document(lines, options)
    write_atomically(target, lambda out: out.write(text.encode("utf-8")))
