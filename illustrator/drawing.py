"""`illustrator.draw`: a hidden-line drawing of a scene or shape, ready to save."""

from __future__ import annotations

import warnings
from dataclasses import dataclass

from .hlr import DrawOptions, HiddenLines, hidden_lines
from .scene import Scene
from .view import View


@dataclass
class Drawing:
    lines: HiddenLines

    def save(self, path, scale: float = 1.0) -> None:
        """Write the drawing; the format comes from the suffix (.svg)."""
        from pathlib import Path

        from renderers.svg import SvgOptions, write_svg

        suffix = Path(path).suffix.lower()
        if suffix != ".svg":
            from .errors import InputFileError
            raise InputFileError(f"{path}: unknown drawing format '{suffix}' (known: .svg)")
        write_svg(self.lines, path, SvgOptions(scale=scale))

    def svg(self, scale: float = 1.0) -> str:
        from renderers.svg import SvgOptions, svg_document

        return svg_document(self.lines, SvgOptions(scale=scale))


def prepare(scene: Scene) -> Scene:
    """Build now what every drawing of the scene needs whatever the view: the ray
    scene (patches split, BVH, trim cells), the curved patches silhouettes are traced
    on, and the model's lines. They are kept on the scene, so that drawings of it in
    several views build them once; `draw` builds them on first use otherwise. Returns
    the scene."""
    from .lines import model_lines
    from .rays import ray_scene
    from .silhouettes import curved_patches

    if scene.patch_count or (scene.metaballs is not None and len(scene.metaballs.radii)):
        ray_scene(scene)
    curved_patches(scene)
    model_lines(scene)
    return scene


def draw(scene_or_shape, view: View | str = "iso", up=None, hidden: bool = False,
         smooth: bool = False, tolerance: float | None = None) -> Drawing:
    """Hidden-line drawing of a Scene, a model file path, or a CadQuery/build123d/OCP
    shape. `view` is a View or a name (front, back, top, bottom, left, right, iso, or
    'X,Y,Z' for the direction from the eye into the scene). A Scene passed in should be
    loaded with `intersections=True` if its bodies pass through each other."""
    if isinstance(scene_or_shape, Scene):
        scene = scene_or_shape
    else:
        import importers
        scene = importers.load(scene_or_shape, intersections=True)
    if isinstance(view, str):
        view = View.named(view, up=up)
    lo, hi = scene.bounding_box()
    view = view.with_origin(0.5 * (lo + hi))
    lines = hidden_lines(scene, view, DrawOptions(hidden=hidden, smooth=smooth, tolerance=tolerance))
    if scene.metaballs is not None and len(scene.metaballs.radii):
        # Their surfaces are in the ray queries, so they hide what lies behind them; their
        # outlines (the field's contour generator) are not traced yet.
        warnings.warn("metaballs are not drawn as lines: they hide the lines behind them, "
                      "but their own outlines are left out", stacklevel=2)
    if not lines.chains:
        warnings.warn("nothing to draw: the scene has no lines in this view", stacklevel=2)
    return Drawing(lines)
