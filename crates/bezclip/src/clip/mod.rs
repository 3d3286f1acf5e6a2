//! Bézier clipping: every zero in \[0, 1\] of a Bernstein polynomial.
//!
//! # How it works
//!
//! A piece of p (its coefficients on a sub-interval \[a, b\]) is examined:
//!
//! 1. **Sign test.** If every coefficient exceeds the value tolerance (or every
//!    one is below its negative), |p| > tolerance on the piece: no zero.
//! 2. **One crossing.** If the ends lie beyond the tolerance on opposite
//!    sides and the coefficients of p - tol and of p + tol each change sign
//!    once, Descartes' rule of signs (valid in the Bernstein basis) proves a
//!    single zero within tolerance, a crossing: it is polished by Newton's
//!    method inside the bracket at once (no clipping, no splitting).
//! 3. **Monotone piece.** If the differences c_{k+1} - c_k have one sign, p is
//!    monotone: it has a zero iff its end values differ in sign; that zero is
//!    simple and is polished by Newton's method inside the bracket
//!    ([`converge_monotone`]).
//! 4. **Convex or concave piece.** If the second differences have one sign
//!    and the end values differ in sign, p has exactly one zero, simple: it is
//!    polished like a monotone piece's. Otherwise
//!    p' is monotone and has one zero t*: the piece is split there into two
//!    monotone halves. If p(t*) is zero to within the value tolerance (and no
//!    deeper than roundoff) it is a touching: one zero with `tangent: true`.
//!    This is what keeps double roots from crawling: plain clipping converges
//!    only linearly at a double root, but the zero of p' is simple.
//! 5. **Otherwise clip** (the first piece, all of \[0, 1\], is split in two
//!    at once instead: its zeros are usually spread out). The convex hull of the control polygon meets the band
//!    |y| <= tolerance on \[lo, hi\] ([`hull::clip_to_band`]); the piece is
//!    restricted to it. When a clip removes less than [`MIN_CLIP_REDUCTION`]
//!    of the piece (several zeros, or none yet proven), it is split in two.
//!
//! Every reported zero is isolated: it comes from a monotone piece with a
//! sign change, from a convex piece's checked touching, or (only when a
//! piece shrinks below the parameter tolerance without resolving, e.g. at a
//! triple root) from that tiny piece, flagged tangent when no sign changes.
//!
//! A polynomial within the value tolerance of zero on all of \[0, 1\] is
//! reported as one zero interval (a curve lying on a circle), never as a
//! swarm of points. Inside \[0, 1\] the solver resolves the structure
//! instead (a polynomial has finitely many sign changes), and zeros between
//! which |p| stays within tolerance are merged into one.
//!
//! # Limits
//! Iteration caps are the named constants below; reaching one is a
//! [`SolveError`], never a silent guess.
//!
//! Reference: T. W. Sederberg and T. Nishita, "Curve intersection using
//! Bézier clipping", CAD 22(9), 1990, doi:10.1016/0010-4485(90)90039-F.

pub mod bivariate;
pub mod hull;
pub mod trace;

use crate::bernstein::{
    coeff_bounds, eval_coeffs, restrict_in_place, restrict_pair_in_place, split_in_place, Bernstein, Coeffs, HornerJet,
};
use smallvec::{Array, SmallVec};

/// A clip must remove at least this share of a piece, else the piece is split
/// in two (Sederberg and Nishita use 20 %).
pub const MIN_CLIP_REDUCTION: f64 = 0.2;

/// Most pieces one solve may examine. A degree-n polynomial has at most n
/// zeros, and each needs a handful of pieces; 2^14 is far beyond any sane
/// input and bounds the work on pathological ones.
pub const MAX_PIECES: usize = 1 << 14;

/// Roundoff allowance (a de Casteljau evaluation errs by about n ulps of max|c|): values below `ROUNDOFF_ULPS · ε · (n+1) · max|c|`
/// cannot be told from zero.
pub const ROUNDOFF_ULPS: f64 = 2.0;

/// Tolerances of a solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RootOptions {
    /// Parameter tolerance: zeros are located to within this width in t.
    pub param_tol: f64,
    /// Value tolerance: |p(t)| <= value_tol counts as zero (a touching).
    pub value_tol: f64,
    /// Only zeros where p rises through zero (from - to +): the minima of a
    /// function whose derivative is p. Touchings are then skipped too.
    pub rising_only: bool,
}

impl RootOptions {
    /// Options with both tolerances (negative or non-finite values are clamped
    /// to the machine floor).
    pub fn new(param_tol: f64, value_tol: f64) -> Self {
        let floor = 4.0 * f64::EPSILON;
        let param_tol = if param_tol.is_finite() && param_tol > floor { param_tol } else { floor };
        let value_tol = if value_tol.is_finite() && value_tol > 0.0 { value_tol } else { 0.0 };
        Self { param_tol, value_tol, rising_only: false }
    }

    /// The same options, keeping only rising zeros (see [`RootOptions::rising_only`]).
    pub fn rising(mut self) -> Self {
        self.rising_only = true;
        self
    }
}

impl Default for RootOptions {
    fn default() -> Self {
        Self::new(1e-12, 0.0)
    }
}

/// A zero of p in \[0, 1\].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Root {
    /// Where.
    pub t: f64,
    /// True when p touches zero without changing sign (a double root, or a
    /// near-zero within the value tolerance).
    pub tangent: bool,
}

/// All zeros of p on \[0, 1\].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Roots {
    /// Isolated zeros, sorted by t, each once.
    pub roots: SmallVec<[Root; 4]>,
    /// Stretches where p is zero within the value tolerance, sorted.
    pub zero_intervals: Vec<[f64; 2]>,
}

/// Work counters, reported as FORMAT.md `stats`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SolveStats {
    /// Times a function was split in two.
    pub subdivisions: u64,
    /// Convex-hull clipping steps.
    pub clips: u64,
    /// Newton steps polishing a root inside a bracket that clipping proved.
    pub newton_steps: u64,
}

impl SolveStats {
    /// Adds another solve's counts.
    pub fn absorb(&mut self, other: SolveStats) {
        self.subdivisions += other.subdivisions;
        self.clips += other.clips;
        self.newton_steps += other.newton_steps;
    }
}

/// Why a solve stopped without an answer.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// More than [`MAX_PIECES`] pieces: the polynomial is pathological (huge
    /// degree with many near-zeros). How to fix: lower the degree, or loosen
    /// the tolerance.
    #[error("root isolation examined more than {pieces} pieces without finishing")]
    TooManyPieces {
        /// The cap that was reached.
        pieces: usize,
    },
    /// A monotone piece did not converge within [`MAX_NEWTON_STEPS`].
    #[error("clipping did not converge on [{lo}, {hi}]")]
    NoConvergence {
        /// Piece start.
        lo: f64,
        /// Piece end.
        hi: f64,
    },
}

/// A piece of p on \[a, b\]: its coefficients and, with an envelope, the
/// envelope's after them, in one buffer whose inline size `A` the solver
/// picks by degree (so that moving a piece moves few bytes).
struct Piece<A: Array<Item = f64>> {
    v: SmallVec<A>,
    /// Number of coefficients of p (degree + 1).
    n1: usize,
    a: f64,
    b: f64,
}

/// The value tolerance of one piece: `opts.value_tol`, plus the envelope,
/// plus the roundoff of the piece's own coefficients.
struct PieceTolerance {
    /// A bound over the whole piece (for the sign test and the band).
    max: f64,
    /// The roundoff part alone.
    roundoff: f64,
}

impl<A: Array<Item = f64>> Piece<A> {
    /// Coefficients of p on \[a, b\].
    fn c(&self) -> &[f64] {
        &self.v[..self.n1]
    }

    /// Coefficients of the tolerance envelope on \[a, b\] (empty: none).
    fn e(&self) -> &[f64] {
        &self.v[self.n1..]
    }

    fn tolerance(&self, opts: &RootOptions) -> PieceTolerance {
        self.tolerance_and_bounds(opts).0
    }

    /// The tolerance, and the least and greatest coefficient of p (from
    /// the same pass: the roundoff scales with the largest magnitude).
    fn tolerance_and_bounds(&self, opts: &RootOptions) -> (PieceTolerance, (f64, f64)) {
        let n = self.n1 as f64;
        let (lo, hi) = coeff_bounds(self.c());
        let roundoff = ROUNDOFF_ULPS * f64::EPSILON * n * hi.max(-lo);
        let env = self.e().iter().fold(0.0f64, |m, x| m.max(*x));
        (PieceTolerance { max: opts.value_tol + env + roundoff, roundoff }, (lo, hi))
    }

    /// The tolerance at local s (the envelope evaluated there).
    fn tolerance_at(&self, s: f64, opts: &RootOptions, tol: &PieceTolerance) -> f64 {
        let env = if self.e().is_empty() { 0.0 } else { eval_coeffs(self.e(), s) };
        opts.value_tol + env + tol.roundoff
    }

    fn restrict(&mut self, l: f64, h: f64) {
        let (c, e) = self.v.split_at_mut(self.n1);
        if e.is_empty() {
            restrict_in_place(c, l, h);
        } else {
            restrict_pair_in_place(c, e, l, h);
        }
        let width = self.b - self.a;
        let (a, b) = (self.a + l * width, self.a + h * width);
        self.a = a;
        self.b = b.max(a);
    }
}

/// Every zero of `p` on \[0, 1\].
///
/// Returns isolated zeros (sorted, each once, touchings flagged `tangent`) and
/// stretches where p is zero within `opts.value_tol`. Cost: a few clipping
/// steps per zero, each O(n²) for degree n.
///
/// ```
/// use bezclip::bernstein::Bernstein;
/// use bezclip::clip::{find_roots, RootOptions, SolveStats};
/// // (t - 1/4)(t - 3/4) in the degree-2 Bernstein basis.
/// let p = Bernstein::new(&[0.1875, -0.3125, 0.1875]);
/// let mut stats = SolveStats::default();
/// let r = find_roots(&p, &RootOptions::new(1e-14, 0.0), &mut stats).unwrap();
/// assert_eq!(r.roots.len(), 2);
/// assert!((r.roots[0].t - 0.25).abs() < 1e-12 && (r.roots[1].t - 0.75).abs() < 1e-12);
/// ```
pub fn find_roots(p: &Bernstein, opts: &RootOptions, stats: &mut SolveStats) -> Result<Roots, SolveError> {
    solve(p, None, opts, stats)
}

/// Every zero of `p` on \[0, 1\], where |p(t)| <= `opts.value_tol` +
/// `envelope(t)` counts as zero.
///
/// The envelope (>= 0 on \[0, 1\]) is a tolerance that varies along t: a
/// geometric tolerance carried into p's units (for |P - c|² - R² with
/// denominator W², 2·R·tol·W(t)²) plus a bound on the roundoff with which p's
/// coefficients were formed. It is restricted along with p, so decisions are
/// local: a touching where W is large and a crossing where W is tiny are both
/// judged at their own scale.
///
/// # Panics
/// If the envelope's degree differs from p's.
pub fn find_roots_with_envelope(
    p: &Bernstein,
    envelope: &Bernstein,
    opts: &RootOptions,
    stats: &mut SolveStats,
) -> Result<Roots, SolveError> {
    assert_eq!(p.degree(), envelope.degree(), "the envelope must have the degree of the polynomial");
    solve(p, Some(envelope), opts, stats)
}

/// The piece of `p` (and of its envelope) on \[a, b\], from their
/// coefficients there.
fn piece_of<A: Array<Item = f64>>(p: &[f64], envelope: Option<&[f64]>, a: f64, b: f64) -> Piece<A> {
    let mut v: SmallVec<A> = SmallVec::from_slice(p);
    if let Some(e) = envelope {
        v.extend_from_slice(e);
    }
    Piece { v, n1: p.len(), a, b }
}

/// [`solve_with`] with the inline size of a piece picked by the number of
/// coefficients it carries.
fn solve(p: &Bernstein, envelope: Option<&Bernstein>, opts: &RootOptions, stats: &mut SolveStats) -> Result<Roots, SolveError> {
    let carried = p.coeffs().len() * if envelope.is_some() { 2 } else { 1 };
    match carried {
        0..=8 => solve_with::<[f64; 8]>(p, envelope, opts, stats),
        9..=16 => solve_with::<[f64; 16]>(p, envelope, opts, stats),
        _ => solve_with::<[f64; 32]>(p, envelope, opts, stats),
    }
}

fn solve_with<A: Array<Item = f64>>(
    p: &Bernstein,
    envelope: Option<&Bernstein>,
    opts: &RootOptions,
    stats: &mut SolveStats,
) -> Result<Roots, SolveError> {
    let mut out = Roots::default();
    let top: Piece<A> = piece_of(p.coeffs(), envelope.map(|e| e.coeffs()), 0.0, 1.0);
    if within_tolerance(&top, opts) {
        out.zero_intervals.push([0.0, 1.0]);
        return Ok(out);
    }
    // The pieces still to examine. The one on top is examined where it lies:
    // a clip restricts it in place, a split leaves its right half there and
    // pushes the left one, so a piece moves only when a split pushes it.
    let mut work: SmallVec<[Piece<A>; 8]> = SmallVec::new();
    work.push(top);
    let mut examined = 0usize;
    while let Some(piece) = work.last_mut() {
        examined += 1;
        if examined > MAX_PIECES {
            return Err(SolveError::TooManyPieces { pieces: MAX_PIECES });
        }
        let (tol, (lo, hi)) = piece.tolerance_and_bounds(opts);
        let vt = tol.max;
        if lo > vt || hi < -vt {
            drop_top(&mut work);
            continue;
        }
        if one_crossing(piece, opts, &tol) {
            monotone_piece(piece, None, opts, &tol, stats, &mut out)?;
            drop_top(&mut work);
            continue;
        }
        match shape_of(piece.c(), tol.roundoff) {
            Shape::Monotone => {
                monotone_piece(piece, None, opts, &tol, stats, &mut out)?;
                drop_top(&mut work);
                continue;
            }
            Shape::Convex(sign) => {
                match convex_piece(piece, sign, opts, &tol, stats, &mut out)? {
                    Some(s) => split_top(&mut work, s),
                    None => drop_top(&mut work),
                }
                continue;
            }
            Shape::General => {}
        }
        let width = piece.b - piece.a;
        if width <= opts.param_tol {
            tiny_piece(piece, opts, &tol, &mut out);
            drop_top(&mut work);
            continue;
        }
        if examined == 1 {
            // The whole of [0, 1] with several sign variations: its zeros are
            // usually spread out, and a clip here removed under 20 % in two
            // thirds of the W1 queries; split at once.
            stats.subdivisions += 1;
            split_top(&mut work, 0.5);
            continue;
        }
        stats.clips += 1;
        let Some((l, h)) = hull::clip_to_band(piece.c(), vt) else {
            drop_top(&mut work);
            continue;
        };
        if l > 0.0 || h < 1.0 {
            piece.restrict(l, h);
        }
        if h - l <= 1.0 - MIN_CLIP_REDUCTION {
            // Clipped enough: examine it again where it lies.
            continue;
        }
        if piece.b - piece.a <= opts.param_tol {
            let tol = piece.tolerance(opts);
            tiny_piece(piece, opts, &tol, &mut out);
            drop_top(&mut work);
        } else {
            stats.subdivisions += 1;
            split_top(&mut work, 0.5);
        }
    }
    finish(&mut out, p, envelope, opts);
    Ok(out)
}

/// True when every coefficient lies within the tolerance of the same index:
/// p is zero within tolerance on the whole piece.
fn within_tolerance<A: Array<Item = f64>>(piece: &Piece<A>, opts: &RootOptions) -> bool {
    let tol = piece.tolerance(opts);
    piece.c().iter().enumerate().all(|(k, c)| c.abs() <= opts.value_tol + tol.roundoff + piece.e().get(k).copied().unwrap_or(0.0))
}

/// True when the piece provably holds exactly one zero within tolerance, a
/// crossing: its ends lie beyond the tolerance on opposite sides, and both
/// p - E and p + E (E the piece's tolerance, coefficientwise) have one sign
/// variation in their coefficients, hence (Descartes' rule of signs for the
/// Bernstein basis) exactly one zero each; so {|p| <= E} is one interval
/// and p crosses zero once in it.
fn one_crossing<A: Array<Item = f64>>(piece: &Piece<A>, opts: &RootOptions, tol: &PieceTolerance) -> bool {
    let (c, e) = (piece.c(), piece.e());
    let n = c.len() - 1;
    let base = opts.value_tol + tol.roundoff;
    let band = |k: usize| if e.is_empty() { base } else { base + e[k] };
    let (c0, cn) = (c[0], c[n]);
    if c0 * cn >= 0.0 || c0.abs() <= band(0) || cn.abs() <= band(n) {
        return false;
    }
    // Sign variations of p - E and p + E together, in one pass. An interior
    // coefficient exactly zero counts as positive: that can only add
    // variations to the count that skips it (the ends are nonzero, of
    // opposite signs, so both counts are odd), so a count of one is exact.
    let (mut down, mut up) = (0, 0);
    let (mut last_down, mut last_up) = (c0 - band(0) < 0.0, c0 + band(0) < 0.0);
    for (k, &ck) in c.iter().enumerate().skip(1) {
        let b = band(k);
        let (vd, vu) = (ck - b < 0.0, ck + b < 0.0);
        down += usize::from(vd != last_down);
        up += usize::from(vu != last_up);
        (last_down, last_up) = (vd, vu);
    }
    down == 1 && up == 1
}

enum Shape {
    Monotone,
    /// One-signed second differences: +1 convex, -1 concave.
    Convex(f64),
    General,
}

/// Classifies a control polygon; differences within `slack` (roundoff) of
/// zero count as either sign.
fn shape_of(c: &[f64], slack: f64) -> Shape {
    let n = c.len() - 1;
    if n == 0 {
        return Shape::Monotone;
    }
    // First and second differences in one pass.
    let (mut up, mut down) = (c[1] - c[0] >= -slack, c[1] - c[0] <= slack);
    let (mut convex, mut concave) = (true, true);
    for w in c.windows(3) {
        let d = w[2] - w[1];
        up &= d >= -slack;
        down &= d <= slack;
        let d2 = w[2] - 2.0 * w[1] + w[0];
        convex &= d2 >= -slack;
        concave &= d2 <= slack;
    }
    if up || down {
        return Shape::Monotone;
    }
    if convex {
        Shape::Convex(1.0)
    } else if concave {
        Shape::Convex(-1.0)
    } else {
        Shape::General
    }
}

/// Drops the piece on top of the stack, in place.
fn drop_top<A: Array<Item = f64>>(work: &mut SmallVec<[Piece<A>; 8]>) {
    work.truncate(work.len() - 1);
}

/// Splits the piece on top of the stack at local s, in one de Casteljau pass
/// per list: its right half stays where it lies, the left half goes on top
/// (examined next).
fn split_top<A: Array<Item = f64>>(work: &mut SmallVec<[Piece<A>; 8]>, s: f64) {
    let piece = work.last_mut().expect("a piece on top");
    let n1 = piece.n1;
    let mut left = Piece { v: SmallVec::from_elem(0.0, piece.v.len()), n1, a: piece.a, b: piece.a + s * (piece.b - piece.a) };
    let (c, e) = piece.v.split_at_mut(n1);
    let (lc, le) = left.v.split_at_mut(n1);
    split_in_place(c, s, lc);
    if !e.is_empty() {
        split_in_place(e, s, le);
    }
    if c[0] == 0.0 {
        nudge_zero_cut(lc, c);
    }
    piece.a = left.b;
    work.push(left);
}

/// A cut exactly on a zero of p makes it an end of both halves, where
/// neither could tell a crossing from a touching (each would report a
/// crossing: a touching at the middle of a symmetric curve would be lost).
/// The shared end value becomes the least normal number with the sign of p
/// just left of the cut (its last nonzero coefficient there), a change
/// far below any tolerance: a crossing then changes sign inside the right
/// half, and a touching changes sign in neither.
fn nudge_zero_cut(left: &mut [f64], right: &mut [f64]) {
    let n = left.len() - 1;
    if let Some(&before) = left[..n].iter().rev().find(|&&x| x != 0.0) {
        let v = f64::MIN_POSITIVE.copysign(before);
        left[n] = v;
        right[0] = v;
    }
}

/// The zero of a piece with at most one sign change and one zero in it
/// (monotone, or convex with ends of opposite signs), polished by Newton from
/// `start` (default: the chord's zero), or an end touching zero.
fn monotone_piece<A: Array<Item = f64>>(
    piece: &Piece<A>,
    start: Option<f64>,
    opts: &RootOptions,
    tol: &PieceTolerance,
    stats: &mut SolveStats,
    out: &mut Roots,
) -> Result<(), SolveError> {
    let c0 = piece.c()[0];
    let cn = piece.c()[piece.c().len() - 1];
    if c0 == 0.0 && cn == 0.0 {
        // Constant zero on a sub-piece (the top level already caught a zero polynomial).
        out.zero_intervals.push([piece.a, piece.b]);
        return Ok(());
    }
    if opts.rising_only && (c0 > 0.0 || cn < 0.0) {
        return Ok(());
    }
    if c0 * cn <= 0.0 {
        let t = converge_bracketed(piece.c(), start, opts.param_tol / (piece.b - piece.a), stats)
            .map_err(|_| SolveError::NoConvergence { lo: piece.a, hi: piece.b })?;
        out.roots.push(Root { t: piece.a + t * (piece.b - piece.a), tangent: false });
        return Ok(());
    }
    // No crossing, but an end of the piece may touch zero within tolerance.
    let (s, v) = if c0.abs() <= cn.abs() { (0.0, c0) } else { (1.0, cn) };
    if v.abs() <= piece.tolerance_at(s, opts, tol) {
        out.roots.push(Root { t: if s == 0.0 { piece.a } else { piece.b }, tangent: true });
    }
    Ok(())
}

/// The local parameter tolerance of a first, rough location of a convex
/// piece's critical point: enough to tell two crossings from none.
const ROUGH_CRITICAL_TOL: f64 = 1e-3;

/// A convex (`sign` +1) or concave (-1) piece: its one crossing when its
/// ends differ in sign, else the critical point of p (the zero of the
/// monotone p') decides: no zero, one touching, or a split there (returned)
/// into two monotone pieces.
fn convex_piece<A: Array<Item = f64>>(
    piece: &Piece<A>,
    sign: f64,
    opts: &RootOptions,
    tol: &PieceTolerance,
    stats: &mut SolveStats,
    out: &mut Roots,
) -> Result<Option<f64>, SolveError> {
    let (c0, cn) = (piece.c()[0], piece.c()[piece.c().len() - 1]);
    if opts.rising_only && ((sign > 0.0 && cn < 0.0) || (sign < 0.0 && c0 > 0.0)) {
        // A rising zero of a convex piece leaves it increasing to its end (of a
        // concave one, increasing from its start): none here.
        return Ok(None);
    }
    let clear_of_zero = |k: usize, v: f64| v.abs() > opts.value_tol + tol.roundoff + piece.e().get(k).copied().unwrap_or(0.0);
    if c0 * cn < 0.0 && clear_of_zero(0, c0) && clear_of_zero(piece.c().len() - 1, cn) {
        // A convex (or concave) piece whose ends differ in sign holds exactly
        // one zero, a simple one (an end within tolerance of zero would be a
        // second, touching one: that case takes the general path below).
        // Polish it inside the bracket at once, from
        // the end where p·p'' > 0 (Fourier), so that Newton's iterates stay
        // on that side of the zero and never settle near the other end.
        let start = if (sign > 0.0) == (cn > 0.0) { 1.0 } else { 0.0 };
        monotone_piece(piece, Some(start), opts, tol, stats, out)?;
        return Ok(None);
    }
    // p' is monotone with a sign change (p itself is not monotone). Its
    // zero is first located roughly: where p there is beyond the
    // tolerance on the other side of zero from both ends, the piece holds
    // two simple crossings, one on each side, polished in place.
    let d: Coeffs = piece.c().windows(2).map(|w| w[1] - w[0]).collect();
    let width = piece.b - piece.a;
    let no_convergence = |_| SolveError::NoConvergence { lo: piece.a, hi: piece.b };
    let rough = converge_monotone(&d, ROUGH_CRITICAL_TOL.max(opts.param_tol / width), stats).map_err(no_convergence)?;
    if c0 * cn > 0.0 && sign * c0 > 0.0 && sign * eval_coeffs(piece.c(), rough) < -piece.tolerance_at(rough, opts, tol) {
        let jet = HornerJet::new(piece.c());
        let local_tol = opts.param_tol / width;
        // Convex (concave) with ends above (below) zero: falling then rising
        // (rising then falling). Newton from the outer end stays on its side.
        let falling_left = sign > 0.0;
        if !opts.rising_only || !falling_left {
            let t = newton_in_bracket(&jet, (0.0, rough), !falling_left, 0.0, local_tol, stats).map_err(no_convergence)?;
            out.roots.push(Root { t: piece.a + t * width, tangent: false });
        }
        if !opts.rising_only || falling_left {
            let t = newton_in_bracket(&jet, (rough, 1.0), falling_left, 1.0, local_tol, stats).map_err(no_convergence)?;
            out.roots.push(Root { t: piece.a + t * width, tangent: false });
        }
        return Ok(None);
    }
    let s = converge_bracketed(&d, Some(rough), opts.param_tol / width, stats).map_err(no_convergence)?;
    let edge = opts.param_tol / width;
    if s <= edge || s >= 1.0 - edge {
        // The critical point sits on an end: the piece is monotone in effect.
        monotone_piece(piece, None, opts, tol, stats, out)?;
        return Ok(None);
    }
    let m = sign * eval_coeffs(piece.c(), s);
    let at = piece.tolerance_at(s, opts, tol);
    if m > at {
        return Ok(None);
    }
    let t_star = piece.a + s * width;
    if m >= -at {
        // Zero to within the tolerance at the critical point: one touching.
        if !opts.rising_only {
            out.roots.push(Root { t: t_star, tangent: true });
        }
        return Ok(None);
    }
    stats.subdivisions += 1;
    Ok(Some(s))
}

fn tiny_piece<A: Array<Item = f64>>(piece: &Piece<A>, opts: &RootOptions, tol: &PieceTolerance, out: &mut Roots) {
    let c0 = piece.c()[0];
    let cn = piece.c()[piece.c().len() - 1];
    if opts.rising_only && !(c0 <= 0.0 && cn >= 0.0) {
        return;
    }
    if c0 * cn <= 0.0 {
        let t = if c0 == cn { 0.5 } else { c0 / (c0 - cn) };
        out.roots.push(Root { t: piece.a + t.clamp(0.0, 1.0) * (piece.b - piece.a), tangent: false });
    } else if eval_coeffs(piece.c(), 0.5).abs() <= piece.tolerance_at(0.5, opts, tol) {
        out.roots.push(Root { t: 0.5 * (piece.a + piece.b), tangent: true });
    }
}

/// Most Newton steps in one polish (each keeps a sign-changing bracket and
/// falls back to bisection when a step would leave it, so 2^7 steps reach
/// any f64 width).
pub const MAX_NEWTON_STEPS: usize = 1 << 7;

/// The share of the parameter tolerance that the predicted error of a last
/// Newton step must stay below (see [`newton_in_bracket`]).
const QUADRATIC_MARGIN: f64 = 0.1;

/// The zero of a monotone polynomial whose end coefficients differ in sign
/// (or one is zero), in local \[0, 1\], to within `param_tol`.
///
/// Clipping has already isolated it (a monotone piece holds one simple
/// zero), so it is polished by Newton's method inside the bracket \[0, 1\],
/// a step that would leave the bracket being replaced by bisection.
/// Measured on the shared workloads, a Newton step (one Horner pass)
/// costs about a third of a clip (hull plus restriction) and both converge
/// quadratically at a simple root; clipping each isolated piece down to
/// 1/8 or 1/2 of its width before Newton was 15 % and 10 % slower on W1.
pub fn converge_monotone(c: &[f64], param_tol: f64, stats: &mut SolveStats) -> Result<f64, SolveError> {
    converge_bracketed(c, None, param_tol, stats)
}

/// The one zero in local \[0, 1\] of coefficients whose ends differ in sign,
/// by [`newton_in_bracket`] on \[0, 1\] from `start` (default: where the
/// control polygon crosses zero).
fn converge_bracketed(c: &[f64], start: Option<f64>, param_tol: f64, stats: &mut SolveStats) -> Result<f64, SolveError> {
    let n = c.len() - 1;
    let (c0, cn) = (c[0], c[n]);
    if c0 == 0.0 {
        return Ok(0.0);
    }
    if cn == 0.0 {
        return Ok(1.0);
    }
    let chord = (c0 / (c0 - cn)).clamp(0.0, 1.0);
    if n == 1 || param_tol >= 1.0 {
        return Ok(chord);
    }
    let start = start.unwrap_or_else(|| polygon_crossing(c));
    newton_in_bracket(&HornerJet::new(c), (0.0, 1.0), c0 < 0.0, start, param_tol, stats)
}

/// The one zero of p (its jet) in the bracket (lo, hi), where p changes
/// sign (`lo_negative`: p(lo) < 0), by Newton's method from `start`; a
/// step that would leave the bracket is replaced by bisection, and a step
/// below `param_tol` (or one whose error, predicted from quadratic
/// convergence, is under a tenth of it) ends it.
fn newton_in_bracket(
    jet: &HornerJet,
    bracket: (f64, f64),
    lo_negative: bool,
    start: f64,
    param_tol: f64,
    stats: &mut SolveStats,
) -> Result<f64, SolveError> {
    let (mut lo, mut hi) = bracket;
    let mut s = start;
    // The last Newton step taken (infinite after a bisection).
    let mut last_newton = f64::INFINITY;
    for _ in 0..MAX_NEWTON_STEPS {
        stats.newton_steps += 1;
        let (f, df) = jet.eval(s);
        if f == 0.0 {
            return Ok(s);
        }
        if (f < 0.0) == lo_negative {
            lo = s;
        } else {
            hi = s;
        }
        let step = if df != 0.0 { f / df } else { f64::NAN };
        // A Newton step below the tolerance is convergence (checked before
        // the bracket: at the zero itself the step may graze the bracket end).
        if step.abs() <= param_tol {
            return Ok((s - step).clamp(lo, hi));
        }
        let mut next = s - step;
        if next > lo && next < hi {
            // Converging quadratically (steps shrinking as their squares),
            // the error left after this step is about K·step² with
            // K = |step| / |last step|²: below a tenth of the tolerance, the
            // step that would confirm it is not needed.
            let converging = last_newton.is_finite() && step.abs() <= 0.5 * last_newton;
            if converging && step.abs().powi(3) <= QUADRATIC_MARGIN * param_tol * last_newton * last_newton {
                return Ok(next);
            }
            last_newton = step.abs();
        } else {
            next = 0.5 * (lo + hi);
            last_newton = f64::INFINITY;
        }
        if hi - lo <= param_tol {
            return Ok(next);
        }
        s = next;
    }
    Err(SolveError::NoConvergence { lo, hi })
}

/// Where the control polygon first crosses zero, in local \[0, 1\]: the
/// polygon converges to the graph as the piece shrinks, so this is a close
/// first guess for the zero of a piece with one sign change.
fn polygon_crossing(c: &[f64]) -> f64 {
    let n = c.len() - 1;
    let first_negative = c[0] < 0.0;
    for k in 0..n {
        if (c[k + 1] < 0.0) != first_negative {
            let x = k as f64 + c[k] / (c[k] - c[k + 1]);
            return (x / n as f64).clamp(0.0, 1.0);
        }
    }
    0.5
}

/// Sorts, merges zeros found twice, and merges clusters: consecutive zeros
/// between which |p| stays within the value tolerance cannot be told apart
/// (a triple root, a touching found from both sides) and are reported once,
/// as a crossing when p changes sign across the cluster, else as a touching.
fn finish(out: &mut Roots, p: &Bernstein, envelope: Option<&Bernstein>, opts: &RootOptions) {
    let merge = 2.0 * opts.param_tol;
    let roots = &mut out.roots;
    roots.sort_by(|x, y| x.t.total_cmp(&y.t));
    // One zero found twice (from both sides of a split): keep a crossing over a touching.
    roots.dedup_by(|r, last| {
        let same = r.t - last.t <= merge;
        if same && last.tangent && !r.tangent {
            *last = *r;
        }
        same
    });
    if !out.zero_intervals.is_empty() {
        let intervals = &mut out.zero_intervals;
        intervals.sort_by(|x, y| x[0].total_cmp(&y[0]));
        intervals.dedup_by(|iv, last| {
            let joined = iv[0] <= last[1] + merge;
            if joined {
                last[1] = last[1].max(iv[1]);
            }
            joined
        });
        // Zeros inside a zero stretch are part of it.
        roots.retain(|r| !intervals.iter().any(|iv| r.t >= iv[0] - merge && r.t <= iv[1] + merge));
    }
    if roots.len() < 2 {
        return;
    }
    // Clusters are written over the list in place (the write index trails the read index).
    let mut kept = 0;
    let mut i = 0;
    // The last zero of the previous cluster, as found (its slot may be overwritten).
    let mut previous_t = 0.0;
    while i < roots.len() {
        let mut j = i;
        while j + 1 < roots.len() && indistinct(p, envelope, opts, roots[j].t, roots[j + 1].t) {
            j += 1;
        }
        let merged = if j == i {
            roots[i]
        } else {
            let left = if i == 0 { 0.0 } else { 0.5 * (previous_t + roots[i].t) };
            let right = if j + 1 == roots.len() { 1.0 } else { 0.5 * (roots[j].t + roots[j + 1].t) };
            let crossing = p.eval(left) * p.eval(right) < 0.0;
            // Report the cluster where it crosses, if one of its zeros is a
            // crossing (its location is sharp); else at its middle.
            let t = match roots[i..=j].iter().find(|r| !r.tangent) {
                Some(r) if crossing => r.t,
                _ => 0.5 * (roots[i].t + roots[j].t),
            };
            Root { t, tangent: !crossing }
        };
        previous_t = roots[j].t;
        roots[kept] = merged;
        kept += 1;
        i = j + 1;
    }
    roots.truncate(kept);
}

/// True when |p| stays within tolerance all the way between zeros at t0 < t1.
fn indistinct(p: &Bernstein, envelope: Option<&Bernstein>, opts: &RootOptions, t0: f64, t1: f64) -> bool {
    let mid = 0.5 * (t0 + t1);
    let env_mid = envelope.map_or(0.0, |e| e.eval(mid));
    // Quick rejection with the roundoff of the whole polynomial (larger than
    // any piece's): most neighbouring zeros are plainly apart.
    let global_roundoff = ROUNDOFF_ULPS * f64::EPSILON * p.coeffs().len() as f64 * p.max_abs();
    if p.eval(mid).abs() > opts.value_tol + env_mid + global_roundoff {
        return false;
    }
    let env = envelope.map(|e| e.restrict(t0, t1));
    let piece: Piece<[f64; 16]> = piece_of(p.restrict(t0, t1).coeffs(), env.as_ref().map(|e| e.coeffs()), t0, t1);
    p.eval(mid).abs() <= opts.value_tol + env_mid + piece.tolerance(opts).roundoff && within_tolerance(&piece, opts)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn poly_from_roots(roots: &[f64], degree_pad: usize) -> Bernstein {
        let mut p = Bernstein::new(&[1.0]);
        for &r in roots {
            p = p.mul(&Bernstein::new(&[-r, 1.0 - r]));
        }
        p.elevate(degree_pad)
    }

    fn solve(p: &Bernstein, vt: f64) -> (Roots, SolveStats) {
        let mut st = SolveStats::default();
        let r = find_roots(p, &RootOptions::new(1e-14, vt), &mut st).unwrap();
        (r, st)
    }

    #[test]
    fn a_zero_on_the_first_cut_keeps_its_kind() {
        // x = 2t - 1: every product below is exactly zero at t = 1/2, where
        // the first split cuts.
        let x = Bernstein::new(&[-1.0, 1.0]);
        let x2 = x.mul(&x);
        // x²/5 + x⁴ (a circle inside a parabola at its vertex): one
        // touching, convex halves that each end on it.
        let (r, _) = solve(&x2.mul(&x2).add(&x2.scale(0.2)), 0.0);
        let got: Vec<(f64, bool)> = r.roots.iter().map(|z| (z.t, z.tangent)).collect();
        assert!(got.len() == 1 && (got[0].0 - 0.5).abs() <= 1e-12 && got[0].1, "{got:?}");
        let band = x2.sub(&Bernstein::new(&[0.25]).elevate(2));
        // x²·(x² - 1/4): a touching at 1/2 between crossings at 1/4 and 3/4.
        let (r, _) = solve(&x.mul(&x).mul(&band), 0.0);
        let got: Vec<(f64, bool)> = r.roots.iter().map(|z| (z.t, z.tangent)).collect();
        assert_eq!(got.len(), 3, "{got:?}");
        for ((t, tangent), (want, touching)) in got.iter().zip([(0.25, false), (0.5, true), (0.75, false)]) {
            assert!((t - want).abs() <= 1e-12 && *tangent == touching, "{got:?}");
        }
        // x·(x² - 1/4): three crossings, the middle one on the cut.
        let (r, _) = solve(&x.mul(&band), 0.0);
        let got: Vec<(f64, bool)> = r.roots.iter().map(|z| (z.t, z.tangent)).collect();
        assert_eq!(got.len(), 3, "{got:?}");
        for ((t, tangent), want) in got.iter().zip([0.25, 0.5, 0.75]) {
            assert!((t - want).abs() <= 1e-12 && !tangent, "{got:?}");
        }
    }

    #[test]
    fn simple_roots_are_found_once() {
        let want = [0.1, 0.35, 0.36, 0.8, 0.999];
        let (r, _) = solve(&poly_from_roots(&want, 2), 0.0);
        assert_eq!(r.roots.len(), want.len(), "{:?}", r.roots);
        for (got, w) in r.roots.iter().zip(want) {
            assert!((got.t - w).abs() < 1e-12, "{} vs {}", got.t, w);
            assert!(!got.tangent);
        }
    }

    #[test]
    fn double_root_is_one_tangent_zero_without_crawling() {
        let (r, st) = solve(&poly_from_roots(&[0.3, 0.3], 0), 1e-15);
        assert_eq!(r.roots.len(), 1, "{:?}", r.roots);
        assert!(r.roots[0].tangent);
        assert!((r.roots[0].t - 0.3).abs() < 1e-10);
        assert!(st.clips < 40, "{st:?}");
    }

    #[test]
    fn two_roots_1e7_apart_are_two() {
        let (r, _) = solve(&poly_from_roots(&[0.4, 0.4 + 1e-7, 0.9], 0), 0.0);
        assert_eq!(r.roots.len(), 3, "{:?}", r.roots);
        // A simple root next to another is ill-conditioned: |dt| ≈ ε·max|c| / |p'(t)|
        // with p' ≈ 5e-8 here, so about 1e-9 is all double precision can give.
        assert!((r.roots[1].t - r.roots[0].t - 1e-7).abs() < 1e-8);
    }

    #[test]
    fn zero_polynomial_is_a_stretch() {
        let (r, _) = solve(&Bernstein::new(&[0.0, 1e-18, -1e-18, 0.0]), 1e-12);
        assert!(r.roots.is_empty());
        assert_eq!(r.zero_intervals, vec![[0.0, 1.0]]);
    }

    #[test]
    fn one_signed_has_no_roots_and_no_clips() {
        let (r, st) = solve(&Bernstein::new(&[1.0, 0.5, 2.0, 0.1]), 0.0);
        assert!(r.roots.is_empty());
        assert_eq!(st, SolveStats::default());
    }

    #[test]
    fn end_point_roots() {
        let (r, _) = solve(&poly_from_roots(&[0.0, 0.6], 1), 0.0);
        assert_eq!(r.roots.len(), 2, "{:?}", r.roots);
        assert_eq!(r.roots[0].t, 0.0);
        let (r, _) = solve(&poly_from_roots(&[1.0], 3), 0.0);
        assert_eq!(r.roots.len(), 1);
        assert_eq!(r.roots[0].t, 1.0);
    }

    #[test]
    fn triple_root_terminates() {
        let (r, _) = solve(&poly_from_roots(&[0.5, 0.5, 0.5], 2), 1e-14);
        assert_eq!(r.roots.len(), 1, "{:?}", r.roots);
        assert!((r.roots[0].t - 0.5).abs() < 1e-4);
    }
}
