"""The `illustrate` command line.

Each command is a function that adds its parser to the subcommand group and sets
`run`, a function of the parsed arguments returning the exit code. A new command (draw,
plate, info) or bench suite group (import, rays, ray-checks, draw, plate) is one more such function
listed in COMMANDS or BENCH_COMMANDS.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from collections.abc import Callable

import illustrator

EXIT_OK = 0
EXIT_USAGE = 2  # argparse's code for bad usage; ours for bad input too


class UsageError(Exception):
    """A mistake of the caller's: reported as one line on stderr, exit 2."""


class Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line (the usage is a --help away)."""

    def error(self, message: str):
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def add_output_options(parser, quick: str) -> None:
    """--json and --quick, as every bench takes them."""
    parser.add_argument("--json", action="store_true", help="one JSON object per line")
    parser.add_argument("--quick", action="store_true", help=quick)


def stage_reporter(bench: str) -> Callable[[str], None] | None:
    """On a terminal, a line on stderr as each stage of a bench starts, with the seconds
    so far; elsewhere None (nothing to tell)."""
    if not sys.stderr.isatty():
        return None
    import time

    start = time.perf_counter()

    def report(stage: str) -> None:
        print(f"illustrate: bench {bench}: {stage} ({time.perf_counter() - start:.0f} s)",
              file=sys.stderr)

    return report


def write_records(results, as_json: bool) -> int:
    """The records as a table at the end, or with --json a line each as it is measured."""
    from illustrator.bench import records

    if as_json:
        for record in results:
            records.write_json_lines([record], sys.stdout)
            sys.stdout.flush()
    else:
        records.write_table(list(results), sys.stdout)
    return EXIT_OK


def add_bench_kernel(group) -> None:
    from illustrator.bench.kernel import SUITES

    parser = group.add_parser("kernel", help="time the native kernel against oracles")
    add_output_options(parser, "small inputs, a few seconds")
    parser.add_argument("--suite", action="append", choices=sorted(SUITES),
                        help="suite to run (repeatable; default: all)")
    parser.set_defaults(run=run_bench_kernel)


def run_bench_kernel(args: argparse.Namespace) -> int:
    from illustrator.bench import kernel, records

    names = args.suite or list(kernel.SUITES)
    results = kernel.run(names, args.quick)
    (records.write_json_lines if args.json else records.write_table)(results, sys.stdout)
    return EXIT_OK


def add_bench_rays(group) -> None:
    parser = group.add_parser(
        "rays", help="primary rays per second against depth and normal error",
        description="Cast an orthographic grid of primary rays at each model with our exact "
                    "method, OpenCASCADE's IntCurvesFace_ShapeIntersector (a sample) and "
                    "Embree on triangulations at several resolutions, and let POV-Ray "
                    "render its teapot at the same size: rays per second next to the "
                    "depth error (fraction of the diagonal) and normal error (degrees). "
                    "Default inputs: samples/teapot.bpt and ../shared/data/step.")
    add_output_options(parser, "the teapot and a few small STEP files at 128x128, under 30 s")
    parser.add_argument("--size", type=_positive_int, metavar="N",
                        help="rays per side of the grid (default 1024; 128 with --quick)")
    parser.add_argument("--files", nargs="+", metavar="FILE",
                        help="models to cast at (.bpt, .step, .stp, .iges, .igs)")
    parser.set_defaults(run=run_bench_rays)


def _positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def run_bench_rays(args: argparse.Namespace) -> int:
    from dataclasses import replace
    from pathlib import Path

    from illustrator.bench import rays

    settings = rays.QUICK if args.quick else rays.FULL
    if args.size:
        settings = replace(settings, size=args.size)
    files = [Path(f) for f in args.files] if args.files else rays.default_files(args.quick)
    if not files:
        raise UsageError("no models to cast at: pass --files")
    rays.check_files(files)  # before any output
    return write_records(rays.run(files, settings, stage_reporter("rays")), args.json)


def add_bench_ray_checks(group) -> None:
    parser = group.add_parser(
        "ray-checks", help="ray hits against OCC's intersector, and leak checks, at full counts",
        description="For each STEP or IGES file (default: ../shared/data/step): first hits "
                    "of 10,000 rays against OpenCASCADE's IntCurvesFace_ShapeIntersector, "
                    "and 10^6 random full lines (and lines through edges, vertices and "
                    "patch seams) through every closed, watertight body, each of which must "
                    "cross it an even number of times. `mismatches` must be 0.")
    parser.add_argument("files", nargs="*", metavar="FILE", help="STEP or IGES files")
    add_output_options(parser, "3 small files, 500 rays and 20,000 lines a body")
    parser.set_defaults(run=run_bench_ray_checks)


def run_bench_ray_checks(args: argparse.Namespace) -> int:
    from pathlib import Path

    from illustrator.bench import ray_check_runs

    counts = ray_check_runs.QUICK if args.quick else ray_check_runs.FULL
    files = [Path(f) for f in args.files] or ray_check_runs.default_files(args.quick)
    if not files:
        raise UsageError("no STEP files here (../shared/data/step): pass FILE")
    ray_check_runs.check_files(files)  # before any output
    return write_records(ray_check_runs.run(files, counts, stage_reporter("ray-checks")), args.json)


def add_bench_import(group) -> None:
    parser = group.add_parser(
        "import", help="time per face of importing, next to the conversion error",
        description="Import every STEP and IGES file of ../shared/data and samples/ (or the "
                    "FILES given), timing the read and the conversion per face, and measure "
                    "the conversion against OpenCASCADE's own geometry.")
    parser.add_argument("files", nargs="*", metavar="FILE", help="model files (default: all)")
    add_output_options(parser, "a few small files")
    parser.set_defaults(run=run_bench_import)


def run_bench_import(args: argparse.Namespace) -> int:
    from pathlib import Path

    from illustrator.bench import imports, records

    files = [Path(f) for f in args.files] or None
    results = imports.import_suite(args.quick, files)
    if not results:
        raise UsageError("no model files found (../shared/data and samples/ are empty)")
    (records.write_json_lines if args.json else records.write_table)(results, sys.stdout)
    return EXIT_OK


def add_bench_draw(group) -> None:
    from illustrator.bench import drawings

    parser = group.add_parser(
        "draw", help="drawing time next to CadQuery's SVG export, lines against OCC's HLR",
        description="Draw every STEP file of ../shared/data/step and samples/ (or the FILES "
                    "given) in the standard views: our time (import, draw, SVG), paths and "
                    "bytes next to CadQuery's SVG export of the same shape, and the distance "
                    "of our visible and hidden lines to those of OpenCASCADE's exact "
                    "HLRBRep_Algo in the same view, relative to the drawing's diagonal. "
                    "Both drawings of each case that disagrees are written to --out.")
    parser.add_argument("files", nargs="*", metavar="FILE", help="STEP files (default: all)")
    add_output_options(parser, "3 small files, 2 views")
    parser.add_argument("--views", metavar="V,V,...",
                        help=f"views (default: {','.join(drawings.VIEWS)}; quick: "
                             f"{','.join(drawings.QUICK_VIEWS)})")
    parser.add_argument("--out", metavar="DIR",
                        help="folder for the drawings of disagreeing cases (default: a new "
                             "temporary folder, named at the end)")
    parser.set_defaults(run=drawings.run_command)


def add_bench_plate(group) -> None:
    parser = group.add_parser(
        "plate", help="time per shaded plate and rays per second, next to POV-Ray",
        description="Render samples/teapot_cup.toml, water_drop.toml and bracket.step as "
                    "`illustrate plate` does (default samples and 1 per pixel): seconds, "
                    "rays per second per stage, clipping iterations per metaball hit; then "
                    "the teapot and both metaball scenes by POV-Ray (blob and isosurface "
                    "metaballs, bicubic_patch teapot) beside our plate of the same camera "
                    "and lights: the time ratio and the image difference.")
    add_output_options(parser, "256x192 plates, a few seconds a case")
    parser.add_argument("--size", type=_size, metavar="WxH",
                        help="plate size in pixels (default 1024x768; 256x192 with --quick)")
    parser.add_argument("--out", metavar="DIR",
                        help="keep the compared images and POV-Ray scenes in this folder")
    parser.set_defaults(run=run_bench_plate)


def run_bench_plate(args: argparse.Namespace) -> int:
    from dataclasses import replace
    from pathlib import Path

    from illustrator.bench import plates

    settings = plates.QUICK if args.quick else plates.FULL
    if args.size:
        settings = replace(settings, width=args.size[0], height=args.size[1])
    out = Path(args.out) if args.out else None
    if out is not None and not out.is_dir():
        raise UsageError(f"{out}: no such folder")
    return write_records(plates.run(settings, out, stage_reporter("plate")), args.json)


BENCH_COMMANDS: list[Callable] = [add_bench_kernel, add_bench_import, add_bench_rays,
                                  add_bench_ray_checks, add_bench_draw, add_bench_plate]


def _vector(text: str) -> tuple[float, float, float]:
    try:
        values = tuple(float(x) for x in text.split(","))
    except ValueError:
        values = ()
    if len(values) != 3:
        raise argparse.ArgumentTypeError(f"expected X,Y,Z, got '{text}'")
    return values


def add_draw(group) -> None:
    parser = group.add_parser(
        "draw", help="hidden-line drawing of a model as exact vector SVG",
        description="Draw the visible (and with --hidden, hidden) edges, silhouettes and "
                    "body intersections of a model in an orthographic view, as exact lines, "
                    "arcs and Bezier curves in connected SVG paths. User units are model "
                    "units (mm for STEP and IGES).")
    parser.add_argument("input", metavar="INPUT", help="model file (STEP, IGES, BREP, .bpt)")
    parser.add_argument("-o", "--output", required=True, metavar="OUT.svg", help="the drawing")
    parser.add_argument("--view", default="iso",
                        help="front, back, top, bottom, left, right, iso (default), or X,Y,Z: "
                             "the direction from the eye into the scene")
    parser.add_argument("--up", type=_vector, metavar="X,Y,Z", help="up in the drawing (default Z)")
    parser.add_argument("--hidden", action="store_true", help="draw hidden lines, dashed")
    parser.add_argument("--smooth", action="store_true", help="draw smooth (tangent) edges, thin")
    parser.add_argument("--tolerance", type=float, metavar="T",
                        help="drawing tolerance in model units (default 1e-5 of the model size)")
    parser.set_defaults(run=run_draw)


def run_draw(args: argparse.Namespace) -> int:
    import time
    from pathlib import Path

    import importers
    from illustrator.drawing import draw
    from illustrator.view import View

    if Path(args.output).suffix.lower() != ".svg":
        raise UsageError(f"{args.output}: the drawing must be an .svg file")
    if args.tolerance is not None and not args.tolerance > 0:
        raise UsageError("--tolerance must be positive")
    view = View.named(args.view, up=args.up)  # bad views fail before any work
    progress = sys.stderr.isatty()
    start = time.perf_counter()

    def report(stage: str) -> None:
        if progress:
            print(f"illustrate: {stage} ({time.perf_counter() - start:.1f} s)", file=sys.stderr)

    report("importing")
    scene = importers.load(args.input, intersections=True)
    report(f"drawing {len(scene.faces)} faces, {len(scene.edges)} edges")
    drawing = draw(scene, view=view, hidden=args.hidden, smooth=args.smooth, tolerance=args.tolerance)
    drawing.save(args.output)
    report(f"wrote {args.output}: {len(drawing.lines.chains)} paths")
    return EXIT_OK


def _size(text: str) -> tuple[int, int]:
    parts = text.lower().split("x")
    try:
        width, height = (int(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT in pixels, e.g. 800x600, "
                                         f"got '{text}'") from None
    if width < 1 or height < 1:
        raise argparse.ArgumentTypeError(f"the size must be at least 1x1 pixels, got '{text}'")
    return width, height


def add_plate(group) -> None:
    from renderers.plate import DEFAULT_FOV, PlateOptions

    defaults = PlateOptions()
    parser = group.add_parser(
        "plate", help="shaded figure plate of a model as PNG, ray-traced",
        description="Ray-trace the exact patches and metaballs of a model into a shaded "
                    "PNG: Lambert and Blinn shading in the bodies' colours, shadows, mirror "
                    "and glass materials, a ground plane under the model, anti-aliased. "
                    "INPUT is a STEP, IGES, BREP or .bpt file, a metaball .toml or a scene "
                    ".toml that combines them with colours, materials, lights and a view "
                    "(see importers/scene_files.py).")
    parser.add_argument("input", metavar="INPUT", help="model or scene file")
    parser.add_argument("-o", "--output", required=True, metavar="OUT.png", help="the plate")
    parser.add_argument("--view",
                        help="front, back, top, bottom, left, right, iso, or X,Y,Z: the "
                             "direction from the eye into the scene (default: the scene "
                             "file's view, else iso)")
    parser.add_argument("--up", type=_vector, metavar="X,Y,Z", help="up in the image (default Z)")
    parser.add_argument("--size", type=_size, default=(defaults.width, defaults.height),
                        metavar="WxH", help=f"pixels (default {defaults.width}x{defaults.height})")
    parser.add_argument("--samples", type=_positive_int, default=defaults.samples, metavar="N",
                        help=f"samples per pixel where the image has edges (default "
                             f"{defaults.samples}; 1: none)")
    parser.add_argument("--lights", metavar="SPEC",
                        help="KIND:X,Y,Z[:INTENSITY] separated by ';' (KIND directional, X,Y,Z "
                             "the direction the light travels; or point, X,Y,Z its position), "
                             "or none (default: the scene file's, else a key and a fill light)")
    parser.add_argument("--ground", action=argparse.BooleanOptionalAction, default=None,
                        help="a ground plane with the model's shadow under it (default: on, "
                             "unless the scene file says otherwise)")
    parser.add_argument("--no-shadows", dest="shadows", action="store_false",
                        help="no shadow rays (faster)")
    parser.add_argument("--overlay", action="store_true",
                        help="lay the hidden-line drawing of the view over the shading")
    parser.add_argument("--perspective", type=float, nargs="?", const=DEFAULT_FOV, metavar="FOV",
                        help=f"perspective with this field of view in degrees across (default "
                             f"{DEFAULT_FOV:g}); orthographic without")
    parser.set_defaults(run=run_plate)


def run_plate(args: argparse.Namespace) -> int:
    import time
    from pathlib import Path

    import importers
    from illustrator.lights import parse_lights
    from illustrator.progress import ProgressBar
    from illustrator.view import View
    from renderers.plate import PlateOptions, render
    from renderers.png import check_writable

    if Path(args.output).suffix.lower() != ".png":
        raise UsageError(f"{args.output}: the plate must be a .png file")
    check_writable(args.output)  # before minutes of work, not after
    view = View.named(args.view, up=args.up) if args.view else None
    width, height = args.size
    options = PlateOptions(
        width=width, height=height, samples=args.samples, perspective=args.perspective,
        lights=tuple(parse_lights(args.lights)) if args.lights is not None else None,
        shadows=args.shadows, ground=args.ground, overlay=args.overlay)
    progress = ProgressBar("illustrate: plate") if sys.stderr.isatty() else None
    start = time.perf_counter()
    try:
        if progress:
            progress(0.0, "importing")
        scene = importers.load(args.input, intersections=args.overlay)
        plate = render(scene, view, args.up, options, progress)
        plate.save(args.output)
    finally:
        if progress:
            progress.close()
    if progress:
        rays = plate.stats.rays
        print(f"illustrate: wrote {args.output}: {width}x{height}, {rays:,} rays, "
              f"{time.perf_counter() - start:.1f} s", file=sys.stderr)
    return EXIT_OK


def add_info(group) -> None:
    parser = group.add_parser(
        "info", help="what a model file holds: bodies, faces by type, patches, edges",
        description="Import a model (STEP, IGES, BREP, .bpt, metaball .toml) and report its "
                    "bodies, faces by surface type, patch and edge counts, bounding box "
                    "(STEP and IGES in millimetres) and the worst conversion error.")
    parser.add_argument("input", metavar="INPUT", help="model file")
    parser.add_argument("--json", action="store_true", help="the summary as one JSON object")
    parser.set_defaults(run=run_info)


def run_info(args: argparse.Namespace) -> int:
    import json

    import importers
    from illustrator.summary import format_summary, summarize

    summary = summarize(importers.load(args.input))
    print(json.dumps(summary.as_dict()) if args.json else format_summary(summary))
    return EXIT_OK


def add_bench(group) -> None:
    parser = group.add_parser("bench", help="speed against accuracy, per suite")
    bench = parser.add_subparsers(title="benchmarks", dest="benchmark", required=True,
                                  metavar="BENCHMARK")
    for add in BENCH_COMMANDS:
        add(bench)


COMMANDS: list[Callable] = [add_draw, add_plate, add_info, add_bench]


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="illustrate",
        description="Exact hidden-line drawings and shaded plates of CAD models.")
    parser.add_argument("--version", action="version",
                        version=f"illustrate {illustrator.__version__}")
    commands = parser.add_subparsers(title="commands", dest="command", required=True,
                                     metavar="COMMAND")
    for add in COMMANDS:
        add(commands)
    return parser


def _one_line_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """Warnings on the command line are for the user, not the developer: one line."""
    print(f"illustrate: warning: {message}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    warnings.showwarning = _one_line_warning
    try:
        return args.run(args)
    except (UsageError, ValueError) as error:
        # ValueError covers the kernel's InvalidInputError family and the importers'
        # InputFileError: bad input, not a bug.
        print(f"illustrate: error: {error}", file=sys.stderr)
        return EXIT_USAGE
    except OSError as error:
        # A missing or unreadable input, an unwritable output: say which, no traceback.
        where = f"{error.filename}: " if error.filename else ""
        print(f"illustrate: error: {where}{error.strerror or error}", file=sys.stderr)
        return EXIT_USAGE
    except BrokenPipeError:
        # The reader went away (`| head`): stop quietly, as Unix tools do.
        sys.stdout = None
        return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
