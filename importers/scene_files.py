"""Scene files in TOML: model files, metaballs, colours and materials, lights, a ground
and a view, combined into one Scene (see samples/teapot_cup.toml)::

    [[body]]                       # a model file, relative to this file
    file = "teapot.bpt"            # .bpt / .txt, .step / .stp, .iges / .igs, .brep
    name = "teapot"                # optional: names the file's body (one body only)
    color = [0.72, 0.25, 0.18]     # optional, sRGB in [0, 1]
    material = "diffuse"           # diffuse (default), mirror or glass
    ior = 1.5                      # glass: index of refraction (default 1.5)
    specular = 0.3                 # optional highlight weight in [0, 1]
    shininess = 40.0               # optional Blinn exponent

    [metaballs]                    # optional: the scene's balls, one body
    threshold = 0.5                # as in a metaball file (importers/metaballs.py)
    name = "cup"                   # and the look keys of a body: color, material, ...
    [[metaballs.ball]]
    center = [0.0, 3.5, 0.7]
    radius = 2.4
    density = 0.6

    [[light]]                      # optional, any number (none: the default rig)
    kind = "directional"           # directional: `direction` the light travels
    direction = [-1.0, 1.0, -2.0]  # point: `position`
    intensity = 0.8                # optional, default 1
    shadows = true                 # optional, default true

    [ground]                       # optional: the plane under the model
    enabled = true
    color = [0.86, 0.84, 0.80]
    material = "diffuse"           # diffuse or mirror

    [view]                         # optional: the plate's view unless one is asked for
    view = "iso"                   # a name or "X,Y,Z"
    up = [0.0, 0.0, 1.0]
    fov = 35.0                     # perspective, degrees across (default: orthographic)
    eye = [8.0, -8.0, 6.0]         # with target: a perspective camera standing there
    target = [0.0, 1.0, 1.0]

A TOML file with a top-level `threshold` or `[[ball]]` is a plain metaball file and is
read by importers/metaballs.py. As there, every key must be one of those above: a
misspelt key is an error, not silently a default.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

if sys.version_info >= (3, 11):
    import tomllib
else:  # the same parser, published separately before 3.11
    import tomli as tomllib

from illustrator.errors import InputFileError
from illustrator.lights import Light, LightKind
from illustrator.materials import Finish, Material, finish_named
from illustrator.scene import Body, Metaballs, Scene
from illustrator.stage import Ground, Stage, ViewSetting

# The metaball format's own checks, so that balls read the same in both formats.
from .metaballs import ball_table, check_keys, real_number, read_metaballs
from .text_files import read_text

TOP_KEYS = ("body", "metaballs", "light", "ground", "view")
LOOK_KEYS = ("name", "color", "material", "ior", "specular", "shininess")
BODY_KEYS = ("file",) + LOOK_KEYS
METABALL_KEYS = ("threshold", "ball") + LOOK_KEYS
LIGHT_KEYS = ("kind", "direction", "position", "intensity", "shadows")
GROUND_KEYS = ("enabled", "color", "material", "specular", "shininess")
VIEW_KEYS = ("view", "up", "fov", "eye", "target")

# Model files a body may name: a scene file lists models, it does not nest scene files.
MODEL_SUFFIXES = (".bpt", ".txt", ".step", ".stp", ".iges", ".igs", ".brep", ".brp")


def is_metaball_file(doc: dict) -> bool:
    return "threshold" in doc or "ball" in doc


def read_toml(path, intersections: bool = False) -> Scene:
    """A scene file, or a plain metaball file (told apart by their keys)."""
    path = Path(path)
    doc = _parse(path)
    if is_metaball_file(doc):
        return read_metaballs(path)
    return read_scene_file(path, doc, intersections)


def _parse(path: Path) -> dict:
    try:
        return tomllib.loads(read_text(path))
    except tomllib.TOMLDecodeError as e:
        raise InputFileError(f"{path}: not valid TOML: {e}") from None


def _table(value, where: str) -> dict:
    if not isinstance(value, dict):
        raise InputFileError(f"{where} must be a table, found {value!r}")
    return value


def _tables(doc: dict, key: str, where: str) -> list[dict]:
    value = doc.get(key, [])
    if not isinstance(value, list):
        raise InputFileError(f"{where}: '{key}' must be a list of tables ([[{key}]])")
    return [_table(t, f"{where}: {key} {k}") for k, t in enumerate(value, 1)]


def _vector(value, where: str) -> tuple[float, float, float]:
    if not isinstance(value, list) or len(value) != 3:
        raise InputFileError(f"{where} must be a list of three numbers [x, y, z], found {value!r}")
    return tuple(real_number(c, f"{where} coordinate {k + 1}") for k, c in enumerate(value))


def _color(value, where: str) -> tuple[float, float, float]:
    c = _vector(value, where)
    if not all(0.0 <= x <= 1.0 for x in c):
        raise InputFileError(f"{where} must be three numbers in [0, 1] (sRGB), found {value!r}")
    return c


def _string(value, where: str) -> str:
    if not isinstance(value, str) or not value:
        raise InputFileError(f"{where} must be a non-empty string, found {value!r}")
    return value


def _bool(value, where: str) -> bool:
    if not isinstance(value, bool):
        raise InputFileError(f"{where} must be true or false, found {value!r}")
    return value


def _material(table: dict, where: str) -> Material | None:
    if not any(k in table for k in ("material", "ior", "specular", "shininess")):
        return None
    try:
        finish = finish_named(_string(table.get("material", "diffuse"), f"{where}: 'material'"))
    except InputFileError as e:
        raise InputFileError(f"{where}: {e}") from None
    if "ior" in table and finish is not Finish.GLASS:
        raise InputFileError(f"{where}: 'ior' is for glass only (material = \"glass\")")
    numbers = {k: real_number(table[k], f"{where}: '{k}'") for k in ("ior", "specular", "shininess")
               if k in table}
    try:
        return Material(finish, **numbers)
    except InputFileError as e:
        raise InputFileError(f"{where}: {e}") from None


def _look(table: dict, where: str) -> dict:
    return {"color": _color(table["color"], f"{where}: 'color'") if "color" in table else None,
            "material": _material(table, where)}


def _offset_scene(part: Scene, faces: int, bodies: int) -> None:
    """Renumber a part's faces and bodies to follow those already in the scene."""
    for face in part.faces:
        face.body += bodies
    for edge in part.edges + part.intersections:
        edge.faces = tuple(f + faces for f in edge.faces)
        edge.bodies = tuple(b + bodies for b in edge.bodies)


def _add_body_file(scene: Scene, table: dict, where: str, base: Path, intersections: bool) -> None:
    import importers

    check_keys(table, BODY_KEYS, ("file",), where)
    name = _string(table["file"], f"{where}: 'file'")
    path = base / name
    if path.suffix.lower() not in MODEL_SUFFIXES:
        raise InputFileError(f"{where}: '{name}' is not a model file (known: "
                             f"{', '.join(MODEL_SUFFIXES)})")
    if not path.exists():
        raise InputFileError(f"{where}: the file '{name}' does not exist (looked for {path})")
    part = importers.load(path, intersections=intersections)
    look = _look(table, where)
    bodies = part.bodies or [Body()]
    if "name" in table:
        if len(bodies) != 1:
            raise InputFileError(f"{where}: 'name' names one body, but '{name}' holds "
                                 f"{len(bodies)}")
        bodies[0].name = _string(table["name"], f"{where}: 'name'")
    for body in bodies:
        body.color = look["color"] or body.color
        body.material = look["material"] or body.material
    _offset_scene(part, len(scene.faces), len(scene.bodies))
    scene.faces += part.faces
    scene.edges += part.edges
    scene.intersections += part.intersections
    scene.bodies += bodies


def _metaballs(table: dict, where: str, body: int) -> tuple[Metaballs, Body]:
    check_keys(table, METABALL_KEYS, ("threshold", "ball"), where)
    threshold = real_number(table["threshold"], f"{where}: 'threshold'")
    if threshold <= 0:
        raise InputFileError(f"{where}: 'threshold' must be > 0 (the field is 0 far from "
                             f"every ball), found {threshold!r}")
    tables = table["ball"]
    if not isinstance(tables, list) or not tables:
        raise InputFileError(f"{where}: no balls: [metaballs] needs at least one "
                             "[[metaballs.ball]] table")
    balls = [ball_table(t, f"{where}: ball {k}") for k, t in enumerate(tables, 1)]
    look = _look(table, where)
    name = _string(table["name"], f"{where}: 'name'") if "name" in table else "metaballs"
    balls_body = Body(name, look["color"], look["material"])
    return Metaballs(centers=np.array([b[0] for b in balls]), radii=np.array([b[1] for b in balls]),
                     densities=np.array([b[2] for b in balls]), threshold=threshold,
                     body=body), balls_body


def _light(table: dict, where: str) -> Light:
    kinds = ", ".join(k.value for k in LightKind)
    if "kind" not in table:
        raise InputFileError(f"{where}: the key 'kind' is missing ({kinds})")
    kind_name = _string(table["kind"], f"{where}: 'kind'")
    try:
        kind = LightKind(kind_name.lower())
    except ValueError:
        raise InputFileError(f"{where}: unknown light kind '{kind_name}' (known: {kinds})") from None
    vector_key = "direction" if kind is LightKind.DIRECTIONAL else "position"
    allowed = tuple(k for k in LIGHT_KEYS if k not in ("direction", "position")) + (vector_key,)
    check_keys(table, allowed, ("kind", vector_key), where)
    try:
        return Light(kind, _vector(table[vector_key], f"{where}: '{vector_key}'"),
                     real_number(table.get("intensity", 1.0), f"{where}: 'intensity'"),
                     _bool(table.get("shadows", True), f"{where}: 'shadows'"))
    except InputFileError as e:
        raise InputFileError(f"{where}: {e}") from None


def _ground(table: dict, where: str) -> Ground:
    check_keys(table, GROUND_KEYS, (), where)
    material = _material(table, where) or Material()
    try:
        return Ground(color=_color(table["color"], f"{where}: 'color'") if "color" in table
                      else Ground().color, material=material,
                      enabled=_bool(table.get("enabled", True), f"{where}: 'enabled'"))
    except InputFileError as e:
        raise InputFileError(f"{where}: {e}") from None


def _view(table: dict, where: str) -> ViewSetting:
    check_keys(table, VIEW_KEYS, (), where)
    get = lambda key, read: read(table[key], f"{where}: '{key}'") if key in table else None  # noqa: E731
    view = get("view", _string)
    try:
        if view is not None:
            from illustrator.view import View
            View.named(view)  # an unknown view fails here, with its name
        return ViewSetting(view=view or "iso", up=get("up", _vector), fov=get("fov", real_number),
                           eye=get("eye", _vector), target=get("target", _vector))
    except InputFileError as e:
        raise InputFileError(f"{where}: {e}") from None


def read_scene_file(path, doc: dict | None = None, intersections: bool = False) -> Scene:
    """The Scene a scene file describes."""
    path = Path(path)
    doc = _parse(path) if doc is None else doc
    where = str(path)
    check_keys(doc, TOP_KEYS, (), where)
    scene = Scene(source=str(path))
    bodies = _tables(doc, "body", where)
    for k, table in enumerate(bodies, 1):
        _add_body_file(scene, table, f"{where}: body {k}", path.parent, intersections)
    if "metaballs" in doc:
        scene.metaballs, balls_body = _metaballs(_table(doc["metaballs"], f"{where}: metaballs"),
                                                 f"{where}: metaballs", len(scene.bodies))
        scene.bodies.append(balls_body)
    if not scene.faces and scene.metaballs is None:
        raise InputFileError(f"{where}: no geometry: a scene file needs a [[body]] or "
                             "[metaballs]")
    lights = _tables(doc, "light", where)
    scene.stage = Stage(
        lights=tuple(_light(t, f"{where}: light {k}") for k, t in enumerate(lights, 1)) or None,
        ground=_ground(_table(doc["ground"], f"{where}: ground"), f"{where}: ground")
        if "ground" in doc else None,
        view=_view(_table(doc["view"], f"{where}: view"), f"{where}: view") if "view" in doc else None)
    return scene
