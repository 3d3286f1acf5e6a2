//! `extrema` of the distance from a curve to a line: the signed distance in
//! 2D (equations 6, 7), the distance in 3D.

use crate::curve::Curve;
use crate::query::extrema::extrema_curve_point::assemble_extrema;
use crate::query::linear::{stationary, Flat};
use crate::query::{ExtremaResult, QueryError, QueryOptions, QueryStats};
use crate::shape::Line;

/// Every stationary point of the (signed, in 2D) distance to the line, and
/// the global min and max (end points included).
pub fn extrema_curve_line(curve: &Curve, line: &Line, opts: &QueryOptions, stats: &mut QueryStats) -> Result<ExtremaResult, QueryError> {
    let flat = Flat::from_line(line.origin, line.direction, curve.dim());
    let (st, ends) = stationary(curve, &flat, opts, stats)?;
    Ok(assemble_extrema(st, ends))
}
