"""NURBS curves and surfaces in and out of Rhino .3dm files through
rhino3dm (``pip install rhino3dm``).

Rhino stores n + degree - 1 knots (no end knot repeated past the degree) and
homogeneous control points (x·w, y·w, z·w, w); FORMAT.md has n + degree + 1
knots and Euclidean points with separate weights. This module converts both
ways. What it reads: curve objects (as ``nurbs_curve``) and surface objects
(as ``nurbs_surface``); Brep objects are skipped and named in
``skipped``, since their faces may be trimmed and bezclip's surfaces are
untrimmed.
"""

from __future__ import annotations

from typing import Dict, List, Tuple

import numpy as np

from ._shapes import BezierCurve, BezierSurface, NurbsCurve, NurbsSurface, Shape

__all__ = ["read_3dm", "write_3dm", "curve_from_rhino", "surface_from_rhino", "curve_to_rhino", "surface_to_rhino"]


def _knots(rk) -> List[float]:
    k = [rk[i] for i in range(len(rk))]
    return [k[0]] + k + [k[-1]]


def curve_from_rhino(c) -> NurbsCurve:
    """A :class:`bezclip.NurbsCurve` of a rhino3dm curve (converted with ``ToNurbsCurve``)."""
    n = c.ToNurbsCurve() if not hasattr(c, "Knots") else c
    h = np.array([[n.Points[i].X, n.Points[i].Y, n.Points[i].Z, n.Points[i].W] for i in range(len(n.Points))])
    w = h[:, 3]
    pts = h[:, :3] / w[:, None]
    return NurbsCurve(n.Degree, _knots(n.Knots), pts, w if n.IsRational else None)


def surface_from_rhino(s) -> NurbsSurface:
    """A :class:`bezclip.NurbsSurface` of a rhino3dm surface."""
    n = s.ToNurbsSurface() if not hasattr(s, "KnotsU") else s
    cu, cv = n.Points.CountU, n.Points.CountV
    h = np.array([[[*(lambda p: (p.X, p.Y, p.Z, p.W))(n.Points.GetControlPoint(i, j))] for j in range(cv)] for i in range(cu)])
    w = h[..., 3]
    pts = h[..., :3] / w[..., None]
    return NurbsSurface(n.Degree(0), n.Degree(1), _knots(n.KnotsU), _knots(n.KnotsV), pts, w if n.IsRational else None)


def _nurbs_dict(shape: Shape) -> Dict:
    d = shape.to_dict()
    if d["type"] == "bezier_curve":
        n = len(d["points"]) - 1
        d = {"type": "nurbs_curve", "degree": n, "knots": [0.0] * (n + 1) + [1.0] * (n + 1), "points": d["points"], "weights": d.get("weights")}
    elif d["type"] == "bezier_surface":
        m, n = len(d["points"]) - 1, len(d["points"][0]) - 1
        d = {
            "type": "nurbs_surface",
            "degree_u": m,
            "degree_v": n,
            "knots_u": [0.0] * (m + 1) + [1.0] * (m + 1),
            "knots_v": [0.0] * (n + 1) + [1.0] * (n + 1),
            "points": d["points"],
            "weights": d.get("weights"),
        }
    return d


def curve_to_rhino(shape: Shape):
    """A ``rhino3dm.NurbsCurve`` of a 3D :class:`BezierCurve` or :class:`NurbsCurve`."""
    import rhino3dm as r

    d = _nurbs_dict(shape)
    if d["type"] != "nurbs_curve":
        raise ValueError(f"shape: expected a curve (got {d['type']})")
    pts = np.asarray(d["points"], dtype=float)
    if pts.shape[1] != 3:
        raise ValueError("shape: Rhino curves are 3D (got 2D points)")
    w = np.asarray(d["weights"] if d.get("weights") is not None else np.ones(len(pts)), dtype=float)
    rational = d.get("weights") is not None
    c = r.NurbsCurve(3, rational, d["degree"] + 1, len(pts))
    for i, (p, wi) in enumerate(zip(pts, w)):
        c.Points[i] = r.Point4d(*(p * wi), wi)
    for i, k in enumerate(d["knots"][1:-1]):
        c.Knots[i] = k
    return c


def surface_to_rhino(shape: Shape):
    """A ``rhino3dm.NurbsSurface`` of a :class:`BezierSurface` or :class:`NurbsSurface`."""
    import rhino3dm as r

    d = _nurbs_dict(shape)
    if d["type"] != "nurbs_surface":
        raise ValueError(f"shape: expected a surface (got {d['type']})")
    pts = np.asarray(d["points"], dtype=float)
    rational = d.get("weights") is not None
    w = np.asarray(d["weights"], dtype=float) if rational else np.ones(pts.shape[:2])
    s = r.NurbsSurface.Create(3, rational, d["degree_u"] + 1, d["degree_v"] + 1, pts.shape[0], pts.shape[1])
    for i in range(pts.shape[0]):
        for j in range(pts.shape[1]):
            s.Points[i, j] = r.Point4d(*(pts[i, j] * w[i, j]), w[i, j])
    for i, k in enumerate(d["knots_u"][1:-1]):
        s.KnotsU[i] = k
    for i, k in enumerate(d["knots_v"][1:-1]):
        s.KnotsV[i] = k
    return s


def write_3dm(shapes: Dict[str, Shape], path: str) -> None:
    """Writes curves and surfaces (each named) to a .3dm file."""
    import rhino3dm as r

    f = r.File3dm()
    for name, s in shapes.items():
        attr = r.ObjectAttributes()
        attr.Name = name
        if isinstance(s, (BezierCurve, NurbsCurve)):
            f.Objects.AddCurve(curve_to_rhino(s), attr)
        elif isinstance(s, (BezierSurface, NurbsSurface)):
            f.Objects.AddSurface(surface_to_rhino(s), attr)
        else:
            raise ValueError(f"shapes[{name!r}]: only curves and surfaces go to .3dm (got {type(s).__name__})")
    if not f.Write(str(path), 7):
        raise OSError(f"{path}: rhino3dm could not write the file")


def read_3dm(path: str) -> Tuple[Dict[str, Shape], List[str]]:
    """The curves and surfaces of a .3dm file, by object name (or
    ``object_<index>``), and the names of the objects skipped (Breps and
    other kinds)."""
    import rhino3dm as r

    f = r.File3dm.Read(str(path))
    if f is None:
        raise ValueError(f"{path}: not a .3dm file rhino3dm can read")
    shapes: Dict[str, Shape] = {}
    skipped: List[str] = []
    for i, obj in enumerate(f.Objects):
        name = obj.Attributes.Name or f"object_{i}"
        g = obj.Geometry
        if isinstance(g, r.Curve):
            shapes[name] = curve_from_rhino(g)
        elif isinstance(g, r.Surface):
            shapes[name] = surface_from_rhino(g)
        else:
            skipped.append(name)
    return shapes, skipped
