"""illustrator: exact hidden-line drawings and shaded plates of CAD models.

Everything rests on Bezier clipping (Nishita, Sederberg & Kakimoto 1990). Entry points:

- ``draw(scene_or_path_or_shape, view, hidden, smooth, tolerance) -> Drawing``: an exact
  hidden-line drawing (``drawing.save("x.svg")``); scenes come from ``importers.load``;
  ``prepare(scene)`` builds the view-independent structures drawings share;
- ``plate(scene_or_path_or_shape, view, up, options=PlateOptions(...)) -> Plate``: a
  ray-traced shaded plate of patches and metaballs (``plate.save("x.png")``);
- ``Scene.intersect(origins, directions, ...)``: rays against the trimmed patches and
  the metaballs;
- ``roots(coeffs, lo, hi, tol, smallest)``: real roots of a Bernstein polynomial;
- ``intersect_curves(P, Q, tol)``: intersections of two planar (rational) Bezier curves.
"""

from importlib.metadata import PackageNotFoundError, version as _version

from . import bernstein
from ._kernel import MAX_DEGREE
from .curves import CurveIntersections, intersect_curves
from .drawing import Drawing, draw, prepare
from .plates import Plate, PlateOptions, plate
from .errors import DegreeTooHighError, InvalidInputError, IterationCapError, ZeroPolynomialError
from .roots import roots, roots_batch

try:
    __version__ = _version("illustrator")
except PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0.0.0+unknown"

__all__ = [
    "CurveIntersections",
    "Drawing",
    "draw",
    "prepare",
    "DegreeTooHighError",
    "InvalidInputError",
    "IterationCapError",
    "MAX_DEGREE",
    "Plate",
    "PlateOptions",
    "ZeroPolynomialError",
    "bernstein",
    "intersect_curves",
    "plate",
    "roots",
    "roots_batch",
]
