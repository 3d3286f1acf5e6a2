//! Where a curve crosses the boundary of a solid ellipsoid (an ellipse in
//! 2D), and the parameter intervals inside it.
//!
//! The curve is mapped exactly into the frame where the ellipsoid is the
//! unit ball (`map_curve_to_unit_frame`: homogeneous control points
//! transformed, weights unchanged, parameters unchanged), and the sphere
//! kernel's function is solved there: the zeros of
//! N'(t) = Σ_i X'_i(t)² - W(t)² ([`sphere_test_numerator`](crate::query::touches::touches_curve_sphere::sphere_test_numerator) against the unit
//! ball, degree 2n) are the crossings, found by the clipping solver; a
//! double zero is a touching (`tangent: true`); a curve lying on the
//! boundary is one inside stretch. Points are reported in model
//! coordinates, evaluated on the original piece at the same parameter.
//!
//! Tolerance: the value tolerance is 2·tol'·min W² with tol' = tol / r_max
//! (a unit-frame gap tol' is a model gap of at most tol); parameters are
//! located to tol' / (speed bound of the mapped piece), which is within tol
//! in model units.

use crate::curve::Curve;
use crate::query::curve_roots::zeros_on_curve;
use crate::query::intersection::intersection_curve_sphere::assemble_crossings;
use crate::query::touches::touches_curve_ellipsoid::{implicit, map_curve_to_unit_frame, max_radius, UNIT_BALL};
use crate::query::touches::touches_curve_sphere::sphere_test;
use crate::query::{IntersectResult, QueryError, QueryOptions, QueryStats};
use crate::shape::Ellipsoid;

/// `intersect` of a curve with a solid ellipsoid: crossing and touching
/// points sorted by parameter, and the inside intervals.
pub fn intersection_curve_ellipsoid(
    curve: &Curve,
    ellipsoid: &Ellipsoid,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<IntersectResult, QueryError> {
    let mapped = map_curve_to_unit_frame(curve, ellipsoid);
    let unit_tol = opts.tolerance / max_radius(ellipsoid);
    let (zeros, stretches) = zeros_on_curve(&mapped, unit_tol, false, stats, |piece| {
        let (num, env) = sphere_test(piece, &UNIT_BALL, unit_tol);
        (num, Some(env))
    })?;
    let inside_at = |t: f64| implicit(ellipsoid, &curve.eval(t)) < 0.0;
    let stretches: Vec<[f64; 2]> = stretches.iter().map(|s| [s.t0, s.t1]).collect();
    Ok(assemble_crossings(curve, &zeros, &stretches, inside_at))
}
