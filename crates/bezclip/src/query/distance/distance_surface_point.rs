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
//! thousands of patches visits O(log n) nodes and a few patches. Inside a patch the clipping solver asks, for every cell,
//! whether it can hold a point closer than the best so far: with
//! D = |Y|² / W² (Y = X - Q·W), the cell is dropped when every coefficient
//! of |Y|² - r²·W² (equation 11 of the paper, the sphere of radius
//! r = best + tol about Q) is positive on it, since then |S - Q| > r on the
//! whole cell. The best so far is lowered by evaluating S at each cell's
//! center. A cell on which the distance is pinned to within the tolerance
//! of its center's, d_c (|Y|² - a²W² >= 0 and b²W² - |Y|² >= 0
//! coefficientwise with a, b = d_c ∓ tol/2), is accepted whole and
//! polished by Newton's method. Both tests demand a margin of the
//! formation roundoff of |Y|²'s coefficients (near Q, r² is far below it).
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

use crate::bernstein::bivariate::{dot, Bernstein2};
use crate::clip::bivariate::{ParamBox, Vanishing, Verdict};
use crate::math::{self, Vec3};
use crate::query::curve_roots::FORMATION_ULPS;
use crate::query::distance::distance_curve_point::{closest_on_curve, result_from_gap};
use crate::query::extrema::extrema_surface_point::{patch_edges, place_on_patch, PatchSystem, POINT_CELL_TOLS};
use crate::query::{DistanceResult, Place, QueryError, QueryOptions, QueryStats};
use crate::surface::{RationalBezierSurface, Surface};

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
    /// A bound of the formation roundoff of d2's coefficients:
    /// K·ε·Σ_c (max|X_c| + |Q_c|·max W)², K = FORMATION_ULPS·(deg_u + deg_v + 2).
    /// It is what decides near Q: there r² (r ≈ tol) is far below it.
    roundoff: f64,
}

impl Bounds {
    fn new(patch: &RationalBezierSurface, sys: &PatchSystem, q: &Vec3) -> Self {
        let w = patch.weight();
        let x = patch.numerators();
        let d2 = dot(&sys.offsets, &sys.offsets);
        // max Σ_c Yb_c² <= Σ_c (max Yb_c)² (product coefficients are convex
        // combinations of products of coefficients), Yb_c = |X_c| + |Q_c|·W.
        let (_, wmax) = w.bounds();
        let yb2: f64 = (0..3).map(|c| (x[c].max_abs() + q[c].abs() * wmax).powi(2)).sum();
        let k = FORMATION_ULPS * f64::EPSILON * (d2.degree_u() + d2.degree_v() + 2) as f64;
        let w2 = dot(std::slice::from_ref(w), std::slice::from_ref(w));
        Self { d2, w2, roundoff: k * yb2 }
    }

    /// Drop the cell when it lies outside the ball of radius `r` about Q
    /// (every coefficient of |Y|² - r²W² above the roundoff); accept it
    /// when the distance on it is pinned to within `tol` of `center`
    /// (|Y|² - a²W² >= 0 and b²W² - |Y|² >= 0 coefficientwise, beyond the
    /// roundoff, with a, b = center ∓ tol/2).
    fn verdict(&self, cell: &ParamBox, center: f64, r: f64, tol: f64) -> Verdict {
        let restrict = |p: &Bernstein2| {
            let mut p = p.clone();
            p.restrict_u_in_place(cell.u[0], cell.u[1]);
            p.restrict_v_in_place(cell.v[0], cell.v[1]);
            p
        };
        let d2 = restrict(&self.d2);
        let constant_w = self.w2.degree_u() == 0 && self.w2.degree_v() == 0;
        let w2 = if constant_w { self.w2.clone() } else { restrict(&self.w2) };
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
            // Corners and center seed the best so far; the edges come after the
            // interior, each only if its control box is near enough.
            for (s, t) in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0), (0.5, 0.5)] {
                best = best.min(math::dist(&bez.eval(s, t), q));
            }
            let sys = PatchSystem::new(bez, q, tol);
            let bounds = Bounds::new(bez, &sys, q);
            let zeros = sys.solve(true, stats, |cell| {
                let (u, v) = cell.center();
                let center = math::dist(&bez.eval(u, v), q);
                best = best.min(center);
                bounds.verdict(cell, center, best + tol, tol)
            })?;
            for z in &zeros.zeros {
                let place = place_on_patch(patch, z.u, z.v);
                let d = math::dist(&place.point, q);
                best = best.min(d);
                found.push((d, place));
            }
            // With f ≡ 0 or g ≡ 0, D depends on one parameter (or none) and the
            // edges hold the minimum; they are solved whatever their bound.
            let vanishing = zeros.vanishing != Vanishing::Neither;
            for (curve, map) in patch_edges(bez) {
                let (lo, hi) = curve.pieces[0].bezier.control_box();
                if !vanishing && math::box_distance(&lo, &hi, q) > best + tol {
                    continue;
                }
                let c = closest_on_curve(&curve, q, opts, stats)?;
                let (s, t) = map(c.place.param[0]);
                let place = place_on_patch(patch, s, t);
                let d = math::dist(&place.point, q);
                best = best.min(d);
                found.push((d, place));
            }
            if zeros.vanishing == Vanishing::Both {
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
