//! A ray against a curve in the plane: the curve–line kernel
//! ([`intersection_curve_line`]) on the ray's line, keeping the meetings at
//! distance >= 0 along the ray (touchings keep `tangent: true`).

use super::{finish_hits, RayHit, UnitRay};
use crate::curve::Curve;
use crate::math;
use crate::query::intersection::intersection_curve_line::intersection_curve_line;
use crate::query::{QueryError, QueryOptions, QueryStats};
use crate::shape::Line;

/// Every hit of the ray on the curve (2D), sorted by distance; `param` is
/// the curve parameter \[t\] and `normal` the curve's normal (its tangent
/// turned a quarter left).
///
/// # Errors
/// The curve kernel's.
pub fn raycast_curve_hits(ray: &UnitRay, curve: &Curve, opts: &QueryOptions, stats: &mut QueryStats) -> Result<Vec<RayHit>, QueryError> {
    let line = Line { origin: ray.origin, direction: ray.direction };
    let r = intersection_curve_line(curve, &line, opts, stats)?;
    let hits = r
        .points
        .into_iter()
        .map(|p| {
            let (k, s) = curve.locate(p.param[0]);
            let d = curve.pieces[k].bezier.derivative(s);
            let len = math::norm(&d);
            let normal = if len > 0.0 { [-d[1] / len, d[0] / len, 0.0] } else { [0.0; 3] };
            RayHit { distance: ray.param_of(&p.point), at: p, normal }
        })
        .collect();
    Ok(finish_hits(hits, opts.tolerance))
}
