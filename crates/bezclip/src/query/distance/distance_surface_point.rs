//! The global minimum distance from a surface to a point.
//!
//! The minimum of D = |S(u, v) - Q|² over a patch is either a stationary
//! point inside it (a common zero of equations 12 and 13, see
//! [`crate::query::extrema::extrema_surface_point`]) or on its boundary,
//! where it is a curve problem: the closest points on the four edge curves
//! (corners included, by the curve kernel's closest point,
//! [`crate::query::distance::distance_curve_point`]). All are compared; an edge whose
//! control box is farther than the best so far (plus the tolerance) cannot
//! hold the minimum and is skipped.
//!
//! # Branch and bound
//! Patches are taken best first from the surface's bounding volume
//! hierarchy ([`crate::surface::bvh`]), in order of the distance from Q to
//! their control box, and skipped (with whole subtrees) when that exceeds
//! the best distance so far (plus the tolerance): a point near a model of
//! thousands of patches visits O(log n) nodes and a few patches.
//!
//! # Inside a patch: seeds, screening, certified cells, then the solver
//! With D = |Y|² / W² (Y = X - Q·W) and F_ρ = |Y|² - ρ²·W² (equation 11 of
//! the paper: the sphere of radius ρ about Q):
//!
//! 1. **Seeds.** D at the centers of the patch's 8 × 8 leaf cells
//!    ([`PatchCells`], formed once per patch) and a few box-constrained
//!    Gauss-Newton steps from the nearest give the best so far before any
//!    net is formed (`seed_distance`).
//! 2. **Screening** (`screen`): a quadtree of depth `SCREEN_DEPTH` over
//!    the patch, the nets of |Y|² and W² halved along with the cells. To
//!    depth 3 a cell whose control box ([`PatchCells`]) is farther than
//!    r = best + tol is dropped before its nets are formed (a patch none
//!    of whose leaf boxes is within r is skipped before it is seeded), the
//!    nearest box is judged first, and a patch unsettled as a whole goes
//!    straight to its few live cells of depth 2 (`jump_to_depth_2`). A cell
//!    is dropped when every coefficient of F_r, r = best + tol, exceeds the
//!    roundoff (|S - Q| > r on the closed cell). It is kept for the edges
//!    only when one partial derivative of F_ρ keeps one sign on it for
//!    ρ at both ends of \[ρ_lo, r\] (`Bounds::monotone`: no stationary
//!    point of D there). Otherwise, when F_ρ is
//!    proven strictly convex on the cell for every ρ in \[ρ_lo, r\]
//!    (`Bounds::convex`: the second-difference ranges of the nets at both
//!    ends), a stationary point of D in the cell with D <= r² is the unique
//!    minimizer of D there (see `Bounds::convex`); so the cell is dropped
//!    when the tangent-plane lower bound of the convex F_r at its clamped
//!    Newton minimizer exceeds the margin (`Bounds::lower_bound`), or
//!    settled by the stationary point that Newton's method finds inside it
//!    (`Bounds::stationary_point`), or kept for the edges when D's
//!    minimum on the cell lies on a face that confines every stationary
//!    point to within half a parameter tolerance of it
//!    (`Bounds::minimum_on_face`; the neighbour's Newton, which accepts
//!    points that close outside its cell, or the edge's curve solve meets
//!    it). Cells left at the last level survive.
//! 3. **Solver.** Only when cells survive is the gradient system of
//!    [`PatchSystem`] formed, on the sub-patch of the box they span (the
//!    whole patch when f or g vanishes on it), and solved by the bivariate
//!    clipping solver with a judge for every cell: dropped when F_r > 0
//!    coefficientwise as above (the best lowered by each cell's center),
//!    accepted whole when the distance on it is pinned to within the
//!    tolerance of its center's, d_c (|Y|² - a²W² >= 0 and b²W² - |Y|² >= 0
//!    coefficientwise with a, b = d_c ∓ tol/2), and polished by Newton's
//!    method. Every test demands a margin of the formation roundoff of
//!    |Y|²'s coefficients (near Q, r² is far below it).
//! 4. **Edges.** An edge is solved (curve kernel) only where a cell that was
//!    not dropped touches it and its control box is within best + tol.
//!
//! Every drop is a proof, so a minimum (and every minimum within the
//! tolerance of it) is found by step 2 or 3 or on an edge.
//!
//! # Equal minima
//! Every candidate within the tolerance of the minimum is kept
//! ([`SurfaceClosest::places`], sorted by surface parameters (u, then v),
//! points within a few tolerances of each other once); `distance` reports
//! the first, so the answer is deterministic. A point at the center of a
//! spherical patch makes f and g vanish identically (every point is
//! closest): the solver says so at once ([`crate::clip::bivariate::Vanishing`]),
//! the edges give the exact distance, and [`SurfaceClosest::uniform`] is
//! set. Likewise when only one of them vanishes (D depends on one
//! parameter: a point on a cylinder's axis), the edges hold the minimum.
//!
//! Exact to the tolerance: parameters to tol / |S_u|max, tol / |S_v|max.

use crate::bernstein::bivariate::{ratio_bounds, Bernstein2, TensorJet};
use crate::clip::bivariate::{ParamBox, Vanishing, Verdict};
use crate::math::{self, Vec3};
use crate::query::distance::distance_curve_point::{closest_on_curve, result_from_gap};
use crate::query::extrema::extrema_surface_point::{edge_map, place_on_patch, PatchSystem, POINT_CELL_TOLS};
use crate::query::surface_roots::MAX_PARAM_TOL;
use crate::query::{DistanceResult, Place, QueryError, QueryOptions, QueryStats};
use crate::surface::distance_nets::DistanceNets;
use crate::surface::point_cells::PatchCells;
use crate::surface::{RationalBezierSurface, Surface, SurfacePatch};

/// The closest places on a surface to a point.
#[derive(Clone, Debug, PartialEq)]
pub struct SurfaceClosest {
    /// The minimum distance.
    pub distance: f64,
    /// Every place within the tolerance of it, sorted by surface parameters
    /// (u, then v), each once; never empty. `distance` reports the first.
    pub places: Vec<Place>,
    /// True when a whole patch is at the minimum distance (f and g vanish
    /// identically there: Q at the center of a spherical patch); `places`
    /// then holds that patch's first corner.
    pub uniform: bool,
}

/// The bounds that prune cells: |Y|² and W² over the patch, and the
/// roundoff of |Y|²'s coefficients.
struct Bounds {
    d2: Bernstein2,
    w2: Bernstein2,
    /// A bound of the error of d2's coefficients, from the patch's
    /// [`DistanceNets`] (`DistanceNets::squared_offset`).
    /// It is what decides near Q: there r² (r ≈ tol) is far below it.
    roundoff: f64,
    /// max |d2_ij| and max |w2_ij|: the scales of the ulps of every value
    /// formed from the nets (kept: the tests ask for them per cell).
    d2_max: f64,
    w2_max: f64,
    /// Y_c = X_c - Q_c·W and W: their jets give those of d2 and w2 at a
    /// point (cheaper than evaluating the product nets).
    offsets: [Bernstein2; 3],
    weight: Bernstein2,
    /// d2 and w2 restricted to the cell being judged (storage formed on
    /// the solver's first cell, then reused; most patches never reach the
    /// solver).
    d2_cell: Option<Bernstein2>,
    w2_cell: Option<Bernstein2>,
}

impl Bounds {
    /// The bounds of `patch` for Q, with |Y|² and W² from the patch's
    /// [`DistanceNets`] (one combination of nets instead of four products)
    /// and the error bound of that combination.
    fn from_nets(patch: &RationalBezierSurface, nets: &DistanceNets, q: &Vec3) -> Self {
        let w = patch.weight();
        let x = patch.numerators();
        let offsets = [x[0].add_scaled(w, -q[0]), x[1].add_scaled(w, -q[1]), x[2].add_scaled(w, -q[2])];
        let (d2, roundoff) = nets.squared_offset(q);
        let w2 = nets.weight_squared();
        let (d2_max, w2_max) = (d2.max_abs(), w2.max_abs());
        Self { d2_cell: None, w2_cell: None, d2, w2, roundoff, d2_max, w2_max, offsets, weight: w.clone() }
    }

    /// Restricts d2 and w2 to `cell` (into `d2_cell`, `w2_cell`); true when
    /// W² is a constant (then `w2` itself serves).
    fn restrict_to(&mut self, cell: &ParamBox) -> bool {
        let ([u0, u1], [v0, v1]) = (cell.u, cell.v);
        self.d2_cell.get_or_insert_with(|| self.d2.clone()).assign_restricted(&self.d2, u0, u1, v0, v1);
        let constant_w = self.w2.degree_u() == 0 && self.w2.degree_v() == 0;
        if !constant_w {
            self.w2_cell.get_or_insert_with(|| self.w2.clone()).assign_restricted(&self.w2, u0, u1, v0, v1);
        }
        constant_w
    }

    /// True when every coefficient of |Y|² - r²W² (nets `d2` and `w2` of a
    /// cell, restricted from this patch's) exceeds the roundoff: |S - Q| > r
    /// on the whole closed cell (its edges included).
    fn outside_nets(&self, d2: &Bernstein2, w2: &Bernstein2, r: f64) -> bool {
        let (e, r2) = (self.roundoff, r * r);
        if w2.degree_u() == 0 && w2.degree_v() == 0 {
            let w = w2.coeffs()[0];
            d2.coeffs().iter().all(|&d| d - r2 * w > e)
        } else {
            d2.coeffs().iter().zip(w2.coeffs()).all(|(&d, &w)| d - r2 * w > e)
        }
    }

    /// The largest error of a coefficient (or a value) of |Y|² - r²W²:
    /// the formation roundoff plus a few ulps of the magnitudes.
    fn coeff_error(&self, r: f64) -> f64 {
        self.roundoff + 16.0 * f64::EPSILON * (self.d2_max + r * r * self.w2_max)
    }

    /// A bound of the error of F_ρ = |Y|² - ρ²W² (`rho2` = ρ²) and of its
    /// gradient times a cell width, computed at a point from the jets of
    /// Y and W ([`Bounds::jets`]; not from the nets, so without their
    /// formation roundoff): a few dozen ulps of the magnitudes.
    fn value_error(&self, rho2: f64) -> f64 {
        64.0 * f64::EPSILON * (self.d2_max + rho2 * self.w2_max)
    }

    /// An upper bound of the distance at a corner of a cell from the
    /// corner coefficients `d`, `w` of its nets (the values of |Y|² and W²
    /// there, up to the nets' errors): sqrt((d + e_d) / (w - e_w)), with
    /// e_d the formation roundoff plus the splits' ulps and e_w the
    /// latter's for W². A cell's corners come with its nets, so the
    /// screening lowers the best distance by the center of each cell it
    /// splits without evaluating the patch.
    fn distance_above(&self, d: f64, w: f64) -> f64 {
        let e_w = 16.0 * f64::EPSILON * self.w2_max;
        if w <= e_w {
            return f64::INFINITY;
        }
        ((d + self.coeff_error(0.0)).max(0.0) / (w - e_w)).sqrt()
    }

    /// The margin a value of |Y|² - r²W² computed at a point (with its
    /// tangent-plane correction) must exceed to prove it positive.
    fn margin(&self, r: f64) -> f64 {
        4.0 * self.coeff_error(r)
    }

    /// True when the cell holds no stationary point of D with D <= r²:
    /// one partial derivative of F_ρ = |Y|² - ρ²W² keeps one sign on the
    /// closed cell (its derivative net's coefficients, beyond their errors)
    /// for both ρ = ρ_lo and ρ = r ([`Bounds::rho_lo`]).
    ///
    /// At a stationary point x of D with D(x) = ρ² (so ρ in \[ρ_lo, r\]),
    /// ∇F_ρ(x) = W²∇D + (D - ρ²)∇W² = 0; but each partial of F_ρ is
    /// affine in ρ², so one sign at both ends is one sign at every ρ
    /// between. The minimum of D on such a cell lies on its boundary: on
    /// the patch's edges (solved as curves) or in a neighbouring cell.
    fn monotone(&self, d2: &Bernstein2, w2: &Bernstein2, rho_lo: f64, r: f64) -> bool {
        let degrees = [d2.degree_u() as f64, d2.degree_v() as f64];
        let sign = |rho: f64, k: usize| {
            let margin = 4.0 * degrees[k] * self.coeff_error(rho);
            Bernstein2::combined_partial_sign(1.0, d2, -rho * rho, w2, k, margin)
        };
        if w2.degree_u() == 0 && w2.degree_v() == 0 {
            // F_ρ's partials are |Y|²'s for every ρ.
            return (0..2).any(|k| sign(0.0, k).is_some());
        }
        (0..2).any(|k| sign(rho_lo, k).is_some_and(|s| sign(r, k) == Some(s)))
    }

    /// True when F_ρ = |Y|² - ρ²W² is strictly convex on the cell (nets
    /// `d2`, `w2`) for every ρ in \[ρ_lo, r\] ([`Bounds::rho_lo`]; for a
    /// polynomial patch the Hessian does not depend on ρ): the Hessian is
    /// linear in ρ², so positive definite at both ends suffices, and each
    /// is proven from the coefficient ranges of the second-derivative nets
    /// (min F_uu > 0, min F_vv > 0, min F_uu · min F_vv > max |F_uv|²,
    /// each beyond the differences of the coefficients' errors).
    ///
    /// Then a stationary point x of D in the cell with D(x) = ρ² <= r² is
    /// the unique minimizer of D on the cell: ∇F_ρ(x) = W²∇D + (D - ρ²)∇W²
    /// = 0, so x minimizes the convex F_ρ, F_ρ >= F_ρ(x) = 0 on the cell
    /// (D >= ρ²), with equality only at x.
    fn convex(&self, d2: &Bernstein2, w2: &Bernstein2, rho_lo: f64, r: f64) -> bool {
        let (m, n) = (d2.degree_u() as f64, d2.degree_v() as f64);
        let check = |(auu, avv, buv): (f64, f64, f64), rho: f64| {
            let e = 8.0 * self.coeff_error(rho);
            let (auu, avv, buv) = (auu - m * (m - 1.0) * e, avv - n * (n - 1.0) * e, buv + m * n * e);
            auu > 0.0 && avv > 0.0 && auu * avv > buv * buv
        };
        if w2.degree_u() == 0 && w2.degree_v() == 0 {
            return check(d2.second_derivative_bounds(), 0.0);
        }
        let bounds = |rho: f64| Bernstein2::combined_second_derivative_bounds(1.0, d2, -rho * rho, w2);
        check(bounds(rho_lo), rho_lo) && check(bounds(r), r)
    }

    /// ρ_lo = sqrt(min_ij d2_ij / w2_ij), at most r: D >= ρ_lo² on the cell
    /// (D = d2 / w2 is a convex combination of the ratios), so a
    /// stationary point there with D <= r² has ρ = sqrt(D) in \[ρ_lo, r\].
    /// 0 for a constant W² (where ρ does not matter).
    fn rho_lo(d2: &Bernstein2, w2: &Bernstein2, r: f64) -> f64 {
        if w2.degree_u() == 0 && w2.degree_v() == 0 {
            return 0.0;
        }
        let (lo, _) = ratio_bounds(d2, w2);
        lo.max(0.0).sqrt().min(r)
    }

    /// (F, F_u, F_v, F_uu, F_uv, F_vv) of F = |Y|² - ρ²W² at (u, v) in patch
    /// parameters.
    fn f_rho(&self, rho2: f64, u: f64, v: f64) -> [f64; 6] {
        let (d, w) = self.jets(u, v);
        std::array::from_fn(|k| d[k] - rho2 * w[k])
    }

    /// The jets (value, first and second partials: p, p_u, p_v, p_uu, p_uv,
    /// p_vv) of d2 = |Y|² and w2 = W² at (u, v), from those of Y_c and W:
    /// (a²)_u = 2a·a_u, (a²)_uv = 2(a_u·a_v + a·a_uv).
    fn jets(&self, u: f64, v: f64) -> ([f64; 6], [f64; 6]) {
        let square = |j: &[f64; 6], acc: &mut [f64; 6]| {
            let [a, au, av, auu, auv, avv] = *j;
            acc[0] += a * a;
            acc[1] += 2.0 * a * au;
            acc[2] += 2.0 * a * av;
            acc[3] += 2.0 * (au * au + a * auu);
            acc[4] += 2.0 * (au * av + a * auv);
            acc[5] += 2.0 * (av * av + a * avv);
        };
        // One jet for the offsets and (for a rational patch, at the same
        // degrees) the weight; a polynomial patch's weight is a constant.
        let jet = TensorJet::new(self.offsets[0].degree_u(), self.offsets[0].degree_v(), u, v);
        let mut d = [0.0; 6];
        for y in &self.offsets {
            square(&jet.eval_with_hessian(y.coeffs()), &mut d);
        }
        let mut w = [0.0; 6];
        let weight = &self.weight;
        let wj = if weight.degree_u() == 0 && weight.degree_v() == 0 {
            [weight.coeffs()[0], 0.0, 0.0, 0.0, 0.0, 0.0]
        } else {
            jet.eval_with_hessian(weight.coeffs())
        };
        square(&wj, &mut w);
        (d, w)
    }

    /// A lower bound of F_r = |Y|² - r²W² on a cell where it is convex:
    /// F_r(y) >= F_r(x) + ∇F_r(x)·(y - x) for any x in the cell, the linear
    /// part least at a corner. x is the cell's minimizer of F_r
    /// ([`Bounds::clamped_minimizer`]; only the bound's tightness depends
    /// on it).
    fn lower_bound(&self, cell: &ParamBox, r: f64) -> f64 {
        let r2 = r * r;
        let (u, v) = self.clamped_minimizer(cell, Some(r2));
        let [f, fu, fv, ..] = self.f_rho(r2, u, v);
        let lin = |g: f64, x: f64, [lo, hi]: [f64; 2]| (g * (lo - x)).min(g * (hi - x));
        f + lin(fu, u, cell.u) + lin(fv, v, cell.v)
    }

    /// The minimizer of F_ρ on the cell, approximated by Newton's method
    /// clamped to the cell from its center (on a face, Newton along it
    /// alone), with ρ² = `rho2`, or (`None`) ρ² = D at the current point,
    /// where ∇F_ρ = W²∇D: then it seeks D's minimizer on the cell.
    fn clamped_minimizer(&self, cell: &ParamBox, rho2: Option<f64>) -> (f64, f64) {
        let (mut u, mut v) = cell.center();
        for _ in 0..CELL_NEWTON_STEPS {
            let (d, w) = self.jets(u, v);
            let r2 = rho2.unwrap_or(d[0] / w[0]);
            let [_, fu, fv, fuu, fuv, fvv]: [f64; 6] = std::array::from_fn(|k| d[k] - r2 * w[k]);
            let det = fuu * fvv - fuv * fuv;
            if !(det > 0.0 && det.is_finite()) {
                break;
            }
            let nu = (u - (fvv * fu - fuv * fv) / det).clamp(cell.u[0], cell.u[1]);
            let nv = (v - (fuu * fv - fuv * fu) / det).clamp(cell.v[0], cell.v[1]);
            // On a face, Newton along it alone (the other coordinate held).
            let nv = if nu != u - (fvv * fu - fuv * fv) / det && fvv > 0.0 { (v - fv / fvv).clamp(cell.v[0], cell.v[1]) } else { nv };
            let nu = if nv != v - (fuu * fv - fuv * fu) / det && fuu > 0.0 { (u - fu / fuu).clamp(cell.u[0], cell.u[1]) } else { nu };
            let settled = (nu - u).abs() <= LOWER_BOUND_STEP && (nv - v).abs() <= LOWER_BOUND_STEP;
            (u, v) = (nu, nv);
            if settled {
                break;
            }
        }
        (u, v)
    }

    /// The stationary point of D near the closed cell (within `ptol` of
    /// it), by Newton's method on ∇F_ρ with ρ² = D at the current point
    /// (there ∇F_ρ = W²∇D and the Hessian is W² times D's), from `start`;
    /// `None` when it leaves the cell (beyond `ptol`) or the patch, or does
    /// not settle to `ptol / 16`.
    fn stationary_point(&self, cell: &ParamBox, start: (f64, f64), ptol: [f64; 2]) -> Option<(f64, f64)> {
        let (mut u, mut v) = start;
        let (u_lo, u_hi) = ((cell.u[0] - ptol[0]).max(0.0), (cell.u[1] + ptol[0]).min(1.0));
        let (v_lo, v_hi) = ((cell.v[0] - ptol[1]).max(0.0), (cell.v[1] + ptol[1]).min(1.0));
        for _ in 0..CELL_NEWTON_STEPS {
            let (dh, wh) = self.jets(u, v);
            let rho2 = dh[0] / wh[0];
            let [_, fu, fv, fuu, fuv, fvv]: [f64; 6] = std::array::from_fn(|k| dh[k] - rho2 * wh[k]);
            let det = fuu * fvv - fuv * fuv;
            if !(det > 0.0 && det.is_finite()) {
                return None;
            }
            let (du, dv) = (-(fvv * fu - fuv * fv) / det, -(fuu * fv - fuv * fu) / det);
            (u, v) = (u + du, v + dv);
            if !(u >= u_lo && u <= u_hi && v >= v_lo && v <= v_hi) {
                return None;
            }
            if du.abs() <= ptol[0] / 16.0 && dv.abs() <= ptol[1] / 16.0 {
                return Some((u, v));
            }
        }
        None
    }

    /// On a cell where F_ρ is convex for every ρ in \[ρ_lo, r\]
    /// ([`Bounds::convex`]), D's minimizer y on the cell when it lies on a
    /// face with every stationary point of D in the cell with D <= r²
    /// confined to within `ptol / 2` of that face; `None` when that is not
    /// shown.
    ///
    /// Such a stationary point x is the cell's unique minimizer of D (see
    /// [`Bounds::convex`]), so D(x) <= D(y) = ρ_y²; with F = F_ρy convex,
    /// 0 >= F(x) >= F(y) + ∇F(y)·(x - y). Where y sits on a face and F
    /// decreases out through it (∂F/∂u > 0 on the face u = u0, < 0 on
    /// u = u1; g = |∂F/∂u|), that face's term is g times x's distance from
    /// the face, and the other term is at least -|∂F/∂v|·(cell width) (or
    /// 0 when y is on a v face too, F decreasing out through that one as
    /// well): so x lies within
    /// (F(y)'s and the gradient's error + that term) / g of the face, where
    /// the neighbouring cell's Newton (which accepts points within `ptol`
    /// of its cell) or the patch edge's curve solve meets it.
    fn minimum_on_face(&self, cell: &ParamBox, r: f64, ptol: [f64; 2]) -> Option<(f64, f64)> {
        let (u, v) = self.clamped_minimizer(cell, None);
        let (d, w) = self.jets(u, v);
        let rho2 = d[0] / w[0];
        if rho2.is_nan() || rho2 > r * r {
            return None;
        }
        let [f, fu, fv, ..] = self.f_rho(rho2, u, v);
        let e = self.value_error(rho2);
        // Per direction: (y on a face with F decreasing out through it,
        // |derivative|, cell width, parameter tolerance).
        let out = |x: f64, [lo, hi]: [f64; 2], g: f64| (x == lo && g > 0.0) || (x == hi && g < 0.0);
        let dirs = [(out(u, cell.u, fu), fu.abs(), cell.width_u(), ptol[0]), (out(v, cell.v, fv), fv.abs(), cell.width_v(), ptol[1])];
        let slack: f64 = dirs.iter().filter(|d| !d.0).map(|d| d.1 * d.2).sum::<f64>() + e - f;
        dirs.iter().any(|&(active, g, _, pt)| active && slack / g <= pt / 2.0).then_some((u, v))
    }

    /// Drop the cell when it lies outside the ball of radius `r` about Q
    /// (every coefficient of |Y|² - r²W² above the roundoff); accept it
    /// when the distance on it is pinned to within `tol` of `center`
    /// (|Y|² - a²W² >= 0 and b²W² - |Y|² >= 0 coefficientwise, beyond the
    /// roundoff, with a, b = center ∓ tol/2).
    fn verdict(&mut self, cell: &ParamBox, center: f64, r: f64, tol: f64) -> Verdict {
        let constant_w = self.restrict_to(cell);
        let d2 = self.d2_cell.as_ref().expect("restricted above");
        let w2 = if constant_w { &self.w2 } else { self.w2_cell.as_ref().expect("restricted above") };
        let e = self.roundoff;
        let all = |test: &dyn Fn(f64, f64) -> bool| {
            if constant_w {
                let w = w2.coeffs()[0];
                d2.coeffs().iter().all(|&d| test(d, w))
            } else {
                d2.coeffs().iter().zip(w2.coeffs()).all(|(&d, &w)| test(d, w))
            }
        };
        let r2 = r * r;
        if all(&|d, w| d - r2 * w > e) {
            return Verdict::Discard;
        }
        let a = (center - 0.5 * tol).max(0.0);
        let b = center + 0.5 * tol;
        let (a2, b2) = (a * a, b * b);
        if all(&|d, w| d - a2 * w >= e && b2 * w - d >= e) {
            Verdict::Accept
        } else {
            Verdict::Continue
        }
    }
}

/// The closest places on `surface` to `q` (all within the tolerance of the
/// minimum), by branch and bound over patches and cells (see the module
/// doc).
///
/// # Errors
/// The solver's caps (see
/// [`crate::query::extrema::extrema_surface_point::surface_stationary_points`]);
/// [`QueryError::Unsupported`] for a surface without patches.
pub fn closest_points_surface_point(
    surface: &Surface,
    q: &Vec3,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<SurfaceClosest, QueryError> {
    if surface.patches.is_empty() {
        return Err(no_patches("distance"));
    }
    let tol = opts.tolerance;
    let mut best = f64::INFINITY;
    let mut found: Vec<(f64, Place)> = Vec::new();
    let mut uniform_at: Option<f64> = None;
    surface.bvh().best_first(
        |b| b.distance_to_point(q),
        |k, bound| -> Result<f64, QueryError> {
            if bound > best + tol {
                return Ok(best + tol);
            }
            let patch = &surface.patches[k];
            let bez = &patch.bezier;
            let cells = surface.point_cells(k);
            if !cells.any_leaf_within(q, best + tol) {
                // Every leaf's box is beyond best + tol: nothing here is nearer.
                return Ok(best + tol);
            }
            let (seed, seed_at) = seed_distance(bez, cells, q);
            best = best.min(seed);
            let nets = surface.distance_nets(k);
            let mut bounds = Bounds::from_nets(bez, nets, q);
            let screened = screen(&bounds, patch, cells, q, seed_at, tol, &mut best, &mut found);
            let survivors = &screened.survivors;
            if screened.kept.is_empty() {
                return Ok(best + tol);
            }
            // The interior on the box of the surviving cells (the whole patch
            // when they span it, or when f or g vanishes on the box).
            let mut vanishing = Vanishing::Neither;
            if let Some(first) = survivors.first() {
                let mut bx = *first;
                for c in &survivors[1..] {
                    bx = ParamBox { u: [bx.u[0].min(c.u[0]), bx.u[1].max(c.u[1])], v: [bx.v[0].min(c.v[0]), bx.v[1].max(c.v[1])] };
                }
                vanishing = solve_interior(patch, nets, bx, &mut bounds, q, tol, &mut best, &mut found, stats)?;
                if vanishing != Vanishing::Neither && bx != ParamBox::UNIT {
                    vanishing = solve_interior(patch, nets, ParamBox::UNIT, &mut bounds, q, tol, &mut best, &mut found, stats)?;
                }
            }
            // An edge can hold a point within best + tol only where a surviving
            // cell touches it (edges u = 0, u = 1, v = 0, v = 1, in the order of
            // `patch_edges`). With f ≡ 0 or g ≡ 0, D depends on one parameter
            // (or none) and the edges hold the minimum; they are solved
            // whatever their bound.
            let touched = |e: usize| {
                screened.kept.iter().any(|c| match e {
                    0 => c.u[0] <= 0.0,
                    1 => c.u[1] >= 1.0,
                    2 => c.v[0] <= 0.0,
                    _ => c.v[1] >= 1.0,
                })
            };
            let vanishes = vanishing != Vanishing::Neither;
            for e in 0..4 {
                if !vanishes && !touched(e) {
                    continue;
                }
                let (curve, map) = (&surface.edge_curves(k)[e], edge_map(e));
                let (lo, hi) = curve.pieces[0].bezier.control_box();
                if !vanishes && math::box_distance(&lo, &hi, q) > best + tol {
                    continue;
                }
                let c = closest_on_curve(curve, q, opts, stats)?;
                let (s, t) = map(c.place.param[0]);
                let place = place_on_patch(patch, s, t);
                let d = math::dist(&place.point, q);
                best = best.min(d);
                found.push((d, place));
            }
            if vanishing == Vanishing::Both {
                // D is constant on the patch: its corner (on the first edge) is exact.
                let d = math::dist(&bez.eval(0.0, 0.0), q);
                uniform_at = Some(uniform_at.map_or(d, |u: f64| u.min(d)));
            }
            Ok(best + tol)
        },
    )?;
    let distance = found.iter().map(|c| c.0).fold(f64::INFINITY, f64::min);
    let mut ties: Vec<Place> = found.into_iter().filter(|c| c.0 <= distance + tol).map(|c| c.1).collect();
    ties.sort_by(|a, b| a.param[0].total_cmp(&b.param[0]).then(a.param[1].total_cmp(&b.param[1])));
    let mut places: Vec<Place> = Vec::with_capacity(ties.len());
    for p in ties {
        if !places.iter().any(|o| math::dist(&o.point, &p.point) <= POINT_CELL_TOLS * tol) {
            places.push(p);
        }
    }
    let uniform = uniform_at.is_some_and(|d| d <= distance + tol);
    Ok(SurfaceClosest { distance, places, uniform })
}

/// Depth of the screening quadtree ([`screen`]): cells down to 1/64 of the
/// patch's parameter square. Deeper screening certifies more cells (convexity
/// holds on smaller cells) but costs a split per cell. With the monotone
/// test (before the face test), depths 4 to 7 took 337k, 308k, 291k and
/// 284k instructions a query on W3, 181k, 180k, 182k and 183k on W4
/// (callgrind): the gains stop at 6.
const SCREEN_DEPTH: usize = 6;

/// Most Newton steps in a certified cell ([`Bounds::lower_bound`],
/// [`Bounds::stationary_point`]); from the center of a cell on which F is
/// convex it converges quadratically, so 2^4 is ample.
const CELL_NEWTON_STEPS: usize = 16;

/// [`Bounds::lower_bound`]'s Newton stops on a step below this (in patch
/// parameters): the bound's slack is then about |∇F|·2^-30, far below the
/// margins it is compared with.
const LOWER_BOUND_STEP: f64 = 1.0 / (1u64 << 30) as f64;

/// Gauss-Newton steps from the nearest leaf center in [`seed_distance`].
const SEED_STEPS: usize = 4;

/// An upper bound of the distance from `q` to the patch: the least distance
/// to the centers of the patch's 8 × 8 leaf cells ([`PatchCells`], formed
/// once per patch), lowered by a few box-constrained Gauss-Newton steps
/// from the nearest of them, and the (u, v) where it was met (where the
/// screening's Newton starts in the cell that holds it). Any point's
/// distance is a valid bound; a tight one lets the sign tests drop more of
/// the patch from the start.
fn seed_distance(bez: &RationalBezierSurface, cells: &PatchCells, q: &Vec3) -> (f64, (f64, f64)) {
    let (mut best, at) = cells.nearest_center(q);
    let (mut u, mut v) = at;
    let mut jet = bez.eval_with_partials(u, v);
    for _ in 0..SEED_STEPS {
        let (p, su, sv) = jet;
        let r = math::sub(&p, q);
        let (a, b, c) = (math::dot(&su, &su), math::dot(&su, &sv), math::dot(&sv, &sv));
        let (gu, gv) = (math::dot(&su, &r), math::dot(&sv, &r));
        let det = a * c - b * b;
        if !(det.is_finite() && det > 0.0) {
            break;
        }
        let (nu, nv) = ((u - (c * gu - b * gv) / det).clamp(0.0, 1.0), (v - (a * gv - b * gu) / det).clamp(0.0, 1.0));
        // The next point's partials serve the next step.
        jet = bez.eval_with_partials(nu, nv);
        let d = math::dist(&jet.0, q);
        if d.is_nan() || d >= best {
            break;
        }
        (best, u, v) = (d, nu, nv);
    }
    (best, (u, v))
}

/// The cells of a quadtree of depth [`SCREEN_DEPTH`] over the patch that
/// the sign test cannot prove farther than best + tol from `q` (each a
/// proof: [`Bounds::outside_nets`]) nor settle as a certified cell; the
/// stationary points of certified cells go to `found`, `best` is lowered by
/// them and by the centers of the cells split. `kept` empty: the patch
/// holds no point within best + tol.
#[allow(clippy::too_many_arguments)]
fn screen(
    bounds: &Bounds,
    patch: &SurfacePatch,
    cells: &PatchCells,
    q: &Vec3,
    seed_at: (f64, f64),
    tol: f64,
    best: &mut f64,
    found: &mut Vec<(f64, Place)>,
) -> Screened {
    let constant_w = bounds.w2.degree_u() == 0 && bounds.w2.degree_v() == 0;
    let (speed_u, speed_v) = cells.speeds();
    let ptol = |s: f64| if s > 0.0 { (tol / s).min(MAX_PARAM_TOL) } else { MAX_PARAM_TOL };
    let ptol = [ptol(speed_u), ptol(speed_v)];
    let mut out = Screened { survivors: Vec::new(), kept: Vec::with_capacity(8) };
    // The nets of each cell (W²'s only when it is not a constant), their
    // storage recycled through `spare`, which the thread keeps from one
    // screening to the next.
    let mut spare = SPARE_NETS.with(|s| std::mem::take(&mut *s.borrow_mut()));
    let copy = |net: &Bernstein2, spare: &mut Vec<Bernstein2>| {
        let mut out = storage_for(net, spare);
        out.assign(net);
        out
    };
    // Capacity for a typical patch (a dozen cells live at once).
    let mut stack: Vec<ScreenCell> = Vec::with_capacity(16);
    let (d2, w2) = (copy(&bounds.d2, &mut spare), (!constant_w).then(|| copy(&bounds.w2, &mut spare)));
    stack.push((ParamBox::UNIT, 0usize, d2, w2));
    while let Some((cell, depth, d2, w2_cell)) = stack.pop() {
        let w2 = w2_cell.as_ref().unwrap_or(&bounds.w2);
        let r = *best + tol;
        let settled = screen_cell(bounds, patch, q, &cell, &d2, w2, r, ptol, seed_at, best, found, &mut out);
        if settled || depth == SCREEN_DEPTH {
            if !settled {
                out.survivors.push(cell);
                out.kept.push(cell);
            }
            spare.push(d2);
            spare.extend(w2_cell);
            continue;
        }
        if depth == 0 && jump_to_depth_2(cells, q, r, &d2, w2_cell.as_ref(), &mut spare, &mut stack) {
            spare.push(d2);
            spare.extend(w2_cell);
            continue;
        }
        // The quarters (u low then high, each v low then high) whose boxes
        // are not beyond r (a proof, see `PatchCells`); their nets are
        // formed only for the halves in u that hold one.
        let (um, vm) = cell.center();
        let (lo_u, hi_u, lo_v, hi_v) = ([cell.u[0], um], [um, cell.u[1]], [cell.v[0], vm], [vm, cell.v[1]]);
        let quarter_cells =
            [ParamBox { u: lo_u, v: lo_v }, ParamBox { u: lo_u, v: hi_v }, ParamBox { u: hi_u, v: lo_v }, ParamBox { u: hi_u, v: hi_v }];
        let gaps = quarter_cells.map(|c| cells.cell_gap(depth + 1, c.u[0], c.v[0], q, r));
        let live = gaps.map(|g| g.is_some());
        let halves = [live[0] || live[1], live[2] || live[3]];
        if halves == [false, false] {
            spare.push(d2);
            spare.extend(w2_cell);
            continue;
        }
        let d_quarters = quarters(&d2, halves, &mut spare);
        let w_quarters = match &w2_cell {
            Some(w) => quarters(w, halves, &mut spare).map(Some),
            None => [None, None, None, None],
        };
        if halves[1] {
            let w_center = w_quarters[3].as_ref().unwrap_or(&bounds.w2).coeffs()[0];
            *best = best.min(bounds.distance_above(d_quarters[3].coeffs()[0], w_center));
        }
        spare.push(d2);
        spare.extend(w2_cell);
        // Nearest box last, so that it is judged first (its minimum lowers
        // r for the others); below the boxes every gap is 0, the order kept.
        let mut order = [0usize, 1, 2, 3];
        let gap = gaps.map(|g| g.unwrap_or(f64::INFINITY));
        order.sort_by(|&a, &b| gap[b].total_cmp(&gap[a]));
        let mut d_quarters = d_quarters.map(Some);
        let mut w_quarters = w_quarters.map(Some);
        for k in order {
            let (d, w) = (d_quarters[k].take().expect("each quarter once"), w_quarters[k].take().expect("each quarter once"));
            if live[k] {
                stack.push((quarter_cells[k], depth + 1, d, w));
            } else {
                spare.push(d);
                spare.extend(w);
            }
        }
    }
    spare.truncate(MAX_SPARE_NETS);
    SPARE_NETS.with(|s| *s.borrow_mut() = spare);
    out
}

thread_local! {
    /// Net storage that [`screen`] recycles, kept between screenings on
    /// this thread (a batch's points reuse it instead of allocating).
    static SPARE_NETS: std::cell::RefCell<Vec<Bernstein2>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Storage for a net like `net`: a spare one (of any degrees: it is
/// assigned before use), or a copy of `net` when none is left.
fn storage_for(net: &Bernstein2, spare: &mut Vec<Bernstein2>) -> Bernstein2 {
    spare.pop().unwrap_or_else(|| net.clone())
}

/// Most nets kept in [`SPARE_NETS`] (a screening of a typical patch holds
/// a dozen at once).
const MAX_SPARE_NETS: usize = 32;

/// A cell of the screening: its box, depth, and nets of |Y|² and (when it
/// is not a constant) W² on it.
type ScreenCell = (ParamBox, usize, Bernstein2, Option<Bernstein2>);

/// When the whole patch is not settled and at most [`JUMP_CELLS`] of its 16
/// cells of depth 2 have boxes not beyond `r` (a near point), pushes those,
/// the nearest last, with their nets restricted from the patch's (`d2`,
/// `w2`, `None` for a constant W²) in storage from `spare`, and returns
/// true: a restriction costs about what a split does, so for a few cells
/// this is cheaper than forming the four of depth 1 on the way. False
/// (nothing pushed) when more are live.
fn jump_to_depth_2(
    cells: &PatchCells,
    q: &Vec3,
    r: f64,
    d2: &Bernstein2,
    w2: Option<&Bernstein2>,
    spare: &mut Vec<Bernstein2>,
    stack: &mut Vec<ScreenCell>,
) -> bool {
    let mut live: smallvec::SmallVec<[(f64, ParamBox); 16]> = smallvec::SmallVec::new();
    for i in 0..4 {
        for j in 0..4 {
            let (u0, v0) = (i as f64 * 0.25, j as f64 * 0.25);
            if let Some(gap) = cells.cell_gap(2, u0, v0, q, r) {
                live.push((gap, ParamBox { u: [u0, u0 + 0.25], v: [v0, v0 + 0.25] }));
            }
        }
    }
    if live.len() > JUMP_CELLS {
        return false;
    }
    live.sort_by(|a, b| b.0.total_cmp(&a.0));
    for (_, c) in live {
        let mut restricted = |net: &Bernstein2| {
            let mut out = storage_for(net, spare);
            out.assign_restricted(net, c.u[0], c.u[1], c.v[0], c.v[1]);
            out
        };
        let d = restricted(d2);
        let w = w2.map(&mut restricted);
        stack.push((c, 2, d, w));
    }
    true
}

/// Most live cells of depth 2 for which [`jump_to_depth_2`] restricts them
/// directly.
const JUMP_CELLS: usize = 4;

/// The four quarters of a net (u low then high, each v low then high),
/// split at the middle in u then v, in storage taken from `spare`; only
/// the halves in u marked in `halves` are split in v (the others' quarters
/// are left as they come from `spare`).
fn quarters(net: &Bernstein2, halves: [bool; 2], spare: &mut Vec<Bernstein2>) -> [Bernstein2; 4] {
    let mut take = || storage_for(net, spare);
    let (mut lo, mut hi) = (take(), take());
    net.split_u_into(0.5, &mut lo, &mut hi);
    let mut q: [Bernstein2; 4] = std::array::from_fn(|_| take());
    let [q00, q01, q10, q11] = &mut q;
    if halves[0] {
        lo.split_v_into(0.5, q00, q01);
    }
    if halves[1] {
        hi.split_v_into(0.5, q10, q11);
    }
    spare.push(lo);
    spare.push(hi);
    q
}

/// The tests of [`screen`] on one cell with nets `d2`, `w2` (|Y|² and W²
/// restricted to it) and r = best + tol: true when the cell is settled
/// (dropped, or kept for the edges with its stationary point, if any, in
/// `found`), false when it must be split.
#[allow(clippy::too_many_arguments)]
fn screen_cell(
    bounds: &Bounds,
    patch: &SurfacePatch,
    q: &Vec3,
    cell: &ParamBox,
    d2: &Bernstein2,
    w2: &Bernstein2,
    r: f64,
    ptol: [f64; 2],
    seed_at: (f64, f64),
    best: &mut f64,
    found: &mut Vec<(f64, Place)>,
    out: &mut Screened,
) -> bool {
    let cell = *cell;
    let bez = &patch.bezier;
    if bounds.outside_nets(d2, w2, r) {
        return true;
    }
    let rho_lo = Bounds::rho_lo(d2, w2, r);
    if bounds.monotone(d2, w2, rho_lo, r) {
        out.kept.push(cell);
        return true;
    }
    if bounds.convex(d2, w2, rho_lo, r) {
        // The stationary point first: where Newton finds one within r, the
        // lower bound (at most F_r there, below 0) could not drop the cell.
        // Newton from the seed's point when it lies in the cell (it is
        // then usually a step or two from the minimizer), else the center.
        let (su, sv) = seed_at;
        let inside = su >= cell.u[0] && su <= cell.u[1] && sv >= cell.v[0] && sv <= cell.v[1];
        let start = if inside { seed_at } else { cell.center() };
        if let Some((u, v)) = bounds.stationary_point(&cell, start, ptol) {
            let place = place_on_patch(patch, u, v);
            let d = math::dist(&place.point, q);
            if d <= r {
                *best = best.min(d);
                found.push((d, place));
                out.kept.push(cell);
                return true;
            }
        }
        if bounds.lower_bound(&cell, r) > bounds.margin(r) {
            return true;
        }
        if let Some(y) = bounds.minimum_on_face(&cell, r, ptol) {
            // Any stationary point with D <= r² hugs y's face: Newton
            // from y meets one there (else the neighbour does).
            *best = best.min(math::dist(&bez.eval(y.0, y.1), q));
            if let Some((u, v)) = bounds.stationary_point(&cell, y, ptol) {
                let place = place_on_patch(patch, u, v);
                let d = math::dist(&place.point, q);
                *best = best.min(d);
                found.push((d, place));
            }
            out.kept.push(cell);
            return true;
        }
    }
    false
}

/// What [`screen`] leaves: the cells for the bivariate solver, and every
/// cell not proven to lie outside the ball (those and the certified ones),
/// for the edges.
struct Screened {
    survivors: Vec<ParamBox>,
    kept: Vec<ParamBox>,
}

/// The interior stationary points of D within best + tol on the box `bx` of
/// the patch (the whole patch for [`ParamBox::UNIT`]), by the bivariate
/// solver on the sub-patch with the branch and bound's judge (see the
/// module doc); they go to `found`. `bounds` are the patch's (used as they
/// are for the whole patch; on a sub-patch rebuilt from the patch's `nets`
/// restricted to it). Returns
/// which of f and g vanish on the box.
#[allow(clippy::too_many_arguments)]
fn solve_interior(
    patch: &SurfacePatch,
    nets: &DistanceNets,
    bx: ParamBox,
    bounds: &mut Bounds,
    q: &Vec3,
    tol: f64,
    best: &mut f64,
    found: &mut Vec<(f64, Place)>,
    stats: &mut QueryStats,
) -> Result<Vanishing, QueryError> {
    let whole = bx == ParamBox::UNIT;
    let sub;
    let mut sub_bounds;
    let (bez, bounds) = if whole {
        (&patch.bezier, bounds)
    } else {
        sub = patch.bezier.restrict(bx.u[0], bx.u[1], bx.v[0], bx.v[1]);
        let (lo, hi) = sub.control_box();
        let sub_nets = nets.restrict(bx.u[0], bx.u[1], bx.v[0], bx.v[1], &math::midpoint(&lo, &hi));
        sub_bounds = Bounds::from_nets(&sub, &sub_nets, q);
        (&sub, &mut sub_bounds)
    };
    let sys = PatchSystem::new(bez, q, tol);
    let zeros = sys.solve(true, stats, |cell| {
        let (u, v) = cell.center();
        let center = math::dist(&bez.eval(u, v), q);
        *best = best.min(center);
        bounds.verdict(cell, center, *best + tol, tol)
    })?;
    for z in &zeros.zeros {
        let (s, t) = (bx.u[0] + z.u * bx.width_u(), bx.v[0] + z.v * bx.width_v());
        let place = place_on_patch(patch, s.clamp(bx.u[0], bx.u[1]), t.clamp(bx.v[0], bx.v[1]));
        let d = math::dist(&place.point, q);
        *best = best.min(d);
        found.push((d, place));
    }
    Ok(zeros.vanishing)
}

/// The error for a surface without patches (a NURBS surface the splitter
/// does not handle yet).
pub(crate) fn no_patches(op: &str) -> QueryError {
    QueryError::Unsupported { op: op.into(), a: "surface without patches".into(), b: "point".into() }
}

/// `distance` between a surface and a point: the global minimum of
/// |S(u, v) - q| over every patch, edges and corners included; `closest.a`
/// is the first of the equal closest places (see
/// [`closest_points_surface_point`] for all of them), its `param` in the
/// surface's parameters.
///
/// # Errors
/// The solver's caps (see [`closest_points_surface_point`]).
pub fn distance_surface_point(
    surface: &Surface,
    q: &Vec3,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<DistanceResult, QueryError> {
    let c = closest_points_surface_point(surface, q, opts, stats)?;
    let first = c.places.into_iter().next().expect("a surface has edges");
    Ok(result_from_gap(c.distance, first, Place::at(*q), opts, None))
}
