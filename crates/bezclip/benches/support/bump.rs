//! The first-contact workload shared by the `first_contact` bench and the
//! `first_contact_stats` example: a bicubic bump and balls of radius 0.1.

use bezclip::curve::Curve;
use bezclip::motion::parabola;
use bezclip::shape::{Shape, SweptSphere};
use bezclip::surface::{RationalBezierSurface, Surface};

/// A bicubic bump over [-1, 1]²: the middle control points raised.
pub fn bicubic() -> Shape {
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

/// A ball of radius 0.1 on `path`.
pub fn ball_on(path: Curve) -> Shape {
    Shape::SweptSphere(SweptSphere { radius: 0.1, path })
}

/// A ball of radius 0.1 thrown from `start` with `velocity` (g = 9.81), its
/// parabola for t in [0, 1].
pub fn thrown_ball(start: [f64; 3], velocity: [f64; 3]) -> Shape {
    ball_on(parabola(&start, &velocity, &[0.0, 0.0, -9.81], 0.0, 1.0, 3))
}
