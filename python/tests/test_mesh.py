"""Triangle meshes through trimesh: STL, OBJ and PLY files the test writes."""

import numpy as np
import pytest

import bezclip

trimesh = pytest.importorskip("trimesh")

from bezclip import mesh as bm  # noqa: E402


@pytest.mark.parametrize("suffix", ["stl", "obj", "ply"])
def test_round_trip(tmp_path, suffix):
    box = trimesh.creation.box(extents=(1.0, 2.0, 3.0))
    path = tmp_path / f"box.{suffix}"
    box.export(path)
    m = bm.load_mesh(str(path))
    assert isinstance(m, bezclip.TriangleMesh)
    assert m.triangles.shape == (12, 3)
    assert np.allclose(np.sort(np.unique(m.vertices.round(12), axis=0), axis=0), np.sort(np.unique(box.vertices, axis=0), axis=0))
    # Written back by bezclip and read again: the same triangles in space.
    out = tmp_path / f"again.{suffix}"
    bm.save_mesh(m, str(out))
    m2 = bm.load_mesh(str(out))
    tri = lambda mm: np.sort(mm.vertices[mm.triangles].reshape(-1, 9).round(9), axis=0)  # noqa: E731
    assert np.array_equal(tri(m), tri(m2))
    assert bezclip.shape_from_dict(m.to_dict()) == m


def test_tessellation_lies_on_the_patches():
    faces = bezclip.teapot().surfaces()[:4]
    t = bm.tessellate(faces, 8)
    assert t.triangles.shape == (4 * 2 * 64, 3)
    model = bezclip.Model(faces)
    r = model.closest_points(np.ascontiguousarray(t.vertices))
    assert np.all(r.distance <= 10 * model.tolerance)
