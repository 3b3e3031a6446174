"""Reading a small text input file, with the failures a user can act on named plainly."""

from __future__ import annotations

from pathlib import Path

from illustrator.errors import InputFileError


def read_text(path: Path) -> str:
    """The file's text (UTF-8). FileNotFoundError if it does not exist; InputFileError if
    it is a directory, empty (or blank), or not text."""
    if not path.exists():
        raise FileNotFoundError(f"{path}: no such file")
    if path.is_dir():
        raise InputFileError(f"{path}: is a directory, not a model file")
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as e:
        raise InputFileError(f"{path}: not a text file (byte {e.start} is not UTF-8)") from None
    if not text.strip():
        raise InputFileError(f"{path}: the file is empty")
    return text
