//! A step-by-step replay of Bézier clipping, for teaching and for the
//! playground's figure 1 (the clipping of e(t) = |P(t) - c|² - R²).
//!
//! [`trace_roots`] runs Nishita's textbook loop on one Bernstein polynomial
//! and records every step: the hull of the control polygon of the current
//! piece is clipped against the band |y| <= `band` ([`clip_to_band`]); a
//! miss discards the piece, a clip that removes less than
//! [`MIN_CLIP_REDUCTION`] of it splits it in two, otherwise the piece is
//! restricted to the clipped interval ([`Bernstein::restrict`]). A piece
//! narrower than `param_tol` is a root. This is the plain algorithm of the
//! paper; [`super::find_roots`] is the production solver (touchings,
//! envelopes, Newton finish) and is what queries use. Each step keeps the
//! control polygon of its piece, so a viewer can draw the hull it clipped.

use super::hull::clip_to_band;
use super::MIN_CLIP_REDUCTION;
use crate::bernstein::Bernstein;

/// What one step did to its piece \[t0, t1\].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TraceAction {
    /// The hull missed the band: no root in the piece.
    Discard,
    /// The piece was narrowed to \[t0, t1\] (global parameters).
    Clip {
        /// New start.
        t0: f64,
        /// New end.
        t1: f64,
    },
    /// The clip removed too little: split in two at `at`.
    Split {
        /// Split parameter (global).
        at: f64,
    },
    /// The piece is narrower than the parameter tolerance: a root at its middle.
    Root {
        /// The root (global parameter).
        t: f64,
    },
}

/// One step of the replay.
#[derive(Clone, Debug, PartialEq)]
pub struct TraceStep {
    /// Start of the piece the step worked on (global parameter).
    pub t0: f64,
    /// End of the piece.
    pub t1: f64,
    /// Bernstein coefficients of the piece on \[t0, t1\] (its control polygon).
    pub coeffs: Vec<f64>,
    /// What the step did.
    pub action: TraceAction,
    /// For a [`TraceAction::Root`] step: the index in [`Trace::roots`] of the
    /// root it belongs to (pieces of one root's band share it).
    pub root_index: Option<usize>,
}

/// The whole replay: every step in order and the roots found.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trace {
    /// Steps in the order they ran (depth first, left piece first).
    pub steps: Vec<TraceStep>,
    /// Roots, increasing.
    pub roots: Vec<f64>,
    /// True when `max_steps` stopped the replay before it finished.
    pub truncated: bool,
}

/// Replays the clipping of `p` on \[0, 1\] (band `band` >= 0 on the values,
/// roots to `param_tol` > 0 in t), at most `max_steps` steps. A root piece
/// within `param_tol` of the previous root's pieces, or with |p| <= `band`
/// halfway between, is that root (reported at the middle of the stretch).
pub fn trace_roots(p: &Bernstein, band: f64, param_tol: f64, max_steps: usize) -> Trace {
    let param_tol = if param_tol.is_finite() && param_tol > 0.0 { param_tol } else { 1e-12 };
    let mut trace = Trace::default();
    // Depth-first stack of (t0, t1, coefficients on [t0, t1]); right piece below left.
    let mut stack: Vec<(f64, f64, Bernstein)> = vec![(0.0, 1.0, p.clone())];
    let mut last_root_piece: Option<(f64, f64)> = None;
    while let Some((t0, t1, piece)) = stack.pop() {
        if trace.steps.len() >= max_steps {
            trace.truncated = true;
            break;
        }
        let coeffs = piece.coeffs().to_vec();
        let width = t1 - t0;
        // A piece inside the band (every coefficient within it, so the whole
        // graph) is within tolerance of zero: a root, as is a piece narrower
        // than the parameter tolerance.
        let action = if width <= param_tol || piece.coeffs().iter().all(|c| c.abs() <= band) {
            TraceAction::Root { t: 0.5 * (t0 + t1) }
        } else {
            match clip_to_band(piece.coeffs(), band) {
                None => TraceAction::Discard,
                Some((a, b)) if b - a > 1.0 - MIN_CLIP_REDUCTION => TraceAction::Split { at: t0 + 0.5 * width },
                Some((a, b)) => TraceAction::Clip { t0: t0 + a * width, t1: t0 + b * width },
            }
        };
        let mut root_index = None;
        match action {
            TraceAction::Discard => {}
            TraceAction::Root { t } => match (trace.roots.last_mut(), last_root_piece.as_mut()) {
                // The band holds a stretch of t around each root, which clipping
                // leaves as several narrow pieces: a root piece that touches the
                // previous one, or with p inside the band halfway between, is the
                // same root.
                (Some(r), Some(span)) if t0 <= span.1 + param_tol || p.eval(0.5 * (span.1 + t0)).abs() <= band => {
                    span.1 = span.1.max(t1);
                    *r = 0.5 * (span.0 + span.1);
                    root_index = Some(trace.roots.len() - 1);
                }
                _ => {
                    trace.roots.push(t);
                    last_root_piece = Some((t0, t1));
                    root_index = Some(trace.roots.len() - 1);
                }
            },
            TraceAction::Split { at } => {
                let (left, right) = piece.split_at(0.5);
                stack.push((at, t1, right));
                stack.push((t0, at, left));
            }
            TraceAction::Clip { t0: a, t1: b } => {
                let (la, lb) = ((a - t0) / width, (b - t0) / width);
                stack.push((a, b, piece.restrict(la, lb)));
            }
        }
        trace.steps.push(TraceStep { t0, t1, coeffs, action, root_index });
    }
    trace
}

/// The replay for figure 1: e(t) = |P(t) - c|² - R² on each Bézier piece of
/// `curve` (numerator N_e of degree 2n, see
/// [`sphere_test_numerator`](crate::query::touches::touches_curve_sphere::sphere_test_numerator)),
/// with band 2·R·tol·min W² (|P - c| - R within `tol`) and parameter
/// tolerance tol / speed bound; one [`Trace`] per piece, in the piece's own
/// parameter s in \[0, 1\] (curve parameter t = t0 + s·(t1 - t0)).
pub fn trace_curve_sphere(curve: &crate::curve::Curve, sphere: &crate::shape::Sphere, tol: f64, max_steps: usize) -> Vec<Trace> {
    curve
        .pieces
        .iter()
        .map(|piece| {
            let p = crate::query::touches::touches_curve_sphere::sphere_test_numerator(&piece.bezier, sphere);
            let w_min = piece.bezier.weight().bounds().0;
            let band = 2.0 * sphere.radius * tol * w_min * w_min;
            trace_roots(&p, band, piece.bezier.param_tolerance(tol), max_steps)
        })
        .collect()
}
