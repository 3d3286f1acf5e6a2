//! `extrema` of the signed distance from a curve to a plane (equations 6, 7).

use crate::curve::Curve;
use crate::query::extrema::extrema_curve_point::assemble_extrema;
use crate::query::linear::{stationary, Flat};
use crate::query::{ExtremaResult, QueryError, QueryOptions, QueryStats};
use crate::shape::Plane;

/// Every stationary point of the signed distance n·(P(t) - o), and its
/// global min and max (end points included).
pub fn extrema_curve_plane(curve: &Curve, plane: &Plane, opts: &QueryOptions, stats: &mut QueryStats) -> Result<ExtremaResult, QueryError> {
    let flat = Flat::Hyperplane { normal: plane.unit_normal(), origin: plane.origin };
    let (st, ends) = stationary(curve, &flat, opts, stats)?;
    Ok(assemble_extrema(st, ends))
}
