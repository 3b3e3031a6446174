"""PNG files of plates, written by Pillow: to a temporary file beside the target,
renamed into place, so that no half-written image is ever left (DESIGN.md, "Output
conventions"). A text chunk records the camera as JSON, as the SVG metadata does."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
from PIL import Image, PngImagePlugin

from .atomic_file import write_atomically


def check_writable(path) -> Path:
    """The target's folder must exist and take files: say so before any work is done."""
    target = Path(path)
    folder = target.parent
    if not folder.is_dir():
        raise FileNotFoundError(2, "the directory does not exist", str(folder))
    if not os.access(folder, os.W_OK | os.X_OK):
        raise PermissionError(13, "the directory is not writable", str(folder))
    if target.is_dir():
        raise IsADirectoryError(21, "is a directory", str(target))
    return target


def write_png(image: np.ndarray, path, metadata: dict | None = None) -> None:
    target = check_writable(path)
    info = PngImagePlugin.PngInfo()
    info.add_text("Software", "illustrator")
    if metadata:
        info.add_text("illustrator", json.dumps(metadata))
    write_atomically(target, lambda out: Image.fromarray(np.ascontiguousarray(image), "RGB")
                     .save(out, "PNG", pnginfo=info))
