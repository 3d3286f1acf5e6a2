//! Where a curve crosses the boundary of a ball (a disk in 2D), and the
//! parameter intervals inside it.
//!
//! The zeros of e(t, R) = |P(t) - c|² - R² (numerator
//! [`sphere_test_numerator`](crate::query::touches::touches_curve_sphere::sphere_test_numerator), degree 2n) are the crossings; the sign test
//! proves "none" at once, and the clipping solver finds the rest (about one
//! clip per digit at a simple crossing). A touching (e has a double zero)
//! is one point with `tangent: true`. A value tolerance of 2·R·tol·min W²
//! on the numerator is the geometric tolerance tol on |P - c| - R.
//! Inside intervals are where e < 0; a curve lying on the sphere is inside
//! along that stretch.

use crate::curve::Curve;
use crate::query::curve_roots::{zeros_on_curve, CurveZero};
use crate::query::touches::touches_curve_sphere::sphere_test;
use crate::query::{IntersectResult, Place, QueryError, QueryOptions, QueryStats};
use crate::shape::Sphere;

/// `intersect` of a curve with a ball.
pub fn intersection_curve_sphere(
    curve: &Curve,
    sphere: &Sphere,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<IntersectResult, QueryError> {
    let r = sphere.radius;
    let (zeros, stretches) = zeros_on_curve(curve, opts.tolerance, false, stats, |piece| {
        let (num, env) = sphere_test(piece, sphere, opts.tolerance);
        (num, Some(env))
    })?;
    let inside_at = |t: f64| {
        let p = curve.eval(t);
        crate::math::dist(&p, &sphere.center) < r
    };
    Ok(assemble_crossings(curve, &zeros, &stretches.iter().map(|s| [s.t0, s.t1]).collect::<Vec<_>>(), inside_at))
}

/// Points and inside intervals from the zeros of a function that is negative
/// inside the solid. `inside_at(t)` tells the side between zeros.
pub(crate) fn assemble_crossings(
    curve: &Curve,
    zeros: &[CurveZero],
    stretches: &[[f64; 2]],
    inside_at: impl Fn(f64) -> bool,
) -> IntersectResult {
    let points: Vec<Place> = zeros
        .iter()
        .map(|z| {
            let mut p = Place::on_curve(z.t, curve.pieces[z.piece].bezier.eval(z.s));
            p.tangent = Some(z.tangent);
            p
        })
        .collect();
    // Cut the domain at every zero and stretch end; each gap is inside or out.
    let (t_start, t_end) = curve.domain();
    let mut cuts: Vec<f64> = vec![t_start];
    cuts.extend(zeros.iter().map(|z| z.t));
    for s in stretches {
        cuts.push(s[0]);
        cuts.push(s[1]);
    }
    cuts.push(t_end);
    cuts.sort_by(|a, b| a.total_cmp(b));
    let mut inside: Vec<[f64; 2]> = Vec::new();
    let mut push = |a: f64, b: f64| match inside.last_mut() {
        Some(last) if last[1] >= a => last[1] = last[1].max(b),
        _ => inside.push([a, b]),
    };
    for w in cuts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let on_stretch = stretches.iter().any(|s| a >= s[0] && b <= s[1]);
        if on_stretch || (b > a && inside_at(0.5 * (a + b))) {
            push(a, b);
        }
    }
    let intersects = !points.is_empty() || !inside.is_empty();
    IntersectResult { intersects, points, inside }
}
