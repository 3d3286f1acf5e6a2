//! A ray against rational Bézier patches and many-patch models: the Bézier
//! clipping of Nishita, Sederberg and Kakimoto 1990.
//!
//! # The ray as two planes
//! With unit direction D, pick unit n₁, n₂ with n₁ ⊥ n₂ ⊥ D. The ray is the
//! line where both planes n_k·(x - O) = 0 meet. On a patch S = X/W
//! (homogeneous numerators X_c, weight W, equation 10), the signed
//! distances to the planes are d_k/W with
//!
//! ```text
//! d_k(u, v) = Σ_c n_k,c X_c(u, v) - (n_k·O) W(u, v)   (one Bernstein2 each: the
//!             control points projected onto the planes, weights multiplying)
//! ```
//!
//! so the hits are the common zeros of d₁ and d₂ in \[0, 1\]², kept where the
//! ray parameter D·(S - O) is >= 0.
//!
//! # Clipping
//! A cell (a sub-box with d₁, d₂ restricted to it) is dropped when d₁ or
//! d₂ is one-signed beyond its value tolerance. Otherwise u is clipped: with
//! J the mean Jacobian of (d₁, d₂) on the cell, the combination
//! e_u = ∂_v d₂·d₁ - ∂_v d₁·d₂ hardly depends on v (Nishita's line L_u in
//! the (d₁, d₂) plane), and the hull of its net projected along v gives
//! the u-interval ([`clip_envelope`]); where that keeps more than
//! [`STRONG_CLIP`] of the cell, the hulls of d₁ and d₂ tighten it (at a
//! touching they are what shrinks the cell). Then v likewise with e_v. A round that removes
//! under [`MIN_CLIP_REDUCTION`] of both sides splits the cell across its
//! larger side (in units of the parameter tolerance). A cell narrower than
//! the parameter tolerance, or on which d₁ and d₂ are both within their
//! tolerances everywhere (the noise floor), is a candidate, polished by
//! Newton's method on (d₁, d₂).
//!
//! # Touching rays
//! Candidates whose cells touch form one component: one hit. It is a
//! crossing when Newton settled every member at the same point and the ray
//! meets the surface at an angle (|N·D| > [`GRAZING_COS`]); otherwise (a
//! double zero, where the zero curves of d₁ and d₂ touch) it is reported
//! once with `tangent: true`.
//!
//! # Tolerances
//! Parameters to tol / (net speed) per direction ([`net_speeds`]). The
//! value tolerance of d_k is its formation roundoff alone: a crossing
//! converges to the parameter tolerance by clipping whatever the band, a
//! touching (max d₁ = 0 up to roundoff) survives the sign test, and a band
//! of tol·W would keep about (tol/(κ·ptol²))^(1/2) cells alive around a
//! touching of curvature κ. A ray that misses by less than tol may be
//! reported as missing; one that dips in by less than tol gives two close
//! crossings (or one touching). A ray lying in the plane
//! of a flat patch (d₁ or d₂ vanishing on it) meets it along segments:
//! their ends are the ray's meetings with the patch's edge curves (the
//! curve–line kernel), reported with `tangent: true`, and the origin when
//! it lies on the patch.
//!
//! # Many patches
//! [`PreparedSurface`] keeps each patch's numerators and a BVH of the
//! control-net boxes (`bvh`, private to the ray module); the patches are visited nearest box
//! first, and a first-hit query skips boxes beyond the best hit.
//! [`PreparedSurface::for_many_rays`] first cuts each patch into pieces
//! (exact restrictions) small beside the model ([`RAY_PIECES_ACROSS`]):
//! their boxes are tighter, so fewer rays enter a box they miss, and a
//! nearly flat piece clips to a hit in a round or two. The pieces keep the
//! patch's parameters.
//!
//! Reference: T. Nishita, T. W. Sederberg, M. Kakimoto, "Ray tracing
//! trimmed rational surface patches", SIGGRAPH 1990, doi:10.1145/97880.97916.

use super::bvh::Bvh;
use super::{finish_hits, inverse_direction, ray_box, RayHit, UnitRay, MERGE_TOLERANCES};
use crate::bernstein::bivariate::{
    net_combined_envelope, net_envelope, net_mean_gradient, restrict_net_u_in_place, restrict_net_v_in_place, TensorBasis,
};
use crate::bernstein::coeff_bounds;
use crate::clip::bivariate::{clip_envelope, PARAM_TOL_FLOOR};
use crate::clip::{SolveError, MIN_CLIP_REDUCTION, ROUNDOFF_ULPS};
use crate::curve::Curve;
use crate::math::{self, Vec3};
use crate::query::distance::distance_surface_point::closest_points_surface_point;
use crate::query::intersection::intersection_curve_line::intersection_curve_line;
use crate::query::{Place, QueryError, QueryOptions, QueryStats};
use crate::shape::Line;
use crate::surface::{net_speeds, Surface, SurfacePatch};

/// Most cells one patch may examine for one ray. A simple hit takes a few
/// rounds of clipping; a touching a few dozen cells; 2^12 bounds the work
/// on pathological input (a ray along a curve of zeros) and ends in a
/// [`SolveError::TooManyPieces`].
pub const MAX_RAY_CELLS: usize = 1 << 16;

/// A clip by Nishita's combination alone that keeps at most this share of
/// the cell is taken as it is (near a simple zero it keeps far less: the
/// clipping converges quadratically); a weaker one is tightened by d₁ and
/// d₂ themselves, which is what shrinks a cell at a touching.
pub const STRONG_CLIP: f64 = 0.5;

/// Newton steps polishing a candidate (quadratic convergence from a cell
/// of the parameter tolerance needs one or two; 2^3 leaves room).
pub const RAY_POLISH_STEPS: usize = 1 << 3;

/// A hit where |N·D| <= this (N the unit normal, D the ray direction) is a
/// touching: the ray is tangent to the surface to about the square root of
/// double precision, where a crossing and a touching cannot be told apart.
pub const GRAZING_COS: f64 = 1e-7;

/// [`PreparedSurface::for_many_rays`] cuts patches into pieces whose
/// control polygons (along u and along v) are at most this fraction's
/// inverse of the model's box diagonal long: on the teapot 1,024 pieces of
/// 32 patches, a third fewer instructions a ray than whole patches (16
/// and 24 pieces across gave 560 and 1,024 pieces, 28 % and 33 % fewer; 32
/// across hardly more).
pub const RAY_PIECES_ACROSS: f64 = 24.0;

/// Most pieces a patch is cut into along u or along v for rays.
pub const MAX_RAY_PIECES_PER_SIDE: usize = 8;

/// The roundoff with which d_k's coefficients are formed, in ulps of
/// max Σ_c |X_c| + |n_k·O|·max W, per unit of degree.
const FORMATION_ULPS: f64 = 4.0;

/// One patch, ready for rays: numerators and weight at common degrees.
#[derive(Clone, Debug)]
pub struct PreparedPatch {
    patch: SurfacePatch,
    m: usize,
    n: usize,
    x: [Vec<f64>; 3],
    w: Vec<f64>,
    /// Parameter tolerance per unit of geometric tolerance: 1/(net speed).
    inv_speed: [f64; 2],
    max_w: f64,
    max_x: f64,
    lo: Vec3,
    hi: Vec3,
}

impl PreparedPatch {
    /// Prepares one patch of a surface.
    pub fn new(patch: &SurfacePatch) -> Self {
        let b = &patch.bezier;
        let (m, n) = (b.degree_u(), b.degree_v());
        let w2 = if b.weight().degree_u() == m && b.weight().degree_v() == n { b.weight().clone() } else { b.weight().elevate_to(m, n) };
        let xs = b.numerators();
        let x = [xs[0].coeffs().to_vec(), xs[1].coeffs().to_vec(), xs[2].coeffs().to_vec()];
        let w = w2.coeffs().to_vec();
        let (_, max_w) = crate::bernstein::coeff_bounds(&w);
        let max_x = (0..w.len()).map(|k| x[0][k].abs() + x[1][k].abs() + x[2][k].abs()).fold(0.0, f64::max);
        let (su, sv) = net_speeds(b);
        let inv = |s: f64| if s > 0.0 { 1.0 / s } else { 1.0 };
        let (lo, hi) = b.control_box();
        Self { patch: patch.clone(), m, n, x, w, inv_speed: [inv(su), inv(sv)], max_w, max_x, lo, hi }
    }

    /// The control-net box.
    pub fn control_box(&self) -> (Vec3, Vec3) {
        (self.lo, self.hi)
    }

    /// d_k = Σ_c n_c X_c - (n·O) W and its value tolerance (the formation
    /// roundoff alone, see the module doc).
    fn plane_function(&self, normal: &Vec3, origin: &Vec3) -> (Net, f64) {
        let off = math::dot(normal, origin);
        let mut c = Net::from_elem(0.0, self.w.len());
        for (k, ck) in c.iter_mut().enumerate() {
            *ck = normal[0] * self.x[0][k] + normal[1] * self.x[1][k] + normal[2] * self.x[2][k] - off * self.w[k];
        }
        let roundoff = FORMATION_ULPS * f64::EPSILON * (self.m + self.n + 2) as f64 * (self.max_x + off.abs() * self.max_w);
        (c, roundoff)
    }

    /// Every hit of the ray on this patch (distance not yet filtered).
    pub fn hits(
        &self,
        ray: &UnitRay,
        frame: &[Vec3; 2],
        tol: f64,
        stats: &mut QueryStats,
        out: &mut Vec<RayHit>,
    ) -> Result<(), QueryError> {
        // d₁ one-signed (beyond its roundoff) proves a miss before d₂ is formed.
        let one_signed = |d: &[f64], t: f64| {
            let (lo, hi) = coeff_bounds(d);
            let margin = t + net_roundoff(lo, hi, self.m, self.n);
            lo > margin || hi < -margin
        };
        let (d1, t1) = self.plane_function(&frame[0], &ray.origin);
        if one_signed(&d1, t1) {
            return Ok(());
        }
        let (d2, t2) = self.plane_function(&frame[1], &ray.origin);
        let vanish = |d: &[f64], t: f64| d.iter().all(|x| x.abs() <= t);
        if vanish(&d1, t1) || vanish(&d2, t2) {
            return self.in_plane_hits(ray, tol, stats, out);
        }
        let ptol = [(tol * self.inv_speed[0]).max(PARAM_TOL_FLOOR), (tol * self.inv_speed[1]).max(PARAM_TOL_FLOOR)];
        let candidates = clip_cells(&d1, &d2, self.m, self.n, [t1, t2], ptol, stats)?;
        if candidates.is_empty() {
            return Ok(());
        }
        let polished: smallvec::SmallVec<[Polished; 4]> =
            candidates.iter().map(|c| polish([&d1, &d2], self.m, self.n, c, ptol, stats)).collect();
        for comp in components(&candidates, ptol) {
            // The member Newton settled with the smallest residual (a lone
            // member needs no ranking).
            let best = if comp.len() == 1 {
                comp[0]
            } else {
                let residual = |k: usize| {
                    let basis = TensorBasis::new(self.m, self.n, polished[k].u, polished[k].v);
                    basis.eval_with_gradient(&d1).0.abs() + basis.eval_with_gradient(&d2).0.abs()
                };
                comp.iter()
                    .map(|&k| (k, residual(k)))
                    .min_by(|&(a, ra), &(b, rb)| (!polished[a].settled).cmp(&!polished[b].settled).then(ra.total_cmp(&rb)))
                    .expect("a component has members")
                    .0
            };
            let p = &polished[best];
            // Cells next to a simple zero (within the noise of d₁, d₂) send
            // Newton to the same point outside themselves: they agree.
            let same = p.settled
                && comp.iter().all(|&k| {
                    let q = &polished[k];
                    !q.settled || ((q.u - p.u).abs() <= 2.0 * ptol[0] && (q.v - p.v).abs() <= 2.0 * ptol[1])
                });
            let (point, normal) = self.point_and_normal(p.u, p.v);
            let grazing = math::dot(&normal, &ray.direction).abs() <= GRAZING_COS;
            let tangent = !same || grazing;
            let mut at = Place::at(point);
            let [su, sv] = self.patch.to_surface_params(p.u, p.v);
            at.param = smallvec::smallvec![su, sv];
            at.tangent = Some(tangent);
            out.push(RayHit { distance: ray.param_of(&point), at, normal });
        }
        Ok(())
    }

    /// S(u, v) and the unit S_u × S_v there, from one [`TensorBasis`] over
    /// X_c and W (S_u ∝ X_u W - X W_u); at a degenerate point (a pole) the
    /// normal is taken a little toward the patch center, and is zero if it
    /// stays degenerate.
    fn point_and_normal(&self, u: f64, v: f64) -> (Vec3, Vec3) {
        let mut point = [0.0; 3];
        for k in 0..4 {
            let h = [0.0, 1e-9, 1e-6, 1e-3][k];
            let (uu, vv) = (u + h * (0.5 - u), v + h * (0.5 - v));
            let basis = TensorBasis::new(self.m, self.n, uu, vv);
            let (w, wu, wv) = basis.eval_with_gradient(&self.w);
            let (mut su, mut sv) = ([0.0; 3], [0.0; 3]);
            for c in 0..3 {
                let (x, xu, xv) = basis.eval_with_gradient(&self.x[c]);
                if k == 0 {
                    point[c] = x / w;
                }
                su[c] = xu * w - x * wu;
                sv[c] = xv * w - x * wv;
            }
            let n = math::cross(&su, &sv);
            let len = math::norm(&n);
            if len > 1e-12 * (math::norm(&su) * math::norm(&sv)).max(f64::MIN_POSITIVE) && len > 0.0 {
                return (point, math::scale(&n, 1.0 / len));
            }
        }
        (point, [0.0; 3])
    }

    /// The ray lies in the plane of a flat patch: the ends of the segments
    /// where it runs over the patch (edge crossings and the origin).
    fn in_plane_hits(&self, ray: &UnitRay, tol: f64, stats: &mut QueryStats, out: &mut Vec<RayHit>) -> Result<(), QueryError> {
        let b = &self.patch.bezier;
        let opts = QueryOptions::with_tolerance(tol);
        let line = Line { origin: ray.origin, direction: ray.direction };
        let normal = self.point_and_normal(0.5, 0.5).1;
        let edges = [(b.iso_v(0.0), 0), (b.iso_v(1.0), 1), (b.iso_u(0.0), 2), (b.iso_u(1.0), 3)];
        for (curve, side) in edges {
            let r = intersection_curve_line(&Curve::from_bezier(curve), &line, &opts, stats)?;
            for p in r.points {
                let s = p.param[0];
                let (u, v) = match side {
                    0 => (s, 0.0),
                    1 => (s, 1.0),
                    2 => (0.0, s),
                    _ => (1.0, s),
                };
                let mut at = Place::at(p.point);
                let [su, sv] = self.patch.to_surface_params(u, v);
                at.param = smallvec::smallvec![su, sv];
                at.tangent = Some(true);
                out.push(RayHit { distance: ray.param_of(&p.point), at, normal });
            }
        }
        let surf = Surface::new(vec![self.patch.clone()]);
        let c = closest_points_surface_point(&surf, &ray.origin, &opts, stats)?;
        if c.distance <= tol {
            let mut at = c.places[0].clone();
            at.tangent = Some(true);
            out.push(RayHit { distance: 0.0, at, normal });
        }
        Ok(())
    }
}

/// Coefficients of a cell's net (inline up to bicubic).
type Net = smallvec::SmallVec<[f64; 16]>;

/// A cell of the clipping: d₁, d₂ restricted to \[u0, u1\] × \[v0, v1\]
/// (row-major nets of the patch's degrees).
struct Cell {
    d1: Net,
    d2: Net,
    u: [f64; 2],
    v: [f64; 2],
}

/// A converged cell.
#[derive(Clone, Copy, Debug)]
struct Candidate {
    u: [f64; 2],
    v: [f64; 2],
}

/// Roundoff of a net's own coefficients (degrees m, n) from their bounds
/// `lo`, `hi` (max |c| is max(|lo|, |hi|)).
fn net_roundoff(lo: f64, hi: f64, m: usize, n: usize) -> f64 {
    roundoff_of(lo.abs().max(hi.abs()), m, n)
}

/// Roundoff of coefficients of degrees (m, n) as large as `max_abs`.
fn roundoff_of(max_abs: f64, m: usize, n: usize) -> f64 {
    ROUNDOFF_ULPS * f64::EPSILON * (m + n + 2) as f64 * max_abs
}

/// The local interval where e = a·d₁ + b·d₂ (Nishita's line: a combination
/// that hardly varies along the other direction), d₁ and d₂ may all vanish,
/// each by the hull of its net projected along the other direction
/// ([`clip_envelope`]). Near a simple zero e does the work; at a touching
/// d₁ and d₂ are what shrink the cell.
fn clip_dir(cell: &Cell, m: usize, n: usize, tols: [f64; 2], in_u: bool, a: f64, b: f64) -> Option<(f64, f64)> {
    let nv = n + 1;
    let scale = a.abs().max(b.abs());
    let (mut l, mut h) = (0.0f64, 1.0f64);
    if scale > 0.0 && scale.is_finite() {
        let (a, b) = (a / scale, b / scale);
        let (lo, hi) = net_combined_envelope(a, &cell.d1, b, &cell.d2, nv, in_u);
        let t = tols[0] * a.abs() + tols[1] * b.abs() + net_roundoff(coeff_bounds(&lo).0, coeff_bounds(&hi).1, m, n);
        (l, h) = clip_envelope(&lo, &hi, t)?;
        if h - l <= STRONG_CLIP {
            return Some((l, h));
        }
    }
    for (d, t) in [(&cell.d1, tols[0]), (&cell.d2, tols[1])] {
        let (lo, hi) = net_envelope(d, nv, in_u);
        let (ld, hd) = clip_envelope(&lo, &hi, t)?;
        (l, h) = (l.max(ld), h.min(hd));
    }
    (l <= h).then_some((l, h))
}

/// \[l, h\] made a non-empty sub-interval of \[0, 1\] (a clip that pins a
/// point keeps an ulp of width, so that restriction stays defined).
fn nonempty(l: f64, h: f64) -> (f64, f64) {
    let h = h.min(1.0).max(l + f64::EPSILON).min(1.0);
    (l.min(h - f64::EPSILON).max(0.0), h)
}

/// Every converged cell of the common zeros of d₁ and d₂ (module doc).
fn clip_cells(
    d1: &[f64],
    d2: &[f64],
    m: usize,
    n: usize,
    tols: [f64; 2],
    ptol: [f64; 2],
    stats: &mut QueryStats,
) -> Result<smallvec::SmallVec<[Candidate; 4]>, QueryError> {
    let nv = n + 1;
    let mut stack: smallvec::SmallVec<[Cell; 4]> =
        smallvec::smallvec![Cell { d1: Net::from_slice(d1), d2: Net::from_slice(d2), u: [0.0, 1.0], v: [0.0, 1.0] }];
    let mut out = smallvec::SmallVec::new();
    let mut examined = 0usize;
    while let Some(mut cell) = stack.pop() {
        loop {
            examined += 1;
            if examined > MAX_RAY_CELLS {
                return Err(SolveError::TooManyPieces { pieces: MAX_RAY_CELLS }.into());
            }
            let (lo1, hi1) = coeff_bounds(&cell.d1);
            let (lo2, hi2) = coeff_bounds(&cell.d2);
            let r1 = tols[0] + net_roundoff(lo1, hi1, m, n);
            let r2 = tols[1] + net_roundoff(lo2, hi2, m, n);
            if lo1 > r1 || hi1 < -r1 || lo2 > r2 || hi2 < -r2 {
                break; // One-signed: no zero here.
            }
            let (wu, wv) = (cell.u[1] - cell.u[0], cell.v[1] - cell.v[0]);
            let flat = lo1 >= -r1 && hi1 <= r1 && lo2 >= -r2 && hi2 <= r2;
            if (wu <= ptol[0] && wv <= ptol[1]) || flat {
                out.push(Candidate { u: cell.u, v: cell.v });
                break;
            }
            stats.clips += 1;
            let tl = [r1, r2];
            // Clip u with e_u = g_v·d₁ - f_v·d₂, then v with e_v = g_u·d₁ - f_u·d₂.
            let (mut ru, mut rv) = (0.0, 0.0);
            if wu > ptol[0] {
                let (_, f_v) = net_mean_gradient(&cell.d1, m, n);
                let (_, g_v) = net_mean_gradient(&cell.d2, m, n);
                let Some((l, h)) = clip_dir(&cell, m, n, tl, true, g_v, -f_v) else { break };
                let (l, h) = nonempty(l, h);
                restrict_net_u_in_place(&mut cell.d1, nv, l, h);
                restrict_net_u_in_place(&mut cell.d2, nv, l, h);
                cell.u = [cell.u[0] + l * wu, if h >= 1.0 { cell.u[1] } else { cell.u[0] + h * wu }];
                ru = h - l;
            }
            if wv > ptol[1] {
                let (f_u, _) = net_mean_gradient(&cell.d1, m, n);
                let (g_u, _) = net_mean_gradient(&cell.d2, m, n);
                let Some((l, h)) = clip_dir(&cell, m, n, tl, false, g_u, -f_u) else { break };
                let (l, h) = nonempty(l, h);
                restrict_net_v_in_place(&mut cell.d1, nv, l, h);
                restrict_net_v_in_place(&mut cell.d2, nv, l, h);
                cell.v = [cell.v[0] + l * wv, if h >= 1.0 { cell.v[1] } else { cell.v[0] + h * wv }];
                rv = h - l;
            }
            let keep = 1.0 - MIN_CLIP_REDUCTION;
            if ru > keep || rv > keep {
                // Too little removed: split across the larger side.
                let (wu, wv) = (cell.u[1] - cell.u[0], cell.v[1] - cell.v[0]);
                stats.subdivisions += 1;
                let mut other = Cell { d1: cell.d1.clone(), d2: cell.d2.clone(), u: cell.u, v: cell.v };
                if wu / ptol[0] >= wv / ptol[1] {
                    restrict_net_u_in_place(&mut cell.d1, nv, 0.0, 0.5);
                    restrict_net_u_in_place(&mut cell.d2, nv, 0.0, 0.5);
                    restrict_net_u_in_place(&mut other.d1, nv, 0.5, 1.0);
                    restrict_net_u_in_place(&mut other.d2, nv, 0.5, 1.0);
                    let mid = 0.5 * (cell.u[0] + cell.u[1]);
                    cell.u[1] = mid;
                    other.u[0] = mid;
                } else {
                    restrict_net_v_in_place(&mut cell.d1, nv, 0.0, 0.5);
                    restrict_net_v_in_place(&mut cell.d2, nv, 0.0, 0.5);
                    restrict_net_v_in_place(&mut other.d1, nv, 0.5, 1.0);
                    restrict_net_v_in_place(&mut other.d2, nv, 0.5, 1.0);
                    let mid = 0.5 * (cell.v[0] + cell.v[1]);
                    cell.v[1] = mid;
                    other.v[0] = mid;
                }
                stack.push(other);
            }
        }
    }
    Ok(out)
}

/// A polished candidate.
struct Polished {
    u: f64,
    v: f64,
    settled: bool,
}

/// Newton's method on (d₁, d₂) from the cell's center; settled when a step
/// falls below a sixteenth of the parameter tolerance inside the cell
/// (widened by two tolerances).
fn polish(d: [&[f64]; 2], m: usize, n: usize, c: &Candidate, ptol: [f64; 2], stats: &mut QueryStats) -> Polished {
    let (cu, cv) = (0.5 * (c.u[0] + c.u[1]), 0.5 * (c.v[0] + c.v[1]));
    let (mut u, mut v) = (cu, cv);
    let mut settled = false;
    for _ in 0..RAY_POLISH_STEPS {
        let basis = TensorBasis::new(m, n, u, v);
        let (f, fu, fv) = basis.eval_with_gradient(d[0]);
        let (g, gu, gv) = basis.eval_with_gradient(d[1]);
        let det = fu * gv - fv * gu;
        if det == 0.0 || !det.is_finite() {
            break;
        }
        stats.newton_steps += 1;
        let du = (f * gv - g * fv) / det;
        let dv = (g * fu - f * gu) / det;
        if !du.is_finite() || !dv.is_finite() {
            break;
        }
        u -= du;
        v -= dv;
        if du.abs() <= ptol[0] / 16.0 && dv.abs() <= ptol[1] / 16.0 {
            settled = true;
            break;
        }
    }
    let inside = u >= c.u[0] - 2.0 * ptol[0] && u <= c.u[1] + 2.0 * ptol[0] && v >= c.v[0] - 2.0 * ptol[1] && v <= c.v[1] + 2.0 * ptol[1];
    if !(settled && inside) {
        (u, v, settled) = (cu, cv, false);
    }
    Polished { u: u.clamp(0.0, 1.0), v: v.clamp(0.0, 1.0), settled }
}

/// Indices of candidates whose cells touch.
type Component = smallvec::SmallVec<[usize; 4]>;

/// Groups candidates whose cells touch (widened by a parameter tolerance),
/// ordered by their roots' indices (a lone candidate, the usual hit, without
/// allocating).
fn components(c: &[Candidate], ptol: [f64; 2]) -> smallvec::SmallVec<[Component; 2]> {
    if c.len() == 1 {
        return smallvec::smallvec![smallvec::smallvec![0]];
    }
    let mut parent: Vec<usize> = (0..c.len()).collect();
    fn root(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    for i in 0..c.len() {
        for j in i + 1..c.len() {
            let touch = c[i].u[0] <= c[j].u[1] + ptol[0]
                && c[j].u[0] <= c[i].u[1] + ptol[0]
                && c[i].v[0] <= c[j].v[1] + ptol[1]
                && c[j].v[0] <= c[i].v[1] + ptol[1];
            if touch {
                let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                parent[a] = b;
            }
        }
    }
    let mut groups: std::collections::BTreeMap<usize, Component> = std::collections::BTreeMap::new();
    for i in 0..c.len() {
        let r = root(&mut parent, i);
        groups.entry(r).or_default().push(i);
    }
    groups.into_values().collect()
}

/// Pieces along u and along v for [`PreparedSurface::for_many_rays`]: the
/// longest control polygon of the net's columns (along u) and rows (along
/// v) over the piece length `piece`, rounded up, between 1 and
/// [`MAX_RAY_PIECES_PER_SIDE`].
fn ray_piece_counts(b: &crate::surface::RationalBezierSurface, piece: f64) -> (usize, usize) {
    let net = b.control_points();
    let rows = net.len();
    let cols = net.first().map_or(0, Vec::len);
    let length = |pts: Vec<Vec3>| pts.windows(2).map(|w| math::dist(&w[0], &w[1])).sum::<f64>();
    let along_u = (0..cols).map(|j| length((0..rows).map(|i| net[i][j]).collect())).fold(0.0, f64::max);
    let along_v = (0..rows).map(|i| length(net[i].clone())).fold(0.0, f64::max);
    let count = |len: f64| if piece > 0.0 { ((len / piece).ceil() as usize).clamp(1, MAX_RAY_PIECES_PER_SIDE) } else { 1 };
    (count(along_u), count(along_v))
}

/// Two unit vectors perpendicular to `d` and to each other.
pub fn ray_frame(d: &Vec3) -> [Vec3; 2] {
    let a = if d[0].abs() <= d[1].abs() && d[0].abs() <= d[2].abs() {
        [1.0, 0.0, 0.0]
    } else if d[1].abs() <= d[2].abs() {
        [0.0, 1.0, 0.0]
    } else {
        [0.0, 0.0, 1.0]
    };
    let n1 = math::normalize(&math::cross(d, &a));
    let n2 = math::cross(d, &n1);
    [n1, n2]
}

/// A surface (one patch or a many-patch model) ready for many rays: the
/// prepared patches and a BVH of their control-net boxes.
#[derive(Clone, Debug)]
pub struct PreparedSurface {
    patches: Vec<PreparedPatch>,
    bvh: Bvh,
}

impl PreparedSurface {
    /// Prepares every patch as it is and builds the hierarchy:
    /// O(patches · log patches). For one ray or a few.
    pub fn new(surface: &Surface) -> Self {
        Self::of_patches(surface.patches.iter().map(PreparedPatch::new).collect())
    }

    /// Prepares the surface for many rays (an image, a batch): each patch
    /// cut into pieces whose control polygons are at most 1/[`RAY_PIECES_ACROSS`]
    /// of the model's box diagonal long along u and along v (at most
    /// [`MAX_RAY_PIECES_PER_SIDE`] per side; see the module doc). The same
    /// hits as [`PreparedSurface::new`] to the tolerance, in less time a
    /// ray, for a preparation of about a microsecond per piece.
    pub fn for_many_rays(surface: &Surface) -> Self {
        let mut pieces = Vec::new();
        let boxes: Vec<(Vec3, Vec3)> = surface.patches.iter().map(|p| p.bezier.control_box()).collect();
        let (lo, hi) = boxes.iter().fold(([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]), |(lo, hi), (a, b)| {
            (std::array::from_fn(|c| lo[c].min(a[c])), std::array::from_fn(|c| hi[c].max(b[c])))
        });
        let piece = math::dist(&lo, &hi) / RAY_PIECES_ACROSS;
        for patch in &surface.patches {
            let (ku, kv) = ray_piece_counts(&patch.bezier, piece);
            for i in 0..ku {
                for j in 0..kv {
                    let (u0, u1) = (i as f64 / ku as f64, (i + 1) as f64 / ku as f64);
                    let (v0, v1) = (j as f64 / kv as f64, (j + 1) as f64 / kv as f64);
                    let bezier = if ku == 1 && kv == 1 { patch.bezier.clone() } else { patch.bezier.restrict(u0, u1, v0, v1) };
                    let [su0, sv0] = patch.to_surface_params(u0, v0);
                    let [su1, sv1] = patch.to_surface_params(u1, v1);
                    pieces.push(PreparedPatch::new(&SurfacePatch { bezier, u_range: [su0, su1], v_range: [sv0, sv1] }));
                }
            }
        }
        Self::of_patches(pieces)
    }

    fn of_patches(patches: Vec<PreparedPatch>) -> Self {
        let boxes: Vec<(Vec3, Vec3)> = patches.iter().map(|p| (p.lo, p.hi)).collect();
        Self { bvh: Bvh::new(&boxes), patches }
    }

    /// The prepared patches.
    pub fn patches(&self) -> &[PreparedPatch] {
        &self.patches
    }

    /// Every hit (`all`) or the first (with any others found on the way
    /// within the merge distance), sorted by distance, each once.
    ///
    /// # Errors
    /// A patch's clipping reaching [`MAX_RAY_CELLS`].
    pub fn hits(&self, ray: &UnitRay, all: bool, opts: &QueryOptions, stats: &mut QueryStats) -> Result<Vec<RayHit>, QueryError> {
        self.hits_before(ray, all, f64::INFINITY, opts, stats)
    }

    /// [`PreparedSurface::hits`] skipping the patches whose boxes the ray
    /// enters only beyond `max_distance` (a nearer hit of another shape is
    /// known): hits beyond it may be missing, those before it are all there.
    ///
    /// # Errors
    /// A patch's clipping reaching [`MAX_RAY_CELLS`].
    pub fn hits_before(
        &self,
        ray: &UnitRay,
        all: bool,
        max_distance: f64,
        opts: &QueryOptions,
        stats: &mut QueryStats,
    ) -> Result<Vec<RayHit>, QueryError> {
        let tol = opts.tolerance;
        let frame = ray_frame(&ray.direction);
        let inv = inverse_direction(&ray.direction);
        let mut hits: Vec<RayHit> = Vec::new();
        let mut scratch: Vec<RayHit> = Vec::new();
        self.bvh.traverse(&ray.origin, &inv, tol, max_distance, |k, limit| -> Result<f64, QueryError> {
            let pk = &self.patches[k];
            // The patch's own box (the leaf's box holds two).
            match ray_box(&ray.origin, &inv, &pk.lo, &pk.hi, tol) {
                Some((t0, _)) if t0 <= limit => {}
                _ => return Ok(limit),
            }
            scratch.clear();
            pk.hits(ray, &frame, tol, stats, &mut scratch)?;
            let mut limit = limit;
            for h in scratch.drain(..) {
                if h.distance >= -tol {
                    if !all {
                        limit = limit.min(h.distance + 2.0 * MERGE_TOLERANCES * tol);
                    }
                    hits.push(h);
                }
            }
            Ok(limit)
        })?;
        let mut hits = finish_hits(hits, tol);
        if !all {
            hits.truncate(1);
        }
        Ok(hits)
    }
}
