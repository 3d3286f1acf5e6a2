"""The batch calls of :class:`bezclip.Model` mapped over dask arrays and
dataframes.

The model enters the graph once, as one delayed object: every chunk task
depends on that key, so the scheduler sends the model to each worker once
(dask.distributed keeps it in the worker's memory for all its chunks) and
never once per chunk. Points travel in their chunks; each chunk is answered
by ``Model.closest_points`` (or the sphere calls) on the worker, with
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

__all__ = ["closest_points", "closest_points_dataframe", "sphere_gaps", "sphere_touches"]


def _delayed_model(model: Model):
    import dask

    if not isinstance(model, Model):
        raise ValueError(f"model: must be a bezclip.Model (got {type(model).__name__})")
    # pure: the key is a hash of the model, so repeated calls share it.
    return dask.delayed(model, pure=True)


def _closest_block(block: np.ndarray, model: Model, threads: int) -> np.ndarray:
    """(n, 4 + dim) float64: distance, face, u, v, point."""
    if block.shape[0] == 0:
        return np.empty((0, 4 + model.dim))
    r = model.closest_points(np.ascontiguousarray(block, dtype=np.float64), threads)
    return np.column_stack([r.distance, r.face.astype(np.float64), r.param, r.point])


def _rows(points, dim: int, name: str):
    import dask.array as da

    if not isinstance(points, da.Array):
        raise ValueError(f"{name}: must be a dask array (got {type(points).__name__})")
    if points.ndim != 2 or points.shape[1] != dim:
        raise ValueError(f"{name}: expected shape (N, {dim}), got {points.shape}")
    if points.dtype != np.float64:
        raise ValueError(f"{name}: dtype {points.dtype}, expected float64 (use {name}.astype(numpy.float64))")
    # Whole rows per chunk.
    return points.rechunk({1: dim})


def closest_points(model: Model, points, threads: int = 1) -> Tuple:
    """Closest points of the dask array ``points`` (N, dim) to ``model``:
    lazy dask arrays (distance (N,), face (N,) int64, param (N, 2), point
    (N, dim)), chunked as ``points`` along N."""
    import dask
    import dask.array as da

    dim = model.dim
    pts = _rows(points, dim, "points")
    m = _delayed_model(model)
    blocks = pts.to_delayed().ravel()
    width = 4 + dim
    parts = [
        da.from_delayed(dask.delayed(_closest_block, pure=True)(b, m, threads), shape=(n, width), dtype=np.float64)
        for b, n in zip(blocks, pts.chunks[0])
    ]
    out = da.concatenate(parts, axis=0)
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


def _balls(model: Model, centers, radii):
    import dask.array as da

    c = _rows(centers, model.dim, "centers")
    if np.isscalar(radii):
        r = da.full((c.shape[0],), float(radii), chunks=(c.chunks[0],))  # type: ignore[arg-type]
    else:
        if not isinstance(radii, da.Array) or radii.ndim != 1 or radii.shape[0] != c.shape[0]:
            raise ValueError(f"radii: expected a dask array of shape ({c.shape[0]},) or a number")
        r = radii.astype(np.float64).rechunk((c.chunks[0],))
    return c, r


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
    import dask
    import dask.array as da

    c, r = _balls(model, centers, radii)
    m = _delayed_model(model)
    width = 3 + model.dim
    parts = [
        da.from_delayed(dask.delayed(_gap_block, pure=True)(cb, rb, m, threads), shape=(n, width), dtype=np.float64)
        for cb, rb, n in zip(c.to_delayed().ravel(), r.to_delayed().ravel(), c.chunks[0])
    ]
    out = da.concatenate(parts, axis=0)
    return out[:, 0], out[:, 1], out[:, 2].astype(np.int64), out[:, 3:]


def sphere_touches(model: Model, centers, radii, threads: int = 1):
    """Contact tests of N balls: a lazy bool dask array (N,)."""
    import dask
    import dask.array as da

    c, r = _balls(model, centers, radii)
    m = _delayed_model(model)
    parts = [
        da.from_delayed(dask.delayed(_touch_block, pure=True)(cb, rb, m, threads), shape=(n,), dtype=bool)
        for cb, rb, n in zip(c.to_delayed().ravel(), r.to_delayed().ravel(), c.chunks[0])
    ]
    return da.concatenate(parts, axis=0)
