"""Queries, documents, models (batch calls) and clearance reports."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from typing import Any, Dict, List, NamedTuple, Optional, Sequence, Tuple, Union

import numpy as np

from . import _bezclip
from ._shapes import (
    BezierCurve,
    BezierSurface,
    Metaballs,
    NurbsCurve,
    NurbsSurface,
    Ray,
    Shape,
    SweptSphere,
    TriangleMesh,
    shape_from_dict,
)

__all__ = [
    "Place",
    "Stats",
    "DistanceResult",
    "IntersectResult",
    "IntersectionCurve",
    "SurfaceIntersectResult",
    "ExtremaResult",
    "TouchesResult",
    "RaycastResult",
    "RayHit",
    "FirstContactResult",
    "Document",
    "distance",
    "intersect",
    "extrema",
    "touches",
    "raycast",
    "first_contact",
    "run",
    "load",
    "Model",
    "ClosestPoints",
    "SphereGaps",
    "RayHits",
    "AllRayHits",
    "FirstContacts",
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


@dataclass(frozen=True)
class RayHit:
    """One place where a ray meets a shape: ``distance`` along the unit
    direction and ``at`` (its ``param``, ``point``, ``tangent``)."""

    distance: float
    at: Place


@dataclass(frozen=True)
class RaycastResult:
    """``raycast``: the first hit (``hit``, ``distance``, ``at``), and
    ``hits`` (every hit sorted by distance) when all hits were asked for."""

    hit: bool
    distance: Optional[float] = None
    at: Optional[Place] = None
    hits: Optional[List[RayHit]] = None
    stats: Stats = field(default_factory=Stats)


@dataclass(frozen=True)
class FirstContactResult:
    """``first_contact``: for a hit, ``time`` (the path parameter), ``at``
    (the place on ``b``) and ``center`` (the ball center then); for a miss,
    ``clearance`` (the smallest gap along the path) with ``clearance_time``,
    ``clearance_center`` and ``clearance_at``."""

    hit: bool
    time: Optional[float] = None
    at: Optional[Place] = None
    center: Optional[Tuple[float, ...]] = None
    clearance: Optional[float] = None
    clearance_time: Optional[float] = None
    clearance_center: Optional[Tuple[float, ...]] = None
    clearance_at: Optional[Place] = None
    stats: Stats = field(default_factory=Stats)


Result = Union[DistanceResult, IntersectResult, SurfaceIntersectResult, ExtremaResult, TouchesResult, RaycastResult, FirstContactResult]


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
    if op == "raycast":
        hits = [RayHit(h["distance"], Place.from_dict(h["at"])) for h in r["hits"]] if "hits" in r else None
        at = Place.from_dict(r["at"]) if "at" in r else None
        return RaycastResult(r["hit"], r.get("distance"), at, hits, stats)
    if op == "first_contact":
        place = lambda k: Place.from_dict(r[k]) if k in r else None  # noqa: E731
        vec = lambda k: tuple(r[k]) if k in r else None  # noqa: E731
        return FirstContactResult(
            r["hit"], r.get("time"), place("at"), vec("center"), r.get("clearance"), r.get("clearance_time"),
            vec("clearance_center"), place("clearance_at"), stats,
        )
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


def _query(op: str, a: Shape, b: Shape, tolerance: Optional[float], extra: Optional[Dict[str, Any]] = None) -> Result:
    for name, s in (("a", a), ("b", b)):
        if not isinstance(s, Shape):
            raise ValueError(f"{name}: must be a bezclip shape (got {type(s).__name__})")
    query: Dict[str, Any] = {"id": op, "op": op, "a": "a", "b": "b", **(extra or {})}
    doc: Dict[str, Any] = {"version": 1, "shapes": {"a": a.to_dict(), "b": b.to_dict()}, "queries": [query]}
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


def raycast(ray: Ray, b: Shape, tolerance: Optional[float] = None, all_hits: bool = False) -> RaycastResult:
    """The first hit of the :class:`Ray` on ``b`` (surface, mesh, metaballs,
    sphere, plane, 2D curve); with ``all_hits`` every hit, sorted."""
    if not isinstance(ray, Ray):
        raise ValueError(f"ray: must be a bezclip.Ray (got {type(ray).__name__})")
    return _query("raycast", ray, b, tolerance, {"all": True} if all_hits else None)  # type: ignore[return-value]


def first_contact(swept: SweptSphere, b: Shape, tolerance: Optional[float] = None) -> FirstContactResult:
    """When the ball of the :class:`SweptSphere` first touches ``b`` (point,
    sphere, plane, curve, surface, mesh, metaballs), or its clearance."""
    if not isinstance(swept, SweptSphere):
        raise ValueError(f"swept: must be a bezclip.SweptSphere (got {type(swept).__name__})")
    return _query("first_contact", swept, b, tolerance)  # type: ignore[return-value]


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


class AllRayHits(NamedTuple):
    """Every hit of N rays, M in all: the hits of ray ``i`` are the rows
    ``offsets[i]:offsets[i + 1]``, sorted by distance."""

    offsets: np.ndarray  #: (N + 1,) int64
    distance: np.ndarray  #: (M,) float64
    face: np.ndarray  #: (M,) int64
    param: np.ndarray  #: (M, 2) float64
    point: np.ndarray  #: (M, dim) float64
    normal: np.ndarray  #: (M, dim) float64
    tangent: np.ndarray  #: (M,) bool

    @property
    def ray(self) -> np.ndarray:
        """(M,) int64: the ray of each hit."""
        return np.repeat(np.arange(len(self.offsets) - 1), np.diff(self.offsets))


class RayHits(NamedTuple):
    """The first hits of N rays on a model; a miss has ``hit`` False,
    ``distance`` inf, ``face`` -1 and NaN elsewhere."""

    hit: np.ndarray  #: (N,) bool
    distance: np.ndarray  #: (N,) float64, along the unit direction
    face: np.ndarray  #: (N,) int64, index of the face hit
    param: np.ndarray  #: (N, 2) float64: (u, v) on a surface, (t, 0) on a curve, NaN on meshes and metaballs
    point: np.ndarray  #: (N, dim) float64, the hit points
    normal: np.ndarray  #: (N, dim) float64, unit normal of the face (S_u x S_v, outward, winding); 0 where none
    tangent: np.ndarray  #: (N,) bool, the ray touches without crossing
    all: Optional[AllRayHits] = None  #: every hit, with ``all_hits=True``


class FirstContacts(NamedTuple):
    """First contacts of N swept balls with a model. For a miss (``hit``
    False) ``time``, ``face``, ``param``, ``point``, ``center`` and ``normal``
    are those of the smallest gap, ``clearance`` its size."""

    hit: np.ndarray  #: (N,) bool
    time: np.ndarray  #: (N,) float64, path parameter of the contact
    face: np.ndarray  #: (N,) int64
    param: np.ndarray  #: (N, 2) float64, as in RayHits
    point: np.ndarray  #: (N, dim) float64, the place on the model
    center: np.ndarray  #: (N, dim) float64, the ball center at ``time``
    normal: np.ndarray  #: (N, dim) float64, unit normal of the model toward the center (0 where none)
    clearance: np.ndarray  #: (N,) float64, 0 for a hit, the smallest gap for a miss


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
        want = {1: "(N,)", 2: f"(N, {width})", 3: f"(N, K, {width})"}[ndim]
        raise ValueError(f"{name}: expected shape {want}, got {x.shape}")
    if ndim == 2 and width is not None and x.shape[1] != width:
        raise ValueError(f"{name}: expected shape (N, {width}), got {x.shape}")
    if ndim == 3 and width is not None and x.shape[2] != width:
        raise ValueError(f"{name}: expected shape (N, K, {width}), got {x.shape}")
    if x.shape[0] == 0:
        raise ValueError(f"{name}: empty array (N = 0)")
    if not x.flags.c_contiguous:
        raise ValueError(f"{name}: array is not C-contiguous (use numpy.ascontiguousarray({name}))")
    return x


_FACE_TYPES = (BezierSurface, NurbsSurface, BezierCurve, NurbsCurve, TriangleMesh, Metaballs)


class Model:
    """Surfaces (or curves of one dimension, or triangle meshes, or 3D
    metaballs) asked about as one shape, with batch calls on numpy arrays
    that use every core with the GIL released.

    ``faces``: a list of :class:`BezierSurface` / :class:`NurbsSurface` (or
    curves, or meshes, or metaballs: one kind per model), or a
    :class:`Document` (its surfaces, in name order). Face ``k`` of an answer
    is ``faces[k]``. ``tolerance`` None: FORMAT.md's default over all the
    faces' control points. Closest points and ball gaps: surface and curve
    models; rays (:meth:`raycasts`): surfaces, 2D curves, meshes, metaballs;
    swept balls (:meth:`first_contacts`): every kind.
    """

    def __init__(self, faces: Union[Sequence[Shape], Document], tolerance: Optional[float] = None):
        if isinstance(faces, Document):
            faces = faces.surfaces()
        faces = list(faces)
        for i, f in enumerate(faces):
            if not isinstance(f, _FACE_TYPES):
                raise ValueError(f"faces[{i}]: must be a surface, curve, TriangleMesh or Metaballs (got {type(f).__name__})")
            if isinstance(f, Metaballs) and any(len(b["center"]) != 3 for b in f.to_dict()["balls"]):
                raise ValueError(f"faces[{i}]: a Model takes 3D metaballs only")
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

    @property
    def kind(self) -> str:
        """The FORMAT.md type of the faces: "surface", "curve", "triangle_mesh" or "metaballs"."""
        return self._core.kind

    def __len__(self) -> int:
        return self._core.face_count

    def _point_queries(self, call: str) -> None:
        if self.kind not in ("surface", "curve"):
            raise ValueError(f"{call}: a model of {self.kind} faces answers rays and first contacts only")

    def closest_points(self, points: Any, threads: int = 0) -> ClosestPoints:
        """Closest points of the (N, dim) float64 ``points``; ``threads`` 0
        uses every core. Item i equals ``distance(faces[face[i]], Point(points[i]))``
        over the nearest face."""
        self._point_queries("closest_points")
        p = _array(points, "points", 2, self.dim)
        return ClosestPoints(*self._core.closest_points(p, threads))

    def closest_point(self, point: Any) -> ClosestPoints:
        """One point: arrays of length 1."""
        return self.closest_points(np.asarray(point, dtype=np.float64).reshape(1, -1), 1)

    def sphere_touches(self, centers: Any, radii: Any, threads: int = 0) -> np.ndarray:
        """Contact tests of N solid balls (False proves no contact)."""
        self._point_queries("sphere_touches")
        c = _array(centers, "centers", 2, self.dim)
        r = _radii(radii, c.shape[0])
        return self._core.sphere_touches(c, r, threads)

    def sphere_gaps(self, centers: Any, radii: Any, threads: int = 0) -> SphereGaps:
        """Gaps (and signed distances) between the model and N solid balls."""
        self._point_queries("sphere_gaps")
        c = _array(centers, "centers", 2, self.dim)
        r = _radii(radii, c.shape[0])
        return SphereGaps(*self._core.sphere_gaps(c, r, threads))

    def raycasts(self, origins: Any, directions: Any, all_hits: bool = False, threads: int = 0) -> RayHits:
        """The first hits of N rays (``origins``, ``directions``: (N, dim)
        float64; directions non-zero, of any length; distances are along
        the unit direction). Item i equals ``raycast(Ray(origins[i],
        directions[i]), face)`` over the faces, nearest first. With
        ``all_hits``, :attr:`RayHits.all` holds every hit."""
        if self.kind == "curve" and self.dim != 2:
            raise ValueError("raycasts: rays meet curves in the plane only (this model's curves are 3D)")
        o = _array(origins, "origins", 2, self.dim)
        d = _array(directions, "directions", 2, self.dim)
        hit, first, every = self._core.raycasts(o, d, bool(all_hits), threads)
        return RayHits(hit, *first, all=AllRayHits(every[0], *every[1]) if every is not None else None)

    def raycast(self, origin: Any, direction: Any, all_hits: bool = False) -> RayHits:
        """One ray: arrays of length 1."""
        o = np.asarray(origin, dtype=np.float64).reshape(1, -1)
        d = np.asarray(direction, dtype=np.float64).reshape(1, -1)
        return self.raycasts(o, d, all_hits, 1)

    def first_contacts(self, paths: Any, radii: Any, weights: Any = None, threads: int = 0) -> FirstContacts:
        """First contacts of N balls whose centers follow rational Bézier
        paths: ``paths`` (N, K, dim) float64 control points (degree K - 1,
        time = the curve parameter in [0, 1]), ``weights`` (N, K) or None,
        ``radii`` (N,) or a number. Item i equals ``first_contact(SweptSphere(
        radii[i], BezierCurve(paths[i], weights[i])), face)`` over the
        faces, earliest first."""
        p = _array(paths, "paths", 3, self.dim)
        r = _radii(radii, p.shape[0])
        w = None if weights is None else _array(weights, "weights", 2, p.shape[1])
        return FirstContacts(*self._core.first_contacts(p, r, w, threads))

    def first_contacts_segments(self, starts: Any, ends: Any, radii: Any, threads: int = 0) -> FirstContacts:
        """First contacts of N balls moving on straight segments from
        ``starts`` to ``ends`` ((N, dim) each; time 0 at the start, 1 at the
        end): :meth:`first_contacts` of the degree-1 paths (one stacked copy)."""
        a = _array(starts, "starts", 2, self.dim)
        b = _array(ends, "ends", 2, self.dim)
        if a.shape != b.shape:
            raise ValueError(f"ends: expected shape {a.shape} to match starts, got {b.shape}")
        return self.first_contacts(np.stack([a, b], axis=1), radii, None, threads)

    def first_contacts_parabolas(
        self, starts: Any, velocities: Any, radii: Any, duration: float, gravity: Any = None, threads: int = 0
    ) -> FirstContacts:
        """First contacts of N balls thrown from ``starts`` with
        ``velocities`` ((N, dim) each) under constant ``gravity`` (default
        (0, 0, -9.81), in 2D (0, -9.81)), flying for ``duration``: exact
        parabolas x(t) = x0 + v t + g t^2 / 2, and ``time`` is t in [0, duration]."""
        s = _array(starts, "starts", 2, self.dim)
        v = _array(velocities, "velocities", 2, self.dim)
        if gravity is None:
            gravity = (0.0, -9.81) if self.dim == 2 else (0.0, 0.0, -9.81)
        try:
            g = [float(x) for x in np.asarray(gravity, dtype=np.float64).reshape(-1)]
            duration = float(duration)
        except (TypeError, ValueError):
            raise ValueError("gravity and duration: must be numbers") from None
        r = _radii(radii, s.shape[0])
        return FirstContacts(*self._core.first_contacts_parabolas(s, v, g, duration, r, threads))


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
