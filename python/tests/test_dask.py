"""bezclip.dask on a real dask.distributed LocalCluster with 2 worker
processes: results identical to the single-machine call."""

import numpy as np
import pytest

import bezclip

da = pytest.importorskip("dask.array")
dd = pytest.importorskip("dask.dataframe")
distributed = pytest.importorskip("dask.distributed")
pd = pytest.importorskip("pandas")

import bezclip.dask as bzd  # noqa: E402


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


@pytest.fixture(scope="module")
def model():
    return bezclip.Model(bezclip.teapot())


@pytest.fixture(scope="module")
def points(model):
    return bezclip.noisy_points(model.faces, 500, sigma=0.03, seed=5)[0]


def test_dask_array_identical_to_one_machine(client, model, points):
    assert len(client.scheduler_info()["workers"]) == 2
    lazy = bzd.closest_points(model, da.from_array(points, chunks=(64, 3)))
    got = client.compute(list(lazy), sync=True)
    want = model.closest_points(points)
    for g, w in zip(got, want):
        assert g.dtype == w.dtype and np.array_equal(g, w)


def test_the_model_is_one_key_of_the_graph(model, points):
    # Every chunk task depends on one key holding the model: the scheduler
    # sends it to each worker once, not once per chunk.
    lazy = bzd.closest_points(model, da.from_array(points, chunks=(50, 3)))
    graph = dict(lazy[0].__dask_graph__())

    def holds_model(v):
        return isinstance(v, bezclip.Model) or isinstance(getattr(v, "value", None), bezclip.Model)

    assert sum(holds_model(v) for v in graph.values()) == 1
    assert lazy[0].numblocks == (10,)


def test_dask_dataframe_identical(client, model, points):
    df = dd.from_pandas(pd.DataFrame(points, columns=["x", "y", "z"]), npartitions=5)
    got = bzd.closest_points_dataframe(model, df).compute()
    want = model.closest_points(points)
    assert np.array_equal(got["distance"].to_numpy(), want.distance)
    assert np.array_equal(got["face"].to_numpy(), want.face)
    assert np.array_equal(got[["u", "v"]].to_numpy(), want.param)
    assert np.array_equal(got[["cx", "cy", "cz"]].to_numpy(), want.point)
    assert list(got.index) == list(range(len(points)))


def test_dask_spheres_identical(client, model, points):
    radii = np.linspace(0.01, 0.1, len(points))
    c, r = da.from_array(points, chunks=(100, 3)), da.from_array(radii, chunks=50)
    gaps = client.compute(list(bzd.sphere_gaps(model, c, r)), sync=True)
    want = model.sphere_gaps(points, radii)
    for g, w in zip(gaps, want):
        assert np.array_equal(g, w)
    touch = bzd.sphere_touches(model, c, 0.05).compute()
    assert np.array_equal(touch, model.sphere_touches(points, 0.05))


def test_dask_bad_input(model):
    with pytest.raises(ValueError, match=r"points: expected shape \(N, 3\)"):
        bzd.closest_points(model, da.zeros((4, 2)))
    with pytest.raises(ValueError, match="points: must be a dask array"):
        bzd.closest_points(model, np.zeros((4, 3)))


def test_dask_rays_identical_to_one_machine(client, model):
    rng = np.random.default_rng(21)
    o = rng.uniform(-4, 4, (300, 3)) + np.array([0.0, 0.0, 8.0])
    d = np.array([0.0, 0.0, 1.5]) - o + rng.uniform(-1, 1, (300, 3))
    d[::5] *= -1  # away from the teapot: misses
    lazy = bzd.raycasts(model, da.from_array(o, chunks=(64, 3)), da.from_array(d, chunks=(100, 3)))
    got = client.compute(list(lazy), sync=True)
    want = model.raycasts(o, d)
    assert want.hit.any() and not want.hit.all()
    for g, w in zip(got, want[:-1]):
        assert g.dtype == w.dtype and np.array_equal(g, w, equal_nan=True)


def test_dask_first_contacts_identical_to_one_machine(client, model):
    rng = np.random.default_rng(22)
    s = rng.uniform(-3, 3, (120, 3)) + np.array([0.0, 0.0, 5.0])
    v = rng.uniform(-1, 1, (120, 3))
    radii = rng.uniform(0.05, 0.3, 120)
    lazy = bzd.first_contacts_parabolas(model, da.from_array(s, chunks=(32, 3)), da.from_array(v, chunks=(32, 3)), da.from_array(radii, chunks=50), 1.5)
    got = client.compute(list(lazy), sync=True)
    want = model.first_contacts_parabolas(s, v, radii, 1.5)
    assert want.hit.any() and not want.hit.all()
    for g, w in zip(got, want):
        assert g.dtype == w.dtype and np.array_equal(g, w, equal_nan=True)
    paths = np.stack([s, s + 4 * v - np.array([0.0, 0.0, 6.0])], axis=1)
    lazy = bzd.first_contacts(model, da.from_array(paths, chunks=(40, 2, 3)), 0.2)
    got = client.compute(list(lazy), sync=True)
    want = model.first_contacts(paths, 0.2)
    for g, w in zip(got, want):
        assert g.dtype == w.dtype and np.array_equal(g, w, equal_nan=True)


def test_dask_ray_and_path_bad_input(model):
    o = da.zeros((10, 3), chunks=5)
    with pytest.raises(ValueError, match=r"directions: expected shape \(10, 3\) to match origins"):
        bzd.raycasts(model, o, da.ones((9, 3), chunks=5))
    with pytest.raises(ValueError, match=r"paths: expected shape \(N, K, 3\)"):
        bzd.first_contacts(model, o, 0.1)
