"""bezclip: exact contact queries between rational Bézier / NURBS curves and
surfaces and round things, by Bézier clipping (a Rust core).

Shapes are the FORMAT.md types (:class:`BezierCurve`, :class:`BezierSurface`,
:class:`Sphere`, ...), checked on construction; queries are functions
(:func:`distance`, :func:`intersect`, :func:`extrema`, :func:`touches`) or
methods of the shapes, returning small typed results. :func:`run` and
:func:`load` run whole FORMAT.md documents as ``bezclip query`` does.
:func:`raycast` and :func:`first_contact` answer one ray or one swept ball.
:class:`Model` holds many surfaces (or curves, meshes, metaballs) and answers
batches of numpy points, balls, rays and swept balls on every core with the
GIL released; :func:`check` is the clearance
report of ``bezclip check``. ``bezclip.dask`` maps the batch calls over dask
arrays and dataframes; ``bezclip.mesh`` reads STL/OBJ/PLY through trimesh,
``bezclip.rhino`` .3dm files through rhino3dm, ``bezclip.step`` trimmed B-spline
faces of STEP files through OpenCASCADE.
"""

from ._shapes import (
    Ball,
    BezierCurve,
    BezierSurface,
    Ellipsoid,
    Line,
    Metaballs,
    NurbsCurve,
    NurbsSurface,
    Plane,
    Point,
    Ray,
    Segment,
    Shape,
    Sphere,
    SweptSphere,
    TriangleMesh,
    shape_from_dict,
)
from ._queries import (
    ClearanceReport,
    ClosestPoints,
    DistanceResult,
    Document,
    ExtremaResult,
    IntersectionCurve,
    IntersectResult,
    AllRayHits,
    FirstContactResult,
    FirstContacts,
    Model,
    Place,
    RaycastResult,
    RayHit,
    RayHits,
    SphereGaps,
    Stats,
    SurfaceIntersectResult,
    TouchesResult,
    check,
    distance,
    extrema,
    first_contact,
    intersect,
    load,
    raycast,
    run,
    touches,
)
from ._data import noisy_points, teapot, teapot_path

__version__ = "0.1.0"

__all__ = [
    "Ball", "BezierCurve", "BezierSurface", "Ellipsoid", "Line", "Metaballs", "NurbsCurve", "NurbsSurface",
    "Plane", "Point", "Ray", "Segment", "Shape", "Sphere", "SweptSphere", "TriangleMesh", "shape_from_dict",
    "ClearanceReport", "ClosestPoints", "DistanceResult", "Document", "ExtremaResult", "IntersectionCurve",
    "IntersectResult", "Model", "Place", "SphereGaps", "Stats", "SurfaceIntersectResult", "TouchesResult",
    "AllRayHits", "FirstContactResult", "FirstContacts", "RaycastResult", "RayHit", "RayHits",
    "check", "distance", "extrema", "first_contact", "intersect", "load", "raycast", "run", "touches",
    "noisy_points", "teapot", "teapot_path",
]
