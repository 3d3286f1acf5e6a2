"""Benchmark: batch rays and first contacts from Python on the Utah teapot.

    python bench/python/rays_contacts.py [--width 256] [--height 192] [--balls 400] [--trimesh-grid 32]
        [--trimesh-rays 2000] [--repeat 3] [--contact-repeat 1]

Prints markdown tables (the figures in BENCHMARKS.md come from this script):
1. ``Model.raycasts``: primary rays of a pinhole camera (width x height rays
   at the bundled teapot, 32 bicubic patches), first hit, on 1 and 2
   threads, rays/s (best of --repeat), with the number of hits; beside it
   trimesh's ``ray.intersects_location`` on a tessellation of the same
   patches (grid x grid cells per patch), on every k-th ray (--trimesh-rays
   of them): its speed and the distance error of its first hits against
   bezclip's on the rays both hit;
2. ``Model.first_contacts_parabolas``: balls of radius 0.1 thrown from above
   the teapot with random horizontal velocities under gravity, flights of
   1.5 s (exact parabolas), on 1 and 2 threads, contacts/s (best of
   --contact-repeat), with the number of hits; and straight segments (``first_contacts_segments``) the same way.
Each batch is checked once: threads=1 and threads=2 give identical arrays.
The load average is printed: the machine may be shared.
"""

import argparse
import os
import platform
import time

import numpy as np

import bezclip


def best_rate(f, n, repeat):
    best, out = 0.0, None
    for _ in range(repeat):
        t = time.perf_counter()
        out = f()
        best = max(best, n / (time.perf_counter() - t))
    return out, best


def camera_rays(width, height):
    """A pinhole camera at (0, -9, 5) looking at (0.25, 0, 1.5), 40 degrees wide."""
    eye = np.array([0.0, -9.0, 5.0])
    look = np.array([0.25, 0.0, 1.5])
    fwd = (look - eye) / np.linalg.norm(look - eye)
    right = np.cross(fwd, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, fwd)
    half = np.tan(np.radians(20.0))
    xs = (np.arange(width) + 0.5) / width * 2 - 1
    ys = (np.arange(height) + 0.5) / height * 2 - 1
    x, y = np.meshgrid(xs * half, -ys * half * height / width)
    d = fwd + x[..., None] * right + y[..., None] * up
    d = np.ascontiguousarray(d.reshape(-1, 3))
    o = np.ascontiguousarray(np.broadcast_to(eye, d.shape))
    return o, d


def same(a, b):
    return all(np.array_equal(x, y, equal_nan=True) for x, y in zip(a, b) if x is not None)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--width", type=int, default=256)
    ap.add_argument("--height", type=int, default=192)
    ap.add_argument("--balls", type=int, default=400)
    ap.add_argument("--trimesh-grid", type=int, default=32)
    ap.add_argument("--trimesh-rays", type=int, default=2000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--contact-repeat", type=int, default=1)
    a = ap.parse_args()
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, bezclip {bezclip.__version__}")
    print(f"load average before: {os.getloadavg()[0]:.2f}")
    model = bezclip.Model(bezclip.teapot())
    print(f"teapot: {len(model)} patches, tolerance {model.tolerance:.1e}")

    o, d = camera_rays(a.width, a.height)
    n = len(o)
    r1, s1 = best_rate(lambda: model.raycasts(o, d, threads=1), n, a.repeat)
    r2, s2 = best_rate(lambda: model.raycasts(o, d, threads=2), n, a.repeat)
    assert same(r1, r2), "threads=1 and threads=2 differ"
    hits = int(r1.hit.sum())
    print()
    print("| rays (first hit) | rays | hits | rays/s | distance error vs bezclip (max / median) |")
    print("|---|---:|---:|---:|---|")
    print(f"| bezclip Model.raycasts, 1 thread | {n} | {hits} | {s1:,.0f} | (exact to {model.tolerance:.1e}) |")
    print(f"| bezclip Model.raycasts, 2 threads | {n} | {hits} | {s2:,.0f} | (exact to {model.tolerance:.1e}) |")
    try:
        import trimesh
        from bezclip import mesh as bm
    except ImportError:
        trimesh = None
    if trimesh is not None:
        tm = bm.to_trimesh(bm.tessellate(model.faces, a.trimesh_grid))
        tm.ray.intersects_location(o[:10], d[:10])  # builds the tree

        step = max(1, n // a.trimesh_rays)
        os_, ds = np.ascontiguousarray(o[::step]), np.ascontiguousarray(d[::step])
        k = len(os_)

        def tri():
            return tm.ray.intersects_location(os_, ds, multiple_hits=False)

        (loc, ray, _), st = best_rate(tri, k, 1)
        dist = np.full(k, np.inf)
        un = ds / np.linalg.norm(ds, axis=1)[:, None]
        np.minimum.at(dist, ray, np.einsum("ij,ij->i", loc - os_[ray], un[ray]))
        mine = r1.distance[::step]
        both = np.isfinite(dist) & r1.hit[::step]
        err = np.abs(dist[both] - mine[both])
        print(
            f"| trimesh intersects_location, {a.trimesh_grid}x{a.trimesh_grid} per patch ({len(tm.faces):,} triangles), every {step}th ray "
            f"| {k} | {int(np.isfinite(dist).sum())} (bezclip: {int(r1.hit[::step].sum())}) | {st:,.0f} | {err.max():.1e} / {np.median(err):.1e} |"
        )

    rng = np.random.default_rng(1)
    m = a.balls
    starts = np.column_stack([rng.uniform(-3.0, 3.5, (m, 2)) * [1.0, 0.7], rng.uniform(4.0, 6.0, m)])
    vel = np.column_stack([rng.uniform(-1.0, 1.0, (m, 2)), np.zeros(m)])
    c1, t1 = best_rate(lambda: model.first_contacts_parabolas(starts, vel, 0.1, duration=1.5, threads=1), m, a.contact_repeat)
    c2, t2 = best_rate(lambda: model.first_contacts_parabolas(starts, vel, 0.1, duration=1.5, threads=2), m, a.contact_repeat)
    assert same(c1, c2), "threads=1 and threads=2 differ"
    ends = starts + vel * 1.5 + np.array([0.0, 0.0, -6.0])
    g1, u1 = best_rate(lambda: model.first_contacts_segments(starts, ends, 0.1, threads=1), m, a.contact_repeat)
    g2, u2 = best_rate(lambda: model.first_contacts_segments(starts, ends, 0.1, threads=2), m, a.contact_repeat)
    assert same(g1, g2), "threads=1 and threads=2 differ"
    print()
    print("| first contacts (ball radius 0.1) | balls | hits | contacts/s |")
    print("|---|---:|---:|---:|")
    print(f"| parabolas (1.5 s flights), 1 thread | {m} | {int(c1.hit.sum())} | {t1:,.0f} |")
    print(f"| parabolas (1.5 s flights), 2 threads | {m} | {int(c1.hit.sum())} | {t2:,.0f} |")
    print(f"| segments (6 down), 1 thread | {m} | {int(g1.hit.sum())} | {u1:,.0f} |")
    print(f"| segments (6 down), 2 threads | {m} | {int(g1.hit.sum())} | {u2:,.0f} |")
    # Hits and misses apart (parabolas, 1 thread): a miss reports its clearance.
    print()
    print("| parabolas, 1 thread | balls | ms a ball |")
    print("|---|---:|---:|")
    far = starts + np.array([20.0, 0.0, 0.0])
    for name, s_, v_ in (("hits", starts[c1.hit], vel[c1.hit]), ("misses", starts[~c1.hit], vel[~c1.hit]), ("misses 20 away", far, vel)):
        if len(s_) == 0:
            continue
        _, rt = best_rate(lambda: model.first_contacts_parabolas(s_, v_, 0.1, duration=1.5, threads=1), len(s_), a.contact_repeat)
        print(f"| {name} | {len(s_)} | {1e3 / rt:.1f} |")
    print(f"\nload average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
