"""A small reader of the SVG drawings we write, for tests: so that tests assert on
geometry, not on strings.

`read_svg(text_or_path)` gives an `SvgDrawing`: its paths (classes and segments), the
view from `<metadata>` (and `project(P)`, the documented mapping of a model point to
the document's user coordinates), the viewBox, width and height, and the stylesheet.

Path data is parsed by the SVG 1.1 path grammar (all commands, absolute and relative:
M L H V C S Q T A Z), independently of the writer. Every segment can be sampled:
`Segment.sample(n)` gives n points from its start to its end, arcs through the SVG
endpoint-to-centre conversion (SVG 1.1 implementation notes F.6.5, with the radius
correction of F.6.6).
"""

from __future__ import annotations

import json
import math
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

SVG_NS = "{http://www.w3.org/2000/svg}"

# The number production of the SVG path grammar: sign, digits, fraction, exponent.
_NUMBER = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?"
_NUM = re.compile(rf"\s*,?\s*({_NUMBER})")
_FLAG = re.compile(r"\s*,?\s*([01])")

# Arguments per command (arcs read their flags specially).
_ARITY = {"M": 2, "L": 2, "H": 1, "V": 1, "C": 6, "S": 4, "Q": 4, "T": 2, "A": 7, "Z": 0}


class PathSyntaxError(ValueError):
    pass


@dataclass(frozen=True)
class Segment:
    """One drawing command from `start`: kind is 'L', 'Q', 'C' or 'A'; `points` are the
    control points after the start (L: [end]; Q: [c, end]; C: [c1, c2, end]); arcs keep
    their SVG parameters."""

    kind: str
    start: np.ndarray
    points: tuple
    radii: tuple = (0.0, 0.0)
    rotation: float = 0.0  # degrees
    large_arc: bool = False
    sweep: bool = False

    @property
    def end(self) -> np.ndarray:
        return self.points[-1]

    def arc_centre(self):
        """(centre, rx, ry, phi, theta1, dtheta) by SVG F.6.5 / F.6.6, or None if the
        arc is a straight line (a zero radius or equal ends)."""
        assert self.kind == "A"
        x1, y1 = self.start
        x2, y2 = self.end
        rx, ry = abs(self.radii[0]), abs(self.radii[1])
        if rx == 0 or ry == 0 or (x1 == x2 and y1 == y2):
            return None
        phi = math.radians(self.rotation % 360.0)
        c, s = math.cos(phi), math.sin(phi)
        dx, dy = (x1 - x2) / 2.0, (y1 - y2) / 2.0
        x1p, y1p = c * dx + s * dy, -s * dx + c * dy
        lam = (x1p / rx) ** 2 + (y1p / ry) ** 2
        if lam > 1.0:  # F.6.6: radii too small, scaled up just enough
            rx, ry = rx * math.sqrt(lam), ry * math.sqrt(lam)
        num = rx * rx * ry * ry - rx * rx * y1p * y1p - ry * ry * x1p * x1p
        den = rx * rx * y1p * y1p + ry * ry * x1p * x1p
        coef = math.sqrt(max(num, 0.0) / den) if den > 0 else 0.0
        if self.large_arc == self.sweep:
            coef = -coef
        cxp, cyp = coef * rx * y1p / ry, -coef * ry * x1p / rx
        cx = c * cxp - s * cyp + (x1 + x2) / 2.0
        cy = s * cxp + c * cyp + (y1 + y2) / 2.0

        def angle(ux, uy, vx, vy):
            return math.atan2(ux * vy - uy * vx, ux * vx + uy * vy)

        ux, uy = (x1p - cxp) / rx, (y1p - cyp) / ry
        vx, vy = (-x1p - cxp) / rx, (-y1p - cyp) / ry
        theta1 = angle(1.0, 0.0, ux, uy)
        dtheta = angle(ux, uy, vx, vy)
        if not self.sweep and dtheta > 0:
            dtheta -= 2 * math.pi
        elif self.sweep and dtheta < 0:
            dtheta += 2 * math.pi
        return np.array([cx, cy]), rx, ry, phi, theta1, dtheta

    def sample(self, n: int = 33) -> np.ndarray:
        """(n, 2) points from the start to the end (n >= 2)."""
        t = np.linspace(0.0, 1.0, n)[:, None]
        p0 = self.start
        if self.kind == "L":
            return p0 + t * (self.end - p0)
        if self.kind == "Q":
            c, e = self.points
            return (1 - t) ** 2 * p0 + 2 * t * (1 - t) * c + t * t * e
        if self.kind == "C":
            c1, c2, e = self.points
            return ((1 - t) ** 3 * p0 + 3 * t * (1 - t) ** 2 * c1 + 3 * t * t * (1 - t) * c2
                    + t ** 3 * e)
        centre = self.arc_centre()
        if centre is None:
            return p0 + t * (self.end - p0)
        (cx, cy), rx, ry, phi, theta1, dtheta = centre
        th = theta1 + t[:, 0] * dtheta
        c, s = math.cos(phi), math.sin(phi)
        x = cx + rx * np.cos(th) * c - ry * np.sin(th) * s
        y = cy + rx * np.cos(th) * s + ry * np.sin(th) * c
        return np.stack([x, y], axis=1)

    def length_estimate(self) -> float:
        p = self.sample(65)
        return float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1)))


@dataclass
class Subpath:
    segments: list[Segment] = field(default_factory=list)
    closed: bool = False  # ended by Z


def parse_path(d: str) -> list[Subpath]:
    """Subpaths of SVG path data (absolute coordinates in the segments)."""
    d = d.strip()
    subpaths: list[Subpath] = []
    current = np.zeros(2)
    start = np.zeros(2)
    last_control = None
    last_cmd = None
    pos = 0

    def number():
        nonlocal pos
        m = _NUM.match(d, pos)
        if not m:
            raise PathSyntaxError(f"number expected at {pos}: {d[pos:pos + 20]!r}")
        pos = m.end()
        return float(m.group(1))

    def flag():
        nonlocal pos
        m = _FLAG.match(d, pos)
        if not m:
            raise PathSyntaxError(f"arc flag expected at {pos}: {d[pos:pos + 20]!r}")
        pos = m.end()
        return m.group(1) == "1"

    cmd_re = re.compile(r"\s*,?\s*([MmLlHhVvCcSsQqTtAaZz])")
    num_ahead = re.compile(rf"\s*,?\s*{_NUMBER}")
    cmd = None
    while True:
        m = cmd_re.match(d, pos)
        if m:
            cmd = m.group(1)
            pos = m.end()
        elif num_ahead.match(d, pos) and cmd is not None and cmd not in "Zz":
            # Implicit repetition; after a moveto, further pairs are linetos.
            if cmd == "M":
                cmd = "L"
            elif cmd == "m":
                cmd = "l"
        else:
            if d[pos:].strip(" ,\t\r\n"):
                raise PathSyntaxError(f"bad path data at {pos}: {d[pos:pos + 20]!r}")
            break
        if cmd is None:
            raise PathSyntaxError("path data must begin with a moveto")
        rel = cmd.islower()
        up = cmd.upper()
        base = current if rel else np.zeros(2)
        if not subpaths and up != "M":
            raise PathSyntaxError("path data must begin with a moveto")
        if up == "M":
            current = base + np.array([number(), number()])
            start = current
            subpaths.append(Subpath())
            last_control = None
        elif up == "Z":
            if np.any(current != start):
                subpaths[-1].segments.append(Segment("L", current, (start,)))
            subpaths[-1].closed = True
            current = start
            last_control = None
            # A command after Z without a moveto starts a new subpath at the same point.
            subpaths.append(Subpath())
        else:
            if up == "L":
                p = base + np.array([number(), number()])
                seg = Segment("L", current, (p,))
            elif up == "H":
                x = number() + (current[0] if rel else 0.0)
                seg = Segment("L", current, (np.array([x, current[1]]),))
            elif up == "V":
                y = number() + (current[1] if rel else 0.0)
                seg = Segment("L", current, (np.array([current[0], y]),))
            elif up == "C":
                c1 = base + np.array([number(), number()])
                c2 = base + np.array([number(), number()])
                e = base + np.array([number(), number()])
                seg = Segment("C", current, (c1, c2, e))
            elif up == "S":
                c1 = 2 * current - last_control if last_cmd in "CS" and last_control is not None \
                    else current
                c2 = base + np.array([number(), number()])
                e = base + np.array([number(), number()])
                seg = Segment("C", current, (c1, c2, e))
            elif up == "Q":
                c = base + np.array([number(), number()])
                e = base + np.array([number(), number()])
                seg = Segment("Q", current, (c, e))
            elif up == "T":
                c = 2 * current - last_control if last_cmd in "QT" and last_control is not None \
                    else current
                e = base + np.array([number(), number()])
                seg = Segment("Q", current, (c, e))
            else:  # A
                rx, ry, rot = number(), number(), number()
                large, sweep = flag(), flag()
                e = base + np.array([number(), number()])
                seg = Segment("A", current, (e,), (rx, ry), rot, large, sweep)
            subpaths[-1].segments.append(seg)
            last_control = seg.points[-2] if seg.kind in "QC" else None
            current = seg.end
        last_cmd = up
    return [sp for sp in subpaths if sp.segments or sp.closed]


@dataclass
class SvgPath:
    classes: list[str]
    d: str
    subpaths: list[Subpath]
    group_classes: list[str]

    @property
    def segments(self) -> list[Segment]:
        return [s for sp in self.subpaths for s in sp.segments]

    def has(self, cls: str) -> bool:
        return cls in self.classes

    @property
    def body(self) -> int | None:
        for c in self.classes:
            if c.startswith("body-"):
                return int(c[5:])
        return None

    def sample(self, per_segment: int = 33) -> np.ndarray:
        pts = [s.sample(per_segment) for s in self.segments]
        return np.concatenate(pts) if pts else np.zeros((0, 2))

    def start(self) -> np.ndarray:
        return self.segments[0].start

    def end(self) -> np.ndarray:
        return self.segments[-1].end

    def is_closed(self, tol: float) -> bool:
        return bool(np.linalg.norm(self.start() - self.end()) <= tol)

    def gaps(self) -> list[float]:
        """Distances between each segment's end and the next one's start (within a
        subpath they are zero by construction; between subpaths they are the jumps)."""
        segs = self.segments
        return [float(np.linalg.norm(a.end - b.start)) for a, b in zip(segs[:-1], segs[1:])]


@dataclass
class SvgDrawing:
    root: ET.Element
    paths: list[SvgPath]
    metadata: dict
    view_box: tuple[float, float, float, float]
    width: str
    height: str
    stylesheet: str
    text: str

    @property
    def view(self) -> dict:
        return self.metadata["illustrator"]["view"]

    @property
    def tolerance(self) -> float:
        return self.metadata["illustrator"]["tolerance"]

    def project(self, points) -> np.ndarray:
        """Model points (n, 3) to document user coordinates by the documented mapping:
        x = scale (P - origin).right, y = -scale (P - origin).up."""
        v = self.view
        rel = np.atleast_2d(np.asarray(points, dtype=float)) - np.asarray(v["origin"])
        s = v["scale"]
        return np.stack([s * rel @ np.asarray(v["right"]), -s * rel @ np.asarray(v["up"])], axis=1)

    def select(self, *classes: str) -> list[SvgPath]:
        return [p for p in self.paths if all(c in p.classes for c in classes)]

    def samples(self, *classes: str, per_segment: int = 33) -> np.ndarray:
        pts = [p.sample(per_segment) for p in self.select(*classes)]
        return np.concatenate(pts) if pts else np.zeros((0, 2))


def _local(tag: str) -> str:
    return tag.split("}", 1)[-1]


def read_svg(source) -> SvgDrawing:
    """Parse SVG text, or the file at a Path."""
    if isinstance(source, Path):
        text = source.read_text(encoding="utf-8")
    else:
        text = source
    root = ET.fromstring(text.encode("utf-8") if text.lstrip().startswith("<?xml") else text)
    if _local(root.tag) != "svg":
        raise ValueError(f"root element is {root.tag}, not svg")
    metadata = {}
    stylesheet = ""
    paths = []

    def walk(el, groups):
        nonlocal metadata, stylesheet
        name = _local(el.tag)
        if name == "metadata" and (el.text or "").strip():
            metadata = json.loads(el.text)
        elif name == "style":
            stylesheet += el.text or ""
        elif name == "path":
            d = el.get("d", "")
            paths.append(SvgPath(el.get("class", "").split(), d, parse_path(d), list(groups)))
            return
        g = groups + el.get("class", "").split() if name == "g" else groups
        for child in el:
            walk(child, g)

    walk(root, [])
    vb = tuple(float(v) for v in re.split(r"[\s,]+", root.get("viewBox", "").strip())) \
        if root.get("viewBox") else None
    return SvgDrawing(root, paths, metadata, vb, root.get("width"), root.get("height"),
                      stylesheet, text)


def point_set_distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """For each point of a, the distance to the nearest point of b (chunked brute force)."""
    out = np.empty(len(a))
    for k in range(0, len(a), 2048):
        chunk = a[k:k + 2048]
        d2 = ((chunk[:, None, :] - b[None, :, :]) ** 2).sum(axis=2)
        out[k:k + 2048] = np.sqrt(d2.min(axis=1))
    return out


def point_segment_distance(points: np.ndarray, p0: np.ndarray, p1: np.ndarray) -> np.ndarray:
    """Distances of points (n, 2) to the segment p0-p1."""
    v = p1 - p0
    L2 = float(v @ v)
    t = np.clip(((points - p0) @ v) / L2, 0.0, 1.0) if L2 > 0 else np.zeros(len(points))
    return np.linalg.norm(points - (p0 + t[:, None] * v), axis=1)
