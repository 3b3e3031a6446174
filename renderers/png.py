"""PNG files of plates, written by Pillow: to a temporary file beside the target,
renamed into place, so that no half-written image is ever left (DESIGN.md, "Output
conventions"). A text chunk records the camera as JSON, as the SVG metadata does."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import numpy as np
from PIL import Image, PngImagePlugin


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
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".partial", dir=target.parent)
    except OSError as e:  # name the file the user asked for, not our temporary one
        raise OSError(e.errno, e.strerror, str(target)) from None
    try:
        with os.fdopen(fd, "wb") as out:
            Image.fromarray(np.ascontiguousarray(image), "RGB").save(out, "PNG", pnginfo=info)
        # mkstemp makes the file private (0600); the image gets the usual permissions.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, target)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
