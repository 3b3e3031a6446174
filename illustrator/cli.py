"""The `illustrate` command line.

Each command is a function that adds its parser to the subcommand group and sets
`run`, a function of the parsed arguments returning the exit code. A new command (draw,
plate, info) or bench suite group (import, rays, draw, plate) is one more such function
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


def add_bench_kernel(group) -> None:
    from illustrator.bench.kernel import SUITES

    parser = group.add_parser("kernel", help="time the native kernel against oracles")
    parser.add_argument("--json", action="store_true", help="one JSON object per line")
    parser.add_argument("--quick", action="store_true", help="small inputs, a few seconds")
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
    parser.add_argument("--json", action="store_true", help="one JSON object per line")
    parser.add_argument("--quick", action="store_true",
                        help="the teapot and a few small STEP files at 128x128, under 30 s")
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

    from illustrator.bench import rays, records

    settings = rays.QUICK if args.quick else rays.FULL
    if args.size:
        settings = replace(settings, size=args.size)
    files = [Path(f) for f in args.files] if args.files else rays.default_files(args.quick)
    if not files:
        raise UsageError("no models to cast at: pass --files")
    rays.check_files(files)  # before any output
    results = rays.run(files, settings)
    if args.json:
        for record in results:  # a line per record as soon as it is measured
            records.write_json_lines([record], sys.stdout)
            sys.stdout.flush()
    else:
        records.write_table(list(results), sys.stdout)
    return EXIT_OK


BENCH_COMMANDS: list[Callable] = [add_bench_kernel, add_bench_rays]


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


COMMANDS: list[Callable] = [add_info, add_bench]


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
