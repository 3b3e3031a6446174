"""STEP, IGES and BREP files, and CadQuery / build123d shapes, as placed parts.

STEP and IGES go through OCC's XCAF document reader so that assembly placements, part
names and colours come along. Every failure becomes an `InputFileError` with a sentence
a user can act on.
"""

from __future__ import annotations

import contextlib
from pathlib import Path

from OCP.IFSelect import IFSelect_RetDone
from OCP.TopoDS import TopoDS_Shape

from illustrator.errors import InputFileError

from .occ_shapes import PartInput

# A STEP file is complete only if it ends with this keyword (ISO 10303-21); OCC's reader
# accepts a file cut in the middle and silently imports the part that survived.
STEP_END = b"END-ISO-10303-21;"
STEP_TAIL_BYTES = 4096


@contextlib.contextmanager
def quiet_occ():
    """Keep OCC's translators from printing to stdout ("Total number of loaded
    entities"): our stdout may be a JSON stream. The caller's printers come back after."""
    from OCP.Message import Message

    messenger = Message.DefaultMessenger_s()
    printers = messenger.Printers()
    saved = [printers.Value(i) for i in range(1, printers.Size() + 1)]
    for printer in saved:
        messenger.RemovePrinter(printer)
    try:
        yield
    finally:
        for printer in saved:
            messenger.AddPrinter(printer)


@contextlib.contextmanager
def quiet_stdout():
    """Keep C++ code that writes to std::cout itself (BRepTools::Read on a bad file:
    "File was not written with this version of the topology") off our stdout, which may
    be a JSON stream: file descriptor 1 points at /dev/null meanwhile."""
    import os
    import sys

    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "wb") as null:
            os.dup2(null.fileno(), 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


def _label_name(label) -> str | None:
    from OCP.TDataStd import TDataStd_Name

    # FindAttribute on a label without the attribute is undefined behaviour in OCP
    # (CadQuery/OCP#225: it segfaults, intermittently here, in the middle of a test
    # run): ask IsAttribute first.
    if not label.IsAttribute(TDataStd_Name.GetID_s()):
        return None
    attr = TDataStd_Name()
    if label.FindAttribute(TDataStd_Name.GetID_s(), attr):
        text = attr.Get().ToExtString()
        return text or None
    return None


def _label_color(label) -> tuple[float, float, float] | None:
    from OCP.Quantity import Quantity_Color, Quantity_TOC_sRGB
    from OCP.XCAFDoc import XCAFDoc_ColorGen, XCAFDoc_ColorSurf, XCAFDoc_ColorTool

    color = Quantity_Color()
    for kind in (XCAFDoc_ColorSurf, XCAFDoc_ColorGen):
        if XCAFDoc_ColorTool.GetColor_s(label, kind, color):
            r, g, b = color.Values(Quantity_TOC_sRGB)
            return (float(r), float(g), float(b))
    return None


def _subshape_color(label) -> tuple[float, float, float] | None:
    """Exporters often colour the solid or its faces instead of the part: take the first
    colour found among the part's sub-shape labels."""
    from OCP.TDF import TDF_LabelSequence
    from OCP.XCAFDoc import XCAFDoc_ShapeTool

    subs = TDF_LabelSequence()
    XCAFDoc_ShapeTool.GetSubShapes_s(label, subs)
    for i in range(1, subs.Length() + 1):
        color = _label_color(subs.Value(i))
        if color is not None:
            return color
    return None


def parts_from_document(doc) -> list[PartInput]:
    """Walk an XCAF document's assembly tree; each simple shape becomes a placed part,
    named and coloured by itself or, failing that, by the nearest instance above it."""
    from OCP.TDF import TDF_Label, TDF_LabelSequence
    from OCP.TopLoc import TopLoc_Location
    from OCP.XCAFDoc import XCAFDoc_DocumentTool, XCAFDoc_ShapeTool

    shapes = XCAFDoc_DocumentTool.ShapeTool_s(doc.Main())
    parts: list[PartInput] = []

    def walk(label, location, name, color):
        name = _label_name(label) or name
        color = _label_color(label) or color
        if XCAFDoc_ShapeTool.IsAssembly_s(label):
            components = TDF_LabelSequence()
            XCAFDoc_ShapeTool.GetComponents_s(label, components)
            for i in range(1, components.Length() + 1):
                component = components.Value(i)
                referred = TDF_Label()
                XCAFDoc_ShapeTool.GetReferredShape_s(component, referred)
                placed = location.Multiplied(XCAFDoc_ShapeTool.GetLocation_s(component))
                walk(referred, placed, _label_name(component) or name,
                     _label_color(component) or color)
        else:
            if color is None:
                color = _subshape_color(label)
            shape = XCAFDoc_ShapeTool.GetShape_s(label)
            if not shape.IsNull():
                parts.append(PartInput(shape.Moved(location), name, color))

    free = TDF_LabelSequence()
    shapes.GetFreeShapes(free)
    for i in range(1, free.Length() + 1):
        walk(free.Value(i), TopLoc_Location(), None, None)
    return parts


def _check_readable(path: Path) -> None:
    if not path.exists():
        raise FileNotFoundError(f"{path}: no such file")
    if path.is_dir():
        raise InputFileError(f"{path}: is a directory, not a model file")
    if path.stat().st_size == 0:
        raise InputFileError(f"{path}: the file is empty")


def read_step(path: Path) -> list[PartInput]:
    from OCP.STEPCAFControl import STEPCAFControl_Reader

    _check_readable(path)
    with open(path, "rb") as f:
        head = f.read(64)
        f.seek(max(0, path.stat().st_size - STEP_TAIL_BYTES))
        tail = f.read()
    if not head.lstrip().startswith(b"ISO-10303-21;"):
        raise InputFileError(f"{path}: not a STEP file (no ISO-10303-21 header)")
    if STEP_END not in tail:
        raise InputFileError(f"{path}: the STEP file is truncated (no END-ISO-10303-21)")
    reader = STEPCAFControl_Reader()
    reader.SetNameMode(True)
    reader.SetColorMode(True)
    return _transfer(reader, path, "STEP")


def read_iges(path: Path) -> list[PartInput]:
    from OCP.IGESCAFControl import IGESCAFControl_Reader

    _check_readable(path)
    reader = IGESCAFControl_Reader()
    reader.SetNameMode(True)
    reader.SetColorMode(True)
    return _transfer(reader, path, "IGES")


def _transfer(reader, path: Path, kind: str) -> list[PartInput]:
    from OCP.TCollection import TCollection_ExtendedString
    from OCP.TDocStd import TDocStd_Document

    with quiet_occ():
        if reader.ReadFile(str(path)) != IFSelect_RetDone:
            raise InputFileError(f"{path}: OpenCASCADE could not read this {kind} file")
        # A well-formed file with nothing to transfer (a STEP file holding only product
        # data) would otherwise fail below as "could not translate" (test_import_errors).
        base = reader.Reader() if hasattr(reader, "Reader") else reader
        if base.NbRootsForTransfer() == 0:
            raise InputFileError(f"{path}: the {kind} file holds no geometry")
        doc = TDocStd_Document(TCollection_ExtendedString("illustrator"))
        if not reader.Transfer(doc):
            raise InputFileError(f"{path}: OpenCASCADE could not translate this {kind} file")
    parts = parts_from_document(doc)
    if not parts:
        raise InputFileError(f"{path}: the {kind} file holds no geometry")
    return parts


def read_brep(path: Path) -> list[PartInput]:
    from OCP.BRep import BRep_Builder
    from OCP.BRepTools import BRepTools

    _check_readable(path)
    shape = TopoDS_Shape()
    with quiet_stdout():
        read = BRepTools.Read_s(shape, str(path), BRep_Builder())
    if not read or shape.IsNull():
        raise InputFileError(f"{path}: OpenCASCADE could not read this BREP file")
    return [PartInput(shape, path.stem)]


def shape_of(obj) -> TopoDS_Shape | None:
    """The TopoDS_Shape inside a CadQuery Workplane, Shape or Assembly (placements
    applied), a build123d shape, or an OCP shape itself; None if `obj` is none of these."""
    if isinstance(obj, TopoDS_Shape):
        return obj
    if hasattr(obj, "toCompound") and callable(obj.toCompound):  # cadquery.Assembly
        obj = obj.toCompound()
    elif hasattr(obj, "vals") and callable(obj.vals):  # cadquery.Workplane
        # CadQuery 2.8's Workplane has no toCompound (tests/test_import_inmemory.py
        # found it refused): take the shapes on its stack, several in one compound.
        shapes = [v.wrapped for v in obj.vals() if isinstance(getattr(v, "wrapped", None), TopoDS_Shape)]
        if len(shapes) == 1:
            return shapes[0]
        if not shapes:
            return TopoDS_Shape()  # an empty Workplane: "the shape is empty"
        from .occ_compound import compound

        return compound(shapes)
    wrapped = getattr(obj, "wrapped", None)
    if isinstance(wrapped, TopoDS_Shape):  # cadquery.Shape, build123d.Shape
        return wrapped
    return None
