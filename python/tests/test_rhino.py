"""Rhino .3dm round trips on files rhino3dm writes in the test; the
geometry checked against rhino3dm's own evaluation (PointAt)."""

import math

import numpy as np
import pytest

import bezclip

r = pytest.importorskip("rhino3dm")

from bezclip import rhino as br  # noqa: E402


def test_rhino_circle_and_sphere_read_back_exactly(tmp_path):
    f = r.File3dm()
    circle = r.Circle(r.Point3d(1, 2, 3), 2.0).ToNurbsCurve()
    attr = r.ObjectAttributes()
    attr.Name = "circle"
    f.Objects.AddCurve(circle, attr)
    sphere = r.NurbsSurface.CreateFromSphere(r.Sphere(r.Point3d(0, 0, 0), 1.5))
    attr2 = r.ObjectAttributes()
    attr2.Name = "ball"
    f.Objects.AddSurface(sphere, attr2)
    path = tmp_path / "made.3dm"
    assert f.Write(str(path), 7)

    shapes, skipped = br.read_3dm(str(path))
    assert set(shapes) == {"circle", "ball"} and skipped == []
    c, s = shapes["circle"], shapes["ball"]
    assert isinstance(c, bezclip.NurbsCurve) and isinstance(s, bezclip.NurbsSurface)
    # Closed forms: every point of the circle is 2 from its center and
    # sqrt(4 + 1) from a point 1 above it; the sphere is 1.5 from its center.
    d = c.distance(bezclip.Point([1, 2, 4]), tolerance=1e-10)
    assert abs(d.distance - math.sqrt(5)) < 1e-9
    e = c.extrema(bezclip.Point([1, 2, 3]), tolerance=1e-10)
    assert abs(np.linalg.norm(np.subtract(e.max.point, [1, 2, 3])) - 2) < 1e-9
    g = s.distance(bezclip.Point([3, 0, 0]), tolerance=1e-10)
    assert abs(g.distance - 1.5) < 1e-9
    # rhino3dm's own points lie on the imported shapes.
    for t in np.linspace(circle.Domain.T0, circle.Domain.T1, 7):
        p = circle.PointAt(t)
        assert c.distance(bezclip.Point([p.X, p.Y, p.Z]), tolerance=1e-10).distance < 1e-9


def test_write_then_read_nurbs_and_bezier(tmp_path):
    nurbs = bezclip.NurbsSurface(
        2, 2, [0, 0, 0, 0.5, 1, 1, 1], [0, 0, 0, 1, 1, 1],
        [[[i, j, 0.2 * i * j] for j in range(3)] for i in range(4)],
        weights=[[1, 2, 1], [1, 1, 1], [1, 0.5, 1], [1, 1, 1]],
    )
    cubic = bezclip.BezierCurve([[0, 0, 0], [1, 2, 0.5], [2, -1, 1], [3, 1, 0]])
    path = tmp_path / "out.3dm"
    br.write_3dm({"patch": nurbs, "cubic": cubic}, str(path))
    shapes, _ = br.read_3dm(str(path))
    back = shapes["patch"].to_dict()
    for k in ("degree_u", "degree_v", "knots_u", "knots_v"):
        assert back[k] == nurbs.to_dict()[k]
    assert np.allclose(back["points"], nurbs.to_dict()["points"], atol=1e-14)
    assert np.allclose(back["weights"], nurbs.to_dict()["weights"], atol=1e-14)
    # The cubic comes back as a NURBS curve of the same points; Rhino evaluates it where bezclip does.
    f = r.File3dm.Read(str(path))
    rc = [o.Geometry for o in f.Objects if o.Attributes.Name == "cubic"][0]
    for t in (0.1, 0.5, 0.9):
        p = rc.PointAt(t)
        assert shapes["cubic"].distance(bezclip.Point([p.X, p.Y, p.Z]), tolerance=1e-10).distance < 1e-9
