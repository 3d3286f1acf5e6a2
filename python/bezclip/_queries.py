"""Queries, documents, models (batch calls) and clearance reports."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from typing import Any, Dict, List, NamedTuple, Optional, Sequence, Tuple, Union

import numpy as np

from . import _bezclip
from ._shapes import BezierCurve, BezierSurface, NurbsCurve, NurbsSurface, Shape, shape_from_dict

__all__ = [
    "Place",
    "Stats",
    "DistanceResult",
    "IntersectResult",
    "IntersectionCurve",
    "SurfaceIntersectResult",
    "ExtremaResult",
    "TouchesResult",
    "Document",
    "distance",
    "intersect",
    "extrema",
    "touches",
    "run",
    "load",
    "Model",
    "ClosestPoints",
    "SphereGaps",
    "ClearanceReport",
    "check",
]


# ---------------------------------------------------------------- results


@dataclass(frozen=True)
class Place:
    """A FORMAT.md PLACE: ``param`` ([t] or [u, v]; empty for points),
    ``point``, and where they apply ``tangent``, ``kind``, ``param_b``,
    ``param_interval``."""

    point: Tuple[float, ...]
    param: Tuple[float, ...] = ()
    tangent: Optional[bool] = None
    kind: Optional[str] = None
    param_b: Optional[Tuple[float, ...]] = None
    param_interval: Optional[Tuple[float, float]] = None

    @staticmethod
    def from_dict(d: Dict[str, Any]) -> "Place":
        opt = lambda k: tuple(d[k]) if d.get(k) is not None else None  # noqa: E731
        return Place(
            point=tuple(d["point"]),
            param=tuple(d.get("param", ())),
            tangent=d.get("tangent"),
            kind=d.get("kind"),
            param_b=opt("param_b"),
            param_interval=opt("param_interval"),  # type: ignore[arg-type]
        )


@dataclass(frozen=True)
class Stats:
    """Work counters of one query (FORMAT.md ``stats``)."""

    subdivisions: int = 0
    clips: int = 0
    newton_steps: int = 0
    micros: float = 0.0


@dataclass(frozen=True)
class DistanceResult:
    """``distance``: the minimum distance, solids as solids."""

    distance: float
    intersects: bool
    closest: Optional[Tuple[Place, Place]] = None
    signed_distance: Optional[float] = None
    stats: Stats = field(default_factory=Stats)


@dataclass(frozen=True)
class IntersectResult:
    """``intersect`` with a curve ``a``: points sorted by parameter and the
    parameter intervals inside a solid ``b``."""

    intersects: bool
    points: List[Place]
    inside: List[Tuple[float, float]]
    stats: Stats = field(default_factory=Stats)


@dataclass(frozen=True)
class IntersectionCurve:
    """One intersection curve on a surface: vertices in (u, v) and in space."""

    uv: np.ndarray
    xyz: np.ndarray
    closed: bool


@dataclass(frozen=True)
class SurfaceIntersectResult:
    """``intersect`` with a surface ``a``: curves and isolated touchings."""

    intersects: bool
    curves: List[IntersectionCurve]
    points: List[Place]
    stats: Stats = field(default_factory=Stats)


@dataclass(frozen=True)
class ExtremaResult:
    """``extrema``: every stationary point of the distance, and the global
    ``min`` and ``max``."""

    extrema: List[Place]
    min: Place
    max: Place
    stats: Stats = field(default_factory=Stats)


@dataclass(frozen=True)
class TouchesResult:
    """``touches``: ``maybe`` False proves there is no contact."""

    maybe: bool
    stats: Stats = field(default_factory=Stats)


Result = Union[DistanceResult, IntersectResult, SurfaceIntersectResult, ExtremaResult, TouchesResult]


def result_from_dict(r: Dict[str, Any]) -> Result:
    """The typed result of one FORMAT.md result object; RuntimeError for a
    result holding ``error``."""
    if "error" in r:
        raise RuntimeError(f"query {r.get('id')!r} ({r.get('op')}): {r['error']}")
    st = r.get("stats", {})
    stats = Stats(st.get("subdivisions", 0), st.get("clips", 0), st.get("newton_steps", 0), st.get("micros", 0.0))
    op = r["op"]
    if op == "distance":
        c = r.get("closest")
        closest = (Place.from_dict(c["a"]), Place.from_dict(c["b"])) if c else None
        return DistanceResult(r["distance"], r["intersects"], closest, r.get("signed_distance"), stats)
    if op == "intersect":
        points = [Place.from_dict(p) for p in r.get("points", [])]
        if "curves" in r:
            curves = [IntersectionCurve(np.asarray(c["uv"], dtype=float), np.asarray(c["xyz"], dtype=float), c["closed"]) for c in r["curves"]]
            return SurfaceIntersectResult(r["intersects"], curves, points, stats)
        return IntersectResult(r["intersects"], points, [tuple(i) for i in r.get("inside", [])], stats)  # type: ignore[misc]
    if op == "extrema":
        return ExtremaResult([Place.from_dict(p) for p in r["extrema"]], Place.from_dict(r["min"]), Place.from_dict(r["max"]), stats)
    if op == "touches":
        return TouchesResult(r["maybe"], stats)
    raise RuntimeError(f"unknown result op {op!r}")


# ---------------------------------------------------------------- documents


def _text(document: Any) -> str:
    if isinstance(document, Document):
        return json.dumps(document.to_dict())
    if isinstance(document, dict):
        try:
            return json.dumps(document, allow_nan=False)
        except ValueError:
            raise ValueError("document: holds a non-finite number (FORMAT.md numbers are finite)") from None
    if isinstance(document, (str, bytes)):
        return document.decode("utf-8") if isinstance(document, bytes) else document
    raise ValueError(f"document: must be a dict, JSON text or bezclip.Document (got {type(document).__name__})")


def run(document: Any, repeat: int = 1) -> Dict[str, Any]:
    """Runs a FORMAT.md document (dict, JSON text or :class:`Document`) and
    returns FORMAT.md's output ``{"version": 1, "results": [...]}``, as
    ``bezclip query`` prints it. ValueError (one line per problem, each
    naming its place) for a bad document."""
    return json.loads(_bezclip.run_document(_text(document), repeat))


class Document:
    """A checked FORMAT.md document: ``shapes`` (name -> :class:`Shape`),
    ``queries`` (list of dicts), ``tolerance`` (None: FORMAT.md's default)."""

    def __init__(self, shapes: Dict[str, Shape], queries: Sequence[Dict[str, Any]] = (), tolerance: Optional[float] = None, extra: Optional[Dict[str, Any]] = None):
        self.shapes = dict(shapes)
        self.queries = [dict(q) for q in queries]
        self.tolerance = tolerance
        self.extra = dict(extra or {})
        _bezclip.check_document(json.dumps(self.to_dict()))

    @staticmethod
    def from_dict(d: Dict[str, Any]) -> "Document":
        _bezclip.check_document(_text(d))
        extra = {k: v for k, v in d.items() if k not in ("version", "shapes", "queries", "tolerance")}
        shapes = {n: shape_from_dict(s) for n, s in d["shapes"].items()}
        return Document(shapes, d.get("queries", []), d.get("tolerance"), extra)

    def to_dict(self) -> Dict[str, Any]:
        d: Dict[str, Any] = {"version": 1}
        if self.tolerance is not None:
            d["tolerance"] = self.tolerance
        d["shapes"] = {n: s.to_dict() for n, s in self.shapes.items()}
        d["queries"] = self.queries
        d.update(self.extra)
        return d

    def run(self) -> Dict[str, Any]:
        """FORMAT.md's output of this document."""
        return run(self)

    def results(self) -> List[Result]:
        """The typed results, in query order."""
        return [result_from_dict(r) for r in self.run()["results"]]

    def surfaces(self) -> List[Shape]:
        """The surfaces, in name order (for :class:`Model`)."""
        return [self.shapes[n] for n in sorted(self.shapes) if isinstance(self.shapes[n], (BezierSurface, NurbsSurface))]

    def check(self, clearance: Optional[float] = None) -> "ClearanceReport":
        """The clearance report of every pair of shapes (see :func:`check`)."""
        return check(self, clearance)


def load(path: Union[str, "os.PathLike[str]"]) -> Document:
    """Reads and checks a FORMAT.md file; ``.run()`` answers its queries as
    ``bezclip query PATH`` does."""
    with open(path, "rb") as f:
        text = f.read().decode("utf-8-sig")
    try:
        d = json.loads(text)
    except json.JSONDecodeError:
        _bezclip.check_document(text)  # raises the core's syntax line
        raise
    return Document.from_dict(d)


# ---------------------------------------------------------------- one query


def _query(op: str, a: Shape, b: Shape, tolerance: Optional[float]) -> Result:
    for name, s in (("a", a), ("b", b)):
        if not isinstance(s, Shape):
            raise ValueError(f"{name}: must be a bezclip shape (got {type(s).__name__})")
    doc: Dict[str, Any] = {"version": 1, "shapes": {"a": a.to_dict(), "b": b.to_dict()}, "queries": [{"id": op, "op": op, "a": "a", "b": "b"}]}
    if tolerance is not None:
        doc["tolerance"] = tolerance
    try:
        out = _bezclip.run_document(json.dumps(doc, allow_nan=False), 1)
    except ValueError as e:
        raise ValueError("\n".join(line.replace("queries[0].", "") for line in str(e).splitlines())) from None
    return result_from_dict(json.loads(out)["results"][0])


def distance(a: Shape, b: Shape, tolerance: Optional[float] = None) -> DistanceResult:
    """Minimum distance between ``a`` (curve or surface) and ``b``; ``tolerance``
    None is FORMAT.md's default (1e-9 times the control boxes' diagonal)."""
    return _query("distance", a, b, tolerance)  # type: ignore[return-value]


def intersect(a: Shape, b: Shape, tolerance: Optional[float] = None) -> Union[IntersectResult, SurfaceIntersectResult]:
    """Where the curve or surface ``a`` meets ``b``."""
    return _query("intersect", a, b, tolerance)  # type: ignore[return-value]


def extrema(a: Shape, b: Shape, tolerance: Optional[float] = None) -> ExtremaResult:
    """Every stationary point of the distance from ``a`` to ``b`` (point, line, plane)."""
    return _query("extrema", a, b, tolerance)  # type: ignore[return-value]


def touches(a: Shape, b: Shape, tolerance: Optional[float] = None) -> TouchesResult:
    """The quick test: False proves ``a`` and ``b`` do not meet."""
    return _query("touches", a, b, tolerance)  # type: ignore[return-value]


# ---------------------------------------------------------------- models


class ClosestPoints(NamedTuple):
    """Closest points of N points to a model."""

    distance: np.ndarray  #: (N,) float64
    face: np.ndarray  #: (N,) int64, index of the face
    param: np.ndarray  #: (N, 2) float64: (u, v) on a surface, (t, 0) on a curve
    point: np.ndarray  #: (N, dim) float64, the closest points


class SphereGaps(NamedTuple):
    """Gaps between a model and N solid balls."""

    distance: np.ndarray  #: (N,) max(0, signed), 0 within the tolerance
    signed_distance: np.ndarray  #: (N,) negative: depth of penetration
    face: np.ndarray  #: (N,) int64
    point: np.ndarray  #: (N, dim) closest points on the model


def _array(x: Any, name: str, ndim: int, width: Optional[int]) -> np.ndarray:
    """A float64 C-contiguous array of ``ndim`` dimensions (lists are
    converted; numpy arrays must already be float64 and C-contiguous: no
    silent copies), with ValueErrors naming the argument."""
    if not isinstance(x, np.ndarray):
        try:
            x = np.asarray(x, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(f"{name}: must be an array of numbers") from None
    if x.dtype != np.float64:
        raise ValueError(f"{name}: dtype {x.dtype}, expected float64 (use {name}.astype(numpy.float64))")
    if x.ndim != ndim:
        want = f"(N, {width})" if ndim == 2 else "(N,)"
        raise ValueError(f"{name}: expected shape {want}, got {x.shape}")
    if ndim == 2 and width is not None and x.shape[1] != width:
        raise ValueError(f"{name}: expected shape (N, {width}), got {x.shape}")
    if x.shape[0] == 0:
        raise ValueError(f"{name}: empty array (N = 0)")
    if not x.flags.c_contiguous:
        raise ValueError(f"{name}: array is not C-contiguous (use numpy.ascontiguousarray({name}))")
    return x


class Model:
    """Surfaces (or curves of one dimension) asked about as one shape, with
    batch calls on numpy arrays that use every core with the GIL released.

    ``faces``: a list of :class:`BezierSurface` / :class:`NurbsSurface` (or
    curves), or a :class:`Document` (its surfaces, in name order). Face
    ``k`` of an answer is ``faces[k]``. ``tolerance`` None: FORMAT.md's
    default over all the faces' control points.
    """

    def __init__(self, faces: Union[Sequence[Shape], Document], tolerance: Optional[float] = None):
        if isinstance(faces, Document):
            faces = faces.surfaces()
        faces = list(faces)
        for i, f in enumerate(faces):
            if not isinstance(f, (BezierSurface, NurbsSurface, BezierCurve, NurbsCurve)):
                raise ValueError(f"faces[{i}]: must be a surface or curve (got {type(f).__name__})")
        self.faces: List[Shape] = faces
        self._core = _bezclip.Model([json.dumps(f.to_dict()) for f in faces], tolerance)
        self._tolerance_arg = tolerance

    def __reduce__(self):
        return (Model, (self.faces, self._tolerance_arg))

    @property
    def tolerance(self) -> float:
        """The absolute tolerance of every answer."""
        return self._core.tolerance

    @property
    def dim(self) -> int:
        return self._core.dim

    def __len__(self) -> int:
        return self._core.face_count

    def closest_points(self, points: Any, threads: int = 0) -> ClosestPoints:
        """Closest points of the (N, dim) float64 ``points``; ``threads`` 0
        uses every core. Item i equals ``distance(faces[face[i]], Point(points[i]))``
        over the nearest face."""
        p = _array(points, "points", 2, self.dim)
        return ClosestPoints(*self._core.closest_points(p, threads))

    def closest_point(self, point: Any) -> ClosestPoints:
        """One point: arrays of length 1."""
        return self.closest_points(np.asarray(point, dtype=np.float64).reshape(1, -1), 1)

    def sphere_touches(self, centers: Any, radii: Any, threads: int = 0) -> np.ndarray:
        """Contact tests of N solid balls (False proves no contact)."""
        c = _array(centers, "centers", 2, self.dim)
        r = _radii(radii, c.shape[0])
        return self._core.sphere_touches(c, r, threads)

    def sphere_gaps(self, centers: Any, radii: Any, threads: int = 0) -> SphereGaps:
        """Gaps (and signed distances) between the model and N solid balls."""
        c = _array(centers, "centers", 2, self.dim)
        r = _radii(radii, c.shape[0])
        return SphereGaps(*self._core.sphere_gaps(c, r, threads))


def _radii(radii: Any, n: int) -> np.ndarray:
    if np.isscalar(radii):
        return np.full(n, float(radii))  # type: ignore[arg-type]
    return _array(radii, "radii", 1, None)


# ---------------------------------------------------------------- clearance


@dataclass(frozen=True)
class ClearanceReport:
    """The clearance report of a scene: ``data`` is the JSON report
    (``pairs``, ``counts``, ``pass``), ``table`` the text for people."""

    data: Dict[str, Any]
    table: str

    @property
    def passed(self) -> bool:
        return bool(self.data["pass"])

    @property
    def pairs(self) -> List[Dict[str, Any]]:
        return self.data["pairs"]


def check(scene: Any, clearance: Optional[float] = None) -> ClearanceReport:
    """Minimum distance of every pair of shapes of a scene (a FORMAT.md
    document, ``queries`` optional, with an optional ``"clearance"`` field),
    pass/fail against ``clearance`` (overrides the field); as ``bezclip check``."""
    if isinstance(scene, (str, os.PathLike)) and not str(scene).lstrip().startswith("{"):
        with open(scene, "rb") as f:
            scene = f.read().decode("utf-8-sig")
    text = _text(scene)
    out, table = _bezclip.clearance_report(text, clearance)
    return ClearanceReport(json.loads(out), table)
