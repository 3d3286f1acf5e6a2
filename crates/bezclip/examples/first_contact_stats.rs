//! Prints, for the cases of the `first_contact` bench (a ball of radius 0.1
//! on a projectile parabola against a bicubic bump, hit and miss) and for
//! six straight paths onto the bump from head-on to grazing, the answer,
//! `stats.subdivisions` and the median time of 21 runs on one core:
//! `cargo run --release -p bezclip --example first_contact_stats`
//! (under `valgrind --tool=callgrind` with the argument `once`, one run of
//! each, for instruction counts; `once K` runs case K alone).
#![allow(missing_docs)]
use bezclip::curve::{Curve, RationalBezierCurve};
use bezclip::query::dispatch::{run, Answer, Op};
use bezclip::query::{QueryOptions, QueryStats};

#[path = "../benches/support/bump.rs"]
mod bump;
use bump::{ball_on as ball, bicubic, thrown_ball};

fn main() {
    let once = std::env::args().nth(1).is_some_and(|a| a == "once");
    let only: Option<usize> = std::env::args().nth(2).and_then(|a| a.parse().ok());
    let segment = |a: [f64; 3], b: [f64; 3]| ball(Curve::from_bezier(RationalBezierCurve::new(&[a, b], None, 3)));
    let cases = [
        ("parabola, hit (bench)", thrown_ball([-1.2, -0.4, 1.5], [2.0, 0.8, 1.0])),
        ("parabola, miss (bench)", thrown_ball([-1.2, -0.4, 1.5], [6.0, 0.8, 4.0])),
        ("segment, head-on", segment([0.0, 0.0, 1.5], [0.0, 0.0, -0.5])),
        ("segment, steep", segment([-1.2, 0.1, 1.2], [0.4, 0.0, 0.0])),
        ("segment, shallow", segment([-1.5, -0.2, 0.9], [1.0, 0.3, 0.2])),
        ("segment, grazing", segment([-1.5, 0.0, 0.47], [1.5, 0.0, 0.42])),
        ("segment, grazing lower", segment([-1.5, 0.3, 0.43], [1.5, -0.1, 0.43])),
        ("segment, clears the top", segment([-1.5, 0.0, 0.5], [1.5, 0.0, 0.5])),
    ];
    let target = bicubic();
    let opts = QueryOptions::with_tolerance(1e-9);
    println!("| case | answer | subdivisions | clips | median µs |");
    println!("|---|---|---:|---:|---:|");
    for (k, (name, swept)) in cases.iter().enumerate() {
        if only.is_some_and(|o| o != k) {
            continue;
        }
        let runs = if once { 1 } else { 21 };
        let mut times = Vec::with_capacity(runs);
        let mut last = None;
        for _ in 0..runs {
            let mut stats = QueryStats::default();
            let t = std::time::Instant::now();
            let answer = run(Op::FirstContact, swept, &target, &opts, &mut stats).expect("first_contact");
            times.push(t.elapsed().as_secs_f64() * 1e6);
            last = Some((answer, stats));
        }
        times.sort_by(f64::total_cmp);
        let (answer, stats) = last.expect("one run");
        let what = match answer {
            Answer::FirstContact(r) => match (&r.contact, &r.clearance) {
                (Some(c), _) => format!("hit at s = {:.9}", c.time),
                (None, Some((gap, at))) => format!("miss, clearance {gap:.9} at s = {:.6}", at.time),
                _ => "none".into(),
            },
            other => format!("{other:?}"),
        };
        println!("| {name} | {what} | {} | {} | {:.0} |", stats.subdivisions, stats.clips, times[runs / 2]);
    }
}
