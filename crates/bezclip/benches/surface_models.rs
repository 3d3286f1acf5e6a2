//! Point distance to many-patch models: a wavy height field split into 10,
//! 100, 1,000 and 10,000 bicubic patches, answered through the surface's
//! bounding volume hierarchy. Besides criterion's timings, prints a table
//! of the median time and `stats.subdivisions` per model size (the rows of
//! BENCHMARKS.md). Every patch's nets and cells are formed before timing.
#![allow(missing_docs)]

use bezclip::query::dispatch::{run, Op};
use bezclip::query::{QueryOptions, QueryStats};
use bezclip::shape::{Point, Shape};
use bezclip::surface::{RationalBezierSurface, Surface, SurfacePatch};
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The height field z = 0.15 sin(1.3x) cos(0.9y) + 0.05 sin(3.1x + y) over
/// [0, nx] × [0, ny] as nx·ny bicubic patches.
fn field(nx: usize, ny: usize) -> Surface {
    let f = |x: f64, y: f64| 0.15 * (1.3 * x).sin() * (0.9 * y).cos() + 0.05 * (3.1 * x + y).sin();
    let mut patches = Vec::new();
    for i in 0..nx {
        for j in 0..ny {
            let pts: Vec<Vec<[f64; 3]>> = (0..4)
                .map(|a| {
                    (0..4)
                        .map(|b| {
                            let (x, y) = (i as f64 + a as f64 / 3.0, j as f64 + b as f64 / 3.0);
                            [x, y, f(x, y)]
                        })
                        .collect()
                })
                .collect();
            patches.push(SurfacePatch {
                bezier: RationalBezierSurface::new(&pts, None),
                u_range: [i as f64, i as f64 + 1.0],
                v_range: [j as f64, j as f64 + 1.0],
            });
        }
    }
    Surface::new(patches)
}

fn models() -> Vec<(usize, Shape, Vec<Shape>)> {
    [(10, 5, 2), (100, 10, 10), (1000, 40, 25), (10000, 100, 100)]
        .into_iter()
        .map(|(n, nx, ny)| {
            let s = field(nx, ny);
            let mut rng = ChaCha8Rng::seed_from_u64(n as u64);
            let points = (0..256)
                .map(|_| {
                    Shape::Point(Point { at: [rng.gen_range(0.0..nx as f64), rng.gen_range(0.0..ny as f64), rng.gen_range(-0.5..0.5)] })
                })
                .collect();
            // Form every patch's nets and cells once, outside the timings (a
            // first query on a patch forms its own; a batch prepares them
            // all), and build the hierarchy.
            s.prepare_distance_nets();
            let shape = Shape::Surface(s);
            let mut stats = QueryStats::default();
            run(Op::Distance, &shape, &Shape::Point(Point { at: [0.0; 3] }), &QueryOptions::default(), &mut stats).unwrap();
            (n, shape, points)
        })
        .collect()
}

fn table(models: &[(usize, Shape, Vec<Shape>)], opts: &QueryOptions) {
    println!("| patches | median µs | p90 µs | subdivisions median | subdivisions max | clips median |");
    println!("|---:|---:|---:|---:|---:|---:|");
    for (n, s, points) in models {
        let mut micros = Vec::new();
        let mut subdiv = Vec::new();
        let mut clips = Vec::new();
        for _ in 0..5 {
            for q in points {
                let mut stats = QueryStats::default();
                let t0 = std::time::Instant::now();
                black_box(run(Op::Distance, s, q, opts, &mut stats).unwrap());
                micros.push(t0.elapsed().as_secs_f64() * 1e6);
                subdiv.push(stats.subdivisions);
                clips.push(stats.clips);
            }
        }
        micros.sort_by(f64::total_cmp);
        subdiv.sort();
        clips.sort();
        println!(
            "| {n} | {:.1} | {:.1} | {} | {} | {} |",
            micros[micros.len() / 2],
            micros[micros.len() * 9 / 10],
            subdiv[subdiv.len() / 2],
            subdiv[subdiv.len() - 1],
            clips[clips.len() / 2]
        );
    }
}

fn bench(c: &mut Criterion) {
    let opts = QueryOptions::with_tolerance(1e-9);
    let models = models();
    table(&models, &opts);
    for (n, s, points) in &models {
        let mut i = 0;
        c.bench_function(&format!("point_to_height_field_{n}_patches"), |b| {
            b.iter(|| {
                let q = &points[i % points.len()];
                i += 1;
                let mut stats = QueryStats::default();
                black_box(run(Op::Distance, s, q, &opts, &mut stats).unwrap())
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
