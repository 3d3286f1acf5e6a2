"""B-spline faces from STEP files through OpenCASCADE (the cadquery-ocp
wheel, an optional extra: ``pip install bezclip[step]``), with their
trimming kept.

A STEP face is a surface cut down by trim loops. bezclip's surface kernels
answer on the whole untrimmed surface, so :class:`TrimmedFace` answers the
closest point on the face itself from two parts, both exact to the
tolerance:

- every stationary point of the distance on the untrimmed surface
  (``bezclip.extrema``, surface against point) that OpenCASCADE's face
  classifier (``BRepClass_FaceClassifier``) puts inside the trim loops (or on
  them), and
- the closest point on every edge of the face (its 3D curve, converted to a
  B-spline on the edge's range, ``bezclip.distance``, curve against point).

The minimum over a compact trimmed region is either an interior stationary
point or on the boundary, so the least of these is the face's closest
point; an answer outside the trim loops is never reported. Faces whose
surface is not a B-spline or Bézier surface (planes, cylinders, ...) are
skipped and listed. Locations (placements) are applied: a face placed by a
``TopLoc_Location`` (an assembly's placement, a moved copy) is read where it
sits in the part, its surface through ``BRepAdaptor_Surface`` (which moves
the B-spline by the face's transformation) and its edges through
``BRep_Tool.Curve`` (which does the same for the edge curves); the trim test
runs in the face's (u, v), which a placement leaves alone.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import List, Optional, Tuple

import numpy as np

from ._queries import distance, extrema
from ._shapes import NurbsCurve, NurbsSurface, Point

__all__ = ["TrimmedFace", "FaceClosest", "read_step", "faces_of_shape", "bspline_surface_to_shape", "bspline_curve_to_shape"]


def _expand(knots, mults) -> List[float]:
    out: List[float] = []
    for k, m in zip(knots, mults):
        out.extend([k] * m)
    return out


def bspline_surface_to_shape(bs) -> NurbsSurface:
    """A :class:`bezclip.NurbsSurface` of an OCP ``Geom_BSplineSurface`` (non-periodic)."""
    if bs.IsUPeriodic() or bs.IsVPeriodic():
        bs = bs.Copy()
        if bs.IsUPeriodic():
            bs.SetUNotPeriodic()
        if bs.IsVPeriodic():
            bs.SetVNotPeriodic()
    nu, nv = bs.NbUPoles(), bs.NbVPoles()
    pts = [[[bs.Pole(i, j).X(), bs.Pole(i, j).Y(), bs.Pole(i, j).Z()] for j in range(1, nv + 1)] for i in range(1, nu + 1)]
    ku = _expand([bs.UKnot(k) for k in range(1, bs.NbUKnots() + 1)], [bs.UMultiplicity(k) for k in range(1, bs.NbUKnots() + 1)])
    kv = _expand([bs.VKnot(k) for k in range(1, bs.NbVKnots() + 1)], [bs.VMultiplicity(k) for k in range(1, bs.NbVKnots() + 1)])
    w = None
    if bs.IsURational() or bs.IsVRational():
        w = [[bs.Weight(i, j) for j in range(1, nv + 1)] for i in range(1, nu + 1)]
    return NurbsSurface(bs.UDegree(), bs.VDegree(), ku, kv, pts, w)


def bspline_curve_to_shape(bc) -> NurbsCurve:
    """A :class:`bezclip.NurbsCurve` of an OCP ``Geom_BSplineCurve`` (non-periodic)."""
    if bc.IsPeriodic():
        bc = bc.Copy()
        bc.SetNotPeriodic()
    n = bc.NbPoles()
    pts = [[bc.Pole(i).X(), bc.Pole(i).Y(), bc.Pole(i).Z()] for i in range(1, n + 1)]
    k = _expand([bc.Knot(i) for i in range(1, bc.NbKnots() + 1)], [bc.Multiplicity(i) for i in range(1, bc.NbKnots() + 1)])
    w = [bc.Weight(i) for i in range(1, n + 1)] if bc.IsRational() else None
    return NurbsCurve(bc.Degree(), k, pts, w)


@dataclass(frozen=True)
class FaceClosest:
    """The closest point of a trimmed face: ``param`` (u, v) where it is
    inside the face, ``edge`` the index of the edge where it lies on the
    boundary."""

    distance: float
    point: Tuple[float, float, float]
    param: Optional[Tuple[float, float]]
    edge: Optional[int]


class TrimmedFace:
    """One B-spline face of a STEP file: its untrimmed ``surface``, its
    ``edges`` (3D curves on their ranges), and OpenCASCADE's face for the
    inside test."""

    def __init__(self, face, surface: NurbsSurface, edges: List[NurbsCurve]):
        self.face = face
        self.surface = surface
        self.edges = edges

    def contains(self, u: float, v: float, tol: float = 1e-9) -> bool:
        """True when (u, v) is inside the trim loops or on them."""
        from OCP.BRepClass import BRepClass_FaceClassifier
        from OCP.gp import gp_Pnt2d
        from OCP.TopAbs import TopAbs_State

        state = BRepClass_FaceClassifier(self.face, gp_Pnt2d(u, v), tol).State()
        return state in (TopAbs_State.TopAbs_IN, TopAbs_State.TopAbs_ON)

    def closest_point(self, q, tolerance: Optional[float] = None) -> FaceClosest:
        """The closest point of the trimmed face to ``q`` (see the module doc)."""
        p = Point(q)
        best: Optional[FaceClosest] = None
        ext = extrema(self.surface, p, tolerance)
        for e in list(ext.extrema) + [ext.min]:
            uv = e.param if e.param else None
            if uv is None or not self.contains(uv[0], uv[1]):
                continue
            d = float(np.linalg.norm(np.subtract(e.point, q)))
            if best is None or d < best.distance:
                best = FaceClosest(d, tuple(e.point), (uv[0], uv[1]), None)  # type: ignore[arg-type]
        for k, c in enumerate(self.edges):
            r = distance(c, p, tolerance)
            pt = r.closest[0].point if r.closest else tuple(q)
            d = float(np.linalg.norm(np.subtract(pt, q)))
            if best is None or d < best.distance:
                best = FaceClosest(d, tuple(pt), None, k)  # type: ignore[arg-type]
        assert best is not None, "a face has edges"
        return best


def read_step(path: str) -> Tuple[List[TrimmedFace], List[str]]:
    """The B-spline and Bézier faces of a STEP file, with their edges, and
    a note for each face skipped (another surface type), placements applied."""
    from OCP.IFSelect import IFSelect_ReturnStatus
    from OCP.STEPControl import STEPControl_Reader

    reader = STEPControl_Reader()
    if reader.ReadFile(str(path)) != IFSelect_ReturnStatus.IFSelect_RetDone:
        raise ValueError(f"{path}: OpenCASCADE could not read the STEP file")
    reader.TransferRoots()
    return faces_of_shape(reader.OneShape())


def faces_of_shape(shape) -> Tuple[List[TrimmedFace], List[str]]:
    """The B-spline and Bézier faces of an OpenCASCADE shape (a
    ``TopoDS_Shape``: a part, an assembly's compound, one face), where they
    sit (locations applied), and a note for each face skipped."""
    from OCP.BRep import BRep_Tool
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.GeomAbs import GeomAbs_SurfaceType
    from OCP.GeomConvert import GeomConvert
    from OCP.Geom import Geom_TrimmedCurve
    from OCP.TopAbs import TopAbs_EDGE, TopAbs_FACE
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS

    faces: List[TrimmedFace] = []
    skipped: List[str] = []
    ex = TopExp_Explorer(shape, TopAbs_FACE)
    index = 0
    while ex.More():
        face = TopoDS.Face(ex.Current())
        ad = BRepAdaptor_Surface(face)
        kind = ad.GetType()
        if kind == GeomAbs_SurfaceType.GeomAbs_BSplineSurface:
            surf = bspline_surface_to_shape(ad.BSpline())
        elif kind == GeomAbs_SurfaceType.GeomAbs_BezierSurface:
            surf = bspline_surface_to_shape(GeomConvert.SurfaceToBSplineSurface_s(ad.Bezier()))
        else:
            skipped.append(f"face {index}: {kind.name}")
            ex.Next()
            index += 1
            continue
        edges: List[NurbsCurve] = []
        ee = TopExp_Explorer(face, TopAbs_EDGE)
        while ee.More():
            edge = TopoDS.Edge(ee.Current())
            if not BRep_Tool.Degenerated_s(edge):
                curve = BRep_Tool.Curve_s(edge, 0.0, 0.0)
                a, b = BRep_Tool.Range_s(edge)
                bc = GeomConvert.CurveToBSplineCurve_s(Geom_TrimmedCurve(curve, a, b))
                edges.append(bspline_curve_to_shape(bc))
            ee.Next()
        faces.append(TrimmedFace(face, surf, edges))
        ex.Next()
        index += 1
    return faces, skipped
