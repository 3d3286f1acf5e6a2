//! The global minimum distance from a curve to a point.
//!
//! The minimum of |P(t) - Q| over the whole parameter range is either a
//! stationary point of the distance (a zero of equation 5, see
//! [`crate::query::extrema::extrema_curve_point`]) or an end point / joint of
//! the curve: all are compared. Exact to the tolerance (the parameters are
//! located to tol / |P'|max).

use crate::curve::Curve;
use crate::math::{self, Vec3};
use crate::query::curve_roots::zeros_on_curve;
use crate::query::extrema::extrema_curve_point::Candidate;
use crate::query::{DistanceResult, Place, QueryError, QueryOptions, QueryStats};

/// The closest place on the curve to q and its distance: the nearest of the
/// local minima (rising zeros of the tangency numerator), the stretches of
/// equal distance and the end points and joints, the first of equals in
/// that order. Only the winner becomes a [`Place`].
pub(crate) fn closest_on_curve(curve: &Curve, q: &Vec3, opts: &QueryOptions, stats: &mut QueryStats) -> Result<Candidate, QueryError> {
    let (zeros, stretches) = zeros_on_curve(curve, opts.tolerance, true, stats, |piece| (piece.tangency_numerator(q), None))?;
    let mut best = (f64::INFINITY, 0.0, [0.0; 3]);
    let mut consider = |t: f64, p: Vec3| {
        let d = math::dist(&p, q);
        if d < best.0 {
            best = (d, t, p);
        }
    };
    for z in &zeros {
        consider(z.t, curve.pieces[z.piece].bezier.eval(z.s));
    }
    for s in &stretches {
        consider(s.t0, curve.pieces[s.piece].bezier.eval(s.s0));
    }
    for piece in &curve.pieces {
        consider(piece.t0, piece.bezier.start_point());
    }
    let last = curve.pieces.last().expect("a curve has a piece");
    consider(last.t1, last.bezier.end_point());
    let (distance, t, p) = best;
    Ok(Candidate { place: Place::on_curve(t, p), distance })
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
