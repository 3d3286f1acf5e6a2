//! Distance between a curve and a plane.
//!
//! Zero where the signed distance changes sign (or touches zero);
//! otherwise the smallest |signed distance| among its stationary points and
//! the end points.

use crate::curve::Curve;
use crate::query::distance::distance_curve_point::result_from_gap;
use crate::query::linear::{meetings, stationary, Flat};
use crate::query::{DistanceResult, Place, QueryError, QueryOptions, QueryStats};
use crate::shape::Plane;

/// `distance` between a curve and a plane (or any flat).
pub fn distance_curve_plane(
    curve: &Curve,
    plane: &Plane,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<DistanceResult, QueryError> {
    distance_curve_flat(curve, &Flat::Hyperplane { normal: plane.unit_normal(), origin: plane.origin }, opts, stats)
}

/// `distance` between a curve and a hyperplane or 3D line.
pub fn distance_curve_flat(curve: &Curve, flat: &Flat, opts: &QueryOptions, stats: &mut QueryStats) -> Result<DistanceResult, QueryError> {
    let hits = meetings(curve, flat, opts, stats)?;
    if let Some(first) = hits.into_iter().next() {
        let foot = flat.foot(&first.point);
        let mut a = first;
        a.tangent = None;
        return Ok(result_from_gap(0.0, a, Place::at(foot), opts, None));
    }
    let (st, ends) = stationary(curve, flat, opts, stats)?;
    let best = st.into_iter().chain(ends).min_by(|a, b| a.distance.abs().total_cmp(&b.distance.abs())).expect("a curve has end points");
    let mut a = best.place;
    a.kind = None;
    a.param_interval = None;
    let foot = flat.foot(&a.point);
    Ok(result_from_gap(best.distance.abs(), a, Place::at(foot), opts, None))
}
