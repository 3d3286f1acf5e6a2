//! Where a curve meets a surface: the solutions of P(t) = S(u, v), three
//! equations in three parameters, by recursive subdivision of (t, u, v)
//! boxes with hull tests, and Newton's method.
//!
//! # Method
//! For a box, the curve and the patch are restricted to it (their control
//! nets hold them: positive weights, convex hull). The box is dropped when
//! a slab separates the two nets by more than the tolerance: along the
//! patch normal at the box center (the surface's "fat plane"), along the
//! two directions normal to the sub-curve's chord (its "fat line"), along
//! the gap between the centers, and the nets' boxes. Otherwise:
//!
//! - **one crossing at most**: with n the unit patch normal at the center,
//!   when every control-point difference of the sub-curve makes an angle of
//!   at least α with the plane normal to n (all on one side), every row and
//!   column difference of the sub-patch an angle of at most β < α with
//!   that plane, and the patch does not fold back (each difference within
//!   60° of the patch's partial at the center), then the signed height of
//!   P(t) over the patch is strictly monotone: one crossing or none. It is
//!   polished by Gauss-Newton from the center (inside the closed parameter
//!   squares); when that converges inside the box (gap <= tol) the box is
//!   done, else it is split. (For polynomial pieces the differences bound
//!   the derivatives; for rational ones they are the usual estimate.)
//! - **a touching**: a box smaller than sqrt(tol·size) (simple or not) has
//!   its local minimum of |P - S|² inside the box polished from the
//!   center; within the tolerance it is a root, and the box is done; a
//!   simple box that small whose minimum is above the tolerance is dropped.
//! - a box smaller than the tolerance is done: a root where its in-box
//!   minimum is within the tolerance.
//! - otherwise the larger of the two restricted nets is split in two,
//!   a patch across its longer span; each split counts as a subdivision.
//!
//! Roots within a few tolerances of each other (in space, and in t) are
//! one, and so are tangent roots within 2·sqrt(tol·size) (the stretch
//! along which a touching curve stays within the tolerance; the one with
//! the smallest gap is kept); a root is `tangent` when the curve's tangent
//! lies in the surface's tangent plane to 1e-3 (sine of the angle). Points are sorted
//! by curve parameter and carry `param_b`, the surface's (u, v).

use crate::clip::SolveError;
use crate::curve::{Curve, RationalBezierCurve};
use crate::math::{self, Vec3};
use crate::query::param_pairs::{polish_pair_in, separation_along, Net, Piece, Range, MAX_PAIR_BOXES};
use crate::query::{IntersectResult, Place, QueryError, QueryOptions, QueryStats, SurfaceIntersectResult};
use crate::surface::{RationalBezierSurface, Surface};

/// One solution of P(t) = S(u, v) on a piece and a patch (local parameters).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurvePatchRoot {
    /// Curve piece parameter.
    pub t: f64,
    /// Patch parameters.
    pub uv: [f64; 2],
    /// The point (on the curve).
    pub point: Vec3,
    /// A touching rather than a crossing.
    pub tangent: bool,
    /// |P(t) - S(u, v)| there (<= the tolerance).
    pub gap: f64,
}

/// Sine of the angle below which a curve is taken as tangent to the surface.
const TANGENT_SINE: f64 = 1e-3;

#[derive(Clone, Copy)]
struct Cell {
    t: Range,
    s: Range,
}

/// |T̂·N̂| at (t, u, v): the sine of the angle between the curve and the
/// surface's tangent plane (1 where either is degenerate).
fn crossing_sine(curve: &RationalBezierCurve, patch: &RationalBezierSurface, t: f64, uv: [f64; 2]) -> f64 {
    let d = curve.derivative(t);
    let (su, sv) = patch.partials(uv[0], uv[1]);
    let n = math::cross(&su, &sv);
    let (ld, ln) = (math::norm(&d), math::norm(&n));
    if !(ld > 0.0 && ln > 0.0) {
        return 1.0;
    }
    (math::dot(&d, &n) / (ld * ln)).abs()
}

/// The simple-crossing test of the module doc.
fn at_most_one(curve_net: &Net, patch_net: &Net, n: &Vec3, su: &Vec3, sv: &Vec3) -> bool {
    let unit = |v: &Vec3| {
        let l = math::norm(v);
        (l > 0.0).then(|| math::scale(v, 1.0 / l))
    };
    let (Some(n), Some(su), Some(sv)) = (unit(n), unit(su), unit(sv)) else { return false };
    let mut alpha = f64::INFINITY;
    let mut sign = 0.0;
    for w in curve_net.points.windows(2) {
        let d = math::sub(&w[1], &w[0]);
        let Some(d) = unit(&d) else { continue };
        let h = math::dot(&d, &n);
        if sign == 0.0 {
            sign = h.signum();
        }
        if h * sign <= 0.0 {
            return false;
        }
        alpha = alpha.min(h.abs());
    }
    if !alpha.is_finite() {
        return false;
    }
    let p = &patch_net.points;
    let cols = patch_net.cols;
    let rows = p.len() / cols;
    let mut beta = 0.0f64;
    let cos60 = 0.5;
    for i in 0..rows {
        for j in 0..cols {
            for (di, dj, dir) in [(1, 0, &su), (0, 1, &sv)] {
                if i + di >= rows || j + dj >= cols {
                    continue;
                }
                let d = math::sub(&p[(i + di) * cols + j + dj], &p[i * cols + j]);
                let Some(d) = unit(&d) else { continue };
                if math::dot(&d, dir) < cos60 {
                    return false;
                }
                beta = beta.max(math::dot(&d, &n).abs());
            }
        }
    }
    beta < alpha
}

/// Every solution of P(t) = S(u, v) for one curve piece and one patch
/// (local parameters), to the tolerance `tol` (see the module doc).
///
/// # Errors
/// [`SolveError::TooManyPieces`] past [`MAX_PAIR_BOXES`] boxes (a curve
/// lying in the surface along a stretch).
pub fn curve_patch_roots(
    curve: &RationalBezierCurve,
    patch: &RationalBezierSurface,
    tol: f64,
    stats: &mut QueryStats,
) -> Result<Vec<CurvePatchRoot>, QueryError> {
    let (pc, ps) = (Piece::Curve(curve), Piece::Patch(patch));
    let all_pts: Vec<Vec3> = curve.control_points().into_iter().chain(patch.control_points().into_iter().flatten()).collect();
    let (lo, hi) = math::bounding_box(&all_pts);
    let size = math::dist(&lo, &hi).max(f64::MIN_POSITIVE);
    let coord_max = all_pts.iter().flat_map(|p| p.iter()).fold(0.0f64, |m, x| m.max(x.abs()));
    let tol = tol.max(8.0 * f64::EPSILON * coord_max).max(f64::MIN_POSITIVE);
    let margin = 16.0 * f64::EPSILON * coord_max;
    let touch_size = (tol * size).sqrt();
    let mut roots: Vec<CurvePatchRoot> = Vec::new();
    let mut stack = vec![Cell { t: Range::UNIT, s: Range::UNIT }];
    let mut examined = 0usize;
    while let Some(cell) = stack.pop() {
        examined += 1;
        if examined > MAX_PAIR_BOXES {
            return Err(SolveError::TooManyPieces { pieces: MAX_PAIR_BOXES }.into());
        }
        let (nc, ns) = (pc.net(&cell.t), ps.net(&cell.s));
        let (ct, cs) = (cell.t.center(), cell.s.center());
        // Separation tests.
        let reach = tol + margin;
        if crate::surface::bvh::Aabb::of_points(&nc.points).gap(&crate::surface::bvh::Aabb::of_points(&ns.points)) > reach {
            continue;
        }
        let (on_patch, [su, sv]) = ps.eval_with_jacobian(cs);
        let normal = math::cross(&su, &sv);
        let chord = math::sub(&nc.points[nc.points.len() - 1], &nc.points[0]);
        let gap = math::sub(&curve.eval(ct[0]), &on_patch);
        let side = {
            let a = math::cross(&chord, &normal);
            let a = if math::norm(&a) > 0.0 { a } else { math::cross(&chord, &[1.0, 0.0, 0.0]) };
            let a = if math::norm(&a) > 0.0 { a } else { math::cross(&chord, &[0.0, 1.0, 0.0]) };
            [a, math::cross(&chord, &a)]
        };
        let separated = [normal, side[0], side[1], gap]
            .iter()
            .any(|d| separation_along(d, &nc.points, &ns.points) > reach || separation_along(d, &ns.points, &nc.points) > reach);
        if separated {
            continue;
        }
        let (sc, ss) = (nc.size(), ns.size());
        let small = sc.max(ss);
        let unique = small > tol && at_most_one(&nc, &ns, &normal, &su, &sv);
        if small <= tol || unique || small <= touch_size {
            // The local minimum of the gap inside the box.
            let (t, uv, d2) = polish_pair_in(&pc, &ps, ct, cs, &cell.t, &cell.s);
            if d2.sqrt() <= tol {
                let tangent = crossing_sine(curve, patch, t[0], uv) <= TANGENT_SINE;
                roots.push(CurvePatchRoot { t: t[0], uv, point: curve.eval(t[0]), tangent, gap: d2.sqrt() });
                continue;
            }
            if small <= tol || (unique && small <= touch_size) {
                continue;
            }
        }
        // Split.
        let split_curve = sc >= ss;
        let (range, net) = if split_curve { (&cell.t, &nc) } else { (&cell.s, &ns) };
        let k = if !split_curve && net.spans[1] > net.spans[0] { 1 } else { 0 };
        if range.hi[k] - range.lo[k] <= 4.0 * f64::EPSILON {
            continue;
        }
        stats.subdivisions += 1;
        for h in range.halves(k) {
            stack.push(if split_curve { Cell { t: h, s: cell.s } } else { Cell { t: cell.t, s: h } });
        }
    }
    roots.sort_by(|a, b| a.t.total_cmp(&b.t));
    let ptol = curve.param_tolerance(tol);
    let mut merged: Vec<CurvePatchRoot> = Vec::with_capacity(roots.len());
    for r in roots {
        let same = |m: &CurvePatchRoot| {
            (math::dist(&m.point, &r.point) <= 8.0 * tol && (m.t - r.t).abs() <= 64.0 * ptol)
                || (m.tangent && r.tangent && math::dist(&m.point, &r.point) <= 2.0 * touch_size)
        };
        if let Some(m) = merged.iter_mut().find(|m| same(m)) {
            let tangent = m.tangent || r.tangent;
            if r.gap < m.gap {
                *m = r;
            }
            m.tangent = tangent;
            continue;
        }
        merged.push(r);
    }
    Ok(merged)
}

/// The crossings of a curve and a surface as (curve place, surface place),
/// sorted by curve parameter; each place carries the other's parameters
/// in `param_b`.
///
/// # Errors
/// As [`curve_patch_roots`].
pub fn curve_surface_crossings(
    curve: &Curve,
    surface: &Surface,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<Vec<(Place, Place)>, QueryError> {
    let tol = opts.tolerance;
    let bvh = surface.bvh();
    let mut out: Vec<(f64, Place, Place)> = Vec::new();
    for piece in &curve.pieces {
        let (lo, hi) = piece.bezier.control_box();
        let cbox = crate::surface::bvh::Aabb { lo, hi };
        let mut hits = Vec::new();
        bvh.search(
            |b| b.gap(&cbox) <= tol,
            |k| {
                hits.push(k);
                false
            },
        );
        for k in hits {
            let patch = &surface.patches[k];
            for r in curve_patch_roots(&piece.bezier, &patch.bezier, tol, stats)? {
                let t = piece.to_curve_param(r.t);
                let uv = patch.to_surface_params(r.uv[0], r.uv[1]);
                let on_surface = patch.bezier.eval(r.uv[0], r.uv[1]);
                let a = Place {
                    param: smallvec::smallvec![t],
                    point: r.point,
                    tangent: Some(r.tangent),
                    param_b: Some(uv.to_vec()),
                    ..Default::default()
                };
                let b = Place {
                    param: smallvec::smallvec![uv[0], uv[1]],
                    point: on_surface,
                    tangent: Some(r.tangent),
                    param_b: Some(vec![t]),
                    ..Default::default()
                };
                out.push((t, a, b));
            }
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    // One point where pieces or patches share an edge.
    let (t0, t1) = curve.domain();
    let ptol = 64.0 * (t1 - t0).abs() * 1e-12;
    let mut merged: Vec<(f64, Place, Place)> = Vec::with_capacity(out.len());
    for r in out {
        if let Some(m) = merged.iter_mut().find(|m| math::dist(&m.1.point, &r.1.point) <= 8.0 * tol && (m.0 - r.0).abs() <= ptol.max(1e-9))
        {
            let tangent = m.1.tangent.unwrap_or(false) || r.1.tangent.unwrap_or(false);
            m.1.tangent = Some(tangent);
            m.2.tangent = Some(tangent);
            continue;
        }
        merged.push(r);
    }
    Ok(merged.into_iter().map(|(_, a, b)| (a, b)).collect())
}

/// `intersect` with a curve `a` and a surface `b`: the points, sorted by t,
/// each with `param` \[t\], `param_b` \[u, v\] and `tangent`.
///
/// # Errors
/// As [`curve_patch_roots`].
pub fn intersection_curve_surface(
    curve: &Curve,
    surface: &Surface,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<IntersectResult, QueryError> {
    let points: Vec<Place> = curve_surface_crossings(curve, surface, opts, stats)?.into_iter().map(|(a, _)| a).collect();
    Ok(IntersectResult { intersects: !points.is_empty(), points, inside: Vec::new() })
}

/// `intersect` with a surface `a` and a curve `b`: the same points as
/// places on the surface (`param` \[u, v\], `param_b` \[t\]), sorted by (u, v);
/// no curves.
///
/// # Errors
/// As [`curve_patch_roots`].
pub fn intersection_surface_curve(
    surface: &Surface,
    curve: &Curve,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<SurfaceIntersectResult, QueryError> {
    let mut points: Vec<Place> = curve_surface_crossings(curve, surface, opts, stats)?.into_iter().map(|(_, b)| b).collect();
    points.sort_by(|a, b| a.param[0].total_cmp(&b.param[0]).then(a.param[1].total_cmp(&b.param[1])));
    Ok(SurfaceIntersectResult { intersects: !points.is_empty(), points, curves: Vec::new() })
}
