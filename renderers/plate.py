"""Shaded figure plates: a scene's patches and metaballs ray-traced into an image.

The image is rendered in chunks of rows (CHUNK_SAMPLES samples each, for memory and
progress); inside a chunk each generation of rays is one batch (tracing.py). The camera
is fitted to the model's bounding box (camera.py), the ground laid under it
(ground_plane.py); colours and materials come from the scene's bodies (surfaces.py),
lights from the options, else the scene file, else the default rig (illustrator.lights).
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from illustrator.errors import InputFileError
from illustrator.lights import Light, default_lights
from illustrator.scene import Scene
from illustrator.stage import Ground, Stage, ViewSetting
from illustrator.view import View

from . import camera as cameras
from .color import BACKGROUND_BOTTOM, BACKGROUND_TOP, to_bytes, to_linear, to_srgb
from .extent import model_box
from .ground_plane import GroundPlane
from .refinement import refine
from .sampling import SEED, pixel_samples
from .stage_stats import StageStats, StageTime
from .surfaces import surfaces
from .tracing import Lighting, RayBatch, Tracer

# Samples per chunk: a few hundred thousand rays keep both cores of the kernel busy and
# the arrays of a chunk (about 1 kB a ray over all generations) well under a gigabyte.
CHUNK_SAMPLES = 1 << 18

# Mirror and glass bounces followed: a ray through a glass drop onto a mirror needs four.
MAX_DEPTH = 6

# Light everywhere, not from the lights: keeps shadows from going black.
AMBIENT = 0.12

# The field of view of --perspective without a value: a normal lens (degrees, across).
DEFAULT_FOV = 35.0

# The largest image side: beyond it the arrays of one row alone grow past a chunk.
MAX_SIDE = 16384


class PlateError(InputFileError):
    """Options a plate cannot be made with."""


@dataclass(frozen=True)
class PlateOptions:
    width: int = 800
    height: int = 600
    samples: int = 4  # per pixel, stratified (sampling.py); 1: the pixel's centre
    adaptive: bool = True  # the samples only where one per pixel shows an edge (refinement.py)
    perspective: float | None = None  # field of view in degrees across; None: orthographic
    lights: tuple[Light, ...] | None = None  # None: the scene file's, else the default rig
    ambient: float = AMBIENT
    shadows: bool = True
    ground: Ground | bool | None = None  # None: the scene file's, else a default ground
    overlay: bool = False  # lay the hidden-line drawing over the shading
    max_depth: int = MAX_DEPTH
    background: tuple[tuple[float, float, float], tuple[float, float, float]] = (
        BACKGROUND_TOP, BACKGROUND_BOTTOM)  # sRGB (top, bottom); equal: plain
    world_up: tuple[float, float, float] = (0.0, 0.0, 1.0)  # the ground lies across it
    seed: int = SEED

    def __post_init__(self) -> None:
        for name in ("width", "height", "samples"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise PlateError(f"{name} must be a whole number >= 1, got {value!r}")
        if max(self.width, self.height) > MAX_SIDE:
            raise PlateError(f"the image may be at most {MAX_SIDE} pixels a side, got "
                             f"{self.width}x{self.height}")
        if self.perspective is not None and not 0 < self.perspective < 180:
            raise PlateError(f"the field of view must be between 0 and 180 degrees, got "
                             f"{self.perspective!r}")
        if not (math.isfinite(self.ambient) and self.ambient >= 0):
            raise PlateError(f"ambient must be a number >= 0, got {self.ambient!r}")
        up = np.asarray(self.world_up, dtype=np.float64)
        if up.shape != (3,) or not np.all(np.isfinite(up)) or not np.any(up):
            raise PlateError(f"world_up must be three finite numbers, not all zero: {self.world_up!r}")
        if not isinstance(self.max_depth, int) or self.max_depth < 0:
            raise PlateError(f"max_depth must be a whole number >= 0, got {self.max_depth!r}")


@dataclass
class Plate:
    image: np.ndarray  # (height, width, 3) uint8, sRGB
    camera: cameras.Camera
    stats: StageStats = field(default_factory=StageStats)
    model_in_view: bool = True

    def save(self, path) -> None:
        """Write the plate as PNG (atomically: nothing half-written is left)."""
        from pathlib import Path

        from .png import write_png

        if Path(path).suffix.lower() != ".png":
            raise PlateError(f"{path}: a plate is written as .png")
        write_png(self.image, path, {"camera": camera_metadata(self.camera)})


def camera_metadata(camera: cameras.Camera) -> dict:
    meta = camera.view.as_metadata(1.0 / camera.pixel)
    meta.update(width=camera.width, height=camera.height, centre=list(camera.centre))
    if camera.perspective:
        meta["eye"] = camera.eye.tolist()
    return meta


def make_camera(scene: Scene, view: View | str | None, up, options: PlateOptions,
                box: np.ndarray) -> cameras.Camera:
    """The camera for the view asked for, else the scene file's, else iso."""
    setting = scene.stage.view if scene.stage is not None and scene.stage.view else ViewSetting()
    fov = options.perspective if options.perspective is not None else setting.fov
    size = (options.width, options.height)
    if view is None and setting.eye is not None:
        return cameras.looking(setting.eye, setting.target, up or setting.up, *size, fov)
    if view is None:
        view = View.named(setting.view, up=up or setting.up)
    elif isinstance(view, str):
        view = View.named(view, up=up)
    if fov is not None:
        return cameras.perspective(view, box, *size, fov)
    return cameras.orthographic(view, box, *size)


def _stage(scene: Scene) -> Stage:
    return scene.stage or Stage()


def _ground(scene: Scene, options: PlateOptions) -> Ground | None:
    choice = options.ground if options.ground is not None else _stage(scene).ground
    if choice is None or choice is True:
        choice = Ground()
    if choice is False or not choice.enabled:
        return None
    return choice


def render(scene: Scene, view: View | str | None = None, up=None,
           options: PlateOptions = PlateOptions(),
           progress: Callable[[float, str], None] | None = None) -> Plate:
    """The plate of the scene in the view (a View, a name or 'X,Y,Z'; None: the scene
    file's view, else iso)."""
    start = time.perf_counter()
    stats = StageStats()
    box = model_box(scene)
    camera = make_camera(scene, view, up, options, box)
    if options.overlay and camera.perspective:
        raise PlateError("the line overlay needs an orthographic view (drawings are orthographic)")
    world_up = np.asarray(options.world_up, dtype=np.float64)
    world_up = world_up / np.linalg.norm(world_up)
    ground = _ground(scene, options)
    lights = options.lights if options.lights is not None else _stage(scene).lights
    if lights is None:
        lights = tuple(default_lights(camera.view.direction, camera.view.right, world_up))
    lighting = Lighting(tuple(lights), options.ambient, options.shadows, 0.5 * (box[0] + box[1]),
                        world_up)
    top, bottom = (to_linear(c) for c in options.background)
    plane = GroundPlane.under(box, world_up) if ground is not None else None
    tracer = Tracer(scene, surfaces(scene, ground), lighting, plane, (top, bottom), stats)

    w, h, n = options.width, options.height, options.samples
    everything = np.arange(w * h)
    passes = _Passes(tracer, camera, options, progress)
    colour, surface, depth = passes.run(everything, 1, "tracing")
    if n > 1:
        if options.adaptive:
            what = np.where(surface >= 0, tracer.surfaces.body[np.maximum(surface, 0)], -2)
            again = refine(to_srgb(colour).reshape(h, w, 3), what.reshape(h, w),
                           depth.reshape(h, w), scene.diagonal())
        else:
            again = everything
        stats.refined_pixels = len(again)
        colour[again] = passes.run(again, n, f"anti-aliasing {len(again) / (w * h):.0%} of the pixels")[0]
    linear = colour.reshape(h, w, 3)
    with stats.timing("encode"):
        image = to_bytes(linear)
    in_view = tracer.model_hits > 0
    if not in_view:
        warnings.warn("nothing in view: the plate shows only the background", stacklevel=2)
    if options.overlay and in_view:
        image = _overlay(scene, camera, image, stats, progress)
    # What no stage above measured: ray set-up, shading arithmetic, compositing.
    stats.stages["shading"] = StageTime(0, time.perf_counter() - start - stats.seconds)
    return Plate(image, camera, stats, in_view)


class _Passes:
    """Colours of pixels, N samples each, traced in chunks of CHUNK_SAMPLES samples."""

    def __init__(self, tracer: Tracer, camera: cameras.Camera, options: PlateOptions, progress):
        self.tracer, self.camera, self.options, self.progress = tracer, camera, options, progress
        self.top, self.bottom = tracer.background

    def run(self, pixels: np.ndarray, samples: int, stage: str):
        """(colour (k, 3) linear, surface (k,), depth (k,)) of the k pixels; surface and
        depth of the primary rays when samples == 1."""
        colour = np.zeros((len(pixels), 3))
        surface = np.full(len(pixels), -1, dtype=np.int64)
        depth = np.full(len(pixels), np.inf)
        step = max(1, CHUNK_SAMPLES // samples)
        for first in range(0, len(pixels), step):
            chunk = pixels[first:first + step]
            px, py = pixel_samples(chunk, self.camera.width, samples, self.options.seed)
            origins, directions = self.camera.rays(px, py)
            height = (1.0 - py / self.camera.height)[:, None]
            count = len(px)
            batch = RayBatch(origins, directions, np.ones((count, 3)), np.arange(count),
                             self.bottom + height * (self.top - self.bottom))
            traced = self.tracer.trace(batch, count, self.options.max_depth)
            done = slice(first, first + len(chunk))
            colour[done] = traced.radiance.reshape(len(chunk), samples, 3).mean(axis=1)
            if samples == 1:
                surface[done], depth[done] = traced.surface, traced.depth
            if self.progress is not None:
                self.progress(min(1.0, (first + step) / len(pixels)), stage)
        return colour, surface, depth


def _overlay(scene, camera, image, stats, progress):
    from illustrator.hlr import DrawOptions, hidden_lines

    from .overlay import lay_over

    if progress is not None:
        progress(1.0, "drawing the lines")
    with stats.timing("overlay"):
        lines = hidden_lines(scene, camera.view, DrawOptions())
        return lay_over(image, lines, camera)
