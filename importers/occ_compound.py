"""One OCC compound of many shapes: how the importers, the bench and the tests hand a
set of bodies or faces to OpenCASCADE as one shape."""

from __future__ import annotations

from collections.abc import Iterable

from OCP.BRep import BRep_Builder
from OCP.TopoDS import TopoDS_Compound, TopoDS_Shape


def compound(shapes: Iterable[TopoDS_Shape]) -> TopoDS_Compound:
    """A compound holding `shapes` (not copied: OCC shapes share their geometry)."""
    result = TopoDS_Compound()
    builder = BRep_Builder()
    builder.MakeCompound(result)
    for shape in shapes:
        builder.Add(result, shape)
    return result
