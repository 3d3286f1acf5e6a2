"""Every query through Python against independent references (closed forms,
dense sampling + Newton polishing in tests/reference.py)."""

import json
import math
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import bezclip
from bezclip import BezierCurve, BezierSurface, Line, NurbsCurve, Plane, Point, Sphere

import reference as ref

ROOT = Path(__file__).resolve().parents[2]
H = math.sqrt(0.5)
QUARTER = BezierCurve([[1, 0], [1, 1], [0, 1]], weights=[1, H, 1])
CUBIC = BezierCurve([[0, 0, 0], [1, 2, 0.5], [2, -1, 1], [3, 1, 0]])
SADDLE = BezierSurface(
    [[[0, 0, 0], [0, 1, 0.3], [0, 2, 0]], [[1, 0, 0.4], [1, 1, -0.5], [1, 2, 0.2]], [[2, 0, 0], [2, 1, 0.6], [2, 2, 0.1]]]
)


def test_distance_rational_arc_to_point_closed_form():
    # The unit quarter circle to (2, 2): sqrt(8) - 1 at (h, h).
    r = bezclip.distance(QUARTER, Point([2, 2]), tolerance=1e-12)
    assert abs(r.distance - (math.sqrt(8) - 1)) <= 1e-12
    a, b = r.closest
    assert np.allclose(a.point, [H, H], atol=1e-11)
    assert abs(a.param[0] - 0.5) < 1e-10 and b.point == (2.0, 2.0)
    assert r.intersects is False and r.stats.subdivisions >= 0


@pytest.mark.parametrize("q", [[1.5, 3, 1], [0, 0, 2], [3.5, -1, 0], [1.2, 0.4, 0.3]])
def test_distance_cubic_to_point_against_dense_newton(q):
    r = CUBIC.distance(Point(q), tolerance=1e-12)
    t, d = ref.curve_distance(CUBIC.points, np.array(q, float))
    assert abs(r.distance - d) <= 1e-12 + 1e-12
    assert abs(r.closest[0].param[0] - t) < 1e-6


def test_distance_curve_to_sphere_signed():
    r = QUARTER.distance(Sphere([2, 2], 0.5), tolerance=1e-12)
    assert abs(r.distance - (math.sqrt(8) - 1.5)) <= 1e-12
    assert abs(r.signed_distance - (math.sqrt(8) - 1.5)) <= 1e-12
    deep = QUARTER.distance(Sphere([H, H], 0.25), tolerance=1e-12)
    assert deep.distance == 0 and deep.intersects and abs(deep.signed_distance + 0.25) <= 1e-12


def test_intersect_arc_with_circle_closed_form():
    # Circle of radius 1 about (1, 1) meets the unit circle at (1, 0) and (0, 1): the arc's ends.
    r = bezclip.intersect(BezierCurve([[2, 0], [0, 0], [0, 2]]), Sphere([0, 0], 1), tolerance=1e-12)
    # x = 2(1-t)^2, y = 2t^2: x^2 + y^2 = 1 -> closed form t.
    ts = sorted(p.param[0] for p in r.points)
    # 4((1-t)^4 + t^4) = 1
    roots = np.roots([8, -16, 24, -16, 3])
    want = sorted(x.real for x in roots if abs(x.imag) < 1e-12 and 0 <= x.real <= 1)
    assert np.allclose(ts, want, atol=1e-10)
    assert r.intersects and len(r.inside) == 1
    assert np.allclose(r.inside[0], want, atol=1e-10)


def test_intersect_curve_with_plane_and_line():
    r = CUBIC.intersect(Plane([0, 0, 0.25], [0, 0, 1]), tolerance=1e-12)
    # z(t) = 1.5t(1-t)^2 + 3t^2(1-t) = 0.25
    z = lambda t: ref.curve_eval(CUBIC.points, [t])[0][2]  # noqa: E731
    assert len(r.points) >= 1
    for p in r.points:
        assert abs(z(p.param[0]) - 0.25) < 1e-10
    line = bezclip.intersect(QUARTER, Line([0, 0], [1, 1]), tolerance=1e-12)
    assert len(line.points) == 1 and np.allclose(line.points[0].point, [H, H], atol=1e-10)


def test_extrema_circle_to_center_is_one_stretch():
    r = bezclip.extrema(QUARTER, Point([0, 0]), tolerance=1e-12)
    assert len(r.extrema) == 1 and r.extrema[0].param_interval is not None
    assert abs(np.linalg.norm(r.min.point) - 1) < 1e-12 and abs(np.linalg.norm(r.max.point) - 1) < 1e-12


def test_extrema_cubic_to_line_against_sampling():
    line = Line([0, 0, 0], [1, 0, 0])
    r = CUBIC.extrema(line, tolerance=1e-12)
    # distance to the x axis: sqrt(y^2 + z^2); its stationary points are the sign changes of the derivative.
    ts = np.linspace(0, 1, 200001)
    p = ref.curve_eval(CUBIC.points, ts)
    d = np.hypot(p[:, 1], p[:, 2])
    dd = np.diff(d)
    changes = np.nonzero(np.sign(dd[1:]) != np.sign(dd[:-1]))[0]
    interior = [e for e in r.extrema if 1e-9 < e.param[0] < 1 - 1e-9]
    assert len(interior) == len(changes)
    for e, i in zip(sorted(interior, key=lambda e: e.param[0]), changes):
        assert abs(e.param[0] - ts[i + 1]) < 1e-4
    assert abs(np.hypot(*r.max.point[1:]) - d.max()) < 1e-8


def test_extrema_and_distance_surface_plane():
    pl = Plane([0, 0, -1], [0, 0, 1])
    r = SADDLE.extrema(pl, tolerance=1e-12)
    g = np.linspace(0, 1, 401)
    uu, vv = [a.ravel() for a in np.meshgrid(g, g, indexing="ij")]
    z = ref.patch_eval(SADDLE.points, uu, vv)[:, 2]
    assert abs(r.min.point[2] - z.min()) < 1e-5 and r.min.point[2] <= z.min() + 1e-12
    assert abs(r.max.point[2] - z.max()) < 1e-5 and r.max.point[2] >= z.max() - 1e-12
    d = SADDLE.distance(pl, tolerance=1e-12)
    assert abs(d.distance - (r.min.point[2] + 1)) < 1e-11


@pytest.mark.parametrize("q", [[1, 1, 1.5], [0.3, 1.7, -0.8], [2.5, 2.5, 0.2], [1, 1, -0.2]])
def test_distance_surface_point_against_dense_newton(q):
    r = SADDLE.distance(Point(q), tolerance=1e-12)
    d, _, uv = ref.model_distance([SADDLE.points], np.array(q, float), grid=80)
    assert abs(r.distance - d) <= 1e-12 + 1e-12
    assert np.allclose(r.closest[0].param, uv, atol=1e-5)


def test_extrema_surface_point_min_matches_distance():
    q = [1, 1, 1.5]
    r = SADDLE.extrema(Point(q), tolerance=1e-12)
    d, _, _ = ref.model_distance([SADDLE.points], np.array(q, float), grid=80)
    assert abs(np.linalg.norm(np.subtract(r.min.point, q)) - d) < 1e-11
    assert {e.kind for e in r.extrema} <= {"min", "max", "saddle"}


def test_intersect_surface_sphere_circle():
    flat = BezierSurface([[[0, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 1, 0]]])
    r = flat.intersect(Sphere([0.5, 0.5, 0.3], 0.5), tolerance=1e-10)
    assert r.intersects and len(r.curves) == 1 and r.curves[0].closed
    c = r.curves[0].xyz
    assert np.allclose(np.hypot(c[:, 0] - 0.5, c[:, 1] - 0.5), 0.4, atol=1e-9)
    assert np.allclose(c[:, 2], 0, atol=1e-12)


def test_touches_is_never_false_on_contact_and_false_far_away():
    assert CUBIC.touches(Sphere([1.5, 0.5, 0.5], 0.5)).maybe
    assert not CUBIC.touches(Sphere([10, 10, 10], 1)).maybe
    assert SADDLE.touches(Sphere([1, 1, 0], 0.1)).maybe
    assert not SADDLE.touches(Sphere([1, 1, 5], 1)).maybe


def test_nurbs_curve_reports_params_in_knot_range():
    c = NurbsCurve(2, [0, 0, 0, 2, 4, 4, 4], [[0, 0], [1, 2], [3, 2], [4, 0]])
    r = c.distance(Point([2, 5]), tolerance=1e-12)
    assert 0 <= r.closest[0].param[0] <= 4


def test_unsupported_pair_names_the_op():
    with pytest.raises(ValueError, match="op: extrema is not supported"):
        bezclip.extrema(QUARTER, Sphere([0, 0], 1))


def _cli():
    exe = Path(os.environ.get("BEZCLIP_BIN", ROOT / "target" / "release" / "bezclip"))
    if not exe.exists():
        subprocess.run(["cargo", "build", "--release", "--locked", "-p", "bezclip-cli"], cwd=ROOT, check=True)
    return exe


def _strip_micros(out):
    for r in out["results"]:
        r["stats"].pop("micros", None)
    return out


@pytest.mark.parametrize("doc", sorted(str(p) for p in (ROOT / "examples").glob("*.json")) + [str(bezclip.teapot_path())])
def test_run_and_load_equal_the_command_line(doc):
    cli = json.loads(subprocess.run([str(_cli()), "query", doc], capture_output=True, check=True).stdout)
    text = Path(doc).read_text()
    assert _strip_micros(bezclip.run(text)) == _strip_micros(cli)
    assert _strip_micros(bezclip.run(json.loads(text))) == _strip_micros(cli)
    assert _strip_micros(bezclip.load(doc).run()) == _strip_micros(cli)


def test_bad_document_lines_name_the_place():
    bad = {
        "version": 1,
        "shapes": {"c1": {"type": "bezier_curve", "points": [[0, 0], [1, 2], [2, 0]], "weights": [1, -1, 1]}},
        "queries": [{"id": "q1", "op": "distance", "a": "c1", "b": "s9"}],
    }
    with pytest.raises(ValueError) as e:
        bezclip.run(bad)
    assert str(e.value).splitlines() == ["shapes.c1.weights[1]: weight must be finite and > 0 (got -1)", 'queries[0].b: no shape named "s9"']


def test_typed_results_of_a_document():
    doc = bezclip.teapot()
    res = doc.results()
    assert all(isinstance(r, bezclip.DistanceResult) for r in res)
    # The lid's top is at z = 3.15 on the axis, the probe at z = 4.
    assert min(r.distance for r in res) == pytest.approx(0.85, abs=1e-9)


def test_readme_python_snippet_runs(monkeypatch):
    text = (ROOT / "README.md").read_text()
    block = text.split("## Python", 1)[1].split("```python", 1)[1].split("```", 1)[0]
    monkeypatch.chdir(ROOT)
    env = {}
    exec(compile(block, "README.md", "exec"), env)
    assert env["r"].distance == pytest.approx(math.sqrt(8) - 1.5, abs=1e-9)
    assert env["c"].distance.shape == (10_000,)


def test_curve_ellipsoid_intersect_and_distance_closed_forms():
    # The x axis from -3 to 3 through an ellipsoid of radii (2, 1, 0.5): crossings at x = ±2.
    seg = BezierCurve([[-3, 0, 0], [3, 0, 0]])
    e = bezclip.Ellipsoid([0, 0, 0], [2, 1, 0.5])
    r = seg.intersect(e, tolerance=1e-12)
    xs = sorted(p.point[0] for p in r.points)
    assert np.allclose(xs, [-2, 2], atol=1e-10)
    assert len(r.inside) == 1 and np.allclose(r.inside[0], [1 / 6, 5 / 6], atol=1e-10)
    # A line 3 above the ellipsoid, along x: the gap is 3 - 0.5 along z.
    far = BezierCurve([[-1, 0, 3], [1, 0, 3]]).distance(e, tolerance=1e-12)
    assert abs(far.distance - 2.5) < 1e-10
    assert not bezclip.touches(BezierCurve([[-1, 0, 3], [1, 0, 3]]), e).maybe


def test_curve_metaballs_lone_ball_is_half_radius():
    # A lone ball of strength 1 and threshold 0.5 is the ball of radius R/2 (FORMAT.md).
    mb = bezclip.Metaballs([bezclip.Ball([0, 0, 0], 2.0)], threshold=0.5)
    line = BezierCurve([[-3, 0.5, 0], [3, 0.5, 0]])
    r = line.intersect(mb, tolerance=1e-12)
    xs = sorted(p.point[0] for p in r.points)
    assert np.allclose(xs, [-math.sqrt(0.75), math.sqrt(0.75)], atol=1e-9)
    d = BezierCurve([[-1, 0, 4], [1, 0, 4]]).distance(mb, tolerance=1e-12)
    assert abs(d.distance - 3.0) < 1e-9


def test_curve_curve_distance_of_skew_segments():
    a = BezierCurve([[-1, 0, 0], [1, 0, 0]])
    b = BezierCurve([[0, -1, 2], [0, 1, 2]])
    r = a.distance(b, tolerance=1e-12)
    assert abs(r.distance - 2) < 1e-12
    assert np.allclose(r.closest[0].point, [0, 0, 0], atol=1e-10) and np.allclose(r.closest[1].point, [0, 0, 2], atol=1e-10)
    # Crossing cubics: intersect reports the crossing with param_b.
    c1 = BezierCurve([[0, 0], [1, 2], [2, -1], [3, 1]])
    c2 = BezierCurve([[0, 1], [3, 0]])
    x = c1.intersect(c2, tolerance=1e-12)
    assert len(x.points) >= 1
    for p in x.points:
        on_c1 = ref.curve_eval(c1.points, [p.param[0]])[0]
        on_c2 = ref.curve_eval(c2.points, [p.param_b[0]])[0]
        assert np.linalg.norm(on_c1 - on_c2) < 1e-9


def test_surface_sphere_distance_and_touches_closed_form():
    flat = BezierSurface([[[0, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 1, 0]]])
    r = flat.distance(Sphere([0.5, 0.5, 2], 0.5), tolerance=1e-12)
    assert abs(r.distance - 1.5) < 1e-12 and abs(r.signed_distance - 1.5) < 1e-12
    assert not flat.touches(Sphere([0.5, 0.5, 2], 0.5)).maybe
    assert flat.touches(Sphere([0.5, 0.5, 0.4], 0.5)).maybe
