"""Shape classes: one per FORMAT.md shape type.

Each class keeps its FORMAT.md object (``to_dict()``) and is checked on
construction by the core's document reader (the same checks as
``bezclip query``), so a bad field raises ``ValueError`` naming it, e.g.
``BezierCurve.weights[1]: weight must be finite and > 0 (got -1.0)``.
"""

from __future__ import annotations

import json
from typing import Any, Dict, List, Optional, Sequence

import numpy as np

from . import _bezclip

__all__ = [
    "Shape",
    "Point",
    "Line",
    "Segment",
    "Ray",
    "Plane",
    "BezierCurve",
    "BezierSurface",
    "NurbsCurve",
    "NurbsSurface",
    "Sphere",
    "Ellipsoid",
    "Ball",
    "Metaballs",
    "TriangleMesh",
    "SweptSphere",
    "shape_from_dict",
]


def _numbers(value: Any, cls: str, field: str) -> Any:
    """``value`` (array-like of numbers) as nested lists of Python floats,
    with a ValueError naming the field when it is not numbers or not
    finite (JSON cannot carry NaN, so this check comes before the core's)."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{cls}.{field}: must be numbers (got {value!r:.60})") from None
    bad = np.argwhere(~np.isfinite(arr))
    if bad.size:
        idx = "".join(f"[{i}]" for i in bad[0])
        raise ValueError(f"{cls}.{field}{idx}: not a finite number (got {arr[tuple(bad[0])]})")
    return arr.tolist()


def _integers(value: Any, cls: str, field: str) -> Any:
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):
        raise ValueError(f"{cls}.{field}: must be integers (got {value!r:.60})") from None
    if arr.size and not np.issubdtype(arr.dtype, np.integer):
        raise ValueError(f"{cls}.{field}: must be integers (got dtype {arr.dtype})")
    return arr.astype(np.int64).tolist()


def _object(
    cls: str,
    kind: str,
    integers: Optional[Dict[str, Any]] = None,
    numbers: Optional[Dict[str, Any]] = None,
    optional: Optional[Dict[str, Any]] = None,
) -> Dict[str, Any]:
    """The FORMAT.md object ``{"type": kind, ...}``: the ``integers`` fields
    checked by ``_integers``, then the ``numbers`` fields and the
    ``optional`` ones that are not None by ``_numbers`` (in that order, so
    the first bad field is the one named)."""
    d: Dict[str, Any] = {"type": kind}
    d.update((k, _integers(v, cls, k)) for k, v in (integers or {}).items())
    d.update((k, _numbers(v, cls, k)) for k, v in (numbers or {}).items())
    d.update((k, _numbers(v, cls, k)) for k, v in (optional or {}).items() if v is not None)
    return d


def _check(cls: str, d: Dict[str, Any]) -> None:
    """Runs the core's checks on one shape; rewrites the places
    ``shapes.shape.X`` to ``Cls.X``."""
    doc = {"version": 1, "shapes": {"shape": d}, "queries": []}
    try:
        text = json.dumps(doc, allow_nan=False)
    except ValueError:
        raise ValueError(f"{cls}: holds a non-finite number") from None
    try:
        _bezclip.check_document(text)
    except ValueError as e:
        lines = [_rename(line, cls) for line in str(e).splitlines()]
        raise ValueError("\n".join(lines)) from None


def _rename(line: str, cls: str) -> str:
    if line.startswith("shapes.shape."):
        return cls + "." + line[len("shapes.shape.") :]
    if line.startswith("shapes.shape:"):
        return cls + ":" + line[len("shapes.shape:") :]
    return line


class Shape:
    """A FORMAT.md shape. ``to_dict()`` gives its FORMAT.md object."""

    type: str = ""
    _fields: Sequence[str] = ()

    def __init__(self, d: Dict[str, Any]):
        self._d = d
        _check(type(self).__name__, d)

    def to_dict(self) -> Dict[str, Any]:
        """The FORMAT.md object (a fresh copy)."""
        return json.loads(json.dumps(self._d))

    @property
    def dim(self) -> int:
        """2 (the plane) or 3 (space), from the coordinates."""
        return _dim_of(self._d)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({json.dumps(self._d)[:120]})"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Shape) and self._d == other._d

    def __reduce__(self):
        return (shape_from_dict, (self._d,))

    # Queries as methods (see bezclip._queries).
    def distance(self, other: "Shape", tolerance: Optional[float] = None):
        """Minimum distance to ``other`` (FORMAT.md ``distance``)."""
        from ._queries import distance

        return distance(self, other, tolerance)

    def intersect(self, other: "Shape", tolerance: Optional[float] = None):
        """Where this curve or surface meets ``other`` (FORMAT.md ``intersect``)."""
        from ._queries import intersect

        return intersect(self, other, tolerance)

    def extrema(self, other: "Shape", tolerance: Optional[float] = None):
        """Stationary points of the distance to ``other`` (FORMAT.md ``extrema``)."""
        from ._queries import extrema

        return extrema(self, other, tolerance)

    def touches(self, other: "Shape", tolerance: Optional[float] = None):
        """The quick contact test (FORMAT.md ``touches``)."""
        from ._queries import touches

        return touches(self, other, tolerance)


def _dim_of(d: Dict[str, Any]) -> int:
    for key in ("at", "origin", "from", "center", "points", "vertices"):
        if key in d:
            arr = np.asarray(d[key], dtype=np.float64)
            return int(arr.shape[-1])
    if d.get("type") == "metaballs" and d.get("balls"):
        return len(d["balls"][0]["center"])
    if d.get("type") == "swept_sphere":
        return _dim_of(d["path"])
    return 3


class Point(Shape):
    """``point``: ``at``."""

    type = "point"

    def __init__(self, at: Any):
        super().__init__(_object("Point", "point", numbers={"at": at}))


class Line(Shape):
    """``line``: infinite, through ``origin`` along ``direction``."""

    type = "line"

    def __init__(self, origin: Any, direction: Any):
        super().__init__(_object("Line", "line", numbers={"origin": origin, "direction": direction}))


class Segment(Shape):
    """``segment``: from ``start`` (FORMAT.md ``from``) to ``end`` (``to``)."""

    type = "segment"

    def __init__(self, start: Any, end: Any):
        super().__init__(_object("Segment", "segment", numbers={"from": start, "to": end}))


class Ray(Shape):
    """``ray``: the half line from ``origin`` along ``direction``."""

    type = "ray"

    def __init__(self, origin: Any, direction: Any):
        super().__init__(_object("Ray", "ray", numbers={"origin": origin, "direction": direction}))


class Plane(Shape):
    """``plane`` (3D): through ``origin``, signed side that of ``normal``."""

    type = "plane"

    def __init__(self, origin: Any, normal: Any):
        super().__init__(_object("Plane", "plane", numbers={"origin": origin, "normal": normal}))


class BezierCurve(Shape):
    """``bezier_curve``: control ``points`` (n+1, d), optional ``weights`` (n+1)."""

    type = "bezier_curve"

    def __init__(self, points: Any, weights: Any = None):
        super().__init__(_object("BezierCurve", "bezier_curve", numbers={"points": points}, optional={"weights": weights}))

    @property
    def points(self) -> np.ndarray:
        return np.asarray(self._d["points"], dtype=np.float64)

    @property
    def weights(self) -> np.ndarray:
        return np.asarray(self._d.get("weights", [1.0] * len(self._d["points"])), dtype=np.float64)


class BezierSurface(Shape):
    """``bezier_surface``: control ``points`` (m+1, n+1, 3), optional ``weights``;
    index i runs with u, j with v."""

    type = "bezier_surface"

    def __init__(self, points: Any, weights: Any = None):
        super().__init__(_object("BezierSurface", "bezier_surface", numbers={"points": points}, optional={"weights": weights}))

    @property
    def points(self) -> np.ndarray:
        return np.asarray(self._d["points"], dtype=np.float64)

    @property
    def weights(self) -> np.ndarray:
        p = self.points
        return np.asarray(self._d.get("weights", np.ones(p.shape[:2]).tolist()), dtype=np.float64)


class NurbsCurve(Shape):
    """``nurbs_curve``: ``degree``, ``knots``, ``points``, optional ``weights``."""

    type = "nurbs_curve"

    def __init__(self, degree: int, knots: Any, points: Any, weights: Any = None):
        super().__init__(
            _object("NurbsCurve", "nurbs_curve", integers={"degree": degree}, numbers={"knots": knots, "points": points}, optional={"weights": weights})
        )


class NurbsSurface(Shape):
    """``nurbs_surface``: ``degree_u``, ``degree_v``, ``knots_u``, ``knots_v``,
    ``points`` (nu, nv, 3), optional ``weights``."""

    type = "nurbs_surface"

    def __init__(self, degree_u: int, degree_v: int, knots_u: Any, knots_v: Any, points: Any, weights: Any = None):
        super().__init__(
            _object(
                "NurbsSurface",
                "nurbs_surface",
                integers={"degree_u": degree_u, "degree_v": degree_v},
                numbers={"knots_u": knots_u, "knots_v": knots_v, "points": points},
                optional={"weights": weights},
            )
        )


class Sphere(Shape):
    """``sphere``: a solid ball (a disk in 2D)."""

    type = "sphere"

    def __init__(self, center: Any, radius: float):
        super().__init__(_object("Sphere", "sphere", numbers={"center": center, "radius": radius}))


class Ellipsoid(Shape):
    """``ellipsoid``: solid; ``axes`` orthonormal rows (default the coordinate axes)."""

    type = "ellipsoid"

    def __init__(self, center: Any, radii: Any, axes: Any = None):
        super().__init__(_object("Ellipsoid", "ellipsoid", numbers={"center": center, "radii": radii}, optional={"axes": axes}))


class Ball:
    """One ball of a :class:`Metaballs` shape."""

    def __init__(self, center: Any, radius: float, strength: float = 1.0):
        self.center = center
        self.radius = radius
        self.strength = strength


class Metaballs(Shape):
    """``metaballs``: the solid {x : F(x) >= threshold} (FORMAT.md's field)."""

    type = "metaballs"

    def __init__(self, balls: Sequence[Any], threshold: float = 0.5):
        n = "Metaballs"
        out: List[Dict[str, Any]] = []
        for i, b in enumerate(balls):
            if isinstance(b, Ball):
                c, r, s = b.center, b.radius, b.strength
            elif isinstance(b, dict):
                c, r, s = b.get("center"), b.get("radius"), b.get("strength", 1.0)
            else:
                c, r, s = (tuple(b) + (1.0,))[:3]
            f = f"balls[{i}]"
            out.append({"center": _numbers(c, n, f + ".center"), "radius": _numbers(r, n, f + ".radius"), "strength": _numbers(s, n, f + ".strength")})
        super().__init__({"type": "metaballs", "balls": out, "threshold": _numbers(threshold, n, "threshold")})


class TriangleMesh(Shape):
    """``triangle_mesh``: ``vertices`` (k, 3), ``triangles`` (f, 3) vertex indices."""

    type = "triangle_mesh"

    def __init__(self, vertices: Any, triangles: Any):
        n = "TriangleMesh"
        super().__init__(
            {"type": "triangle_mesh", "vertices": _numbers(vertices, n, "vertices"), "triangles": _integers(triangles, n, "triangles")}
        )

    @property
    def vertices(self) -> np.ndarray:
        return np.asarray(self._d["vertices"], dtype=np.float64)

    @property
    def triangles(self) -> np.ndarray:
        return np.asarray(self._d["triangles"], dtype=np.int64)


class SweptSphere(Shape):
    """``swept_sphere``: a ball of ``radius`` whose center moves along ``path``
    (a :class:`BezierCurve` or :class:`NurbsCurve`)."""

    type = "swept_sphere"

    def __init__(self, radius: float, path: Shape):
        n = "SweptSphere"
        if not isinstance(path, (BezierCurve, NurbsCurve)):
            raise ValueError(f"{n}.path: must be a BezierCurve or NurbsCurve (got {type(path).__name__})")
        super().__init__({"type": "swept_sphere", "radius": _numbers(radius, n, "radius"), "path": path.to_dict()})


_BY_TYPE = {
    c.type: c
    for c in (Point, Line, Segment, Ray, Plane, BezierCurve, BezierSurface, NurbsCurve, NurbsSurface, Sphere, Ellipsoid, Metaballs, TriangleMesh, SweptSphere)
}


def shape_from_dict(d: Dict[str, Any]) -> Shape:
    """The shape class instance of a FORMAT.md shape object (checked)."""
    if not isinstance(d, dict):
        raise ValueError(f"shape: must be a FORMAT.md shape object (got {type(d).__name__})")
    cls = _BY_TYPE.get(d.get("type"))  # type: ignore[arg-type]
    if cls is None:
        known = ", ".join(sorted(_BY_TYPE))
        raise ValueError(f"shape.type: unknown shape type {d.get('type')!r} (expected one of {known})")
    obj = cls.__new__(cls)
    Shape.__init__(obj, json.loads(json.dumps(d)))
    return obj
