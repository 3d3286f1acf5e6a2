"""Benchmark: closest points of many points to a many-patch model.

    python bench/python/closest_points.py [--points 20000] [--trimesh-points 300] [--grid 64] [--dask]

Prints markdown tables (the figures in BENCHMARKS.md come from this script):
1. bezclip on the Utah teapot (32 bicubic patches), 1 and 2 threads,
   points/s; the same points' distances against trimesh's
   ``proximity.closest_point`` on a fine tessellation of the same patches
   (grid x grid cells per patch, two triangles each): its speed and its error
   (|d_trimesh - d_bezclip|, bezclip being exact to its tolerance);
2. points/s against the number of patches (bicubic NURBS height fields of
   4x4 ... 32x32 knot spans);
3. with --dask, points/s on a LocalCluster of 1 and 2 worker processes.
Points are the bundled scanned-like cloud: on the patches plus Gaussian
noise (sigma 0.01).
"""

import argparse
import os
import platform
import time

import numpy as np

import bezclip
from bezclip import mesh as bm


def rate(f, n):
    t = time.perf_counter()
    out = f()
    return out, n / (time.perf_counter() - t)


def wavy(spans):
    n = spans + 3
    g = np.linspace(0, 2 * np.pi, n)
    x, y = np.meshgrid(g, g, indexing="ij")
    pts = np.stack([x, y, 0.3 * np.sin(x) * np.cos(y)], axis=-1)
    knots = np.concatenate([[0.0] * 3, np.linspace(0, 1, spans + 1), [1.0] * 3])
    return bezclip.Model([bezclip.NurbsSurface(3, 3, knots, knots, pts)])


def occ_projector(model):
    """min over the patches of OpenCASCADE's projection of a point (its
    extrema, edges of the patch included through the projection's minimum
    and the patch corners)."""
    from OCP.Geom import Geom_BezierSurface
    from OCP.GeomAPI import GeomAPI_ProjectPointOnSurf
    from OCP.gp import gp_Pnt

    try:
        from OCP.collections import Array2_gp_Pnt
    except ImportError:
        from OCP.TColgp import TColgp_Array2OfPnt as Array2_gp_Pnt
    surfs = []
    for f in model.faces:
        p = f.points
        arr = Array2_gp_Pnt(1, p.shape[0], 1, p.shape[1])
        for i in range(p.shape[0]):
            for j in range(p.shape[1]):
                arr.SetValue(i + 1, j + 1, gp_Pnt(*p[i, j]))
        surfs.append((Geom_BezierSurface(arr), p[[0, 0, -1, -1], [0, -1, 0, -1]]))

    def project(q):
        best = np.inf
        for s, corners in surfs:
            best = min(best, np.linalg.norm(corners - q, axis=1).min())
            pr = GeomAPI_ProjectPointOnSurf(gp_Pnt(*q), s)
            if pr.NbPoints() > 0:
                best = min(best, pr.LowerDistance())
        return best

    return project


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--points", type=int, default=20000)
    ap.add_argument("--trimesh-points", type=int, default=300)
    ap.add_argument("--grid", type=int, default=64)
    ap.add_argument("--dask", action="store_true")
    a = ap.parse_args()
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, bezclip {bezclip.__version__}")

    model = bezclip.Model(bezclip.teapot())
    pts = bezclip.noisy_points(model.faces, a.points, 0.01, seed=1)[0]
    model.closest_points(pts[:100])  # warm
    r1, s1 = rate(lambda: model.closest_points(pts, threads=1), len(pts))
    r2, s2 = rate(lambda: model.closest_points(pts, threads=2), len(pts))
    assert all(np.array_equal(x, y) for x, y in zip(r1, r2))
    print()
    print("| method | points | points/s | error vs bezclip (max / median) |")
    print("|---|---:|---:|---|")
    print(f"| bezclip, 1 thread | {a.points} | {s1:,.0f} | (exact to {model.tolerance:.1e}) |")
    print(f"| bezclip, 2 threads | {a.points} | {s2:,.0f} | (exact to {model.tolerance:.1e}) |")
    try:
        import trimesh
    except ImportError:
        trimesh = None
    if trimesh is not None:
        tm = bm.to_trimesh(bm.tessellate(model.faces, a.grid))
        sub = pts[: a.trimesh_points]
        trimesh.proximity.closest_point(tm, sub[:5])  # builds the tree
        (_, dt, _), st = rate(lambda: trimesh.proximity.closest_point(tm, sub), len(sub))
        err = np.abs(dt - r1.distance[: len(sub)])
        print(f"| trimesh closest_point, {a.grid}x{a.grid} per patch ({len(tm.faces):,} triangles) | {len(sub)} | {st:,.0f} | {err.max():.1e} / {np.median(err):.1e} |")

    try:
        occ = occ_projector(model)
    except ImportError:
        occ = None
    if occ is not None:
        sub = pts[: a.trimesh_points]
        dists, so = rate(lambda: np.array([occ(q) for q in sub]), len(sub))
        err = np.abs(dists - r1.distance[: len(sub)])
        print(f"| OpenCASCADE GeomAPI_ProjectPointOnSurf, each of the 32 patches (cadquery-ocp) | {len(sub)} | {so:,.0f} | {err.max():.1e} / {np.median(err):.1e} |")

    print()
    print("| model | patches | points | points/s (2 threads) |")
    print("|---|---:|---:|---:|")
    print(f"| teapot | 32 | {a.points} | {s2:,.0f} |")
    for spans in (4, 8, 16, 32):
        m = wavy(spans)
        n = max(200, a.points // (spans * 2))
        rng = np.random.default_rng(spans)
        x, y = rng.uniform(0.3, 2 * np.pi - 0.3, (2, n))
        p = np.ascontiguousarray(np.stack([x, y, 0.3 * np.sin(x) * np.cos(y) + rng.normal(0, 0.01, n)], 1))
        _, s = rate(lambda: m.closest_points(p, threads=2), n)
        print(f"| NURBS height field {spans}x{spans} spans | {spans * spans} | {n} | {s:,.0f} |")

    if a.dask:
        import dask.array as da
        from dask.distributed import Client, LocalCluster

        import bezclip.dask as bzd

        print()
        print("| dask workers (processes, 1 thread each) | points | points/s |")
        print("|---:|---:|---:|")
        for w in (1, 2):
            with LocalCluster(n_workers=w, threads_per_worker=1, processes=True, dashboard_address=None) as cl, Client(cl) as c:
                x = da.from_array(pts, chunks=(max(1, a.points // 8), 3))
                c.compute(bzd.closest_points(model, x[:16])[0], sync=True)  # warm: ship the model
                (d,), s = rate(lambda: c.compute([bzd.closest_points(model, x)[0]], sync=True), a.points)
                assert np.array_equal(d, r1.distance)
                print(f"| {w} | {a.points} | {s:,.0f} |")


if __name__ == "__main__":
    main()
