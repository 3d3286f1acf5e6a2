"""Batch calls: against independent references, equal to one-at-a-time
calls, bad arrays refused, the GIL released."""

import numpy as np
import pytest

import bezclip
from bezclip import BezierCurve, Point, Sphere

import reference as ref


@pytest.fixture(scope="module")
def teapot():
    return bezclip.Model(bezclip.teapot())


@pytest.fixture(scope="module")
def cloud(teapot):
    pts, face, uv, exact = bezclip.noisy_points(teapot.faces, 40, sigma=0.05, seed=7)
    return pts


def test_teapot_closest_points_against_dense_newton(teapot, cloud):
    r = teapot.closest_points(cloud)
    patches = [f.points for f in teapot.faces]
    tol = teapot.tolerance
    for i, q in enumerate(cloud):
        d, k, uv = ref.model_distance(patches, q)
        # The reported point is on the reported face at the reported (u, v) ...
        on = ref.patch_eval(patches[r.face[i]], [r.param[i, 0]], [r.param[i, 1]])[0]
        assert np.linalg.norm(on - r.point[i]) <= 10 * tol
        assert abs(np.linalg.norm(r.point[i] - q) - r.distance[i]) <= tol
        # ... and no farther than the dense + Newton global minimum.
        assert abs(r.distance[i] - d) <= tol, (i, r.distance[i], d)


def test_batch_equals_one_at_a_time(teapot, cloud):
    r1 = teapot.closest_points(cloud, threads=1)
    r2 = teapot.closest_points(cloud, threads=2)
    for a, b in zip(r1, r2):
        assert np.array_equal(a, b)
    # One query at a time through the document path (bezclip.distance) per face.
    for i in range(0, len(cloud), 8):
        q = Point(cloud[i])
        one = min((bezclip.distance(f, q, tolerance=teapot.tolerance).distance, k) for k, f in enumerate(teapot.faces))
        assert r1.distance[i] == one[0]
        single = teapot.closest_point(cloud[i])
        assert single.distance[0] == r1.distance[i] and single.face[0] == r1.face[i]


def test_noiseless_points_are_found_on_their_patch(teapot):
    pts, face, uv, exact = bezclip.noisy_points(teapot.faces[:12], 30, sigma=0.0, seed=3)
    r = teapot.closest_points(pts)
    assert np.all(r.distance <= teapot.tolerance)
    assert np.allclose(r.point, exact, atol=10 * teapot.tolerance)


def test_curve_model_closest_points():
    arc = BezierCurve([[1, 0], [1, 1], [0, 1]], weights=[1, np.sqrt(0.5), 1])
    m = bezclip.Model([arc], tolerance=1e-12)
    ang = np.linspace(0.05, np.pi / 2 - 0.05, 25)
    rad = np.linspace(0.2, 3, 25)
    pts = np.ascontiguousarray(np.stack([rad * np.cos(ang), rad * np.sin(ang)], 1))
    r = m.closest_points(pts)
    assert np.allclose(r.distance, np.abs(rad - 1), atol=1e-12)
    assert np.allclose(r.point, np.stack([np.cos(ang), np.sin(ang)], 1), atol=1e-10)
    assert r.point.shape == (25, 2) and np.all(r.face == 0)


def test_sphere_gaps_and_touches(teapot, cloud):
    radii = np.linspace(0.001, 0.2, len(cloud))
    g = teapot.sphere_gaps(cloud, radii)
    c = teapot.closest_points(cloud)
    # signed distance = |closest - center| - r, gap = max(0, signed) (0 within the tolerance).
    assert np.allclose(g.signed_distance, c.distance - radii, atol=teapot.tolerance)
    assert np.all((g.distance == 0) | (np.abs(g.distance - np.maximum(g.signed_distance, 0)) <= teapot.tolerance))
    t = teapot.sphere_touches(cloud, radii)
    assert t.dtype == bool and t.shape == (len(cloud),)
    # touches never says False where the ball meets the teapot.
    assert np.all(t[g.signed_distance <= 0])
    # One at a time through the document path.
    for i in range(0, len(cloud), 10):
        ball = Sphere(cloud[i], radii[i])
        maybe = any(bezclip.touches(f, ball, tolerance=teapot.tolerance).maybe for f in teapot.faces)
        assert maybe == t[i]
    far = teapot.sphere_touches(np.array([[50.0, 0, 0]]), 1.0)
    assert not far[0]


@pytest.mark.parametrize(
    "bad, match",
    [
        (np.zeros((4, 2)), r"points: expected shape \(N, 3\), got \(4, 2\)"),
        (np.zeros(3), r"points: expected shape \(N, 3\), got \(3,\)"),
        (np.zeros((0, 3)), r"points: empty array"),
        (np.zeros((4, 3), dtype=np.float32), r"points: dtype float32, expected float64"),
        (np.zeros((3, 4))[:, :3], r"points: array is not C-contiguous"),
        (np.array([[0, 0, 0], [1, np.nan, 0]], dtype=float), r"points\[1, 1\]: not a finite number \(NaN\)"),
        (np.array([[np.inf, 0, 0]]), r"points\[0, 0\]: not a finite number \(inf\)"),
        ([["a", "b", "c"]], r"points: must be an array of numbers"),
    ],
)
def test_bad_arrays_give_clear_errors(teapot, bad, match):
    with pytest.raises(ValueError, match=match):
        teapot.closest_points(bad)


def test_bad_radii(teapot):
    c = np.zeros((2, 3))
    with pytest.raises(ValueError, match=r"radii\[1\]: radius must be finite and > 0 \(got -1\)"):
        teapot.sphere_gaps(c, np.array([1.0, -1.0]))
    with pytest.raises(ValueError, match=r"radii: expected shape \(2,\)"):
        teapot.sphere_touches(c, np.array([1.0, 1.0, 1.0]))


def test_bad_models():
    with pytest.raises(ValueError, match="at least one face"):
        bezclip.Model([])
    with pytest.raises(ValueError, match=r"faces\[1\]: must be a surface, curve, TriangleMesh or Metaballs"):
        bezclip.Model([bezclip.teapot().surfaces()[0], Sphere([0, 0, 0], 1)])


def test_the_gil_is_released_during_a_batch(teapot, gil_probe):
    # Enough points for a batch of well over 50 ms (about 0.25 s here).
    pts, *_ = bezclip.noisy_points(teapot.faces, 20000, sigma=0.05, seed=11)
    gil_probe(lambda: teapot.closest_points(pts, threads=1))


def test_models_pickle(teapot):
    import pickle

    m2 = pickle.loads(pickle.dumps(teapot))
    q = np.array([[0.5, 0.5, 3.0]])
    assert np.array_equal(m2.closest_points(q).distance, teapot.closest_points(q).distance)
