//! Criterion benches of the curve kernels on inputs shaped like the shared
//! workloads W1, W2 and W6 (random rational curves, weights in [0.3, 3],
//! points and disks around them). The workload documents themselves are
//! measured beside the peers by `bench/peers/compare.py`.
#![allow(missing_docs)]

use bezclip::curve::{Curve, RationalBezierCurve};
use bezclip::query::dispatch::{run, Op};
use bezclip::query::{QueryOptions, QueryStats};
use bezclip::shape::{Point, Shape, Sphere};
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random_curve(rng: &mut ChaCha8Rng, degree: usize, dim: usize) -> Curve {
    let pts: Vec<[f64; 3]> = (0..=degree)
        .map(|_| {
            let mut p = [0.0; 3];
            for c in p.iter_mut().take(dim) {
                *c = rng.gen_range(-1.0..1.0);
            }
            p
        })
        .collect();
    let w: Vec<f64> = (0..=degree).map(|_| rng.gen_range(0.3..3.0)).collect();
    Curve::from_bezier(RationalBezierCurve::new(&pts, Some(&w), dim))
}

fn cases(degree: usize, dim: usize, sphere: bool) -> Vec<(Shape, Shape)> {
    let mut rng = ChaCha8Rng::seed_from_u64(7 + degree as u64);
    (0..64)
        .map(|_| {
            let c = random_curve(&mut rng, degree, dim);
            let mut q = [0.0; 3];
            for v in q.iter_mut().take(dim) {
                *v = rng.gen_range(-1.2..1.2);
            }
            let b =
                if sphere { Shape::Sphere(Sphere { center: q, radius: rng.gen_range(0.2..1.0) }) } else { Shape::Point(Point { at: q }) };
            (Shape::Curve(c), b)
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let opts = QueryOptions::with_tolerance(3e-9);
    for (name, op, degree, dim, sphere) in [
        ("point_to_rational_cubic_3d", Op::Distance, 3, 3, false),
        ("point_to_rational_quintic_3d", Op::Distance, 5, 3, false),
        ("circle_crossings_rational_cubic_2d", Op::Intersect, 3, 2, true),
    ] {
        let cases = cases(degree, dim, sphere);
        let mut i = 0;
        c.bench_function(name, |b| {
            b.iter(|| {
                let (a, s) = &cases[i % cases.len()];
                i += 1;
                let mut stats = QueryStats::default();
                black_box(run(op, a, s, &opts, &mut stats).unwrap())
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
