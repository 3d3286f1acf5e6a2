//! Where a curve meets a plane: the zeros of the signed distance (eq. 6).

use crate::curve::Curve;
use crate::query::linear::{meetings, Flat};
use crate::query::{IntersectResult, QueryError, QueryOptions, QueryStats};
use crate::shape::Plane;

/// `intersect` of a curve with a plane (a touching is one point, tangent).
pub fn intersection_curve_plane(
    curve: &Curve,
    plane: &Plane,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<IntersectResult, QueryError> {
    let points = meetings(curve, &Flat::Hyperplane { normal: plane.unit_normal(), origin: plane.origin }, opts, stats)?;
    Ok(IntersectResult { intersects: !points.is_empty(), points, inside: Vec::new() })
}
