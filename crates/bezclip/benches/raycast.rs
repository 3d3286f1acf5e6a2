//! Criterion benches of rays:
//!
//! - primary rays of a 256 × 192 image of the Utah teapot's 32 bicubic
//!   patches (`fixtures/teapot/teapot.json`, Newell's public-domain control
//!   points): on whole patches on one core, then on the ray pieces of
//!   `PreparedSurface::for_many_rays` on one core and on all cores
//!   (throughput in rays/s);
//! - metaball rays (8 balls; throughput in ball support intervals crossed);
//! - ray marching against clipping on the same rays (the sphere of eight
//!   rational octants); the step counts are printed once before timing.
#![allow(missing_docs)]

use bezclip::query::raycast::march::march;
use bezclip::query::raycast::raycast_metaballs::raycast_metaballs_hits;
use bezclip::query::raycast::raycast_surface::PreparedSurface;
use bezclip::query::raycast::UnitRay;
use bezclip::query::{QueryOptions, QueryStats};
use bezclip::render::Camera;
use bezclip::shape::{Ball, Metaballs};
use bezclip::surface::{RationalBezierSurface, Surface, SurfacePatch};
use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};

#[path = "support/teapot.rs"]
mod teapot;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use teapot::{teapot, teapot_camera};

/// Casts the rows `rows` of the image; returns the hit count.
fn cast_rows(s: &PreparedSurface, cam: &Camera, rows: impl Iterator<Item = usize>, opts: &QueryOptions) -> usize {
    let mut stats = QueryStats::default();
    let mut hits = 0;
    for j in rows {
        for i in 0..cam.width {
            if !s.hits(&cam.ray(i, j), false, opts, &mut stats).unwrap_or_default().is_empty() {
                hits += 1;
            }
        }
    }
    hits
}

fn octant(signs: [f64; 3]) -> RationalBezierSurface {
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let arc = [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
    let pts: Vec<Vec<[f64; 3]>> = (0..3)
        .map(|i| {
            (0..3)
                .map(|j| {
                    let p = arc[j];
                    let q = [[p[0], p[1], 0.0], [p[0], p[1], 1.0], [0.0, 0.0, 1.0]][i];
                    [q[0] * signs[0], q[1] * signs[1], q[2] * signs[2]]
                })
                .collect()
        })
        .collect();
    let aw = [1.0, s, 1.0];
    let w: Vec<Vec<f64>> = (0..3).map(|i| (0..3).map(|j| aw[i] * aw[j]).collect()).collect();
    RationalBezierSurface::new(&pts, Some(&w))
}

fn sphere_model() -> Surface {
    let mut patches = Vec::new();
    for sx in [1.0, -1.0] {
        for sy in [1.0, -1.0] {
            for sz in [1.0, -1.0] {
                patches.push(SurfacePatch { bezier: octant([sx, sy, sz]), u_range: [0.0, 1.0], v_range: [0.0, 1.0] });
            }
        }
    }
    Surface::new(patches)
}

fn unit(d: [f64; 3]) -> [f64; 3] {
    let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    [d[0] / n, d[1] / n, d[2] / n]
}

fn bench(c: &mut Criterion) {
    // Teapot primary rays.
    let whole = PreparedSurface::new(&teapot());
    let s = PreparedSurface::for_many_rays(&teapot());
    let cam = teapot_camera();
    let opts = QueryOptions::with_tolerance(1e-9);
    let n_rays = (cam.width * cam.height) as u64;
    let hit = cast_rows(&s, &cam, 0..cam.height, &opts);
    assert_eq!(hit, cast_rows(&whole, &cam, 0..cam.height, &opts), "pieces and whole patches see the same image");
    eprintln!("teapot image: {} rays, {hit} hits; {} ray pieces of 32 patches", n_rays, s.patches().len());
    let mut g = c.benchmark_group("teapot_primary_rays");
    g.throughput(Throughput::Elements(n_rays));
    g.sample_size(10);
    g.bench_function("one_core_whole_patches", |b| b.iter(|| black_box(cast_rows(&whole, &cam, 0..cam.height, &opts))));
    g.bench_function("one_core", |b| b.iter(|| black_box(cast_rows(&s, &cam, 0..cam.height, &opts))));
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    g.bench_function(format!("all_cores_{threads}"), |b| {
        b.iter(|| {
            std::thread::scope(|sc| {
                let hs: Vec<_> = (0..threads)
                    .map(|t| {
                        let (s, cam, opts) = (&s, &cam, &opts);
                        sc.spawn(move || cast_rows(s, cam, (t..cam.height).step_by(threads), opts))
                    })
                    .collect();
                black_box(hs.into_iter().map(|h| h.join().unwrap()).sum::<usize>())
            })
        })
    });
    g.finish();

    // Metaball rays: 8 balls, rays through their cluster; throughput in
    // support intervals crossed (one per ball whose support the ray meets).
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let balls: Vec<Ball> = (0..8)
        .map(|_| Ball {
            center: [rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)],
            radius: rng.gen_range(0.6..1.2),
            strength: 1.0,
        })
        .collect();
    let mb = Metaballs { balls, threshold: 0.5 };
    let rays: Vec<UnitRay> = (0..256)
        .map(|_| {
            let o = [rng.gen_range(-4.0..4.0), rng.gen_range(-4.0..4.0), 4.0];
            let t = [rng.gen_range(-0.8..0.8), rng.gen_range(-0.8..0.8), rng.gen_range(-0.8..0.8)];
            UnitRay { origin: o, direction: unit([t[0] - o[0], t[1] - o[1], t[2] - o[2]]) }
        })
        .collect();
    let intervals: u64 = rays
        .iter()
        .map(|r| {
            mb.balls
                .iter()
                .filter(|b| {
                    let w = [b.center[0] - r.origin[0], b.center[1] - r.origin[1], b.center[2] - r.origin[2]];
                    let tc = w[0] * r.direction[0] + w[1] * r.direction[1] + w[2] * r.direction[2];
                    w[0] * w[0] + w[1] * w[1] + w[2] * w[2] - tc * tc < b.radius * b.radius && tc + b.radius > 0.0
                })
                .count() as u64
        })
        .sum();
    eprintln!("metaball rays: {} rays, {intervals} ball intervals", rays.len());
    let mut g = c.benchmark_group("metaball_rays");
    for (name, all) in [("all_hits", true), ("first_hit", false)] {
        let o = opts.with_all_hits(all);
        g.throughput(Throughput::Elements(intervals));
        g.bench_function(name, |b| {
            b.iter(|| {
                let mut st = QueryStats::default();
                for r in &rays {
                    black_box(raycast_metaballs_hits(r, &mb, &o, &mut st).unwrap());
                }
            })
        });
    }
    g.finish();

    // Ray marching against clipping, same rays, same tolerance.
    let model = sphere_model();
    let ps = PreparedSurface::new(&model);
    let tol = 1e-6;
    let mopts = QueryOptions::with_tolerance(tol);
    let rays: Vec<UnitRay> = (0..64)
        .map(|_| {
            let o = [rng.gen_range(-4.0..4.0), rng.gen_range(-4.0..4.0), 3.0];
            let t = [rng.gen_range(-0.9..0.9), rng.gen_range(-0.9..0.9), rng.gen_range(-0.9..0.9)];
            UnitRay { origin: o, direction: unit([t[0] - o[0], t[1] - o[1], t[2] - o[2]]) }
        })
        .collect();
    let (mut steps, mut boxes, mut clip_stats) = (0usize, 0usize, QueryStats::default());
    for r in &rays {
        let m = march(&model, r, tol);
        steps += m.steps;
        boxes += m.boxes;
        ps.hits(r, false, &mopts, &mut clip_stats).unwrap();
    }
    let n = rays.len() as f64;
    eprintln!(
        "march vs clip, {} rays, tol {tol}: marching {:.1} steps and {:.0} boxes per ray; clipping {:.1} clips, {:.1} subdivisions, {:.1} Newton steps per ray",
        rays.len(),
        steps as f64 / n,
        boxes as f64 / n,
        clip_stats.clips as f64 / n,
        clip_stats.subdivisions as f64 / n,
        clip_stats.newton_steps as f64 / n
    );
    let mut g = c.benchmark_group("march_vs_clip");
    g.throughput(Throughput::Elements(rays.len() as u64));
    g.sample_size(10);
    g.bench_function("clipping", |b| {
        b.iter(|| {
            let mut st = QueryStats::default();
            for r in &rays {
                black_box(ps.hits(r, false, &mopts, &mut st).unwrap());
            }
        })
    });
    g.bench_function("marching", |b| {
        b.iter(|| {
            for r in &rays {
                black_box(march(&model, r, tol));
            }
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
