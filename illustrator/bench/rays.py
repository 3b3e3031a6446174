"""`illustrate bench rays`: primary rays per second against depth and normal error.

For each input, a `size` x `size` orthographic grid of primary rays over the model's box
(`ray_grid`) is cast by every method; each record is one input and one method:

- `exact`: our Bezier clipping (`Scene.intersect`) on all cores, and again held to one
  core (`timing.one_core`; on every 4th row of the grid) for a per-core comparison with
  the single-threaded methods; `iterations` is the mean clipping iterations per hit ray;
- `occ`: OpenCASCADE's `IntCurvesFace_ShapeIntersector` (STEP and IGES inputs, read by
  OCC's own reader) on a random sample of the rays, one `PerformNearest` per ray;
- `embree`: Embree (embreex, one thread) on triangulations: OCC's `BRepMesh` at linear
  deflections that are fractions of the diagonal, or, for a patch file (the teapot), our
  uniform sampling of every patch at several steps per side; smooth-shading normals;
- `povray`: POV-Ray rendering its own teapot scene at the same size (`povray`), once
  per thread count, next to which the teapot's `exact` rows are the comparison;
- `metaballs`: the seed's mixed scene (samples/teapot_cup.toml) at 1024 x 768 (256 x 192
  with --quick): the balls alone and with the teapot, rays per second and clipping
  iterations per ball hit (`metaball_rays`).

The reference (`ray_compare` says how a record's errors and mismatches are counted):
for STEP and IGES inputs, OCC's intersector on its sample: every method is scored on the
same sampled rays (where OCC's first face and ours differ but both are hit at that t,
overlapping faces of the model, the reference takes ours: `coincident_faces`). For a patch file, OCC has no shape: the reference is our exact method
on all rays, and the exact method's own errors are those of its hits against mpmath
(`patch_check`) on a sample of them. `max_error` is the depth error relative to the
scene's diagonal, `normal_error` degrees.

Times: `median_us` is microseconds per ray, the median over `repeats` timed batches of
the batch time divided by its rays (for OCC, a batch is one pass over the sample: its
summed query times net of the same calls' time on an empty intersector, the cost of
calling it from Python that a C++ caller would not pay (the OCC row's note gives it
per ray; `OccHits.query_seconds`); a pass of OCC_ONCE seconds or more is timed once; OCC's
passes and those of our method on all cores are taken in turn, `timing.paired_medians`);
`rate` = rays per second = 1e6 / median_us (for POV-Ray: its rays traced over its trace
time); `vs_occ` = a row's rate over OCC's on the same input. Building the BVHs, meshing,
reading files: not timed in these.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Callable, Iterator
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

import importers
from importers.occ_files import quiet_occ

from ..scene import Scene
from . import embree_rays, metaball_rays, povray
from .inputs import SAMPLES, SHARED_DATA
from .patch_check import check_hits
from .patch_mesh import triangulate_patches
from .ray_compare import SAME_SURFACE, Probe, score
from .ray_grid import RayGrid, primary_rays
from .ray_records import missing_record, ray_record, timed_record, with_scores, with_speedup
from .records import Record
from .timing import one_core, paired_medians, timed, wall

PATCH_SUFFIXES = {".bpt"}
OCC_SUFFIXES = {".step", ".stp", ".iges", ".igs"}
# A pass of OCC's intersector over the sample that takes this long (seconds) is timed
# once: over that long, the machine's noise averages out (and a third pass of the
# slowest files would add minutes).
OCC_ONCE = 2.0
SAMPLE_SEED = 4
# Our method held to one core is timed on every this many rows of the grid (the same
# picture, sampled): a quarter of the cost of a second full run.
ONE_CORE_ROW_STRIDE = 4
# Warn when the one-minute load average is above this fraction of the cores: another
# job is then taking time from ours.
BUSY_LOAD = 0.5


@dataclass(frozen=True)
class Settings:
    size: int                          # rays per side of the grid
    repeats: int                       # timed batches per method and input
    occ_sample: int                    # rays OCC's intersector is run on (and scored on)
    deflections: tuple[float, ...]     # BRepMesh linear deflection / diagonal
    patch_steps: tuple[int, ...]       # teapot triangulation: cells per patch side
    mp_sample: int                     # exact hits refined by mpmath (patch files)
    povray_repeats: int                # renders per thread count (median rate kept)
    metaball_size: tuple[int, int]     # width, height of the metaball scene's grid
    povray_threads: tuple[int, ...] = (1, 2)


# The finest teapot mesh, 512 x 512 cells per patch (16.8 M triangles, 3 GB while it is
# cast at), is as close as memory lets Embree come to the depth error of the exact
# method: still 1e-4 of the diagonal against ~1e-15.
FULL = Settings(size=1024, repeats=5, occ_sample=2000, deflections=(1e-2, 1e-3, 1e-4),
                patch_steps=(8, 32, 128, 256, 512), mp_sample=200, povray_repeats=3,
                metaball_size=(1024, 768))
QUICK = Settings(size=128, repeats=2, occ_sample=200, deflections=(1e-2, 1e-3),
                 patch_steps=(8, 32), mp_sample=20, povray_repeats=1, metaball_size=(256, 192))

TEAPOT = SAMPLES / "teapot.bpt"
SHARED_STEP = SHARED_DATA / "step"
# --quick: a few small shared files of different kinds (tori and cones; planes and
# cylinders with holes; rational B-spline cylinders in an assembly).
QUICK_STEP = ("screw.step", "io1-ug-214.stp", "dm1-oc-214.stp")


def shared_step_files(quick: bool) -> list[Path]:
    """The shared STEP and IGES files (QUICK_STEP with --quick), those of them that are
    here (a source checkout next to ../shared/data)."""
    if not SHARED_STEP.is_dir():
        warnings.warn(f"{SHARED_STEP} not found: no STEP files in the bench")
        return []
    if quick:
        return [SHARED_STEP / name for name in QUICK_STEP if (SHARED_STEP / name).is_file()]
    return sorted(p for p in SHARED_STEP.glob("*") if p.suffix.lower() in OCC_SUFFIXES)


def default_files(quick: bool) -> list[Path]:
    """The teapot and the shared STEP files (a few of them with --quick), those of them
    that are here."""
    step = shared_step_files(quick)
    if not TEAPOT.is_file():
        warnings.warn(f"{TEAPOT} not found: no teapot in the bench")
        return step
    return [TEAPOT, *step]


def check_files(files: list[Path], kinds: set[str] = PATCH_SUFFIXES | OCC_SUFFIXES,
                bench: str = "rays") -> None:
    """Every input exists and is of a kind (suffix) the bench takes, before anything
    runs."""
    for path in files:
        if not path.is_file():
            raise FileNotFoundError(2, "No such file", str(path))
        if path.suffix.lower() not in kinds:
            raise ValueError(f"{path}: bench {bench} takes {', '.join(sorted(kinds))} files")


def busy_machine() -> str | None:
    """A warning if other work is using the cores the timings need, else None."""
    if not hasattr(os, "getloadavg"):
        return None
    load, cores = os.getloadavg()[0], os.cpu_count() or 1
    if load > BUSY_LOAD * cores:
        return (f"load average {load:.1f} on {cores} cores before the bench: "
                "the times share the machine with other work")
    return None


def _exact_probe(hits) -> Probe:
    return Probe(hits.t, hits.face, hits.normal)


def _warm(scene: Scene, grid: RayGrid) -> None:
    """Untimed, a first call of the timed size builds the BVH and maps the memory of the
    outputs, which the kernel keeps for the next calls (output_blocks.hpp): fresh pages
    fault on first write, which made a first call on the sphere 2.5 times as slow as the
    next. A renderer pays that once; the rate is the next calls'."""
    scene.intersect(grid.origins, grid.directions)


def _exact_records(case: str, scene: Scene, grid: RayGrid, settings: Settings,
                   reference: Probe | None, sample: np.ndarray | None,
                   timed_all: tuple[object, float] | None = None):
    """Our method on all cores (unless `timed_all` holds its hits and seconds, timed
    already: see occ_file_records) and on one: (records scored against the reference on
    the sample, or unscored if None; the hits)."""
    if timed_all is None:
        _warm(scene, grid)
        origins, directions = grid.origins, grid.directions
        timed_all = timed(lambda: scene.intersect(origins, directions), settings.repeats)
    hits, seconds = timed_all
    rows = grid.every_row(ONE_CORE_ROW_STRIDE)
    # The rows are gathered once: copying them is the bench's work, not a ray's (inside
    # the timed call it took a third of the 1-core time on the smallest files).
    origins_one, directions_one = grid.origins[rows], grid.directions[rows]
    seconds_one = None
    with one_core() as pinned:
        if pinned:
            scene.intersect(origins_one, directions_one)  # maps its outputs, as _warm
            _, seconds_one = timed(lambda: scene.intersect(origins_one, directions_one), settings.repeats)
    s = score(_exact_probe(hits).take(sample), reference, scene.diagonal()) if reference else None
    iterations = float(hits.iterations[hits.hit].mean()) if hits.hit.any() else None
    cores = os.cpu_count() or 1
    records = [timed_record(case, f"exact ({cores} threads)", len(grid), seconds, s,
                            iterations=iterations)]
    if seconds_one is not None:
        records.append(timed_record(case, "exact (1 core)", len(rows), seconds_one, s,
                                    iterations=iterations))
    return records, hits


def _embree_record(case: str, method: str, mesh, scene: Scene, grid: RayGrid,
                   settings: Settings, reference: Probe, sample: np.ndarray | None,
                   note: str) -> Record:
    diagonal = scene.diagonal()
    caster = embree_rays.EmbreeCaster(mesh, scene.bounding_box().mean(axis=0))
    origins32, directions32 = caster.rays(grid.origins, grid.directions)
    raw, seconds = timed(lambda: caster.cast(origins32, directions32), settings.repeats)
    probe = caster.probe(raw)
    if sample is not None:
        probe = probe.take(sample)
    return timed_record(case, method, len(grid), seconds, score(probe, reference, diagonal),
                        triangles=len(mesh), note=note)


def patch_file_records(path: Path, settings: Settings) -> list[Record]:
    """A Bezier patch file: exact (checked by mpmath) and uniform triangulations."""
    case, scene = path.name, importers.load(path)
    grid = primary_rays(scene.bounding_box(), settings.size)
    records, hits = _exact_records(case, scene, grid, settings, None, None)
    checked = check_hits(scene, grid.origins, grid.direction, hits, settings.mp_sample,
                         SAMPLE_SEED)
    note = f"errors: {checked.compared} hits vs mpmath"
    records = [with_scores(r, checked, note) for r in records]
    reference = _exact_probe(hits)
    for steps in settings.patch_steps:
        method = f"embree {steps}x{steps}/patch"
        if embree_rays.MISSING:
            records.append(missing_record(case, method, embree_rays.MISSING))
            continue
        records.append(_embree_record(case, method, triangulate_patches(scene, steps), scene,
                                      grid, settings, reference, None,
                                      "1 thread; vs exact, all rays"))
    return records


def occ_file_records(path: Path, settings: Settings) -> list[Record]:
    """A STEP or IGES file: exact, OCC's intersector (the reference on its sample) and
    OCC triangulations."""
    from .occ_rays import coincident_faces, read_model, triangulate

    case = path.name
    with quiet_occ(), warnings.catch_warnings():
        warnings.simplefilter("ignore")  # conversion warnings: `illustrate info` tells them
        scene = importers.load(path)
    grid = primary_rays(scene.bounding_box(), settings.size)
    diagonal = scene.diagonal()
    model = read_model(path)
    rng = np.random.default_rng(SAMPLE_SEED)
    sample = np.sort(rng.choice(len(grid), size=min(settings.occ_sample, len(grid)), replace=False))
    origins, directions = grid.origins[sample], grid.directions[sample]
    all_origins, all_directions = grid.origins, grid.directions
    _warm(scene, grid)
    # OCC's passes over the sample and ours over the grid in turn, `repeats` rounds (one
    # OCC pass, where it takes OCC_ONCE or longer), each side's rate the median of its
    # passes: the two rates come from the same stretches of the machine's time.
    (occ, occ_seconds), timed_all = paired_medians(
        [lambda: _occ_pass(model, origins, directions),
         lambda: wall(lambda: scene.intersect(all_origins, all_directions))],
        settings.repeats, below=OCC_ONCE)
    # Faces that overlap in the model are hit at one t by both sides, the first of them
    # chosen by each its own way: a tie, not a mismatch.
    reference = coincident_faces(model, occ.probe, _exact_probe(scene.intersect(origins, directions)),
                                 origins, directions, SAME_SURFACE * diagonal)
    records, _ = _exact_records(case, scene, grid, settings, reference, sample, timed_all)
    sampled = f"errors: {len(sample)} sampled rays vs occ"
    records = [replace(r, extra={**r.extra, "note": sampled}) for r in records]
    call_us = occ.call_seconds / len(sample) * 1e6
    records.append(timed_record(case, "occ IntCurvesFace (1 thread)", len(sample),
                                occ_seconds,
                                note=f"reference; {int(reference.hit.sum())} hits; "
                                     f"net of {call_us:.2f} us a call from Python"))
    for fraction in settings.deflections:
        method = f"embree mesh {fraction:g}"
        if embree_rays.MISSING:
            records.append(missing_record(case, method, embree_rays.MISSING))
            continue
        meshed = triangulate(model, fraction * diagonal)
        records.append(_embree_record(
            case, method, meshed.mesh, scene, grid, settings, reference, sample,
            f"1 thread; BRepMesh {meshed.seconds:.2g} s"))
    occ_rate = len(sample) / occ_seconds
    return [with_speedup(r, occ_rate) for r in records]


def _occ_pass(model, origins: np.ndarray, directions: np.ndarray):
    from .occ_rays import occ_first_hits

    hits = occ_first_hits(model, origins, directions)
    return hits, hits.query_seconds


def povray_records(settings: Settings) -> list[Record]:
    case = povray.TEAPOT_SCENE.name
    why = povray.missing()
    if why:
        return [missing_record(case, "povray", why)]
    records = []
    for threads in settings.povray_threads:
        renders = sorted((povray.render_teapot(settings.size, threads)
                          for _ in range(settings.povray_repeats)), key=lambda r: r.rate)
        render = renders[len(renders) // 2]
        plural = "s" if render.threads > 1 else ""
        records.append(ray_record(
            case, f"povray bicubic_patch ({render.threads} thread{plural})", render.rays,
            1e6 / render.rate, rate=render.rate,
            note=f"{settings.size}x{settings.size}; +{render.shadow_rays} shadow rays untimed"))
    return records


def file_records(path: Path, settings: Settings) -> list[Record]:
    if path.suffix.lower() in PATCH_SUFFIXES:
        return patch_file_records(path, settings)
    return occ_file_records(path, settings)


def run(files: list[Path], settings: Settings,
        progress: Callable[[str], None] | None = None) -> Iterator[Record]:
    """Records input by input (as they are measured), then POV-Ray's and the metaball
    scene's; `progress` is told what comes next."""
    check_files(files)
    busy = busy_machine()
    if busy:
        warnings.warn(busy)
    tell = progress or (lambda stage: None)
    for k, path in enumerate(files, start=1):
        tell(f"{k}/{len(files)} {path.name}")
        yield from file_records(path, settings)
    tell("povray")
    yield from povray_records(settings)
    if metaball_rays.TEAPOT_CUP.is_file():
        tell("metaballs")
        yield from metaball_rays.records(*settings.metaball_size, settings.repeats,
                                         settings.mp_sample)
    else:
        warnings.warn(f"{metaball_rays.TEAPOT_CUP} not found: no metaballs in the bench")
