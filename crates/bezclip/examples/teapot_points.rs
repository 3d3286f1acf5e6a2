//! Prints the time per point and the solver counts of closest points of a
//! scanned-like cloud to the teapot (one core): 4,000 points on the 32
//! bicubic patches plus Gaussian noise (σ = 0.01 per coordinate), seed 5.
//! `cargo run --release -p bezclip --example teapot_points`.
#![allow(missing_docs)]
use bezclip::query::distance::distance_surface_point::distance_surface_point;
use bezclip::query::{QueryOptions, QueryStats};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[path = "../benches/support/teapot.rs"]
mod teapot;

fn main() {
    let surface = teapot::teapot();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let normal = |rng: &mut ChaCha8Rng| {
        // Box-Muller.
        let (a, b): (f64, f64) = (rng.gen_range(1e-12..1.0), rng.gen_range(0.0..1.0));
        (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
    };
    let points: Vec<[f64; 3]> = (0..4000)
        .map(|_| {
            let p = &surface.patches[rng.gen_range(0..surface.patches.len())];
            let x = p.bezier.eval(rng.gen_range(0.0..1.0), rng.gen_range(0.0..1.0));
            [x[0] + 0.01 * normal(&mut rng), x[1] + 0.01 * normal(&mut rng), x[2] + 0.01 * normal(&mut rng)]
        })
        .collect();
    let opts = QueryOptions::with_tolerance(1e-9);
    let mut stats = QueryStats::default();
    let t = std::time::Instant::now();
    let mut total = 0.0;
    for q in &points {
        total += distance_surface_point(&surface, q, &opts, &mut stats).unwrap().distance;
    }
    let n = points.len() as f64;
    println!(
        "{} points in {:?}: {:.2} µs a point ({:.0} points/s); mean distance {:.4}; per point {:.2} clips, {:.2} subdivisions, {:.2} Newton steps",
        points.len(),
        t.elapsed(),
        t.elapsed().as_secs_f64() * 1e6 / n,
        n / t.elapsed().as_secs_f64(),
        total / n,
        stats.clips as f64 / n,
        stats.subdivisions as f64 / n,
        stats.newton_steps as f64 / n
    );
}
