//! The clearance of a swept sphere that misses a surface: the smallest gap
//! min_s dist(C(s), S) - r over the whole path, as one Bernstein problem
//! in (s, u, v).
//!
//! # The function
//!
//! With the factors of [`GapFactors`] (D_c = X_c W_S - Y_c W_C and
//! W = W_C W_S), the squared distance is the ratio of two trivariate
//! Bernstein polynomials of degrees (2p, 2m, 2n),
//!
//! ```text
//! |C - S|² = A / B,   A = Σ_c D_c²,   B = W²   (B = w², a constant, for a
//! polynomial path and patch).
//! ```
//!
//! B's coefficients are positive, so A / B on a cell is at least the least
//! ratio A_i / B_i of their coefficients; a value at any point bounds the
//! minimum above.
//!
//! # Branch and bound
//!
//! Cells wait in order of their lower bound (each patch first as its
//! control box's squared distance to the piece's, formed into A and B only
//! when that bound is reached). A popped cell is evaluated at its middle
//! (the upper bound improves), then either decided by the end game or split
//! across the axis along which A varies most. The search ends when no cell
//! can hold a squared distance below the best by more than the band
//! tol·sqrt(best) (the distance is then within tol of the minimum).
//!
//! # The end game
//!
//! With c the best squared distance less the band, a cell cannot improve
//! on the best when P = A - c B > 0 on it. Where P is convex on the cell
//! (a bound λ > 0 on its Hessian's eigenvalues from the coefficient ranges
//! of its second derivatives: Weyl's inequality about the middle's
//! Hessian, or Gershgorin), or monotone across a face, its minimum is found
//! by projected Newton in (s, u, v) (the point also bounds the best from
//! above) and bounded below by the convex model P(x) + ∇P·d + λ|d|²/2
//! minimized over the cell coordinate by coordinate: the cell is done when
//! that bound is positive.
//!
//! Searches past [`MAX_CELLS`] cells (and [`CELLS_PER_PATCH`] more for
//! each patch formed) are left to the subdivision sweep
//! ([`super::sweep::min_gap_sweep`]), with the best gap found.

use std::collections::BinaryHeap;

use crate::bernstein::trivariate::{self, Bernstein3};
use crate::curve::{Curve, CurvePiece};
use crate::math::{self, lerp};
use crate::query::{Params, Place, QueryStats};
use crate::surface::Surface;

use super::contact_clip::GapFactors;
use super::{convex_drop, LeastFirst, SweptPlace};

/// Cells one clearance search examines, beyond [`CELLS_PER_PATCH`] for each
/// patch it forms, before it is left to the subdivision sweep.
pub const MAX_CELLS: usize = 64;

/// More cells allowed for each patch whose function is formed.
pub const CELLS_PER_PATCH: usize = 32;

/// Projected Newton steps of one end game.
const NEWTON_STEPS: usize = 16;

/// A cell of (s, u, v) for one path piece and one patch.
#[derive(Clone, Debug)]
struct Cell {
    piece: usize,
    patch: usize,
    /// Piece-local s and patch-local (u, v) ranges.
    ranges: [[f64; 2]; 3],
    /// A on the cell, reparametrized to \[0, 1\]³ (None: not formed yet, the
    /// cell is the whole piece and patch).
    a: Option<Bernstein3>,
    /// B on the cell (None: a polynomial path and patch, B = `w2`).
    b: Option<Bernstein3>,
    w2: f64,
    /// Bounds on the rounding of A's and B's coefficients.
    err: f64,
    err_b: f64,
    /// Lower bound of the squared distance on the cell.
    lower: f64,
}

/// The best squared distance found and where (piece, patch, s, u, v).
struct Best {
    d2: f64,
    at: (usize, usize, f64, f64, f64),
}

/// How a clearance search ended.
pub(crate) enum Clearance {
    /// The smallest gap, within the tolerance, and where it occurs.
    Found(f64, SweptPlace),
    /// Not decided here (see the module doc), with the smallest gap seen.
    Undecided(Option<(f64, SweptPlace)>),
}

/// The smallest gap of the ball of radius `r` on `path` to `surface` and
/// where it occurs, within `tol` of the true minimum.
pub(crate) fn min_gap_clip(path: &Curve, r: f64, surface: &Surface, tol: f64, stats: &mut QueryStats) -> Clearance {
    if surface.patches.is_empty() {
        return Clearance::Undecided(None);
    }
    let mut heap = BinaryHeap::new();
    for (i, piece) in path.pieces.iter().enumerate() {
        let (clo, chi) = piece.bezier.control_box();
        for (k, patch) in surface.patches.iter().enumerate() {
            let (plo, phi) = patch.bezier.control_box();
            let gap = (0..3).map(|c| (plo[c] - chi[c]).max(clo[c] - phi[c]).max(0.0).powi(2)).sum::<f64>();
            let unformed =
                Cell { piece: i, patch: k, ranges: [[0.0, 1.0]; 3], a: None, b: None, w2: 1.0, err: 0.0, err_b: 0.0, lower: gap };
            heap.push(LeastFirst { key: unformed.lower, item: unformed });
        }
    }
    // The ends of the path against the whole surface would need the point
    // kernel; the middle of the first cell of each piece seeds the bound.
    let mut best: Option<Best> = None;
    let (mut examined, mut formed) = (0usize, 0usize);
    while let Some(LeastFirst { item: cell, .. }) = heap.pop() {
        let band = best.as_ref().map_or(0.0, |b| tol * b.d2.sqrt().max(tol));
        if best.as_ref().is_some_and(|b| cell.lower >= b.d2 - band) {
            break;
        }
        examined += 1;
        if examined > MAX_CELLS + CELLS_PER_PATCH * formed {
            return Clearance::Undecided(best.map(|b| place(path, surface, r, &b)));
        }
        let Some(a) = &cell.a else {
            formed += 1;
            let formed_cell = form(&path.pieces[cell.piece], surface, cell.piece, cell.patch);
            heap.push(LeastFirst { key: formed_cell.lower, item: formed_cell });
            continue;
        };
        stats.clips += 1;
        // The middle's value improves the upper bound.
        consider(&mut best, &cell, a, (0.5, 0.5, 0.5));
        if let Some(done) = end_game(&cell, a, &mut best, tol) {
            if done {
                continue;
            }
        }
        stats.subdivisions += 1;
        let variation = a.axis_variations();
        let axis = (0..3).max_by(|&x, &y| variation[x].total_cmp(&variation[y])).expect("three axes");
        for (lo, hi) in [(0.0, 0.5), (0.5, 1.0)] {
            let mut half = a.clone();
            half.restrict_in_place(axis, lo, hi);
            let half_b = cell.b.as_ref().map(|b| {
                let mut b = b.clone();
                b.restrict_in_place(axis, lo, hi);
                b
            });
            let mut ranges = cell.ranges;
            ranges[axis] = [lerp(ranges[axis], lo), lerp(ranges[axis], hi)];
            let level_growth = 2.0 * (a.degree()[axis] as f64 + 1.0) * f64::EPSILON;
            let err = cell.err + level_growth * a.max_abs();
            let err_b = cell.err_b + level_growth * cell.b.as_ref().map_or(0.0, |b| b.max_abs());
            let lower = ratio_lower_bound(&half, half_b.as_ref(), cell.w2, err, err_b);
            let band = best.as_ref().map_or(0.0, |b| tol * b.d2.sqrt().max(tol));
            if best.as_ref().is_some_and(|b| lower >= b.d2 - band) {
                continue;
            }
            heap.push(LeastFirst { key: lower, item: Cell { ranges, a: Some(half), b: half_b, err, err_b, lower, ..cell.clone() } });
        }
    }
    match best {
        Some(b) => {
            let (gap, at) = place(path, surface, r, &b);
            Clearance::Found(gap, at)
        }
        None => Clearance::Undecided(None),
    }
}

/// The gap and the place of a best point.
fn place(path: &Curve, surface: &Surface, r: f64, best: &Best) -> (f64, SweptPlace) {
    let (i, k, s, u, v) = best.at;
    let piece = &path.pieces[i];
    let patch = &surface.patches[k];
    let center = piece.bezier.eval(s);
    let point = patch.bezier.eval(u, v);
    let at = Place { param: Params::from_slice(&patch.to_surface_params(u, v)), point, ..Default::default() };
    ((math::dist(&center, &point) - r).max(0.0), SweptPlace { time: piece.to_curve_param(s), center, at })
}

/// A and B of one piece and one patch on the whole cube.
fn form(piece: &CurvePiece, surface: &Surface, i: usize, k: usize) -> Cell {
    let GapFactors { d, ww, polynomial, terms } = GapFactors::new(&piece.bezier, &surface.patches[k].bezier);
    let magnitude = d.iter().map(|x| x.max_abs().powi(2)).sum::<f64>();
    let a = trivariate::sum_of_squares(&d);
    let err = (terms + 8.0) * f64::EPSILON * magnitude;
    let err_b = (terms + 8.0) * f64::EPSILON * ww.max_abs().powi(2);
    let (b, w2) = if polynomial { (None, ww.coeffs()[0].powi(2)) } else { (Some(trivariate::sum_of_squares(&[ww])), 1.0) };
    let lower = ratio_lower_bound(&a, b.as_ref(), w2, err, err_b);
    Cell { piece: i, patch: k, ranges: [[0.0, 1.0]; 3], a: Some(a), b, w2, err, err_b, lower }
}

/// The least ratio A_i / B_i of the coefficients (A's lowered and B's
/// raised by their rounding bounds): a lower bound of A / B on the cell
/// (B's coefficients are positive), never below zero.
fn ratio_lower_bound(a: &Bernstein3, b: Option<&Bernstein3>, w2: f64, err: f64, err_b: f64) -> f64 {
    let least = match b {
        None => (a.bounds().0 - err) / w2,
        Some(b) => a.coeffs().iter().zip(b.coeffs()).map(|(x, y)| (x - err).max(0.0) / (y + err_b)).fold(f64::INFINITY, f64::min),
    };
    least.max(0.0)
}

/// A / B at the cell-local point x.
fn squared_distance(cell: &Cell, a: &Bernstein3, (t, x, y): (f64, f64, f64)) -> f64 {
    let denominator = cell.b.as_ref().map_or(cell.w2, |b| b.eval(t, x, y));
    (a.eval(t, x, y) / denominator).max(0.0)
}

/// Records the squared distance at the cell-local point x when it is the
/// best so far.
fn consider(best: &mut Option<Best>, cell: &Cell, a: &Bernstein3, (t, x, y): (f64, f64, f64)) {
    let d2 = squared_distance(cell, a, (t, x, y));
    if best.as_ref().is_none_or(|b| d2 < b.d2) {
        let [s, u, v] = cell.ranges;
        *best = Some(Best { d2, at: (cell.piece, cell.patch, lerp(s, t), lerp(u, x), lerp(v, y)) });
    }
}

/// The end game of the module doc: Some(true) when the cell is done (its
/// minimum recorded and bounded within the band), Some(false) when Newton
/// ran but the bound is not tight enough, None when A is not provably
/// convex on the cell.
fn end_game(cell: &Cell, a: &Bernstein3, best: &mut Option<Best>, tol: f64) -> Option<bool> {
    // P = A - c B with c the level to prove: the best less its band.
    let level = best.as_ref().map(|b| b.d2 - tol * b.d2.sqrt().max(tol))?;
    let pn = match &cell.b {
        None => a.shift(-level * cell.w2),
        Some(b) => a.add_scaled(b, -level),
    };
    let pn = &pn;
    let [p, m, q] = pn.degree();
    let slack = cell.err + level * cell.err_b + 8.0 * (p + m + q) as f64 * f64::EPSILON * pn.max_abs();
    // An axis along which P rises (falls) throughout holds the cell's
    // minimum on its low (high) face.
    let degree = [p, m, q];
    let fixed: [Option<f64>; 3] = [0, 1, 2].map(|axis| pn.least_end(axis, 2.0 * degree[axis] as f64 * slack));
    // The Hessian over the free axes lies within R (entrywise) of the
    // Hessian at the cell's middle, R from the coefficient ranges of the
    // second derivatives: its eigenvalues are at least the middle's least
    // one minus |R| (Frobenius norm; Weyl's inequality).
    let free: Vec<usize> = (0..3).filter(|&k| fixed[k].is_none()).collect();
    let ranges = pn.second_derivative_ranges();
    let (_, _, mid) = pn.jet(0.5, 0.5, 0.5);
    let e2 = 4.0 * ((p * p + m * m + q * q) as f64) * slack;
    let entry = |i: usize, j: usize| [[0, 1, 2], [1, 3, 4], [2, 4, 5]][i][j];
    let mut radius2 = 0.0;
    for &i in &free {
        for &j in &free {
            let k = entry(i, j);
            let (lo, hi) = ranges[k];
            radius2 += ((hi - mid[k]).max(mid[k] - lo) + e2).powi(2);
        }
    }
    let sub: Vec<Vec<f64>> = free.iter().map(|&i| free.iter().map(|&j| mid[entry(i, j)]).collect()).collect();
    // Gershgorin on the ranges is the other bound (better when the mixed
    // terms are small); either holds.
    let gershgorin = free
        .iter()
        .map(|&i| {
            let off: f64 =
                free.iter().filter(|&&j| j != i).map(|&j| ranges[entry(i, j)].0.abs().max(ranges[entry(i, j)].1.abs()) + e2).sum();
            ranges[entry(i, i)].0 - e2 - off
        })
        .fold(f64::INFINITY, f64::min);
    let lambda = (least_eigenvalue(&sub) - radius2.sqrt()).max(gershgorin);
    if !free.is_empty() && (lambda.is_nan() || lambda <= 0.0) {
        return None;
    }
    let mut x = [0, 1, 2].map(|k| fixed[k].unwrap_or(0.5));
    for _ in 0..NEWTON_STEPS {
        let (_, g, h) = pn.jet(x[0], x[1], x[2]);
        let step = projected_newton_step(&x, &g, &h, &fixed);
        let moved: f64 = (0..3).map(|k| (step[k] - x[k]).abs()).sum();
        x = step;
        if moved <= 1e-12 {
            break;
        }
    }
    consider(best, cell, a, (x[0], x[1], x[2]));
    let (mut value, g, _) = pn.jet(x[0], x[1], x[2]);
    if cell.b.is_none() {
        // With B constant, P's Hessian does not depend on the level: prove
        // the level of the best just improved at x (P moves by a constant).
        let improved = best.as_ref().map_or(level, |b| b.d2 - tol * b.d2.sqrt().max(tol));
        value += (level - improved) * cell.w2;
    }
    let along = |k: usize| if fixed[k].is_some() { 0.0 } else { convex_drop(x[k], g[k], lambda) };
    // P > 0 on the cell: A / B > the level everywhere on it.
    Some(value + along(0) + along(1) + along(2) - slack > 0.0)
}

/// The least eigenvalue of a symmetric matrix of order 1 to 3 (+inf for
/// order 0): closed forms (the trigonometric one for order 3).
fn least_eigenvalue(a: &[Vec<f64>]) -> f64 {
    match a.len() {
        0 => f64::INFINITY,
        1 => a[0][0],
        2 => {
            let (p, q, r) = (a[0][0], a[0][1], a[1][1]);
            0.5 * (p + r) - (0.25 * (p - r).powi(2) + q * q).sqrt()
        }
        _ => {
            let off = a[0][1].powi(2) + a[0][2].powi(2) + a[1][2].powi(2);
            let mean = (a[0][0] + a[1][1] + a[2][2]) / 3.0;
            let spread = (((a[0][0] - mean).powi(2) + (a[1][1] - mean).powi(2) + (a[2][2] - mean).powi(2) + 2.0 * off) / 6.0).sqrt();
            if spread == 0.0 {
                return mean;
            }
            let b: Vec<Vec<f64>> = (0..3).map(|i| (0..3).map(|j| (a[i][j] - if i == j { mean } else { 0.0 }) / spread).collect()).collect();
            let det = b[0][0] * (b[1][1] * b[2][2] - b[1][2] * b[2][1]) - b[0][1] * (b[1][0] * b[2][2] - b[1][2] * b[2][0])
                + b[0][2] * (b[1][0] * b[2][1] - b[1][1] * b[2][0]);
            let phi = (0.5 * det).clamp(-1.0, 1.0).acos() / 3.0;
            mean + 2.0 * spread * (phi + 2.0 * std::f64::consts::PI / 3.0).cos()
        }
    }
}

/// One Newton step on a convex function over \[0, 1\]³ from x: fixed
/// coordinates and those at a bound with the gradient pointing out stay;
/// the others take the Newton step of the reduced system (Gaussian
/// elimination), clamped.
fn projected_newton_step(x: &[f64; 3], g: &[f64; 3], h: &[f64; 6], fixed: &[Option<f64>; 3]) -> [f64; 3] {
    let full = [[h[0], h[1], h[2]], [h[1], h[3], h[4]], [h[2], h[4], h[5]]];
    let free: Vec<usize> =
        (0..3).filter(|&k| fixed[k].is_none() && !((x[k] <= 0.0 && g[k] > 0.0) || (x[k] >= 1.0 && g[k] < 0.0))).collect();
    let n = free.len();
    let mut m = [[0.0; 4]; 3];
    for (r, &i) in free.iter().enumerate() {
        for (c, &j) in free.iter().enumerate() {
            m[r][c] = full[i][j];
        }
        m[r][3] = -g[i];
    }
    for c in 0..n {
        let pivot = (c..n).max_by(|&a, &b| m[a][c].abs().total_cmp(&m[b][c].abs())).expect("a row");
        m.swap(c, pivot);
        if m[c][c].abs() <= f64::MIN_POSITIVE {
            return *x;
        }
        for r in c + 1..n {
            let f = m[r][c] / m[c][c];
            for k in c..4 {
                m[r][k] -= f * m[c][k];
            }
        }
    }
    let mut d = [0.0; 3];
    for r in (0..n).rev() {
        let tail: f64 = (r + 1..n).map(|k| m[r][k] * d[k]).sum();
        d[r] = (m[r][3] - tail) / m[r][r];
    }
    let mut out = *x;
    for (r, &i) in free.iter().enumerate() {
        out[i] = (x[i] + d[r]).clamp(0.0, 1.0);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::least_eigenvalue;

    #[test]
    fn least_eigenvalues_of_small_symmetric_matrices() {
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(close(least_eigenvalue(&[vec![3.0]]), 3.0));
        assert!(close(least_eigenvalue(&[vec![2.0, 1.0], vec![1.0, 2.0]]), 1.0));
        assert!(close(least_eigenvalue(&[vec![1.0, 0.0, 0.0], vec![0.0, 3.0, 0.0], vec![0.0, 0.0, 2.0]]), 1.0));
        assert!(close(least_eigenvalue(&[vec![2.0, 1.0, 0.0], vec![1.0, 2.0, 0.0], vec![0.0, 0.0, 5.0]]), 1.0));
        // (4, 1, 1 | 1, 4, 1 | 1, 1, 4): eigenvalues 6, 3, 3.
        assert!(close(least_eigenvalue(&[vec![4.0, 1.0, 1.0], vec![1.0, 4.0, 1.0], vec![1.0, 1.0, 4.0]]), 3.0));
        assert!(close(least_eigenvalue(&[vec![2.0, 0.0, 0.0], vec![0.0, 2.0, 0.0], vec![0.0, 0.0, 2.0]]), 2.0));
    }
}
