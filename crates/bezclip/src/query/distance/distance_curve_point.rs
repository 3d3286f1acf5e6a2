//! The global minimum distance from a curve to a point.
//!
//! The minimum of |P(t) - Q| over the whole parameter range is either a
//! stationary point of the distance (a zero of equation 5, see
//! [`crate::query::extrema::extrema_curve_point`]) or an end point / joint of
//! the curve: all are compared. Exact to the tolerance (the parameters are
//! located to tol / |P'|max).

use crate::curve::Curve;
use crate::math::Vec3;
use crate::query::extrema::extrema_curve_point::{stationary_points, Candidate};
use crate::query::{DistanceResult, Place, QueryError, QueryOptions, QueryStats};

/// The closest place on the curve to q and its distance.
pub(crate) fn closest_on_curve(curve: &Curve, q: &Vec3, opts: &QueryOptions, stats: &mut QueryStats) -> Result<Candidate, QueryError> {
    let (stationary, ends) = stationary_points(curve, q, true, opts, stats)?;
    let best = stationary.into_iter().chain(ends).min_by(|a, b| a.distance.total_cmp(&b.distance)).expect("a curve has end points");
    let mut place = best.place;
    place.kind = None;
    place.param_interval = None;
    Ok(Candidate { place, distance: best.distance })
}

/// `distance` between a curve and a point.
pub fn distance_curve_point(curve: &Curve, q: &Vec3, opts: &QueryOptions, stats: &mut QueryStats) -> Result<DistanceResult, QueryError> {
    let best = closest_on_curve(curve, q, opts, stats)?;
    Ok(result_from_gap(best.distance, best.place, Place::at(*q), opts, None))
}

/// A distance result from the gap between two places: within tolerance it
/// is a touching (distance 0, intersects). The closest pair is kept even
/// then: it says where the shapes touch.
pub(crate) fn result_from_gap(gap: f64, a: Place, b: Place, opts: &QueryOptions, signed: Option<f64>) -> DistanceResult {
    let touching = gap <= opts.tolerance;
    DistanceResult { distance: if touching { 0.0 } else { gap }, intersects: touching, closest: Some((a, b)), signed_distance: signed }
}
