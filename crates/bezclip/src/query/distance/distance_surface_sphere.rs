//! Distance between a surface and a solid ball, and the signed distance.
//!
//! min over the surface of |S(u, v) - c| - R is the signed distance
//! (negative: the depth of penetration); it comes from the global closest
//! point of the surface to the center
//! ([`distance_surface_point`](crate::query::distance::distance_surface_point)).
//! The distance between the surface and the solid ball is
//! max(0, signed distance).

use crate::math;
use crate::query::distance::distance_curve_point::result_from_gap;
use crate::query::distance::distance_surface_point::distance_surface_point;
use crate::query::{DistanceResult, Place, QueryError, QueryOptions, QueryStats};
use crate::shape::Sphere;
use crate::surface::Surface;

/// `distance` between a surface and a ball, with `signed_distance`.
pub fn distance_surface_sphere(
    surface: &Surface,
    sphere: &Sphere,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<DistanceResult, QueryError> {
    // The gap is measured from the closest point itself (the point kernel
    // rounds a gap within the tolerance to 0; the radius comes on top).
    let to_center = distance_surface_point(surface, &sphere.center, opts, stats)?;
    let (a, _) = to_center.closest.clone().expect("the point kernel reports the closest pair");
    let d = math::dist(&a.point, &sphere.center);
    let signed = d - sphere.radius;
    let dir = math::sub(&a.point, &sphere.center);
    let on_sphere = if d > 0.0 {
        math::add_scaled(&sphere.center, &dir, sphere.radius / d)
    } else {
        math::add_scaled(&sphere.center, &[0.0, 0.0, 1.0], sphere.radius)
    };
    Ok(result_from_gap(signed.max(0.0), a, Place::at(on_sphere), opts, Some(signed)))
}
