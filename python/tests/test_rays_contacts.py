"""Batch rays and first contacts (Model.raycasts, Model.first_contacts*):
against closed forms (a ray against an exact rational sphere patch, a ball
falling onto a plane patch, a parabola against a plane, metaballs), equal to
the one-at-a-time calls, bad arrays refused, the GIL released."""

import numpy as np
import pytest

import bezclip
from bezclip import BezierCurve, BezierSurface, Metaballs, NurbsCurve, Ray, SweptSphere, TriangleMesh

from reference import bernstein

S = np.sqrt(0.5)
# The octant x, y, z >= 0 of the unit sphere as one rational biquadratic
# patch: the quarter circle (1, 0, 0) -> (0, 0, 1) (weights 1, sqrt(1/2), 1)
# turned a quarter about z.
PROFILE = np.array([[1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])  # (radius, z)
TURN = np.array([[1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])  # (x, y) per unit radius
OCTANT_POINTS = np.array([[[PROFILE[i, 0] * TURN[j, 0], PROFILE[i, 0] * TURN[j, 1], PROFILE[i, 1]] for j in range(3)] for i in range(3)])
W1 = np.array([1.0, S, 1.0])
OCTANT_WEIGHTS = np.outer(W1, W1)


def rational_patch(points, weights, u, v):
    """Independent evaluation of a rational Bézier patch (numpy)."""
    bu = bernstein(points.shape[0] - 1, [u])[0]
    bv = bernstein(points.shape[1] - 1, [v])[0]
    w = np.einsum("i,j,ij->", bu, bv, weights)
    return np.einsum("i,j,ij,ijc->c", bu, bv, weights, points) / w


def square(half=10.0, z=0.0):
    """The square [-half, half]^2 at height z as a bilinear patch."""
    return BezierSurface([[[-half, -half, z], [-half, half, z]], [[half, -half, z], [half, half, z]]])


@pytest.fixture(scope="module")
def octant():
    return bezclip.Model([BezierSurface(OCTANT_POINTS, OCTANT_WEIGHTS)], tolerance=1e-10)


@pytest.fixture(scope="module")
def floor():
    return bezclip.Model([square()], tolerance=1e-10)


def octant_rays(n, seed):
    """Rays from outside toward points of the octant (all coordinates > 0.1)."""
    rng = np.random.default_rng(seed)
    target = rng.uniform(0.15, 1.0, (n, 3))
    target /= np.linalg.norm(target, axis=1)[:, None]
    origins = target * 3.0 + rng.uniform(-0.3, 0.3, (n, 3))
    directions = (target - origins) * rng.uniform(0.5, 2.0, (n, 1))
    return np.ascontiguousarray(origins), np.ascontiguousarray(directions)


# ---------------------------------------------------------------- rays


def test_rays_against_the_exact_sphere_patch(octant):
    o, d = octant_rays(200, seed=1)
    r = octant.raycasts(o, d)
    # Closed form: |o + t u| = 1 with u = d / |d|, the nearer root.
    u = d / np.linalg.norm(d, axis=1)[:, None]
    b = np.einsum("ij,ij->i", o, u)
    c = np.einsum("ij,ij->i", o, o) - 1.0
    t = -b - np.sqrt(b * b - c)
    assert r.hit.all() and (r.face == 0).all()
    assert np.max(np.abs(r.distance - t)) <= 1e-9
    exact = o + t[:, None] * u
    assert np.max(np.linalg.norm(r.point - exact, axis=1)) <= 1e-9
    # The reported (u, v) evaluates (independently) to the hit point.
    for i in range(0, 200, 10):
        p = rational_patch(OCTANT_POINTS, OCTANT_WEIGHTS, *r.param[i])
        assert np.linalg.norm(p - r.point[i]) <= 1e-8
    # The normal is the sphere's, up to the patch's orientation (one side for all).
    cos = np.einsum("ij,ij->i", r.normal, exact)
    assert np.allclose(np.abs(cos), 1.0, atol=1e-9) and (np.sign(cos) == np.sign(cos[0])).all()
    assert not r.tangent.any()


def test_all_hits_of_rays_through_the_sphere_patch(octant):
    # Along the diagonal from outside through the center: one hit on the
    # octant (the far side of the sphere is not in the patch) ...
    r = octant.raycasts(np.array([[2.0, 2.0, 2.0], [2.0, 2.0, 2.0]]), np.array([[-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]]), all_hits=True)
    assert r.hit.tolist() == [True, False]
    assert abs(r.distance[0] - (np.sqrt(12.0) - 1.0)) <= 1e-9
    assert r.distance[1] == np.inf and r.face[1] == -1 and np.isnan(r.point[1]).all()
    assert r.all.offsets.tolist() == [0, 1, 1] and r.all.ray.tolist() == [0]
    assert r.all.distance[0] == r.distance[0]
    # ... and from inside the ball outward, one exit hit.
    r = octant.raycasts(np.array([[0.1, 0.1, 0.1]]), np.array([[1.0, 2.0, 3.0]]), all_hits=True)
    u = np.array([1.0, 2.0, 3.0]) / np.sqrt(14.0)
    b = 0.1 * u.sum()
    assert abs(r.distance[0] - (-b + np.sqrt(b * b - (0.03 - 1.0)))) <= 1e-9


def test_rays_against_meshes_and_metaballs():
    # Two triangles of the square z = 0 and, above, a second mesh at z = 1.
    v = [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]]
    lower = TriangleMesh(v, [[0, 1, 2], [0, 2, 3]])
    upper = TriangleMesh([[x, y, 1.0] for x, y, _ in v], [[0, 1, 2], [0, 2, 3]])
    m = bezclip.Model([lower, upper], tolerance=1e-10)
    assert m.kind == "triangle_mesh"
    o = np.array([[0.3, -0.2, 5.0], [0.3, -0.2, 0.5], [3.0, 0.0, 5.0]])
    d = np.array([[0.0, 0.0, -1.0], [0.0, 0.0, -1.0], [0.0, 0.0, -1.0]])
    r = m.raycasts(o, d, all_hits=True)
    assert r.hit.tolist() == [True, True, False]
    assert r.face[:2].tolist() == [1, 0]
    assert np.allclose(r.distance[:2], [4.0, 0.5], atol=1e-12, rtol=0)
    assert r.all.offsets.tolist() == [0, 2, 3, 3] and r.all.face.tolist() == [1, 0, 0]
    assert np.isnan(r.param[:2]).all()
    # One metaball of strength 1, threshold 0.5: the ball of radius R / 2.
    mb = bezclip.Model([Metaballs([([0.0, 0.0, 0.0], 2.0)])], tolerance=1e-10)
    r = mb.raycasts(np.array([[5.0, 0.0, 0.0], [0.0, 3.0, 4.0]]), np.array([[-1.0, 0.0, 0.0], [0.0, -3.0, -4.0]]))
    assert np.allclose(r.distance, [4.0, 4.0], atol=1e-9, rtol=0)
    assert np.allclose(r.normal, [[1, 0, 0], [0, 0.6, 0.8]], atol=1e-7)


def test_ray_batch_equals_one_at_a_time(octant):
    o, d = octant_rays(60, seed=4)
    d[::7] *= -1  # some misses
    r1 = octant.raycasts(o, d, threads=1)
    r2 = octant.raycasts(o, d, threads=2)
    for a, b in zip(r1[:-1], r2[:-1]):
        assert np.array_equal(a, b, equal_nan=True)
    face = octant.faces[0]
    for i in range(len(o)):
        one = bezclip.raycast(Ray(o[i], d[i]), face, tolerance=octant.tolerance)
        assert one.hit == r1.hit[i]
        if one.hit:
            assert one.distance == r1.distance[i]
            assert np.array_equal(one.at.point, r1.point[i]) and np.array_equal(one.at.param, r1.param[i])
    # All hits: the same lists as the document's "all": true.
    ra = octant.raycasts(o[:10], d[:10], all_hits=True)
    for i in range(10):
        one = bezclip.raycast(Ray(o[i], d[i]), face, tolerance=octant.tolerance, all_hits=True)
        lo, hi = ra.all.offsets[i], ra.all.offsets[i + 1]
        assert [h.distance for h in one.hits] == ra.all.distance[lo:hi].tolist()


def test_ray_batch_on_the_teapot_equals_the_nearest_face():
    teapot = bezclip.Model(bezclip.teapot())
    rng = np.random.default_rng(9)
    o = rng.uniform(-4, 4, (24, 3)) + np.array([0.0, 0.0, 8.0])
    d = np.array([0.0, 0.0, 1.5]) - o + rng.uniform(-0.5, 0.5, (24, 3))
    r = teapot.raycasts(o, d)
    assert r.hit.sum() >= 12
    for i in range(len(o)):
        ones = [bezclip.raycast(Ray(o[i], d[i]), f, tolerance=teapot.tolerance) for f in teapot.faces]
        hits = [(h.distance, k) for k, h in enumerate(ones) if h.hit]
        assert bool(hits) == r.hit[i]
        if hits:
            assert min(hits)[0] == r.distance[i]
            assert ones[r.face[i]].distance == r.distance[i]


# ---------------------------------------------------------------- first contacts


def test_balls_falling_onto_a_plane_patch(floor):
    rng = np.random.default_rng(2)
    n = 50
    xy = rng.uniform(-8, 8, (n, 2))
    h0, h1 = rng.uniform(1.0, 3.0, n), rng.uniform(-3.0, -1.0, n)
    radii = rng.uniform(0.1, 0.9, n)
    starts = np.column_stack([xy, h0])
    ends = np.column_stack([xy, h1])
    c = floor.first_contacts_segments(starts, ends, radii)
    # Closed form: the bottom of the ball reaches z = 0 when h0 + t (h1 - h0) = r.
    t = (h0 - radii) / (h0 - h1)
    assert c.hit.all() and (c.clearance == 0).all()
    assert np.max(np.abs(c.time - t)) <= 1e-9
    assert np.max(np.abs(c.point - np.column_stack([xy, np.zeros(n)]))) <= 1e-9
    assert np.max(np.abs(c.center[:, 2] - radii)) <= 1e-9
    assert np.allclose(c.normal, [0, 0, 1], atol=1e-9)
    # Passing over the square at height 2: a miss by 2 - r.
    c = floor.first_contacts_segments(np.array([[-20.0, 0.0, 2.0]]), np.array([[20.0, 1.0, 2.0]]), 0.5)
    assert not c.hit[0] and abs(c.clearance[0] - 1.5) <= 1e-9


def test_parabolas_against_a_plane_patch(floor):
    g = 9.81
    rng = np.random.default_rng(3)
    n = 40
    starts = np.column_stack([rng.uniform(-3, 3, (n, 2)), rng.uniform(1.0, 4.0, n)])
    velocities = np.column_stack([rng.uniform(-2, 2, (n, 2)), rng.uniform(-3.0, 5.0, n)])
    r = 0.25
    c = floor.first_contacts_parabolas(starts, velocities, r, duration=3.0, gravity=(0.0, 0.0, -g))
    # z(t) = z0 + vz t - g t^2 / 2 = r, the later root (the ball starts above).
    z0, vz = starts[:, 2], velocities[:, 2]
    t = (vz + np.sqrt(vz * vz + 2 * g * (z0 - r))) / g
    assert (t < 3.0).all() and c.hit.all()
    assert np.max(np.abs(c.time - t)) <= 1e-8
    x = starts[:, :2] + velocities[:, :2] * t[:, None]
    assert np.max(np.abs(c.point[:, :2] - x)) <= 1e-7
    # Too short a flight: no contact, the clearance is the height of the last point minus r.
    c = floor.first_contacts_parabolas(np.array([[0.0, 0.0, 4.0]]), np.array([[0.0, 0.0, 0.0]]), r, duration=0.5, gravity=(0, 0, -g))
    assert not c.hit[0]
    assert abs(c.clearance[0] - (4.0 - g * 0.125 - r)) <= 1e-9 and abs(c.time[0] - 0.5) <= 1e-9


def test_first_contacts_with_the_sphere_patch_and_metaballs(octant):
    # Balls moving toward the center along a ray through the octant touch
    # the sphere when the center is at distance 1 + r.
    dirs = np.array([[1.0, 1.0, 1.0], [1.0, 2.0, 0.5], [0.3, 0.2, 1.0]])
    dirs /= np.linalg.norm(dirs, axis=1)[:, None]
    paths = np.stack([3.0 * dirs, 0.5 * dirs], axis=1)
    c = octant.first_contacts(paths, 0.25)
    # |center| = 3 - 2.5 s = 1.25  ->  s = 0.7.
    assert c.hit.all() and np.allclose(c.time, 0.7, atol=1e-9, rtol=0)
    assert np.allclose(c.point, dirs, atol=1e-9)
    # Stopping short at |center| = 1.5: a miss by 1.5 - 1 - 0.25 at the end.
    c = octant.first_contacts(np.stack([3.0 * dirs, 1.5 * dirs], axis=1), 0.25)
    assert not c.hit.any() and np.allclose(c.clearance, 0.25, atol=1e-9, rtol=0) and np.allclose(c.time, 1.0, atol=1e-9, rtol=0)
    mb = bezclip.Model([Metaballs([([0.0, 0.0, 0.0], 2.0)]), Metaballs([([5.0, 0.0, 0.0], 2.0)])], tolerance=1e-10)
    # Along x from 10 to -10: first the ball at x = 5 (radius 1), contact at x = 6.5 for r = 0.5.
    c = mb.first_contacts(np.array([[[10.0, 0.0, 0.0], [-10.0, 0.0, 0.0]]]), 0.5)
    assert c.hit[0] and c.face[0] == 1 and abs(c.time[0] - (10.0 - 6.5) / 20.0) <= 1e-9


def test_contact_batch_equals_one_at_a_time(floor, octant):
    rng = np.random.default_rng(5)
    n = 30
    paths = np.ascontiguousarray(rng.uniform(-2, 2, (n, 3, 3)) + np.array([0.0, 0.0, 1.0]))
    weights = rng.uniform(0.5, 2.0, (n, 3))
    radii = rng.uniform(0.05, 0.5, n)
    for model in (floor, octant):
        c1 = model.first_contacts(paths, radii, weights, threads=1)
        c2 = model.first_contacts(paths, radii, weights, threads=2)
        for a, b in zip(c1, c2):
            assert np.array_equal(a, b, equal_nan=True)
        assert c1.hit.any() and not c1.hit.all()
        face = model.faces[0]
        for i in range(n):
            one = bezclip.first_contact(SweptSphere(radii[i], BezierCurve(paths[i], weights[i])), face, tolerance=model.tolerance)
            assert one.hit == c1.hit[i]
            if one.hit:
                assert one.time == c1.time[i] and np.array_equal(one.center, c1.center[i])
                assert np.array_equal(one.at.point, c1.point[i])
            else:
                assert one.clearance == c1.clearance[i] and one.clearance_time == c1.time[i]


def test_parabola_batch_equals_one_at_a_time_on_a_nurbs_path(floor):
    T, g = 2.0, np.array([0.0, 0.0, -9.81])
    starts = np.array([[0.0, 0.0, 3.0], [1.0, -1.0, 0.5], [9.0, 9.0, 1.0]])
    velocities = np.array([[1.0, 0.5, 2.0], [0.0, 0.0, 0.0], [4.0, 4.0, 1.0]])
    c = floor.first_contacts_parabolas(starts, velocities, 0.2, duration=T, gravity=g)
    for i in range(3):
        x0, v = starts[i], velocities[i]
        # The exact quadratic of the flight over [0, T] (bezclip.motion's control points).
        pts = [x0, x0 + v * (0.5 * T), (x0 + v * T) + g * (0.5 * T * T)]
        path = NurbsCurve(2, [0.0, 0.0, 0.0, T, T, T], pts)
        one = bezclip.first_contact(SweptSphere(0.2, path), floor.faces[0], tolerance=floor.tolerance)
        assert one.hit == c.hit[i]
        assert (one.time if one.hit else one.clearance_time) == c.time[i]


# ---------------------------------------------------------------- errors


@pytest.mark.parametrize(
    "origins, directions, match",
    [
        (np.zeros((4, 2)), np.ones((4, 3)), r"origins: expected shape \(N, 3\), got \(4, 2\)"),
        (np.zeros((0, 3)), np.ones((0, 3)), r"origins: empty array"),
        (np.zeros((2, 3), dtype=np.float32), np.ones((2, 3)), r"origins: dtype float32, expected float64"),
        (np.zeros((2, 3)), np.ones((2, 6))[:, ::2], r"directions: array is not C-contiguous"),
        (np.zeros((2, 3)), np.array([[1, 0, 0], [0, np.nan, 1]], dtype=float), r"directions\[1, 1\]: not a finite number \(NaN\)"),
        (np.zeros((2, 3)), np.array([[1.0, 0, 0], [0, 0, 0]]), r"directions\[1\]: direction must be non-zero"),
        (np.zeros((2, 3)), np.ones((3, 3)), r"directions: expected shape \(2, 3\) to match origins"),
        ([["a", "b", "c"]], np.ones((1, 3)), r"origins: must be an array of numbers"),
    ],
)
def test_bad_ray_arrays(octant, origins, directions, match):
    with pytest.raises(ValueError, match=match):
        octant.raycasts(origins, directions)


def test_bad_path_arrays(floor):
    good = np.zeros((2, 2, 3))
    cases = [
        (lambda: floor.first_contacts(np.zeros((2, 3)), 1.0), r"paths: expected shape \(N, K, 3\), got \(2, 3\)"),
        (lambda: floor.first_contacts(np.zeros((2, 2, 2)), 1.0), r"paths: expected shape \(N, K, 3\), got \(2, 2, 2\)"),
        (lambda: floor.first_contacts(np.zeros((0, 2, 3)), 1.0), r"paths: empty array"),
        (lambda: floor.first_contacts(np.zeros((2, 1, 3)), 1.0), r"paths: K = 1 control points per path"),
        (lambda: floor.first_contacts(np.zeros((2, 2, 3), dtype=np.int64), 1.0), r"paths: dtype int64, expected float64"),
        (lambda: floor.first_contacts(np.zeros((2, 4, 3))[:, ::2], 1.0), r"paths: array is not C-contiguous"),
        (lambda: floor.first_contacts(np.full((2, 2, 3), np.inf), 1.0), r"paths\[0, 0, 0\]: not a finite number \(inf\)"),
        (lambda: floor.first_contacts(good, np.array([1.0, 0.0])), r"radii\[1\]: radius must be finite and > 0 \(got 0\)"),
        (lambda: floor.first_contacts(good, 1.0, np.array([[1.0, 1.0], [1.0, -2.0]])), r"weights\[1, 1\]: weight must be finite and > 0"),
        (lambda: floor.first_contacts(good, 1.0, np.ones((2, 3))), r"weights: expected shape \(N, 2\), got \(2, 3\)"),
        (lambda: floor.first_contacts_segments(np.zeros((2, 3)), np.zeros((3, 3)), 1.0), r"ends: expected shape \(2, 3\) to match starts"),
        (lambda: floor.first_contacts_parabolas(np.zeros((2, 3)), np.zeros((2, 3)), 1.0, duration=0.0), r"duration: must be finite and > 0"),
        (lambda: floor.first_contacts_parabolas(np.zeros((2, 3)), np.zeros((2, 3)), 1.0, 1.0, gravity=(0, -9.81)), r"gravity: expected 3 numbers"),
        (lambda: floor.first_contacts_parabolas(np.zeros((2, 3)), np.full((2, 3), np.nan), 1.0, 1.0), r"velocities\[0, 0\]: not a finite number"),
    ]
    for call, match in cases:
        with pytest.raises(ValueError, match=match):
            call()


def test_mesh_models_refuse_point_queries():
    m = bezclip.Model([TriangleMesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])])
    with pytest.raises(ValueError, match="closest_points: a model of triangle_mesh faces answers rays and first contacts only"):
        m.closest_points(np.zeros((1, 3)))
    with pytest.raises(ValueError, match=r"face 1 is a surface but face 0 is a triangle_mesh"):
        bezclip.Model([TriangleMesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]]), square()])
    curves3d = bezclip.Model([BezierCurve([[0, 0, 0], [1, 1, 1]])])
    with pytest.raises(ValueError, match="raycasts: rays meet curves in the plane only"):
        curves3d.raycasts(np.zeros((1, 3)), np.ones((1, 3)))


# ---------------------------------------------------------------- GIL


def test_the_gil_is_released_during_ray_and_contact_batches(gil_probe):
    teapot = bezclip.Model(bezclip.teapot())
    rng = np.random.default_rng(12)
    o = rng.uniform(-4, 4, (50000, 3)) + np.array([0.0, 0.0, 8.0])
    d = np.array([0.0, 0.0, 1.5]) - o
    gil_probe(lambda: teapot.raycasts(o, d, threads=1))
    # Dropped onto the lid and the body (hits, about 0.1 ms each): enough
    # of them for a batch of well over 50 ms.
    starts = np.column_stack([rng.uniform(-1.0, 1.0, (4000, 2)), np.full(4000, 6.0)])
    gil_probe(lambda: teapot.first_contacts_parabolas(starts, np.zeros((4000, 3)), 0.2, duration=1.5, threads=1))


# ---------------------------------------------------------------- curves in the plane


def test_rays_and_contacts_against_a_circular_arc_in_the_plane():
    # The quarter unit circle (rational quadratic) and the segment x = 3, y in [0, 2].
    arc = BezierCurve([[1, 0], [1, 1], [0, 1]], weights=[1, S, 1])
    wall = BezierCurve([[3.0, 0.0], [3.0, 2.0]])
    m = bezclip.Model([arc, wall], tolerance=1e-12)
    ang = np.linspace(0.1, np.pi / 2 - 0.1, 15)
    unit = np.stack([np.cos(ang), np.sin(ang)], 1)
    # From the origin outward: the arc at distance 1 (face 0), then the wall for rays that reach it.
    r = m.raycasts(np.zeros((15, 2)), unit * 2.0, all_hits=True)
    assert r.hit.all() and (r.face == 0).all()
    assert np.allclose(r.distance, 1.0, atol=1e-11, rtol=0) and np.allclose(r.point, unit, atol=1e-11)
    reach = np.abs(3.0 * np.tan(ang)) <= 2.0
    assert (np.diff(r.all.offsets) == 1 + reach).all()
    walls = r.all.face == 1
    assert np.allclose(r.all.distance[walls], 3.0 / np.cos(ang[reach]), atol=1e-10, rtol=0)
    # The unit normal is the circle's radial direction, up to the arc's orientation.
    assert np.allclose(np.abs(np.einsum("ij,ij->i", r.normal, unit)), 1.0, atol=1e-9)
    for i in range(0, 15, 4):
        one = bezclip.raycast(Ray([0.0, 0.0], unit[i] * 2.0), arc, tolerance=1e-12)
        assert one.distance == r.distance[i] and np.array_equal(one.at.param, r.param[i, :1])
    # A disk of radius 0.25 moving right along y = 0.5 from x = 1.5: it touches the wall when x = 2.75
    # (the arc is behind it); moving left from x = 2.5 it touches the arc when |c| = 1.25.
    c = m.first_contacts_segments(np.array([[1.5, 0.5], [2.5, 0.5]]), np.array([[4.5, 0.5], [-0.5, 0.5]]), 0.25)
    assert c.hit.all() and c.face.tolist() == [1, 0]
    x = np.sqrt(1.25**2 - 0.25)
    assert np.allclose(c.time, [(2.75 - 1.5) / 3.0, (2.5 - x) / 3.0], atol=1e-11, rtol=0)
    assert np.allclose(c.point[1], np.array([x, 0.5]) / 1.25, atol=1e-10)
    one = bezclip.first_contact(SweptSphere(0.25, BezierCurve([[1.5, 0.5], [4.5, 0.5]])), wall, tolerance=1e-12)
    assert one.time == c.time[0] and np.array_equal(one.center, c.center[0])
