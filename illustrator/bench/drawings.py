"""`illustrate bench draw`: hidden-line drawings of every shared STEP file and sample, in
the standard views, timed next to CadQuery's SVG export of the same loaded shape and
measured against OpenCASCADE's exact HLRBRep_Algo in exactly our view.

Per file, the STEP file is read once (OCC, timed) and that shape is what both sides
draw; each file runs in a child process under a watchdog (watchdog.py), since OCC's HLR
does not return on some views. Per view:
- ours: the conversion to patches with body intersections and the view-independent
  structures every drawing of the scene shares (`illustrator.prepare`: the ray scene, the
  curved patches), timed once per file and counted in every view, as each
  `illustrate draw` run pays them; the drawing in the view (`draw_s`: what a session
  drawing several views of one scene pays per view) with hidden and smooth lines as
  CadQuery draws them; the SVG written: paths and bytes;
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

import math
import sys
import tempfile
import time
import warnings
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from illustrator.bench.inputs import SAMPLES, SHARED_DATA
from illustrator.bench.line_distance import Agreement, Polylines, agreement, chain_polylines, total_length
from illustrator.bench.records import Record
from illustrator.bench.timing import median_run, wall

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

# Both timings are the median of TIMING_REPEATS runs where one run takes less than
# REPEAT_BELOW seconds (these machines are noisy: one run of a 5 ms drawing can take
# twice as long as the next); longer runs are timed once.
TIMING_REPEATS = 3
REPEAT_BELOW = 1.0

# A step of one file's bench (a draw, CadQuery's export, OCC's HLR) that gives no sign
# of life in this many seconds is given up (OCC's HLR never returns on some views).
STEP_TIMEOUT = 300.0

# Extra record keys that locate a disagreement, and say whose line is there (JSON only;
# the table lists them below it).
WHERE_KEYS = ("vis_where", "hid_where", "vis_side", "hid_side", "vis_probe", "hid_probe")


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
    line_there: str  # what the ray arbiter finds on the worst line (at found.probe): visible, hidden, none
    figures: tuple[Path, Path] | None = None

    @property
    def wrong(self) -> str:
        """Whose drawing is wrong on the worst line: the side that drew a line there is
        right if the arbiter finds that line, wrong if it finds none or the other kind."""
        drew, lacked = (("ours", "occ") if self.found.side == "ours" else ("occ", "ours"))
        return lacked if self.line_there == self.lines else drew


def compound_of(parts):
    from importers.occ_compound import compound

    return compound(part.shape for part in parts)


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
    """What OCC's ray arbiter finds on the worst line of a line set (line_oracle), at
    the middle of its stretch over the threshold (Agreement.probe)."""
    from illustrator.bench.line_oracle import Arbiter, across

    found = compared.found[lines]
    if found.probe is None:
        return "none"
    drawn = (compared.ours if found.side == "ours" else compared.occ)[lines]
    normal = across(drawn.vertices, drawn.has_next, found.probe)
    return Arbiter(shape, view, compared.diagonal).line_at(np.asarray(found.probe), normal)


def warm_up() -> None:
    """First calls (kernel, OCC and CadQuery modules) outside any timing."""
    import cadquery

    import importers
    from illustrator.drawing import draw

    box = cadquery.Workplane().box(1, 2, 3).val()
    draw(importers.load(box, intersections=True), "iso", hidden=True, smooth=True).svg()
    with tempfile.TemporaryDirectory() as folder:
        cadquery.exporters.export(box, str(Path(folder) / "x.svg"), opt={"projectionDir": (1, -1, 1)})


@dataclass
class Loaded:
    """One file as both sides draw it: read once, converted once."""

    path: Path
    compound: object  # TopoDS_Compound of the file's parts
    scene: object  # illustrator Scene with body intersections, prepared for drawings
    read_s: float
    convert_s: float


def load(path: Path, report, first_view: str) -> Loaded:
    from illustrator.drawing import prepare
    from importers.occ_files import read_step
    from importers.occ_shapes import scene_from_parts

    report(first_view, "step", "read")
    start = time.perf_counter()
    parts = read_step(path)
    read_s = time.perf_counter() - start
    report(first_view, "step", "convert")
    start = time.perf_counter()
    scene = prepare(scene_from_parts(parts, source=str(path), intersections=True))
    return Loaded(path, compound_of(parts), scene, read_s, time.perf_counter() - start)


def bench_view(loaded: Loaded, name: str, out: Path, folder: Path, report) -> tuple[Record, list[Disagreement]]:
    import cadquery

    from illustrator.bench.draw_figures import write_case
    from illustrator.bench.occ_hlr import occ_hidden_lines
    from illustrator.drawing import draw
    from illustrator.view import View

    ours_file, cq_file = folder / "ours.svg", folder / "cq.svg"
    report(name, "step", "draw")
    drawing, draw_s = median_run(
        lambda: wall(lambda: draw(loaded.scene, View.named(name), hidden=True, smooth=True)),
        TIMING_REPEATS, REPEAT_BELOW)
    start = time.perf_counter()
    drawing.save(ours_file)
    svg_s = time.perf_counter() - start
    ours_svg = ours_file.read_text()
    view = drawing.lines.view
    report(name, "step", "CadQuery export")
    shape = cadquery.Shape.cast(loaded.compound)
    start = time.perf_counter()
    cadquery.exporters.export(shape, str(cq_file), opt={"projectionDir": tuple(-view.direction)})
    cq_s = time.perf_counter() - start
    cq_svg = cq_file.read_text()
    report(name, "step", "OCC HLR")
    deflection = OCC_DEFLECTION * max(loaded.scene.diagonal(), 1e-300)

    def occ_run():
        lines = occ_hidden_lines(loaded.compound, view, deflection)
        return lines, lines.seconds  # Update + Hide only, as it times itself

    occ, seconds = median_run(occ_run, TIMING_REPEATS, REPEAT_BELOW)
    occ.seconds = seconds
    report(name, "step", "compare")
    compared = compare(drawing.lines.chains, occ.lines)
    found = compared.found
    bad = [k for k, a in found.items() if a.max > DISAGREEMENT]
    case = [Disagreement(loaded.path.name, name, k, found[k], arbitrate(loaded.compound, view, compared, k))
            for k in bad]
    if case:
        points = [d.found.where for d in case if d.found.where is not None]
        figures = write_case(out, f"{loaded.path.stem}-{name}", ours_svg, occ.lines, points, compared.diagonal)
        for d in case:
            d.figures = figures
    wrong = {d.lines: d.wrong for d in case}
    read_s = loaded.read_s
    ours_s = read_s + loaded.convert_s + draw_s + svg_s
    record = Record(
        "draw", loaded.path.name, name, len(loaded.scene.faces), 1e6 * ours_s,
        max(a.max for a in found.values()), None, mismatches=len(bad), extra={
            "read_s": read_s, "import_s": read_s + loaded.convert_s, "draw_s": draw_s,
            "svg_s": svg_s, "ours_s": ours_s, "paths": svg_paths(ours_svg),
            "bytes": len(ours_svg.encode()), "cq_s": cq_s, "cq_paths": svg_paths(cq_svg),
            "cq_bytes": len(cq_svg.encode()), "hlr_s": occ.seconds,
            "x_cq": (read_s + cq_s) / ours_s, "x_hlr": occ.seconds / draw_s,
            "x_hlr_all": occ.seconds / (loaded.convert_s + draw_s + svg_s),
            "vis_max": found["visible"].max, "vis_p99": found["visible"].p99,
            "hid_max": found["hidden"].max, "hid_p99": found["hidden"].p99,
            "vis_wrong": wrong.get("visible"), "hid_wrong": wrong.get("hidden"),
            "vis_where": found["visible"].where, "hid_where": found["hidden"].where,
            "vis_side": found["visible"].side, "hid_side": found["hidden"].side,
            "vis_probe": found["visible"].probe, "hid_probe": found["hidden"].probe})
    return record, case


def bench_views(path_text: str, out_text: str, views: list[str], report) -> None:
    """The bench of one file in the given views, in a watchdog child (watchdog.py):
    each view's ([record], disagreements) reported as it is done."""
    warnings.simplefilter("ignore")  # approximated faces: `illustrate bench import` names them
    report(views[0], "step", "warm-up")
    warm_up()
    loaded = load(Path(path_text), report, views[0])
    with tempfile.TemporaryDirectory() as folder:
        for name in views:
            try:
                record, case = bench_view(loaded, name, Path(out_text), Path(folder), report)
            except Exception as error:  # noqa: BLE001 - one view's failure must not stop the others
                report(name, "failed", f"{type(error).__name__}: {error}")
                continue
            report(name, "done", ([record], case))


def draw_suite(files: list[Path], views: list[str], out: Path, failures: list):
    """Per file and view, its records and disagreements, as each is done; views that fail
    or hang (STEP_TIMEOUT) are appended to `failures` as (file, view, step, reason)."""
    from illustrator.bench.watchdog import Failure, watched

    progress = sys.stderr.isatty()
    for k, path in enumerate(files, 1):
        if progress:
            print(f"illustrate: bench draw: {path.name} ({k}/{len(files)})", file=sys.stderr)
        for view, value in watched(bench_views, (str(path), str(out)), views, STEP_TIMEOUT):
            if isinstance(value, Failure):
                failures.append((path.name, view, value.step, value.reason))
            else:
                yield value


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
                  f"{_point(d.found.where)}, rays at {_point(d.found.probe)} (the middle of its stretch over) "
                  f"find {d.line_there} line there: {d.wrong} wrong\n")


def write_speed_summary(results: list[Record], out) -> None:
    """The issue's speed figures over all cases: the median of OCC's HLR time over ours,
    with the scene converted once per file (as an API user drawing several views pays)
    and with the conversion counted in every view (as each `illustrate draw` run pays),
    and the slowest drawing."""
    if not results:
        return
    x_draw = np.median([r.extra["x_hlr"] for r in results])
    x_all = np.median([r.extra["x_hlr_all"] for r in results])
    ours = [r.extra["import_s"] - r.extra["read_s"] + r.extra["draw_s"] + r.extra["svg_s"] for r in results]
    slowest = results[int(np.argmax(ours))]
    out.write(f"\n{len(results)} drawings: OCC HLR (Update + Hide) / ours, median: {x_draw:.3g}x for the "
              f"drawing alone (scene converted once per file), {x_all:.3g}x with the conversion and "
              f"the SVG counted in every view; slowest drawing (conversion + drawing + SVG): "
              f"{max(ours):.3g} s ({slowest.case} {slowest.method}); "
              f"{sum(t > 2.0 for t in ours)} over 2 s\n")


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
    made = not args.out
    out = Path(tempfile.mkdtemp(prefix="illustrate-bench-draw-")) if made else Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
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
        write_speed_summary(results, sys.stdout)
        write_disagreements(disagreements, sys.stdout)
    sys.stdout.flush()
    for name, view, step, reason in failures:
        print(f"illustrate: bench draw: {name} {view} failed at {step}: {reason}", file=sys.stderr)
    if disagreements:
        print(f"illustrate: bench draw: drawings of the disagreeing cases in {out}", file=sys.stderr)
    elif made:
        out.rmdir()
    return EXIT_OK
