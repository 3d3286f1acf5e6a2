"""Independent references for the Python tests: Bernstein evaluation with
derivatives in numpy, dense sampling, and Newton polishing. Nothing here
calls bezclip."""

from math import comb

import numpy as np


def bernstein(n, t, d=0):
    """B_{i,n}(t) (d = 0) or its d-th derivative, shape (len(t), n + 1)."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    out = np.zeros((t.size, n + 1))
    if d > n:
        return out
    # d-th derivative of B_{i,n} = n!/(n-d)! * sum_k (-1)^(d-k) C(d,k) B_{i-k,n-d}
    fall = 1.0
    for r in range(d):
        fall *= n - r
    m = n - d
    base = np.stack([comb(m, i) * t**i * (1 - t) ** (m - i) for i in range(m + 1)], axis=1)
    for k in range(d + 1):
        c = fall * (-1) ** (d - k) * comb(d, k)
        out[:, k : k + m + 1] += c * base
    return out


def curve_eval(points, t, weights=None, d=0):
    """Polynomial curve derivatives only for weights None; rational value for d = 0."""
    p = np.asarray(points, dtype=float)
    n = p.shape[0] - 1
    if weights is None:
        return bernstein(n, t, d) @ p
    assert d == 0
    w = np.asarray(weights, dtype=float)
    b = bernstein(n, t)
    return (b @ (p * w[:, None])) / (b @ w)[:, None]


def patch_eval(points, u, v, du=0, dv=0):
    """Derivatives of a polynomial patch (points (m+1, n+1, 3)) at arrays u, v."""
    p = np.asarray(points, dtype=float)
    bu = bernstein(p.shape[0] - 1, u, du)
    bv = bernstein(p.shape[1] - 1, v, dv)
    return np.einsum("ki,kj,ijc->kc", bu, bv, p)


def polish_curve(points, q, t0, iters=60):
    """Newton on f(t) = P'(t)·(P(t) - q), clamped to [0, 1]."""
    t = float(t0)
    for _ in range(iters):
        p0, p1, p2 = (curve_eval(points, [t], d=k)[0] for k in range(3))
        f = p1 @ (p0 - q)
        df = p2 @ (p0 - q) + p1 @ p1
        if df <= 0:
            break
        t = min(1.0, max(0.0, t - f / df))
    return t, float(np.linalg.norm(curve_eval(points, [t])[0] - q))


def curve_distance(points, q, samples=4001):
    """Global min of |P(t) - q|: dense samples, the best few polished, ends included."""
    q = np.asarray(q, dtype=float)
    ts = np.linspace(0, 1, samples)
    d = np.linalg.norm(curve_eval(points, ts) - q, axis=1)
    best = min((polish_curve(points, q, ts[i]) for i in np.argsort(d)[:6]), key=lambda r: r[1])
    return best


def polish_patch(points, q, u, v, iters=80):
    """Projected Newton on the gradient of |S(u, v) - q|² / 2 over [0, 1]²."""
    x = np.array([u, v], dtype=float)
    for _ in range(iters):
        uu, vv = [x[0]], [x[1]]
        s = patch_eval(points, uu, vv)[0] - q
        su, sv = patch_eval(points, uu, vv, 1, 0)[0], patch_eval(points, uu, vv, 0, 1)[0]
        suu, suv, svv = patch_eval(points, uu, vv, 2, 0)[0], patch_eval(points, uu, vv, 1, 1)[0], patch_eval(points, uu, vv, 0, 2)[0]
        g = np.array([su @ s, sv @ s])
        h = np.array([[su @ su + suu @ s, su @ sv + suv @ s], [su @ sv + suv @ s, sv @ sv + svv @ s]])
        # Coordinates pinned at a bound with the gradient pushing outward stay fixed.
        free = [k for k in range(2) if not ((x[k] <= 0 and g[k] > 0) or (x[k] >= 1 and g[k] < 0))]
        if not free:
            break
        step = np.zeros(2)
        hf = h[np.ix_(free, free)]
        try:
            if np.all(np.linalg.eigvalsh(hf) > 0):
                step[free] = np.linalg.solve(hf, g[free])
            else:
                step[free] = g[free] / max(np.abs(hf).max(), 1e-12)
        except np.linalg.LinAlgError:
            break
        x = np.clip(x - step, 0.0, 1.0)
    return x, float(np.linalg.norm(patch_eval(points, [x[0]], [x[1]])[0] - q))


def model_distance(patches, q, grid=60, seeds=6):
    """Global min over polynomial patches of |S - q|: a grid on each patch,
    the best seeds polished. Returns (distance, patch, (u, v))."""
    q = np.asarray(q, dtype=float)
    g = np.linspace(0, 1, grid)
    uu, vv = [a.ravel() for a in np.meshgrid(g, g, indexing="ij")]
    cands = []
    for k, p in enumerate(patches):
        d = np.linalg.norm(patch_eval(p, uu, vv) - q, axis=1)
        for i in np.argsort(d)[:2]:
            cands.append((d[i], k, uu[i], vv[i]))
    cands.sort(key=lambda c: c[0])
    best = None
    for _, k, u, v in cands[:seeds]:
        x, d = polish_patch(patches[k], q, u, v)
        if best is None or d < best[0]:
            best = (d, k, tuple(x))
    return best
