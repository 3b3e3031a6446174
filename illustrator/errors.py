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

__all__ = [
    "DegreeTooHighError",
    "InvalidInputError",
    "IterationCapError",
    "ZeroPolynomialError",
]
