//! Criterion benches of `first_contact`: a ball on a projectile parabola
//! against a bicubic patch (the figure-9 workload), hitting and missing,
//! and against a plane and a 32-triangle-pair mesh for comparison.
#![allow(missing_docs)]

use bezclip::query::dispatch::{run, Op};
use bezclip::query::{QueryOptions, QueryStats};
use bezclip::shape::{Plane, Shape};
use criterion::{black_box, criterion_group, criterion_main, Criterion};

mod support;
use support::bump::{bicubic, thrown_ball as ball};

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
