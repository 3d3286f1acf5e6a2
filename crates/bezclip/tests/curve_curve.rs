//! Curve-curve intersection and distance against independent references:
//! closed forms (circles as rational arcs, a parabola against lines), dense
//! adaptive sampling with Newton polishing written here (own homogeneous
//! de Casteljau and hodograph, own Newton / Gauss-Newton; nothing from the
//! crate but the kernels under test and the curve constructors), and the
//! dhermes/bezier functional cases in fixtures/curve_curve_intersections.json.
//!
//! Random suites take CC_SEED / CC_CASES from the environment to run other
//! seeds or more cases.

use bezclip::curve::{Curve, RationalBezierCurve};
use bezclip::query::distance::distance_curve_curve::distance_curve_curve;
use bezclip::query::intersection::intersection_curve_curve::intersection_curve_curve;
use bezclip::query::{IntersectResult, QueryOptions, QueryStats};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

mod support;
use support::{dot, sub};

type V3 = [f64; 3];

// ---------------------------------------------------------------------------
// Independent geometry: a rational Bézier curve evaluated here.

#[derive(Clone, Debug)]
struct Rb {
    pts: Vec<V3>,
    w: Vec<f64>,
    dim: usize,
}

impl Rb {
    fn new(pts: &[V3], w: Option<&[f64]>, dim: usize) -> Rb {
        let w = w.map(|w| w.to_vec()).unwrap_or_else(|| vec![1.0; pts.len()]);
        Rb { pts: pts.to_vec(), w, dim }
    }

    fn curve(&self) -> Curve {
        Curve::from_bezier(RationalBezierCurve::new(&self.pts, Some(&self.w), self.dim))
    }

    /// Homogeneous de Casteljau.
    fn eval(&self, t: f64) -> V3 {
        let mut h: Vec<[f64; 4]> = self.pts.iter().zip(&self.w).map(|(p, &w)| [p[0] * w, p[1] * w, p[2] * w, w]).collect();
        let n = h.len();
        for r in 1..n {
            for k in 0..n - r {
                for c in 0..4 {
                    h[k][c] = (1.0 - t) * h[k][c] + t * h[k + 1][c];
                }
            }
        }
        [h[0][0] / h[0][3], h[0][1] / h[0][3], h[0][2] / h[0][3]]
    }

    /// P' = (X'W - XW')/W², X' and W' from the homogeneous hodograph points
    /// n·(h_{k+1} - h_k) evaluated by de Casteljau.
    fn deriv(&self, t: f64) -> V3 {
        let h: Vec<[f64; 4]> = self.pts.iter().zip(&self.w).map(|(p, &w)| [p[0] * w, p[1] * w, p[2] * w, w]).collect();
        let n = h.len() - 1;
        if n == 0 {
            return [0.0; 3];
        }
        let casteljau = |mut q: Vec<[f64; 4]>| {
            let m = q.len();
            for r in 1..m {
                for k in 0..m - r {
                    for c in 0..4 {
                        q[k][c] = (1.0 - t) * q[k][c] + t * q[k + 1][c];
                    }
                }
            }
            q[0]
        };
        let d: Vec<[f64; 4]> = (0..n).map(|k| std::array::from_fn(|c| n as f64 * (h[k + 1][c] - h[k][c]))).collect();
        let (x, dx) = (casteljau(h), casteljau(d));
        let w2 = x[3] * x[3];
        [(dx[0] * x[3] - x[0] * dx[3]) / w2, (dx[1] * x[3] - x[1] * dx[3]) / w2, (dx[2] * x[3] - x[2] * dx[3]) / w2]
    }

    /// Adaptive polyline: parameters where chords are short and flat.
    fn polyline(&self, max_len: f64) -> Vec<f64> {
        let mut ts = vec![0.0];
        self.refine(0.0, 1.0, max_len, 0, &mut ts);
        ts
    }

    fn refine(&self, t0: f64, t1: f64, max_len: f64, depth: usize, out: &mut Vec<f64>) {
        let (p0, p1) = (self.eval(t0), self.eval(t1));
        let tm = 0.5 * (t0 + t1);
        let pm = self.eval(tm);
        let mid = [(p0[0] + p1[0]) / 2.0, (p0[1] + p1[1]) / 2.0, (p0[2] + p1[2]) / 2.0];
        let ok = depth >= 6 && dist(&p0, &p1) <= max_len && dist(&pm, &mid) <= 0.02 * max_len;
        if ok || depth >= 26 {
            out.push(t1);
            return;
        }
        self.refine(t0, tm, max_len, depth + 1, out);
        self.refine(tm, t1, max_len, depth + 1, out);
    }

    fn bbox_diag(&self) -> f64 {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in &self.pts {
            for c in 0..3 {
                lo[c] = lo[c].min(p[c]);
                hi[c] = hi[c].max(p[c]);
            }
        }
        dist(&lo, &hi)
    }
}

fn dist(a: &V3, b: &V3) -> f64 {
    dot(&sub(a, b), &sub(a, b)).sqrt()
}
fn cross_norm(a: &V3, b: &V3) -> f64 {
    let c = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    dot(&c, &c).sqrt()
}
fn sine(a: &Rb, b: &Rb, s: f64, t: f64) -> f64 {
    let (da, db) = (a.deriv(s), b.deriv(t));
    cross_norm(&da, &db) / (dot(&da, &da).sqrt() * dot(&db, &db).sqrt())
}

/// Newton on A(s) - B(t) = 0 in 2D.
fn newton_crossing(a: &Rb, b: &Rb, mut s: f64, mut t: f64) -> Option<(f64, f64)> {
    for _ in 0..60 {
        let r = sub(&a.eval(s), &b.eval(t));
        let (da, db) = (a.deriv(s), b.deriv(t));
        // [da, -db] [ds, dt]^T = -r
        let det = da[0] * (-db[1]) - (-db[0]) * da[1];
        if det == 0.0 {
            return None;
        }
        let ds = (-r[0] * (-db[1]) + db[0] * -r[1]) / det;
        let dt = (da[0] * -r[1] - da[1] * -r[0]) / det;
        s += ds;
        t += dt;
        if !(-0.01..=1.01).contains(&s) || !(-0.01..=1.01).contains(&t) {
            return None;
        }
        if ds.abs() < 1e-15 && dt.abs() < 1e-15 {
            break;
        }
    }
    let (s, t) = (s.clamp(0.0, 1.0), t.clamp(0.0, 1.0));
    (dist(&a.eval(s), &b.eval(t)) < 1e-11).then_some((s, t))
}

/// Whether a really crosses b at (s, t) (2D): the signed distance of A(s ± h)
/// to b (own projection) changes sign. Used to vouch for grazing crossings
/// the polyline sampler misses.
fn crosses(a: &Rb, b: &Rb, s: f64, t: f64) -> bool {
    let side = |s: f64| {
        let p = a.eval(s);
        let mut u = t;
        for _ in 0..60 {
            let r = sub(&b.eval(u), &p);
            let d = b.deriv(u);
            u = (u - dot(&r, &d) / dot(&d, &d)).clamp(0.0, 1.0);
        }
        let d = b.deriv(u);
        let r = sub(&p, &b.eval(u));
        d[0] * r[1] - d[1] * r[0]
    };
    let h = 1e-3;
    (s - h < 0.0 || s + h > 1.0) || side(s - h) * side(s + h) < 0.0
}

/// Whether A on [s1, s2] stays within tol of b (own projection, from t near
/// the contact): two places that are one contact within tolerance.
fn same_contact(a: &Rb, b: &Rb, s1: f64, s2: f64, t: f64, tol: f64) -> bool {
    let mut u = t;
    (0..=64).all(|k| {
        let s = s1 + (s2 - s1) * k as f64 / 64.0;
        let p = a.eval(s);
        u = foot_param(b, &p, u);
        dist(&p, &b.eval(u)) <= tol
    })
}

/// Compares reported points with reference crossings: every reference point
/// found (within 1e-8 in both parameters, not tangent); a reported point the
/// reference lacks must be a crossing verified here (on both curves, checked
/// by the caller, and a sign change of the signed distance across it: the
/// sampler misses grazing crossings and ones where weights make a parameter
/// crawl) or lie in `allowed`. Returns (ok, extra verified points).
fn compare_with_reference(
    a: &Rb,
    b: &Rb,
    got: &[(f64, f64, bool)],
    reference: &[(f64, f64)],
    allowed: impl Fn(f64, f64) -> bool,
) -> (bool, usize) {
    let found_all = reference.iter().all(|&(s, t)| got.iter().any(|&(u, v, tan)| (u - s).abs() < 1e-8 && (v - t).abs() < 1e-8 && !tan));
    let mut extra = 0;
    for &(u, v, tan) in got {
        if reference.iter().any(|&(s, t)| (u - s).abs() < 1e-8 && (v - t).abs() < 1e-8) || allowed(u, v) {
            continue;
        }
        if tan || !crosses(a, b, u, v) {
            return (false, extra);
        }
        extra += 1;
    }
    (found_all, extra)
}

fn seg_cross(p: &V3, q: &V3, r: &V3, u: &V3) -> Option<(f64, f64)> {
    let d1 = sub(q, p);
    let d2 = sub(u, r);
    let den = d1[0] * d2[1] - d1[1] * d2[0];
    if den == 0.0 {
        return None;
    }
    let w = sub(r, p);
    let x = (w[0] * d2[1] - w[1] * d2[0]) / den;
    let y = (w[0] * d1[1] - w[1] * d1[0]) / den;
    let e = 1e-9;
    ((-e..=1.0 + e).contains(&x) && (-e..=1.0 + e).contains(&y)).then_some((x, y))
}

/// Reference crossings of two 2D curves: polyline crossings polished by Newton.
fn reference_crossings(a: &Rb, b: &Rb) -> Vec<(f64, f64)> {
    let la = a.bbox_diag().max(b.bbox_diag());
    let (ta, tb) = (a.polyline(la / 400.0), b.polyline(la / 400.0));
    let (pa, pb): (Vec<V3>, Vec<V3>) = (ta.iter().map(|&t| a.eval(t)).collect(), tb.iter().map(|&t| b.eval(t)).collect());
    let mut out: Vec<(f64, f64)> = Vec::new();
    for i in 0..pa.len() - 1 {
        for j in 0..pb.len() - 1 {
            // Cheap box reject.
            let (x0, x1) = (pa[i][0].min(pa[i + 1][0]), pa[i][0].max(pa[i + 1][0]));
            let (y0, y1) = (pa[i][1].min(pa[i + 1][1]), pa[i][1].max(pa[i + 1][1]));
            if pb[j][0].max(pb[j + 1][0]) < x0
                || pb[j][0].min(pb[j + 1][0]) > x1
                || pb[j][1].max(pb[j + 1][1]) < y0
                || pb[j][1].min(pb[j + 1][1]) > y1
            {
                continue;
            }
            if let Some((x, y)) = seg_cross(&pa[i], &pa[i + 1], &pb[j], &pb[j + 1]) {
                let s0 = ta[i] + x * (ta[i + 1] - ta[i]);
                let t0 = tb[j] + y * (tb[j + 1] - tb[j]);
                if let Some((s, t)) = newton_crossing(a, b, s0, t0) {
                    if !out.iter().any(|&(u, v)| (u - s).abs() < 1e-9 && (v - t).abs() < 1e-9) {
                        out.push((s, t));
                    }
                }
            }
        }
    }
    out.sort_by(|x, y| x.0.total_cmp(&y.0));
    out
}

/// Reference minimum distance: sampled closest segments, then projected
/// Gauss-Newton from the best candidates, and end points against the
/// other polyline, polished in one variable.
fn reference_distance(a: &Rb, b: &Rb) -> f64 {
    let la = a.bbox_diag().max(b.bbox_diag());
    let (ta, tb) = (a.polyline(la / 300.0), b.polyline(la / 300.0));
    let (pa, pb): (Vec<V3>, Vec<V3>) = (ta.iter().map(|&t| a.eval(t)).collect(), tb.iter().map(|&t| b.eval(t)).collect());
    let mut cands: Vec<(f64, f64, f64)> = Vec::new();
    for i in 0..pa.len() {
        for j in 0..pb.len() {
            cands.push((dist(&pa[i], &pb[j]), ta[i], tb[j]));
        }
    }
    cands.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut best = cands[0].0;
    let mut tried: Vec<(f64, f64)> = Vec::new();
    for &(_, s0, t0) in cands.iter() {
        if tried.len() >= 40 {
            break;
        }
        if tried.iter().any(|&(u, v)| (u - s0).abs() < 0.005 && (v - t0).abs() < 0.005) {
            continue;
        }
        tried.push((s0, t0));
        // Alternating foot points (monotone, robust at the edges), then damped Gauss-Newton.
        let (mut s, mut t) = (s0, t0);
        for _ in 0..40 {
            t = foot_param(b, &a.eval(s), t);
            s = foot_param(a, &b.eval(t), s);
        }
        best = best.min(dist(&a.eval(s), &b.eval(t))).min(polish_distance(a, b, s, t)).min(polish_distance(a, b, s0, t0));
    }
    // End points against the other curve.
    for (p, other, ts) in [(a.eval(0.0), b, &tb), (a.eval(1.0), b, &tb), (b.eval(0.0), a, &ta), (b.eval(1.0), a, &ta)] {
        let (mut k, mut dk) = (0, f64::INFINITY);
        for (i, &t) in ts.iter().enumerate() {
            let d = dist(&p, &other.eval(t));
            if d < dk {
                dk = d;
                k = i;
            }
        }
        best = best.min(polish_point(other, &p, ts[k]));
    }
    best
}

/// The foot parameter of p on c near t (damped Newton, kept in [0, 1]).
fn foot_param(c: &Rb, p: &V3, mut t: f64) -> f64 {
    let mut d = dist(p, &c.eval(t));
    for _ in 0..100 {
        let r = sub(&c.eval(t), p);
        let dc = c.deriv(t);
        let mut step = -dot(&r, &dc) / dot(&dc, &dc);
        let mut moved = false;
        for _ in 0..40 {
            let tn = (t + step).clamp(0.0, 1.0);
            let dn = dist(p, &c.eval(tn));
            if dn < d {
                t = tn;
                d = dn;
                moved = true;
                break;
            }
            step *= 0.5;
        }
        if !moved {
            break;
        }
    }
    t
}

fn polish_point(c: &Rb, p: &V3, mut t: f64) -> f64 {
    let mut d = dist(p, &c.eval(t));
    for _ in 0..100 {
        let r = sub(&c.eval(t), p);
        let dc = c.deriv(t);
        let mut step = -dot(&r, &dc) / dot(&dc, &dc);
        let mut moved = false;
        for _ in 0..40 {
            let tn = (t + step).clamp(0.0, 1.0);
            let dn = dist(p, &c.eval(tn));
            if dn < d {
                t = tn;
                d = dn;
                moved = true;
                break;
            }
            step *= 0.5;
        }
        if !moved {
            break;
        }
    }
    d
}

fn polish_distance(a: &Rb, b: &Rb, mut s: f64, mut t: f64) -> f64 {
    let mut d = dist(&a.eval(s), &b.eval(t));
    let mut mu = 1e-6;
    for _ in 0..300 {
        let r = sub(&a.eval(s), &b.eval(t));
        let (da, db) = (a.deriv(s), b.deriv(t));
        let (a11, a12, a22) = (dot(&da, &da), -dot(&da, &db), dot(&db, &db));
        let (g1, g2) = (dot(&da, &r), -dot(&db, &r));
        let mut moved = false;
        while mu < 1e12 {
            let (b11, b22) = (a11 * (1.0 + mu), a22 * (1.0 + mu));
            let det = b11 * b22 - a12 * a12;
            let ds = (-g1 * b22 + g2 * a12) / det;
            let dt = (-g2 * b11 + g1 * a12) / det;
            let (sn, tn) = ((s + ds).clamp(0.0, 1.0), (t + dt).clamp(0.0, 1.0));
            let dn = dist(&a.eval(sn), &b.eval(tn));
            if dn < d {
                s = sn;
                t = tn;
                d = dn;
                mu = (mu * 0.1).max(1e-12);
                moved = true;
                break;
            }
            mu *= 10.0;
        }
        if !moved {
            break;
        }
    }
    d
}

/// Seed and case count of a random suite (CC_SEED, CC_CASES override them).
fn suite(seed: u64, cases: usize) -> (ChaCha8Rng, usize) {
    let seed = std::env::var("CC_SEED").ok().and_then(|v| v.parse().ok()).unwrap_or(seed);
    let cases = std::env::var("CC_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(cases);
    (ChaCha8Rng::seed_from_u64(seed), cases)
}

fn random_curve(rng: &mut ChaCha8Rng, dim: usize) -> Rb {
    let deg = rng.gen_range(1..=6);
    let pts: Vec<V3> = (0..=deg)
        .map(|_| [rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), if dim == 3 { rng.gen_range(-1.0..1.0) } else { 0.0 }])
        .collect();
    let w: Vec<f64> = (0..=deg).map(|_| 10f64.powf(rng.gen_range(-2.0..2.0))).collect();
    Rb::new(&pts, Some(&w), dim)
}

fn intersect(a: &Rb, b: &Rb, tol: f64) -> (IntersectResult, QueryStats) {
    let mut st = QueryStats::default();
    let r = intersection_curve_curve(&a.curve(), &b.curve(), &QueryOptions::with_tolerance(tol), &mut st).expect("intersection");
    (r, st)
}

fn params(r: &IntersectResult) -> Vec<(f64, f64, bool)> {
    r.points.iter().map(|p| (p.param[0], p.param_b.as_ref().expect("param_b")[0], p.tangent.expect("tangent flag"))).collect()
}

/// Every reported point is on both curves (independent evaluation).
fn assert_points_on_both(a: &Rb, b: &Rb, r: &IntersectResult, tol: f64) {
    for p in &r.points {
        let (s, t) = (p.param[0], p.param_b.as_ref().unwrap()[0]);
        let g = dist(&a.eval(s), &b.eval(t));
        assert!(g <= tol * 1.01, "reported point (s {s}, t {t}) is {g} apart (tol {tol})");
        assert!(dist(&a.eval(s), &p.point) <= tol, "point field is not A(param)");
    }
    for w in r.points.windows(2) {
        assert!(w[0].param[0] <= w[1].param[0], "points not sorted by param");
    }
}

fn pt2(x: f64, y: f64) -> V3 {
    [x, y, 0.0]
}

// ---------------------------------------------------------------------------
// Closed forms.

/// The parabola y = x², x = 2t - 1 on t in [0, 1].
fn parabola() -> Rb {
    Rb::new(&[pt2(-1.0, 1.0), pt2(0.0, -1.0), pt2(1.0, 1.0)], None, 2)
}

fn horizontal(c: f64) -> Rb {
    Rb::new(&[pt2(-2.0, c), pt2(2.0, c)], None, 2)
}

#[test]
fn line_crosses_parabola_twice() {
    let (a, tol) = (parabola(), 1e-9);
    for c in [0.25, 1e-2, 1e-4, 1e-6, 1e-8] {
        let (r, st) = intersect(&a, &horizontal(c), tol);
        let p = params(&r);
        assert_eq!(p.len(), 2, "c = {c}: {p:?}");
        let x = c.sqrt();
        for (k, xs) in [-x, x].into_iter().enumerate() {
            let (s, t, tan) = p[k];
            // Two crossings 2√c apart: the parameter is ill-conditioned by 1/√c.
            let ptol = 1e-12 / x;
            assert!((s - (xs + 1.0) / 2.0).abs() <= ptol, "c = {c}: s {s}");
            assert!((t - (xs + 2.0) / 4.0).abs() <= ptol, "c = {c}: t {t}");
            assert!(!tan, "c = {c}: a crossing flagged tangent");
        }
        assert_points_on_both(&a, &horizontal(c), &r, tol);
        println!("parabola vs y = {c:e}: 2 crossings, {} subdivisions, {} clips", st.subdivisions, st.clips);
    }
}

#[test]
fn line_touching_parabola_is_one_tangent_point() {
    let (a, tol) = (parabola(), 1e-9);
    // Exactly tangent, tangent within tolerance from above (two crossings
    // 2e-6 apart, never more than 1e-12 apart between) and from below.
    for c in [0.0, 1e-12, -1e-12] {
        let (r, st) = intersect(&a, &horizontal(c), tol);
        let p = params(&r);
        assert_eq!(p.len(), 1, "c = {c}: {p:?}");
        let (s, t, tan) = p[0];
        assert!(tan, "c = {c}: not flagged tangent");
        assert!((s - 0.5).abs() <= 1e-6 && (t - 0.5).abs() <= 1e-6, "c = {c}: ({s}, {t})");
        assert_points_on_both(&a, &horizontal(c), &r, tol);
        println!("parabola touching y = {c:e}: {} subdivisions, {} clips", st.subdivisions, st.clips);
    }
    // Clearly apart: nothing.
    let (r, _) = intersect(&a, &horizontal(-1e-6), tol);
    assert!(r.points.is_empty() && !r.intersects, "{:?}", params(&r));
}

/// A rational quadratic arc of the circle (center, radius) from angle a0 to a1
/// (span below π).
fn arc(center: V3, radius: f64, a0: f64, a1: f64) -> Rb {
    let h = 0.5 * (a1 - a0);
    let m = a0 + h;
    let p = |ang: f64, r: f64| pt2(center[0] + r * ang.cos(), center[1] + r * ang.sin());
    Rb::new(&[p(a0, radius), p(m, radius / h.cos()), p(a1, radius)], Some(&[1.0, h.cos(), 1.0]), 2)
}

/// Parameter on an arc of the point at angle `ang`, by bisection on the angle
/// of the arc's own points (monotone along the arc).
fn arc_param(c: &Rb, center: V3, ang: f64) -> f64 {
    let angle = |t: f64| {
        let p = c.eval(t);
        (p[1] - center[1]).atan2(p[0] - center[0])
    };
    let unwrap = |x: f64, around: f64| {
        let mut y = x;
        while y - around > std::f64::consts::PI {
            y -= 2.0 * std::f64::consts::PI;
        }
        while around - y > std::f64::consts::PI {
            y += 2.0 * std::f64::consts::PI;
        }
        y
    };
    let (a0, a1) = (angle(0.0), unwrap(angle(1.0), angle(0.0)));
    let target = unwrap(ang, 0.5 * (a0 + a1));
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        let am = unwrap(angle(mid), a0);
        if (am < target) == (a0 < a1) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn two_circles_cross_where_the_closed_form_says() {
    let tol = 1e-9;
    let (r1, r2, d): (f64, f64, f64) = (1.0, 0.8, 1.3);
    let x = (d * d + r1 * r1 - r2 * r2) / (2.0 * d);
    let y = (r1 * r1 - x * x).sqrt();
    let phi1 = y.atan2(x);
    let phi2 = y.atan2(x - d);
    let c1 = [0.0, 0.0, 0.0];
    let c2 = [d, 0.0, 0.0];
    let a = arc(c1, r1, -1.4, 1.4);
    let b = arc(c2, r2, 1.2, 1.2 + 2.6);
    let bb = arc(c2, r2, -1.2 - 2.6, -1.2);
    for (b, sign) in [(&b, 1.0), (&bb, -1.0)] {
        let (r, st) = intersect(&a, b, tol);
        let p = params(&r);
        assert_eq!(p.len(), 1, "{p:?}");
        let want_s = arc_param(&a, c1, sign * phi1);
        let want_t = arc_param(b, c2, sign * phi2);
        assert!((p[0].0 - want_s).abs() < 1e-12 && (p[0].1 - want_t).abs() < 1e-12, "{p:?} vs ({want_s}, {want_t})");
        assert!(dist(&r.points[0].point, &pt2(x, sign * y)) < 1e-12);
        assert!(!p[0].2);
        println!("circles crossing: {} subdivisions, {} clips", st.subdivisions, st.clips);
    }
    // Both points on one pair of arcs.
    let b2 = arc(c2, r2, 1.6, 1.6 + 3.0);
    let (r, _) = intersect(&a, &b2, tol);
    let p = params(&r);
    assert_eq!(p.len(), 2, "{p:?}");
    assert!(dist(&r.points[0].point, &pt2(x, -y)) < 1e-12 && dist(&r.points[1].point, &pt2(x, y)) < 1e-12, "{p:?}");
}

#[test]
fn touching_circles_meet_once_tangentially() {
    let tol = 1e-9;
    let a = arc([0.0, 0.0, 0.0], 1.0, -1.0, 1.3);
    // Outside: radius 0.5 at (1.5, 0); inside: radius 0.5 at (0.5, 0).
    for (center, a0, a1) in [([1.5, 0.0, 0.0], 2.0, 4.0), ([0.5, 0.0, 0.0], -1.2, 1.0)] {
        let b = arc(center, 0.5, a0, a1);
        let (r, st) = intersect(&a, &b, tol);
        let p = params(&r);
        assert_eq!(p.len(), 1, "{p:?}");
        assert!(p[0].2, "not tangent: {p:?}");
        assert!(dist(&r.points[0].point, &pt2(1.0, 0.0)) < 1e-6, "{:?}", r.points[0].point);
        let want_s = arc_param(&a, [0.0, 0.0, 0.0], 0.0);
        let want_t = arc_param(&b, center, if center[0] > 1.0 { std::f64::consts::PI } else { 0.0 });
        assert!((p[0].0 - want_s).abs() < 1e-6 && (p[0].1 - want_t).abs() < 1e-6, "{p:?} vs ({want_s}, {want_t})");
        println!("touching circles: {} subdivisions, {} clips", st.subdivisions, st.clips);
    }
}

#[test]
fn end_point_touchings() {
    let tol = 1e-9;
    let a = parabola();
    // A segment ending on the parabola (T junction) at x = 0.3.
    let b = Rb::new(&[pt2(0.3, 0.09), pt2(0.5, -1.0)], None, 2);
    let (r, _) = intersect(&a, &b, tol);
    let p = params(&r);
    assert_eq!(p.len(), 1, "{p:?}");
    assert!((p[0].0 - 0.65).abs() < 1e-12 && p[0].1.abs() < 1e-12 && !p[0].2, "{p:?}");
    // Shared end points, crossing.
    let b = Rb::new(&[pt2(1.0, 1.0), pt2(2.0, 0.0), pt2(3.0, 2.0)], None, 2);
    let (r, _) = intersect(&a, &b, tol);
    let p = params(&r);
    assert_eq!(p.len(), 1, "{p:?}");
    assert!((p[0].0 - 1.0).abs() < 1e-12 && p[0].1.abs() < 1e-12, "{p:?}");
    // Tangent at the end of both: the half parabola y = x² from the vertex
    // and a segment ending there along its tangent.
    let half = Rb::new(&[pt2(0.0, 0.0), pt2(0.5, 0.0), pt2(1.0, 1.0)], None, 2);
    let seg = Rb::new(&[pt2(-1.0, 0.0), pt2(0.0, 0.0)], None, 2);
    let (r, st) = intersect(&half, &seg, tol);
    let p = params(&r);
    assert_eq!(p.len(), 1, "{p:?}");
    assert!(p[0].0.abs() < 1e-6 && (p[0].1 - 1.0).abs() < 1e-6 && p[0].2, "{p:?}");
    println!("tangent at both ends: {} subdivisions", st.subdivisions);
    // A segment whose end touches the parabola's side within tolerance.
    let x: f64 = 0.4;
    let n = [-2.0 * x, 1.0];
    let l = (n[0] * n[0] + n[1] * n[1]).sqrt();
    let foot = pt2(x, x * x);
    let b = Rb::new(
        &[pt2(foot[0] + n[0] / l * 0.5, foot[1] + n[1] / l * 0.5), pt2(foot[0] + n[0] / l * 3e-10, foot[1] + n[1] / l * 3e-10)],
        None,
        2,
    );
    let (r, _) = intersect(&a, &b, tol);
    let p = params(&r);
    assert_eq!(p.len(), 1, "{p:?}");
    assert!((p[0].0 - 0.7).abs() < 1e-9 && (p[0].1 - 1.0).abs() < 1e-12, "{p:?}");
}

#[test]
fn crossings_close_together_are_told_apart() {
    let tol = 1e-9;
    // A cubic wiggling across a line three times within 2e-3 in x.
    let a = parabola();
    let e = 1e-3;
    // Line through two points of the parabola at x = 0.2 and 0.2 + e.
    let (x0, x1) = (0.2, 0.2 + e);
    let slope = x0 + x1;
    let b = Rb::new(&[pt2(-1.0, x0 * x0 + slope * (-1.0 - x0)), pt2(1.0, x0 * x0 + slope * (1.0 - x0))], None, 2);
    let (r, st) = intersect(&a, &b, tol);
    let p = params(&r);
    assert_eq!(p.len(), 2, "{p:?}");
    assert!((p[0].0 - (x0 + 1.0) / 2.0).abs() < 1e-11 && (p[1].0 - (x1 + 1.0) / 2.0).abs() < 1e-11, "{p:?}");
    println!("crossings 1e-3 apart: {} subdivisions, {} clips", st.subdivisions, st.clips);
    // Many crossings: a degree-6 polynomial graph with roots 1e-2 apart against the x axis.
    let roots = [0.1, 0.11, 0.12, 0.5, 0.51, 0.9];
    let mut c = vec![1.0];
    for &q in &roots {
        // multiply by (t - q) in Bernstein form, written here: (t - q) = -q B0 + (1-q) B1.
        let n = c.len() - 1;
        let mut out = vec![0.0; n + 2];
        for (i, &ci) in c.iter().enumerate() {
            // B_i^n * B_0^1 = (n+1-i)/(n+1) B_i^{n+1}, B_i^n * B_1^1 = (i+1)/(n+1) B_{i+1}^{n+1}
            out[i] += ci * -q * (n + 1 - i) as f64 / (n + 1) as f64;
            out[i + 1] += ci * (1.0 - q) * (i + 1) as f64 / (n + 1) as f64;
        }
        c = out;
    }
    let scale = 1e3;
    let pts: Vec<V3> = c.iter().enumerate().map(|(i, &ci)| pt2(i as f64 / 6.0, ci * scale)).collect();
    let g = Rb::new(&pts, None, 2);
    let axis = Rb::new(&[pt2(-0.5, 0.0), pt2(1.5, 0.0)], None, 2);
    let (r, st) = intersect(&g, &axis, tol);
    let p = params(&r);
    assert_eq!(p.len(), roots.len(), "{p:?}");
    for (got, want) in p.iter().zip(roots) {
        assert!((got.0 - want).abs() < 1e-10 && !got.2, "{p:?}");
    }
    assert_points_on_both(&g, &axis, &r, tol);
    println!("six crossings of a degree-6 graph: {} subdivisions, {} clips", st.subdivisions, st.clips);
}

#[test]
fn coincident_overlaps_terminate_and_are_flagged() {
    let tol = 1e-9;
    let a = parabola();
    // The same parabola for x in [0, 2]: overlap x in [0, 1], a: t in [0.5, 1], b: t in [0, 0.5].
    let b = Rb::new(&[pt2(0.0, 0.0), pt2(1.0, 0.0), pt2(2.0, 4.0)], None, 2);
    let (r, st) = intersect(&a, &b, tol);
    let p = params(&r);
    assert_eq!(p.len(), 2, "{p:?}");
    assert!((p[0].0 - 0.5).abs() < 1e-9 && p[0].1.abs() < 1e-9, "{p:?}");
    assert!((p[1].0 - 1.0).abs() < 1e-9 && (p[1].1 - 0.5).abs() < 1e-9, "{p:?}");
    for q in &r.points {
        assert_eq!(q.tangent, Some(true));
        let iv = q.param_interval.expect("overlap ends carry the overlap interval");
        assert!((iv[0] - 0.5).abs() < 1e-9 && (iv[1] - 1.0).abs() < 1e-9, "{iv:?}");
    }
    println!("partial overlap: {} subdivisions, {} clips", st.subdivisions, st.clips);
    // Identical curves, also reversed, and a rational circle overlapping itself.
    let rev = Rb::new(&[pt2(1.0, 1.0), pt2(0.0, -1.0), pt2(-1.0, 1.0)], None, 2);
    for b in [a.clone(), rev] {
        let (r, st) = intersect(&a, &b, tol);
        let p = params(&r);
        assert_eq!(p.len(), 2, "{p:?}");
        assert!(p[0].0.abs() < 1e-9 && (p[1].0 - 1.0).abs() < 1e-9 && r.points.iter().all(|q| q.param_interval.is_some()), "{p:?}");
        assert!(st.subdivisions < 200, "{st:?}");
    }
    let c1 = arc([0.0, 0.0, 0.0], 1.0, -1.0, 1.0);
    let c2 = arc([0.0, 0.0, 0.0], 1.0, 0.2, 2.0);
    let (r, st) = intersect(&c1, &c2, tol);
    let p = params(&r);
    assert_eq!(p.len(), 2, "{p:?}");
    assert!(r.points.iter().all(|q| q.param_interval.is_some() && q.tangent == Some(true)), "{p:?}");
    assert!(dist(&r.points[0].point, &pt2(0.2f64.cos(), 0.2f64.sin())) < 1e-8, "{:?}", r.points[0].point);
    assert!(dist(&r.points[1].point, &pt2(1f64.cos(), 1f64.sin())) < 1e-8, "{:?}", r.points[1].point);
    println!("overlapping arcs: {} subdivisions, {} clips", st.subdivisions, st.clips);
}

#[test]
fn skew_curves_in_3d_meet_only_within_tolerance() {
    let tol = 1e-9;
    let a = Rb::new(&[[0.0, 0.0, 0.0], [1.0, 2.0, 0.5], [2.0, 0.0, 1.0]], Some(&[1.0, 3.0, 0.5]), 3);
    // A segment through A(0.3) perpendicular-ish, offset along a normal by g.
    let p = a.eval(0.3);
    let d = a.deriv(0.3);
    let dir = [0.3, -0.2, 1.0];
    let n = {
        let c = [d[1] * dir[2] - d[2] * dir[1], d[2] * dir[0] - d[0] * dir[2], d[0] * dir[1] - d[1] * dir[0]];
        let l = dot(&c, &c).sqrt();
        [c[0] / l, c[1] / l, c[2] / l]
    };
    for (g, hits) in [(0.0, true), (5e-10, true), (1e-6, false)] {
        let q = [p[0] + g * n[0], p[1] + g * n[1], p[2] + g * n[2]];
        let b = Rb::new(&[[q[0] - dir[0], q[1] - dir[1], q[2] - dir[2]], [q[0] + dir[0], q[1] + dir[1], q[2] + dir[2]]], None, 3);
        let (r, _) = intersect(&a, &b, tol);
        assert_eq!(r.points.len(), hits as usize, "gap {g}: {:?}", params(&r));
        if hits {
            assert!((r.points[0].param[0] - 0.3).abs() < 1e-9 && !r.points[0].tangent.unwrap());
            assert!((r.points[0].param_b.as_ref().unwrap()[0] - 0.5).abs() < 1e-9);
        }
    }
}

#[test]
fn random_rational_pairs_match_the_sampled_reference() {
    let (mut rng, n_cases) = suite(20240611, 120);
    let (mut cases, mut skipped, mut total_sub, mut total_clips, mut total_points, mut verified_extra) = (0, 0, 0u64, 0u64, 0usize, 0usize);
    let mut failures: Vec<String> = Vec::new();
    while cases < n_cases {
        let a = random_curve(&mut rng, 2);
        let b = random_curve(&mut rng, 2);
        let tol = 1e-9 * a.bbox_diag().max(b.bbox_diag());
        let reference = reference_crossings(&a, &b);
        // Sampling cannot vouch for grazing or clustered crossings: skip those.
        let grazing = reference.iter().any(|&(s, t)| sine(&a, &b, s, t) < 1e-2);
        let clustered = reference.windows(2).any(|w| (w[1].0 - w[0].0).abs() < 1e-4);
        if grazing || clustered {
            skipped += 1;
            continue;
        }
        cases += 1;
        let (r, st) = intersect(&a, &b, tol);
        total_sub += st.subdivisions;
        total_clips += st.clips;
        total_points += r.points.len();
        assert_points_on_both(&a, &b, &r, tol);
        let got = params(&r);
        let (matched, extra) = compare_with_reference(&a, &b, &got, &reference, |_, _| false);
        verified_extra += extra;
        if !matched {
            failures.push(format!(
                "case {cases}: a {:?} w {:?}\n  b {:?} w {:?}\n  reference {reference:?}\n  got {got:?}",
                a.pts, a.w, b.pts, b.w
            ));
        }
    }
    println!(
        "random 2D pairs: {cases} checked ({skipped} skipped as grazing/clustered), {total_points} points ({verified_extra} the sampler missed, verified), {total_sub} subdivisions ({:.1}/case), {total_clips} clips",
        total_sub as f64 / cases as f64
    );
    assert!(failures.is_empty(), "{} mismatches:\n{}", failures.len(), failures.join("\n"));
}

#[test]
fn random_wiggly_pairs_with_many_crossings_match_the_reference() {
    let (mut rng, n_cases) = suite(99, 80);
    let (mut cases, mut skipped, mut total_sub, mut total_points, mut verified_extra) = (0, 0, 0u64, 0usize, 0usize);
    let mut failures: Vec<String> = Vec::new();
    // Graph-like curves over the same x range: many crossings per pair.
    let wiggly = |rng: &mut ChaCha8Rng| {
        let deg = rng.gen_range(4..=6);
        let pts: Vec<V3> = (0..=deg).map(|k| pt2(k as f64 / deg as f64 + rng.gen_range(-0.05..0.05), rng.gen_range(-1.0..1.0))).collect();
        let w: Vec<f64> = (0..=deg).map(|_| 10f64.powf(rng.gen_range(-1.0..1.0))).collect();
        Rb::new(&pts, Some(&w), 2)
    };
    while cases < n_cases {
        let (a, b) = (wiggly(&mut rng), wiggly(&mut rng));
        let tol = 1e-9 * a.bbox_diag().max(b.bbox_diag());
        let reference = reference_crossings(&a, &b);
        let grazing = reference.iter().any(|&(s, t)| sine(&a, &b, s, t) < 1e-2);
        let clustered = reference.windows(2).any(|w| (w[1].0 - w[0].0).abs() < 1e-4);
        if grazing || clustered {
            skipped += 1;
            continue;
        }
        cases += 1;
        let (r, st) = intersect(&a, &b, tol);
        total_sub += st.subdivisions;
        total_points += r.points.len();
        assert_points_on_both(&a, &b, &r, tol);
        let got = params(&r);
        let (ok, extra) = compare_with_reference(&a, &b, &got, &reference, |_, _| false);
        verified_extra += extra;
        if !ok {
            failures.push(format!(
                "case {cases}: a {:?} w {:?}\n  b {:?} w {:?}\n  reference {reference:?}\n  got {got:?}",
                a.pts, a.w, b.pts, b.w
            ));
        }
    }
    println!(
        "wiggly pairs: {cases} checked ({skipped} skipped), {total_points} points ({verified_extra} the sampler missed, verified), {total_sub} subdivisions ({:.2}/point)",
        total_sub as f64 / total_points.max(1) as f64
    );
    assert!(failures.is_empty(), "{} mismatches:\n{}", failures.len(), failures.join("\n"));
}

// ---------------------------------------------------------------------------
// Distance.

fn distance(a: &Rb, b: &Rb, tol: f64) -> (bezclip::query::DistanceResult, QueryStats) {
    let mut st = QueryStats::default();
    let r = distance_curve_curve(&a.curve(), &b.curve(), &QueryOptions::with_tolerance(tol), &mut st).expect("distance");
    (r, st)
}

#[test]
fn distance_closed_forms() {
    let tol = 1e-9;
    // Parabola above a line: distance c at the vertex.
    for c in [0.5, 1e-3, 1e-7] {
        let (r, st) = distance(&parabola(), &horizontal(-c), tol);
        assert!((r.distance - c).abs() <= tol, "c = {c}: {}", r.distance);
        assert!(!r.intersects);
        let (pa, pb) = r.closest.clone().unwrap();
        assert!(
            (pa.param[0] - 0.5).abs() < 1e-4 && dist(&pa.point, &pt2(0.0, 0.0)) < 1e-6 && (pb.point[1] + c).abs() < 1e-15,
            "{pa:?} {pb:?}"
        );
        println!("parabola at {c:e} above a line: {} subdivisions", st.subdivisions);
    }
    // Meeting curves: 0.
    let (r, _) = distance(&parabola(), &horizontal(0.3), tol);
    assert!(r.distance == 0.0 && r.intersects);
    // Two circles apart: d - r1 - r2 between the centers' line points.
    let a = arc([0.0, 0.0, 0.0], 1.0, -1.0, 1.0);
    let b = arc([3.0, 0.5, 0.0], 0.7, 2.0, 4.5);
    let want = (9.0f64 + 0.25).sqrt() - 1.7;
    let (r, st) = distance(&a, &b, tol);
    assert!((r.distance - want).abs() <= tol, "{} vs {want}", r.distance);
    println!("two circle arcs: {} subdivisions", st.subdivisions);
    // End point minima: the segment's end against the parabola's interior
    // (x² = 1.2 - 1/2, d² = 0.7 + 0.25) ...
    let seg = Rb::new(&[pt2(0.0, 1.2), pt2(0.0, 5.0)], None, 2);
    let (r, _) = distance(&parabola(), &seg, tol);
    assert!((r.distance - 0.95f64.sqrt()).abs() <= tol, "{}", r.distance);
    // ... and against the parabola's end points (the stationary x² = 1.5 is off the arc).
    let seg = Rb::new(&[pt2(0.0, 2.0), pt2(0.0, 5.0)], None, 2);
    let (r, _) = distance(&parabola(), &seg, tol);
    assert!((r.distance - 2f64.sqrt()).abs() <= tol, "{}", r.distance);
    assert!((r.closest.as_ref().unwrap().0.param[0] - 0.5).abs() > 0.49);
    // Concentric arcs: a whole stretch at the same distance; must terminate exactly.
    let inner = arc([0.0, 0.0, 0.0], 1.0, 0.0, 1.5);
    let outer = arc([0.0, 0.0, 0.0], 2.0, 0.5, 2.5);
    let (r, st) = distance(&inner, &outer, tol);
    assert!((r.distance - 1.0).abs() <= tol, "{}", r.distance);
    println!("concentric arcs (equal-distance stretch): {} subdivisions", st.subdivisions);
}

#[test]
fn random_rational_pairs_distance_matches_reference_2d_and_3d() {
    let (mut rng, n) = suite(77, 60);
    for dim in [2, 3] {
        let (mut total_sub, mut reference_missed) = (0u64, 0);
        let mut failures: Vec<String> = Vec::new();
        for case in 0..n {
            let a = random_curve(&mut rng, dim);
            let mut b = random_curve(&mut rng, dim);
            // Move b away half the time so that most pairs are apart.
            if case % 2 == 0 {
                for p in &mut b.pts {
                    p[0] += 1.5;
                }
            }
            let tol = 1e-9;
            let want = reference_distance(&a, &b);
            let (r, st) = distance(&a, &b, tol);
            total_sub += st.subdivisions;
            if std::env::var("CC_VERBOSE").is_ok() {
                println!(
                    "dim {dim} case {case}: distance {:.3e} subdivisions {} deg {} {}",
                    r.distance,
                    st.subdivisions,
                    a.pts.len() - 1,
                    b.pts.len() - 1
                );
            }
            if let Some((pa, pb)) = &r.closest {
                // The reported places are real points at the reported distance.
                let (sa, tb) = (pa.param[0], pb.param[0]);
                let d = dist(&a.eval(sa), &b.eval(tb));
                if r.distance > 0.0 && (d - r.distance).abs() > 1e-12 {
                    failures.push(format!("case {case}: places {d} apart, reported {}", r.distance));
                }
            }
            let got = r.distance;
            if got > want + tol {
                failures.push(format!(
                    "case {case} dim {dim}: got {got}, reference {want}\n a {:?} {:?}\n b {:?} {:?}",
                    a.pts, a.w, b.pts, b.w
                ));
            } else if got < want - tol {
                // Attained (checked above), so the sampled reference missed a
                // basin: reported, and counted as a failure of the reference.
                reference_missed += 1;
                failures.push(format!("case {case} dim {dim}: got {got} (attained) below the reference {want}: the reference missed it"));
            }
        }
        println!(
            "random {dim}D distance pairs: {n}, {total_sub} subdivisions ({:.1}/case), reference beaten {reference_missed} times",
            total_sub as f64 / n as f64
        );
        assert!(failures.is_empty(), "{}", failures.join("\n"));
    }
}

// ---------------------------------------------------------------------------
// dhermes/bezier functional cases.

#[test]
fn dhermes_bezier_fixtures() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/curve_curve_intersections.json");
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("fixture file {path} not readable ({e}); it is built by fixtures/convert_bezier_fixtures.py"));
    let doc: serde_json::Value = serde_json::from_str(&text).expect("fixture JSON");
    let cases = doc["cases"].as_array().expect("cases");
    let mut failures: Vec<String> = Vec::new();
    let mut total_sub = 0u64;
    let (mut worst_crossing, mut worst_tangent) = (0.0f64, 0.0f64);
    for case in cases {
        let id = case["id"].as_str().map(String::from).unwrap_or_else(|| case["id"].to_string());
        let kind = case["kind"].as_str().unwrap_or("");
        let curve = |key: &str| -> Rb {
            let pts: Vec<V3> = case[key]["points"]
                .as_array()
                .expect("points")
                .iter()
                .map(|p| pt2(p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
                .collect();
            Rb::new(&pts, None, 2)
        };
        let (a, b) = (curve("a"), curve("b"));
        let nums =
            |key: &str| -> Vec<f64> { case[key].as_array().map(|v| v.iter().map(|x| x.as_f64().unwrap()).collect()).unwrap_or_default() };
        let (pa, pb) = (nums("params_a"), nums("params_b"));
        let tangent: Vec<bool> =
            case["tangent"].as_array().map(|v| v.iter().map(|x| x.as_bool().unwrap_or(false)).collect()).unwrap_or_default();
        // FORMAT.md default tolerance: 1e-9 of the diagonal of all control points.
        let all: Vec<V3> = a.pts.iter().chain(&b.pts).copied().collect();
        let diag = Rb::new(&all, None, 2).bbox_diag();
        let tol = 1e-9 * diag;
        let (r, st) = intersect(&a, &b, tol);
        total_sub += st.subdivisions;
        let got = params(&r);
        let mut used = vec![false; got.len()];
        let mut problems: Vec<String> = Vec::new();
        for k in 0..pa.len() {
            let ptol = if tangent.get(k).copied().unwrap_or(false) { 1e-6 } else { 1e-9 };
            let hit = (0..got.len()).find(|&i| !used[i] && (got[i].0 - pa[k]).abs() <= ptol && (got[i].1 - pb[k]).abs() <= ptol);
            match hit {
                Some(i) => {
                    used[i] = true;
                    let err = (got[i].0 - pa[k]).abs().max((got[i].1 - pb[k]).abs());
                    if tangent[k] {
                        worst_tangent = worst_tangent.max(err);
                    } else {
                        worst_crossing = worst_crossing.max(err);
                    }
                    if got[i].2 != tangent[k] {
                        problems.push(format!("({}, {}) tangent {} expected {}", pa[k], pb[k], got[i].2, tangent[k]));
                    }
                }
                None => problems.push(format!("missing ({}, {}){}", pa[k], pb[k], if tangent[k] { " tangent" } else { "" })),
            }
        }
        for (i, g) in got.iter().enumerate() {
            if !used[i] {
                problems.push(format!("extra ({}, {}, tangent {})", g.0, g.1, g.2));
            }
        }
        // A shared stretch: its ends are flagged with the stretch on a.
        if let Some(ov) = case["overlap"]["a"].as_array() {
            let (o0, o1) = (ov[0].as_f64().unwrap(), ov[1].as_f64().unwrap());
            let flagged = r
                .points
                .iter()
                .filter(|q| q.param_interval.is_some_and(|iv| (iv[0] - o0).abs() < 1e-9 && (iv[1] - o1).abs() < 1e-9))
                .count();
            if flagged != 2 {
                problems.push(format!("overlap [{o0}, {o1}] flagged on {flagged} points, not its 2 ends"));
            }
        } else if r.points.iter().any(|q| q.param_interval.is_some()) {
            problems.push("an overlap reported where the curves share no stretch".into());
        }
        if !problems.is_empty() {
            failures.push(format!("case {id} ({kind}): {}  [got {got:?}]", problems.join("; ")));
        }
    }
    println!(
        "dhermes/bezier fixtures: {} cases, {} subdivisions in all; worst parameter error {:.1e} (crossings), {:.1e} (touchings)",
        cases.len(),
        total_sub,
        worst_crossing,
        worst_tangent
    );
    assert!(failures.is_empty(), "{} of {} fixture cases fail:\n{}", failures.len(), cases.len(), failures.join("\n"));
}

// ---------------------------------------------------------------------------
// More intersection cases: NURBS (several pieces, joints, a closed seam),
// constructed 3D crossings, random tangencies.

/// The unit-speed-free NURBS circle: degree 2, 4 quarter pieces on [0, 4].
fn nurbs_circle(center: V3, r: f64) -> Curve {
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let p = |x: f64, y: f64| [center[0] + r * x, center[1] + r * y, 0.0];
    let pts = [p(1.0, 0.0), p(1.0, 1.0), p(0.0, 1.0), p(-1.0, 1.0), p(-1.0, 0.0), p(-1.0, -1.0), p(0.0, -1.0), p(1.0, -1.0), p(1.0, 0.0)];
    let w = [1.0, s, 1.0, s, 1.0, s, 1.0, s, 1.0];
    let knots = [0.0, 0.0, 0.0, 1.0, 1.0, 2.0, 2.0, 3.0, 3.0, 4.0, 4.0, 4.0];
    Curve::from_nurbs(2, &knots, &pts, Some(&w), 2)
}

fn intersect_curves(a: &Curve, b: &Curve, tol: f64) -> (IntersectResult, QueryStats) {
    let mut st = QueryStats::default();
    let r = intersection_curve_curve(a, b, &QueryOptions::with_tolerance(tol), &mut st).expect("intersection");
    (r, st)
}

#[test]
fn nurbs_circles_joints_and_seam_are_reported_once() {
    let tol = 1e-9;
    let circle = nurbs_circle([0.0, 0.0, 0.0], 1.0);
    assert_eq!(circle.pieces.len(), 4);
    // The x axis meets the circle at the seam (t = 0 = 4) and at the joint t = 2.
    let axis = Rb::new(&[pt2(-2.0, 0.0), pt2(2.0, 0.0)], None, 2).curve();
    let (r, _) = intersect_curves(&circle, &axis, tol);
    let p = params(&r);
    assert_eq!(p.len(), 2, "{p:?}");
    let seam = r.points.iter().find(|q| q.point[0] > 0.0).unwrap();
    assert!(seam.param[0].abs() < 1e-9 || (seam.param[0] - 4.0).abs() < 1e-9, "{p:?}");
    assert!(r.points.iter().any(|q| (q.param[0] - 2.0).abs() < 1e-9 && dist(&q.point, &pt2(-1.0, 0.0)) < 1e-12), "{p:?}");
    assert!((seam.param_b.as_ref().unwrap()[0] - 0.75).abs() < 1e-12);
    // Two circles crossing at (1/2, ±√3/2).
    let other = nurbs_circle([1.0, 0.0, 0.0], 1.0);
    let (r, st) = intersect_curves(&circle, &other, tol);
    let p = params(&r);
    assert_eq!(p.len(), 2, "{p:?}");
    let h = 0.75f64.sqrt();
    assert!(dist(&r.points[0].point, &pt2(0.5, h)) < 1e-12 && dist(&r.points[1].point, &pt2(0.5, -h)) < 1e-12, "{p:?}");
    println!("two NURBS circles crossing: {} subdivisions, {} clips", st.subdivisions, st.clips);
    // Touching at (1, 0): the seam of one circle, a joint (t = 2) of the other.
    let touching = nurbs_circle([2.0, 0.0, 0.0], 1.0);
    let (r, st) = intersect_curves(&circle, &touching, tol);
    let p = params(&r);
    assert_eq!(p.len(), 1, "{p:?}");
    assert!(p[0].2 && dist(&r.points[0].point, &pt2(1.0, 0.0)) < 1e-6 && (p[0].1 - 2.0).abs() < 1e-6, "{p:?}");
    println!("two NURBS circles touching at a seam/joint: {} subdivisions, {} clips", st.subdivisions, st.clips);
    // A circle against itself: one overlap, not a swarm.
    let (r, st) = intersect_curves(&circle, &circle, tol);
    assert!(!r.points.is_empty() && r.points.len() <= 4 && r.points.iter().all(|q| q.param_interval.is_some()), "{:?}", params(&r));
    println!("NURBS circle against itself: {} points, {} subdivisions", r.points.len(), st.subdivisions);
    // Distance between two NURBS circles 1.5 apart.
    let far = nurbs_circle([3.0, 0.0, 0.0], 0.5);
    let mut st = QueryStats::default();
    let d = distance_curve_curve(&circle, &far, &QueryOptions::with_tolerance(tol), &mut st).unwrap();
    assert!((d.distance - 1.5).abs() <= tol, "{}", d.distance);
    println!("NURBS circles 1.5 apart: {} subdivisions", st.subdivisions);
}

#[test]
fn constructed_3d_crossings_are_found_exactly_once() {
    let (mut rng, n) = suite(31337, 60);
    let mut total_sub = 0;
    for case in 0..n {
        let a = random_curve(&mut rng, 3);
        let mut b = random_curve(&mut rng, 3);
        let (s0, t0) = (rng.gen_range(0.05..0.95), rng.gen_range(0.05..0.95));
        let shift = sub(&a.eval(s0), &b.eval(t0));
        for p in &mut b.pts {
            for c in 0..3 {
                p[c] += shift[c];
            }
        }
        let tol = 1e-9;
        let (r, st) = intersect(&a, &b, tol);
        total_sub += st.subdivisions;
        let p = params(&r);
        assert_points_on_both(&a, &b, &r, tol);
        assert!(p.iter().any(|&(s, t, _)| (s - s0).abs() < 1e-8 && (t - t0).abs() < 1e-8), "case {case}: ({s0}, {t0}) not in {p:?}");
        assert_eq!(p.len(), 1, "case {case}: skew curves meet once: {p:?}");
        assert_eq!(p[0].2, sine(&a, &b, s0, t0) <= 1e-6, "case {case}: tangent flag");
    }
    println!("constructed 3D crossings: {n} cases, {total_sub} subdivisions");
}

#[test]
fn random_tangencies_are_one_touching_each() {
    let (mut rng, n_cases) = suite(4242, 60);
    let (mut cases, mut skipped, mut total_sub, mut verified_extra) = (0, 0, 0u64, 0usize);
    let mut failures = Vec::new();
    while cases < n_cases {
        let a = random_curve(&mut rng, 2);
        let mut b = random_curve(&mut rng, 2);
        if a.pts.len() == 2 && b.pts.len() == 2 {
            // Two segments made tangent are collinear: an overlap (tested elsewhere).
            continue;
        }
        let (s0, t0) = (rng.gen_range(0.1..0.9), rng.gen_range(0.1..0.9));
        // Rotate b about b(t0) so that its tangent there is a's, then move it onto a(s0).
        let (da, db) = (a.deriv(s0), b.deriv(t0));
        let ang = da[1].atan2(da[0]) - db[1].atan2(db[0]);
        let (c, s) = (ang.cos(), ang.sin());
        let (pa, pb) = (a.eval(s0), b.eval(t0));
        for p in &mut b.pts {
            let (x, y) = (p[0] - pb[0], p[1] - pb[1]);
            *p = pt2(pa[0] + c * x - s * y, pa[1] + s * x + c * y);
        }
        let tol = 1e-9 * a.bbox_diag().max(b.bbox_diag());
        // The rest of the crossings from the sampled reference; cases the
        // reference cannot vouch for (grazing, clustered, or near the touching) are skipped.
        let others: Vec<(f64, f64)> =
            reference_crossings(&a, &b).into_iter().filter(|&(s, t)| (s - s0).abs() > 1e-3 || (t - t0).abs() > 1e-3).collect();
        let grazing = others.iter().any(|&(s, t)| sine(&a, &b, s, t) < 1e-2);
        let clustered = others.windows(2).any(|w| (w[1].0 - w[0].0).abs() < 1e-4);
        if grazing || clustered || others.iter().any(|&(s, t)| (s - s0).abs() < 1e-2 && (t - t0).abs() < 1e-2) {
            skipped += 1;
            continue;
        }
        cases += 1;
        let (r, st) = intersect(&a, &b, tol);
        total_sub += st.subdivisions;
        assert_points_on_both(&a, &b, &r, tol);
        let got = params(&r);
        // The touching, compared in space (weights far apart make a
        // parameter crawl: 1e-6 in space can be 1e-3 in t).
        let size = a.bbox_diag().max(b.bbox_diag());
        let touching: Vec<_> = got.iter().filter(|g| g.2).collect();
        // The constructed touching, or one contact with it within tolerance
        // (a crossing the touching brings along within tol is one touching).
        let ok_touch = touching.len() == 1
            && ((dist(&a.eval(touching[0].0), &pa) < 1e-6 * size && dist(&b.eval(touching[0].1), &pa) < 1e-6 * size)
                || same_contact(&a, &b, s0, touching[0].0, t0, tol));
        let crossings: Vec<_> = got.iter().copied().filter(|g| !g.2).collect();
        let (ok_rest, extra) = compare_with_reference(&a, &b, &crossings, &others, |_, _| false);
        verified_extra += extra;
        if !(ok_touch && ok_rest) {
            failures.push(format!(
                "case {cases}: touching at ({s0}, {t0}), others {others:?}\n  got {got:?}\n  a {:?} {:?}\n  b {:?} {:?}",
                a.pts, a.w, b.pts, b.w
            ));
        }
    }
    println!("random tangencies: {cases} checked ({skipped} skipped), {verified_extra} crossings the sampler missed (verified), {total_sub} subdivisions ({:.1}/case)", total_sub as f64 / cases as f64);
    assert!(failures.is_empty(), "{} failures:\n{}", failures.len(), failures.join("\n"));
}

/// Two cases random tangencies turned up: a very flat touching where b's
/// weights (0.019 and 32) make its parameter crawl, which a two-variable
/// Newton cannot settle; and a grazing crossing 0.03 away from a touching.
#[test]
fn flat_touching_and_grazing_crossing_regressions() {
    let a = Rb::new(
        &[
            [-0.16446173669189124, -0.00141572664827061, 0.0],
            [-0.9956047994796919, 0.7313742023597052, 0.0],
            [0.4531299418072048, 0.9808350765989697, 0.0],
            [-0.04935319362436319, -0.5704662595019276, 0.0],
            [0.2743756053334967, 0.20857184167981035, 0.0],
            [0.3513429887871107, 0.5281053519285837, 0.0],
        ],
        Some(&[0.49468069750030075, 11.552037779147886, 0.07654592264002992, 0.11008348541525852, 40.8291245627447, 0.011440793021555587]),
        2,
    );
    let b = Rb::new(
        &[[-1.3561906389650078, 0.8766962877323004, 0.0], [-0.05884462460538552, 0.34364043599635535, 0.0]],
        Some(&[0.018559606757925635, 32.30343491043934]),
        2,
    );
    let tol = 1e-9 * a.bbox_diag().max(b.bbox_diag());
    let (r, _) = intersect(&a, &b, tol);
    let p = params(&r);
    // The touching (built at s = 0.480181143811, the curves within 1.6e-9 over s ± 4e-4).
    let at = a.eval(0.48018114381101606);
    assert_eq!(p.len(), 1, "{p:?}");
    assert!(p[0].2 && dist(&r.points[0].point, &at) < 1e-5, "{p:?}");
    assert_points_on_both(&a, &b, &r, tol);

    let a = Rb::new(
        &[
            [-0.3892803924409116, 0.22101625233195987, 0.0],
            [-0.33347676138582694, 0.14795708073891412, 0.0],
            [-0.29696494671601936, 0.88018344817662, 0.0],
            [0.8723350619245469, 0.5866295694997032, 0.0],
            [0.8315301432553746, -0.2600322398488948, 0.0],
        ],
        Some(&[0.4562846151038188, 50.011928339662504, 0.10229804342825724, 0.10479749560091446, 0.13321924716461844]),
        2,
    );
    let b = Rb::new(
        &[
            [-0.3028196427946913, -1.4660692122582397, 0.0],
            [-0.5872411326363907, -1.2908368870084808, 0.0],
            [-0.8755347441419026, -0.5906511800432853, 0.0],
            [-0.11695601890310181, -1.4186331140828516, 0.0],
            [-0.33718897601389053, 0.20186847256919704, 0.0],
            [-0.2512302429491471, -0.2705890782832231, 0.0],
            [0.7072981891089369, -0.8050164012955439, 0.0],
        ],
        Some(&[
            3.6439106740042795,
            36.57977916976924,
            10.022877171002706,
            0.5704286981716274,
            45.97176603021481,
            0.7744638684121954,
            0.6680298482433689,
        ]),
        2,
    );
    let tol = 1e-9 * a.bbox_diag().max(b.bbox_diag());
    let (r, _) = intersect(&a, &b, tol);
    let p = params(&r);
    assert_eq!(p.len(), 3, "{p:?}");
    assert!((p[0].0 - 0.29947003532376487).abs() < 1e-9 && !p[0].2, "{p:?}");
    assert!((p[1].0 - 0.432).abs() < 1e-3 && !p[1].2 && crosses(&a, &b, p[1].0, p[1].1), "{p:?}");
    assert!(p[2].2 && dist(&a.eval(p[2].0), &a.eval(0.46040497162113325)) < 1e-5, "{p:?}");
    assert_points_on_both(&a, &b, &r, tol);
}

#[test]
fn degenerate_inputs_terminate() {
    let tol = 1e-9;
    let a = parabola();
    // A degree-0 curve (one point) on the parabola, and off it.
    let on = Rb::new(&[pt2(0.5, 0.25)], None, 2);
    let (r, _) = intersect(&a, &on, tol);
    assert_eq!(r.points.len(), 1, "{:?}", params(&r));
    assert!((r.points[0].param[0] - 0.75).abs() < 1e-9);
    let off = Rb::new(&[pt2(0.5, 0.3)], None, 2);
    assert!(intersect(&a, &off, tol).0.points.is_empty());
    let (d, _) = distance(&a, &off, tol);
    assert!(d.distance > 0.0 && d.distance < 0.05);
    // Repeated control points (a cusp-like stop) and a closed loop piece.
    let stop = Rb::new(&[pt2(-1.0, 0.5), pt2(0.0, 0.5), pt2(0.0, 0.5), pt2(1.0, 0.5)], None, 2);
    let (r, _) = intersect(&a, &stop, tol);
    assert_eq!(r.points.len(), 2, "{:?}", params(&r));
    let lp = Rb::new(&[pt2(0.0, 0.5), pt2(2.0, 2.0), pt2(-2.0, 2.0), pt2(0.0, 0.5)], Some(&[1.0, 0.3, 3.0, 1.0]), 2);
    let (r, _) = intersect(&a, &lp, tol);
    assert_points_on_both(&a, &lp, &r, tol);
    let reference = reference_crossings(&a, &lp);
    assert_eq!(r.points.len(), reference.len(), "{:?} vs {reference:?}", params(&r));
    // Large coordinates, and a tolerance below what double precision can tell.
    let big = |c: &Rb| Rb::new(&c.pts.iter().map(|p| [p[0] * 1e6 + 3e6, p[1] * 1e6, 0.0]).collect::<Vec<_>>(), Some(&c.w), 2);
    let (r, _) = intersect(&big(&a), &big(&horizontal(0.25)), 1e-12);
    assert_eq!(r.points.len(), 2, "{:?}", params(&r));
    let (r, _) = intersect(&a, &horizontal(0.25), 1e-300);
    assert_eq!(r.points.len(), 2, "{:?}", params(&r));
    // Coincident high-degree curves with wild weights.
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for _ in 0..10 {
        let c = random_curve(&mut rng, 2);
        let (r, st) = intersect(&c, &c, 1e-9 * c.bbox_diag());
        assert!(!r.points.is_empty() && r.points.iter().all(|q| q.param_interval.is_some()), "{:?}", params(&r));
        assert!(st.subdivisions < 2000, "{st:?}");
        let (d, _) = distance(&c, &c, 1e-9);
        assert_eq!(d.distance, 0.0);
    }
}
