//! One rational bicubic patch (wavy, weights in [0.3, 3]) against points and
//! balls: the point-surface global closest point (the kernel of W3 and of
//! the Python teapot benchmark), the sphere-patch gap (W5) and the
//! sphere-patch sign test (`touches`, equation 11). 256 points
//! near, around and far from the patch, balls of radius 0.2 at the same
//! centers. Besides criterion's timings, prints the median and p90 of each
//! query timed alone (5 passes).
#![allow(missing_docs)]

use bezclip::query::dispatch::{run, Op};
use bezclip::query::{QueryOptions, QueryStats};
use bezclip::shape::{Point, Shape, Sphere};
use bezclip::surface::{RationalBezierSurface, Surface};
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn patch(rng: &mut ChaCha8Rng) -> Shape {
    let pts: Vec<Vec<[f64; 3]>> = (0..4)
        .map(|i| {
            (0..4)
                .map(|j| {
                    [i as f64 / 3.0 + rng.gen_range(-0.05..0.05), j as f64 / 3.0 + rng.gen_range(-0.05..0.05), rng.gen_range(-0.4..0.4)]
                })
                .collect()
        })
        .collect();
    let w: Vec<Vec<f64>> = (0..4).map(|_| (0..4).map(|_| rng.gen_range(0.3..3.0)).collect()).collect();
    Shape::Surface(Surface::from_bezier(RationalBezierSurface::new(&pts, Some(&w))))
}

fn centers(rng: &mut ChaCha8Rng) -> Vec<[f64; 3]> {
    (0..256)
        .map(|k| {
            let r = [0.05, 0.3, 1.0, 3.0][k % 4];
            [rng.gen_range(-0.2..1.2), rng.gen_range(-0.2..1.2), rng.gen_range(-r..r)]
        })
        .collect()
}

fn table(name: &str, s: &Shape, others: &[Shape], opts: &QueryOptions) {
    let mut micros = Vec::new();
    for _ in 0..5 {
        for q in others {
            let mut stats = QueryStats::default();
            let t0 = std::time::Instant::now();
            black_box(run(Op::Distance, s, q, opts, &mut stats).unwrap());
            micros.push(t0.elapsed().as_secs_f64() * 1e6);
        }
    }
    micros.sort_by(f64::total_cmp);
    println!("| {name} | {:.2} | {:.2} |", micros[micros.len() / 2], micros[micros.len() * 9 / 10]);
}

fn bench(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let s = patch(&mut rng);
    let cs = centers(&mut rng);
    let points: Vec<Shape> = cs.iter().map(|&at| Shape::Point(Point { at })).collect();
    let balls: Vec<Shape> = cs.iter().map(|&center| Shape::Sphere(Sphere { center, radius: 0.2 })).collect();
    let opts = QueryOptions::with_tolerance(1e-9);
    println!("| query | median µs | p90 µs |");
    println!("|---|---:|---:|");
    table("point to rational bicubic", &s, &points, &opts);
    table("ball to rational bicubic", &s, &balls, &opts);
    let touching = balls.iter().filter(|b| matches!(run(Op::Touches, &s, b, &opts, &mut QueryStats::default()), Ok(bezclip::query::dispatch::Answer::Touches(t)) if t.maybe)).count();
    println!("sign test: {touching} of {} balls may touch the patch", balls.len());
    for (name, op, others) in [
        ("point_to_rational_bicubic", Op::Distance, &points),
        ("sphere_to_rational_bicubic_gap", Op::Distance, &balls),
        ("sphere_to_rational_bicubic_sign_test", Op::Touches, &balls),
    ] {
        let mut i = 0;
        c.bench_function(name, |b| {
            b.iter(|| {
                let q = &others[i % others.len()];
                i += 1;
                let mut stats = QueryStats::default();
                black_box(run(op, &s, q, &opts, &mut stats).unwrap())
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
