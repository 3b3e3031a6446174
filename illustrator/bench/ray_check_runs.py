"""`illustrate bench ray-checks`: the ray kernel's correctness checks at the full counts
the ray issue asks for, which the test suite runs only in part to stay within its time
budget (tests/test_rays_vs_occ.py, tests/test_rays_leaks.py):

- first hits against OCC's IntCurvesFace_ShapeIntersector on 10,000 rays per file (half
  from random origins in the grown box, half aimed at points of the faces), with ties on
  shared edges told apart (`ray_checks.occ_agreement`);
- no leaks: every closed, watertight body of each file shot with 10^6 random full lines,
  and with lines through points of its edges, its vertices and its patch seams; a line
  must cross the body an even number of times. Violations on lines that OCC's own
  intersector crosses an odd number of times (gaps in the data) or out of order (two
  entries in a row: the body overlaps itself there) are counted apart
  (`ray_checks.kernel_leaks`).

One record per file for the agreement and one per body for the leaks; `mismatches` is
the count that must be zero (disagreements with OCC; lines that leak in our kernel and
not in OCC's).
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from importers.occ_files import quiet_occ

from . import ray_checks as rc
from . import rays
from .records import Record


@dataclass(frozen=True)
class Counts:
    """Rays against OCC per file (half random, half aimed), random lines per closed body,
    lines through boundary points per kind (edge, vertex, seam) per body."""

    occ_rays: int
    lines: int
    boundary: int


# Lines through boundary points cost OCC's classification of the point's two sides
# (about 11 ms a point on dm1-oc-214.stp, against 2 us a random line): 200 a kind keeps
# a body's checks near 10 s.
FULL = Counts(occ_rays=10_000, lines=1_000_000, boundary=200)
QUICK = Counts(occ_rays=500, lines=20_000, boundary=50)


def default_files(quick: bool) -> list[Path]:
    """The shared files, as bench rays takes them (a few with --quick); none without
    ../shared/data, and no warning then: the command asks for FILE in one line."""
    return rays.shared_step_files(quick) if rays.SHARED_STEP.is_dir() else []


def check_files(files: list[Path]) -> None:
    """Every input exists and is a file OCC reads (before anything runs)."""
    rays.check_files(files, rays.OCC_SUFFIXES, "ray-checks")


def agreement_record(path: Path, model: rc.OccModel, counts: Counts, rng) -> Record:
    half = counts.occ_rays // 2
    o1, d1 = rc.random_rays(model.scene, half, rng)
    o2, d2 = rc.aimed_rays(model, counts.occ_rays - half, rng)
    start = time.perf_counter()
    report = rc.occ_agreement(model, np.concatenate([o1, o2]), np.concatenate([d1, d2]))
    seconds = time.perf_counter() - start
    ties = report.edge_ties + report.same_t_ties + report.graze_ties + report.tolerance_ties
    return Record("ray-checks", path.name, "first hits vs OCC", report.rays,
                  1e6 * seconds / max(report.rays, 1), report.max_t_error, None,
                  mismatches=len(report.disagreements),
                  extra={"ties": ties, "occ_missed": len(report.occ_missed),
                         "occ_raised": report.occ_failed, "note": report.summary()})


def leak_records(path: Path, model: rc.OccModel, counts: Counts, rng) -> list[Record]:
    bodies = rc.watertight_bodies(model, rc.WATERTIGHT_LINES, rng)
    records = []
    for b in bodies:
        start = time.perf_counter()
        results = rc.closed_solid_checks(model, [b], counts.lines, counts.boundary, rng)
        seconds = time.perf_counter() - start
        sorted_leaks = rc.kernel_leaks(model, results)
        ours_only = sorted_leaks.ours_only
        lines = {kind: sum(r.report.lines for r in results if r.kind == kind) for kind in rc.LINE_KINDS}
        # Which kind of line leaks tells the mechanisms apart (edge lines: faces meeting
        # within tolerance at their edge; random lines: tolerant hits and gaps).
        leaking = {kind: sum(len(ours) for r, ours in ours_only if r.kind == kind) for kind in rc.LINE_KINDS}
        total = sum(lines.values())
        shown = "; ".join(f"{r.kind}: origin {r.origins[i].tolist()} direction "
                          f"{r.directions[i].tolist()}" for r, ours in ours_only[:1] for i in ours[:1])
        records.append(Record(
            "ray-checks", path.name, f"leaks, body {b}", total, 1e6 * seconds / max(total, 1), None,
            None, mismatches=sum(len(ours) for _, ours in ours_only),
            extra={**{f"{kind}_lines": n for kind, n in lines.items()},
                   **{f"{kind}_leaks": n for kind, n in leaking.items()}, "data_gaps": sorted_leaks.data_gaps,
                   "data_overlaps": sorted_leaks.data_overlaps, "occ_misses": sorted_leaks.occ_misses,
                   "note": shown or None}))
    if not bodies:
        records.append(Record("ray-checks", path.name, "leaks", 0, 0.0, None, None,
                              extra={"note": "no closed, watertight body by OCC's checks"}))
    return records


def file_records(path: Path, counts: Counts) -> list[Record]:
    rng = np.random.default_rng(sum(map(ord, path.name)))
    with quiet_occ(), warnings.catch_warnings():
        warnings.simplefilter("ignore")  # conversion warnings: `illustrate info` tells them
        model = rc.occ_model(path)
    return [agreement_record(path, model, counts, rng), *leak_records(path, model, counts, rng)]


def run(files: list[Path], counts: Counts, report=None):
    """The records of every file, as each file is done."""
    for path in files:
        if report:
            report(path.name)
        yield from file_records(path, counts)
