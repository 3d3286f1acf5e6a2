//! Prints the clipping counts and the time per ray of a primary-ray image of
//! the teapot (one core), on whole patches and on ray pieces: `cargo run --release -p bezclip --example ray_stats [whole|pieces]`.
#![allow(missing_docs)]
use bezclip::query::raycast::raycast_surface::PreparedSurface;
use bezclip::query::{QueryOptions, QueryStats};
#[path = "../benches/support/teapot.rs"]
mod teapot;
use teapot::{teapot, teapot_camera};

fn main() {
    let surface = teapot();
    // `whole` or `pieces` alone (for a profiler); both by default.
    let only = std::env::args().nth(1);
    if only.as_deref() != Some("pieces") {
        run("whole patches", &PreparedSurface::new(&surface));
    }
    if only.as_deref() != Some("whole") {
        run("ray pieces", &PreparedSurface::for_many_rays(&surface));
    }
}

/// Casts the image at `s` and prints the time and the counts.
fn run(name: &str, s: &PreparedSurface) {
    let cam = teapot_camera();
    let opts = QueryOptions::with_tolerance(1e-9);
    let mut st = QueryStats::default();
    let t = std::time::Instant::now();
    let mut hits = 0;
    for j in 0..cam.height {
        for i in 0..cam.width {
            if !s.hits(&cam.ray(i, j), false, &opts, &mut st).unwrap().is_empty() {
                hits += 1;
            }
        }
    }
    let n = (cam.width * cam.height) as f64;
    println!(
        "{name} ({} patches): {} rays in {:?}: {:.2} µs a ray; {hits} hits; per ray {:.2} clips, {:.2} subdivisions, {:.2} Newton steps",
        s.patches().len(),
        n,
        t.elapsed(),
        t.elapsed().as_secs_f64() * 1e6 / n,
        st.clips as f64 / n,
        st.subdivisions as f64 / n,
        st.newton_steps as f64 / n
    );
}
