//! The global minimum distance between two families of rational Bézier
//! pieces (curve pieces and surface patches, a triangle being the collapsed
//! bilinear patch \[\[A, A\], \[B, C\]\]), by branch and bound over pairs of
//! parameter boxes. Shared by the curve-surface, surface-surface and
//! mesh-surface distance kernels.
//!
//! # Lower bounds
//! A piece with positive weights lies in the convex hull of its control
//! points, and so does every restriction of it (de Casteljau,
//! `restrict`). For two restricted nets {P_i} and {Q_j} and any unit n,
//!
//! ```text
//! |A(x) - B(y)| >= min_i n·P_i - max_j n·Q_j,
//! ```
//!
//! tried along the gap between the box centers, along each patch's normal
//! there, along the gap's part normal to each curve's tangent, and along
//! the gap of the best pair so far (the common normal near a minimum); the distance between the nets' boxes is a
//! bound too. The larger, less a roundoff margin (16 ε times the largest
//! coordinate), is the box's bound L. Near an isolated minimum L errs by the
//! hull's thickness, O(κh²) for boxes of size h.
//!
//! # Upper bounds and polishing
//! U is the best distance attained: box centers, and from a center that
//! improved U, the minimization of |A(x) - B(y)|² over the pieces' closed
//! parameter squares by Newton's method on its stationary system (the
//! gradient J^T (A - B) of the up to four parameters, its Jacobian by
//! central differences, damped until each step descends; variables at a
//! bound with the gradient pushing out are held there, so minima on edges
//! and corners are polished too).
//!
//! # Search
//! Boxes are taken best first; a box with L >= U - tol is dropped, and the
//! search ends when the best remaining one is. So U is attained and the true
//! minimum is within the tolerance below it. A box is split in two across
//! the piece whose restricted net is larger, a patch across the parameter
//! whose net rows span more; each split counts as a subdivision. A
//! minimum along a whole curve (coaxial cylinders) is degenerate and costs
//! boxes along all of it; [`MAX_PAIR_BOXES`] caps the count.

use std::collections::BinaryHeap;

use crate::clip::SolveError;
use crate::curve::RationalBezierCurve;
use crate::math::{self, Vec3};
use crate::query::{QueryError, QueryStats};
use crate::surface::bvh::{Aabb, Bvh};
use crate::surface::RationalBezierSurface;

/// Most boxes one search may examine before it gives up with
/// [`SolveError::TooManyPieces`].
pub const MAX_PAIR_BOXES: usize = 1 << 20;

/// One piece: a curve on \[0, 1\] or a patch on \[0, 1\]².
#[derive(Clone, Copy, Debug)]
pub enum Piece<'a> {
    /// A curve piece (one parameter).
    Curve(&'a RationalBezierCurve),
    /// A patch (two parameters).
    Patch(&'a RationalBezierSurface),
}

/// A parameter box: \[lo\[0\], hi\[0\]\] (× \[lo\[1\], hi\[1\]\] for a patch).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// Low ends.
    pub lo: [f64; 2],
    /// High ends.
    pub hi: [f64; 2],
}

impl Range {
    /// \[0, 1\]².
    pub const UNIT: Range = Range { lo: [0.0, 0.0], hi: [1.0, 1.0] };

    /// The center.
    pub fn center(&self) -> [f64; 2] {
        [0.5 * (self.lo[0] + self.hi[0]), 0.5 * (self.lo[1] + self.hi[1])]
    }

    /// The two halves across parameter k.
    pub fn halves(&self, k: usize) -> [Range; 2] {
        let m = 0.5 * (self.lo[k] + self.hi[k]);
        let (mut a, mut b) = (*self, *self);
        a.hi[k] = m;
        b.lo[k] = m;
        [a, b]
    }
}

/// A restricted control net: its points, and how far its rows span in each
/// parameter (the longest end-to-end chord).
pub struct Net {
    /// The control points.
    pub points: Vec<Vec3>,
    /// Spans per parameter.
    pub spans: [f64; 2],
    /// Points per row (n + 1 for a patch, stored row after row; 1 for a curve).
    pub cols: usize,
}

impl Net {
    /// The diagonal of the points' box.
    pub fn size(&self) -> f64 {
        let (lo, hi) = math::bounding_box(&self.points);
        math::dist(&lo, &hi)
    }
}

impl Piece<'_> {
    /// 1 or 2.
    pub fn params(&self) -> usize {
        match self {
            Piece::Curve(_) => 1,
            Piece::Patch(_) => 2,
        }
    }

    /// The point at parameters p.
    pub fn eval(&self, p: [f64; 2]) -> Vec3 {
        match self {
            Piece::Curve(c) => c.eval(p[0]),
            Piece::Patch(s) => s.eval(p[0], p[1]),
        }
    }

    /// The point and its partial derivatives at p (the second is zero for
    /// a curve); a patch in one pass over its nets (quotient rule on the
    /// numerators' and weight's values and gradients).
    pub fn eval_with_jacobian(&self, p: [f64; 2]) -> (Vec3, [Vec3; 2]) {
        match self {
            Piece::Curve(c) => (c.eval(p[0]), [c.derivative(p[0]), [0.0; 3]]),
            Piece::Patch(s) => {
                let (w, wu, wv) = s.weight().eval_with_gradient(p[0], p[1]);
                let mut x = [0.0; 3];
                let mut su = [0.0; 3];
                let mut sv = [0.0; 3];
                for c in 0..3 {
                    let (xc, xu, xv) = s.numerators()[c].eval_with_gradient(p[0], p[1]);
                    x[c] = xc / w;
                    su[c] = (xu * w - xc * wu) / (w * w);
                    sv[c] = (xv * w - xc * wv) / (w * w);
                }
                (x, [su, sv])
            }
        }
    }

    /// The partial derivatives at p (the second is zero for a curve).
    pub fn jacobian(&self, p: [f64; 2]) -> [Vec3; 2] {
        self.eval_with_jacobian(p).1
    }

    /// The control net of the piece restricted to r.
    pub fn net(&self, r: &Range) -> Net {
        match self {
            Piece::Curve(c) => {
                let points = c.restrict(r.lo[0], r.hi[0]).control_points();
                let span = math::dist(&points[0], &points[points.len() - 1]);
                Net { points, spans: [span, 0.0], cols: 1 }
            }
            Piece::Patch(s) => {
                let cut = |p: &crate::bernstein::bivariate::Bernstein2| {
                    let mut p = p.clone();
                    p.restrict_u_in_place(r.lo[0], r.hi[0]);
                    p.restrict_v_in_place(r.lo[1], r.hi[1]);
                    p
                };
                let x = s.numerators();
                let x = [cut(&x[0]), cut(&x[1]), cut(&x[2])];
                let w = if s.is_polynomial() { s.weight().clone() } else { cut(s.weight()) };
                let (m, n) = (s.degree_u(), s.degree_v());
                let cols = n + 1;
                let points: Vec<Vec3> = (0..(m + 1) * cols)
                    .map(|k| {
                        let wk = if s.is_polynomial() { w.coeffs()[0] } else { w.coeffs()[k] };
                        [x[0].coeffs()[k] / wk, x[1].coeffs()[k] / wk, x[2].coeffs()[k] / wk]
                    })
                    .collect();
                let su = (0..cols).map(|j| math::dist(&points[j], &points[m * cols + j])).fold(0.0, f64::max);
                let sv = (0..=m).map(|i| math::dist(&points[i * cols], &points[i * cols + n])).fold(0.0, f64::max);
                Net { points, spans: [su, sv], cols }
            }
        }
    }

    /// The largest coordinate magnitude of the control points.
    fn coord_max(&self) -> f64 {
        let pts = match self {
            Piece::Curve(c) => c.control_points(),
            Piece::Patch(s) => s.control_points().into_iter().flatten().collect(),
        };
        pts.iter().flat_map(|p| p.iter()).fold(0.0f64, |m, x| m.max(x.abs()))
    }
}

/// min_i n·P_i - max_j n·Q_j for unit n (n normalized here; 0 for a zero n).
pub fn separation_along(n: &Vec3, a: &[Vec3], b: &[Vec3]) -> f64 {
    let l = math::norm(n);
    if l.is_nan() || l <= 0.0 || !l.is_finite() {
        return 0.0;
    }
    let n = math::scale(n, 1.0 / l);
    let lo = a.iter().map(|p| math::dot(&n, p)).fold(f64::INFINITY, f64::min);
    let hi = b.iter().map(|p| math::dot(&n, p)).fold(f64::NEG_INFINITY, f64::max);
    lo - hi
}

/// v less its component along d.
fn without(v: &Vec3, d: &Vec3) -> Vec3 {
    let dd = math::dot(d, d);
    if dd > 0.0 {
        math::add_scaled(v, d, -math::dot(v, d) / dd)
    } else {
        *v
    }
}

/// The directions worth trying at a center pair (points xa, xb with their
/// Jacobians ja, jb): the gap, and per piece the patch normal or the gap's
/// part normal to the curve's tangent, all oriented from b towards a.
pub fn trial_directions(a: &Piece, xa: &Vec3, ja: &[Vec3; 2], b: &Piece, xb: &Vec3, jb: &[Vec3; 2]) -> smallvec::SmallVec<[Vec3; 3]> {
    let gap = math::sub(xa, xb);
    let mut dirs = smallvec::smallvec![gap];
    for (piece, [d0, d1]) in [(a, ja), (b, jb)] {
        let n = match piece {
            Piece::Curve(_) => without(&gap, d0),
            Piece::Patch(_) => math::cross(d0, d1),
        };
        dirs.push(if math::dot(&n, &gap) < 0.0 { math::scale(&n, -1.0) } else { n });
    }
    dirs
}

/// The best pair found: squared distance, and for each side the piece
/// index, its local parameters and the point.
#[derive(Clone, Debug)]
pub struct PairBest {
    /// |A - B|².
    pub d2: f64,
    /// (piece, params, point) on a.
    pub a: (usize, [f64; 2], Vec3),
    /// (piece, params, point) on b.
    pub b: (usize, [f64; 2], Vec3),
}

impl PairBest {
    fn offer(&mut self, d2: f64, a: (usize, [f64; 2], Vec3), b: (usize, [f64; 2], Vec3)) -> bool {
        if d2 < self.d2 {
            *self = PairBest { d2, a, b };
            true
        } else {
            false
        }
    }

    fn prunes(&self, lower: f64, tol: f64) -> bool {
        let u = self.d2.sqrt();
        u <= tol || lower >= u - tol
    }
}

#[derive(Clone, Copy, Debug)]
struct Node {
    key: f64,
    ia: usize,
    ib: usize,
    ra: Range,
    rb: Range,
}
crate::math::min_first_by!(Node, key);

/// Solves the k×k system M x = r (k <= 4) by Gaussian elimination with
/// partial pivoting; None when singular.
fn solve_small(k: usize, mut m: [[f64; 4]; 4], mut r: [f64; 4]) -> Option<[f64; 4]> {
    for c in 0..k {
        let p = (c..k).max_by(|&i, &j| m[i][c].abs().total_cmp(&m[j][c].abs()))?;
        if m[p][c].is_nan() || m[p][c] == 0.0 {
            return None;
        }
        m.swap(c, p);
        r.swap(c, p);
        for i in c + 1..k {
            let f = m[i][c] / m[c][c];
            for j in c..k {
                m[i][j] -= f * m[c][j];
            }
            r[i] -= f * r[c];
        }
    }
    let mut x = [0.0; 4];
    for c in (0..k).rev() {
        let s: f64 = (c + 1..k).map(|j| m[c][j] * x[j]).sum();
        x[c] = (r[c] - s) / m[c][c];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// Minimizes |A(x) - B(y)|² from (pa, pb) over the closed unit parameter
/// squares by damped Newton steps (see the module doc); the best point met
/// and its squared distance.
pub fn polish_pair(a: &Piece, b: &Piece, pa: [f64; 2], pb: [f64; 2]) -> ([f64; 2], [f64; 2], f64) {
    polish_pair_in(a, b, pa, pb, &Range::UNIT, &Range::UNIT)
}

/// [`polish_pair`] kept inside the parameter boxes ra and rb.
pub fn polish_pair_in(a: &Piece, b: &Piece, pa: [f64; 2], pb: [f64; 2], ra: &Range, rb: &Range) -> ([f64; 2], [f64; 2], f64) {
    let (na, nb) = (a.params(), b.params());
    let k = na + nb;
    let (mut lo, mut hi) = ([0.0; 4], [1.0; 4]);
    lo[..na].copy_from_slice(&ra.lo[..na]);
    hi[..na].copy_from_slice(&ra.hi[..na]);
    lo[na..k].copy_from_slice(&rb.lo[..nb]);
    hi[na..k].copy_from_slice(&rb.hi[..nb]);
    let unpack = |x: &[f64; 4]| -> ([f64; 2], [f64; 2]) {
        let mut xa = [0.5; 2];
        let mut xb = [0.5; 2];
        xa[..na].copy_from_slice(&x[..na]);
        xb[..nb].copy_from_slice(&x[na..k]);
        (xa, xb)
    };
    // r = A - B, and the gradient of |r|²/2: g_i = J_i·r (b's columns negated).
    let jet = |x: &[f64; 4]| -> (Vec3, [f64; 4], [Vec3; 4]) {
        let (xa, xb) = unpack(x);
        let (pa, ja) = a.eval_with_jacobian(xa);
        let (pb, jb) = b.eval_with_jacobian(xb);
        let r = math::sub(&pa, &pb);
        let mut cols = [[0.0; 3]; 4];
        cols[..na].copy_from_slice(&ja[..na]);
        for i in 0..nb {
            cols[na + i] = math::scale(&jb[i], -1.0);
        }
        let mut g = [0.0; 4];
        for i in 0..k {
            g[i] = math::dot(&cols[i], &r);
        }
        (r, g, cols)
    };
    let mut x = [0.0; 4];
    x[..na].copy_from_slice(&pa[..na]);
    x[na..k].copy_from_slice(&pb[..nb]);
    let residual = |x: &[f64; 4]| {
        let (xa, xb) = unpack(x);
        math::sub(&a.eval(xa), &b.eval(xb))
    };
    let mut d2 = {
        let r = residual(&x);
        math::dot(&r, &r)
    };
    for _ in 0..40 {
        if d2 == 0.0 {
            break;
        }
        let (_, g, cols) = jet(&x);
        let free: smallvec::SmallVec<[usize; 4]> =
            (0..k).filter(|&i| !((x[i] <= lo[i] && g[i] > 0.0) || (x[i] >= hi[i] && g[i] < 0.0))).collect();
        if free.is_empty() {
            break;
        }
        let f = free.len();
        // The Hessian of |r|²/2 on the free variables: J^T J plus the
        // residual's curvature, by central differences of the gradient
        // (Gauss-Newton alone is singular where the two pieces' tangents are
        // parallel: a rim above a saddle-free patch).
        let mut m = [[0.0; 4]; 4];
        let mut rhs = [0.0; 4];
        let mut diag_max = 0.0f64;
        for (p, &i) in free.iter().enumerate() {
            let h = 1e-6 * (hi[i] - lo[i]).max(1e-300);
            let (mut xp, mut xm) = (x, x);
            xp[i] = (x[i] + h).min(hi[i]);
            xm[i] = (x[i] - h).max(lo[i]);
            let (gp, gm) = (jet(&xp).1, jet(&xm).1);
            for (q, &j) in free.iter().enumerate() {
                let fd = (gp[j] - gm[j]) / (xp[i] - xm[i]);
                let gn = math::dot(&cols[i], &cols[j]);
                m[q][p] = if fd.is_finite() { fd } else { gn };
            }
            rhs[p] = -g[i];
        }
        for p in 0..f {
            for q in 0..p {
                let s = 0.5 * (m[p][q] + m[q][p]);
                m[p][q] = s;
                m[q][p] = s;
            }
            diag_max = diag_max.max(m[p][p].abs());
        }
        if diag_max.is_nan() || diag_max <= 0.0 {
            break;
        }
        // Newton, damped (Levenberg) until the step lowers |r|².
        let mut moved = false;
        let mut lambda = 0.0;
        for _ in 0..14 {
            let mut md = m;
            for (p, row) in md.iter_mut().enumerate().take(f) {
                row[p] += lambda + 1e-14 * diag_max;
            }
            lambda = if lambda == 0.0 { 1e-8 * diag_max } else { lambda * 10.0 };
            let Some(step) = solve_small(f, md, rhs) else { continue };
            if (0..f).map(|p| step[p] * rhs[p]).sum::<f64>() <= 0.0 {
                continue;
            }
            let mut y = x;
            for (p, &i) in free.iter().enumerate() {
                y[i] = (x[i] + step[p]).clamp(lo[i], hi[i]);
            }
            let ry = residual(&y);
            let e2 = math::dot(&ry, &ry);
            if e2 < d2 {
                let change = (0..k).map(|i| (y[i] - x[i]).abs()).fold(0.0, f64::max);
                // Stalled: the squared distance no longer drops by more than
                // its roundoff.
                moved = change > 1e-16 && d2 - e2 > 1e-15 * d2;
                x = y;
                d2 = e2;
                break;
            }
        }
        if !moved {
            break;
        }
    }
    let (xa, xb) = unpack(&x);
    (xa, xb, d2)
}

/// The minimum distance between pieces `a` and `b` over the listed pairs
/// (piece of a, piece of b, a lower bound of their distance, e.g. the gap
/// of their control boxes), to the tolerance `tol` (see the module doc).
///
/// # Errors
/// [`SolveError::TooManyPieces`] past [`MAX_PAIR_BOXES`] boxes.
pub fn min_distance(
    a: &[Piece],
    b: &[Piece],
    pairs: &[(usize, usize, f64)],
    tol: f64,
    stats: &mut QueryStats,
) -> Result<PairBest, QueryError> {
    let coord_max = a.iter().chain(b).map(Piece::coord_max).fold(0.0, f64::max);
    let margin = 16.0 * f64::EPSILON * coord_max;
    let tol = tol.max(8.0 * f64::EPSILON * coord_max).max(f64::MIN_POSITIVE);
    let mut best = PairBest { d2: f64::INFINITY, a: (0, [0.0; 2], [0.0; 3]), b: (0, [0.0; 2], [0.0; 3]) };
    let mut heap: BinaryHeap<Node> = pairs.iter().map(|&(ia, ib, key)| Node { key, ia, ib, ra: Range::UNIT, rb: Range::UNIT }).collect();
    let mut examined = 0usize;
    while let Some(node) = heap.pop() {
        if best.prunes(node.key, tol) {
            break;
        }
        examined += 1;
        if examined > MAX_PAIR_BOXES {
            return Err(SolveError::TooManyPieces { pieces: MAX_PAIR_BOXES }.into());
        }
        let (pa, pb) = (&a[node.ia], &b[node.ib]);
        let (na, nb) = (pa.net(&node.ra), pb.net(&node.rb));
        let (ca, cb) = (node.ra.center(), node.rb.center());
        let (xa, ja) = pa.eval_with_jacobian(ca);
        let (xb, jb) = pb.eval_with_jacobian(cb);
        let mut lower = Aabb::of_points(&na.points).gap(&Aabb::of_points(&nb.points));
        for d in trial_directions(pa, &xa, &ja, pb, &xb, &jb) {
            lower = lower.max(separation_along(&d, &na.points, &nb.points));
        }
        if best.d2.is_finite() {
            // The gap of the best pair so far: near the minimum, the common
            // normal itself.
            lower = lower.max(separation_along(&math::sub(&best.a.2, &best.b.2), &na.points, &nb.points));
        }
        let lower = (lower - margin).max(node.key);
        if best.prunes(lower, tol) {
            continue;
        }
        let d2 = math::dot(&math::sub(&xa, &xb), &math::sub(&xa, &xb));
        if best.offer(d2, (node.ia, ca, xa), (node.ib, cb, xb)) {
            let (qa, qb, e2) = polish_pair(pa, pb, ca, cb);
            best.offer(e2, (node.ia, qa, pa.eval(qa)), (node.ib, qb, pb.eval(qb)));
            if best.prunes(lower, tol) {
                continue;
            }
        }
        // Split the larger net across its longer span.
        let split_a = na.size() >= nb.size();
        let (piece, range, net) = if split_a { (pa, &node.ra, &na) } else { (pb, &node.rb, &nb) };
        let k = if piece.params() == 2 && net.spans[1] > net.spans[0] { 1 } else { 0 };
        if range.hi[k] - range.lo[k] <= 4.0 * f64::EPSILON {
            continue;
        }
        stats.subdivisions += 1;
        for h in range.halves(k) {
            let (ra, rb) = if split_a { (h, node.rb) } else { (node.ra, h) };
            heap.push(Node { key: lower, ia: node.ia, ib: node.ib, ra, rb });
        }
    }
    Ok(best)
}

/// The piece pairs worth searching, seeded through b's hierarchy without
/// forming all n·m pairs: U0 = the smallest distance between a point of a
/// piece of a (`a_points[i]`) and one of b (`b_points[j]`), found for each
/// i best first over b's boxes, is attained, so a pair whose boxes are
/// farther apart than U0 cannot hold the minimum; the others come with
/// their box gap as first lower bound.
pub fn seed_pairs(a_boxes: &[Aabb], a_points: &[Vec3], b: &Bvh, b_points: &[Vec3]) -> Vec<(usize, usize, f64)> {
    let mut u0 = f64::INFINITY;
    for q in a_points {
        let _ = b.best_first(
            |bx| bx.distance_to_point(q),
            |j, _| -> Result<f64, ()> {
                u0 = u0.min(math::dist(q, &b_points[j]));
                Ok(u0)
            },
        );
    }
    let mut pairs = Vec::new();
    for (i, ab) in a_boxes.iter().enumerate() {
        b.search(
            |bx| bx.gap(ab) <= u0,
            |j| {
                pairs.push((i, j, ab.gap(b.patch_box(j))));
                false
            },
        );
    }
    pairs
}
