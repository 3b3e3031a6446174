"""`illustrate bench import`: per input, time per face of reading and of converting to
patches, next to the conversion's deviation from OpenCASCADE's own geometry
(importers.occ_check)."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from illustrator.bench.inputs import SAMPLES, SHARED_DATA
from illustrator.bench.records import Record
MODEL_SUFFIXES = {".step", ".stp", ".iges", ".igs"}

# Quick mode: a few small files.
QUICK_FILES = ("red_cube_blue_cylinder.step", "screw.step", "bracket.step")

# Deviation samples per face (the tests use 100; the bench the same).
SAMPLES_PER_FACE = 100


def model_files(quick: bool) -> list[Path]:
    files = []
    for folder in (SHARED_DATA / "step", SHARED_DATA / "iges", SAMPLES):
        if folder.is_dir():
            files += sorted(p for p in folder.iterdir() if p.suffix.lower() in MODEL_SUFFIXES)
    if quick:
        files = [p for p in files if p.name in QUICK_FILES]
    return files


def import_suite(quick: bool, files: list[Path] | None = None) -> list[Record]:
    from importers.occ_check import measure_scene, parts_of
    from importers.occ_shapes import scene_from_parts

    records = []
    for path in files or model_files(quick):
        start = time.perf_counter()
        parts = parts_of(path)
        read = time.perf_counter() - start
        start = time.perf_counter()
        scene = scene_from_parts(parts, source=str(path))
        convert = time.perf_counter() - start
        report = measure_scene(parts, scene, SAMPLES_PER_FACE, np.random.default_rng(0)).summary()
        faces = max(len(scene.faces), 1)
        worst_3d = max(report["face_deviation"], report["edge_deviation"])
        records.append(Record("import", path.name, "read (OCC)", len(scene.faces),
                              1e6 * read / faces, None, None))
        records.append(Record("import", path.name, "convert to patches", len(scene.faces),
                              1e6 * convert / faces, worst_3d, None, extra={
                                  "trim_error": report["trim_deviation"],
                                  "recorded_error": max((f.conversion_error for f in scene.faces),
                                                        default=0.0) / report["diagonal"],
                                  "patches": scene.patch_count, "edges": len(scene.edges)}))
    return records
