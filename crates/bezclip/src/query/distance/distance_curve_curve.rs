//! `distance_curve_curve`: the global minimum distance between two rational
//! curves, by branch and bound on Bernstein bounds of the squared distance.
//!
//! # The squared distance in Bernstein form
//!
//! For pieces A(s) = X_a(s)/W_a(s) and B(t) = X_b(t)/W_b(t) (homogeneous
//! numerators, both shifted by a common origin for conditioning),
//!
//! ```text
//! A(s) - B(t) = V(s, t) / (W_a(s) W_b(t)),   V_c = X_a,c ⊗ W_b - W_a ⊗ X_b,c,
//! D(s, t) = |A - B|² = Σ_c V_c² / (W_a² ⊗ W_b²),
//! ```
//!
//! each V_c a tensor-product [`Bernstein2`] of degrees (n, m) (built with
//! [`tensor`] and `Bernstein2::sub`), the numerator Σ V_c² of degrees (2n, 2m)
//! (`Bernstein2::mul`). On a sub-box the coefficients bound it (convex hull),
//! and the denominator is a tensor product of squares whose largest
//! coefficient is max(W_a²)·max(W_b²), so
//!
//! ```text
//! D >= max(0, min coeff Σ V_c²) / (max coeff W_a² · max coeff W_b²)   on the box.
//! ```
//!
//! V is restricted to the box first and squared there, so the bound keeps
//! its relative accuracy even where the distance is tiny.
//!
//! # The hull bound
//!
//! The squared bound errs by O(h²) in D on a box of size h, i.e. by
//! O(h²)/(2d) in distance: where the curves come close (d small) it needs
//! tiny boxes (74 539 subdivisions for a parabola 1e-7 above a line). So a
//! second bound comes first: A(s) - B(t) = Σ_ij R_i(s) R_j(t) (P_i - Q_j)
//! with the rational basis R ≥ 0 summing to 1, a convex combination of the
//! control point differences of the restricted pieces; for every unit n,
//!
//! ```text
//! |A(s) - B(t)| >= min_i n·P_i - max_j n·Q_j,
//! ```
//!
//! tried along the gap at the box center and its parts normal to either
//! tangent (and, in 3D, along A' × B'). Its error is the hull's thickness,
//! O(κh²) in distance whatever d is (that parabola now takes 3
//! subdivisions). The box's bound is the larger of the two.
//!
//! # Monotone boxes
//!
//! ∂D/∂s = 2 (A - B)·A' has the sign of G_a = Σ_c V_c · H_a,c (H the hodograph
//! numerators, degrees (3n - 1, m)) and ∂D/∂t the sign of -G_b,
//! G_b = Σ_c V_c · H_b,c. Where either is one-signed on a box (beyond a
//! roundoff margin), D has no interior stationary point there and its
//! minimum over the box lies on the box's edge: on a neighbouring box, or on
//! an edge of the parameter square, i.e. an end point or joint of one curve
//! against the other curve. Those edge problems are solved first, exactly,
//! as point-curve distances (`distance_curve_point::closest_on_curve`: the zeros of
//! (B(t) - P)·B'(t) by clipping); the box is then dropped.
//!
//! # Branch and bound
//!
//! Boxes are taken best first (smallest lower bound L, in distance units). U
//! is the best distance actually attained (end points, box centers, and
//! Gauss-Newton polishing of A(s) - B(t) from a center that improved U). A
//! box with L >= U - tol cannot hold a point more than tol better, and is
//! dropped; the search stops when the best remaining box is dropped. So the
//! reported distance U is attained and the true minimum is within
//! `opts.tolerance` (absolute, model units) of it; within tolerance of 0 the
//! curves meet: distance 0, `intersects` (the closest places are kept: they
//! say where). Boxes are split in two across the curve whose restricted
//! control polygon is larger (its bounding-box diagonal: a parameter width
//! says nothing where weights make the speed vary by orders of magnitude);
//! each split counts as a subdivision.
//!
//! Cost: near an isolated minimum the bound gap shrinks like κh², so boxes
//! reach h ~ sqrt(tol/κ) in about log2 of that many levels of a handful of
//! boxes each (random rational pairs of degree 1..6, weights 1e-2..1e2: 25
//! subdivisions per pair in 2D, 42 in 3D). A stretch of equal distance
//! (concentric circular arcs) is degenerate: every box along it must reach
//! that size before it is dropped, so the count grows like
//! (stretch length)/sqrt(tol/κ): about 10^5 subdivisions for unit arcs at
//! tol 1e-9. [`MAX_BOXES`] bounds it.
//!
//! Reference for the Bernstein machinery: T. W. Sederberg and T. Nishita,
//! "Curve intersection using Bézier clipping", CAD 22(9), 1990,
//! doi:10.1016/0010-4485(90)90039-F.

use std::collections::BinaryHeap;

use crate::bernstein::bivariate::{tensor, Bernstein2};
use crate::bernstein::Bernstein;
use crate::clip::SolveError;
use crate::curve::{Curve, CurvePiece};
use crate::math::{self, Vec3};
use crate::query::distance::distance_curve_point::{closest_on_curve, result_from_gap};
use crate::query::intersection::intersection_curve_curve::closest_approach;
use crate::query::{DistanceResult, Place, QueryError, QueryOptions, QueryStats};

/// Most boxes one query may examine before it gives up with
/// [`SolveError::TooManyPieces`].
pub const MAX_BOXES: usize = 1 << 20;

/// The root polynomials of one piece pair.
struct PiecePolys<'a> {
    pa: &'a CurvePiece,
    pb: &'a CurvePiece,
    /// V_c, c < dim.
    v: Vec<Bernstein2>,
    /// Hodograph numerators of a and b, c < dim.
    ha: Vec<Bernstein>,
    hb: Vec<Bernstein>,
    /// Roundoff margins for the sign tests of G_a and G_b.
    margin_a: f64,
    margin_b: f64,
}

impl<'a> PiecePolys<'a> {
    fn new(pa: &'a CurvePiece, pb: &'a CurvePiece, dim: usize) -> Self {
        let (a, b) = (&pa.bezier, &pb.bezier);
        let (lo, hi) = a.control_box();
        let origin = math::midpoint(&lo, &hi);
        let ya = a.offset_numerators(&origin);
        let yb = b.offset_numerators(&origin);
        let v: Vec<Bernstein2> = (0..dim).map(|c| tensor(&ya[c], b.weight()).sub(&tensor(a.weight(), &yb[c]))).collect();
        let ha: Vec<Bernstein> = a.hodograph_numerators()[..dim].to_vec();
        let hb: Vec<Bernstein> = b.hodograph_numerators()[..dim].to_vec();
        let vmax = v.iter().map(|p| p.coeffs().iter().fold(0.0f64, |m, c| m.max(c.abs()))).fold(0.0, f64::max);
        let hamax = ha.iter().map(Bernstein::max_abs).fold(0.0, f64::max);
        let hbmax = hb.iter().map(Bernstein::max_abs).fold(0.0, f64::max);
        let deg = (a.degree() + b.degree() + 2) as f64;
        let margin = |h: f64| 64.0 * f64::EPSILON * deg * dim as f64 * vmax * h;
        PiecePolys { pa, pb, v, ha, hb, margin_a: margin(hamax), margin_b: margin(hbmax) }
    }

    /// A lower bound of the distance |A - B| on the box and the sizes of the
    /// two restricted control polygons, or None when the box can be dropped:
    /// `prunes(lower)` says so, or D is monotone in s or t.
    fn examine(&self, r: &BoxRange, dim: usize, prunes: impl Fn(f64) -> bool) -> Option<(f64, f64, f64)> {
        let pa = self.pa.bezier.restrict(r.s0, r.s1).control_points();
        let pb = self.pb.bezier.restrict(r.t0, r.t1).control_points();
        let sep = self.separation_bound(r, dim, &pa, &pb);
        if prunes(sep) {
            return None;
        }
        let size = |p: &[Vec3]| {
            let (lo, hi) = math::bounding_box(p);
            math::dist(&lo, &hi)
        };
        let (size_a, size_b) = (size(&pa), size(&pb));
        let v: Vec<Bernstein2> = self.v.iter().map(|p| p.restrict(r.s0, r.s1, r.t0, r.t1)).collect();
        let mut num = v[0].mul(&v[0]);
        for p in &v[1..] {
            num = num.add(&p.mul(p));
        }
        let wa = self.pa.bezier.weight().restrict(r.s0, r.s1).square();
        let wb = self.pb.bezier.weight().restrict(r.t0, r.t1).square();
        let den = wa.bounds().1 * wb.bounds().1;
        let lower = (num.bounds().0.max(0.0) / den).sqrt().max(sep);
        if prunes(lower) {
            return None;
        }
        let one = Bernstein::constant(1.0, 0);
        let signed = |g: &Bernstein2, margin: f64| {
            let (lo, hi) = g.bounds();
            lo > margin || hi < -margin
        };
        let mut ga = v[0].mul(&tensor(&self.ha[0].restrict(r.s0, r.s1), &one));
        for c in 1..v.len() {
            ga = ga.add(&v[c].mul(&tensor(&self.ha[c].restrict(r.s0, r.s1), &one)));
        }
        if signed(&ga, self.margin_a) {
            return None;
        }
        let mut gb = v[0].mul(&tensor(&one, &self.hb[0].restrict(r.t0, r.t1)));
        for c in 1..v.len() {
            gb = gb.add(&v[c].mul(&tensor(&one, &self.hb[c].restrict(r.t0, r.t1))));
        }
        (!signed(&gb, self.margin_b)).then_some((lower, size_a, size_b))
    }

    /// The hull bound: A(s) - B(t) is a convex combination of the control
    /// point differences of the two restricted pieces (the rational basis
    /// R_i(s)·R_j(t) is >= 0 and sums to 1), so for every unit n,
    /// |A - B| >= min_i n·P_i - max_j n·Q_j. Tried along the center gap and
    /// its parts normal to the tangents (the common normal of nearly
    /// parallel curves, where the gap direction alone is poor).
    fn separation_bound(&self, r: &BoxRange, dim: usize, pa: &[Vec3], pb: &[Vec3]) -> f64 {
        let (a, b) = (&self.pa.bezier, &self.pb.bezier);
        let (sc, tc) = (0.5 * (r.s0 + r.s1), 0.5 * (r.t0 + r.t1));
        let gap = math::sub(&a.eval(sc), &b.eval(tc));
        if math::norm(&gap) == 0.0 {
            return 0.0;
        }
        let along = |n: &Vec3| -> f64 {
            let l = math::norm(n);
            if l.is_nan() || l <= 0.0 {
                return 0.0;
            }
            let n = math::scale(n, 1.0 / l);
            let lo = pa.iter().map(|p| math::dot(&n, p)).fold(f64::INFINITY, f64::min);
            let hi = pb.iter().map(|p| math::dot(&n, p)).fold(f64::NEG_INFINITY, f64::max);
            lo - hi
        };
        let without = |v: &Vec3, d: &Vec3| {
            let dd = math::dot(d, d);
            if dd > 0.0 {
                math::add_scaled(v, d, -math::dot(v, d) / dd)
            } else {
                *v
            }
        };
        let (da, db) = (a.derivative(sc), b.derivative(tc));
        let mut best = along(&gap).max(along(&without(&gap, &da))).max(along(&without(&gap, &db)));
        if dim == 3 {
            // Normal to both tangents.
            let n = math::cross(&da, &db);
            let n = if math::dot(&n, &gap) < 0.0 { math::scale(&n, -1.0) } else { n };
            best = best.max(along(&n));
        }
        best.max(0.0)
    }
}

/// A sub-box \[s0, s1\] × \[t0, t1\] of a piece pair's parameter square.
#[derive(Clone, Copy, Debug)]
struct BoxRange {
    s0: f64,
    s1: f64,
    t0: f64,
    t1: f64,
}

/// A heap entry: a box and a lower bound of the distance on it (smallest first).
#[derive(Clone, Copy, Debug)]
struct Node {
    key: f64,
    pair: usize,
    range: BoxRange,
}

crate::math::min_first_by!(Node, key);

/// The best pair of places so far.
#[derive(Clone, Debug)]
struct Best {
    d2: f64,
    a: Place,
    b: Place,
}

impl Best {
    fn offer(&mut self, d2: f64, ta: f64, pa: Vec3, tb: f64, pb: Vec3) -> bool {
        if d2 < self.d2 {
            *self = Best { d2, a: Place::on_curve(ta, pa), b: Place::on_curve(tb, pb) };
            true
        } else {
            false
        }
    }

    /// A box with lower bound `lower` (of the distance) cannot improve the
    /// answer by tol.
    fn prunes(&self, lower: f64, tol: f64) -> bool {
        let u = self.d2.sqrt();
        u <= tol || lower >= u - tol
    }
}

/// `distance` between two curves: the global minimum of |A(s) - B(t)| (end
/// points included), the closest places, 0 and `intersects` when the curves
/// meet within `opts.tolerance`.
///
/// See the module documentation for the method.
///
/// # Errors
/// [`QueryError::Solve`] when more than [`MAX_BOXES`] boxes are needed, and
/// the point-curve solves' errors.
pub fn distance_curve_curve(a: &Curve, b: &Curve, opts: &QueryOptions, stats: &mut QueryStats) -> Result<DistanceResult, QueryError> {
    let dim = a.dim().max(b.dim());
    let coord_max = a.control_points().iter().chain(&b.control_points()).flat_map(|p| p.iter()).fold(0.0f64, |m, x| m.max(x.abs()));
    let tol = opts.tolerance.max(8.0 * f64::EPSILON * coord_max).max(f64::MIN_POSITIVE);

    // Edges of the parameter squares: end points and joints of each curve
    // against the other curve.
    let mut best = Best { d2: f64::INFINITY, a: Place::default(), b: Place::default() };
    for (t, p) in crate::query::curve_roots::curve_breakpoints(a) {
        let c = closest_on_curve(b, &p, opts, stats)?;
        best.offer(c.distance * c.distance, t, p, c.place.param[0], c.place.point);
    }
    for (t, p) in crate::query::curve_roots::curve_breakpoints(b) {
        let c = closest_on_curve(a, &p, opts, stats)?;
        best.offer(c.distance * c.distance, c.place.param[0], c.place.point, t, p);
    }

    let pairs: Vec<PiecePolys> =
        a.pieces.iter().flat_map(|pa| b.pieces.iter().map(move |pb| (pa, pb))).map(|(pa, pb)| PiecePolys::new(pa, pb, dim)).collect();
    let mut heap: BinaryHeap<Node> = BinaryHeap::new();
    for (i, pp) in pairs.iter().enumerate() {
        let (la, ha) = pp.pa.bezier.control_box();
        let (lb, hb) = pp.pb.bezier.control_box();
        // Distance between the control boxes: a first lower bound.
        let gap: f64 = (0..3).map(|c| (la[c] - hb[c]).max(lb[c] - ha[c]).max(0.0).powi(2)).sum::<f64>().sqrt();
        heap.push(Node { key: gap, pair: i, range: BoxRange { s0: 0.0, s1: 1.0, t0: 0.0, t1: 1.0 } });
    }

    let mut examined = 0usize;
    while let Some(node) = heap.pop() {
        if best.prunes(node.key, tol) {
            break;
        }
        examined += 1;
        if examined > MAX_BOXES {
            return Err(SolveError::TooManyPieces { pieces: MAX_BOXES }.into());
        }
        let pp = &pairs[node.pair];
        let r = node.range;
        let Some((lower, size_a, size_b)) = pp.examine(&r, dim, |l| best.prunes(l, tol)) else { continue };
        // Upper bound: the center, polished when it improves.
        let (sc, tc) = (0.5 * (r.s0 + r.s1), 0.5 * (r.t0 + r.t1));
        let (ca, cb) = (&pp.pa.bezier, &pp.pb.bezier);
        let (xa, xb) = (ca.eval(sc), cb.eval(tc));
        let d2 = math::dot(&math::sub(&xa, &xb), &math::sub(&xa, &xb));
        if best.offer(d2, pp.pa.to_curve_param(sc), xa, pp.pb.to_curve_param(tc), xb) {
            let (s, t) = closest_approach(ca, cb, dim, sc, tc);
            let (ya, yb) = (ca.eval(s), cb.eval(t));
            let e2 = math::dot(&math::sub(&ya, &yb), &math::sub(&ya, &yb));
            best.offer(e2, pp.pa.to_curve_param(s), ya, pp.pb.to_curve_param(t), yb);
            if best.prunes(lower, tol) {
                continue;
            }
        }
        let (ws, wt) = (r.s1 - r.s0, r.t1 - r.t0);
        let split_s = if ws <= 4.0 * f64::EPSILON || wt <= 4.0 * f64::EPSILON { ws >= wt } else { size_a >= size_b };
        if (split_s && ws <= 4.0 * f64::EPSILON) || (!split_s && wt <= 4.0 * f64::EPSILON) {
            continue;
        }
        stats.subdivisions += 1;
        let halves = if split_s {
            let m = 0.5 * (r.s0 + r.s1);
            [BoxRange { s1: m, ..r }, BoxRange { s0: m, ..r }]
        } else {
            let m = 0.5 * (r.t0 + r.t1);
            [BoxRange { t1: m, ..r }, BoxRange { t0: m, ..r }]
        };
        for h in halves {
            heap.push(Node { key: lower, pair: node.pair, range: h });
        }
    }
    let gap = best.d2.sqrt();
    Ok(result_from_gap(gap, best.a, best.b, opts, None))
}
