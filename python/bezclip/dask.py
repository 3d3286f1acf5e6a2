"""The batch calls of :class:`bezclip.Model` mapped over dask arrays and
dataframes.

The model enters the graph once, as one delayed object: every chunk task
depends on that key, so the scheduler sends the model to each worker once
(dask.distributed keeps it in the worker's memory for all its chunks) and
never once per chunk. Points travel in their chunks; each chunk is answered
by ``Model.closest_points`` (or the sphere, ray and first-contact calls)
on the worker, with
``threads`` threads (default 1: one per dask worker thread). The results are
identical to the single-machine call, item for item: the same kernel on the
same numbers.

Needs ``dask[array]`` (and ``dask[dataframe]`` for dataframes); works with any
scheduler, e.g. a ``dask.distributed.Client``.
"""

from __future__ import annotations

from typing import Sequence, Tuple

import numpy as np

from ._queries import Model

__all__ = [
    "closest_points",
    "closest_points_dataframe",
    "first_contacts",
    "first_contacts_parabolas",
    "raycasts",
    "sphere_gaps",
    "sphere_touches",
]


def _delayed_model(model: Model):
    import dask

    if not isinstance(model, Model):
        raise ValueError(f"model: must be a bezclip.Model (got {type(model).__name__})")
    # pure: the key is a hash of the model, so repeated calls share it.
    return dask.delayed(model, pure=True)


def _chunked(block, arrays, args: Tuple, width: Tuple, dtype):
    """``block(*row_blocks, *args)`` for each row chunk of ``arrays`` (dask
    arrays with the same row chunks), as one lazy dask array of shape (N,
    *width)."""
    import dask
    import dask.array as da

    parts = [
        da.from_delayed(dask.delayed(block, pure=True)(*blocks, *args), shape=(n, *width), dtype=dtype)
        for *blocks, n in zip(*(a.to_delayed().ravel() for a in arrays), arrays[0].chunks[0])
    ]
    return da.concatenate(parts, axis=0)


def _closest_block(block: np.ndarray, model: Model, threads: int) -> np.ndarray:
    """(n, 4 + dim) float64: distance, face, u, v, point."""
    if block.shape[0] == 0:
        return np.empty((0, 4 + model.dim))
    r = model.closest_points(np.ascontiguousarray(block, dtype=np.float64), threads)
    return np.column_stack([r.distance, r.face.astype(np.float64), r.param, r.point])


def _float_array(a, name: str, shape: str, ndim: int, dim: int):
    """Checks that ``a`` is a float64 dask array of ``ndim`` axes, the last
    of length ``dim`` (``shape`` names them in the message)."""
    import dask.array as da

    if not isinstance(a, da.Array):
        raise ValueError(f"{name}: must be a dask array (got {type(a).__name__})")
    if a.ndim != ndim or a.shape[-1] != dim:
        raise ValueError(f"{name}: expected shape {shape}, got {a.shape}")
    if a.dtype != np.float64:
        raise ValueError(f"{name}: dtype {a.dtype}, expected float64 (use {name}.astype(numpy.float64))")


def _rows(points, dim: int, name: str):
    _float_array(points, name, f"(N, {dim})", 2, dim)
    # Whole rows per chunk.
    return points.rechunk({1: dim})


def closest_points(model: Model, points, threads: int = 1) -> Tuple:
    """Closest points of the dask array ``points`` (N, dim) to ``model``:
    lazy dask arrays (distance (N,), face (N,) int64, param (N, 2), point
    (N, dim)), chunked as ``points`` along N."""
    dim = model.dim
    pts = _rows(points, dim, "points")
    m = _delayed_model(model)
    out = _chunked(_closest_block, (pts,), (m, threads), (4 + dim,), np.float64)
    return out[:, 0], out[:, 1].astype(np.int64), out[:, 2:4], out[:, 4:]


def closest_points_dataframe(model: Model, df, columns: Sequence[str] = ("x", "y", "z"), threads: int = 1):
    """The closest points of the rows of a dask dataframe (point coordinates
    in ``columns``): a dask dataframe with the same index and the columns
    ``distance``, ``face``, ``u``, ``v``, ``cx``, ``cy`` (, ``cz``)."""
    import dask
    import dask.dataframe as dd
    import pandas as pd

    columns = list(columns)
    if len(columns) != model.dim:
        raise ValueError(f"columns: expected {model.dim} column names, got {columns}")
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise ValueError(f"columns: not in the dataframe: {missing}")
    names = ["distance", "face", "u", "v"] + ["cx", "cy", "cz"][: model.dim]
    meta = pd.DataFrame({n: pd.Series([], dtype=np.int64 if n == "face" else np.float64) for n in names})
    m = _delayed_model(model)

    def part(pdf, model):
        block = pdf[columns].to_numpy(dtype=np.float64)
        r = _closest_block(block, model, threads)
        out = pd.DataFrame(r, columns=names, index=pdf.index)
        return out.astype({"face": np.int64})

    parts = [dask.delayed(part, pure=True)(p, m) for p in df[columns].to_delayed()]
    return dd.from_delayed(parts, meta=meta, divisions=df.divisions if df.known_divisions else None)


def _radii(radii, rows):
    """``radii`` (a number, or a dask array (N,)) chunked as the dask array
    ``rows`` along N."""
    import dask.array as da

    if np.isscalar(radii):
        return da.full((rows.shape[0],), float(radii), chunks=(rows.chunks[0],))  # type: ignore[arg-type]
    if not isinstance(radii, da.Array) or radii.ndim != 1 or radii.shape[0] != rows.shape[0]:
        raise ValueError(f"radii: expected a dask array of shape ({rows.shape[0]},) or a number")
    return radii.astype(np.float64).rechunk((rows.chunks[0],))


def _balls(model: Model, centers, radii):
    c = _rows(centers, model.dim, "centers")
    return c, _radii(radii, c)


def _gap_block(c: np.ndarray, r: np.ndarray, model: Model, threads: int) -> np.ndarray:
    if c.shape[0] == 0:
        return np.empty((0, 3 + model.dim))
    g = model.sphere_gaps(np.ascontiguousarray(c), np.ascontiguousarray(r), threads)
    return np.column_stack([g.distance, g.signed_distance, g.face.astype(np.float64), g.point])


def _touch_block(c: np.ndarray, r: np.ndarray, model: Model, threads: int) -> np.ndarray:
    if c.shape[0] == 0:
        return np.empty((0,), dtype=bool)
    return model.sphere_touches(np.ascontiguousarray(c), np.ascontiguousarray(r), threads)


def sphere_gaps(model: Model, centers, radii, threads: int = 1) -> Tuple:
    """Gaps of N balls (dask ``centers`` (N, dim), ``radii`` (N,) or a number):
    lazy (distance, signed_distance, face, point)."""
    c, r = _balls(model, centers, radii)
    m = _delayed_model(model)
    out = _chunked(_gap_block, (c, r), (m, threads), (3 + model.dim,), np.float64)
    return out[:, 0], out[:, 1], out[:, 2].astype(np.int64), out[:, 3:]


def sphere_touches(model: Model, centers, radii, threads: int = 1):
    """Contact tests of N balls: a lazy bool dask array (N,)."""
    c, r = _balls(model, centers, radii)
    m = _delayed_model(model)
    return _chunked(_touch_block, (c, r), (m, threads), (), bool)


def _paired(a, b, dim: int, names: Tuple[str, str]):
    """Two (N, dim) dask arrays with the same row chunks."""
    x = _rows(a, dim, names[0])
    y = _rows(b, dim, names[1])
    if y.shape[0] != x.shape[0]:
        raise ValueError(f"{names[1]}: expected shape ({x.shape[0]}, {dim}) to match {names[0]}, got {y.shape}")
    return x, y.rechunk((x.chunks[0], (dim,)))


def _ray_block(o: np.ndarray, d: np.ndarray, model: Model, threads: int) -> np.ndarray:
    """(n, 6 + 2 dim) float64: hit, distance, face, u, v, point, normal, tangent."""
    if o.shape[0] == 0:
        return np.empty((0, 6 + 2 * model.dim))
    r = model.raycasts(np.ascontiguousarray(o), np.ascontiguousarray(d), False, threads)
    return np.column_stack([r.hit, r.distance, r.face.astype(np.float64), r.param, r.point, r.normal, r.tangent]).astype(np.float64)


def raycasts(model: Model, origins, directions, threads: int = 1) -> Tuple:
    """First hits of N rays (dask ``origins``, ``directions`` (N, dim)): lazy
    (hit, distance, face, param, point, normal, tangent), as
    :class:`bezclip.RayHits` without ``all``."""
    dim = model.dim
    o, d = _paired(origins, directions, dim, ("origins", "directions"))
    m = _delayed_model(model)
    out = _chunked(_ray_block, (o, d), (m, threads), (6 + 2 * dim,), np.float64)
    return (*_hit_columns(out, dim), out[:, 5 + 2 * dim].astype(bool))


def _hit_columns(out, dim: int) -> Tuple:
    """The leading columns of a ray or contact block: hit, distance or time,
    face, param and two dim-wide vectors (point and normal, or point and
    center)."""
    return (
        out[:, 0].astype(bool),
        out[:, 1],
        out[:, 2].astype(np.int64),
        out[:, 3:5],
        out[:, 5 : 5 + dim],
        out[:, 5 + dim : 5 + 2 * dim],
    )


def _contact_columns(c, dim: int) -> np.ndarray:
    return np.column_stack([c.hit, c.time, c.face.astype(np.float64), c.param, c.point, c.center, c.normal, c.clearance]).astype(np.float64)


def _contacts_out(out, dim: int) -> Tuple:
    return (*_hit_columns(out, dim), out[:, 5 + 2 * dim : 5 + 3 * dim], out[:, 5 + 3 * dim])


def _parabola_block(s: np.ndarray, v: np.ndarray, r: np.ndarray, model: Model, duration: float, gravity, threads: int) -> np.ndarray:
    dim = model.dim
    if s.shape[0] == 0:
        return np.empty((0, 6 + 3 * dim))
    c = model.first_contacts_parabolas(np.ascontiguousarray(s), np.ascontiguousarray(v), np.ascontiguousarray(r), duration, gravity, threads)
    return _contact_columns(c, dim)


def first_contacts_parabolas(model: Model, starts, velocities, radii, duration: float, gravity=None, threads: int = 1) -> Tuple:
    """First contacts of N thrown balls (dask ``starts``, ``velocities`` (N,
    dim), ``radii`` (N,) or a number), as :meth:`bezclip.Model.first_contacts_parabolas`:
    lazy (hit, time, face, param, point, center, normal, clearance)."""
    dim = model.dim
    s, v = _paired(starts, velocities, dim, ("starts", "velocities"))
    _, r = _balls(model, s, radii)
    m = _delayed_model(model)
    return _contacts_out(_chunked(_parabola_block, (s, v, r), (m, duration, gravity, threads), (6 + 3 * dim,), np.float64), dim)


def _paths_block(p: np.ndarray, r: np.ndarray, model: Model, threads: int) -> np.ndarray:
    if p.shape[0] == 0:
        return np.empty((0, 6 + 3 * model.dim))
    return _contact_columns(model.first_contacts(np.ascontiguousarray(p), np.ascontiguousarray(r), None, threads), model.dim)


def first_contacts(model: Model, paths, radii, threads: int = 1) -> Tuple:
    """First contacts of N balls on Bézier paths (dask ``paths`` (N, K,
    dim), ``radii`` (N,) or a number), as :meth:`bezclip.Model.first_contacts`
    (polynomial paths): lazy (hit, time, face, param, point, center, normal,
    clearance)."""
    dim = model.dim
    _float_array(paths, "paths", f"(N, K, {dim})", 3, dim)
    p = paths.rechunk({1: paths.shape[1], 2: dim})
    r = _radii(radii, p)
    m = _delayed_model(model)
    return _contacts_out(_chunked(_paths_block, (p, r), (m, threads), (6 + 3 * dim,), np.float64), dim)
