//! `intersection_curve_curve`: every point where two rational curves meet,
//! by Bézier clipping against fat lines (Sederberg and Nishita 1990).
//!
//! # Fat lines and the Bernstein form of the clip
//!
//! For a piece L (control points L_0..L_m, weights > 0) take the chord
//! direction u = (L_m - L_0)/|L_m - L_0| and a unit normal n ⟂ u. The signed
//! distance d(P) = n·(P - L_0) of every control point lies in \[dmin, dmax\];
//! by the convex hull property so does the whole piece: L lies in the *fat
//! line* dmin <= d <= dmax. In 3D there are two normals n₁, n₂ ⟂ u (n₁
//! towards the control point farthest from the chord, n₂ = u × n₁), so the fat
//! line is a box around the chord; a third slab along u (the chord's own
//! extent) is clipped against in both dimensions.
//!
//! For the other piece C(t) = X(t)/W(t) (homogeneous numerators X_c and weight
//! W, see [`crate::curve::bezier`]) the signed distance to a slab is
//!
//! ```text
//! d(t) = n·(X(t) - L_0 W(t)) / W(t) = N(t) / W(t),   N = Σ_c n_c Y_c,  Y = X - L_0 W,
//! ```
//!
//! a Bernstein polynomial N of the degree of C over W > 0. C can meet L within
//! the tolerance only where `dmin - tol <= N/W <= dmax + tol`, i.e. where
//!
//! ```text
//! N(t) - (dmax + tol)·W(t) <= 0   and   N(t) - (dmin - tol)·W(t) >= 0.
//! ```
//!
//! Both are Bernstein polynomials (built with the toolkit's `add_scaled`); the
//! convex hull of each one's control polygon bounds the parameters where the
//! condition can hold ([`crate::clip::hull::clip_to_band`], one-sided through
//! [`clip_nonpositive`]; for a polynomial C, W is a constant and one two-sided
//! band clip of N - mid·W against half·W suffices). The intersection of the
//! slab intervals is the clipped interval of C.
//!
//! # The iteration
//!
//! For every pair of pieces whose control boxes overlap within `tol`, a pair
//! of parameter intervals is refined: clip b against a's fat line, then a
//! against b's. When neither clip removes at least
//! [`MIN_CLIP_REDUCTION`] (20 %) of its interval the longer
//! curve (larger control box) is split in two. A pair stops when both
//! control boxes are within `tol` in size, or, on a stall, when both pieces
//! are flat (fat line width <= [`FLAT_RATIO`] · chord): then the contact is
//! *solved* (below) instead of clipped further. Transversal crossings
//! converge quadratically (the paper's result); clipping alone cannot settle
//! a tangency (the fat lines keep overlapping) and that is what the stall
//! test catches.
//!
//! # Solving a contact
//!
//! From the pair's center, Gauss-Newton (Levenberg-Marquardt damped) on
//! A(s) - B(t) = 0 gives a crossing (square Newton in 2D; in 3D the closest
//! approach of skew curves, kept when within `tol`). Where the tangents are
//! nearly parallel (sine below [`NEAR_PARALLEL_SINE`]) that Newton is
//! singular and the tangency is solved properly instead. First on one
//! variable, following the foot point τ(s) of A(s) on b:
//!
//! ```text
//! φ(s) = (Â'(s) × B̂'(τ(s))) · u = 0      (Â' = A'/|A'|, u = that cross product at the start, unit)
//! ```
//!
//! (the signed sine between the tangents), bracketed and bisected. At a
//! touching with curvatures κ_A ≠ κ_B, φ has a simple zero, and following
//! the foot point makes the solve blind to how fast b's parameter moves
//! (weights 1e-2 against 1e2 make it crawl or race; a two-variable Newton
//! then stalls far from the touching). Where φ does not change sign (equal
//! curvatures: φ ~ σ²) Gauss-Newton runs on the augmented system
//!
//! ```text
//! A(s) - B(t) = 0,    λ · Â'(s) × B̂'(t) = 0      (λ = model size)
//! ```
//!
//! whose Jacobian has full rank (2 of 3 rows) wherever κ_A ≠ κ_B and which
//! converges linearly where they are equal (within 2e-7 in parameter on the
//! dhermes/bezier equal-curvature cases). A point is flagged `tangent` when
//! the sine of the angle between the tangents is at most [`TANGENT_SINE`].
//!
//! Every found contact gets an *exclusion box* in (s, t): from the contact,
//! both curves are walked outwards (steps growing by 1.6, the foot point on
//! the other curve followed by Newton) until the gap exceeds
//! [`EXCLUSION_GAP`] · tol, or until, having exceeded tol, it falls again
//! (the curves part and close in on another contact, which is left to its
//! own pair). The box is removed from every pair of that piece pair, so each
//! contact is reported once and no pair keeps finding it. Two contacts are
//! thus told apart exactly when the curves are more than tol apart somewhere
//! between them; closer ones (a near-tangent pair of crossings) are one
//! touching.
//!
//! # Overlaps
//!
//! Where the walk reaches the end of a curve in both directions without the
//! gap ever exceeding `tol` (checked again on 16 points of the stretch), the
//! curves coincide along a stretch (within tolerance). It is reported as
//! its two end points, each with `tangent: true` and `param_interval` = the
//! overlap's parameter interval on a (so a caller can tell an overlap end
//! from an isolated touching); the whole stretch is one exclusion box, so it
//! always terminates. Overlaps across piece joints are merged.
//!
//! # Tolerance
//!
//! `opts.tolerance` (absolute, model units): clip bands are widened by it,
//! every reported point lies within it of the other curve, and crossings are
//! polished by Newton to about machine precision. It is raised to
//! 8 ε · (largest coordinate) where smaller, since nothing finer can be told
//! in floating point.
//!
//! # Output
//!
//! Every PLACE has `param` \[t on a\] (curve parameter, via
//! [`crate::curve::CurvePiece::to_curve_param`]), `point` (on a), `tangent`
//! and `param_b` \[t on b\]; sorted by param on a, a point found from two
//! pieces (a joint) or twice reported once. Stats count every split in two
//! (a curve interval halved, an exclusion cut) and every clip of one curve
//! against the other's fat line.
//!
//! Reference: T. W. Sederberg and T. Nishita, "Curve intersection using
//! Bézier clipping", CAD 22(9), 1990, doi:10.1016/0010-4485(90)90039-F.

use crate::bernstein::Bernstein;
use crate::clip::hull::clip_to_band;
use crate::clip::{SolveError, MIN_CLIP_REDUCTION};
use crate::curve::{Curve, CurvePiece, RationalBezierCurve};
use crate::math::{self, Vec3};
use crate::query::{IntersectResult, Place, QueryError, QueryOptions, QueryStats};

/// Most interval pairs one piece pair may examine before the query gives up
/// with [`SolveError::TooManyPieces`] (far beyond any sane input: two degree-6
/// curves meet in at most 36 points, each settled by a few dozen pairs).
pub const MAX_PAIRS: usize = 1 << 16;

/// A contact whose tangents make an angle with sine at most this is a
/// touching (`tangent: true`).
pub const TANGENT_SINE: f64 = 1e-6;

/// Below this sine a crossing found by Newton is checked for a tangency
/// nearby (a near-tangent pair of crossings within tolerance is a touching).
pub const NEAR_PARALLEL_SINE: f64 = 1e-3;

/// A piece is flat when its fat line is at most this share of its chord; a
/// stalled pair of flat pieces is solved instead of split further.
pub const FLAT_RATIO: f64 = 0.05;

/// Exclusion boxes reach until the curves are this many tolerances apart.
pub const EXCLUSION_GAP: f64 = 4.0;

/// Growth of the steps of the walk that sizes an exclusion box.
const WALK_GROWTH: f64 = 1.6;

/// Most steps of one walk (1.6^90 covers any parameter range from 1e-15).
const WALK_STEPS: usize = 90;

/// Iterations of the damped Gauss-Newton solves.
const SOLVE_ITERATIONS: usize = 100;

/// Points checked along a candidate overlap.
const OVERLAP_SAMPLES: usize = 16;

/// The sub-interval of \[0, 1\] outside of which the convex hull of p's
/// control polygon proves p > 0 (None: p > 0 on all of \[0, 1\]).
///
/// A general helper (a one-sided [`clip_to_band`]): with k = max|c_k|, the
/// band |p + k| <= k holds exactly where p <= 0, since p + k >= 0 always.
pub fn clip_nonpositive(p: &Bernstein) -> Option<(f64, f64)> {
    let k = p.max_abs();
    if k == 0.0 {
        return Some((0.0, 1.0));
    }
    clip_to_band(p.shift(k).coeffs(), k)
}

/// Parameters on \[0, 1\] where the hull of N/W can lie in \[lo, hi\] (W > 0).
fn clip_ratio_to_band(n: &Bernstein, w: &Bernstein, lo: f64, hi: f64) -> Option<(f64, f64)> {
    if w.degree() == 0 {
        let w0 = w.coeffs()[0];
        let mid = 0.5 * (lo + hi);
        let half = 0.5 * (hi - lo);
        return clip_to_band(n.shift(-mid * w0).coeffs(), half * w0);
    }
    let (a0, a1) = clip_nonpositive(&n.add_scaled(w, -hi))?;
    let (b0, b1) = clip_nonpositive(&n.add_scaled(w, -lo).scale(-1.0))?;
    let (l, h) = (a0.max(b0), a1.min(b1));
    (l <= h).then_some((l, h))
}

/// One slab of a fat line: lo <= normal·(P - origin) <= hi.
#[derive(Clone, Copy, Debug)]
struct Slab {
    normal: Vec3,
    lo: f64,
    hi: f64,
}

/// The fat line of a piece: slabs around its chord.
#[derive(Clone, Debug)]
struct FatLine {
    origin: Vec3,
    slabs: Vec<Slab>,
    /// Largest width across the chord.
    width: f64,
    /// Extent along the chord.
    length: f64,
}

/// Some unit vector perpendicular to the unit vector u.
fn perpendicular(u: &Vec3) -> Vec3 {
    let k = (0..3).min_by(|&i, &j| u[i].abs().total_cmp(&u[j].abs())).unwrap_or(0);
    let mut e = [0.0; 3];
    e[k] = 1.0;
    math::normalize(&math::add_scaled(&e, u, -math::dot(&e, u)))
}

fn fat_line(pts: &[Vec3], dim: usize, fallback: &Vec3) -> FatLine {
    let origin = pts[0];
    let (lo, hi) = math::bounding_box(pts);
    let scale = math::dist(&lo, &hi);
    let mut dir = math::sub(&pts[pts.len() - 1], &origin);
    if math::norm(&dir) <= 1e-12 * scale || math::norm(&dir) == 0.0 {
        // A closed piece: towards the control point farthest from the start.
        let far = pts.iter().max_by(|p, q| math::dist(p, &origin).total_cmp(&math::dist(q, &origin))).unwrap();
        dir = math::sub(far, &origin);
        if math::norm(&dir) == 0.0 {
            dir = if math::norm(fallback) > 0.0 { *fallback } else { [1.0, 0.0, 0.0] };
        }
    }
    let u = math::normalize(&dir);
    let mut normals: Vec<Vec3> = Vec::with_capacity(3);
    if dim == 2 {
        normals.push([-u[1], u[0], 0.0]);
    } else {
        let mut best = [0.0; 3];
        let mut best_len = 0.0;
        for p in pts {
            let r = math::sub(p, &origin);
            let perp = math::add_scaled(&r, &u, -math::dot(&r, &u));
            let l = math::norm(&perp);
            if l > best_len {
                best_len = l;
                best = perp;
            }
        }
        let n1 = if best_len > 1e-14 * scale && best_len > 0.0 { math::scale(&best, 1.0 / best_len) } else { perpendicular(&u) };
        normals.push(n1);
        normals.push(math::normalize(&math::cross(&u, &n1)));
    }
    let slab = |n: Vec3| {
        let (lo, hi) = pts.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            let d = math::dot(&n, &math::sub(p, &origin));
            (lo.min(d), hi.max(d))
        });
        Slab { normal: n, lo, hi }
    };
    let mut slabs: Vec<Slab> = normals.into_iter().map(slab).collect();
    let width = slabs.iter().map(|s| s.hi - s.lo).fold(0.0, f64::max);
    let along = slab(u);
    let length = along.hi - along.lo;
    slabs.push(along);
    FatLine { origin, slabs, width, length }
}

/// The interval of C's local parameter that can lie within `tol` of the fat line.
fn clip_to_fat_line(c: &RationalBezierCurve, dim: usize, f: &FatLine, tol: f64) -> Option<(f64, f64)> {
    let y = c.offset_numerators(&f.origin);
    let w = c.weight();
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for slab in &f.slabs {
        let mut n = y[0].scale(slab.normal[0]);
        for k in 1..dim {
            n = n.add_scaled(&y[k], slab.normal[k]);
        }
        let (l, h) = clip_ratio_to_band(&n, w, slab.lo - tol, slab.hi + tol)?;
        lo = lo.max(l);
        hi = hi.min(h);
        if lo > hi {
            return None;
        }
    }
    Some((lo, hi))
}

/// A parameter interval of a piece and the piece restricted to it.
#[derive(Clone, Debug)]
struct Span {
    lo: f64,
    hi: f64,
    curve: RationalBezierCurve,
    pts: Vec<Vec3>,
    bbox: (Vec3, Vec3),
}

impl Span {
    fn new(piece: &RationalBezierCurve, lo: f64, hi: f64) -> Span {
        let hi = hi.max(lo);
        let curve = if lo <= 0.0 && hi >= 1.0 { piece.clone() } else { piece.restrict(lo, hi) };
        let pts = curve.control_points();
        let bbox = math::bounding_box(&pts);
        Span { lo, hi, curve, pts, bbox }
    }

    fn extent(&self) -> f64 {
        math::dist(&self.bbox.0, &self.bbox.1)
    }

    fn chord(&self) -> Vec3 {
        math::sub(&self.pts[self.pts.len() - 1], &self.pts[0])
    }
}

fn boxes_overlap(a: &(Vec3, Vec3), b: &(Vec3, Vec3), tol: f64) -> bool {
    (0..3).all(|c| a.0[c] <= b.1[c] + tol && b.0[c] <= a.1[c] + tol)
}

/// Local parameters (s on a, t on b).
type ParamPair = (f64, f64);

/// A rectangle \[s0, s1\] × \[t0, t1\] of local parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Rect {
    s0: f64,
    s1: f64,
    t0: f64,
    t1: f64,
}

impl Rect {
    fn contains(&self, s: f64, t: f64) -> bool {
        s >= self.s0 && s <= self.s1 && t >= self.t0 && t <= self.t1
    }

    /// Overlap with positive area.
    fn overlaps(&self, s0: f64, s1: f64, t0: f64, t1: f64) -> bool {
        self.s0 < s1 && self.s1 > s0 && self.t0 < t1 && self.t1 > t0
    }
}

/// A contact in local parameters of one piece pair.
#[derive(Clone, Copy, Debug)]
struct Contact {
    s: f64,
    t: f64,
    tangent: bool,
    rect: Rect,
    /// The overlap's other end, for an overlap (s, t of the end).
    overlap_end: Option<ParamPair>,
}

/// How a walk along one curve ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum WalkEnd {
    /// The walked curve ended (its parameter reached 0 or 1) within the gap.
    OwnEnd,
    /// The gap opened because the other curve ended (its foot sat on an end).
    OtherEnd,
    /// The gap opened: the curves part.
    Parted,
}

#[derive(Clone, Copy, Debug)]
struct Walk {
    /// Where the walk stopped, on the walked curve.
    p: f64,
    /// The foot there, on the other curve.
    q: f64,
    end: WalkEnd,
    /// Largest gap seen before the stop.
    max_gap: f64,
}

/// The two pieces, as evaluators for the local solves.
struct PiecePair<'a> {
    a: &'a RationalBezierCurve,
    b: &'a RationalBezierCurve,
    dim: usize,
    tol: f64,
    /// Length scale λ of the tangency equation.
    lambda: f64,
}

/// The closest point parameter on c to x, by damped Newton from q0, in \[0, 1\].
fn foot_point(c: &RationalBezierCurve, x: &Vec3, q0: f64) -> f64 {
    let mut q = q0.clamp(0.0, 1.0);
    let mut d = math::dist(&c.eval(q), x);
    for _ in 0..SOLVE_ITERATIONS {
        let r = math::sub(&c.eval(q), x);
        let d1 = c.derivative(q);
        let g = math::dot(&r, &d1);
        let mut h = math::dot(&d1, &d1) + math::dot(&r, &c.second_derivative(q));
        if h.is_nan() || h <= 0.0 {
            h = math::dot(&d1, &d1);
        }
        if h.is_nan() || h <= 0.0 || g == 0.0 {
            break;
        }
        let mut step = -g / h;
        let mut moved = false;
        for _ in 0..30 {
            let qn = (q + step).clamp(0.0, 1.0);
            let dn = math::dist(&c.eval(qn), x);
            if dn <= d {
                moved = qn != q;
                let small = (qn - q).abs() <= 1e-15;
                q = qn;
                d = dn;
                if small {
                    return q;
                }
                break;
            }
            step *= 0.5;
        }
        if !moved {
            break;
        }
    }
    q
}

impl PiecePair<'_> {
    fn gap(&self, s: f64, t: f64) -> f64 {
        math::dist(&self.a.eval(s), &self.b.eval(t))
    }

    /// Sine of the angle between the tangents (1 where one is degenerate).
    fn sine(&self, s: f64, t: f64) -> f64 {
        let da = self.a.derivative(s);
        let db = self.b.derivative(t);
        let l = math::norm(&da) * math::norm(&db);
        if l == 0.0 {
            return 1.0;
        }
        (math::norm(&math::cross(&da, &db)) / l).min(1.0)
    }

    /// Residual and Jacobian columns of A - B (and, with `tangency`, of
    /// λ·(Â' × B̂')): rows r_i, ∂r_i/∂s, ∂r_i/∂t.
    fn system(&self, s: f64, t: f64, tangency: bool) -> ([f64; 6], [f64; 6], [f64; 6], usize) {
        let (mut r, mut js, mut jt) = ([0.0; 6], [0.0; 6], [0.0; 6]);
        let pa = self.a.eval(s);
        let pb = self.b.eval(t);
        let da = self.a.derivative(s);
        let db = self.b.derivative(t);
        let dim = self.dim;
        for c in 0..dim {
            r[c] = pa[c] - pb[c];
            js[c] = da[c];
            jt[c] = -db[c];
        }
        if !tangency {
            return (r, js, jt, dim);
        }
        let (la, lb) = (math::norm(&da), math::norm(&db));
        if la == 0.0 || lb == 0.0 {
            return (r, js, jt, dim);
        }
        let ua = math::scale(&da, 1.0 / la);
        let ub = math::scale(&db, 1.0 / lb);
        // d(û)/ds = (P'' - û(û·P''))/|P'|.
        let dda = self.a.second_derivative(s);
        let ddb = self.b.second_derivative(t);
        let dua = math::scale(&math::add_scaled(&dda, &ua, -math::dot(&ua, &dda)), 1.0 / la);
        let dub = math::scale(&math::add_scaled(&ddb, &ub, -math::dot(&ub, &ddb)), 1.0 / lb);
        let x = math::cross(&ua, &ub);
        let xs = math::cross(&dua, &ub);
        let xt = math::cross(&ua, &dub);
        let comps: &[usize] = if dim == 2 { &[2] } else { &[0, 1, 2] };
        let mut n = dim;
        for &c in comps {
            r[n] = self.lambda * x[c];
            js[n] = self.lambda * xs[c];
            jt[n] = self.lambda * xt[c];
            n += 1;
        }
        (r, js, jt, n)
    }

    /// Levenberg-Marquardt on [`PiecePair::system`] from (s, t), kept in \[0, 1\]².
    fn solve(&self, s0: f64, t0: f64, tangency: bool) -> (f64, f64) {
        let (mut s, mut t) = (s0.clamp(0.0, 1.0), t0.clamp(0.0, 1.0));
        let norm2 = |r: &[f64; 6], n: usize| r[..n].iter().map(|x| x * x).sum::<f64>();
        let (mut r, mut js, mut jt, mut n) = self.system(s, t, tangency);
        let mut f = norm2(&r, n);
        let mut mu = 1e-6;
        for _ in 0..SOLVE_ITERATIONS {
            if f == 0.0 {
                break;
            }
            let (mut a11, mut a12, mut a22, mut g1, mut g2) = (0.0, 0.0, 0.0, 0.0, 0.0);
            for i in 0..n {
                a11 += js[i] * js[i];
                a12 += js[i] * jt[i];
                a22 += jt[i] * jt[i];
                g1 += js[i] * r[i];
                g2 += jt[i] * r[i];
            }
            let floor = 1e-30 * (a11 + a22).max(1e-300);
            let mut accepted = false;
            while mu < 1e10 {
                let (b11, b22) = (a11 + mu * a11.max(floor), a22 + mu * a22.max(floor));
                let det = b11 * b22 - a12 * a12;
                if det == 0.0 || !det.is_finite() {
                    mu *= 10.0;
                    continue;
                }
                let ds = (-g1 * b22 + g2 * a12) / det;
                let dt = (-g2 * b11 + g1 * a12) / det;
                let sn = (s + ds).clamp(0.0, 1.0);
                let tn = (t + dt).clamp(0.0, 1.0);
                if sn == s && tn == t {
                    return (s, t);
                }
                let (rn, jsn, jtn, nn) = self.system(sn, tn, tangency);
                let fnew = norm2(&rn, nn);
                if fnew < f {
                    let small = (sn - s).abs() <= 2.0 * f64::EPSILON && (tn - t).abs() <= 2.0 * f64::EPSILON;
                    s = sn;
                    t = tn;
                    r = rn;
                    js = jsn;
                    jt = jtn;
                    n = nn;
                    f = fnew;
                    mu = (mu * 0.1).max(1e-12);
                    accepted = true;
                    if small {
                        return (s, t);
                    }
                    break;
                }
                mu *= 10.0;
            }
            if !accepted {
                break;
            }
        }
        (s, t)
    }

    /// A contact near (s0, t0): a crossing by Newton on A - B, or a tangency
    /// (on the foot-point reduced equation, else on the augmented system);
    /// None when the curves are not within tol there.
    fn solve_contact(&self, s0: f64, t0: f64) -> Option<(f64, f64, bool)> {
        let (s1, t1) = self.solve(s0, t0, false);
        let d1 = self.gap(s1, t1);
        let sin1 = self.sine(s1, t1);
        if d1 <= self.tol && sin1 > NEAR_PARALLEL_SINE {
            return Some((s1, t1, false));
        }
        let (ss, ts) = if d1 <= self.tol { (s1, t1) } else { (s0, foot_point(self.b, &self.a.eval(s0), t0)) };
        let tangent = |(s, t): ParamPair| self.gap(s, t) <= self.tol && self.sine(s, t) <= TANGENT_SINE;
        if let Some(st) = self.tangency_on_foot(ss, ts).filter(|&st| tangent(st)) {
            return Some((st.0, st.1, true));
        }
        let (s2, t2) = self.solve(ss, ts, true);
        if tangent((s2, t2)) {
            return Some((s2, t2, true));
        }
        if d1 <= self.tol {
            return Some((s1, t1, sin1 <= TANGENT_SINE));
        }
        if self.gap(s0, t0) <= self.tol {
            return Some((s0, t0, self.sine(s0, t0) <= TANGENT_SINE));
        }
        None
    }

    /// The touching near (s0, t0) as a zero of the one-variable function
    ///
    /// ```text
    /// φ(s) = (Â'(s) × B̂'(τ(s)))·u,   τ(s) = foot of A(s) on b,   u = that cross at s0, unit,
    /// ```
    ///
    /// (the sine of the angle between the tangents, signed) by bracketing and
    /// bisection. Following the foot point makes it independent of how fast b
    /// moves (weights far apart make b crawl or race), where a two-variable
    /// Newton stalls. At a touching with κ_A ≠ κ_B, φ has a simple zero.
    /// None when φ has no sign change while the curves stay within
    /// [`EXCLUSION_GAP`] · tol (an equal-curvature touching: φ ~ σ²).
    fn tangency_on_foot(&self, s0: f64, t0: f64) -> Option<ParamPair> {
        let unit = |v: Vec3| {
            let l = math::norm(&v);
            (l > 0.0).then(|| math::scale(&v, 1.0 / l))
        };
        let cross_at = |s: f64, t: f64| -> Option<Vec3> { Some(math::cross(&unit(self.a.derivative(s))?, &unit(self.b.derivative(t))?)) };
        let x0 = cross_at(s0, t0)?;
        let Some(u) = unit(x0) else { return Some((s0, t0)) };
        let phi = |s: f64, tg: f64| -> Option<(f64, f64)> {
            let t = foot_point(self.b, &self.a.eval(s), tg);
            Some((math::dot(&cross_at(s, t)?, &u), t))
        };
        let (f0, _) = phi(s0, t0)?;
        let limit = EXCLUSION_GAP * self.tol;
        // Which way φ falls, then step out (growing) until it changes sign.
        let speed = math::norm(&self.a.derivative(s0));
        let h0 = if speed > 0.0 { (self.tol / speed).clamp(1e-14, 1e-4) } else { 1e-9 };
        let (fp, _) = phi((s0 + h0).min(1.0), t0)?;
        let (fm, _) = phi((s0 - h0).max(0.0), t0)?;
        let dir = if (fp - f0) * f0.signum() < (fm - f0) * f0.signum() { 1.0 } else { -1.0 };
        let (mut lo, mut tlo, mut flo) = (s0, t0, f0);
        let mut h = h0;
        let (mut hi, mut thi) = (f64::NAN, t0);
        for _ in 0..WALK_STEPS {
            let s = (s0 + dir * h).clamp(0.0, 1.0);
            let (f, t) = phi(s, tlo)?;
            if f.signum() != flo.signum() || f == 0.0 {
                hi = s;
                thi = t;
                break;
            }
            if self.gap(s, t) > limit || s == 0.0 || s == 1.0 {
                return None;
            }
            (lo, tlo, flo) = (s, t, f);
            h *= 2.0;
        }
        if hi.is_nan() {
            return None;
        }
        for _ in 0..200 {
            let m = 0.5 * (lo + hi);
            if m == lo || m == hi {
                break;
            }
            let (f, t) = phi(m, 0.5 * (tlo + thi))?;
            if f == 0.0 {
                return Some((m, t));
            }
            if f.signum() == flo.signum() {
                (lo, tlo, flo) = (m, t, f);
            } else {
                (hi, thi) = (m, t);
            }
        }
        let s = 0.5 * (lo + hi);
        Some((s, foot_point(self.b, &self.a.eval(s), 0.5 * (tlo + thi))))
    }

    /// Walks curve `p` (a when `on_a`) from p0 in direction `dir` (±1),
    /// following the foot on the other curve from q0, until the gap exceeds
    /// `limit` or `p` ends.
    fn walk(&self, on_a: bool, p0: f64, q0: f64, dir: f64, limit: f64) -> Walk {
        let (pc, qc) = if on_a { (self.a, self.b) } else { (self.b, self.a) };
        let speed = math::norm(&pc.derivative(p0));
        let mut h = if speed > 0.0 { (self.tol / speed).clamp(1e-15, 1e-3) } else { 1e-9 };
        let (mut q, mut p_prev) = (q0, p0);
        let mut max_gap: f64 = 0.0;
        let mut peak = (p0, q0);
        for _ in 0..WALK_STEPS {
            let mut p = p0 + dir * h;
            let own_end = !(0.0..=1.0).contains(&p) || p == 0.0 || p == 1.0;
            p = p.clamp(0.0, 1.0);
            // Predict the foot from the tangents, then polish it.
            let dq = qc.derivative(q);
            let l2 = math::dot(&dq, &dq);
            let guess = if l2 > 0.0 { q + math::dot(&pc.derivative(p_prev), &dq) / l2 * (p - p_prev) } else { q };
            let x = pc.eval(p);
            q = foot_point(qc, &x, guess);
            let g = math::dist(&x, &qc.eval(q));
            if g > limit {
                let end = if q <= 0.0 || q >= 1.0 { WalkEnd::OtherEnd } else { WalkEnd::Parted };
                return Walk { p, q, end, max_gap };
            }
            if max_gap > self.tol && g < max_gap {
                // The curves parted by more than tol and close in again: another
                // contact ahead, which this box must leave alone. Stop at the peak.
                return Walk { p: peak.0, q: peak.1, end: WalkEnd::Parted, max_gap };
            }
            if g >= max_gap {
                max_gap = g;
                peak = (p, q);
            }
            if own_end {
                return Walk { p, q, end: WalkEnd::OwnEnd, max_gap };
            }
            p_prev = p;
            h *= WALK_GROWTH;
        }
        Walk { p: p_prev, q, end: WalkEnd::Parted, max_gap }
    }

    /// The exclusion box of a contact at (s, t), and the overlap through it
    /// when the curves coincide along a stretch: (end at one side, end at the
    /// other), each as (s, t).
    fn exclusion(&self, s: f64, t: f64) -> (Rect, Option<(ParamPair, ParamPair)>) {
        let limit = EXCLUSION_GAP * self.tol;
        let am = self.walk(true, s, t, -1.0, limit);
        let ap = self.walk(true, s, t, 1.0, limit);
        let bm = self.walk(false, t, s, -1.0, limit);
        let bp = self.walk(false, t, s, 1.0, limit);
        let ss = [am.p, ap.p, bm.q, bp.q, s];
        let ts = [bm.p, bp.p, am.q, ap.q, t];
        let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
        let max = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let rect = Rect { s0: min(&ss).max(0.0), s1: max(&ss).min(1.0), t0: min(&ts).max(0.0), t1: max(&ts).min(1.0) };
        let overlap = self.overlap_ends(&am, &ap).filter(|(e0, e1)| self.overlap_holds(*e0, *e1));
        (rect, overlap)
    }

    /// The ends of the overlap the two walks on a enclose, when both walks
    /// reached the end of a curve without the gap passing tol.
    fn overlap_ends(&self, am: &Walk, ap: &Walk) -> Option<(ParamPair, ParamPair)> {
        let end = |w: &Walk| -> Option<ParamPair> {
            if w.max_gap > self.tol {
                return None;
            }
            match w.end {
                WalkEnd::OwnEnd => Some((w.p, w.q)),
                WalkEnd::OtherEnd => Some((foot_point(self.a, &self.b.eval(w.q), w.p), w.q)),
                WalkEnd::Parted => None,
            }
        };
        let (e0, e1) = (end(am)?, end(ap)?);
        // Both ends at one point: curves meeting end to end, not an overlap.
        let length = math::dist(&self.a.eval(e0.0), &self.a.eval(e1.0));
        (length > 2.0 * EXCLUSION_GAP * self.tol).then_some((e0, e1))
    }

    /// Every sample of the stretch between the two ends lies within tol.
    fn overlap_holds(&self, e0: ParamPair, e1: ParamPair) -> bool {
        (0..=OVERLAP_SAMPLES).all(|k| {
            let u = k as f64 / OVERLAP_SAMPLES as f64;
            let x = self.a.eval(e0.0 + u * (e1.0 - e0.0));
            let q = foot_point(self.b, &x, e0.1 + u * (e1.1 - e0.1));
            math::dist(&x, &self.b.eval(q)) <= self.tol
        })
    }
}

/// The local closest approach of two pieces from (s0, t0): damped
/// Gauss-Newton on A(s) - B(t) (a stationary point of |A - B|² with s, t kept
/// in \[0, 1\]); in 2D, where they cross, the crossing. Shared with
/// `distance_curve_curve`.
pub(crate) fn closest_approach(a: &RationalBezierCurve, b: &RationalBezierCurve, dim: usize, s0: f64, t0: f64) -> (f64, f64) {
    PiecePair { a, b, dim, tol: 0.0, lambda: 1.0 }.solve(s0, t0, false)
}

/// An interval pair waiting in the clipping loop.
#[derive(Clone, Debug)]
struct Pair {
    a: Span,
    b: Span,
}

/// Every contact of two pieces (local parameters).
fn piece_contacts(pp: &PiecePair, stats: &mut QueryStats) -> Result<Vec<Contact>, QueryError> {
    let (pa, pb, tol, dim) = (pp.a, pp.b, pp.tol, pp.dim);
    let mut contacts: Vec<Contact> = Vec::new();
    let mut work = vec![Pair { a: Span::new(pa, 0.0, 1.0), b: Span::new(pb, 0.0, 1.0) }];
    let mut examined = 0usize;
    'pairs: while let Some(mut pair) = work.pop() {
        examined += 1;
        if examined > MAX_PAIRS {
            return Err(SolveError::TooManyPieces { pieces: MAX_PAIRS }.into());
        }
        // Cut away the exclusion boxes of contacts already found.
        for c in &contacts {
            let r = c.rect;
            if r.overlaps(pair.a.lo, pair.a.hi, pair.b.lo, pair.b.hi) {
                let (s0, s1, t0, t1) = (pair.a.lo, pair.a.hi, pair.b.lo, pair.b.hi);
                let mut rest: Vec<(f64, f64, f64, f64)> = Vec::new();
                if r.s0 > s0 {
                    rest.push((s0, r.s0, t0, t1));
                }
                if r.s1 < s1 {
                    rest.push((r.s1, s1, t0, t1));
                }
                let (m0, m1) = (s0.max(r.s0), s1.min(r.s1));
                if r.t0 > t0 {
                    rest.push((m0, m1, t0, r.t0));
                }
                if r.t1 < t1 {
                    rest.push((m0, m1, r.t1, t1));
                }
                stats.subdivisions += rest.len().saturating_sub(1) as u64;
                for (a0, a1, b0, b1) in rest {
                    if a1 > a0 && b1 > b0 {
                        work.push(Pair { a: Span::new(pa, a0, a1), b: Span::new(pb, b0, b1) });
                    }
                }
                continue 'pairs;
            }
        }
        if !boxes_overlap(&pair.a.bbox, &pair.b.bbox, tol) {
            continue;
        }
        let tiny_params = pair.a.hi - pair.a.lo <= 4.0 * f64::EPSILON && pair.b.hi - pair.b.lo <= 4.0 * f64::EPSILON;
        if (pair.a.extent() <= tol && pair.b.extent() <= tol) || tiny_params {
            // Converged: settle the contact (if any) and drop the pair.
            record_contact(pp, &pair, &mut contacts);
            continue;
        }
        // Clip b against a's fat line, then a against b's.
        stats.clips += 1;
        let fa = fat_line(&pair.a.pts, dim, &pair.b.chord());
        let Some((l, h)) = clip_to_fat_line(&pair.b.curve, dim, &fa, tol) else { continue };
        let kept_b = h - l;
        if kept_b < 1.0 {
            let w = pair.b.hi - pair.b.lo;
            pair.b = Span::new(pb, pair.b.lo + l * w, pair.b.lo + h * w);
        }
        stats.clips += 1;
        let fb = fat_line(&pair.b.pts, dim, &pair.a.chord());
        let Some((l, h)) = clip_to_fat_line(&pair.a.curve, dim, &fb, tol) else { continue };
        let kept_a = h - l;
        if kept_a < 1.0 {
            let w = pair.a.hi - pair.a.lo;
            pair.a = Span::new(pa, pair.a.lo + l * w, pair.a.lo + h * w);
        }
        if kept_a <= 1.0 - MIN_CLIP_REDUCTION || kept_b <= 1.0 - MIN_CLIP_REDUCTION {
            work.push(pair);
            continue;
        }
        // Stalled. Flat pieces that still overlap: a tangency, an overlap, or a
        // crossing as fine as the tolerance allows; solve it.
        let flat = |s: &Span, f: &FatLine| f.width <= FLAT_RATIO * f.length || s.extent() <= 16.0 * tol;
        let fa = fat_line(&pair.a.pts, dim, &pair.b.chord());
        if flat(&pair.a, &fa) && flat(&pair.b, &fb) {
            let before = contacts.len();
            record_contact(pp, &pair, &mut contacts);
            if contacts.len() > before && contacts[before].rect.overlaps(pair.a.lo, pair.a.hi, pair.b.lo, pair.b.hi) {
                work.push(pair);
                continue;
            }
        }
        // Split the larger curve in two.
        stats.subdivisions += 1;
        if pair.a.extent() >= pair.b.extent() {
            let m = 0.5 * (pair.a.lo + pair.a.hi);
            work.push(Pair { a: Span::new(pa, m, pair.a.hi), b: pair.b.clone() });
            work.push(Pair { a: Span::new(pa, pair.a.lo, m), b: pair.b });
        } else {
            let m = 0.5 * (pair.b.lo + pair.b.hi);
            work.push(Pair { a: pair.a.clone(), b: Span::new(pb, m, pair.b.hi) });
            work.push(Pair { a: pair.a, b: Span::new(pb, pair.b.lo, m) });
        }
    }
    Ok(contacts)
}

/// Solves the contact of a pair from its center and records it (with its
/// exclusion box) unless an earlier contact already covers it.
fn record_contact(pp: &PiecePair, pair: &Pair, contacts: &mut Vec<Contact>) {
    let (sc, tc) = (0.5 * (pair.a.lo + pair.a.hi), 0.5 * (pair.b.lo + pair.b.hi));
    let Some((s, t, tangent)) = pp.solve_contact(sc, tc) else { return };
    if contacts.iter().any(|c| c.rect.contains(s, t)) {
        return;
    }
    let (rect, overlap) = pp.exclusion(s, t);
    match overlap {
        Some((e0, e1)) => contacts.push(Contact { s: e0.0, t: e0.1, tangent: true, rect, overlap_end: Some(e1) }),
        None => contacts.push(Contact { s, t, tangent, rect, overlap_end: None }),
    }
}

/// A found point in curve parameters.
#[derive(Clone, Debug)]
struct Found {
    s: f64,
    t: f64,
    tangent: bool,
    /// Curve-parameter exclusion box on (a, b).
    rect: Rect,
    /// The overlap interval on a, for an overlap end.
    overlap: Option<[f64; 2]>,
}

/// An overlap stretch in curve parameters: ends (s0, t0) and (s1, t1), s0 <= s1.
#[derive(Clone, Copy, Debug)]
struct Overlap {
    s0: f64,
    t0: f64,
    s1: f64,
    t1: f64,
}

fn curve_rect(pa: &CurvePiece, pb: &CurvePiece, r: &Rect) -> Rect {
    let (t0, t1) = (pb.to_curve_param(r.t0), pb.to_curve_param(r.t1));
    Rect { s0: pa.to_curve_param(r.s0), s1: pa.to_curve_param(r.s1), t0: t0.min(t1), t1: t0.max(t1) }
}

/// `intersect` between two curves: every meeting point (within
/// `opts.tolerance`), tangent touchings flagged, overlaps as their two ends
/// (flagged `tangent` and carrying the overlap's `param_interval` on a).
///
/// See the module documentation for the method.
///
/// # Errors
/// [`QueryError::Solve`] when a piece pair needs more than [`MAX_PAIRS`]
/// interval pairs (pathological input).
pub fn intersection_curve_curve(a: &Curve, b: &Curve, opts: &QueryOptions, stats: &mut QueryStats) -> Result<IntersectResult, QueryError> {
    let dim = a.dim().max(b.dim());
    let pts_a = a.control_points();
    let pts_b = b.control_points();
    let coord_max = pts_a.iter().chain(&pts_b).flat_map(|p| p.iter()).fold(0.0f64, |m, x| m.max(x.abs()));
    let tol = opts.tolerance.max(8.0 * f64::EPSILON * coord_max).max(f64::MIN_POSITIVE);
    let (la, ha) = math::bounding_box(&pts_a);
    let (lb, hb) = math::bounding_box(&pts_b);
    let lambda = math::dist(&la, &ha).max(math::dist(&lb, &hb)).max(tol);

    let mut found: Vec<Found> = Vec::new();
    let mut overlaps: Vec<Overlap> = Vec::new();
    for piece_a in &a.pieces {
        for piece_b in &b.pieces {
            if !boxes_overlap(&piece_a.bezier.control_box(), &piece_b.bezier.control_box(), tol) {
                continue;
            }
            let pp = PiecePair { a: &piece_a.bezier, b: &piece_b.bezier, dim, tol, lambda };
            for c in piece_contacts(&pp, stats)? {
                let rect = curve_rect(piece_a, piece_b, &c.rect);
                let (s, t) = (piece_a.to_curve_param(c.s), piece_b.to_curve_param(c.t));
                match c.overlap_end {
                    Some((s1, t1)) => {
                        let (s1, t1) = (piece_a.to_curve_param(s1), piece_b.to_curve_param(t1));
                        overlaps.push(if s <= s1 { Overlap { s0: s, t0: t, s1, t1 } } else { Overlap { s0: s1, t0: t1, s1: s, t1: t } });
                    }
                    None => found.push(Found { s, t, tangent: c.tangent, rect, overlap: None }),
                }
            }
        }
    }

    // Overlaps continuing across piece joints are one.
    overlaps.sort_by(|x, y| x.s0.total_cmp(&y.s0));
    let mut merged: Vec<Overlap> = Vec::new();
    for o in overlaps {
        match merged.last_mut() {
            Some(m) if math::dist(&a.eval(m.s1), &a.eval(o.s0)) <= 2.0 * tol && o.s0 <= m.s1 + 1e-9 * (1.0 + m.s1.abs()) => {
                if o.s1 > m.s1 {
                    m.s1 = o.s1;
                    m.t1 = o.t1;
                }
            }
            _ => merged.push(o),
        }
    }
    // Points on an overlap (its ends found again, or inside it) are the overlap's.
    let margin = |x: f64| 1e-9 * (1.0 + x.abs());
    found.retain(|f| {
        !merged.iter().any(|o| {
            let (tl, th) = (o.t0.min(o.t1), o.t0.max(o.t1));
            f.s >= o.s0 - margin(o.s0) && f.s <= o.s1 + margin(o.s1) && f.t >= tl - margin(tl) && f.t <= th + margin(th)
                || math::dist(&a.eval(f.s), &a.eval(o.s0)) <= 2.0 * EXCLUSION_GAP * tol
                || math::dist(&a.eval(f.s), &a.eval(o.s1)) <= 2.0 * EXCLUSION_GAP * tol
        })
    });
    for o in &merged {
        for (s, t) in [(o.s0, o.t0), (o.s1, o.t1)] {
            let rect = Rect { s0: s, s1: s, t0: t, t1: t };
            found.push(Found { s, t, tangent: true, rect, overlap: Some([o.s0, o.s1]) });
        }
    }

    // One point per place: the same contact found from two piece pairs (a
    // joint) or inside another's exclusion box.
    found.sort_by(|x, y| x.s.total_cmp(&y.s));
    // Parameters of one place: close, or the two ends of a closed curve.
    let same_param = |c: &Curve, x: f64, y: f64| {
        let (lo, hi) = c.domain();
        let eps = 1e-6 * (hi - lo);
        let closed = math::dist(&c.eval(lo), &c.eval(hi)) <= 2.0 * tol;
        (x - y).abs() <= eps || closed && ((x - lo <= eps && hi - y <= eps) || (y - lo <= eps && hi - x <= eps))
    };
    let near = |x: &Found, y: &Found| {
        let same_place = math::dist(&a.eval(x.s), &a.eval(y.s)) <= 2.0 * tol
            && math::dist(&b.eval(x.t), &b.eval(y.t)) <= 2.0 * tol
            && same_param(a, x.s, y.s)
            && same_param(b, x.t, y.t);
        let boxed = (x.overlap.is_none() && x.rect.contains(y.s, y.t)) || (y.overlap.is_none() && y.rect.contains(x.s, x.t));
        x.overlap.is_none() && y.overlap.is_none() && boxed || same_place
    };
    let mut unique: Vec<Found> = Vec::with_capacity(found.len());
    for f in found {
        if let Some(u) = unique.iter_mut().find(|u| near(u, &f)) {
            // Keep an overlap end over a touching over a crossing.
            let rank = |x: &Found| (x.overlap.is_some() as u8) * 2 + x.tangent as u8;
            if rank(&f) > rank(u) {
                *u = f;
            }
            continue;
        }
        unique.push(f);
    }
    unique.sort_by(|x, y| x.s.total_cmp(&y.s).then(x.t.total_cmp(&y.t)));

    let points: Vec<Place> = unique
        .iter()
        .map(|f| {
            let mut p = Place::on_curve(f.s, a.eval(f.s));
            p.tangent = Some(f.tangent);
            p.param_b = Some(vec![f.t]);
            p.param_interval = f.overlap;
            p
        })
        .collect();
    Ok(IntersectResult { intersects: !points.is_empty(), points, inside: Vec::new() })
}
