"""Worked example: scanned points against a model of many patches, with a
histogram of the distances.

    python examples/python/teapot_scan.py                       # 20,000 points, the teapot
    python examples/python/teapot_scan.py --model wavy          # a 1,024-patch bicubic NURBS surface
    python examples/python/teapot_scan.py --model wavy --points 10000000 --dask 2 --chunk 200000

The teapot is Newell's 32 bicubic patches (bundled); its scan is sampled on
the patches (random patch, random (u, v)) plus Gaussian noise of --sigma.
"wavy" is a bicubic NURBS surface on 35 x 35 control points (32 x 32 knot
spans: 1,024 Bézier patches once the core splits it), z = 0.3 sin(x) cos(y);
its scan is x, y uniform, z on the height field plus noise. With --dask N the
points are made and answered in chunks on a LocalCluster of N worker
processes (bezclip.dask), so memory stays flat at 10 million points.
"""

import argparse
import sys
import time

import numpy as np

import bezclip


def wavy_model(spans: int = 32) -> bezclip.Model:
    n = spans + 3
    g = np.linspace(0, 2 * np.pi, n)
    x, y = np.meshgrid(g, g, indexing="ij")
    pts = np.stack([x, y, 0.3 * np.sin(x) * np.cos(y)], axis=-1)
    knots = np.concatenate([[0.0] * 3, np.linspace(0, 1, spans + 1), [1.0] * 3])
    return bezclip.Model([bezclip.NurbsSurface(3, 3, knots, knots, pts)])


def wavy_points(n: int, sigma: float, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    x, y = rng.uniform(0.3, 2 * np.pi - 0.3, (2, n))
    z = 0.3 * np.sin(x) * np.cos(y) + rng.normal(0, sigma, n)
    return np.ascontiguousarray(np.stack([x, y, z], axis=1))


def histogram(d: np.ndarray, bins: int = 12) -> str:
    counts, edges = np.histogram(d, bins=bins)
    width = 50
    top = max(counts.max(), 1)
    lines = []
    for c, lo, hi in zip(counts, edges[:-1], edges[1:]):
        lines.append(f"  [{lo:9.5f}, {hi:9.5f})  {c:10d}  {'#' * int(round(width * c / top))}")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--model", choices=["teapot", "wavy"], default="teapot")
    ap.add_argument("--points", type=int, default=20_000, help="number of scanned points (10,000,000 works: use --dask)")
    ap.add_argument("--sigma", type=float, default=0.01, help="scanner noise, model units")
    ap.add_argument("--threads", type=int, default=0, help="threads for the single-machine call (0: every core)")
    ap.add_argument("--dask", type=int, default=0, help="answer on a LocalCluster of this many worker processes")
    ap.add_argument("--chunk", type=int, default=100_000, help="points per dask chunk")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)

    model = bezclip.Model(bezclip.teapot()) if a.model == "teapot" else wavy_model()
    print(f"model: {a.model}, {len(model)} face(s), tolerance {model.tolerance:.3g}")
    t0 = time.perf_counter()
    if a.dask:
        import dask
        import dask.array as da
        from dask.distributed import Client, LocalCluster

        import bezclip.dask as bzd

        def make(i: int, n: int) -> np.ndarray:
            if a.model == "teapot":
                return bezclip.noisy_points(model.faces, n, a.sigma, seed=a.seed + i)[0]
            return wavy_points(n, a.sigma, a.seed + i)

        sizes = [min(a.chunk, a.points - s) for s in range(0, a.points, a.chunk)]
        parts = [da.from_delayed(dask.delayed(make)(i, n), shape=(n, 3), dtype=np.float64) for i, n in enumerate(sizes)]
        pts = da.concatenate(parts, axis=0)
        with LocalCluster(n_workers=a.dask, threads_per_worker=1, processes=True, dashboard_address=None) as cl, Client(cl):
            t0 = time.perf_counter()
            dist, face, _, _ = bzd.closest_points(model, pts)
            counts_hi = da.histogram(dist, bins=12, range=(0.0, float(6 * a.sigma) if a.sigma > 0 else 1e-6))
            (counts, edges), dmax, dmean = dask.compute(counts_hi, dist.max(), dist.mean())
        secs = time.perf_counter() - t0
        print(f"{a.points} points on {a.dask} dask workers: {secs:.2f} s, {a.points / secs:,.0f} points/s")
        print(f"distance: mean {dmean:.6f}, max {dmax:.6f}")
        top = max(counts.max(), 1)
        for c, lo, hi in zip(counts, edges[:-1], edges[1:]):
            print(f"  [{lo:9.5f}, {hi:9.5f})  {c:10d}  {'#' * int(round(50 * c / top))}")
        return 0

    if a.model == "teapot":
        pts = bezclip.noisy_points(model.faces, a.points, a.sigma, seed=a.seed)[0]
    else:
        pts = wavy_points(a.points, a.sigma, a.seed)
    t0 = time.perf_counter()
    r = model.closest_points(pts, threads=a.threads)
    secs = time.perf_counter() - t0
    print(f"{a.points} points: {secs:.2f} s, {a.points / secs:,.0f} points/s")
    print(f"distance: mean {r.distance.mean():.6f}, max {r.distance.max():.6f} (noise sigma {a.sigma})")
    if len(model) > 1:
        busiest = np.bincount(r.face, minlength=len(model)).argmax()
        print(f"face holding the most closest points: {busiest}")
    print(histogram(r.distance))
    return 0


if __name__ == "__main__":
    sys.exit(main())
