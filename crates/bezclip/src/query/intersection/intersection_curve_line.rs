//! Where a curve meets a line or a segment.
//!
//! A line: the zeros of the signed distance in 2D, of the squared distance
//! in 3D ([`crate::query::linear`]). A segment: the line's meeting points
//! whose foot lies on the segment (to within the tolerance).

use crate::curve::Curve;
use crate::math;
use crate::query::linear::{meetings, Flat};
use crate::query::{IntersectResult, QueryError, QueryOptions, QueryStats};
use crate::shape::{Line, Segment};

/// `intersect` of a curve with an infinite line.
pub fn intersection_curve_line(
    curve: &Curve,
    line: &Line,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<IntersectResult, QueryError> {
    let points = meetings(curve, &Flat::from_line(line.origin, line.direction, curve.dim()), opts, stats)?;
    Ok(IntersectResult { intersects: !points.is_empty(), points, inside: Vec::new() })
}

/// `intersect` of a curve with a segment.
pub fn intersection_curve_segment(
    curve: &Curve,
    seg: &Segment,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<IntersectResult, QueryError> {
    let dir = math::sub(&seg.to, &seg.from);
    let len = math::norm(&dir);
    let u = math::scale(&dir, 1.0 / len);
    let points = meetings(curve, &Flat::from_line(seg.from, dir, curve.dim()), opts, stats)?;
    let points: Vec<_> = points
        .into_iter()
        .filter(|p| {
            let along = math::dot(&math::sub(&p.point, &seg.from), &u);
            along >= -opts.tolerance && along <= len + opts.tolerance
        })
        .collect();
    Ok(IntersectResult { intersects: !points.is_empty(), points, inside: Vec::new() })
}
