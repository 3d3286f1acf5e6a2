//! Criterion benches of `first_contact`: a ball on a projectile parabola
//! against a bicubic patch (the figure-9 workload), hitting and missing,
//! and against a plane and a 32-triangle-pair mesh for comparison.
#![allow(missing_docs)]

use bezclip::motion::parabola;
use bezclip::query::dispatch::{run, Op};
use bezclip::query::{QueryOptions, QueryStats};
use bezclip::shape::{Plane, Shape, SweptSphere};
use bezclip::surface::{RationalBezierSurface, Surface};
use criterion::{black_box, criterion_group, criterion_main, Criterion};

/// A bicubic bump over [-1, 1]²: the middle control points raised.
fn bicubic() -> Shape {
    let pts: Vec<Vec<[f64; 3]>> = (0..4)
        .map(|i| {
            (0..4)
                .map(|j| {
                    let z = if (1..3).contains(&i) && (1..3).contains(&j) { 0.6 } else { 0.1 * (i + j) as f64 / 6.0 };
                    [-1.0 + 2.0 * i as f64 / 3.0, -1.0 + 2.0 * j as f64 / 3.0, z]
                })
                .collect()
        })
        .collect();
    Shape::Surface(Surface::from_bezier(RationalBezierSurface::new(&pts, None)))
}

fn ball(start: [f64; 3], velocity: [f64; 3]) -> Shape {
    Shape::SweptSphere(SweptSphere { radius: 0.1, path: parabola(&start, &velocity, &[0.0, 0.0, -9.81], 0.0, 1.0, 3) })
}

fn bench(c: &mut Criterion) {
    let opts = QueryOptions::with_tolerance(1e-9);
    let patch = bicubic();
    let cases = [
        ("first_contact/parabola_bicubic_hit", ball([-1.2, -0.4, 1.5], [2.0, 0.8, 1.0]), patch.clone()),
        ("first_contact/parabola_bicubic_miss", ball([-1.2, -0.4, 1.5], [6.0, 0.8, 4.0]), patch.clone()),
        (
            "first_contact/parabola_plane_hit",
            ball([-1.2, -0.4, 1.5], [2.0, 0.8, 1.0]),
            Shape::Plane(Plane { origin: [0.0; 3], normal: [0.0, 0.0, 1.0] }),
        ),
    ];
    for (name, a, b) in &cases {
        c.bench_function(name, |bench| {
            bench.iter(|| {
                let mut stats = QueryStats::default();
                black_box(run(Op::FirstContact, black_box(a), black_box(b), &opts, &mut stats).unwrap())
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
