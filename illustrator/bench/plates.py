"""`illustrate bench plate`: time per shaded plate and rays per second, Bezier clipping
iterations per metaball hit, and POV-Ray rendering the same scenes beside ours.

Plates (`plate_records`): the seed's mixed scene (samples/teapot_cup.toml: Newell's
teapot, 32 bicubic patches, and a cup of 4 metaballs, one negative), the water drop on a
Bezier dish (samples/water_drop.toml) and a sample part (samples/bracket.step), each
rendered as `illustrate plate` renders it (its default view, lights, ground and
shadows) at the bench size, once with the default samples per pixel (adaptive: all of
them only where one sample shows an edge) and once with 1. `seconds` is the plate's wall
time on all cores, building the ray scene's BVHs not included (`build_s`, once per
scene); `*_rate` are rays per second per stage (primary, shadow, secondary: reflected
and refracted), the stage's rays over its seconds in the kernel; `shading_s` is the
rest (ray set-up and shading in numpy). `iterations` is the mean Bezier clipping
iterations per metaball hit, `hit_section` those in the section holding the hit alone
(metaball_iterations.py): the plate's primary rays (pixel centres) cast at the scene's
metaballs alone, so that patch iterations do not count.

POV-Ray (`compare_records`): the teapot (bicubic patches only) and both metaball scenes,
written as POV-Ray scenes (povray_scenes.py: the same camera ray through every pixel
centre, the same lights, colours, ambient and shadows) and rendered by POV-Ray without
anti-aliasing on 1 thread and on all, beside our plate of the same set-up: 1 sample per
pixel, no ground, a plain background (POV-Ray has no fading ground) on all cores and on
one. The metaballs go to POV-Ray twice: as a `blob` (POV-Ray's own, different field:
the time of POV-Ray's metaballs) and as an `isosurface` of Wyvill's field (our surface:
the geometric comparison). `ratio` is our plate's seconds over POV-Ray's whole run
(parsing, which subdivides its bicubic patches, bounding, tracing, writing) on the same
number of threads, `ratio_trace` over its trace time alone; `mask_diff` and `mad` say
how far the images are apart (plate_compare.py).
"""

from __future__ import annotations

import os
import tempfile
import warnings
from collections.abc import Callable, Iterator
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

import importers
from importers.occ_files import quiet_occ
from illustrator.lights import default_lights
from illustrator.scene import Scene
from renderers.color import to_linear
from renderers.extent import model_box
from renderers.plate import Plate, PlateOptions, make_camera, render
from renderers.surfaces import surfaces

from . import metaball_iterations, povray
from . import povray_scenes as pov
from .inputs import SAMPLES
from .plate_compare import ImageDifference, coverage, difference, pixel_centre_rays, read_rgba
from .rays import busy_machine
from .records import Record
from .timing import one_core, timed

SUITE = "plate"

PLATE_CASES = ("teapot_cup.toml", "water_drop.toml", "bracket.step")
COMPARE_CASES = ("teapot.bpt", "teapot_cup.toml", "water_drop.toml")

# The comparison's plain background (sRGB), the same in both renders (POV-Ray writes
# it transparent: the alpha is its coverage mask).
COMPARE_BACKGROUND = (0.9, 0.9, 0.9)

# Ray stages of a plate (renderers/stage_stats.py names) and the columns of their rates.
RAY_STAGES = {"primary": "primary_rate", "shadow": "shadow_rate", "bounce": "secondary_rate"}


@dataclass(frozen=True)
class Settings:
    width: int
    height: int
    povray_threads: tuple[int, ...] = (1, os.cpu_count() or 1)


FULL = Settings(1024, 768)
QUICK = Settings(256, 192)


def plate_record(case: str, method: str, plate: Plate, seconds: float, iterations: float | None,
                 **extra) -> Record:
    """A record of one of our plates: its time and its rays per second by stage."""
    pixels = plate.camera.width * plate.camera.height
    stages = plate.stats.stages
    rates = {column: (stages[name].rays / stages[name].seconds
                      if name in stages and stages[name].seconds > 0 else None)
             for name, column in RAY_STAGES.items()}
    shading = stages.get("shading")
    return Record(SUITE, case, method, pixels, seconds / pixels * 1e6, None, iterations,
                  extra={"seconds": seconds, "rays": plate.stats.rays, **rates,
                         "shading_s": shading.seconds if shading else None,
                         "refined": plate.stats.refined_pixels / pixels, **extra})


def missing_record(case: str, method: str, why: str) -> Record:
    return Record(SUITE, case, method, 0, None, None, None, extra={"note": why})


def load(path: Path) -> Scene:
    with quiet_occ(), warnings.catch_warnings():
        warnings.simplefilter("ignore")  # conversion warnings: `illustrate info` tells them
        return importers.load(path)


def build_seconds(scene: Scene) -> float:
    """Build the scene's ray structures (BVHs) with one ray, untimed by the plates."""
    _, seconds = timed(lambda: scene.intersect(np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0]])), 1)
    return seconds


def plate_records(path: Path, settings: Settings) -> list[Record]:
    case, scene = path.name, load(path)
    build = build_seconds(scene)
    cores = os.cpu_count() or 1
    default = PlateOptions().samples
    records, clipping = [], None
    for samples in dict.fromkeys((default, 1)):
        options = PlateOptions(settings.width, settings.height, samples=samples)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # an empty view is a record, not a warning
            plate, seconds = timed(lambda: render(scene, options=options), 1)
        if not records:
            clipping = metaball_iterations.measure(scene, *pixel_centre_rays(plate.camera))
        kind = "adaptive" if samples > 1 and options.adaptive else "per pixel"
        note = f"{settings.width}x{settings.height}, ground, shadows"
        if clipping is not None:
            note += (f"; iterations over {clipping.hits} metaball hits"
                     f" ({clipping.recast_differs} left out of hit_section)")
        records.append(plate_record(
            case, f"ours {samples} spp {kind} ({cores} threads)", plate, seconds,
            clipping.per_hit if clipping else None, build_s=build,
            hit_section=clipping.in_hit_section if clipping else None, note=note))
    return records


def _comparison_options(scene: Scene, settings: Settings) -> PlateOptions:
    """Our plate of the comparison, its lights spelt out for POV-Ray's scene too."""
    plain = (COMPARE_BACKGROUND, COMPARE_BACKGROUND)
    options = PlateOptions(settings.width, settings.height, samples=1, ground=False,
                           background=plain)
    lights = scene.stage.lights if scene.stage is not None else None
    if lights is None:
        camera = make_camera(scene, None, None, options, model_box(scene))
        lights = default_lights(camera.view.direction, camera.view.right, options.world_up)
    return replace(options, lights=tuple(lights))


def _look(scene: Scene, options: PlateOptions) -> pov.Look:
    box = model_box(scene)  # the plate's: a point light's intensity is as stated at its centre
    return pov.Look(surfaces(scene, None), options.lights, options.ambient, options.shadows,
                    to_linear(COMPARE_BACKGROUND), 0.5 * (box[0] + box[1]))


def _povray_shapes(scene: Scene) -> list[tuple[pov.BallShape, str]]:
    """(how metaballs are written, the record's name) of each POV-Ray render of the scene."""
    if scene.metaballs is not None and len(scene.metaballs.radii) > 0:
        return [(shape, shape.value) for shape in pov.BallShape]
    return [(pov.BallShape.BLOB, "bicubic_patch")]  # no balls: the shape is not used


def povray_record(case: str, name: str, run: povray.Render, ours: float | None,
                  apart: ImageDifference, pixels: int, note: str) -> Record:
    """A POV-Ray render next to our plate of the same (`ours` seconds on as many threads)."""
    plural = "s" * (run.threads > 1)
    return Record(SUITE, case, f"povray {name} ({run.threads} thread{plural})", pixels,
                  run.wall_seconds / pixels * 1e6, None, None,
                  extra={"seconds": run.wall_seconds, "trace_s": run.trace_seconds,
                         "rays": run.rays + run.shadow_rays,
                         "ratio": ours / run.wall_seconds if ours else None,
                         "ratio_trace": ours / run.trace_seconds if ours and run.trace_seconds else None,
                         "mask_diff": apart.mask_diff, "mask_px": apart.mask_pixels,
                         "mad": [round(x, 2) for x in apart.mad], "note": note})


def compare_records(path: Path, settings: Settings, out: Path | None = None) -> list[Record]:
    """Our comparison plate on all cores and one, then POV-Ray's renders of the same."""
    case, scene = path.name, load(path)
    build_seconds(scene)
    options = _comparison_options(scene, settings)
    cores = os.cpu_count() or 1
    plate, seconds = timed(lambda: render(scene, options=options), 1)
    note = f"{settings.width}x{settings.height}, 1 spp, no ground, shadows"
    records = [plate_record(case, f"ours 1 spp no ground ({cores} threads)", plate, seconds, None,
                            note=note)]
    ours = {cores: seconds}  # our seconds by the threads POV-Ray is given
    with one_core() as pinned:
        if pinned:
            pinned_plate, ours[1] = timed(lambda: render(scene, options=options), 1)
            records.append(plate_record(case, "ours 1 spp no ground (1 core)", pinned_plate,
                                        ours[1], None, note=note))
    if out is not None:
        plate.save(out / f"{path.stem}-ours.png")
    shapes = _povray_shapes(scene)
    why = povray.missing_povray()
    if why:
        return records + [missing_record(case, f"povray {name}", why) for _, name in shapes]
    mask = coverage(scene, plate.camera)
    look = _look(scene, options)
    pixels = settings.width * settings.height
    with tempfile.TemporaryDirectory() as work:
        folder = out or Path(work)
        for shape, name in shapes:
            try:
                source = pov.write_scene(folder / f"{path.stem}-{name}.pov", scene, plate.camera,
                                         look, shape)
            except pov.UnsupportedScene as refused:
                records.append(missing_record(case, f"povray {name}", str(refused)))
                continue
            image = folder / f"{path.stem}-{name}.png"
            for threads in settings.povray_threads:
                run = povray.render(source, settings.width, settings.height, threads, image,
                                    ("+UA", pov.FILE_GAMMA))
                apart = difference(plate.image, mask, read_rgba(image))
                records.append(povray_record(case, name, run, ours.get(threads), apart, pixels,
                                             f"{note}; patches as bicubic_patch"))
    return records


def default_files(names) -> list[Path]:
    found = [SAMPLES / name for name in names if (SAMPLES / name).is_file()]
    for name in names:
        if not (SAMPLES / name).is_file():
            warnings.warn(f"{SAMPLES / name} not found: not in the bench")
    return found


def run(settings: Settings, out: Path | None = None,
        progress: Callable[[str], None] | None = None) -> Iterator[Record]:
    """Records case by case as they are measured: our plates, then the comparisons."""
    busy = busy_machine()
    if busy:
        warnings.warn(busy)
    tell = progress or (lambda stage: None)
    for path in default_files(PLATE_CASES):
        tell(f"plate {path.name}")
        yield from plate_records(path, settings)
    for path in default_files(COMPARE_CASES):
        tell(f"povray {path.name}")
        yield from compare_records(path, settings, out)
