"""The two drawings of a case where `illustrate bench draw` finds ours and OCC's apart,
written side by side as SVG so that a person can look: ours as `illustrate draw` writes
it, OCC's as polylines in the same coordinates (x right, y up, so SVG y = -y), both
with red circles where the two disagree most."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import svgwrite

# OCC's line sets drawn like ours (renderers/svg.py's stylesheet, by class).
OCC_STYLESHEET = """
polyline { fill: none; stroke: #000; stroke-linecap: round; stroke-linejoin: round; }
.visible { stroke-width: 0.5; }
.smooth { stroke-width: 0.25; stroke: #888; }
.hidden { stroke-width: 0.25; stroke-dasharray: 3 0.75; stroke: #444; }
"""
# OCC's line sets (illustrator/bench/occ_hlr.py), hidden first so that visible lines are
# painted over them; a set's name is its class list ("visible smooth").
PAINT_ORDER = ("hidden smooth", "hidden", "visible smooth", "visible")

# Margin around OCC's drawing and the disagreement circles' radius and stroke, as
# fractions of the drawing's diagonal.
MARGIN = 0.05
MARKER_RADIUS = 0.02
MARKER_STROKE = 0.003

# Digits after the point in OCC's polylines (model units; its samples are 1e-5 of the
# diagonal apart from the curve at most).
DECIMALS = 5


def markers(points: list[tuple[float, float]], diagonal: float) -> str:
    r, w = MARKER_RADIUS * diagonal, MARKER_STROKE * diagonal
    return "".join(f'<circle class="disagreement" cx="{x:.{DECIMALS}f}" cy="{-y:.{DECIMALS}f}" '
                   f'r="{r:.{DECIMALS}f}" style="fill:none;stroke:#e00;stroke-width:{w:.{DECIMALS}f}"/>'
                   for x, y in points)


def occ_svg(lines: dict[str, list[np.ndarray]], points: list[tuple[float, float]], diagonal: float) -> str:
    every = [p for polylines in lines.values() for p in polylines]
    if every:
        allp = np.concatenate(every)
        (x0, y0), (x1, y1) = allp.min(axis=0), allp.max(axis=0)
    else:
        x0 = y0 = x1 = y1 = 0.0
    m = MARGIN * max(x1 - x0, y1 - y0, 1e-12)
    dwg = svgwrite.Drawing(viewBox=f"{x0 - m} {-y1 - m} {x1 - x0 + 2 * m} {y1 - y0 + 2 * m}",
                           profile="full")
    dwg.defs.add(dwg.style(OCC_STYLESHEET))
    for name in PAINT_ORDER:
        group = dwg.g(class_=name)
        for p in lines.get(name, []):
            group.add(dwg.polyline([(round(float(x), DECIMALS), round(float(-y), DECIMALS)) for x, y in p],
                                   class_=name))
        dwg.add(group)
    return dwg.tostring().replace("</svg>", markers(points, diagonal) + "</svg>")


def write_case(folder: Path, stem: str, ours_svg: str, lines: dict[str, list[np.ndarray]],
               points: list[tuple[float, float]], diagonal: float) -> tuple[Path, Path]:
    """`stem`-ours.svg and `stem`-occ.svg in folder, with the points circled."""
    folder.mkdir(parents=True, exist_ok=True)
    ours_path, occ_path = folder / f"{stem}-ours.svg", folder / f"{stem}-occ.svg"
    ours_path.write_text(ours_svg.replace("</svg>", markers(points, diagonal) + "</svg>"))
    occ_path.write_text(occ_svg(lines, points, diagonal))
    return ours_path, occ_path
