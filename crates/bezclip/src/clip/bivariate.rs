//! Bivariate Bézier clipping: every common zero in \[0, 1\]² of two
//! tensor-product Bernstein polynomials f(u, v) and g(u, v).
//!
//! This is the solver of equations 12 and 13 of the paper (the stationary
//! points of the distance from a point to a surface), written for any pair
//! of [`Bernstein2`] polynomials:
//!
//! ```text
//! f(u, v) = Σ_ij a_ij B_i^m(u) B_j^n(v) = 0,   g(u, v) = Σ_ij b_ij B_i^p(u) B_j^q(v) = 0.
//! ```
//!
//! # How it works
//!
//! A *cell* is a sub-box \[u0, u1\] × \[v0, v1\] with f and g restricted to it
//! (their own coefficients there). Cells sit on a stack; each one popped is
//! examined in this order:
//!
//! 1. **Sign test.** If every coefficient of f (or of g) exceeds the cell's
//!    value tolerance, or every one is below its negative, |f| > tolerance on
//!    the cell: no common zero.
//! 2. **Judge.** An optional caller's test ([`Verdict`]) may drop the cell
//!    (a distance query's branch and bound: the cell cannot hold a point
//!    closer than the best so far) or accept it whole (its image is one
//!    point to the geometric tolerance, e.g. the pole of a sphere patch).
//! 3. **Converged.** A cell narrower than the parameter tolerance in both
//!    directions, or on which f and g are both within their tolerance
//!    everywhere (the noise floor: no split can tell their signs), is a
//!    candidate: Newton's method on (f, g) with the 2×2
//!    Jacobian polishes it ([`MAX_POLISH_STEPS`]), and it is classified
//!    isolated or degenerate (Jacobian singular to [`DEGENERATE_SINE`]).
//! 4. **Clip u, then v.** The graph of f over the cell lies in the convex
//!    hull of its control net (i/m, j/n, a_ij); projected along v, that is
//!    the hull of the points (i/m, a_ij) for all j, bounded below by the
//!    convex chain of the row minima min_j a_ij and above by the concave
//!    chain of the row maxima max_j a_ij ([`Bernstein2::u_envelope`]). A
//!    zero of f needs the lower chain <= tolerance and the upper chain >=
//!    -tolerance; each is an interval, found with [`hull::clip_to_band`]
//!    (see [`clip_envelope`]). The u-interval is the intersection of f's and
//!    g's; f and g are restricted to it, and v is clipped likewise on the
//!    restricted nets (the paper: "equation 12 extracts the u range, clip;
//!    then equation 13 the v range"). The pair adj(J)·(f, g), J the
//!    Jacobian on the cell (its mean there), is clipped as well (its zeros are the
//!    same): near a simple zero it is ≈ det J·(u - u*, v - v*), so the
//!    clipping converges quadratically, where f and g alone shrink a cell
//!    crossed obliquely by their zero curves only by a constant factor per
//!    round.
//! 5. **Split.** When a round removes less than [`MIN_CLIP_REDUCTION`] of
//!    every side that is not yet converged, the cell is split in two across
//!    its larger side (measured in units of that side's parameter
//!    tolerance, i.e. geometrically).
//!
//! Finally zeros found twice (from cells on either side of a split, or
//! polished to the same point) are merged, and the list is sorted by (u, v).
//!
//! # Tolerances
//!
//! Like the univariate solver ([`super::find_roots`]): a parameter tolerance
//! per direction ([`BivariateOptions::param_tol`], the width of a converged
//! cell) and a value tolerance per function: |f| <= `value_tol[0]` + the
//! envelope (if given) + the roundoff of the cell's own coefficients,
//! `ROUNDOFF_ULPS · ε · (m + n + 2) · max|a_ij|`, counts as zero. An
//! envelope (a [`Bernstein2`] >= 0 of f's degrees, e.g. the formation
//! roundoff of f) is restricted along with f, so decisions are local.
//!
//! # Degenerate input
//!
//! When f (or g) is within its tolerance of zero on the whole square, the
//! common zeros are the zero set of the other function (curves, or the whole
//! square): no points are listed and [`CommonZeros::vanishing`] says which
//! (a point at the center of a spherical patch makes both vanish). A curve
//! of common zeros inside the square (neither function vanishing) is not
//! resolved: cells pile up along it until [`MAX_CELLS`] is reached, unless
//! the judge accepts or drops them.
//!
//! # Limits
//! Iteration caps are the named constants below; reaching [`MAX_CELLS`] is a
//! [`SolveError::TooManyPieces`], never a silent guess.
//!
//! References: T. Nishita, T. W. Sederberg, M. Kakimoto, "Ray tracing
//! trimmed rational surface patches", SIGGRAPH 1990,
//! doi:10.1145/97880.97916 (clipping a surface in u, then v);
//! E. C. Sherbrooke, N. M. Patrikalakis, "Computation of the solutions of
//! nonlinear polynomial systems", CAGD 10(5), 1993,
//! doi:10.1016/0167-8396(93)90019-Y (projected control polyhedra).

use super::{hull, SolveError, SolveStats, MIN_CLIP_REDUCTION, ROUNDOFF_ULPS};
use crate::bernstein::bivariate::Bernstein2;
use crate::bernstein::coeff_bounds;

/// Most cells one solve may examine. Each isolated common zero needs a
/// handful of cells (a few splits to separate it, a few clips to converge);
/// 2^14 is far beyond any sane input and bounds the work on pathological
/// ones (a curve of common zeros).
pub const MAX_CELLS: usize = 1 << 14;

/// Most Newton steps polishing one converged cell. The cell is narrower than
/// the parameter tolerance, so at a simple zero one or two steps suffice;
/// 2^4 leaves room for a nearly singular Jacobian.
pub const MAX_POLISH_STEPS: usize = 1 << 4;

/// A zero whose Jacobian has |det J| <= `DEGENERATE_SINE` · |∇f| · |∇g|
/// (the sine of the angle between the gradients, i.e. between the zero
/// curves of f and g) is degenerate: the curves touch there. 1e-8 is where
/// a double-precision Jacobian (relative error about 1e-14 after the
/// products that form f and g) still determines the zero to about 1e-6 of
/// its scale.
pub const DEGENERATE_SINE: f64 = 1e-8;

/// Newton stops when a step is below this share of the parameter tolerance.
const POLISH_STOP: f64 = 1.0 / 16.0;

/// Floor of the parameter tolerance (a few ulps of the unit square).
pub const PARAM_TOL_FLOOR: f64 = 16.0 * f64::EPSILON;

/// Tolerances of a bivariate solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BivariateOptions {
    /// Parameter tolerance in u and in v: zeros are located to within these
    /// widths (floored at [`PARAM_TOL_FLOOR`]).
    pub param_tol: [f64; 2],
    /// Value tolerance of f and of g: |f| <= value_tol\[0\] counts as zero
    /// (added to the envelope and the local roundoff).
    pub value_tol: [f64; 2],
    /// Restrict the envelopes with every cell (true, the default: every
    /// decision at its local scale), or use them only for the top-level
    /// vanishing test (false: cells rely on their own roundoff, at half the
    /// restriction cost). At a simple zero the formation roundoff is far
    /// below the values of f on a cell of the parameter tolerance (about
    /// ε·|S - Q|/tol of them), so only degenerate zeros need it; a search
    /// that only needs minima (a distance) can go without.
    pub envelopes_in_cells: bool,
}

impl BivariateOptions {
    /// Options with both tolerances (non-finite or too small values are
    /// clamped to the floors: [`PARAM_TOL_FLOOR`] and 0).
    pub fn new(param_tol: [f64; 2], value_tol: [f64; 2]) -> Self {
        let p = |t: f64| if t.is_finite() && t > PARAM_TOL_FLOOR { t } else { PARAM_TOL_FLOOR };
        let v = |t: f64| if t.is_finite() && t > 0.0 { t } else { 0.0 };
        Self { param_tol: [p(param_tol[0]), p(param_tol[1])], value_tol: [v(value_tol[0]), v(value_tol[1])], envelopes_in_cells: true }
    }
}

/// A sub-box \[u0, u1\] × \[v0, v1\] of the unit square.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamBox {
    /// \[u0, u1\].
    pub u: [f64; 2],
    /// \[v0, v1\].
    pub v: [f64; 2],
}

impl ParamBox {
    /// The unit square.
    pub const UNIT: ParamBox = ParamBox { u: [0.0, 1.0], v: [0.0, 1.0] };

    /// u1 - u0.
    pub fn width_u(&self) -> f64 {
        self.u[1] - self.u[0]
    }

    /// v1 - v0.
    pub fn width_v(&self) -> f64 {
        self.v[1] - self.v[0]
    }

    /// The center (u, v).
    pub fn center(&self) -> (f64, f64) {
        (0.5 * (self.u[0] + self.u[1]), 0.5 * (self.v[0] + self.v[1]))
    }

    /// The local \[l, h\] ⊆ \[0, 1\] of u, in the square's parameters.
    fn sub_u(&self, l: f64, h: f64) -> [f64; 2] {
        let w = self.width_u();
        let a = self.u[0] + l * w;
        [a, if h >= 1.0 { self.u[1] } else { (self.u[0] + h * w).max(a) }]
    }

    fn sub_v(&self, l: f64, h: f64) -> [f64; 2] {
        let w = self.width_v();
        let a = self.v[0] + l * w;
        [a, if h >= 1.0 { self.v[1] } else { (self.v[0] + h * w).max(a) }]
    }
}

/// A caller's decision on a cell (see [`find_common_zeros_judged`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Go on clipping.
    Continue,
    /// Drop it: the caller has proven it holds nothing it needs.
    Discard,
    /// Take it whole as one zero (its image is one point to the caller's
    /// tolerance): Newton is tried from its center as for a converged cell;
    /// where it does not settle inside the cell, the center is reported as
    /// [`ZeroKind::Accepted`].
    Accept,
}

/// How a common zero was resolved.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ZeroKind {
    /// Newton converged inside the cell and the Jacobian is regular: a
    /// simple, isolated common zero.
    Isolated,
    /// The Jacobian is singular to [`DEGENERATE_SINE`] (the zero curves of f
    /// and g touch) or Newton did not settle: the cell's center is
    /// reported.
    Degenerate,
    /// The judge accepted the whole cell ([`Verdict::Accept`]) and Newton did
    /// not settle in it: its center is reported.
    Accepted,
}

/// A common zero of f and g.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CommonZero {
    /// u in \[0, 1\].
    pub u: f64,
    /// v in \[0, 1\].
    pub v: f64,
    /// How it was resolved.
    pub kind: ZeroKind,
    /// \[\[f_u, f_v\], \[g_u, g_v\]\] at (u, v).
    pub jacobian: [[f64; 2]; 2],
    /// The converged (or accepted) cell it came from.
    pub cell: ParamBox,
}

/// Which of f and g vanish identically (within tolerance) on the square.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Vanishing {
    /// Neither: the zeros are listed.
    Neither,
    /// f ≡ 0: the common zeros are the zero set of g.
    F,
    /// g ≡ 0: the common zeros are the zero set of f.
    G,
    /// Both: every point is a common zero.
    Both,
}

/// All common zeros of f and g on \[0, 1\]².
#[derive(Clone, Debug, PartialEq)]
pub struct CommonZeros {
    /// Isolated (or degenerate, or accepted) zeros, sorted by (u, v), each
    /// once. Empty when `vanishing` is not [`Vanishing::Neither`].
    pub zeros: Vec<CommonZero>,
    /// Whether f or g vanish identically.
    pub vanishing: Vanishing,
}

/// Every common zero of f and g on \[0, 1\]² (see the module doc).
///
/// `envelopes`, if given, are tolerance polynomials (>= 0, of f's and g's
/// degrees) added to the value tolerance where they are (see the module
/// doc). Cost: a few clipping rounds per zero, each O(m n (m + n)) for
/// degrees (m, n).
///
/// # Errors
/// [`SolveError::TooManyPieces`] when more than [`MAX_CELLS`] cells were
/// examined (a curve of common zeros, or a pathological input).
///
/// # Panics
/// If an envelope's degrees differ from its function's.
///
/// ```
/// use bezclip::bernstein::bivariate::Bernstein2;
/// use bezclip::clip::bivariate::{find_common_zeros, BivariateOptions};
/// use bezclip::clip::SolveStats;
/// // f = u - 1/4 and g = v - 2/3, at degree (1, 1).
/// let f = Bernstein2::new(1, 1, vec![-0.25, -0.25, 0.75, 0.75]);
/// let g = Bernstein2::new(1, 1, vec![-2.0 / 3.0, 1.0 / 3.0, -2.0 / 3.0, 1.0 / 3.0]);
/// let mut stats = SolveStats::default();
/// let z = find_common_zeros(&f, &g, None, &BivariateOptions::new([1e-12; 2], [0.0; 2]), &mut stats).unwrap();
/// assert_eq!(z.zeros.len(), 1);
/// assert!((z.zeros[0].u - 0.25).abs() < 1e-14 && (z.zeros[0].v - 2.0 / 3.0).abs() < 1e-14);
/// ```
pub fn find_common_zeros(
    f: &Bernstein2,
    g: &Bernstein2,
    envelopes: Option<(&Bernstein2, &Bernstein2)>,
    opts: &BivariateOptions,
    stats: &mut SolveStats,
) -> Result<CommonZeros, SolveError> {
    find_common_zeros_judged(f, g, envelopes, opts, stats, |_| Verdict::Continue)
}

/// [`find_common_zeros`] with a caller's judge, asked about every cell that
/// passes the sign tests (before it is clipped): it may drop the cell or
/// accept it whole ([`Verdict`]). A distance query prunes with it (branch and
/// bound), and accepts cells whose image is one point.
///
/// # Errors
/// As [`find_common_zeros`].
pub fn find_common_zeros_judged(
    f: &Bernstein2,
    g: &Bernstein2,
    envelopes: Option<(&Bernstein2, &Bernstein2)>,
    opts: &BivariateOptions,
    stats: &mut SolveStats,
    mut judge: impl FnMut(&ParamBox) -> Verdict,
) -> Result<CommonZeros, SolveError> {
    if let Some((fe, ge)) = envelopes {
        assert!(
            fe.degree_u() == f.degree_u()
                && fe.degree_v() == f.degree_v()
                && ge.degree_u() == g.degree_u()
                && ge.degree_v() == g.degree_v(),
            "an envelope must have the degrees of its function"
        );
    }
    // Cells keep f and g at common degrees, so that their combinations
    // (the preconditioned pair) are coefficientwise.
    let (du, dv) = (f.degree_u().max(g.degree_u()), f.degree_v().max(g.degree_v()));
    let up = |p: &Bernstein2| if p.degree_u() == du && p.degree_v() == dv { p.clone() } else { p.elevate_to(du, dv) };
    let top = Cell { f: up(f), g: up(g), fe: envelopes.map(|e| up(e.0)), ge: envelopes.map(|e| up(e.1)), bx: ParamBox::UNIT };
    let (fz, gz) = (top.vanishes(0, opts), top.vanishes(1, opts));
    let vanishing = match (fz, gz) {
        (true, true) => Vanishing::Both,
        (true, false) => Vanishing::F,
        (false, true) => Vanishing::G,
        (false, false) => Vanishing::Neither,
    };
    if vanishing != Vanishing::Neither {
        return Ok(CommonZeros { zeros: Vec::new(), vanishing });
    }
    let mut top = top;
    if !opts.envelopes_in_cells {
        top.fe = None;
        top.ge = None;
    }
    let [pu, pv] = opts.param_tol;
    let mut found: Vec<CommonZero> = Vec::new();
    let mut work: Vec<Cell> = vec![top];
    let mut examined = 0usize;
    while let Some(mut cell) = work.pop() {
        examined += 1;
        if examined > MAX_CELLS {
            return Err(SolveError::TooManyPieces { pieces: MAX_CELLS });
        }
        let tf = cell.tolerance(0, opts);
        let tg = cell.tolerance(1, opts);
        if one_signed(cell.f.coeffs(), tf) || one_signed(cell.g.coeffs(), tg) {
            continue;
        }
        match judge(&cell.bx) {
            Verdict::Discard => continue,
            Verdict::Accept => {
                let mut z = polish(f, g, &cell.bx, opts, stats);
                if z.kind != ZeroKind::Isolated {
                    z.kind = ZeroKind::Accepted;
                }
                found.push(z);
                continue;
            }
            Verdict::Continue => {}
        }
        let (wu, wv) = (cell.bx.width_u(), cell.bx.width_v());
        // Converged, or at the noise floor: f and g within tolerance on the
        // whole cell (no further split can tell their signs).
        if (wu <= pu && wv <= pv) || (cell.vanishes(0, opts) && cell.vanishes(1, opts)) {
            found.push(polish(f, g, &cell.bx, opts, stats));
            continue;
        }
        // Clip u with the u-projections of f, g and the preconditioned pair,
        // restrict, then v likewise.
        let pre = preconditioner(&cell.mean_jacobian());
        stats.clips += 1;
        let Some((lu, hu)) = clip_round(&cell, tf, tg, pre.as_ref(), true) else { continue };
        cell.restrict_u(lu, hu);
        stats.clips += 1;
        let Some((lv, hv)) = clip_round(&cell, tf, tg, pre.as_ref(), false) else { continue };
        cell.restrict_v(lv, hv);
        let progress_u = wu > pu && hu - lu <= 1.0 - MIN_CLIP_REDUCTION;
        let progress_v = wv > pv && hv - lv <= 1.0 - MIN_CLIP_REDUCTION;
        let (nu, nv) = (cell.bx.width_u(), cell.bx.width_v());
        if progress_u || progress_v || (nu <= pu && nv <= pv) {
            work.push(cell);
            continue;
        }
        // Stalled (several zeros, or none proven yet): split the larger side,
        // measured in its parameter tolerance.
        stats.subdivisions += 1;
        let split_u = nv <= pv || (nu > pu && nu / pu >= nv / pv);
        let (a, b) = cell.split(split_u);
        work.push(b);
        work.push(a);
    }
    Ok(CommonZeros { zeros: merge(found, opts), vanishing })
}

/// A cell: f and g (and their envelopes) restricted to a box.
struct Cell {
    f: Bernstein2,
    g: Bernstein2,
    fe: Option<Bernstein2>,
    ge: Option<Bernstein2>,
    bx: ParamBox,
}

impl Cell {
    fn net(&self, which: usize) -> (&Bernstein2, Option<&Bernstein2>) {
        if which == 0 {
            (&self.f, self.fe.as_ref())
        } else {
            (&self.g, self.ge.as_ref())
        }
    }

    /// The roundoff of the cell's own coefficients of f (0) or g (1).
    fn roundoff(&self, which: usize) -> f64 {
        let (p, _) = self.net(which);
        ROUNDOFF_ULPS * f64::EPSILON * (p.degree_u() + p.degree_v() + 2) as f64 * p.max_abs()
    }

    /// The value tolerance over the whole cell: option + envelope + roundoff.
    fn tolerance(&self, which: usize, opts: &BivariateOptions) -> f64 {
        let (_, e) = self.net(which);
        let env = e.map_or(0.0, |e| e.coeffs().iter().fold(0.0f64, |m, x| m.max(*x)));
        opts.value_tol[which] + env + self.roundoff(which)
    }

    /// Every coefficient within the tolerance of the same index.
    fn vanishes(&self, which: usize, opts: &BivariateOptions) -> bool {
        let (p, e) = self.net(which);
        let base = opts.value_tol[which] + self.roundoff(which);
        p.coeffs().iter().enumerate().all(|(k, c)| c.abs() <= base + e.map_or(0.0, |e| e.coeffs()[k]))
    }

    fn restrict_u(&mut self, l: f64, h: f64) {
        if l <= 0.0 && h >= 1.0 {
            return;
        }
        self.f.restrict_u_in_place(l, h);
        self.g.restrict_u_in_place(l, h);
        if let Some(e) = self.fe.as_mut() {
            e.restrict_u_in_place(l, h);
        }
        if let Some(e) = self.ge.as_mut() {
            e.restrict_u_in_place(l, h);
        }
        self.bx.u = self.bx.sub_u(l, h);
    }

    fn restrict_v(&mut self, l: f64, h: f64) {
        if l <= 0.0 && h >= 1.0 {
            return;
        }
        self.f.restrict_v_in_place(l, h);
        self.g.restrict_v_in_place(l, h);
        if let Some(e) = self.fe.as_mut() {
            e.restrict_v_in_place(l, h);
        }
        if let Some(e) = self.ge.as_mut() {
            e.restrict_v_in_place(l, h);
        }
        self.bx.v = self.bx.sub_v(l, h);
    }

    /// The Jacobian of (f, g) in the cell's local parameters, as its mean
    /// over the cell ([`Bernstein2::mean_gradient`]): for the
    /// preconditioner, whose accuracy only affects the speed.
    fn mean_jacobian(&self) -> [[f64; 2]; 2] {
        let (fu, fv) = self.f.mean_gradient();
        let (gu, gv) = self.g.mean_gradient();
        [[fu, fv], [gu, gv]]
    }

    /// The two halves across u (`split_u`) or v.
    fn split(self, split_u: bool) -> (Cell, Cell) {
        let mut a = Cell { f: self.f.clone(), g: self.g.clone(), fe: self.fe.clone(), ge: self.ge.clone(), bx: self.bx };
        let mut b = self;
        if split_u {
            a.restrict_u(0.0, 0.5);
            b.restrict_u(0.5, 1.0);
        } else {
            a.restrict_v(0.0, 0.5);
            b.restrict_v(0.5, 1.0);
        }
        (a, b)
    }
}

/// True when every coefficient exceeds `tol` or every one is below `-tol`.
fn one_signed(c: &[f64], tol: f64) -> bool {
    let (lo, hi) = coeff_bounds(c);
    lo > tol || hi < -tol
}

/// The rows of adj(J) = det(J)·J⁻¹ for the cell's Jacobian J (in local
/// parameters; its mean over the cell), when J is regular:
/// the pair (f̃, g̃) = adj(J)·(f, g) has the common zeros of (f, g) and, near
/// a simple zero z, f̃ ≈ det J·(u - z_u), g̃ ≈ det J·(v - z_v). Their
/// projections clip to widths of the order of the cell's squared width,
/// where the projections of f and g alone shrink the cell only by a
/// constant factor per round (the zero curves of f and g cross the cell
/// obliquely). This preconditioning makes the clipping converge
/// quadratically (B. Mourrain, J.-P. Pavone, "Subdivision methods for
/// solving polynomial equations", J. Symbolic Computation 44(3), 2009,
/// doi:10.1016/j.jsc.2008.04.016).
fn preconditioner(j: &[[f64; 2]; 2]) -> Option<[[f64; 2]; 2]> {
    if is_degenerate(j) {
        return None;
    }
    Some([[j[1][1], -j[0][1]], [-j[1][0], j[0][0]]])
}

/// The local interval of u (`in_u`) or v where f, g and (when given) the
/// preconditioned pair can all vanish, by [`clip_envelope`] on each one's
/// projection. A combination a·f + b·g has the tolerance
/// |a|·tf + |b|·tg plus the roundoff of forming it.
fn clip_round(cell: &Cell, tf: f64, tg: f64, pre: Option<&[[f64; 2]; 2]>, in_u: bool) -> Option<(f64, f64)> {
    let env = |p: &Bernstein2| if in_u { p.u_envelope() } else { p.v_envelope() };
    let (flo, fhi) = env(&cell.f);
    let mut out = clip_envelope(&flo, &fhi, tf)?;
    let (glo, ghi) = env(&cell.g);
    out = intersect(out, clip_envelope(&glo, &ghi, tg)?)?;
    if let Some(m) = pre {
        let (fm, gm) = (cell.f.max_abs(), cell.g.max_abs());
        for row in m {
            let (a, b) = (row[0], row[1]);
            let t = a.abs() * tf + b.abs() * tg + 2.0 * f64::EPSILON * (a.abs() * fm + b.abs() * gm);
            let (lo, hi) = if in_u {
                Bernstein2::combined_u_envelope(a, &cell.f, b, &cell.g)
            } else {
                Bernstein2::combined_v_envelope(a, &cell.f, b, &cell.g)
            };
            out = intersect(out, clip_envelope(&lo, &hi, t)?)?;
        }
    }
    Some(out)
}

/// Two intervals' intersection; intervals that touch to within a few ulps
/// (two hull crossings of one edge computed apart) are not empty.
fn intersect(a: (f64, f64), b: (f64, f64)) -> Option<(f64, f64)> {
    let (lo, hi) = (a.0.max(b.0), a.1.min(b.1));
    if lo <= hi + 4.0 * f64::EPSILON {
        Some((lo.min(hi), lo.max(hi)))
    } else {
        None
    }
}

/// The interval of x ∈ \[0, 1\] where the convex hull of a projected control
/// net meets the band |y| <= `tol`, or `None` when it misses it.
///
/// The net projects onto the points (k/K, y) with `lo[k] <= y <= hi[k]`
/// (K = len - 1); their hull at x spans \[L(x), U(x)\], L the convex lower
/// chain of the `lo` points and U the concave upper chain of the `hi`
/// points. It meets the band where L(x) <= tol and U(x) >= -tol, each one
/// interval ([`hull::hull_sublevel`]).
pub fn clip_envelope(lo: &[f64], hi: &[f64], tol: f64) -> Option<(f64, f64)> {
    let (lo_min, lo_max) = coeff_bounds(lo);
    let (hi_min, hi_max) = coeff_bounds(hi);
    if lo_min > tol || hi_max < -tol {
        return None;
    }
    let a = if lo_max <= tol { (0.0, 1.0) } else { hull::hull_sublevel(lo, tol, true)? };
    let b = if hi_min >= -tol { (0.0, 1.0) } else { hull::hull_sublevel(hi, -tol, false)? };
    intersect(a, b)
}

/// \[\[f_u, f_v\], \[g_u, g_v\]\] at (u, v).
fn jacobian(f: &Bernstein2, g: &Bernstein2, u: f64, v: f64) -> [[f64; 2]; 2] {
    let (_, fu, fv) = f.eval_with_gradient(u, v);
    let (_, gu, gv) = g.eval_with_gradient(u, v);
    [[fu, fv], [gu, gv]]
}

/// True when the Jacobian is singular to [`DEGENERATE_SINE`].
pub fn is_degenerate(j: &[[f64; 2]; 2]) -> bool {
    let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
    let nf = j[0][0].hypot(j[0][1]);
    let ng = j[1][0].hypot(j[1][1]);
    // NaN counts as degenerate.
    !matches!(det.abs().partial_cmp(&(DEGENERATE_SINE * nf * ng)), Some(std::cmp::Ordering::Greater))
}

/// Newton's method on (f, g) from the center of a converged cell.
fn polish(f: &Bernstein2, g: &Bernstein2, cell: &ParamBox, opts: &BivariateOptions, stats: &mut SolveStats) -> CommonZero {
    let [pu, pv] = opts.param_tol;
    let (cu, cv) = cell.center();
    let (mut u, mut v) = (cu, cv);
    let mut settled = false;
    for _ in 0..MAX_POLISH_STEPS {
        stats.newton_steps += 1;
        let (fv0, fu, fv) = f.eval_with_gradient(u, v);
        let (gv0, gu, gv) = g.eval_with_gradient(u, v);
        if fv0 == 0.0 && gv0 == 0.0 {
            settled = true;
            break;
        }
        let det = fu * gv - fv * gu;
        if !(det.is_finite() && det != 0.0) {
            break;
        }
        let du = (-fv0 * gv + gv0 * fv) / det;
        let dv = (-gv0 * fu + fv0 * gu) / det;
        if !(du.is_finite() && dv.is_finite()) {
            break;
        }
        u = (u + du).clamp(0.0, 1.0);
        v = (v + dv).clamp(0.0, 1.0);
        if du.abs() <= POLISH_STOP * pu && dv.abs() <= POLISH_STOP * pv {
            settled = true;
            break;
        }
    }
    // Newton must stay near the cell clipping proved (else it ran to another
    // zero, or the Jacobian is too flat to trust).
    let near = (u - cu).abs() <= cell.width_u() + 2.0 * pu && (v - cv).abs() <= cell.width_v() + 2.0 * pv;
    if !(settled && near) {
        (u, v) = (cu, cv);
    }
    let j = jacobian(f, g, u, v);
    let kind = if settled && near && !is_degenerate(&j) { ZeroKind::Isolated } else { ZeroKind::Degenerate };
    CommonZero { u, v, kind, jacobian: j, cell: *cell }
}

/// Zeros found twice are one: isolated ones polished to within a few
/// parameter tolerances of each other, or any within the cells of each
/// other. An isolated zero is kept over a degenerate or accepted one.
fn merge(mut found: Vec<CommonZero>, opts: &BivariateOptions) -> Vec<CommonZero> {
    found.sort_by(|a, b| a.u.total_cmp(&b.u).then(a.v.total_cmp(&b.v)));
    let [pu, pv] = opts.param_tol;
    let mut out: Vec<CommonZero> = Vec::with_capacity(found.len());
    for z in found {
        let reach = |a: &CommonZero| -> (f64, f64) {
            if a.kind == ZeroKind::Isolated {
                (0.0, 0.0)
            } else {
                (0.5 * a.cell.width_u(), 0.5 * a.cell.width_v())
            }
        };
        let (zu, zv) = reach(&z);
        let same = out.iter().position(|o| {
            let (ou, ov) = reach(o);
            (o.u - z.u).abs() <= 4.0 * pu + zu + ou && (o.v - z.v).abs() <= 4.0 * pv + zv + ov
        });
        match same {
            Some(k) => {
                if out[k].kind != ZeroKind::Isolated && z.kind == ZeroKind::Isolated {
                    out[k] = z;
                }
            }
            None => out.push(z),
        }
    }
    out.sort_by(|a, b| a.u.total_cmp(&b.u).then(a.v.total_cmp(&b.v)));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bernstein::bivariate::tensor;
    use crate::bernstein::Bernstein;

    fn line(a: f64) -> Bernstein {
        // t - a at degree 1.
        Bernstein::new(&[-a, 1.0 - a])
    }

    fn solve(f: &Bernstein2, g: &Bernstein2) -> (CommonZeros, SolveStats) {
        let mut st = SolveStats::default();
        let z = find_common_zeros(f, g, None, &BivariateOptions::new([1e-13; 2], [0.0; 2]), &mut st).unwrap();
        (z, st)
    }

    /// (u - a)(u - b) + (v - c) style systems with known zeros.
    #[test]
    fn circle_and_line_meet_twice() {
        // f = (u - 1/2)² + (v - 1/2)² - 1/16, g = u - v.
        let one = Bernstein::new(&[1.0, 1.0]);
        let su = line(0.5).square();
        let sv = line(0.5).square();
        let f = tensor(&su, &one.square()).add(&tensor(&one.square(), &sv)).add(&Bernstein2::constant(-1.0 / 16.0, 0, 0));
        let g = tensor(&line(0.0), &one).sub(&tensor(&one, &line(0.0)));
        let (z, st) = solve(&f, &g);
        assert_eq!(z.vanishing, Vanishing::Neither);
        assert_eq!(z.zeros.len(), 2, "{:?}", z.zeros);
        let r = 0.25 / 2f64.sqrt();
        for (k, s) in [-1.0, 1.0].iter().enumerate() {
            assert!((z.zeros[k].u - (0.5 + s * r)).abs() < 1e-12 && (z.zeros[k].v - (0.5 + s * r)).abs() < 1e-12, "{:?}", z.zeros);
            assert_eq!(z.zeros[k].kind, ZeroKind::Isolated);
        }
        assert!(st.subdivisions < 20, "{st:?}");
    }

    #[test]
    fn no_zero_is_proven_quickly() {
        let f = Bernstein2::new(1, 1, vec![1.0, 2.0, 0.5, 3.0]);
        let g = Bernstein2::new(1, 1, vec![-1.0, 1.0, -1.0, 1.0]);
        let (z, st) = solve(&f, &g);
        assert!(z.zeros.is_empty());
        assert_eq!(st, SolveStats::default());
    }

    #[test]
    fn vanishing_functions_are_reported() {
        let zero = Bernstein2::new(1, 1, vec![0.0, 1e-19, -1e-19, 0.0]);
        let g = Bernstein2::new(1, 1, vec![-1.0, 1.0, -1.0, 1.0]);
        let opts = BivariateOptions::new([1e-13; 2], [1e-12; 2]);
        let mut st = SolveStats::default();
        let mut run = |f: &Bernstein2, g: &Bernstein2| find_common_zeros(f, g, None, &opts, &mut st).unwrap().vanishing;
        assert_eq!(run(&zero, &g), Vanishing::F);
        assert_eq!(run(&g, &zero), Vanishing::G);
        assert_eq!(run(&zero, &zero), Vanishing::Both);
        assert_eq!(run(&g, &g.scale(-1.0).add(&Bernstein2::constant(0.5, 0, 0))), Vanishing::Neither);
    }

    #[test]
    fn tangent_zero_curves_are_one_degenerate_zero() {
        // f = v - 1/2, g = v - 1/2 - (u - 1/2)²: the curves touch at (1/2, 1/2).
        let one = Bernstein::new(&[1.0, 1.0]);
        let f = tensor(&one, &line(0.5));
        let g = f.sub(&tensor(&line(0.5).square(), &one));
        let mut st = SolveStats::default();
        let z = find_common_zeros(&f, &g, None, &BivariateOptions::new([1e-6; 2], [0.0; 2]), &mut st).unwrap();
        assert_eq!(z.zeros.len(), 1, "{:?}", z.zeros);
        assert!((z.zeros[0].u - 0.5).abs() < 1e-3 && (z.zeros[0].v - 0.5).abs() < 1e-6, "{:?}", z.zeros);
        assert_eq!(z.zeros[0].kind, ZeroKind::Degenerate);
    }

    #[test]
    fn envelope_clip_matches_its_definition() {
        // Rows: the lower chain of lo and upper chain of hi against |y| <= tol.
        let lo = [1.0, -1.0, 2.0];
        let hi = [3.0, 0.5, 4.0];
        let (a, b) = clip_envelope(&lo, &hi, 0.0).unwrap();
        // lo chain: (0,1)-(0.5,-1) crosses 0 at 0.25, (0.5,-1)-(1,2) at 2/3.
        assert!((a - 0.25).abs() < 1e-15 && (b - 2.0 / 3.0).abs() < 1e-15, "{a} {b}");
        assert!(clip_envelope(&[1.0, 0.5], &[2.0, 3.0], 0.1).is_none());
        assert_eq!(clip_envelope(&[-1.0, -2.0], &[1.0, 2.0], 0.0), Some((0.0, 1.0)));
    }
}
