"""`illustrator.plate`: a shaded figure plate of a scene, shape or model file."""

from __future__ import annotations

from collections.abc import Callable

from renderers.plate import Plate, PlateOptions, render

from .scene import Scene
from .view import View


def plate(scene_or_path, view: View | str | None = None, up=None,
          options: PlateOptions = PlateOptions(),
          progress: Callable[[float, str], None] | None = None) -> Plate:
    """Ray-traced plate of a Scene, a model file path (STEP, IGES, BREP, .bpt, metaball
    or scene-file .toml) or a CadQuery/build123d/OCP shape. `view` is a View or a name
    (front, back, top, bottom, left, right, iso, or 'X,Y,Z'); None takes the scene
    file's view, else iso. `plate(...).image` is the (height, width, 3) uint8 image,
    `.save("x.png")` writes it, `.stats` holds rays and seconds per stage."""
    if isinstance(view, str):
        view = View.named(view, up=up)  # a bad view fails before the model is loaded
    if isinstance(scene_or_path, Scene):
        scene = scene_or_path
    else:
        import importers
        # The overlay's drawing needs the curves where bodies pass through each other.
        scene = importers.load(scene_or_path, intersections=options.overlay)
    return render(scene, view, up, options, progress)
