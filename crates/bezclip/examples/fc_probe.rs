use bezclip::motion::parabola;
use bezclip::query::dispatch::{run, Op};
use bezclip::query::{QueryOptions, QueryStats};
use bezclip::shape::{Shape, SweptSphere};
use bezclip::surface::{RationalBezierSurface, Surface};
fn main() {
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
    let patch = Shape::Surface(Surface::from_bezier(RationalBezierSurface::new(&pts, None)));
    for v in [[2.0, 0.8, 1.0]; 30] {
        let a = Shape::SweptSphere(SweptSphere { radius: 0.1, path: parabola(&[-1.2, -0.4, 1.5], &v, &[0.0, 0.0, -9.81], 0.0, 1.0, 3) });
        let mut stats = QueryStats::default();
        let t = std::time::Instant::now();
        let r = run(Op::FirstContact, &a, &patch, &QueryOptions::with_tolerance(1e-9), &mut stats).unwrap();
        println!("{:?} {:?} {:?}", t.elapsed(), stats, r);
    }
}
