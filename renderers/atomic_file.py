"""Output files written whole or not at all: into a temporary file beside the target,
renamed into place only once complete (a reader never sees half a drawing or plate)."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import BinaryIO, Callable


def write_atomically(target: Path, write: Callable[[BinaryIO], None]) -> None:
    """Call `write` on a binary file that becomes `target` when it returns; on any error
    the temporary file is removed and `target` is left as it was."""
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".partial",
                                   dir=target.parent or ".")
    except OSError as e:  # name the file the user asked for, not our temporary one
        raise OSError(e.errno, e.strerror, str(target)) from None
    try:
        with os.fdopen(fd, "wb") as out:
            write(out)
        # mkstemp makes the file private (0600); the output gets the usual permissions.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, target)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
