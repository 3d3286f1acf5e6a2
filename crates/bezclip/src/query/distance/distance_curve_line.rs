//! Distance between a curve and a line or a segment.
//!
//! A line: as for a plane ([`distance_curve_flat`]). A segment: the least of
//! (a) stationary points of the distance to its line whose foot falls on the
//! segment, (b) the curve's end points and joints (distance to the segment),
//! (c) the closest points of the curve to the segment's two end points —
//! which covers every place the minimum can be.

use crate::curve::Curve;
use crate::math::{self, Vec3};
use crate::query::curve_roots::curve_breakpoints;
use crate::query::distance::distance_curve_plane::distance_curve_flat;
use crate::query::distance::distance_curve_point::{closest_on_curve, result_from_gap};
use crate::query::intersection::intersection_curve_line::intersection_curve_segment;
use crate::query::linear::{stationary, Flat};
use crate::query::{DistanceResult, Place, QueryError, QueryOptions, QueryStats};
use crate::shape::{Line, Segment};

/// `distance` between a curve and an infinite line.
pub fn distance_curve_line(curve: &Curve, line: &Line, opts: &QueryOptions, stats: &mut QueryStats) -> Result<DistanceResult, QueryError> {
    distance_curve_flat(curve, &Flat::from_line(line.origin, line.direction, curve.dim()), opts, stats)
}

fn closest_on_segment(seg: &Segment, x: &Vec3) -> Vec3 {
    let d = math::sub(&seg.to, &seg.from);
    let s = (math::dot(&math::sub(x, &seg.from), &d) / math::dot(&d, &d)).clamp(0.0, 1.0);
    math::add_scaled(&seg.from, &d, s)
}

/// `distance` between a curve and a segment.
pub fn distance_curve_segment(
    curve: &Curve,
    seg: &Segment,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<DistanceResult, QueryError> {
    let hits = intersection_curve_segment(curve, seg, opts, stats)?;
    if let Some(first) = hits.points.into_iter().next() {
        let mut a = first;
        a.tangent = None;
        let b = closest_on_segment(seg, &a.point);
        return Ok(result_from_gap(0.0, a, Place::at(b), opts, None));
    }
    let flat = Flat::from_line(seg.from, math::sub(&seg.to, &seg.from), curve.dim());
    let (st, _) = stationary(curve, &flat, opts, stats)?;
    let mut best: Option<(f64, Place, Vec3)> = None;
    let mut consider = |d: f64, a: Place, b: Vec3| {
        if best.as_ref().is_none_or(|(bd, _, _)| d < *bd) {
            best = Some((d, a, b));
        }
    };
    for c in st {
        let b = closest_on_segment(seg, &c.place.point);
        let mut a = c.place;
        a.kind = None;
        a.param_interval = None;
        consider(math::dist(&a.point, &b), a, b);
    }
    for (t, p) in curve_breakpoints(curve) {
        let b = closest_on_segment(seg, &p);
        consider(math::dist(&p, &b), Place::on_curve(t, p), b);
    }
    for end in [seg.from, seg.to] {
        let c = closest_on_curve(curve, &end, opts, stats)?;
        consider(c.distance, c.place, end);
    }
    let (d, a, b) = best.expect("candidates exist");
    Ok(result_from_gap(d, a, Place::at(b), opts, None))
}
