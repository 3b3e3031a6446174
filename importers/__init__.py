"""Importers: everything that turns an outside format into a Scene.

`load(source)` takes a path (STEP, IGES, BREP, Bezier patch text in .bpt or Newell's
indexed .txt form, metaball .toml) or an in-memory CadQuery / build123d / OCP shape.
"""

from __future__ import annotations

from pathlib import Path

from illustrator.errors import InputFileError
from illustrator.scene import Scene

SUFFIXES = {
    ".step": "step", ".stp": "step", ".iges": "iges", ".igs": "iges", ".brep": "brep",
    ".brp": "brep", ".bpt": "bpt", ".toml": "toml",
    # Newell's tea set circulates as .txt in his indexed format; read_bpt tells the two
    # patch formats apart by content and names the line where a text file stops fitting.
    ".txt": "bpt",
}


def load(source, intersections: bool = False) -> Scene:
    """The Scene of a model file or of an in-memory shape. With `intersections`, the
    curves where bodies pass through each other are computed as well (for drawings)."""
    if isinstance(source, (str, Path)):
        return load_file(Path(source), intersections)
    from .occ_files import shape_of
    from .occ_shapes import PartInput, scene_from_parts

    shape = shape_of(source)
    if shape is None:
        raise InputFileError(f"cannot import an object of type {type(source).__name__}: "
                             "expected a path, or a CadQuery, build123d or OCP shape")
    if shape.IsNull():
        raise InputFileError("the shape is empty")
    return scene_from_parts([PartInput(shape)], source=type(source).__name__,
                            intersections=intersections)


def load_file(path: Path, intersections: bool = False) -> Scene:
    if path.is_dir():
        raise InputFileError(f"{path}: is a directory, not a model file")
    kind = SUFFIXES.get(path.suffix.lower())
    if kind is None:
        known = ", ".join(sorted(SUFFIXES))
        raise InputFileError(f"{path}: unknown file type '{path.suffix}' (known: {known})")
    if kind == "bpt":
        from .bpt import read_bpt
        return read_bpt(path)
    if kind == "toml":
        from .scene_files import read_toml
        return read_toml(path, intersections)
    from . import occ_files
    from .occ_shapes import scene_from_parts

    reader = {"step": occ_files.read_step, "iges": occ_files.read_iges, "brep": occ_files.read_brep}[kind]
    return scene_from_parts(reader(path), source=str(path), intersections=intersections)
