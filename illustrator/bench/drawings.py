"""`illustrate bench draw`: hidden-line drawings of every shared STEP file and sample, in
the standard views, timed next to CadQuery's SVG export of the same loaded shape and
measured against OpenCASCADE's exact HLRBRep_Algo in exactly our view.

Per file, the STEP file is read once (OCC, timed) and that shape is what both sides
draw. Per view:
- ours: the conversion to patches with body intersections (timed once per file, counted
  in every view, as each `illustrate draw` run pays it), the drawing (a fresh copy of the
  converted scene, so that no view reuses another's ray structures) with hidden and
  smooth lines as CadQuery draws them, the SVG written: paths and bytes;
- CadQuery: `cadquery.exporters.export(shape, "x.svg", opt={"projectionDir": eye})`
  (projectionDir points toward the eye), the export call alone timed: paths and bytes;
- OCC's exact HLR (Update + Hide, timed) in our view, its visible and hidden lines
  against ours: symmetric distance relative to the drawing's diagonal. Smooth edges are
  compared like with like: neither side's smooth edges are measured, but a line of one
  side lying on a smooth edge of the other counts as matched (the two may call a tangent
  edge differently). We never draw a hidden line under a visible one, so OCC's hidden
  lines are measured against all of our lines.
"""

from __future__ import annotations

import copy
import math
import sys
import tempfile
import time
import warnings
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from illustrator.bench.imports import SAMPLES, SHARED_DATA
from illustrator.bench.line_distance import Agreement, Polylines, agreement, chain_polylines, total_length
from illustrator.bench.records import Record

VIEWS = ("front", "top", "right", "iso")
QUICK_VIEWS = ("front", "iso")
QUICK_FILES = ("red_cube_blue_cylinder.step", "screw.step", "bracket.step")
STEP_SUFFIXES = {".step", ".stp"}

# A case disagrees where a line of one drawing is farther than this from the other's,
# as a fraction of the drawing's diagonal.
DISAGREEMENT = 1e-3

# Sample spacing along both drawings' lines (fraction of the drawing's diagonal), made
# coarser where a line set would need more than MAX_SAMPLES; OCC's edges are sampled
# within OCC_DEFLECTION of the model's diagonal before that.
SAMPLE_SPACING = 2e-4
MAX_SAMPLES = 1_000_000
OCC_DEFLECTION = 1e-5

# Extra record keys that locate a disagreement, and say whose line is there (JSON only;
# the table lists them below it).
WHERE_KEYS = ("vis_where", "hid_where", "vis_side", "hid_side")


def draw_files(quick: bool) -> list[Path]:
    files = []
    for folder in (SHARED_DATA / "step", SAMPLES):
        if folder.is_dir():
            files += sorted(p for p in folder.iterdir() if p.suffix.lower() in STEP_SUFFIXES)
    if quick:
        files = [p for p in files if p.name in QUICK_FILES]
    return files


@dataclass
class Disagreement:
    file: str
    view: str
    lines: str  # "visible" or "hidden"
    found: Agreement
    line_there: str  # what the ray arbiter finds at the worst point: visible, hidden, none
    figures: tuple[Path, Path] | None = None

    @property
    def wrong(self) -> str:
        """Whose drawing is wrong at the worst point: the side that drew a line there is
        right if the arbiter finds that line, wrong if it finds none or the other kind."""
        drew, lacked = (("ours", "occ") if self.found.side == "ours" else ("occ", "ours"))
        return lacked if self.line_there == self.lines else drew


def compound_of(parts):
    from OCP.BRep import BRep_Builder
    from OCP.TopoDS import TopoDS_Compound

    builder, compound = BRep_Builder(), TopoDS_Compound()
    builder.MakeCompound(compound)
    for part in parts:
        builder.Add(compound, part.shape)
    return compound


def svg_paths(text: str) -> int:
    return text.count("<path")


def our_line_sets(chains) -> dict[str, list]:
    sets = {"visible": [], "hidden": [], "visible smooth": [], "hidden smooth": []}
    for chain in chains:
        name = ("visible" if chain.visible else "hidden") + (" smooth" if chain.kind == "smooth" else "")
        sets[name].append(chain)
    return sets


@dataclass
class Comparison:
    found: dict[str, Agreement]  # "visible", "hidden"
    diagonal: float  # of both drawings' lines together
    ours: dict[str, Polylines]  # by line set: "visible", "hidden", "visible smooth", ...
    occ: dict[str, Polylines]


def compare(chains, occ_lines: dict[str, list[np.ndarray]]) -> Comparison:
    """Agreement of our chains with OCC's lines, visible and hidden."""
    ours_coarse = {k: chain_polylines(v, math.inf) for k, v in our_line_sets(chains).items()}
    every = [p for group in (ours_coarse, occ_lines) for ps in group.values() for p in ps]
    if not every:
        empty = Agreement(0.0, 0.0, 0.0, None, None)
        return Comparison({"visible": empty, "hidden": empty}, 0.0, {}, {})
    allp = np.concatenate(every)
    diagonal = float(np.linalg.norm(allp.max(axis=0) - allp.min(axis=0))) or 1.0
    length = total_length(every)
    spacing = max(SAMPLE_SPACING * diagonal, length / MAX_SAMPLES)
    ours = {k: Polylines.of(chain_polylines(v, spacing), spacing) for k, v in our_line_sets(chains).items()}
    occ = {k: Polylines.of(v, spacing) for k, v in occ_lines.items()}
    visible = agreement(ours["visible"], occ["visible"],
                        Polylines.join(ours["visible"], ours["visible smooth"]),
                        Polylines.join(occ["visible"], occ["visible smooth"]), diagonal, DISAGREEMENT)
    hidden = agreement(ours["hidden"], occ["hidden"], Polylines.join(*ours.values()),
                       Polylines.join(occ["hidden"], occ["hidden smooth"]), diagonal, DISAGREEMENT)
    return Comparison({"visible": visible, "hidden": hidden}, diagonal, ours, occ)


def arbitrate(shape, view, compared: Comparison, lines: str) -> str:
    """What OCC's ray arbiter finds at the worst point of a line set (line_oracle)."""
    from illustrator.bench.line_oracle import Arbiter, across

    found = compared.found[lines]
    if found.where is None:
        return "none"
    drawn = (compared.ours if found.side == "ours" else compared.occ)[lines]
    normal = across(drawn.vertices, drawn.has_next, found.where)
    return Arbiter(shape, view, compared.diagonal).line_at(np.asarray(found.where), normal)


def warm_up() -> None:
    """First calls (kernel, OCC and CadQuery modules) outside any timing."""
    import cadquery

    import importers
    from illustrator.drawing import draw

    box = cadquery.Workplane().box(1, 2, 3).val()
    draw(importers.load(box, intersections=True), "iso", hidden=True, smooth=True).svg()
    with tempfile.TemporaryDirectory() as folder:
        cadquery.exporters.export(box, str(Path(folder) / "x.svg"), opt={"projectionDir": (1, -1, 1)})


def bench_file(path: Path, views: list[str], out: "OutFolder") -> tuple[list[Record], list[Disagreement]]:
    import cadquery

    from illustrator.bench.draw_figures import write_case
    from illustrator.bench.occ_hlr import occ_hidden_lines
    from illustrator.drawing import draw
    from illustrator.view import View
    from importers.occ_files import read_step
    from importers.occ_shapes import scene_from_parts

    start = time.perf_counter()
    parts = read_step(path)
    read_s = time.perf_counter() - start
    start = time.perf_counter()
    converted = scene_from_parts(parts, source=str(path), intersections=True)
    convert_s = time.perf_counter() - start
    compound = compound_of(parts)
    shape = cadquery.Shape.cast(compound)
    records, disagreements = [], []
    with tempfile.TemporaryDirectory() as folder:
        ours_file, cq_file = Path(folder) / "ours.svg", Path(folder) / "cq.svg"
        for name in views:
            scene = copy.deepcopy(converted)
            start = time.perf_counter()
            drawing = draw(scene, View.named(name), hidden=True, smooth=True)
            draw_s = time.perf_counter() - start
            start = time.perf_counter()
            drawing.save(ours_file)
            svg_s = time.perf_counter() - start
            ours_svg = ours_file.read_text()
            view = drawing.lines.view
            start = time.perf_counter()
            cadquery.exporters.export(shape, str(cq_file), opt={"projectionDir": tuple(-view.direction)})
            cq_s = time.perf_counter() - start
            cq_svg = cq_file.read_text()
            occ = occ_hidden_lines(compound, view, OCC_DEFLECTION * max(converted.diagonal(), 1e-300))
            compared = compare(drawing.lines.chains, occ.lines)
            found = compared.found
            ours_s = read_s + convert_s + draw_s + svg_s
            bad = [k for k, a in found.items() if a.max > DISAGREEMENT]
            case = [Disagreement(path.name, name, k, found[k], arbitrate(compound, view, compared, k))
                    for k in bad]
            if case:
                points = [d.found.where for d in case if d.found.where is not None]
                figures = write_case(out.path(), f"{path.stem}-{name}", ours_svg, occ.lines, points,
                                     compared.diagonal)
                for d in case:
                    d.figures = figures
            disagreements += case
            wrong = {d.lines: d.wrong for d in case}
            records.append(Record(
                "draw", path.name, name, len(converted.faces), 1e6 * ours_s,
                max(a.max for a in found.values()), None, mismatches=len(bad), extra={
                    "read_s": read_s, "import_s": read_s + convert_s, "draw_s": draw_s,
                    "svg_s": svg_s, "ours_s": ours_s, "paths": svg_paths(ours_svg),
                    "bytes": len(ours_svg.encode()), "cq_s": cq_s, "cq_paths": svg_paths(cq_svg),
                    "cq_bytes": len(cq_svg.encode()), "hlr_s": occ.seconds,
                    "x_cq": (read_s + cq_s) / ours_s, "x_hlr": occ.seconds / draw_s,
                    "vis_max": found["visible"].max, "vis_p99": found["visible"].p99,
                    "hid_max": found["hidden"].max, "hid_p99": found["hidden"].p99,
                    "vis_wrong": wrong.get("visible"), "hid_wrong": wrong.get("hidden"),
                    "vis_where": found["visible"].where, "hid_where": found["hidden"].where,
                    "vis_side": found["visible"].side, "hid_side": found["hidden"].side}))
    return records, disagreements


class OutFolder:
    """Where disagreeing cases' drawings go: the folder given, or a temporary one made
    when the first is written."""

    def __init__(self, given: Path | None):
        self.given, self.made = given, None

    def path(self) -> Path:
        if self.given is not None:
            self.given.mkdir(parents=True, exist_ok=True)
            return self.given
        if self.made is None:
            self.made = Path(tempfile.mkdtemp(prefix="illustrate-bench-draw-"))
        return self.made

    @property
    def used(self) -> Path | None:
        return self.given if self.given is not None else self.made


def draw_suite(files: list[Path], views: list[str], out: OutFolder, failures: list):
    """Per file, its records and disagreements, as each is done; files that fail are
    appended to `failures` (name, error) and skipped."""
    warm_up()
    progress = sys.stderr.isatty()
    for k, path in enumerate(files, 1):
        if progress:
            print(f"illustrate: bench draw: {path.name} ({k}/{len(files)})", file=sys.stderr)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # approximated faces: bench import reports them
                yield bench_file(path, views, out)
        except Exception as error:  # noqa: BLE001 - one broken file must not stop the bench
            failures.append((path.name, f"{type(error).__name__}: {error}"))


WHOSE = {"ours": "our", "occ": "OCC's"}


def _point(where) -> str:
    return "-" if where is None else f"({where[0]:.4g}, {where[1]:.4g})"


def write_disagreements(disagreements: list[Disagreement], out) -> None:
    out.write(f"\n{len(disagreements)} disagreements (lines farther apart than {DISAGREEMENT:g} "
              "of the drawing's diagonal; point in drawing coordinates, x right, y up; the rays "
              "are OCC's intersector across the line there, illustrator/bench/line_oracle.py):\n")
    for d in disagreements:
        out.write(f"  {d.file} {d.view} {d.lines}: max {d.found.max:.3g}, p99 {d.found.p99:.3g}, "
                  f"{100 * d.found.over:.2g}% of samples over; worst: {WHOSE[d.found.side]} line at "
                  f"{_point(d.found.where)}, rays find {d.line_there} line there: {d.wrong} wrong\n")


def run_command(args) -> int:
    """`illustrate bench draw` (illustrator/cli.py parses the arguments)."""
    from illustrator.bench import records as printing
    from illustrator.cli import EXIT_OK, UsageError
    from illustrator.view import NAMED_VIEWS

    views = [v.strip().lower() for v in args.views.split(",")] if args.views else \
        list(QUICK_VIEWS if args.quick else VIEWS)
    unknown = [v for v in views if v not in NAMED_VIEWS]
    if unknown or not views:
        raise UsageError(f"unknown view(s) {', '.join(unknown) or '(none)'}: use {', '.join(NAMED_VIEWS)}")
    files = [Path(f) for f in args.files] or draw_files(args.quick)
    for f in files:
        if not f.is_file():
            raise FileNotFoundError(2, "no such file", str(f))
    if not files:
        raise UsageError("no STEP files found (../shared/data/step and samples/ are empty)")
    out = OutFolder(Path(args.out) if args.out else None)
    results, disagreements, failures = [], [], []
    for found, bad in draw_suite(files, views, out, failures):
        if args.json:  # streamed, so that a long run shows its progress
            printing.write_json_lines(found, sys.stdout)
            sys.stdout.flush()
        results += found
        disagreements += bad
    if not args.json:
        table = [replace(r, extra={k: v for k, v in r.extra.items() if k not in WHERE_KEYS}) for r in results]
        printing.write_table(table, sys.stdout)
        write_disagreements(disagreements, sys.stdout)
    sys.stdout.flush()
    for name, error in failures:
        print(f"illustrate: bench draw: {name} failed: {error}", file=sys.stderr)
    if out.used is not None:
        print(f"illustrate: bench draw: drawings of the disagreeing cases in {out.used}", file=sys.stderr)
    return EXIT_OK
