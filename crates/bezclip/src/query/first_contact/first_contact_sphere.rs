//! First contact of a swept sphere with a solid ball (and, with R = 0, a
//! point).
//!
//! The balls touch when |C(s) - c| = r + R: the zeros of
//!
//! ```text
//! e(s) = |C(s) - c|² - (r + R)² = N_e(s) / W(s)²,
//! N_e = Σ_c (X_c - c_c W)² - (r + R)² W²
//! ```
//!
//! (the sphere test numerator of equation 9, degree 2n per path piece).
//! The first contact is the path start when e(start) <= 0 (within the
//! tolerance), else the first zero of N_e, crossing or touching, found by
//! the clipping solver with the envelope 2·(r + R)·tol·W² (the geometric
//! tolerance) plus formation roundoff. A path lying at distance exactly
//! r + R (an arc about c) touches from its first point on.
//!
//! No hit: the clearance is |C - c| - r - R at the global closest point of
//! the path to c (the curve–point distance kernel, equation 5).

use crate::curve::Curve;
use crate::math::{self, Vec3};
use crate::query::curve_roots::zeros_on_curve;
use crate::query::distance::distance_curve_point::closest_on_curve;
use crate::query::touches::touches_curve_sphere::sphere_test;
use crate::query::{Place, QueryError, QueryOptions, QueryStats};
use crate::shape::{Sphere, SweptSphere};

use super::{FirstContactResult, SweptPlace};

/// The point of the ball (c, R) nearest to x (R = 0: c itself).
pub(crate) fn nearest_on_ball(c: &Vec3, radius: f64, x: &Vec3) -> Vec3 {
    if radius == 0.0 {
        return *c;
    }
    let d = math::sub(x, c);
    let len = math::norm(&d);
    if len > 0.0 {
        math::add_scaled(c, &d, radius / len)
    } else {
        math::add_scaled(c, &[1.0, 0.0, 0.0], radius)
    }
}

/// The first time |C(s) - c| <= reach (within the tolerance), or None.
pub(crate) fn first_time_within(
    path: &Curve,
    c: &Vec3,
    reach: f64,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<Option<f64>, QueryError> {
    let (t_start, _) = path.domain();
    if math::dist(&path.eval(t_start), c) <= reach + opts.tolerance {
        return Ok(Some(t_start));
    }
    let ball = Sphere { center: *c, radius: reach };
    let (zeros, stretches) = zeros_on_curve(path, opts.tolerance, false, stats, |piece| {
        let (num, env) = sphere_test(piece, &ball, opts.tolerance);
        (num, Some(env))
    })?;
    let first_zero = zeros.first().map(|z| z.t);
    let first_stretch = stretches.first().map(|s| s.t0);
    Ok(match (first_zero, first_stretch) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    })
}

/// `first_contact` of a swept sphere with the solid ball `sphere`.
///
/// # Errors
/// The clipping solver's caps.
pub fn first_contact_sphere(
    swept: &SweptSphere,
    sphere: &Sphere,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<FirstContactResult, QueryError> {
    first_contact_ball(swept, &sphere.center, sphere.radius, opts, stats)
}

/// First contact with the ball (c, R); R = 0 is a point.
pub(crate) fn first_contact_ball(
    swept: &SweptSphere,
    c: &Vec3,
    radius: f64,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<FirstContactResult, QueryError> {
    let path = &swept.path;
    let reach = swept.radius + radius;
    if let Some(t) = first_time_within(path, c, reach, opts, stats)? {
        let center = path.eval(t);
        return Ok(FirstContactResult::hit(SweptPlace { time: t, center, at: Place::at(nearest_on_ball(c, radius, &center)) }));
    }
    let best = closest_on_curve(path, c, opts, stats)?;
    let t = best.place.param[0];
    let center = best.place.point;
    let gap = best.distance - reach;
    let at = SweptPlace { time: t, center, at: Place::at(nearest_on_ball(c, radius, &center)) };
    Ok(FirstContactResult::miss(gap.max(0.0), at))
}
