//! Stationary points of the distance from a curve to a point (equation 5).
//!
//! With Y = X - Q·W the numerators of P(t) - Q and H = X'W - XW' those of
//! P'(t)·W², the tangency condition of the paper,
//!
//! ```text
//! q(t) = P'(t)·(P(t) - Q) = Σ_c Y_c(t) H_c(t) / W(t)³,
//! ```
//!
//! has the sign of D'(t) for D = |P - Q|², and its numerator is a Bernstein
//! polynomial of degree 3n - 1 (2n - 1 for a polynomial curve). Its zeros are
//! the stationary points; the sign of q on either side classifies each as a
//! min or max (no sign change: a degenerate stationary point, "saddle").
//! A point at the center of a circular arc makes q vanish identically: that
//! stretch is reported once, as a `param_interval`.
//! Tolerance: parameters to tol / |P'|max, so points are within tol.

use crate::curve::Curve;
use crate::math::{self, Vec3};
use crate::query::curve_roots::{curve_breakpoints, dot_roundoff_envelope, zeros_on_curve};
use crate::query::{ExtremaResult, ExtremumKind, Place, QueryError, QueryOptions, QueryStats};

/// A stationary point or end point of the distance, with its distance.
#[derive(Clone, Debug)]
pub struct Candidate {
    /// The place.
    pub place: Place,
    /// Its (signed, for flats) distance.
    pub distance: f64,
}

/// Every stationary point of |P(t) - q| plus the end points and joints
/// (with `kind == None`). The global minimum alone needs only the rising
/// zeros, without the envelope that decides touchings: see
/// [`crate::query::distance::distance_curve_point`].
fn stationary_points(
    curve: &Curve,
    q: &Vec3,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<(Vec<Candidate>, Vec<Candidate>), QueryError> {
    let (zeros, stretches) = zeros_on_curve(curve, opts.tolerance, false, stats, |piece| {
        let poly = piece.tangency_numerator(q);
        let d = piece.dim();
        let y = piece.offset_numerators(q);
        let yb = piece.offset_term_bounds(q);
        let envelope = dot_roundoff_envelope(&y[..d], &yb[..d], &piece.hodograph_numerators()[..d], &piece.hodograph_term_bounds()[..d]);
        (poly, Some(envelope))
    })?;
    let mut stationary = Vec::with_capacity(zeros.len() + stretches.len());
    for z in &zeros {
        let piece = &curve.pieces[z.piece];
        let p = piece.bezier.eval(z.s);
        let kind = classify(curve, q, z.t, opts);
        let mut place = Place::on_curve(z.t, p);
        place.kind = Some(kind);
        stationary.push(Candidate { distance: math::dist(&p, q), place });
    }
    for s in &stretches {
        let p = curve.pieces[s.piece].bezier.eval(s.s0);
        let mut place = Place::on_curve(s.t0, p);
        place.param_interval = Some([s.t0, s.t1]);
        place.kind = Some(ExtremumKind::Saddle);
        stationary.push(Candidate { distance: math::dist(&p, q), place });
    }
    let ends = curve_breakpoints(curve)
        .into_iter()
        .map(|(t, p)| Candidate { distance: math::dist(&p, q), place: Place::on_curve(t, p) })
        .collect();
    Ok((stationary, ends))
}

/// min / max / saddle from the distance on either side of t.
fn classify(curve: &Curve, q: &Vec3, t: f64, opts: &QueryOptions) -> ExtremumKind {
    let (t_start, t_end) = curve.domain();
    let d0 = math::dist(&curve.eval(t), q);
    // Probe at a step where the change in distance is well above roundoff.
    let h = (t_end - t_start) * 1e-4;
    let side = |tt: f64| -> Option<f64> {
        if tt < t_start || tt > t_end {
            None
        } else {
            Some(math::dist(&curve.eval(tt), q) - d0)
        }
    };
    let (l, r) = (side(t - h), side(t + h));
    let eps = opts.tolerance * 1e-3;
    let up = |x: Option<f64>| x.map(|v| v > eps);
    let down = |x: Option<f64>| x.map(|v| v < -eps);
    match (l, r) {
        _ if up(l).unwrap_or(true) && up(r).unwrap_or(true) => ExtremumKind::Min,
        _ if down(l).unwrap_or(true) && down(r).unwrap_or(true) => ExtremumKind::Max,
        _ => ExtremumKind::Saddle,
    }
}

/// `extrema` of a curve against a point: every stationary point of the
/// distance, and the global min and max with end points included.
pub fn extrema_curve_point(curve: &Curve, q: &Vec3, opts: &QueryOptions, stats: &mut QueryStats) -> Result<ExtremaResult, QueryError> {
    let (stationary, ends) = stationary_points(curve, q, opts, stats)?;
    Ok(assemble_extrema(stationary, ends))
}

/// The extrema list sorted by parameter, and the global min and max among
/// stationary points and ends (min/max kind set on those two).
pub(crate) fn assemble_extrema(mut stationary: Vec<Candidate>, ends: Vec<Candidate>) -> ExtremaResult {
    stationary.sort_by(|a, b| a.place.param[0].total_cmp(&b.place.param[0]));
    let all = stationary.iter().chain(ends.iter());
    let min = all.clone().min_by(|a, b| a.distance.total_cmp(&b.distance)).unwrap();
    let max = all.max_by(|a, b| a.distance.total_cmp(&b.distance)).unwrap();
    let mut min_place = min.place.clone();
    min_place.kind = Some(ExtremumKind::Min);
    let mut max_place = max.place.clone();
    max_place.kind = Some(ExtremumKind::Max);
    ExtremaResult { extrema: stationary.into_iter().map(|c| c.place).collect(), min: min_place, max: max_place }
}
