"""Shape classes: built from lists or numpy arrays, checked by the core's
reader with errors naming the field."""

import pickle

import numpy as np
import pytest

import bezclip as bz


def test_every_format_shape_type_has_a_class():
    shapes = [
        bz.Point([1, 2, 3]),
        bz.Line([0, 0, 0], [1, 0, 0]),
        bz.Segment([0, 0], [1, 1]),
        bz.Ray([0, 0, 0], [0, 0, 1]),
        bz.Plane([0, 0, 0], [0, 0, 1]),
        bz.BezierCurve(np.array([[0.0, 0], [1, 1], [2, 0]]), weights=np.array([1.0, 2, 1])),
        bz.BezierSurface(np.zeros((2, 2, 3)) + np.arange(2)[:, None, None] * [1, 0, 0] + np.arange(2)[None, :, None] * [0, 1, 0]),
        bz.NurbsCurve(2, [0, 0, 0, 1, 1, 1], [[0, 0], [1, 1], [2, 0]]),
        bz.NurbsSurface(1, 1, [0, 0, 1, 1], [0, 0, 1, 1], [[[0, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 1, 0]]]),
        bz.Sphere(np.array([0.0, 0, 0]), 2),
        bz.Ellipsoid([0, 0, 0], [1, 2, 3]),
        bz.Metaballs([bz.Ball([0, 0, 0], 1), ([1, 0, 0], 1, 0.5)], threshold=0.4),
        bz.TriangleMesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.array([[0, 1, 2]])),
        bz.SweptSphere(0.1, bz.BezierCurve([[0, 0, 0], [1, 1, 1]])),
    ]
    types = {s.type for s in shapes}
    assert len(types) == 14
    doc = bz.Document({f"s{i}": s for i, s in enumerate(shapes)})
    assert bz.Document.from_dict(doc.to_dict()).to_dict() == doc.to_dict()
    for s in shapes:
        assert bz.shape_from_dict(s.to_dict()) == s
        assert pickle.loads(pickle.dumps(s)) == s
    assert shapes[2].dim == 2 and shapes[0].dim == 3


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: bz.BezierCurve([[0, 0], [1, 2], [2, 0]], weights=[1, -1, 1]), "BezierCurve.weights[1]: weight must be finite and > 0 (got -1"),
        (lambda: bz.Sphere([0, 0, 0], 0), "Sphere.radius: "),
        (lambda: bz.Line([0, 0, 0], [0, 0, 0]), "Line.direction: "),
        (lambda: bz.BezierCurve([[0, 0], [1, np.nan]]), "BezierCurve.points[1][1]: not a finite number (got nan)"),
        (lambda: bz.BezierCurve([[0, 0], ["x", 1]]), "BezierCurve.points: must be numbers"),
        (lambda: bz.NurbsCurve(2, [0, 0, 1, 1], [[0, 0], [1, 1], [2, 0]]), "NurbsCurve.knots: "),
        (lambda: bz.NurbsCurve(2.5, [0, 0, 0, 1, 1, 1], [[0, 0], [1, 1], [2, 0]]), "NurbsCurve.degree: must be integers"),
        (lambda: bz.TriangleMesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 7]]), "TriangleMesh.triangles[0]"),
        (lambda: bz.Plane([0, 0], [0, 1]), "Plane"),
        (lambda: bz.SweptSphere(1, bz.Point([0, 0, 0])), "SweptSphere.path: must be a BezierCurve or NurbsCurve"),
    ],
)
def test_bad_fields_raise_value_errors_naming_them(make, message):
    with pytest.raises(ValueError) as e:
        make()
    assert message in str(e.value), str(e.value)


def test_shape_from_dict_unknown_type():
    with pytest.raises(ValueError, match="shape.type: unknown shape type 'blob'"):
        bz.shape_from_dict({"type": "blob"})
