"""The exceptions illustrator raises.

The kernel's status codes arrive as these classes (the binding raises them); the rest of
the package raises them too, so that callers catch one family per kind of failure.
"""

from ._kernel import (
    DegreeTooHighError,
    InvalidInputError,
    IterationCapError,
    ZeroPolynomialError,
)



class InputFileError(ValueError):
    """A model file (or object) that cannot be turned into a Scene: unreadable, empty,
    truncated, of an unknown format, or holding no geometry."""


__all__ = [
    "InputFileError",
    "DegreeTooHighError",
    "InvalidInputError",
    "IterationCapError",
    "ZeroPolynomialError",
]
