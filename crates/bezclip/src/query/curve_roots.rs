//! Solving one Bernstein function per curve piece, and merging the answers
//! across pieces: the shared skeleton of every curve kernel.
//!
//! A kernel supplies, for each Bézier piece, the numerator polynomial whose
//! zeros it wants (its denominator is a positive power of W, so signs agree)
//! and the value tolerance that corresponds to the geometric tolerance.
//! Zeros are mapped to the curve parameter; a zero on the joint between two
//! pieces is reported once.

use crate::bernstein::Bernstein;
use crate::clip::{find_roots, RootOptions};
use crate::curve::{Curve, RationalBezierCurve};
use crate::math::Vec3;

use super::{QueryError, QueryStats};

/// A zero of a kernel's function on a curve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurveZero {
    /// Curve parameter.
    pub t: f64,
    /// Piece index.
    pub piece: usize,
    /// Local parameter in the piece.
    pub s: f64,
    /// A touching (no sign change).
    pub tangent: bool,
}

/// A stretch where the function is zero within tolerance, in curve parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurveStretch {
    /// Start (curve parameter).
    pub t0: f64,
    /// End (curve parameter).
    pub t1: f64,
    /// Piece index of the start.
    pub piece: usize,
    /// Local start in that piece.
    pub s0: f64,
}

/// All zeros of the per-piece function `build(piece) -> (numerator, value_tol)`
/// (only the rising ones with `rising_only`: the minima of a function whose
/// derivative has that numerator).
///
/// `tol` is the geometric tolerance; each piece's parameter tolerance is
/// `tol / speed bound` of that piece.
pub fn zeros_on_curve(
    curve: &Curve,
    tol: f64,
    rising_only: bool,
    stats: &mut QueryStats,
    mut build: impl FnMut(&RationalBezierCurve) -> (Bernstein, f64),
) -> Result<(Vec<CurveZero>, Vec<CurveStretch>), QueryError> {
    let mut zeros: Vec<CurveZero> = Vec::new();
    let mut stretches: Vec<CurveStretch> = Vec::new();
    for (i, piece) in curve.pieces.iter().enumerate() {
        let (p, vt) = build(&piece.bezier);
        let mut opts = RootOptions::new(piece.bezier.param_tolerance(tol), vt);
        opts.rising_only = rising_only;
        let roots = find_roots(&p, &opts, stats)?;
        for r in roots.roots {
            let t = piece.to_curve_param(r.t);
            let joint = zeros.last().is_some_and(|z| z.piece + 1 == i && r.t <= opts.param_tol && (z.t - t).abs() <= (piece.t1 - piece.t0) * 2.0 * opts.param_tol);
            if joint {
                // Found at the end of the previous piece and the start of this one.
                let last = zeros.last_mut().unwrap();
                last.tangent &= r.tangent;
                continue;
            }
            zeros.push(CurveZero { t, piece: i, s: r.t, tangent: r.tangent });
        }
        for iv in roots.zero_intervals {
            let (t0, t1) = (piece.to_curve_param(iv[0]), piece.to_curve_param(iv[1]));
            match stretches.last_mut() {
                Some(last) if (last.t1 - t0).abs() <= (piece.t1 - piece.t0) * 2.0 * opts.param_tol => last.t1 = t1,
                _ => stretches.push(CurveStretch { t0, t1, piece: i, s0: iv[0] }),
            }
        }
    }
    Ok((zeros, stretches))
}

/// The end points and piece joints of a curve, as (curve parameter, point).
pub fn curve_breakpoints(curve: &Curve) -> Vec<(f64, Vec3)> {
    let mut out = Vec::with_capacity(curve.pieces.len() + 1);
    for p in &curve.pieces {
        out.push((p.t0, p.bezier.eval(0.0)));
    }
    let last = curve.pieces.last().unwrap();
    out.push((last.t1, last.bezier.eval(1.0)));
    out
}

/// min over the piece of W(t)² from the coefficients (W > 0), the factor that
/// turns a tolerance on a value into one on its homogeneous numerator.
pub fn min_weight_squared(piece: &RationalBezierCurve) -> f64 {
    let (lo, _) = piece.weight().bounds();
    lo * lo
}
