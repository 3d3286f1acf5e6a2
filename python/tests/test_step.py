"""STEP through OpenCASCADE (cadquery-ocp): a trimmed B-spline face written
by OpenCASCADE in the test, read back; closest points respect the trim,
checked against OpenCASCADE's own exact distance (BRepExtrema) and the
untrimmed surface."""

import math

import numpy as np
import pytest

import bezclip

pytest.importorskip("OCP.STEPControl")

from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace, BRepBuilderAPI_MakeVertex  # noqa: E402
from OCP.BRepExtrema import BRepExtrema_DistShapeShape  # noqa: E402
from OCP.GeomAPI import GeomAPI_PointsToBSplineSurface  # noqa: E402
from OCP.gp import gp_Pnt  # noqa: E402
from OCP.STEPControl import STEPControl_AsIs, STEPControl_Writer  # noqa: E402

try:
    from OCP.collections import Array2_gp_Pnt  # OCP 8
except ImportError:  # OCP 7
    from OCP.TColgp import TColgp_Array2OfPnt as Array2_gp_Pnt

from bezclip import step  # noqa: E402

TRIM = (0.2, 0.7, 0.1, 0.9)


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    grid = Array2_gp_Pnt(1, 5, 1, 5)
    for i in range(5):
        for j in range(5):
            grid.SetValue(i + 1, j + 1, gp_Pnt(i, j, 0.4 * math.sin(i) * math.cos(j)))
    surf = GeomAPI_PointsToBSplineSurface(grid, 3, 3).Surface()
    face = BRepBuilderAPI_MakeFace(surf, *TRIM, 1e-9).Face()
    path = tmp_path_factory.mktemp("step") / "part.step"
    w = STEPControl_Writer()
    w.Transfer(face, STEPControl_AsIs)
    w.Write(str(path))
    return path, surf, face


def occ_distance(face, q):
    v = BRepBuilderAPI_MakeVertex(gp_Pnt(*q)).Vertex()
    d = BRepExtrema_DistShapeShape(face, v)
    return d.Value()


def test_read_back_the_surface(written):
    path, surf, _ = written
    faces, skipped = step.read_step(str(path))
    assert len(faces) == 1 and skipped == []
    f = faces[0]
    assert len(f.edges) == 4
    # OpenCASCADE's points of the surface lie on the imported untrimmed surface.
    for u, v in [(0.0, 0.0), (0.3, 0.6), (0.9, 0.2), (1.0, 1.0)]:
        p = surf.Value(u, v)
        assert bezclip.distance(f.surface, bezclip.Point([p.X(), p.Y(), p.Z()]), tolerance=1e-10).distance < 1e-9
    assert f.contains(0.5, 0.5) and not f.contains(0.8, 0.5) and not f.contains(0.5, 0.05)


@pytest.mark.parametrize("uv_out", [(0.95, 0.5), (0.5, 0.02), (0.05, 0.95), (0.45, 0.5)])
def test_closest_point_respects_the_trim(written, uv_out):
    path, surf, face = written
    f = step.read_step(str(path))[0][0]
    # A point above a place of the surface (outside the trim for the first three).
    p = surf.Value(*uv_out)
    q = [p.X(), p.Y(), p.Z() + 0.3]
    r = f.closest_point(q, tolerance=1e-10)
    want = occ_distance(f.face, q)
    assert abs(r.distance - want) < 1e-7, (r, want)
    untrimmed = bezclip.distance(f.surface, bezclip.Point(q), tolerance=1e-10)
    inside = TRIM[0] <= uv_out[0] <= TRIM[1] and TRIM[2] <= uv_out[1] <= TRIM[3]
    if inside:
        assert r.param is not None and abs(r.distance - untrimmed.distance) < 1e-9
    else:
        # The untrimmed answer lies outside the face: never reported; the face's answer is on an edge.
        assert not f.contains(*untrimmed.closest[0].param)
        assert r.edge is not None and r.distance > untrimmed.distance + 1e-6


def _placement():
    """A turn of 30 degrees about the axis (1, 1, 1) through (0.5, -1, 2), then a shift."""
    from OCP.gp import gp_Ax1, gp_Dir, gp_Trsf, gp_Vec

    t = gp_Trsf()
    t.SetRotation(gp_Ax1(gp_Pnt(0.5, -1.0, 2.0), gp_Dir(1.0, 1.0, 1.0)), math.radians(30.0))
    shift = gp_Trsf()
    shift.SetTranslation(gp_Vec(3.0, -2.0, 0.5))
    return shift.Multiplied(t)


def _moved(p, trsf):
    q = gp_Pnt(p.X(), p.Y(), p.Z())
    q.Transform(trsf)
    return [q.X(), q.Y(), q.Z()]


@pytest.mark.parametrize("through_step", [False, True])
def test_placed_faces_are_read_where_they_sit(written, tmp_path, through_step):
    from OCP.TopLoc import TopLoc_Location

    _, surf, face = written
    trsf = _placement()
    placed = face.Moved(TopLoc_Location(trsf))
    if through_step:
        path = tmp_path / "placed.step"
        w = STEPControl_Writer()
        w.Transfer(placed, STEPControl_AsIs)
        w.Write(str(path))
        faces, skipped = step.read_step(str(path))
    else:
        faces, skipped = step.faces_of_shape(placed)
    assert len(faces) == 1 and skipped == []
    f = faces[0]
    # The untransformed surface's points, moved by the placement (by gp_Trsf, not by bezclip), lie on the read surface ...
    for u, v in [(0.0, 0.0), (0.3, 0.6), (0.9, 0.2), (1.0, 1.0)]:
        q = _moved(surf.Value(u, v), trsf)
        assert bezclip.distance(f.surface, bezclip.Point(q), tolerance=1e-10).distance < 1e-8
    # ... and the edges too: the trim corner (u0, v0) is on two of them.
    corner = _moved(surf.Value(TRIM[0], TRIM[2]), trsf)
    near = sorted(bezclip.distance(c, bezclip.Point(corner), tolerance=1e-10).distance for c in f.edges)
    assert near[0] < 1e-8 and near[1] < 1e-8
    # Closest points on the placed trimmed face agree with OpenCASCADE's distance to it.
    for uv in [(0.95, 0.5), (0.45, 0.5)]:
        p = surf.Value(*uv)
        q = _moved(gp_Pnt(p.X(), p.Y(), p.Z() + 0.3), trsf)
        r = f.closest_point(q, tolerance=1e-10)
        assert abs(r.distance - occ_distance(placed, q)) < 1e-7
