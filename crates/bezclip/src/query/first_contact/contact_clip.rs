//! First contact of a swept sphere with a surface as one Bernstein
//! problem in (s, u, v), solved by Bézier clipping.
//!
//! # The function
//!
//! With the path piece C(s) = X(s) / W_C(s) and a patch S(u, v) =
//! Y(u, v) / W_S(u, v), the squared gap function
//!
//! ```text
//! N(s, u, v) = Σ_c (X_c W_S - Y_c W_C)² - r² W_C² W_S²  = W² (|C - S|² - r²)
//! ```
//!
//! (W = W_C W_S > 0) is a trivariate Bernstein polynomial of degrees
//! (2p, 2m, 2n) ([`Bernstein3`], formed by [`trivariate::sum_of_squares`]
//! or [`trivariate::dot`]). The ball touches the patch at the first s where
//! N(s, ·, ·) reaches zero. With tol the tolerance, a place is *clear* when
//! N > (tol² - 2r·tol) W² (the gap above -tol) and a *contact* when
//! N <= (tol² + 2r·tol) W² (the gap at most tol).
//!
//! # Box clipping
//!
//! Before N is formed, the piece's s-range and the patch's (u, v) box are
//! clipped against each other's control boxes grown by r + tol
//! ([`box_clip`]: the hull of each coordinate's numerator against the box
//! faces). This cheap step, on the nets of the path and the patch, does
//! what the first clips of N would do on its far larger net.
//!
//! # Clipping N
//!
//! Each cell of (s, u, v) holds N restricted to it. Every coefficient above
//! the clear level proves the cell clear. Otherwise each axis is clipped by
//! the lower hull of the coefficients' projection onto it
//! ([`Bernstein3::axis_minimums`], [`hull_sublevel`]): outside the hull's
//! sublevel interval N is above the clear level. A clip that keeps more
//! than [`CLIP_KEEP`] of the cell hands it to the end game, and a cell the
//! end game does not decide is split across the axis along which N varies
//! most. Cells wait in order of their first s and are cut at the earliest
//! contact found so far; the first contact is the earliest one once no cell
//! starts before it.
//!
//! # The end game
//!
//! Near a transversal contact the uv boxes would have to shrink to about
//! sqrt(tol) before their coefficients pin N within the band of the
//! tolerance. Instead, on a cell where N's dependence on (u, v) has a
//! shape that Newton's method can certify ([`UvModel`]: convex with
//! Hessian >= λ > 0 from the second differences of the coefficients, or
//! monotone across an edge or corner where the contact lies), the function
//! h(s) = min over the cell's (u, v) of N is walked by Newton's method in s
//! (h' = N_s at the minimizer, the envelope theorem), each h by projected
//! Newton in (u, v) and bounded below by the convex model
//! N(x) + ∇N·d + λ|d|²/2. At the s* where the found minimum is at most the
//! contact level and the lower bound is above the clear level, the cell
//! holds a contact at s*; it is clear before s* when N_s < 0 on the cell
//! up to s* (every coefficient: then N(s, x) > N(s*, x) >= the bound for
//! s < s*). Without that proof the contact still bounds the answer, and
//! the cell before it is split again; once the ball moves less than tol/2
//! over that part, the contact is within the tolerance of the first one.
//!
//! # Roundoff and limits
//!
//! Each cell carries a bound on the coefficients' rounding (the products'
//! sums, then each restriction's de Casteljau levels), added to every
//! comparison. A piece that needs more than [`MAX_BOXES`] cells is left
//! undecided: the caller answers it by the subdivision sweep
//! ([`super::sweep`]).

use std::collections::BinaryHeap;

use crate::bernstein::bivariate::Bernstein2;
use crate::bernstein::trivariate::{self, Bernstein3};
use crate::clip::hull::hull_sublevel;
use crate::curve::{Curve, CurvePiece, RationalBezierCurve};
use crate::math::{self, lerp};
use crate::query::{Params, Place, QueryStats};
use crate::surface::bvh::Aabb;
use crate::surface::{RationalBezierSurface, Surface};

use super::{convex_drop, LeastFirst, SweptPlace};

/// Most cells one path piece examines before it is left undecided.
pub const MAX_BOXES: usize = 4096;

/// A clip that keeps more than this share of a cell's volume ends its
/// clipping (the end game, else a split, follows).
const CLIP_KEEP: f64 = 0.8;

/// Newton steps in s of one end game.
const NEWTON_STEPS: usize = 40;

/// Projected Newton steps in (u, v) of one minimization.
const MINIMIZE_STEPS: usize = 12;

/// A minimization stops after a step this short (in the cell's
/// coordinates: the convex lower bound then loses about λ·step², far below
/// any tolerance band).
const MINIMIZE_STEP: f64 = 1e-10;

/// How a path piece's question ended.
#[derive(Debug)]
pub(crate) enum ClipOutcome {
    /// The first contact (every earlier s proven clear).
    Contact(SweptPlace),
    /// No contact on the path.
    Clear,
    /// More than [`MAX_BOXES`] cells: not decided here.
    Undecided,
}

/// A box of (s, u, v) with N restricted to it.
#[derive(Clone, Debug)]
struct Cell {
    /// The patch.
    patch: usize,
    /// Piece-local s and patch-local (u, v) ranges.
    s: [f64; 2],
    u: [f64; 2],
    v: [f64; 2],
    /// N on the box, reparametrized to \[0, 1\]³.
    n: Bernstein3,
    /// Bound on the rounding of its coefficients.
    err: f64,
    /// The clear and contact levels of N (before `err`).
    clear: f64,
    hit: f64,
}

impl Cell {
    /// Restricts one axis to the local interval \[a, b\] (kept at least a
    /// few ulps wide). `magnitude` bounds the coefficients' size (their
    /// rounding grows by that much times a few ulps a de Casteljau level).
    fn restrict(&mut self, axis: usize, a: f64, b: f64, magnitude: f64) {
        let b = b.min(1.0);
        let a = a.max(0.0).min(b - 4.0 * f64::EPSILON).max(0.0);
        let b = b.max(a + 4.0 * f64::EPSILON).min(1.0);
        if a <= 0.0 && b >= 1.0 {
            return;
        }
        self.err += 2.0 * (self.n.degree()[axis] as f64 + 1.0) * f64::EPSILON * magnitude;
        self.n.restrict_in_place(axis, a, b);
        let range = match axis {
            0 => &mut self.s,
            1 => &mut self.u,
            _ => &mut self.v,
        };
        *range = [lerp(*range, a), lerp(*range, b)];
    }

    /// A corner (x, y) of the uv box where N at the cell's first s is at
    /// most the contact level.
    fn start_corner_contact(&self) -> Option<(f64, f64)> {
        let [_, m, n] = self.n.degree();
        let c = self.n.coeffs();
        [(0, 0.0, 0.0), (n, 0.0, 1.0), (m * (n + 1), 1.0, 0.0), (m * (n + 1) + n, 1.0, 1.0)]
            .into_iter()
            .find(|&(k, _, _)| c[k] + self.err <= self.hit)
            .map(|(_, x, y)| (x, y))
    }
}

/// What every cell of one path piece shares: the piece, the surface, and
/// the levels of the gap function |C - S|² - r² that N = W²(|C - S|² - r²)
/// is compared with (times bounds of W²).
struct Piece<'a> {
    piece: &'a CurvePiece,
    surface: &'a Surface,
    /// Clear above this (the gap above -tol): tol² - 2r·tol.
    clear_gap: f64,
    /// A contact at most this (the gap at most tol): tol² + 2r·tol.
    hit_gap: f64,
    /// The tolerance, and a bound of the path's speed |C'|.
    tol: f64,
    speed: f64,
}

impl Piece<'_> {
    /// The clear and contact levels of N on a cell, from bounds of
    /// W² = (W_C W_S)² over it (exact for a polynomial path and patch).
    fn levels(&self, cell: &Cell) -> (f64, f64) {
        let patch = &self.surface.patches[cell.patch].bezier;
        let (wc, ws) = (self.piece.bezier.weight(), patch.weight());
        let (wc_lo, wc_hi) = if wc.degree() == 0 { (wc.coeffs()[0], wc.coeffs()[0]) } else { wc.restrict(cell.s[0], cell.s[1]).bounds() };
        let (ws_lo, ws_hi) = if ws.degree_u() + ws.degree_v() == 0 {
            (ws.coeffs()[0], ws.coeffs()[0])
        } else {
            ws.restrict(cell.u[0], cell.u[1], cell.v[0], cell.v[1]).bounds()
        };
        let (w2_lo, w2_hi) = ((wc_lo * ws_lo).powi(2), (wc_hi * ws_hi).powi(2));
        (self.clear_gap * if self.clear_gap < 0.0 { w2_lo } else { w2_hi }, self.hit_gap * w2_lo)
    }
}

/// What examining a cell decided.
enum Examined {
    Clear,
    /// A contact at the cell-local (t, x, y), every earlier s of the cell clear.
    Contact(f64, f64, f64),
    /// A contact at the cell-local (t, x, y) (the first contact is no
    /// later), the cell before it still open: it is split.
    Found(f64, f64, f64),
    Split,
}

/// The first contact of the ball of radius `r` on `path` with `surface`
/// (see the module doc), piece by piece in order.
pub(crate) fn first_contact_clip(path: &Curve, r: f64, surface: &Surface, tol: f64, stats: &mut QueryStats) -> ClipOutcome {
    for piece in &path.pieces {
        match piece_contact(piece, r, surface, tol, stats) {
            ClipOutcome::Clear => continue,
            decided => return decided,
        }
    }
    ClipOutcome::Clear
}

/// N on the part of the piece and of patch `k` that [`box_clip`] leaves
/// (None when it proves them farther apart than r + tol).
fn patch_cell(context: &Piece, k: usize, r: f64) -> Option<Cell> {
    let tol = context.tol;
    let (ranges, curve, patch) = box_clip(&context.piece.bezier, &context.surface.patches[k].bezier, r + tol)?;
    let (curve, patch) = (&curve, &patch);
    let GapFactors { mut d, ww, polynomial, terms } = GapFactors::new(curve, patch);
    let magnitude = d.iter().map(|x| x.max_abs().powi(2)).sum::<f64>() + (r * ww.max_abs()).powi(2);
    let n = if polynomial {
        let w = ww.coeffs()[0];
        trivariate::sum_of_squares(&d).shift(-(r * w).powi(2))
    } else {
        // The weight term as a fourth pair (r W) · (-r W).
        let mut e = d.clone();
        d.push(ww.scale(r));
        e.push(ww.scale(-r));
        trivariate::dot(&d, &e)
    };
    let err = (terms + 8.0) * f64::EPSILON * magnitude;
    let [s_range, u_range, v_range] = ranges;
    let mut cell = Cell { patch: k, s: s_range, u: u_range, v: v_range, n, err, clear: 0.0, hit: 0.0 };
    (cell.clear, cell.hit) = context.levels(&cell);
    Some(cell)
}

/// The factors of the squared distance between a path piece and a patch
/// as trivariate polynomials: D_c = X_c ⊗ W_S - W_C ⊗ Y_c (coordinates
/// about the path's box center, which keeps the coefficients small) and
/// W = W_C ⊗ W_S, all at the degrees (p, m, n) of the path and the patch,
/// so that |C - S|² = Σ_c D_c² / W².
pub(super) struct GapFactors {
    pub d: Vec<Bernstein3>,
    pub ww: Bernstein3,
    /// Both polynomial: W is a constant (degree 0 in every axis).
    pub polynomial: bool,
    /// (p + 1)(m + 1)(n + 1): a coefficient of a product of two such
    /// factors sums at most this many terms with binomial weights adding
    /// to one, so its rounding is below that many ulps of the factors'
    /// largest coefficients' product.
    pub terms: f64,
}

impl GapFactors {
    pub fn new(curve: &RationalBezierCurve, patch: &RationalBezierSurface) -> Self {
        let (clo, chi) = curve.control_box();
        let o = math::midpoint(&clo, &chi);
        let (wc, ws) = (curve.weight(), patch.weight());
        let (p, m, q) = (curve.degree(), patch.degree_u(), patch.degree_v());
        let polynomial = curve.is_polynomial() && patch.is_polynomial();
        let (wc_up, ws_up) = (wc.elevate_to(p), ws.elevate_to(m, q));
        let d = (0..3)
            .map(|c| {
                let x = curve.numerators()[c].elevate_to(p).add_scaled(&wc_up, -o[c]);
                let y = patch.numerators()[c].elevate_to(m, q).add_scaled(&ws_up, -o[c]);
                Bernstein3::outer(&x, &ws_up).add_scaled(&Bernstein3::outer(&wc_up, &y), -1.0)
            })
            .collect();
        let ww = if polynomial { Bernstein3::outer(wc, ws) } else { Bernstein3::outer(&wc_up, &ws_up) };
        Self { d, ww, polynomial, terms: ((p + 1) * (m + 1) * (q + 1)) as f64 }
    }
}

/// Rounds of [`box_clip`] at most (each removes at least a fifth).
const BOX_CLIP_ROUNDS: usize = 8;

/// Clips the path piece's s-range and the patch's (u, v) box against each
/// other's control boxes grown by `reach` = r + tol, by the hull of each
/// coordinate's numerator against the box's faces: where the path's center
/// is outside the patch's box grown by the reach (the patch lies in its
/// control box), the gap is above tol; where the patch is outside the
/// path's grown box, no center comes within the reach of it. Alternates
/// until a round removes less than a fifth. Returns the ranges (piece-local
/// s, patch-local u and v) with the piece and the patch restricted to them
/// (None: the two are farther apart than the reach).
fn box_clip(
    curve: &RationalBezierCurve,
    patch: &RationalBezierSurface,
    reach: f64,
) -> Option<([[f64; 2]; 3], RationalBezierCurve, RationalBezierSurface)> {
    let mut ranges = [[0.0, 1.0]; 3];
    let (mut curve, mut patch) = (curve.clone(), patch.clone());
    for _ in 0..BOX_CLIP_ROUNDS {
        let (plo, phi) = patch.control_box();
        let mut keep: [(f64, f64); 3] = [(0.0, 1.0); 3];
        for c in 0..3 {
            let (x, w) = (&curve.numerators()[c], curve.weight());
            // Some coefficient of X_c - (plo_c - R) W must reach 0 from
            // below, and some of X_c - (phi_c + R) W from above (for a
            // polynomial piece, X_c itself the levels times the weight).
            let (above, below) = if w.degree() == 0 {
                let w0 = w.coeffs()[0];
                (hull_sublevel(x.coeffs(), (plo[c] - reach) * w0, false)?, hull_sublevel(x.coeffs(), (phi[c] + reach) * w0, true)?)
            } else {
                (
                    hull_sublevel(x.add_scaled(w, -(plo[c] - reach)).coeffs(), 0.0, false)?,
                    hull_sublevel(x.add_scaled(w, -(phi[c] + reach)).coeffs(), 0.0, true)?,
                )
            };
            keep[0] = (keep[0].0.max(above.0).max(below.0), keep[0].1.min(above.1).min(below.1));
        }
        if keep[0].0 > keep[0].1 {
            return None;
        }
        curve = curve.restrict(keep[0].0, keep[0].1);
        let (clo, chi) = curve.control_box();
        for c in 0..3 {
            let (y, w) = (&patch.numerators()[c], patch.weight());
            // The same for the patch's projections onto u and v.
            let (lo_level, hi_level) = (clo[c] - reach, chi[c] + reach);
            let chains = if w.degree_u() + w.degree_v() == 0 {
                let w0 = w.coeffs()[0];
                let (u, v) = (y.u_envelope(), y.v_envelope());
                [(u.1, lo_level * w0, u.0, hi_level * w0), (v.1, lo_level * w0, v.0, hi_level * w0)]
            } else {
                let w = &w.elevate_to(y.degree_u(), y.degree_v());
                let (au, av) =
                    (Bernstein2::combined_u_envelope(1.0, y, -lo_level, w), Bernstein2::combined_v_envelope(1.0, y, -lo_level, w));
                let (bu, bv) =
                    (Bernstein2::combined_u_envelope(1.0, y, -hi_level, w), Bernstein2::combined_v_envelope(1.0, y, -hi_level, w));
                [(au.1, 0.0, bu.0, 0.0), (av.1, 0.0, bv.0, 0.0)]
            };
            for (axis, (upper, up_level, lower, down_level)) in [1, 2].into_iter().zip(chains) {
                let up = hull_sublevel(&upper, up_level, false)?;
                let down = hull_sublevel(&lower, down_level, true)?;
                keep[axis] = (keep[axis].0.max(up.0).max(down.0), keep[axis].1.min(up.1).min(down.1));
            }
        }
        if keep.iter().any(|(a, b)| a > b) {
            return None;
        }
        let kept: f64 = keep.iter().map(|(a, b)| b - a).product();
        let [_, (u0, u1), (v0, v1)] = keep;
        patch = patch.restrict(u0, u1, v0, v1);
        for (range, (a, b)) in ranges.iter_mut().zip(keep) {
            *range = [lerp(*range, a), lerp(*range, b)];
        }
        if kept > CLIP_KEEP {
            break;
        }
    }
    Some((ranges, curve, patch))
}

/// One path piece against every patch.
fn piece_contact(piece: &CurvePiece, r: f64, surface: &Surface, tol: f64, stats: &mut QueryStats) -> ClipOutcome {
    let context = Piece {
        piece,
        surface,
        clear_gap: tol * tol - 2.0 * r * tol,
        hit_gap: tol * tol + 2.0 * r * tol,
        tol,
        speed: piece.bezier.speed_bound(),
    };
    // The patches whose boxes come within r + tol of the path's (the
    // surface's box hierarchy), each clipped against the path.
    let (lo, hi) = piece.bezier.control_box();
    let path_box = Aabb { lo, hi };
    let mut heap: BinaryHeap<LeastFirst<Cell>> = BinaryHeap::new();
    surface.bvh().search(
        |b| b.gap(&path_box) <= r + tol,
        |k| {
            heap.extend(patch_cell(&context, k, r).map(|cell| LeastFirst { key: cell.s[0], item: cell }));
            false
        },
    );
    let mut best: Option<(f64, SweptPlace)> = None;
    let mut examined = 0usize;
    while let Some(LeastFirst { item: mut cell, .. }) = heap.pop() {
        let best_s = best.as_ref().map_or(f64::INFINITY, |b| b.0);
        if cell.s[0] >= best_s {
            break;
        }
        examined += 1;
        if examined > MAX_BOXES {
            return ClipOutcome::Undecided;
        }
        if cell.s[1] > best_s {
            let b = (best_s - cell.s[0]) / (cell.s[1] - cell.s[0]);
            let magnitude = cell.n.max_abs();
            cell.restrict(0, 0.0, b, magnitude);
        }
        match examine(&context, &mut cell, stats) {
            Examined::Clear => {}
            Examined::Contact(t, x, y) => {
                let s = lerp(cell.s, t);
                if s < best_s {
                    best = Some((s, contact_place(piece, surface, &cell, t, x, y)));
                }
            }
            Examined::Found(t, x, y) => {
                let s = lerp(cell.s, t);
                if s < best_s {
                    best = Some((s, contact_place(piece, surface, &cell, t, x, y)));
                }
                // The ball moves less than tol/2 over the cell before the
                // contact: any earlier contact in it is as good an answer.
                if (s - cell.s[0]) * context.speed <= 0.5 * tol {
                    continue;
                }
                stats.subdivisions += 1;
                let magnitude = cell.n.max_abs();
                cell.restrict(0, 0.0, t, magnitude);
                for half in split(cell) {
                    heap.push(LeastFirst { key: half.s[0], item: half });
                }
            }
            Examined::Split => {
                stats.subdivisions += 1;
                for half in split(cell) {
                    heap.push(LeastFirst { key: half.s[0], item: half });
                }
            }
        }
    }
    match best {
        Some((_, place)) => ClipOutcome::Contact(place),
        None => ClipOutcome::Clear,
    }
}

/// The two halves of a cell, split across the axis along which N varies
/// most.
fn split(mut cell: Cell) -> [Cell; 2] {
    let variation = cell.n.axis_variations();
    let axis = (0..3).max_by(|&a, &b| variation[a].total_cmp(&variation[b])).expect("three axes");
    let magnitude = cell.n.max_abs();
    let mut left = cell.clone();
    left.restrict(axis, 0.0, 0.5, magnitude);
    cell.restrict(axis, 0.5, 1.0, magnitude);
    [left, cell]
}

/// The place of a contact at cell-local (t, x, y).
fn contact_place(piece: &CurvePiece, surface: &Surface, cell: &Cell, t: f64, x: f64, y: f64) -> SweptPlace {
    let s = lerp(cell.s, t);
    let (u, v) = (lerp(cell.u, x), lerp(cell.v, y));
    let patch = &surface.patches[cell.patch];
    let at = Place { param: Params::from_slice(&patch.to_surface_params(u, v)), point: patch.bezier.eval(u, v), ..Default::default() };
    SweptPlace { time: piece.to_curve_param(s), center: piece.bezier.eval(s), at }
}

/// Clips a cell until a clip keeps most of it, then decides it by the end
/// game or asks for a split.
fn examine(context: &Piece, cell: &mut Cell, stats: &mut QueryStats) -> Examined {
    loop {
        stats.clips += 1;
        let clear = cell.clear + cell.err;
        let (chains, hi) = cell.n.axis_minimums();
        let lo = chains[0].iter().fold(f64::INFINITY, |a, &b| a.min(b));
        if lo > clear {
            return Examined::Clear;
        }
        // A cell whose coefficients span less than the band between the
        // levels: every point of it is a contact, its first s the first.
        if hi - lo + 2.0 * cell.err <= cell.hit - cell.clear {
            return Examined::Contact(0.0, 0.5, 0.5);
        }
        // The cell's first s is a contact where N there is at a corner of
        // the cell's uv box (the corner coefficients of the net at s-index 0
        // are values of N).
        if let Some((x, y)) = cell.start_corner_contact() {
            return Examined::Contact(0.0, x, y);
        }
        let mut keep = [(0.0, 1.0); 3];
        for (chain, k) in chains.iter().zip(keep.iter_mut()) {
            match hull_sublevel(chain, clear, true) {
                Some(iv) => *k = iv,
                None => return Examined::Clear,
            }
        }
        let magnitude = hi.max(-lo);
        for (axis, &(a, b)) in keep.iter().enumerate() {
            cell.restrict(axis, a, b, magnitude);
        }
        let kept: f64 = keep.iter().map(|(a, b)| b - a).product();
        if kept > CLIP_KEEP {
            break;
        }
    }
    end_game(context, cell)
}

/// The end game of the module doc on a cell (a split where it does not
/// apply or does not settle).
///
/// h(t) = min_x N(t, x) is walked by Newton's method from the cell's start
/// (h' = N_s at the minimizer, the envelope theorem). Where h is convex, as
/// it is for a ball approaching a surface, the walk stays before the root
/// and reaches it quadratically; where a step overshoots past the band,
/// the root is bracketed and the walk goes on safeguarded by bisection.
fn end_game(context: &Piece, cell: &Cell) -> Examined {
    let n = &cell.n;
    let [p, m, q] = n.degree();
    let slack = cell.err + 8.0 * (p + m + q) as f64 * f64::EPSILON * n.max_abs();
    let Some(model) = UvModel::of(n, slack) else { return Examined::Split };
    let (clear, hit) = context.levels(cell);
    // A minimization may stop once its step gains less than this: far
    // inside the band between the levels.
    let enough = 1e-3 * (hit - clear);
    let ns = n.derivative(0);
    // N falls on the cell's s-range [0, t] (every coefficient of N_s there
    // below zero by more than its rounding).
    let falls_until = |t: f64| {
        let mut before = ns.clone();
        before.restrict_in_place(0, 0.0, t);
        before.bounds().1 + 4.0 * p as f64 * slack < 0.0
    };
    let at = |t: f64, from: (f64, f64)| {
        let net = n.at_s(t);
        let x = minimize(&net, from, &model, enough);
        let slope = ns.at_s(t).eval(x.0, x.1);
        (net.eval(x.0, x.1), x, slope, net)
    };
    let (mut t, mut lo, mut hi) = (0.0, 0.0, 1.0);
    let (mut value, mut x, mut slope, mut net) = at(0.0, (0.5, 0.5));
    if value + slack <= hit {
        return Examined::Contact(0.0, x.0, x.1);
    }
    let target = 0.5 * (clear + hit);
    let mut found: Option<(f64, (f64, f64))> = None;
    for _ in 0..NEWTON_STEPS {
        if value + slack <= hit {
            // A contact at t; certified when N falls on [0, t] and is above
            // the clear level everywhere at t.
            if convex_lower_bound(&net, x, &model) - slack > clear {
                if falls_until(t) {
                    return Examined::Contact(t, x.0, x.1);
                }
                // At the root, but N does not fall on the whole cell before
                // it: walking on will not change that.
                found = Some((t, x));
                break;
            }
            found = Some((t, x));
        }
        if value > target {
            lo = t;
        } else {
            hi = t;
        }
        let next = if slope < 0.0 { t - (value - target) / slope } else { f64::INFINITY };
        if next >= 1.0 && hi >= 1.0 {
            // The root lies beyond the cell (or h rises here): the cell is
            // clear if it is at its end and N falls throughout.
            let (end_value, xe, _, end) = at(1.0, x);
            if end_value > hit && convex_lower_bound(&end, xe, &model) - slack > clear && falls_until(1.0) {
                return Examined::Clear;
            }
            break;
        }
        t = if next > lo && next < hi { next } else { 0.5 * (lo + hi) };
        (value, x, slope, net) = at(t, x);
        if hi - lo <= 4.0 * f64::EPSILON {
            break;
        }
    }
    match found {
        Some((t, x)) => Examined::Found(t, x.0, x.1),
        None => Examined::Split,
    }
}

/// How N depends on (u, v) over a cell, the shape the end game needs: a
/// coordinate along which N rises (falls) throughout is fixed at its low
/// (high) end, where N's minimum over the box lies for every s; along the
/// free ones N is convex with Hessian at least λ.
struct UvModel {
    fixed: [Option<f64>; 2],
    lambda: f64,
}

impl UvModel {
    /// The model of a cell's N from its coefficients (None where neither
    /// convexity nor monotony can be shown), with `slack` the coefficients'
    /// rounding bound.
    fn of(n: &Bernstein3, slack: f64) -> Option<Self> {
        let [_, m, q] = n.degree();
        // The Hessian bounds hold on every sub-box of the cell too.
        let (uu, vv, uv) = n.uv_second_derivative_bounds();
        let e2 = 4.0 * ((m * m + q * q) as f64) * slack;
        let (a, c, b) = (uu - e2, vv - e2, uv + e2);
        let lambda = 0.5 * (a + c) - (0.25 * (a - c).powi(2) + b * b).sqrt();
        if lambda > 0.0 {
            return Some(Self { fixed: [None, None], lambda });
        }
        // An edge or corner contact: N monotone across it.
        let fixed = [n.least_end(1, 2.0 * m as f64 * slack), n.least_end(2, 2.0 * q as f64 * slack)];
        let lambda = match fixed {
            [None, None] => return None,
            [None, Some(_)] => a,
            [Some(_), None] => c,
            [Some(_), Some(_)] => 1.0, // A corner: nothing is free.
        };
        (lambda > 0.0).then_some(Self { fixed, lambda })
    }
}

/// The minimizer over \[0, 1\]² of a net of the shape `model` describes,
/// by projected Newton on its free coordinates from `start` (a free
/// coordinate at a bound with the gradient pointing out stays there),
/// until a step is shorter than [`MINIMIZE_STEP`] or gains less than
/// `enough`.
fn minimize(net: &Bernstein2, start: (f64, f64), model: &UvModel, enough: f64) -> (f64, f64) {
    let (mut x, mut y) = (model.fixed[0].unwrap_or(start.0), model.fixed[1].unwrap_or(start.1));
    for _ in 0..MINIMIZE_STEPS {
        let [_, gx, gy, hxx, hxy, hyy] = net.eval_with_hessian(x, y);
        let free_x = model.fixed[0].is_none() && !((x <= 0.0 && gx > 0.0) || (x >= 1.0 && gx < 0.0));
        let free_y = model.fixed[1].is_none() && !((y <= 0.0 && gy > 0.0) || (y >= 1.0 && gy < 0.0));
        let (dx, dy) = match (free_x, free_y) {
            (true, true) => {
                let det = hxx * hyy - hxy * hxy;
                if det.is_nan() || det <= 0.0 {
                    break;
                }
                ((hxy * gy - hyy * gx) / det, (hxy * gx - hxx * gy) / det)
            }
            (true, false) if hxx > 0.0 => (-gx / hxx, 0.0),
            (false, true) if hyy > 0.0 => (0.0, -gy / hyy),
            _ => break,
        };
        let (nx, ny) = ((x + dx).clamp(0.0, 1.0), (y + dy).clamp(0.0, 1.0));
        let moved = (nx - x).abs() + (ny - y).abs();
        // The Newton decrement: what the step still gains.
        let gain = -(gx * (nx - x) + gy * (ny - y));
        (x, y) = (nx, ny);
        if moved <= MINIMIZE_STEP || gain <= enough {
            break;
        }
    }
    (x, y)
}

/// A lower bound of the net over \[0, 1\]² from its value and gradient at
/// a point of the face `model` fixes: N over the box is at least N on the
/// face, and there at least N(x) + ∇N·d + λ|d|²/2 over the free
/// coordinates, minimized coordinate by coordinate.
fn convex_lower_bound(net: &Bernstein2, (x, y): (f64, f64), model: &UvModel) -> f64 {
    let (value, gx, gy) = net.eval_with_gradient(x, y);
    let along = |fixed: Option<f64>, at: f64, g: f64| if fixed.is_some() { 0.0 } else { convex_drop(at, g, model.lambda) };
    value + along(model.fixed[0], x, gx) + along(model.fixed[1], y, gy)
}
