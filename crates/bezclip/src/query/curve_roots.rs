//! Solving one Bernstein function per curve piece, and merging the answers
//! across pieces: the shared skeleton of every curve kernel.
//!
//! A kernel supplies, for each Bézier piece, the numerator polynomial whose
//! zeros it wants (its denominator is a positive power of W, so signs agree)
//! and the value tolerance that corresponds to the geometric tolerance.
//! Zeros are mapped to the curve parameter; a zero on the joint between two
//! pieces is reported once.

use crate::bernstein::Bernstein;
use crate::bernstein::{abs_coeffs, dot};
use crate::clip::{find_roots, find_roots_with_envelope, Root, RootOptions, Roots};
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

/// The zeros of a kernel's function on a curve, sorted by parameter (a
/// few, held inline).
pub type CurveZeros = smallvec::SmallVec<[CurveZero; 4]>;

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

/// The toolkit's roundoff allowance per basis function (kept here too for
/// the query kernels that import it from this module).
pub use crate::bernstein::FORMATION_ULPS;

/// The roundoff envelope of a polynomial whose terms are bounded
/// coefficientwise by `term_bound` (nonnegative coefficients).
pub fn roundoff_envelope(term_bound: &Bernstein) -> Bernstein {
    term_bound.scale(FORMATION_ULPS * f64::EPSILON * (term_bound.degree() as f64 + 1.0))
}

/// The roundoff envelope of Σ_c y_c·z_c, where each y_c carries a formation
/// error of ε·yb_c and each z_c one of ε·zb_c (coefficientwise):
/// ε·(Σ |y_c|·zb_c + yb_c·|z_c| + (deg + 1)·|y_c|·|z_c|), to first order.
pub fn dot_roundoff_envelope(y: &[Bernstein], yb: &[Bernstein], z: &[Bernstein], zb: &[Bernstein]) -> Bernstein {
    let ya: Vec<Bernstein> = y.iter().map(abs_coeffs).collect();
    let za: Vec<Bernstein> = z.iter().map(abs_coeffs).collect();
    let first = dot(&ya, zb).add(&dot(yb, &za));
    let product = dot(&ya, &za);
    let k = (product.degree() as f64 + 1.0) * f64::EPSILON;
    first.scale(FORMATION_ULPS * f64::EPSILON).add_scaled(&product, FORMATION_ULPS * k)
}

/// Below this geometric size (in units of the tolerance) a stretch of
/// zeros is one point: a cusp, where the curve hardly moves over a range of
/// parameters, is not a stretch of contact.
const POINT_STRETCH_TOLS: f64 = 4.0;

/// All zeros of the per-piece function `build(piece) -> (numerator, envelope)`:
/// the envelope (>= 0) is the tolerance on the numerator at each t, see
/// [`crate::clip::find_roots_with_envelope`]; without one only the roundoff
/// of the piece's own coefficients counts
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
    mut build: impl FnMut(&RationalBezierCurve) -> (Bernstein, Option<Bernstein>),
) -> Result<(CurveZeros, Vec<CurveStretch>), QueryError> {
    let mut zeros = CurveZeros::new();
    let mut stretches: Vec<CurveStretch> = Vec::new();
    for (i, piece) in curve.pieces.iter().enumerate() {
        let (p, envelope) = build(&piece.bezier);
        let mut opts = RootOptions::new(piece.bezier.param_tolerance(tol), 0.0);
        opts.rising_only = rising_only;
        let roots = solve_piece(&p, envelope, &opts, stats)?;
        let mut found: smallvec::SmallVec<[Root; 8]> = smallvec::SmallVec::new();
        for r in roots.roots {
            if r.tangent {
                found.extend(refine_touching(&piece.bezier, r, &opts, stats, &mut build)?);
            } else {
                found.push(r);
            }
        }
        for r in found {
            let t = piece.to_curve_param(r.t);
            let joint = zeros.last().is_some_and(|z| {
                z.piece + 1 == i && r.t <= opts.param_tol && (z.t - t).abs() <= (piece.t1 - piece.t0) * 2.0 * opts.param_tol
            });
            if joint {
                // Found at the end of the previous piece and the start of this one.
                let last = zeros.last_mut().unwrap();
                last.tangent &= r.tangent;
                continue;
            }
            zeros.push(CurveZero { t, piece: i, s: r.t, tangent: r.tangent });
        }
        for iv in roots.zero_intervals {
            let (lo, hi) = piece.bezier.restrict(iv[0], iv[1]).control_box();
            if crate::math::dist(&lo, &hi) <= POINT_STRETCH_TOLS * tol {
                // Geometrically a point: a crossing if p changes sign across it.
                let w = iv[1] - iv[0];
                let (before, after) = (p.eval((iv[0] - w).max(0.0)), p.eval((iv[1] + w).min(1.0)));
                let s = 0.5 * (iv[0] + iv[1]);
                zeros.push(CurveZero { t: piece.to_curve_param(s), piece: i, s, tangent: before * after > 0.0 });
                continue;
            }
            let (t0, t1) = (piece.to_curve_param(iv[0]), piece.to_curve_param(iv[1]));
            match stretches.last_mut() {
                Some(last) if (last.t1 - t0).abs() <= (piece.t1 - piece.t0) * 2.0 * opts.param_tol => last.t1 = t1,
                _ => stretches.push(CurveStretch { t0, t1, piece: i, s0: iv[0] }),
            }
        }
    }
    zeros.sort_by(|a, b| a.t.total_cmp(&b.t));
    Ok((zeros, stretches))
}

fn solve_piece(p: &Bernstein, envelope: Option<Bernstein>, opts: &RootOptions, stats: &mut QueryStats) -> Result<Roots, QueryError> {
    Ok(match envelope {
        None => find_roots(p, opts, stats)?,
        Some(e) if e.degree() < p.degree() => find_roots_with_envelope(p, &e.elevate_to(p.degree()), opts, stats)?,
        Some(e) => find_roots_with_envelope(p, &e, opts, stats)?,
    })
}

/// Width (in the piece's parameter) of the neighbourhood in which a touching
/// is formed afresh; each refinement level shrinks it by this factor again.
const REFINE_WIDTH: f64 = 1.0 / 1024.0;

/// Refinement levels for a touching.
const REFINE_LEVELS: usize = 2;

/// A touching found on a whole piece is judged against an envelope whose
/// roundoff part scales with the piece's coefficients. Formed afresh on a
/// small neighbourhood (the curve restricted first, then the function
/// built), the coefficients are those of the curve near the touching, and
/// the roundoff shrinks with them: a true touching stays one, a shallow
/// crossing pair (a tiny ball the curve passes through) separates.
fn refine_touching(
    bezier: &RationalBezierCurve,
    root: Root,
    opts: &RootOptions,
    stats: &mut QueryStats,
    build: &mut impl FnMut(&RationalBezierCurve) -> (Bernstein, Option<Bernstein>),
) -> Result<Vec<Root>, QueryError> {
    let (mut a, mut b) = (0.0f64, 1.0f64);
    let mut best = vec![root];
    for _ in 0..REFINE_LEVELS {
        let half = 0.5 * REFINE_WIDTH * (b - a);
        let t = best[0].t;
        let (na, nb) = ((t - half).max(a), (t + half).min(b));
        if nb - na <= 4.0 * opts.param_tol {
            break;
        }
        let (p, envelope) = build(&bezier.restrict(na, nb));
        let local = RootOptions { param_tol: opts.param_tol / (nb - na), ..*opts };
        let roots = solve_piece(&p, envelope, &local, stats)?;
        let mapped: Vec<Root> = roots.roots.iter().map(|r| Root { t: na + r.t * (nb - na), tangent: r.tangent }).collect();
        if mapped.is_empty() {
            // The refined function stays clear of zero: no touching after all
            // (unless an end of the neighbourhood was the touching itself).
            return Ok(if roots.zero_intervals.is_empty() { Vec::new() } else { best });
        }
        let still_touching = mapped.len() == 1 && mapped[0].tangent;
        best = mapped;
        (a, b) = (na, nb);
        if !still_touching {
            break;
        }
    }
    Ok(best)
}

/// The end points and piece joints of a curve, as (curve parameter, point).
pub fn curve_breakpoints(curve: &Curve) -> Vec<(f64, Vec3)> {
    let mut out = Vec::with_capacity(curve.pieces.len() + 1);
    for p in &curve.pieces {
        out.push((p.t0, p.bezier.start_point()));
    }
    let last = curve.pieces.last().unwrap();
    out.push((last.t1, last.bezier.end_point()));
    out
}
