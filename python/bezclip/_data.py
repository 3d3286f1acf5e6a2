"""Bundled real data: the Utah teapot, and scanned-like point clouds."""

from __future__ import annotations

from pathlib import Path
from typing import Optional, Tuple

import numpy as np

from ._shapes import BezierSurface, NurbsSurface


def teapot_path() -> Path:
    """The teapot document: Newell's 32 bicubic patches (control points as
    three.js ships them, TeapotGeometry.js), shapes ``rim_00`` ... ``bottom_31``."""
    return Path(__file__).with_name("data") / "teapot.json"


def teapot():
    """The teapot as a :class:`bezclip.Document`."""
    from ._queries import load

    return load(teapot_path())


def _eval_bezier(points: np.ndarray, weights: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """S(u, v) of a rational Bézier patch at many (u, v) (de Casteljau in
    homogeneous coordinates; an independent evaluation in numpy)."""
    from math import comb

    m, n = points.shape[0] - 1, points.shape[1] - 1
    bu = np.stack([comb(m, i) * u**i * (1 - u) ** (m - i) for i in range(m + 1)], axis=1)
    bv = np.stack([comb(n, j) * v**j * (1 - v) ** (n - j) for j in range(n + 1)], axis=1)
    hw = np.einsum("ki,kj,ij->k", bu, bv, weights)
    hx = np.einsum("ki,kj,ij,ijc->kc", bu, bv, weights, points)
    return hx / hw[:, None]


def noisy_points(surfaces, n: int, sigma: float = 0.0, seed: int = 0) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A scanned-like cloud of ``n`` points on Bézier ``surfaces``: a random
    patch, random (u, v), the point S(u, v) plus Gaussian noise of standard
    deviation ``sigma`` along every axis. Returns (points (n, 3), patch
    index (n,), uv (n, 2), the exact surface points (n, 3))."""
    rng = np.random.default_rng(seed)
    surfaces = list(surfaces)
    for s in surfaces:
        if not isinstance(s, BezierSurface):
            raise ValueError(f"noisy_points: only Bézier patches (got {type(s).__name__})")
    k = rng.integers(0, len(surfaces), n)
    uv = rng.random((n, 2))
    exact = np.empty((n, 3))
    for i, s in enumerate(surfaces):
        sel = k == i
        if sel.any():
            exact[sel] = _eval_bezier(s.points, s.weights, uv[sel, 0], uv[sel, 1])
    pts = exact + rng.normal(0.0, sigma, (n, 3)) if sigma > 0 else exact.copy()
    return np.ascontiguousarray(pts), k.astype(np.int64), uv, exact


__all__ = ["teapot", "teapot_path", "noisy_points", "NurbsSurface"]
