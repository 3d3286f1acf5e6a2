"""Triangle meshes in and out through trimesh (STL, OBJ, PLY, ...), and
tessellations of Bézier patches (for comparisons with mesh tools).

Needs ``trimesh`` (``pip install bezclip[mesh]``).
"""

from __future__ import annotations

from typing import Sequence, Union

import numpy as np

from ._data import _eval_bezier
from ._shapes import BezierSurface, TriangleMesh

__all__ = ["load_mesh", "save_mesh", "from_trimesh", "to_trimesh", "tessellate"]


def from_trimesh(mesh) -> TriangleMesh:
    """A :class:`bezclip.TriangleMesh` of a ``trimesh.Trimesh`` (a
    ``trimesh.Scene`` is concatenated)."""
    import trimesh

    if isinstance(mesh, trimesh.Scene):
        mesh = mesh.dump(concatenate=True)
    if not isinstance(mesh, trimesh.Trimesh):
        raise ValueError(f"mesh: expected a trimesh.Trimesh (got {type(mesh).__name__})")
    return TriangleMesh(np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces, dtype=np.int64))


def to_trimesh(mesh: TriangleMesh):
    """The ``trimesh.Trimesh`` of a :class:`bezclip.TriangleMesh` (vertices kept as they are)."""
    import trimesh

    return trimesh.Trimesh(vertices=mesh.vertices, faces=mesh.triangles, process=False)


def load_mesh(path: str, file_type: Union[str, None] = None) -> TriangleMesh:
    """Reads an STL, OBJ, PLY (or any format trimesh reads) file as a
    :class:`bezclip.TriangleMesh`. STL stores no shared vertices; trimesh
    merges equal ones on reading."""
    import trimesh

    return from_trimesh(trimesh.load(path, file_type=file_type, force="mesh"))


def save_mesh(mesh: TriangleMesh, path: str, file_type: Union[str, None] = None) -> None:
    """Writes a :class:`bezclip.TriangleMesh` through trimesh (format from the suffix)."""
    to_trimesh(mesh).export(path, file_type=file_type)


def tessellate(surfaces: Sequence[BezierSurface], n: int) -> TriangleMesh:
    """An n × n grid of (u, v) per patch, two triangles per cell."""
    if n < 1:
        raise ValueError(f"n: must be >= 1 (got {n})")
    g = np.linspace(0.0, 1.0, n + 1)
    uu, vv = np.meshgrid(g, g, indexing="ij")
    verts, tris = [], []
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    a = (i * (n + 1) + j).ravel()
    cell = np.stack([np.stack([a, a + n + 1, a + n + 2], 1), np.stack([a, a + n + 2, a + 1], 1)], 1).reshape(-1, 3)
    for k, s in enumerate(surfaces):
        if not isinstance(s, BezierSurface):
            raise ValueError(f"surfaces[{k}]: only Bézier patches (got {type(s).__name__})")
        verts.append(_eval_bezier(s.points, s.weights, uu.ravel(), vv.ravel()))
        tris.append(cell + k * (n + 1) ** 2)
    return TriangleMesh(np.concatenate(verts), np.concatenate(tris))
