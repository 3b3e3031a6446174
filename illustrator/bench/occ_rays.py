"""OpenCASCADE's side of the rays bench, on a model file read by OCC's own translators
(independent of our importer): the shape's first hits by `IntCurvesFace_ShapeIntersector`
(the depth and normal reference), and its `BRepMesh_IncrementalMesh` triangulations.

Faces are numbered by their index in the shape's `TopTools_IndexedMapOfShape` of faces;
the intersector's faces and the triangulation's faces use the same numbers.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from OCP.Bnd import Bnd_Box
from OCP.BRep import BRep_Tool
from OCP.BRepBndLib import BRepBndLib
from OCP.BRepGProp import BRepGProp_Face
from OCP.BRepLib import BRepLib_ToolTriangulatedShape
from OCP.BRepMesh import BRepMesh_IncrementalMesh
from OCP.BRepTools import BRepTools
from OCP.gp import gp_Dir, gp_Lin, gp_Pnt, gp_Vec
from OCP.IFSelect import IFSelect_RetDone
from OCP.IGESControl import IGESControl_Reader
from OCP.IntCurvesFace import IntCurvesFace_ShapeIntersector
from OCP.STEPControl import STEPControl_Reader
from OCP.TopAbs import TopAbs_FACE, TopAbs_REVERSED
from OCP.TopExp import TopExp
from OCP.TopLoc import TopLoc_Location
from OCP.TopoDS import TopoDS, TopoDS_Shape
from OCP.TopTools import TopTools_IndexedMapOfShape

from .ray_compare import Probe
from .triangle_mesh import TriangleMesh, mesh_of_pieces

# The intersector's tolerance for a hit to count as inside a face: OCC's own
# Precision::Confusion (in model units, mm).
OCC_TOLERANCE = 1e-7

# Angular deflection of every triangulation (radians, BRepMesh's default): the linear
# deflection is the one the bench varies.
ANGULAR_DEFLECTION = 0.5

READERS = {".step": STEPControl_Reader, ".stp": STEPControl_Reader,
           ".iges": IGESControl_Reader, ".igs": IGESControl_Reader}


@dataclass
class OccModel:
    shape: TopoDS_Shape
    faces: TopTools_IndexedMapOfShape

    @property
    def face_count(self) -> int:
        return self.faces.Extent()

    def face_number(self, face) -> int:
        return self.faces.FindIndex(face) - 1

    def box(self) -> np.ndarray:
        box = Bnd_Box()
        BRepBndLib.Add_s(self.shape, box)
        return np.array(box.Get()).reshape(2, 3)


def read_model(path: Path) -> OccModel:
    """The file's whole shape (all roots, placed) by OCC's plain STEP / IGES reader."""
    from importers.occ_files import quiet_occ

    reader = READERS[path.suffix.lower()]()
    with quiet_occ():
        if reader.ReadFile(str(path)) != IFSelect_RetDone:
            raise ValueError(f"{path}: OCC cannot read it")
        reader.TransferRoots()
        shape = reader.OneShape()
    faces = TopTools_IndexedMapOfShape()
    TopExp.MapShapes_s(shape, TopAbs_FACE, faces)
    return OccModel(shape, faces)


@dataclass(frozen=True)
class OccHits:
    probe: Probe
    seconds: float       # wall time of the intersector's queries, all rays, as timed
    call_seconds: float  # of that, the time of the same calls on an empty intersector

    @property
    def query_seconds(self) -> float:
        """The intersector's own time: `seconds` net of the calls' cost from Python.
        A PerformNearest on an empty intersector costs 0.5 to 1.6 us a ray in the bench
        runs here (the binding's argument conversion and the timer; OCC does nothing), a
        third of the time OCC takes on a ray of a sphere or more: a C++ caller would not
        pay it."""
        return max(self.seconds - self.call_seconds, 0.0)


def coincident_faces(model: OccModel, reference: Probe, ours: Probe, origins: np.ndarray,
                     directions: np.ndarray, same_t: float) -> Probe:
    """The reference with a tie resolved: where both hit at the same t (within `same_t`)
    but on different faces, and OCC's intersector also meets our face there, the two
    faces coincide at that point (a model with overlapping faces: either is the first
    hit) and the reference takes our face."""
    both = reference.hit & ours.hit
    with np.errstate(invalid="ignore"):  # inf - inf where both miss
        same = np.abs(reference.t - ours.t) <= same_t
    suspects = np.flatnonzero(both & (reference.face != ours.face) & same)
    if not suspects.size:
        return reference
    face = reference.face.copy()
    intersector = IntCurvesFace_ShapeIntersector()
    intersector.Load(model.shape, OCC_TOLERANCE)
    for k in suspects:
        intersector.Perform(gp_Lin(gp_Pnt(*origins[k]), gp_Dir(*directions[k])), 0.0, np.inf)
        if not intersector.IsDone():
            continue
        for i in range(1, intersector.NbPnt() + 1):
            if (abs(intersector.WParameter(i) - reference.t[k]) <= same_t
                    and model.face_number(intersector.Face(i)) == ours.face[k]):
                face[k] = ours.face[k]
                break
    return Probe(reference.t, face, reference.normal)


def occ_first_hits(model: OccModel, origins: np.ndarray, directions: np.ndarray) -> OccHits:
    """Nearest hits by IntCurvesFace_ShapeIntersector, one PerformNearest per ray; the
    normals (outward: BRepGProp_Face follows the face's orientation) afterwards. Each
    ray's call is timed next to the same call on an intersector with nothing loaded
    (`OccHits.call_seconds`), in turn, so that both see the machine in one state."""
    intersector = IntCurvesFace_ShapeIntersector()
    intersector.Load(model.shape, OCC_TOLERANCE)
    empty = IntCurvesFace_ShapeIntersector()
    n = len(origins)
    t = np.full(n, np.inf)
    face = np.full(n, -1, dtype=np.int64)
    normal = np.zeros((n, 3))
    found = []
    seconds = call_seconds = 0.0
    for k in range(n):
        line = gp_Lin(gp_Pnt(*origins[k]), gp_Dir(*directions[k]))
        start = time.perf_counter()
        empty.PerformNearest(line, 0.0, np.inf)
        call_seconds += time.perf_counter() - start
        start = time.perf_counter()
        intersector.PerformNearest(line, 0.0, np.inf)
        seconds += time.perf_counter() - start
        if intersector.IsDone() and intersector.NbPnt() > 0:
            found.append((k, intersector.WParameter(1), intersector.Face(1),
                          intersector.UParameter(1), intersector.VParameter(1)))
    for k, w, hit_face, u, v in found:
        t[k], face[k] = w, model.face_number(hit_face)
        vec = gp_Vec()
        BRepGProp_Face(hit_face).Normal(u, v, gp_Pnt(), vec)
        length = vec.Magnitude()
        if length > 0:
            normal[k] = (vec.X() / length, vec.Y() / length, vec.Z() / length)
    return OccHits(Probe(t, face, normal), seconds, call_seconds)


@dataclass(frozen=True)
class OccMesh:
    mesh: TriangleMesh
    seconds: float  # BRepMesh's time


def triangulate(model: OccModel, deflection: float) -> OccMesh:
    """BRepMesh_IncrementalMesh at this linear deflection (model units), every face's
    triangles placed by its location and wound outward; vertex normals are the
    surface's at the nodes (BRepLib_ToolTriangulatedShape), as OCC's viewers shade."""
    BRepTools.Clean_s(model.shape)
    start = time.perf_counter()
    BRepMesh_IncrementalMesh(model.shape, deflection, False, ANGULAR_DEFLECTION, True)
    seconds = time.perf_counter() - start
    pieces = []
    for index in range(1, model.face_count + 1):
        face = TopoDS.Face_s(model.faces.FindKey(index))
        location = TopLoc_Location()
        triangulation = BRep_Tool.Triangulation_s(face, location)
        if triangulation is None or triangulation.NbTriangles() == 0:
            continue
        transform = location.Transformation()
        nodes = (triangulation.Node(k).Transformed(transform)
                 for k in range(1, triangulation.NbNodes() + 1))
        vertices = np.array([(p.X(), p.Y(), p.Z()) for p in nodes])
        triangles = np.array([triangulation.Triangle(k).Get()
                              for k in range(1, triangulation.NbTriangles() + 1)]) - 1
        if face.Orientation() == TopAbs_REVERSED:
            triangles = triangles[:, ::-1]
        BRepLib_ToolTriangulatedShape.ComputeNormals_s(face, triangulation)
        normals = (triangulation.Normal(k).Transformed(transform)
                   for k in range(1, triangulation.NbNodes() + 1))
        normals = np.array([(d.X(), d.Y(), d.Z()) for d in normals])
        pieces.append((vertices, triangles, index - 1, normals))
    return OccMesh(mesh_of_pieces(pieces), seconds)
