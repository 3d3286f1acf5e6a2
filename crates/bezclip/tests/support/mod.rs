//! Independent reference library for the curve query tests.
//!
//! Nothing here calls the code under test to make an expected answer: curves
//! are evaluated by direct Bernstein sums (no de Casteljau, no stored
//! hodograph), derivatives by the quotient rule, and every zero of a scalar
//! function along a curve is found by dense adaptive sampling, bracketing and
//! bisection to full double precision.
//!
//! # How zeros are found
//!
//! For a function f along the curve with derivative f':
//! 1. the curve is sampled (4096 uniform intervals, refined until every
//!    chord is below size / 4000 and every midpoint is within a quarter of
//!    that of its chord);
//! 2. the critical points of f (zeros of f') are bracketed by sign changes of
//!    f' between samples, plus "dips" (a local minimum of |f'| between
//!    samples polished by golden section: if it changes sign, two critical
//!    points hide between two samples), and bisected;
//! 3. between consecutive critical points f is monotone: it has a zero there
//!    iff its end values differ in sign, found by bisection;
//! 4. a safety net checks every sign change of f between samples has a zero.
//!
//! # Honest classification (near-tangent spots)
//!
//! Where f has a critical point at which the geometric gap (|P - c| - R for a
//! sphere, the signed distance for a plane, the tangential offset
//! T·(P - Q) for stationary points) is within `band` (1e-7 × size, the
//! workloads README's rule) double precision cannot decide whether there are
//! 0, 1 or 2 zeros: such a place is a [`Spot`], a parameter window (where
//! |gap| <= 2·band around the critical point) in which 0, 1 or 2 reported
//! points are all accepted. The curve's end points within `band` of zero are
//! spots too (an end touching the other shape within the tolerance may be
//! reported or not). Everything outside spots is matched one to one.
#![allow(dead_code)]

use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// A point or vector (z = 0 in 2D).
pub type V3 = [f64; 3];

/// Machine epsilon.
pub const EPS: f64 = f64::EPSILON;

pub fn sub(a: &V3, b: &V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
pub fn add(a: &V3, b: &V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
pub fn scale(a: &V3, s: f64) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
pub fn axpy(a: &V3, s: f64, b: &V3) -> V3 {
    [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]]
}
pub fn dot(a: &V3, b: &V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
pub fn cross(a: &V3, b: &V3) -> V3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
pub fn norm(a: &V3) -> f64 {
    dot(a, a).sqrt()
}
pub fn dist(a: &V3, b: &V3) -> f64 {
    norm(&sub(a, b))
}
pub fn unit(a: &V3) -> V3 {
    scale(a, 1.0 / norm(a))
}

/// Axis-aligned box of points.
pub fn bbox(points: &[V3]) -> (V3, V3) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for c in 0..3 {
            lo[c] = lo[c].min(p[c]);
            hi[c] = hi[c].max(p[c]);
        }
    }
    (lo, hi)
}

/// Distance from q to the box [lo, hi] (0 inside).
pub fn box_distance(lo: &V3, hi: &V3, q: &V3) -> f64 {
    let mut s = 0.0;
    for c in 0..3 {
        let d = if q[c] < lo[c] {
            lo[c] - q[c]
        } else if q[c] > hi[c] {
            q[c] - hi[c]
        } else {
            0.0
        };
        s += d * d;
    }
    s.sqrt()
}

/// Position, first and second derivative at one parameter.
#[derive(Clone, Copy, Debug, Default)]
pub struct Jet {
    pub p: V3,
    pub d1: V3,
    pub d2: V3,
}

/// A parametrized curve the references can evaluate.
pub trait RefPath {
    /// P, P', P'' at curve parameter t.
    fn jet(&self, t: f64) -> Jet;
    /// [t_start, t_end].
    fn domain(&self) -> (f64, f64);
    /// All control points.
    fn control_points(&self) -> Vec<V3>;
    /// Domain ends and piece joints, sorted.
    fn breakpoints(&self) -> Vec<f64>;
    /// P(t).
    fn eval(&self, t: f64) -> V3 {
        self.jet(t).p
    }
    /// Diagonal of the control points' box.
    fn size(&self) -> f64 {
        let (lo, hi) = bbox(&self.control_points());
        dist(&lo, &hi)
    }
}

fn binomials(n: usize) -> Vec<Vec<f64>> {
    let mut b = vec![vec![1.0]];
    for m in 1..=n {
        let prev = &b[m - 1];
        let mut row = vec![1.0; m + 1];
        for k in 1..m {
            row[k] = prev[k - 1] + prev[k];
        }
        b.push(row);
    }
    b
}

/// A rational Bézier curve on [0, 1], evaluated by direct Bernstein sums.
#[derive(Clone, Debug)]
pub struct RefBezier {
    pub pts: Vec<V3>,
    pub w: Vec<f64>,
    pub dim: usize,
    binom: Vec<Vec<f64>>,
}

impl RefBezier {
    pub fn new(pts: &[V3], w: &[f64], dim: usize) -> Self {
        assert_eq!(pts.len(), w.len());
        assert!(!pts.is_empty());
        Self { pts: pts.to_vec(), w: w.to_vec(), dim, binom: binomials(pts.len() - 1) }
    }

    pub fn polynomial(pts: &[V3], dim: usize) -> Self {
        Self::new(pts, &vec![1.0; pts.len()], dim)
    }

    pub fn degree(&self) -> usize {
        self.pts.len() - 1
    }

    /// The kernel's curve built from the same data (input only, never an
    /// expected answer).
    pub fn to_kernel(&self) -> bezclip::curve::Curve {
        bezclip::curve::Curve::from_bezier(self.to_kernel_piece())
    }

    pub fn to_kernel_piece(&self) -> bezclip::curve::RationalBezierCurve {
        bezclip::curve::RationalBezierCurve::new(&self.pts, Some(&self.w), self.dim)
    }

    /// Homogeneous sums X, X', X'' (4 components: w·P and w) at local t.
    fn homogeneous(&self, t: f64) -> ([f64; 4], [f64; 4], [f64; 4]) {
        let n = self.degree();
        let s = 1.0 - t;
        let mut pt = [1.0f64; 17];
        let mut ps = [1.0f64; 17];
        for k in 1..=n {
            pt[k] = pt[k - 1] * t;
            ps[k] = ps[k - 1] * s;
        }
        let basis = |m: usize, k: isize| -> f64 {
            if k < 0 || k as usize > m {
                0.0
            } else {
                let k = k as usize;
                self.binom[m][k] * pt[k] * ps[m - k]
            }
        };
        let nf = n as f64;
        let mut x0 = [0.0; 4];
        let mut x1 = [0.0; 4];
        let mut x2 = [0.0; 4];
        for k in 0..=n {
            let w = self.w[k];
            let a = [w * self.pts[k][0], w * self.pts[k][1], w * self.pts[k][2], w];
            let ki = k as isize;
            let b0 = basis(n, ki);
            let b1 = if n >= 1 { nf * (basis(n - 1, ki - 1) - basis(n - 1, ki)) } else { 0.0 };
            let b2 = if n >= 2 { nf * (nf - 1.0) * (basis(n - 2, ki - 2) - 2.0 * basis(n - 2, ki - 1) + basis(n - 2, ki)) } else { 0.0 };
            for c in 0..4 {
                x0[c] += a[c] * b0;
                x1[c] += a[c] * b1;
                x2[c] += a[c] * b2;
            }
        }
        (x0, x1, x2)
    }
}

impl RefPath for RefBezier {
    fn jet(&self, t: f64) -> Jet {
        let (x, x1, x2) = self.homogeneous(t);
        let w = x[3];
        let p = [x[0] / w, x[1] / w, x[2] / w];
        // Quotient rule: P' = (X'W - XW') / W².
        let d1 = [(x1[0] * w - x[0] * x1[3]) / (w * w), (x1[1] * w - x[1] * x1[3]) / (w * w), (x1[2] * w - x[2] * x1[3]) / (w * w)];
        // P'' = (X'' - 2P'W' - PW'') / W.
        let mut d2 = [0.0; 3];
        for c in 0..3 {
            d2[c] = (x2[c] - 2.0 * d1[c] * x1[3] - p[c] * x2[3]) / w;
        }
        Jet { p, d1, d2 }
    }
    fn domain(&self) -> (f64, f64) {
        (0.0, 1.0)
    }
    fn control_points(&self) -> Vec<V3> {
        self.pts.clone()
    }
    fn breakpoints(&self) -> Vec<f64> {
        vec![0.0, 1.0]
    }
}

/// Bézier pieces joined end to end, piece i on [t_i, t_{i+1}].
#[derive(Clone, Debug)]
pub struct RefSpline {
    pub pieces: Vec<(RefBezier, f64, f64)>,
}

impl RefSpline {
    pub fn to_kernel(&self) -> bezclip::curve::Curve {
        bezclip::curve::Curve {
            pieces: self
                .pieces
                .iter()
                .map(|(b, t0, t1)| bezclip::curve::CurvePiece { bezier: b.to_kernel_piece(), t0: *t0, t1: *t1 })
                .collect(),
        }
    }
}

impl RefPath for RefSpline {
    fn jet(&self, t: f64) -> Jet {
        let k = self.pieces.iter().position(|(_, _, t1)| t <= *t1).unwrap_or(self.pieces.len() - 1);
        let (b, t0, t1) = &self.pieces[k];
        let h = t1 - t0;
        let s = ((t - t0) / h).clamp(0.0, 1.0);
        let j = b.jet(s);
        Jet { p: j.p, d1: scale(&j.d1, 1.0 / h), d2: scale(&j.d2, 1.0 / (h * h)) }
    }
    fn domain(&self) -> (f64, f64) {
        (self.pieces[0].1, self.pieces[self.pieces.len() - 1].2)
    }
    fn control_points(&self) -> Vec<V3> {
        self.pieces.iter().flat_map(|(b, _, _)| b.pts.clone()).collect()
    }
    fn breakpoints(&self) -> Vec<f64> {
        let mut v: Vec<f64> = self.pieces.iter().map(|p| p.1).collect();
        v.push(self.pieces[self.pieces.len() - 1].2);
        v
    }
}

// ---------------------------------------------------------------------------
// Sampling and scalar root finding.

/// Dense samples of a curve: parameters and jets.
pub struct Samples {
    pub t: Vec<f64>,
    pub jet: Vec<Jet>,
}

/// Initial uniform intervals over the domain.
pub const N_UNIFORM: usize = 4096;
/// Cap on the number of samples.
pub const MAX_SAMPLES: usize = 400_000;

/// Adaptive samples: [`N_UNIFORM`] uniform intervals (break points always
/// included), split until every chord is below size / 4000 and every midpoint
/// within a quarter of that of its chord.
pub fn sample(path: &dyn RefPath) -> Samples {
    let hmax = path.size().max(1e-300) / 4000.0;
    let bps = path.breakpoints();
    let per = (N_UNIFORM / (bps.len() - 1)).max(16);
    let mut t = Vec::with_capacity(2 * N_UNIFORM);
    let mut jet = Vec::with_capacity(2 * N_UNIFORM);
    let (d0, d1) = path.domain();
    let min_width = (d1 - d0) * 1e-14;
    for w in bps.windows(2) {
        let (a0, b0) = (w[0], w[1]);
        let mut prev_t = a0;
        let mut prev = path.jet(a0);
        if t.is_empty() {
            t.push(a0);
            jet.push(prev);
        }
        for i in 1..=per {
            let ti = if i == per { b0 } else { a0 + (b0 - a0) * i as f64 / per as f64 };
            let ji = path.jet(ti);
            refine(path, prev_t, &prev, ti, &ji, hmax, min_width, 0, &mut t, &mut jet);
            t.push(ti);
            jet.push(ji);
            prev_t = ti;
            prev = ji;
        }
    }
    Samples { t, jet }
}

#[allow(clippy::too_many_arguments)]
fn refine(
    path: &dyn RefPath,
    a: f64,
    ja: &Jet,
    b: f64,
    jb: &Jet,
    hmax: f64,
    min_width: f64,
    depth: usize,
    t: &mut Vec<f64>,
    jet: &mut Vec<Jet>,
) {
    if depth > 48 || b - a <= min_width || t.len() >= MAX_SAMPLES {
        return;
    }
    let m = 0.5 * (a + b);
    let jm = path.jet(m);
    let chord = dist(&ja.p, &jb.p);
    let mid = scale(&add(&ja.p, &jb.p), 0.5);
    let bow = dist(&jm.p, &mid);
    if chord <= hmax && bow <= 0.25 * hmax {
        return;
    }
    refine(path, a, ja, m, &jm, hmax, min_width, depth + 1, t, jet);
    t.push(m);
    jet.push(jm);
    refine(path, m, &jm, b, jb, hmax, min_width, depth + 1, t, jet);
}

/// A zero of f in [a, b] where f(a), f(b) differ in sign, to full precision.
pub fn bisect(f: &dyn Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let mut fa = f(a);
    let fb = f(b);
    if fa == 0.0 {
        return a;
    }
    if fb == 0.0 {
        return b;
    }
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            break;
        }
        let fm = f(m);
        if fm == 0.0 {
            return m;
        }
        if (fm < 0.0) == (fa < 0.0) {
            a = m;
            fa = fm;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

/// Golden-section minimum of f on [a, b]: (t, f(t)).
pub fn golden_min(f: &dyn Fn(f64) -> f64, mut a: f64, mut b: f64) -> (f64, f64) {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    let mut fc = f(c);
    let mut fd = f(d);
    for _ in 0..90 {
        if b - a <= 4.0 * EPS * (a.abs().max(b.abs()).max(1e-300)) {
            break;
        }
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d);
        }
    }
    let mut best = if fc < fd { (c, fc) } else { (d, fd) };
    for t in [a, b] {
        let v = f(t);
        if v < best.1 {
            best = (t, v);
        }
    }
    best
}

/// A zero of f (a sign change).
#[derive(Clone, Copy, Debug)]
pub struct RefZero {
    pub t: f64,
    /// f goes from negative to positive.
    pub rising: bool,
    /// Start and end of the monotone segment of f holding it (critical
    /// points or domain ends).
    pub seg: [f64; 2],
    /// Index of the spot holding it, if any.
    pub spot: Option<usize>,
    /// How far (in model units, along the curve) a reported point may be.
    pub allow: f64,
}

/// A near-degenerate place where 0, 1 or 2 (or, for merged spots, up to
/// `max_count`) reported points are accepted.
#[derive(Clone, Copy, Debug)]
pub struct Spot {
    pub lo: f64,
    pub hi: f64,
    pub max_count: usize,
    /// The smallest |gap| in the spot.
    pub gap: f64,
}

/// The zeros of f along a curve, critical points of f, and spots.
#[derive(Clone, Debug, Default)]
pub struct RefRoots {
    pub zeros: Vec<RefZero>,
    pub crits: Vec<f64>,
    pub spots: Vec<Spot>,
    /// Sign changes between samples the monotone-segment logic missed (should be 0).
    pub repaired: usize,
}

impl RefRoots {
    pub fn in_spot(&self, t: f64) -> Option<usize> {
        self.spots.iter().position(|s| t >= s.lo && t <= s.hi)
    }
    /// Zeros outside spots.
    pub fn firm(&self) -> impl Iterator<Item = &RefZero> {
        self.zeros.iter().filter(|z| z.spot.is_none())
    }
}

/// A scalar function along the curve: f, f' and the geometric gap used to
/// classify critical points (all from the jet).
pub struct ScalarFn<'a> {
    pub f: &'a dyn Fn(&Jet) -> f64,
    pub df: &'a dyn Fn(&Jet) -> f64,
    pub gap: &'a dyn Fn(&Jet) -> f64,
    /// Roundoff scale of f (its typical magnitude), for the allowance of
    /// ill-conditioned zeros.
    pub fscale: f64,
}

/// Critical points of f (zeros of f').
pub fn critical_points(path: &dyn RefPath, s: &Samples, df: &dyn Fn(&Jet) -> f64) -> Vec<f64> {
    let dv: Vec<f64> = s.jet.iter().map(df).collect();
    let m = s.t.len();
    let dff = |t: f64| df(&path.jet(t));
    let mut crits = Vec::new();
    for i in 0..m - 1 {
        if dv[i] == 0.0 {
            if i > 0 {
                crits.push(s.t[i]);
            }
        } else if dv[i] * dv[i + 1] < 0.0 {
            crits.push(bisect(&dff, s.t[i], s.t[i + 1]));
        }
    }
    // Two critical points hidden between two samples: a dip of |f'|.
    for i in 1..m - 1 {
        let (a, b, c) = (dv[i - 1], dv[i], dv[i + 1]);
        if a * b > 0.0 && b * c > 0.0 && b.abs() <= a.abs() && b.abs() <= c.abs() {
            let sg = b.signum();
            let g = |t: f64| sg * dff(t);
            let (tm, vm) = golden_min(&g, s.t[i - 1], s.t[i + 1]);
            if vm < 0.0 {
                crits.push(bisect(&dff, s.t[i - 1], tm));
                crits.push(bisect(&dff, tm, s.t[i + 1]));
            }
        }
    }
    crits.sort_by(|a, b| a.total_cmp(b));
    crits.dedup_by(|a, b| (*a - *b).abs() <= 1e-15);
    let (t0, t1) = path.domain();
    crits.retain(|&t| t > t0 && t < t1);
    crits
}

/// Every zero of f, its critical points and its spots (see the module doc).
pub fn roots(path: &dyn RefPath, s: &Samples, func: &ScalarFn, band: f64, tol: f64) -> RefRoots {
    let (t0, t1) = path.domain();
    let crits = critical_points(path, s, func.df);
    let ff = |t: f64| (func.f)(&path.jet(t));
    let mut bounds = vec![t0];
    bounds.extend(crits.iter().copied());
    for &b in &path.breakpoints() {
        if b > t0 && b < t1 {
            bounds.push(b);
        }
    }
    bounds.push(t1);
    bounds.sort_by(|a, b| a.total_cmp(b));
    bounds.dedup();
    let fb: Vec<f64> = bounds.iter().map(|&t| ff(t)).collect();
    let mut zeros: Vec<RefZero> = Vec::new();
    let mk = |t: f64, rising: bool, seg: [f64; 2]| RefZero { t, rising, seg, spot: None, allow: 0.0 };
    for i in 0..bounds.len() - 1 {
        let (a, b) = (bounds[i], bounds[i + 1]);
        let (fa, fbv) = (fb[i], fb[i + 1]);
        if fa == 0.0 {
            // An exact zero at a bound (a touching at a critical point lands in a spot).
            zeros.push(mk(a, fbv > 0.0, [a, b]));
        } else if fa * fbv < 0.0 {
            zeros.push(mk(bisect(&ff, a, b), fbv > 0.0, [a, b]));
        }
    }
    if fb[bounds.len() - 1] == 0.0 {
        let n = bounds.len();
        zeros.push(mk(t1, fb[n - 2] < 0.0, [bounds[n - 2], t1]));
    }
    // Safety net: every sign change between samples has a zero.
    let fv: Vec<f64> = s.jet.iter().map(func.f).collect();
    let mut repaired = 0;
    for i in 0..fv.len() - 1 {
        if fv[i] * fv[i + 1] < 0.0 {
            let (a, b) = (s.t[i], s.t[i + 1]);
            if !zeros.iter().any(|z| z.t >= a && z.t <= b) {
                repaired += 1;
                let seg_i = bounds.partition_point(|&x| x <= a).max(1) - 1;
                let seg = [bounds[seg_i], bounds[(seg_i + 1).min(bounds.len() - 1)]];
                zeros.push(mk(bisect(&ff, a, b), fv[i + 1] > 0.0, seg));
            }
        }
    }
    zeros.sort_by(|a, b| a.t.total_cmp(&b.t));
    zeros.dedup_by(|a, b| (a.t - b.t).abs() <= 1e-15);

    // Spots: critical points and ends where the gap is within the band.
    let gap = |t: f64| (func.gap)(&path.jet(t));
    let mut cand: Vec<(usize, f64)> = Vec::new();
    for (j, &t) in bounds.iter().enumerate() {
        let is_crit = crits.contains(&t);
        let is_end = t == t0 || t == t1;
        if (is_crit || is_end) && gap(t).abs() <= band {
            cand.push((j, gap(t).abs()));
        }
    }
    let mut spots: Vec<Spot> = Vec::new();
    for (j, g0) in cand {
        let t = bounds[j];
        let lb = if j > 0 { bounds[j - 1] } else { t };
        let rb = if j + 1 < bounds.len() { bounds[j + 1] } else { t };
        let within = |x: f64| gap(x).abs() <= 2.0 * band;
        let edge = |from: f64, to: f64| -> f64 {
            // `to` is inside, `from` maybe not: the last inside point.
            if within(from) {
                return from;
            }
            let (mut out, mut inn) = (from, to);
            for _ in 0..100 {
                let m = 0.5 * (out + inn);
                if m == out || m == inn {
                    break;
                }
                if within(m) {
                    inn = m;
                } else {
                    out = m;
                }
            }
            inn
        };
        let lo = if lb < t { edge(lb, t) } else { t };
        let hi = if rb > t { edge(rb, t) } else { t };
        let ncrit = usize::from(crits.contains(&t));
        match spots.last_mut() {
            Some(last) if lo <= last.hi => {
                last.hi = last.hi.max(hi);
                last.max_count += ncrit;
                last.gap = last.gap.min(g0);
            }
            _ => spots.push(Spot { lo, hi, max_count: 1 + ncrit.max(1), gap: g0 }),
        }
    }
    // Allowances and spot membership.
    for z in &mut zeros {
        z.spot = spots.iter().position(|s| z.t >= s.lo && z.t <= s.hi);
        let j = path.jet(z.t);
        let dfz = (func.df)(&j).abs();
        let speed = norm(&j.d1);
        let cond = if dfz > 0.0 { 1e3 * EPS * func.fscale / dfz * speed } else { f64::INFINITY };
        z.allow = 2.0 * tol + cond;
    }
    RefRoots { zeros, crits, spots, repaired }
}

/// The result of matching reported parameters to reference zeros.
#[derive(Clone, Debug, Default)]
pub struct Matching {
    /// Reference zeros (outside spots) with no reported point.
    pub missed: Vec<f64>,
    /// Reported points matching nothing.
    pub extra: Vec<f64>,
    /// Reported points matching a zero already matched.
    pub dup: Vec<f64>,
    /// (reported, reference, distance, allowed) for a point in the right
    /// monotone segment but too far from the zero.
    pub off: Vec<(f64, f64, f64, f64)>,
    /// Spots with more points than accepted: (lo, hi, count, max).
    pub spot_over: Vec<(f64, f64, usize, usize)>,
    /// Index into the kernel list -> matched reference zero index.
    pub pairs: Vec<(usize, usize)>,
}

impl Matching {
    pub fn ok(&self) -> bool {
        self.missed.is_empty() && self.extra.is_empty() && self.dup.is_empty() && self.off.is_empty() && self.spot_over.is_empty()
    }
}

/// Matches reported parameters one to one to the reference zeros outside
/// spots; points in spots are counted against the spot's limit.
pub fn match_params(path: &dyn RefPath, reported: &[f64], rr: &RefRoots) -> Matching {
    let mut m = Matching::default();
    let mut used = vec![false; rr.zeros.len()];
    let mut spot_count = vec![0usize; rr.spots.len()];
    for (ki, &t) in reported.iter().enumerate() {
        if let Some(s) = rr.in_spot(t) {
            spot_count[s] += 1;
            continue;
        }
        let p = path.eval(t);
        // Zeros in the same monotone segment (at most one, up to segment ends).
        let mut best: Option<(usize, f64)> = None;
        for (zi, z) in rr.zeros.iter().enumerate() {
            if z.spot.is_some() {
                continue;
            }
            let d = dist(&p, &path.eval(z.t));
            let in_seg = t >= z.seg[0] && t <= z.seg[1];
            if (in_seg || d <= z.allow) && best.is_none_or(|(_, bd)| d < bd) {
                best = Some((zi, d));
            }
        }
        match best {
            Some((zi, d)) if d <= rr.zeros[zi].allow => {
                if used[zi] {
                    m.dup.push(t);
                } else {
                    used[zi] = true;
                    m.pairs.push((ki, zi));
                }
            }
            Some((zi, d)) => m.off.push((t, rr.zeros[zi].t, d, rr.zeros[zi].allow)),
            None => m.extra.push(t),
        }
    }
    for (zi, z) in rr.zeros.iter().enumerate() {
        if z.spot.is_none() && !used[zi] && !m.off.iter().any(|o| o.1 == z.t) {
            m.missed.push(z.t);
        }
    }
    for (s, &c) in spot_count.iter().enumerate() {
        if c > rr.spots[s].max_count {
            m.spot_over.push((rr.spots[s].lo, rr.spots[s].hi, c, rr.spots[s].max_count));
        }
    }
    m
}

// ---------------------------------------------------------------------------
// References for each query.

/// Near-tangent band: 1e-7 × size (the workloads README's rule).
pub fn band_of(size: f64) -> f64 {
    1e-7 * size
}

/// Stationary points of |P - q| (zeros of g = P'·(P - q)), classified:
/// `rising` means g goes from - to +, a local minimum of the distance.
pub fn point_stationary(path: &dyn RefPath, s: &Samples, q: &V3, band: f64, tol: f64) -> RefRoots {
    let fscale = s.jet.iter().map(|j| norm(&j.d1) * (norm(&sub(&j.p, q)) + norm(&j.p) + norm(q))).fold(0.0, f64::max);
    let f = |j: &Jet| dot(&j.d1, &sub(&j.p, q));
    let df = |j: &Jet| dot(&j.d2, &sub(&j.p, q)) + dot(&j.d1, &j.d1);
    let gap = |j: &Jet| {
        let sp = norm(&j.d1);
        if sp > 0.0 {
            dot(&j.d1, &sub(&j.p, q)) / sp
        } else {
            0.0
        }
    };
    roots(path, s, &ScalarFn { f: &f, df: &df, gap: &gap, fscale }, band, tol)
}

/// Global min and max of |P - q|: ((dmin, tmin), (dmax, tmax)), over the
/// break points, every stationary point and golden-polished sample minima.
pub fn point_min_max(path: &dyn RefPath, s: &Samples, st: &RefRoots, q: &V3) -> ((f64, f64), (f64, f64)) {
    let d = |t: f64| dist(&path.eval(t), q);
    let mut cands: Vec<f64> = path.breakpoints();
    cands.extend(st.zeros.iter().map(|z| z.t));
    cands.extend(st.crits.iter().copied());
    // Safety: polish every sampled local minimum / maximum too.
    let dv: Vec<f64> = s.jet.iter().map(|j| dist(&j.p, q)).collect();
    for i in 1..dv.len() - 1 {
        if dv[i] <= dv[i - 1] && dv[i] <= dv[i + 1] {
            cands.push(golden_min(&d, s.t[i - 1], s.t[i + 1]).0);
        }
        if dv[i] >= dv[i - 1] && dv[i] >= dv[i + 1] {
            let neg = |t: f64| -d(t);
            cands.push(golden_min(&neg, s.t[i - 1], s.t[i + 1]).0);
        }
    }
    let mut mn = (f64::INFINITY, 0.0);
    let mut mx = (f64::NEG_INFINITY, 0.0);
    for t in cands {
        let v = d(t);
        if v < mn.0 {
            mn = (v, t);
        }
        if v > mx.0 {
            mx = (v, t);
        }
    }
    (mn, mx)
}

/// Crossings of the sphere boundary: zeros of e = |P - c|² - R²
/// (`rising`: leaving the ball).
pub fn sphere_crossings(path: &dyn RefPath, s: &Samples, c: &V3, r: f64, band: f64, tol: f64) -> RefRoots {
    let fscale = s.jet.iter().map(|j| dot(&sub(&j.p, c), &sub(&j.p, c)) + r * r + dot(&j.p, &j.p) + dot(c, c)).fold(0.0, f64::max);
    let f = |j: &Jet| dot(&sub(&j.p, c), &sub(&j.p, c)) - r * r;
    let df = |j: &Jet| 2.0 * dot(&j.d1, &sub(&j.p, c));
    let gap = |j: &Jet| dist(&j.p, c) - r;
    roots(path, s, &ScalarFn { f: &f, df: &df, gap: &gap, fscale }, band, tol)
}

/// Zeros of the signed distance n̂·(P - o) (a plane in 3D, a line in 2D).
pub fn flat_crossings(path: &dyn RefPath, s: &Samples, n: &V3, o: &V3, band: f64, tol: f64) -> RefRoots {
    let n = unit(n);
    let fscale = s.jet.iter().map(|j| norm(&j.p) + norm(o)).fold(0.0, f64::max);
    let f = move |j: &Jet| dot(&n, &sub(&j.p, o));
    let df = move |j: &Jet| dot(&n, &j.d1);
    roots(path, s, &ScalarFn { f: &f, df: &df, gap: &f, fscale }, band, tol)
}

/// min over the curve of |n̂·(P - o)| (0 when it crosses), and where.
pub fn flat_distance(path: &dyn RefPath, rr: &RefRoots, n: &V3, o: &V3) -> (f64, f64) {
    let n = unit(n);
    if let Some(z) = rr.zeros.first() {
        return (0.0, z.t);
    }
    let mut best = (f64::INFINITY, 0.0);
    for t in path.breakpoints().into_iter().chain(rr.crits.iter().copied()) {
        let v = dot(&n, &sub(&path.eval(t), o)).abs();
        if v < best.0 {
            best = (v, t);
        }
    }
    best
}

/// Squared distance to a line (origin o, direction u), any dimension.
pub fn line_sq(j: &Jet, o: &V3, u: &V3) -> f64 {
    let y = sub(&j.p, o);
    let a = dot(u, &y);
    (dot(&y, &y) - a * a).max(0.0)
}

/// min over the curve of the distance to an infinite line, and where
/// (critical points of the squared distance and the break points).
pub fn line_distance(path: &dyn RefPath, s: &Samples, o: &V3, dir: &V3) -> (f64, f64) {
    let u = unit(dir);
    let df = move |j: &Jet| {
        let y = sub(&j.p, o);
        2.0 * (dot(&j.d1, &y) - dot(&u, &j.d1) * dot(&u, &y))
    };
    let crits = critical_points(path, s, &df);
    let mut best = (f64::INFINITY, 0.0);
    let mut consider = |t: f64| {
        let v = line_sq(&path.jet(t), o, &u).sqrt();
        if v < best.0 {
            best = (v, t);
        }
    };
    for t in path.breakpoints().into_iter().chain(crits) {
        consider(t);
    }
    // Safety: golden polish of sampled local minima.
    let lv: Vec<f64> = s.jet.iter().map(|j| line_sq(j, o, &u)).collect();
    for i in 1..lv.len() - 1 {
        if lv[i] <= lv[i - 1] && lv[i] <= lv[i + 1] {
            let f = |t: f64| line_sq(&path.jet(t), o, &u);
            consider(golden_min(&f, s.t[i - 1], s.t[i + 1]).0);
        }
    }
    best
}

/// Closest point of segment [a, b] to x.
pub fn closest_on_segment(a: &V3, b: &V3, x: &V3) -> V3 {
    let d = sub(b, a);
    let s = (dot(&sub(x, a), &d) / dot(&d, &d)).clamp(0.0, 1.0);
    axpy(a, s, &d)
}

/// min over the curve of the distance to segment [a, b].
///
/// The minimum is at a curve end, at a critical point of the distance to the
/// segment's line whose foot is inside the segment, or at the closest point
/// of the curve to one of the segment's ends: all three are evaluated.
pub fn segment_distance(path: &dyn RefPath, s: &Samples, a: &V3, b: &V3, band: f64, tol: f64) -> f64 {
    let u = unit(&sub(b, a));
    let df = move |j: &Jet| {
        let y = sub(&j.p, a);
        2.0 * (dot(&j.d1, &y) - dot(&u, &j.d1) * dot(&u, &y))
    };
    let seg = |t: f64| {
        let p = path.eval(t);
        dist(&p, &closest_on_segment(a, b, &p))
    };
    let mut best = f64::INFINITY;
    for t in path.breakpoints().into_iter().chain(critical_points(path, s, &df)) {
        best = best.min(seg(t));
    }
    for e in [a, b] {
        let st = point_stationary(path, s, e, band, tol);
        let ((d, _), _) = point_min_max(path, s, &st, e);
        best = best.min(d);
    }
    // Safety: golden polish of sampled local minima of the segment distance.
    let hv: Vec<f64> = s.jet.iter().map(|j| dist(&j.p, &closest_on_segment(a, b, &j.p))).collect();
    for i in 1..hv.len() - 1 {
        if hv[i] <= hv[i - 1] && hv[i] <= hv[i + 1] {
            best = best.min(golden_min(&seg, s.t[i - 1], s.t[i + 1]).1);
        }
    }
    best
}

// ---------------------------------------------------------------------------
// Random inputs.

/// log-uniform in [lo, hi].
pub fn log_uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    (rng.gen_range(lo.ln()..hi.ln())).exp()
}

pub fn random_unit(rng: &mut ChaCha8Rng, dim: usize) -> V3 {
    loop {
        let v = [rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), if dim == 3 { rng.gen_range(-1.0..1.0) } else { 0.0 }];
        let n = norm(&v);
        if n > 0.1 && n <= 1.0 {
            return scale(&v, 1.0 / n);
        }
    }
}

/// A random rational curve: degree 1..=15, 2D or 3D, control points in a
/// random box, weights all 1 (1 in 6), in [0.5, 2] (1 in 6) or log-uniform
/// in [1e-3, 1e3].
pub fn random_curve(rng: &mut ChaCha8Rng) -> RefBezier {
    let degree = rng.gen_range(1..=15usize);
    let dim = if rng.gen_bool(0.5) { 2 } else { 3 };
    random_curve_with(rng, degree, dim)
}

pub fn random_curve_with(rng: &mut ChaCha8Rng, degree: usize, dim: usize) -> RefBezier {
    let sc = log_uniform(rng, 0.1, 10.0);
    let off = [rng.gen_range(-5.0..5.0), rng.gen_range(-5.0..5.0), if dim == 3 { rng.gen_range(-5.0..5.0) } else { 0.0 }];
    let pts: Vec<V3> = (0..=degree)
        .map(|_| {
            let v = [rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), if dim == 3 { rng.gen_range(-1.0..1.0) } else { 0.0 }];
            axpy(&off, sc, &v)
        })
        .collect();
    let mode = rng.gen_range(0..6);
    let w: Vec<f64> = (0..=degree)
        .map(|_| match mode {
            0 => 1.0,
            1 => rng.gen_range(0.5..2.0),
            _ => log_uniform(rng, 1e-3, 1e3),
        })
        .collect();
    RefBezier::new(&pts, &w, dim)
}

/// A short description to reproduce a case.
pub fn describe(c: &RefBezier) -> String {
    format!("degree {} dim {} points {:?} weights {:?}", c.degree(), c.dim, c.pts, c.w)
}
