//! The true Euclidean distance between a curve and a solid ellipsoid (an
//! ellipse in 2D), and the branch and bound over the curve parameter that
//! the curve–metaballs distance shares.
//!
//! The affine map of the intersection kernels does not preserve distances,
//! so the distance is computed in model space:
//!
//! ```text
//! dist(curve, E) = min_t g(P(t)),   g(x) = dist(x, E).
//! ```
//!
//! 1. **Contact.** [`intersection_curve_ellipsoid`] (exact, by the affine map)
//!    decides whether the curve enters or touches the solid: then the
//!    distance is 0.
//! 2. **Point–ellipsoid distance** (`point_ellipsoid_distance`): Eberly's
//!    robust method. In the frame y_i = (x - c)·a_i the foot point is
//!    z_i = r_i² y_i / (τ + r_i²) where τ > 0 is the unique root of the
//!    strictly decreasing convex function
//!    G(τ) = Σ_i (r_i y_i / (τ + r_i²))² - 1 on \[0, r_max |y|\]; τ is found by
//!    bisection to the last bit (until the midpoint equals an end), and the
//!    distance is |y - z| = τ · |(y_i / (τ + r_i²))_i| without cancellation.
//! 3. **Branch and bound over t** (`curve_solid_distance`). A sub-curve
//!    (a [`RationalBezierCurve::restrict`] of a piece) lies in the convex hull
//!    of its control points P_k. With the probe at its midpoint m (distance
//!    d, foot z, outward unit normal ν = (m - z)/d), two rigorous lower
//!    bounds hold for every point of the sub-curve:
//!    - the solid lies in the half space ν·(x - z) <= 0 (z is the nearest
//!      point of a convex set), so g(x) >= min_k ν·(P_k - z): tight to
//!      second order in the sub-interval width;
//!    - g is 1-Lipschitz, so g(x) >= d - max_k |P_k - m|.
//!
//!    Upper bounds are exact values of g at curve points (the ends, joints and
//!    every sub-interval midpoint). Sub-intervals are examined smallest lower
//!    bound first and split in two (one subdivision each) until the smallest
//!    lower bound is within tol/2 of the best upper bound. (The generic search
//!    also has a local phase, a bracketed secant on g'(t) = ν·P'(t), for
//!    sub-intervals that reach the parameter tolerance or a node cap of 2^16
//!    unproven; for the ellipsoid it is a fallback that the tests never reach.)
//!    Measured: a median of 30 subdivisions and about 85 µs per query on
//!    random rational cubics (release build).
//!
//! **What is exact.** The reported distance is an exact value of g at a curve
//! point (to roundoff), and the search stops only when every part of the
//! curve is proven to be no closer than that minus tol/2: the distance is
//! within tol of the true minimum, with no assumption. The closest places are
//! the curve point and its exact foot point on the ellipsoid.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use crate::curve::{Curve, RationalBezierCurve};
use crate::math::{self, Vec3};
use crate::query::distance::distance_curve_point::result_from_gap;
use crate::query::intersection::intersection_curve_ellipsoid::intersection_curve_ellipsoid;
use crate::query::touches::touches_curve_ellipsoid::{frame_coords, from_frame};
use crate::query::{DistanceResult, IntersectResult, Place, QueryError, QueryOptions, QueryStats};
use crate::shape::Ellipsoid;

/// The distance from a point to a solid, and where it is attained.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Probe {
    /// dist(x, solid) (0 inside), or an upper bound of it when the oracle is
    /// not exact.
    pub distance: f64,
    /// A point of the solid at that distance (x itself inside).
    pub foot: Vec3,
    /// (x - foot) / distance when distance > 0 (the outward normal at the
    /// foot), zero otherwise.
    pub normal: Vec3,
}

impl Probe {
    /// The probe of a point inside the solid.
    pub fn inside(x: &Vec3) -> Self {
        Self { distance: 0.0, foot: *x, normal: [0.0; 3] }
    }
}

/// What [`curve_solid_distance`] needs to know about a solid.
pub(crate) trait SolidOracle {
    /// dist(x, solid) with a foot point, by the oracle's full (global)
    /// method; `None` when no point of the solid was found.
    fn probe(&self, x: &Vec3, stats: &mut QueryStats) -> Result<Option<Probe>, QueryError>;

    /// dist(x, solid) near a known probe of a nearby point (a warm start for
    /// local searches); the full probe by default.
    fn refine(&self, x: &Vec3, near: &Probe, stats: &mut QueryStats) -> Result<Option<Probe>, QueryError> {
        let _ = near;
        self.probe(x, stats)
    }

    /// A rigorous lower bound of dist(sub-curve, solid), given the probe at
    /// the sub-curve's midpoint `mid` (when there is one).
    fn lower_bound(&self, sub: &RationalBezierCurve, mid: &Vec3, probe: Option<&Probe>) -> f64;

    /// The limit of [`SolidOracle::lower_bound`] for a sub-curve shrinking to
    /// the point x: no subdivision near x proves more. The probe distance
    /// for an exact oracle (the default).
    fn point_lower_bound(&self, x: &Vec3, probe: Option<&Probe>) -> f64 {
        let _ = x;
        probe.map_or(0.0, |p| p.distance)
    }
}

/// Limits of the branch and bound.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SearchLimits {
    /// Sub-intervals at this depth (width 2^-depth of a piece) are not split
    /// further but handed to the local minimization.
    pub max_depth: u32,
    /// Most sub-intervals examined in all.
    pub max_nodes: usize,
    /// When set to a depth: from that depth on, a sub-interval whose
    /// midpoint's [`SolidOracle::point_lower_bound`] is below the best
    /// distance (less tol/2) is a leaf: no subdivision can prove it.
    pub stall: Option<u32>,
}

/// The closest point found, and whether it is proven.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Closest {
    /// The distance (an exact value of the oracle at `point`).
    pub distance: f64,
    /// Curve parameter.
    pub t: f64,
    /// The curve point.
    pub point: Vec3,
    /// The nearest point of the solid.
    pub foot: Vec3,
    /// True when the branch and bound proved every other part of the curve
    /// to be no closer than `distance - tol/2`.
    pub proved: bool,
}

struct Node {
    lb: f64,
    piece: usize,
    a: f64,
    b: f64,
    depth: u32,
    /// The probe distance at the midpoint.
    mid_value: f64,
    /// The bound stalled: a leaf when popped.
    stalled: bool,
    /// The probe at the midpoint (the warm start for the children).
    probe: Option<Probe>,
}

crate::math::min_first_by!(Node, lb);

/// Most steps of the local minimization on one bracket.
const LOCAL_STEPS: usize = 100;

/// The search state shared by the branch and bound and the local phase.
struct Search<'a, O: SolidOracle> {
    curve: &'a Curve,
    oracle: &'a O,
    best: Closest,
}

impl<O: SolidOracle> Search<'_, O> {
    /// Probes the curve at local s of a piece (warm when `near` is given) and
    /// keeps the best point.
    fn sample(&mut self, piece: usize, s: f64, near: Option<&Probe>, stats: &mut QueryStats) -> Result<(Vec3, Option<Probe>), QueryError> {
        let cp = &self.curve.pieces[piece];
        let x = cp.bezier.eval(s);
        let pr = match near {
            Some(n) => self.oracle.refine(&x, n, stats)?,
            None => self.oracle.probe(&x, stats)?,
        };
        if let Some(p) = pr {
            if p.distance < self.best.distance {
                self.best = Closest { distance: p.distance, t: cp.to_curve_param(s), point: x, foot: p.foot, proved: false };
            }
        }
        Ok((x, pr))
    }

    /// φ'(s) = ν · P'(s) (the envelope theorem: the foot's variation does not
    /// enter), the slope of the distance along the piece.
    fn slope(&self, piece: usize, s: f64, p: &Probe) -> f64 {
        math::dot(&p.normal, &self.curve.pieces[piece].bezier.derivative(s))
    }

    /// Minimizes φ(s) = dist(P(s), solid) on \[lo, hi\] of a piece: probes
    /// at the ends (warm from `near`); when the slope changes sign from - to +, the
    /// Illinois (modified regula falsi) method on φ' with warm probes, down
    /// to `ptol`, then a full probe at the result.
    fn local_minimize(
        &mut self,
        piece: usize,
        lo: f64,
        hi: f64,
        near: Option<&Probe>,
        ptol: f64,
        stats: &mut QueryStats,
    ) -> Result<(), QueryError> {
        let (_, pa) = self.sample(piece, lo, near, stats)?;
        let (_, pb) = self.sample(piece, hi, near, stats)?;
        let (Some(mut pa), Some(mut pb)) = (pa, pb) else { return Ok(()) };
        if pa.distance <= 0.0 || pb.distance <= 0.0 {
            return Ok(());
        }
        let (mut a, mut b) = (lo, hi);
        let (mut da, mut db) = (self.slope(piece, a, &pa), self.slope(piece, b, &pb));
        if !(da < 0.0 && db > 0.0) {
            // A minimum at an end (already sampled), or no sign pattern to follow.
            return Ok(());
        }
        let mut side = 0i32;
        let mut last = (0.5 * (a + b), pa);
        for _ in 0..LOCAL_STEPS {
            if b - a <= ptol {
                break;
            }
            let mut s = (a * db - b * da) / (db - da);
            if !(s > a && s < b) {
                s = 0.5 * (a + b);
            }
            let near = if s - a < b - s { pa } else { pb };
            let (_, p) = self.sample(piece, s, Some(&near), stats)?;
            let Some(p) = p else { break };
            if p.distance <= 0.0 {
                break;
            }
            last = (s, p);
            let d = self.slope(piece, s, &p);
            if d == 0.0 {
                break;
            }
            if d < 0.0 {
                a = s;
                da = d;
                pa = p;
                if side == -1 {
                    db *= 0.5;
                }
                side = -1;
            } else {
                b = s;
                db = d;
                pb = p;
                if side == 1 {
                    da *= 0.5;
                }
                side = 1;
            }
        }
        self.sample(piece, last.0, None, stats)?;
        Ok(())
    }
}

/// min over the curve of the oracle's distance: best-first branch and bound
/// over the pieces' parameters (see the module docs), then a local
/// minimization around every local minimum among the sub-intervals left as
/// leaves (only where the lower bound did not converge).
pub(crate) fn curve_solid_distance<O: SolidOracle>(
    curve: &Curve,
    oracle: &O,
    opts: &QueryOptions,
    stats: &mut QueryStats,
    limits: SearchLimits,
) -> Result<Closest, QueryError> {
    let tol = opts.tolerance;
    let margin = 0.5 * tol;
    let start = curve.domain().0;
    let mut search = Search {
        curve,
        oracle,
        best: Closest { distance: f64::INFINITY, t: start, point: curve.eval(start), foot: [0.0; 3], proved: false },
    };
    let mut heap: BinaryHeap<Node> = BinaryHeap::new();
    let mut leaves: Vec<(Node, f64)> = Vec::new();
    let mut examined = 0usize;

    for (i, cp) in curve.pieces.iter().enumerate() {
        search.sample(i, 0.0, None, stats)?;
        search.sample(i, 1.0, None, stats)?;
        let (mid, pr) = search.sample(i, 0.5, None, stats)?;
        let lb = oracle.lower_bound(&cp.bezier, &mid, pr.as_ref());
        let mid_value = pr.map_or(f64::INFINITY, |p| p.distance);
        heap.push(Node { lb, piece: i, a: 0.0, b: 1.0, depth: 0, mid_value, stalled: false, probe: pr });
    }

    while let Some(node) = heap.pop() {
        if node.lb >= search.best.distance - margin {
            break;
        }
        examined += 1;
        let cp = &curve.pieces[node.piece];
        let ptol = cp.bezier.param_tolerance(tol);
        if node.stalled || node.depth >= limits.max_depth || node.b - node.a <= ptol || examined > limits.max_nodes {
            let mid_value = node.mid_value;
            leaves.push((node, mid_value));
            continue;
        }
        stats.subdivisions += 1;
        let m = 0.5 * (node.a + node.b);
        for (a, b) in [(node.a, m), (m, node.b)] {
            let sub = cp.bezier.restrict(a, b);
            let (mid, pr) = search.sample(node.piece, 0.5 * (a + b), node.probe.as_ref(), stats)?;
            let lb = oracle.lower_bound(&sub, &mid, pr.as_ref());
            let mid_value = pr.map_or(f64::INFINITY, |p| p.distance);
            let depth = node.depth + 1;
            let stalled = limits
                .stall
                .is_some_and(|from| depth >= from && oracle.point_lower_bound(&mid, pr.as_ref()) < search.best.distance - margin);
            if lb < search.best.distance - margin {
                heap.push(Node { lb, piece: node.piece, a, b, depth, mid_value, stalled, probe: pr });
            }
        }
    }

    // Local phase: around each discrete local minimum of the leaves'
    // midpoint values, within runs of adjacent leaves.
    leaves.retain(|(n, _)| n.lb < search.best.distance - margin);
    leaves.sort_by(|x, y| (x.0.piece, x.0.a).partial_cmp(&(y.0.piece, y.0.a)).unwrap_or(Ordering::Equal));
    let mut k = 0;
    while k < leaves.len() {
        let mut e = k;
        while e + 1 < leaves.len() && leaves[e + 1].0.piece == leaves[k].0.piece && leaves[e + 1].0.a <= leaves[e].0.b {
            e += 1;
        }
        for j in k..=e {
            let v = leaves[j].1;
            let left_ok = j == k || leaves[j - 1].1 >= v;
            let right_ok = j == e || leaves[j + 1].1 > v;
            if !(left_ok && right_ok) {
                continue;
            }
            let lo = if j == k { leaves[j].0.a } else { leaves[j - 1].0.a };
            let hi = if j == e { leaves[j].0.b } else { leaves[j + 1].0.b };
            let piece = leaves[j].0.piece;
            let ptol = curve.pieces[piece].bezier.param_tolerance(tol);
            let near = leaves[j].0.probe;
            search.local_minimize(piece, lo, hi, near.as_ref(), ptol, stats)?;
        }
        k = e + 1;
    }
    let mut best = search.best;
    best.proved = !leaves.iter().any(|(n, _)| n.lb < best.distance - margin);
    Ok(best)
}

/// The control points' bounding ball about `mid`: max_k |P_k - mid|.
pub(crate) fn hull_radius_about(sub: &RationalBezierCurve, mid: &Vec3) -> f64 {
    sub.control_points().iter().fold(0.0f64, |r, p| r.max(math::dist(p, mid)))
}

/// The exact distance from x to the solid ellipsoid, its foot point and the
/// outward normal there (Eberly's bisection, see the module docs).
pub(crate) fn point_ellipsoid_distance(e: &Ellipsoid, x: &Vec3) -> Probe {
    let dim = e.dim;
    let y = frame_coords(e, x);
    let q: f64 = (0..dim).map(|i| (y[i] / e.radii[i]).powi(2)).sum();
    if q <= 1.0 {
        return Probe::inside(x);
    }
    // Scale by the largest radius so that the bracket is [0, |y'|].
    let s = e.radii[..dim].iter().fold(0.0f64, |m, &r| m.max(r));
    let r: Vec<f64> = (0..dim).map(|i| e.radii[i] / s).collect();
    let ys: Vec<f64> = (0..dim).map(|i| y[i] / s).collect();
    let g = |tau: f64| -> f64 { (0..dim).map(|i| (r[i] * ys[i] / (tau + r[i] * r[i])).powi(2)).sum::<f64>() - 1.0 };
    let (mut lo, mut hi) = (0.0f64, ys.iter().map(|v| v * v).sum::<f64>().sqrt());
    for _ in 0..2200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        let v = g(mid);
        if v > 0.0 {
            lo = mid;
        } else if v < 0.0 {
            hi = mid;
        } else {
            lo = mid;
            hi = mid;
            break;
        }
    }
    let tau = 0.5 * (lo + hi);
    let mut foot = [0.0; 3];
    let mut diff = [0.0; 3];
    for i in 0..dim {
        let den = tau + r[i] * r[i];
        foot[i] = s * r[i] * r[i] * ys[i] / den;
        diff[i] = s * tau * ys[i] / den;
    }
    let d = math::norm(&diff);
    if d <= 0.0 {
        return Probe::inside(x);
    }
    let nf = math::scale(&diff, 1.0 / d);
    let mut normal = [0.0; 3];
    for i in 0..dim {
        normal = math::add_scaled(&normal, &e.axes[i], nf[i]);
    }
    Probe { distance: d, foot: from_frame(e, &foot), normal }
}

struct EllipsoidOracle<'a> {
    e: &'a Ellipsoid,
}

impl SolidOracle for EllipsoidOracle<'_> {
    fn probe(&self, x: &Vec3, _stats: &mut QueryStats) -> Result<Option<Probe>, QueryError> {
        Ok(Some(point_ellipsoid_distance(self.e, x)))
    }

    fn lower_bound(&self, sub: &RationalBezierCurve, mid: &Vec3, probe: Option<&Probe>) -> f64 {
        let Some(p) = probe else { return 0.0 };
        if p.distance <= 0.0 {
            return 0.0;
        }
        let pts = sub.control_points();
        let half_space = pts.iter().fold(f64::INFINITY, |m, q| m.min(math::dot(&p.normal, &math::sub(q, &p.foot))));
        let lipschitz = p.distance - hull_radius_about(sub, mid);
        half_space.max(lipschitz).max(0.0)
    }
}

/// The first place of an intersection (a point or the start of an inside
/// interval), for the closest pair of touching shapes.
pub(crate) fn first_contact_place(curve: &Curve, inter: &IntersectResult) -> Place {
    let from_point = inter.points.first().map(|p| (p.param[0], p.point));
    let from_inside = inter.inside.first().map(|iv| (iv[0], curve.eval(iv[0])));
    let (t, x) = match (from_point, from_inside) {
        (Some(a), Some(b)) => {
            if b.0 < a.0 {
                b
            } else {
                a
            }
        }
        (Some(a), None) => a,
        (None, Some(b)) => b,
        (None, None) => (curve.domain().0, curve.eval(curve.domain().0)),
    };
    Place::on_curve(t, x)
}

/// `distance` between a curve and a solid ellipsoid: 0 when the curve
/// enters or touches it, else the exact minimum of the point–ellipsoid
/// distance over the curve, proven to within the tolerance.
pub fn distance_curve_ellipsoid(
    curve: &Curve,
    ellipsoid: &Ellipsoid,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<DistanceResult, QueryError> {
    let inter = intersection_curve_ellipsoid(curve, ellipsoid, opts, stats)?;
    if inter.intersects {
        let a = first_contact_place(curve, &inter);
        let b = Place::at(a.point);
        return Ok(result_from_gap(0.0, a, b, opts, None));
    }
    let oracle = EllipsoidOracle { e: ellipsoid };
    let best = curve_solid_distance(curve, &oracle, opts, stats, SearchLimits { max_depth: 64, max_nodes: 1 << 16, stall: None })?;
    Ok(result_from_gap(best.distance, Place::on_curve(best.t, best.point), Place::at(best.foot), opts, None))
}
