"""Metaball scenes in TOML: balls with Wyvill's field, optionally beside Bezier patches.

The format (scene files carry the same balls in a [metaballs] table, beside model files:
importers/scene_files.py)::

    name = "teapot and cup"     # optional: names the metaballs' body (default: file stem)
    threshold = 0.5             # T > 0: the surface is sum_i q_i C_i(r_i) = T
    patches = "teapot.bpt"      # optional: a .bpt (or Newell) patch file, relative to
                                # this file, whose faces join the scene as a body of
                                # their own (named by the file's stem)

    [[ball]]                    # one table per ball, at least one
    center = [0.0, 3.6, 0.5]    # three numbers
    radius = 1.0                # R > 0: the field of the ball is 0 beyond R
    density = 1.0               # q, nonzero; negative densities carve hollows

Every number must be finite, and every key one of those above: a misspelt key is an
error, not silently a default. Balls are numbered from 1 in file order in messages.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

if sys.version_info >= (3, 11):
    import tomllib
else:  # the same parser, published separately before 3.11
    import tomli as tomllib

from illustrator.errors import InputFileError
from illustrator.scene import Body, Metaballs, Scene

from .bpt import read_bpt
from .text_files import read_text

TOP_KEYS = ("name", "threshold", "patches", "ball")
BALL_KEYS = ("center", "radius", "density")


def real_number(value, where: str) -> float:
    # TOML booleans are Python ints; a boolean where a number belongs is a mistake.
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputFileError(f"{where} must be a number, found {value!r}")
    if not math.isfinite(value):
        raise InputFileError(f"{where} must be finite, found {value!r}")
    return float(value)


def check_keys(table: dict, allowed: tuple[str, ...], required: tuple[str, ...],
                where: str) -> None:
    for key in table:
        if key not in allowed:
            raise InputFileError(f"{where}: unknown key '{key}' (expected one of "
                                 f"{', '.join(allowed)})")
    for key in required:
        if key not in table:
            raise InputFileError(f"{where}: the key '{key}' is missing")


def ball_table(table, where: str) -> tuple[list[float], float, float]:
    if not isinstance(table, dict):
        raise InputFileError(f"{where} must be a table ([[ball]]), found {table!r}")
    check_keys(table, BALL_KEYS, BALL_KEYS, where)
    center = table["center"]
    if not isinstance(center, list) or len(center) != 3:
        raise InputFileError(f"{where}: 'center' must be a list of three numbers [x, y, z], "
                             f"found {center!r}")
    xyz = [real_number(c, f"{where}: 'center' coordinate {k + 1}") for k, c in enumerate(center)]
    radius = real_number(table["radius"], f"{where}: 'radius'")
    if radius <= 0:
        raise InputFileError(f"{where}: 'radius' must be > 0, found {radius!r}")
    density = real_number(table["density"], f"{where}: 'density'")
    if density == 0:
        raise InputFileError(f"{where}: 'density' must be nonzero (a ball of density 0 adds "
                             "nothing)")
    return xyz, radius, density


def read_metaballs(path) -> Scene:
    """The metaballs of a TOML scene file, with the faces of its `patches` file if any."""
    path = Path(path)
    text = read_text(path)
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise InputFileError(f"{path}: not valid TOML: {e}") from None
    check_keys(doc, TOP_KEYS, ("threshold",), str(path))
    threshold = real_number(doc["threshold"], f"{path}: 'threshold'")
    if threshold <= 0:
        raise InputFileError(f"{path}: 'threshold' must be > 0 (the field is 0 far from "
                             f"every ball), found {threshold!r}")
    name = doc.get("name", path.stem)
    if not isinstance(name, str) or not name:
        raise InputFileError(f"{path}: 'name' must be a non-empty string, found {name!r}")
    tables = doc.get("ball")
    if not isinstance(tables, list) or not tables:
        raise InputFileError(f"{path}: no balls: a metaball scene needs at least one [[ball]] "
                             "table")
    balls = [ball_table(t, f"{path}: ball {k}") for k, t in enumerate(tables, 1)]

    scene = Scene(source=str(path))
    if "patches" in doc:
        patches = doc["patches"]
        if not isinstance(patches, str) or not patches:
            raise InputFileError(f"{path}: 'patches' must be a file name, found {patches!r}")
        patch_path = path.parent / patches
        if not patch_path.exists():
            raise InputFileError(f"{path}: the patches file '{patches}' does not exist "
                                 f"(looked for {patch_path})")
        scene.faces = read_bpt(patch_path).faces  # all of body 0
        scene.bodies = [Body(patch_path.stem)]
    scene.bodies.append(Body(name))
    scene.metaballs = Metaballs(centers=np.array([b[0] for b in balls]),
                                radii=np.array([b[1] for b in balls]),
                                densities=np.array([b[2] for b in balls]), threshold=threshold,
                                body=len(scene.bodies) - 1)
    return scene
