"""3-vectors as tuples, for the few geometric tests the importers make per face pair
in Python (a numpy call costs more than the arithmetic on three numbers)."""

from __future__ import annotations

import math


def xyz(p) -> tuple[float, float, float]:
    """An OCC point or direction (gp_Pnt, gp_Dir, gp_Vec) as a tuple."""
    return (p.X(), p.Y(), p.Z())


def add(p, q):
    return (p[0] + q[0], p[1] + q[1], p[2] + q[2])


def sub(p, q):
    return (p[0] - q[0], p[1] - q[1], p[2] - q[2])


def scaled(p, s: float):
    return (p[0] * s, p[1] * s, p[2] * s)


def dot(p, q) -> float:
    return p[0] * q[0] + p[1] * q[1] + p[2] * q[2]


def cross(p, q):
    return (p[1] * q[2] - p[2] * q[1], p[2] * q[0] - p[0] * q[2], p[0] * q[1] - p[1] * q[0])


def norm(p) -> float:
    return math.sqrt(dot(p, p))


def unit(p):
    return scaled(p, 1.0 / norm(p))
