//! Distance between a curve and a solid ball, and the signed distance.
//!
//! min_t |P(t) - c| - R is the signed distance (negative: the depth of
//! penetration of the deepest curve point); it comes from the global closest
//! point of the curve to the center (equation 5 with Q = c, end points
//! included). The distance between the solids is max(0, signed distance).

use crate::curve::Curve;
use crate::math;
use crate::query::distance::distance_curve_point::{closest_on_curve, result_from_gap};
use crate::query::{DistanceResult, Place, QueryError, QueryOptions, QueryStats};
use crate::shape::Sphere;

/// `distance` between a curve and a ball, with `signed_distance`.
pub fn distance_curve_sphere(
    curve: &Curve,
    sphere: &Sphere,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<DistanceResult, QueryError> {
    let best = closest_on_curve(curve, &sphere.center, opts, stats)?;
    let signed = best.distance - sphere.radius;
    let dir = math::sub(&best.place.point, &sphere.center);
    let len = math::norm(&dir);
    let on_sphere = if len > 0.0 {
        math::add_scaled(&sphere.center, &dir, sphere.radius / len)
    } else {
        math::add_scaled(&sphere.center, &[1.0, 0.0, 0.0], sphere.radius)
    };
    Ok(result_from_gap(signed.max(0.0), best.place, Place::at(on_sphere), opts, Some(signed)))
}
