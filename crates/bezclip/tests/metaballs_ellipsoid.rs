//! Curves against metaballs and ellipsoids: touches, intersect, distance,
//! checked against references written here and independent of the library
//! (closed-form fields, dense sampling with bisection, brute-force surface
//! sampling with polishing, circles and ellipses in closed form or as exact
//! rational quadratic arcs).

use bezclip::bernstein::compose::{compose, compose_rational};
use bezclip::bernstein::Bernstein;
use bezclip::curve::{Curve, CurvePiece, RationalBezierCurve};
use bezclip::query::distance::distance_curve_ellipsoid::distance_curve_ellipsoid;
use bezclip::query::distance::distance_curve_metaballs::distance_curve_metaballs;
use bezclip::query::distance::distance_curve_sphere::distance_curve_sphere;
use bezclip::query::intersection::intersection_curve_ellipsoid::intersection_curve_ellipsoid;
use bezclip::query::intersection::intersection_curve_metaballs::intersection_curve_metaballs;
use bezclip::query::intersection::intersection_curve_sphere::intersection_curve_sphere;
use bezclip::query::touches::touches_curve_ellipsoid::touches_curve_ellipsoid;
use bezclip::query::touches::touches_curve_metaballs::touches_curve_metaballs;
use bezclip::query::{IntersectResult, QueryOptions, QueryStats};
use bezclip::shape::{Ball, Ellipsoid, Metaballs, Sphere};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

mod support;
use support::{dot, sub};

type V = [f64; 3];

const TOL: f64 = 1e-9;

fn opts() -> QueryOptions {
    QueryOptions::with_tolerance(TOL)
}

// ---------------------------------------------------------------------------
// Independent geometry: rational Bézier evaluation, the field, frames.
// ---------------------------------------------------------------------------

#[derive(Clone)]
struct RefCurve {
    pts: Vec<V>,
    w: Vec<f64>,
}

fn binom(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

impl RefCurve {
    /// Σ w_k P_k B_k(t) / Σ w_k B_k(t), power form of the basis.
    fn eval(&self, t: f64) -> V {
        let n = self.pts.len() - 1;
        let mut num = [0.0; 3];
        let mut den = 0.0;
        for k in 0..=n {
            let b = binom(n, k) * t.powi(k as i32) * (1.0 - t).powi((n - k) as i32) * self.w[k];
            for c in 0..3 {
                num[c] += b * self.pts[k][c];
            }
            den += b;
        }
        [num[0] / den, num[1] / den, num[2] / den]
    }
    fn curve(&self, dim: usize) -> Curve {
        Curve::from_bezier(RationalBezierCurve::new(&self.pts, Some(&self.w), dim))
    }
}

fn dist(a: &V, b: &V) -> f64 {
    dot(&sub(a, b), &sub(a, b)).sqrt()
}

/// The field in closed form: f(s) = (1 - s)² (1 - 4s/9) = Σ d_k B_k³(s),
/// d = (1, 5/27, 0, 0), for s <= 1.
fn field(balls: &[Ball], x: &V) -> f64 {
    balls
        .iter()
        .map(|b| {
            let s = dot(&sub(x, &b.center), &sub(x, &b.center)) / (b.radius * b.radius);
            if s >= 1.0 {
                0.0
            } else {
                b.strength * (1.0 - s) * (1.0 - s) * (1.0 - 4.0 * s / 9.0)
            }
        })
        .sum()
}

fn ball(c: V, r: f64, q: f64) -> Ball {
    Ball { center: c, radius: r, strength: q }
}

fn metaballs(balls: Vec<Ball>, t: f64) -> Metaballs {
    Metaballs { balls, threshold: t }
}

/// Rotation rows from a unit quaternion (3D) or an angle (2D).
fn random_axes(rng: &mut ChaCha8Rng, dim: usize) -> [V; 3] {
    if dim == 2 {
        let a: f64 = rng.gen_range(0.0..std::f64::consts::TAU);
        return [[a.cos(), a.sin(), 0.0], [-a.sin(), a.cos(), 0.0], [0.0, 0.0, 1.0]];
    }
    let mut q = [0.0f64; 4];
    loop {
        for v in q.iter_mut() {
            *v = rng.gen_range(-1.0..1.0);
        }
        let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
        if n > 0.1 && n < 1.0 {
            q.iter_mut().for_each(|v| *v /= n);
            break;
        }
    }
    let [w, x, y, z] = q;
    [
        [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
        [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
        [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
    ]
}

fn ellipsoid_implicit(e: &Ellipsoid, x: &V) -> f64 {
    let d = sub(x, &e.center);
    (0..e.dim).map(|i| (dot(&d, &e.axes[i]) / e.radii[i]).powi(2)).sum::<f64>() - 1.0
}

fn random_point(rng: &mut ChaCha8Rng, dim: usize, lo: f64, hi: f64) -> V {
    let mut p = [0.0; 3];
    for c in 0..dim {
        p[c] = rng.gen_range(lo..hi);
    }
    p
}

fn random_cubic(rng: &mut ChaCha8Rng, dim: usize, lo: f64, hi: f64) -> RefCurve {
    let pts = (0..4).map(|_| random_point(rng, dim, lo, hi)).collect();
    let w = (0..4).map(|_| rng.gen_range(0.5..2.0)).collect();
    RefCurve { pts, w }
}

// ---------------------------------------------------------------------------
// Independent root finding along the curve: dense sampling and bisection.
// ---------------------------------------------------------------------------

struct Sampled {
    /// Sign changes, bisected to 1e-14.
    roots: Vec<f64>,
    /// True when some sample is so close to zero without a sign change that
    /// the case is a near-touching (left out of strict comparisons).
    ambiguous: bool,
}

fn sampled_roots(g: impl Fn(f64) -> f64, n: usize, near: f64) -> Sampled {
    let ts: Vec<f64> = (0..=n).map(|i| i as f64 / n as f64).collect();
    let vs: Vec<f64> = ts.iter().map(|&t| g(t)).collect();
    let mut roots = Vec::new();
    let mut ambiguous = false;
    for i in 0..n {
        if vs[i] == 0.0 || vs[i] * vs[i + 1] < 0.0 {
            let (mut a, mut b) = (ts[i], ts[i + 1]);
            let ga = vs[i];
            if ga == 0.0 {
                roots.push(a);
                continue;
            }
            for _ in 0..200 {
                let m = 0.5 * (a + b);
                if m <= a || m >= b {
                    break;
                }
                if (g(m) < 0.0) == (ga < 0.0) {
                    a = m;
                } else {
                    b = m;
                }
            }
            roots.push(0.5 * (a + b));
        }
        // A small local extremum of |g| between sign-stable samples.
        if i > 0 && vs[i].abs() < near && vs[i].abs() <= vs[i - 1].abs() && vs[i].abs() <= vs[i + 1].abs() && vs[i - 1] * vs[i + 1] > 0.0 {
            ambiguous = true;
        }
    }
    if vs[n] == 0.0 {
        roots.push(1.0);
    }
    if vs[0].abs() < near || vs[n].abs() < near {
        ambiguous = true;
    }
    roots.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    Sampled { roots, ambiguous }
}

fn crossing_params(r: &IntersectResult) -> Vec<f64> {
    r.points.iter().map(|p| p.param[0]).collect()
}

fn assert_same_roots(got: &[f64], want: &[f64], eps: f64, what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: got {got:?}, want {want:?}");
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() <= eps, "{what}: got {got:?}, want {want:?}");
    }
}

/// The inside intervals must agree with the sign of `inside(t)` at sample
/// points away from the crossings.
fn assert_inside_matches(r: &IntersectResult, inside: impl Fn(f64) -> bool, what: &str) {
    let cuts: Vec<f64> = crossing_params(r);
    for i in 0..=200 {
        let t = i as f64 / 200.0;
        if cuts.iter().any(|c| (c - t).abs() < 1e-6) {
            continue;
        }
        let claimed = r.inside.iter().any(|iv| t >= iv[0] && t <= iv[1]);
        assert_eq!(claimed, inside(t), "{what}: t = {t}, inside = {:?}, points = {cuts:?}", r.inside);
    }
}

/// Golden-section minimum of φ on [a, b].
fn golden(mut a: f64, mut b: f64, phi: &mut dyn FnMut(f64) -> f64) -> (f64, f64) {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let mut x1 = b - g * (b - a);
    let mut x2 = a + g * (b - a);
    let (mut f1, mut f2) = (phi(x1), phi(x2));
    for _ in 0..120 {
        if f1 <= f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - g * (b - a);
            f1 = phi(x1);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + g * (b - a);
            f2 = phi(x2);
        }
    }
    if f1 <= f2 {
        (x1, f1)
    } else {
        (x2, f2)
    }
}

/// Nelder–Mead minimization (for polishing brute-force minima).
fn nelder_mead(mut simplex: Vec<Vec<f64>>, f: &dyn Fn(&[f64]) -> f64, iters: usize) -> (Vec<f64>, f64) {
    let n = simplex.len() - 1;
    let mut vals: Vec<f64> = simplex.iter().map(|p| f(p)).collect();
    for _ in 0..iters {
        let mut idx: Vec<usize> = (0..=n).collect();
        idx.sort_by(|&a, &b| vals[a].total_cmp(&vals[b]));
        simplex = idx.iter().map(|&i| simplex[i].clone()).collect();
        vals = idx.iter().map(|&i| vals[i]).collect();
        let centroid: Vec<f64> = (0..n).map(|j| simplex[..n].iter().map(|p| p[j]).sum::<f64>() / n as f64).collect();
        let along = |s: f64| -> Vec<f64> { (0..n).map(|j| centroid[j] + s * (simplex[n][j] - centroid[j])).collect() };
        let xr = along(-1.0);
        let fr = f(&xr);
        if fr < vals[0] {
            let xe = along(-2.0);
            let fe = f(&xe);
            if fe < fr {
                simplex[n] = xe;
                vals[n] = fe;
            } else {
                simplex[n] = xr;
                vals[n] = fr;
            }
        } else if fr < vals[n - 1] {
            simplex[n] = xr;
            vals[n] = fr;
        } else {
            let xc = along(0.5);
            let fc = f(&xc);
            if fc < vals[n] {
                simplex[n] = xc;
                vals[n] = fc;
            } else {
                for i in 1..=n {
                    simplex[i] = (0..n).map(|j| simplex[0][j] + 0.5 * (simplex[i][j] - simplex[0][j])).collect();
                    vals[i] = f(&simplex[i]);
                }
            }
        }
    }
    let best = (0..=n).min_by(|&a, &b| vals[a].total_cmp(&vals[b])).unwrap();
    (simplex[best].clone(), vals[best])
}

// ---------------------------------------------------------------------------
// The toolkit composition.
// ---------------------------------------------------------------------------

#[test]
fn composition_is_pointwise() {
    let f = Bernstein::new(&[1.0, 5.0 / 27.0, 0.0, 0.0]);
    let s = Bernstein::new(&[0.9, -0.2, 0.4, 1.7]);
    let g = compose(&f, &s);
    let d = Bernstein::new(&[1.0, 2.0, 0.5, 1.5]);
    let h = compose_rational(&f, &s, &d);
    for i in 0..=40 {
        let t = i as f64 / 40.0;
        let sv = s.eval(t);
        let want = (1.0 - sv).powi(2) * (1.0 - 4.0 * sv / 9.0);
        assert!((g.eval(t) - want).abs() < 1e-13);
        let dv = d.eval(t);
        let r = sv / dv;
        assert!((h.eval(t) - dv.powi(3) * (1.0 - r).powi(2) * (1.0 - 4.0 * r / 9.0)).abs() < 1e-12);
    }
}

// ---------------------------------------------------------------------------
// Metaballs.
// ---------------------------------------------------------------------------

#[test]
fn lone_ball_is_the_sphere_of_half_radius() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut compared = 0;
    for case in 0..60 {
        let dim = if case % 2 == 0 { 2 } else { 3 };
        let c = random_point(&mut rng, dim, -0.3, 0.3);
        let r = rng.gen_range(0.8..2.0);
        let rc = random_cubic(&mut rng, dim, -1.5, 1.5);
        let curve = rc.curve(dim);
        let mb = metaballs(vec![ball(c, r, 1.0)], 0.5);
        let mut st = QueryStats::default();
        let got = intersection_curve_metaballs(&curve, &mb, &opts(), &mut st).unwrap();
        // Closed form: the circle / sphere of radius R/2.
        let reference = sampled_roots(|t| dist(&rc.eval(t), &c) - 0.5 * r, 4000, 1e-5);
        let sphere = Sphere { center: c, radius: 0.5 * r };
        let via_sphere = intersection_curve_sphere(&curve, &sphere, &opts(), &mut QueryStats::default()).unwrap();
        if !reference.ambiguous {
            assert_same_roots(&crossing_params(&got), &reference.roots, 1e-8, &format!("case {case}"));
            assert_same_roots(&crossing_params(&got), &crossing_params(&via_sphere), 1e-8, &format!("case {case} vs sphere"));
            assert!(got.points.iter().all(|p| p.tangent == Some(false)));
            for p in &got.points {
                assert!((dist(&p.point, &c) - 0.5 * r).abs() < 1e-8);
            }
            assert_inside_matches(&got, |t| dist(&rc.eval(t), &c) < 0.5 * r, &format!("case {case}"));
            compared += 1;
        }
        // Distance: the sphere distance with radius R/2, and a sampled reference.
        let d = distance_curve_metaballs(&curve, &mb, &opts(), &mut QueryStats::default()).unwrap();
        let ds = distance_curve_sphere(&curve, &sphere, &opts(), &mut QueryStats::default()).unwrap();
        assert!((d.distance - ds.distance).abs() <= 2.0 * TOL, "case {case}: {} vs {}", d.distance, ds.distance);
        let mut phi = |t: f64| dist(&rc.eval(t), &c) - 0.5 * r;
        let best_i = (0..=2000).min_by(|&a, &b| phi(a as f64 / 2000.0).total_cmp(&phi(b as f64 / 2000.0))).unwrap();
        let (_, m) = golden(((best_i as f64 - 1.0) / 2000.0).max(0.0), ((best_i as f64 + 1.0) / 2000.0).min(1.0), &mut phi);
        assert!((d.distance - m.max(0.0)).abs() < 1e-8, "case {case}: {} vs {}", d.distance, m);
    }
    assert!(compared > 40);
}

/// Random overlapping balls near the origin.
fn random_metaballs(rng: &mut ChaCha8Rng, dim: usize, count: usize) -> Metaballs {
    let mut balls = Vec::new();
    for _ in 0..count {
        let c = random_point(rng, dim, -0.6, 0.6);
        let r = rng.gen_range(0.7..1.4);
        let q = rng.gen_range(0.7..1.5);
        balls.push(ball(c, r, q));
    }
    metaballs(balls, rng.gen_range(0.3..0.6))
}

#[test]
fn overlapping_metaballs_crossings_match_the_sampled_field() {
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let mut compared = 0;
    let mut per_crossing: Vec<f64> = Vec::new();
    for case in 0..80 {
        let dim = if case % 2 == 0 { 2 } else { 3 };
        let count = 2 + case % 2;
        let mb = random_metaballs(&mut rng, dim, count);
        let rc = random_cubic(&mut rng, dim, -1.8, 1.8);
        let curve = rc.curve(dim);
        let mut st = QueryStats::default();
        let got = intersection_curve_metaballs(&curve, &mb, &opts(), &mut st).unwrap();
        let reference = sampled_roots(|t| field(&mb.balls, &rc.eval(t)) - mb.threshold, 6000, 1e-6);
        if reference.ambiguous {
            continue;
        }
        assert_same_roots(&crossing_params(&got), &reference.roots, 1e-8, &format!("case {case}"));
        for p in &got.points {
            assert!((field(&mb.balls, &p.point) - mb.threshold).abs() < 1e-7, "case {case}");
        }
        assert_inside_matches(&got, |t| field(&mb.balls, &rc.eval(t)) >= mb.threshold, &format!("case {case}"));
        assert_eq!(
            got.intersects,
            !reference.roots.is_empty() || field(&mb.balls, &rc.eval(0.5)) >= mb.threshold || !got.inside.is_empty()
        );
        if !got.points.is_empty() {
            per_crossing.push(st.subdivisions as f64 / got.points.len() as f64);
        }
        compared += 1;
    }
    assert!(compared > 50, "{compared}");
    per_crossing.sort_by(|a, b| a.total_cmp(b));
    let median = per_crossing[per_crossing.len() / 2];
    eprintln!("metaballs: median subdivisions per crossing = {median} over {} queries", per_crossing.len());
}

#[test]
fn tangent_to_a_lone_ball_and_to_a_blob() {
    // Lone ball: the line y = R/2 touches the circle of radius R/2 at (0, R/2).
    let r = 1.6;
    let mb = metaballs(vec![ball([0.0, 0.0, 0.0], r, 1.0)], 0.5);
    let line = RefCurve { pts: vec![[-2.0, 0.8, 0.0], [-0.5, 0.8, 0.0], [1.0, 0.8, 0.0], [2.5, 0.8, 0.0]], w: vec![1.0, 1.3, 0.8, 1.0] };
    let got = intersection_curve_metaballs(&line.curve(2), &mb, &opts(), &mut QueryStats::default()).unwrap();
    assert_eq!(got.points.len(), 1, "{got:?}");
    assert_eq!(got.points[0].tangent, Some(true));
    assert!(dist(&got.points[0].point, &[0.0, 0.8, 0.0]) < 1e-4);
    assert!(got.intersects);
    let d = distance_curve_metaballs(&line.curve(2), &mb, &opts(), &mut QueryStats::default()).unwrap();
    assert_eq!(d.distance, 0.0);
    assert!(d.intersects);

    // Two balls: the highest point of the blob, found by nested bisection and
    // golden section on the closed-form field; the horizontal line through it
    // touches once.
    let balls = vec![ball([-0.5, 0.0, 0.0], 1.2, 1.0), ball([0.6, 0.1, 0.0], 1.0, 0.9)];
    let mb = metaballs(balls.clone(), 0.5);
    let top = |x: f64| -> f64 {
        // Largest y with F(x, y) = T above the centers (F decreases upward there).
        let (mut lo, mut hi) = (0.1, 2.0);
        if field(&balls, &[x, lo, 0.0]) < 0.5 {
            return f64::NEG_INFINITY;
        }
        for _ in 0..200 {
            let m = 0.5 * (lo + hi);
            if field(&balls, &[x, m, 0.0]) >= 0.5 {
                lo = m;
            } else {
                hi = m;
            }
        }
        lo
    };
    let (x_top, y_top) = golden(-1.0, 1.0, &mut |x| -top(x));
    let y_top = -y_top;
    let horiz = |y: f64| RefCurve { pts: vec![[-2.0, y, 0.0], [-0.7, y, 0.0], [0.7, y, 0.0], [2.0, y, 0.0]], w: vec![1.0; 4] };
    let got = intersection_curve_metaballs(&horiz(y_top).curve(2), &mb, &opts(), &mut QueryStats::default()).unwrap();
    assert_eq!(got.points.len(), 1, "{got:?}");
    assert_eq!(got.points[0].tangent, Some(true));
    assert!((got.points[0].point[0] - x_top).abs() < 1e-3, "{got:?} vs {x_top}");
    // Slightly above: no contact, and the distance is the gap.
    let gap = 1e-3;
    let above = horiz(y_top + gap).curve(2);
    let got = intersection_curve_metaballs(&above, &mb, &opts(), &mut QueryStats::default()).unwrap();
    assert!(!got.intersects && got.points.is_empty(), "{got:?}");
    let d = distance_curve_metaballs(&above, &mb, &opts(), &mut QueryStats::default()).unwrap();
    assert!((d.distance - gap).abs() < 1e-8, "{} vs {gap}", d.distance);
    let (pa, pb) = d.closest.clone().unwrap();
    assert!((field(&balls, &pb.point) - 0.5).abs() < 1e-9);
    assert!((dist(&pa.point, &pb.point) - d.distance).abs() < 1e-12);
    // Slightly below: two crossings close together.
    let below = horiz(y_top - gap).curve(2);
    let got = intersection_curve_metaballs(&below, &mb, &opts(), &mut QueryStats::default()).unwrap();
    assert_eq!(got.points.len(), 2, "{got:?}");
    assert!(got.points.iter().all(|p| p.tangent == Some(false)));
    assert_eq!(got.inside.len(), 1);
}

#[test]
fn curve_wholly_inside() {
    let balls = vec![ball([0.0, 0.0, 0.0], 2.0, 1.0), ball([0.8, 0.2, 0.1], 1.5, 1.0)];
    let mb = metaballs(balls, 0.5);
    let rc = RefCurve { pts: vec![[-0.2, 0.0, 0.0], [0.1, 0.3, 0.1], [0.4, -0.2, 0.0], [0.6, 0.1, -0.1]], w: vec![1.0, 2.0, 0.7, 1.0] };
    for dim in [2, 3] {
        let curve = rc.curve(dim);
        let got = intersection_curve_metaballs(&curve, &mb, &opts(), &mut QueryStats::default()).unwrap();
        assert!(got.points.is_empty(), "{got:?}");
        assert_eq!(got.inside, vec![[0.0, 1.0]]);
        assert!(got.intersects);
        assert!(touches_curve_metaballs(&curve, &mb, &opts()).maybe);
        let d = distance_curve_metaballs(&curve, &mb, &opts(), &mut QueryStats::default()).unwrap();
        assert_eq!(d.distance, 0.0);
        assert!(d.intersects);
    }
    let e = Ellipsoid { center: [0.2, 0.0, 0.0], radii: [1.5, 0.8, 0.6], axes: random_axes(&mut ChaCha8Rng::seed_from_u64(3), 3), dim: 3 };
    let small =
        RefCurve { pts: vec![[0.1, 0.0, 0.0], [0.2, 0.05, 0.02], [0.3, -0.05, 0.0], [0.35, 0.0, 0.01]], w: vec![1.0, 1.5, 0.8, 1.0] };
    let got = intersection_curve_ellipsoid(&small.curve(3), &e, &opts(), &mut QueryStats::default()).unwrap();
    assert!(got.points.is_empty());
    assert_eq!(got.inside, vec![[0.0, 1.0]]);
    assert!(got.intersects);
    let d = distance_curve_ellipsoid(&small.curve(3), &e, &opts(), &mut QueryStats::default()).unwrap();
    assert_eq!(d.distance, 0.0);
}

#[test]
fn touches_is_never_false_where_they_meet() {
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let mut said_false = 0;
    for case in 0..300 {
        let dim = if case % 2 == 0 { 2 } else { 3 };
        let mb = random_metaballs(&mut rng, dim, 1 + case % 3);
        let rc = random_cubic(&mut rng, dim, -3.0, 3.0);
        let curve = rc.curve(dim);
        let meets = (0..=3000).any(|i| field(&mb.balls, &rc.eval(i as f64 / 3000.0)) >= mb.threshold);
        let maybe = touches_curve_metaballs(&curve, &mb, &opts()).maybe;
        if meets {
            assert!(maybe, "case {case}");
        }
        let inter = intersection_curve_metaballs(&curve, &mb, &opts(), &mut QueryStats::default()).unwrap();
        if inter.intersects {
            assert!(maybe, "case {case}");
        }
        if !maybe {
            said_false += 1;
        }
        // Ellipsoids likewise.
        let e = Ellipsoid {
            center: random_point(&mut rng, dim, -0.5, 0.5),
            radii: [rng.gen_range(0.3..1.5), rng.gen_range(0.3..1.5), rng.gen_range(0.3..1.5)],
            axes: random_axes(&mut rng, dim),
            dim,
        };
        let meets = (0..=3000).any(|i| ellipsoid_implicit(&e, &rc.eval(i as f64 / 3000.0)) <= 0.0);
        if meets {
            assert!(touches_curve_ellipsoid(&curve, &e, &opts()).maybe, "ellipsoid case {case}");
        }
    }
    assert!(said_false > 10, "{said_false}");
    // Far away: the control box misses everything.
    let mb = metaballs(vec![ball([0.0, 0.0, 0.0], 1.0, 1.0), ball([0.5, 0.0, 0.0], 1.0, 1.0)], 0.5);
    let far = RefCurve { pts: vec![[5.0, 5.0, 0.0], [6.0, 5.0, 0.0], [6.0, 6.0, 0.0], [5.0, 6.0, 0.0]], w: vec![1.0; 4] };
    assert!(!touches_curve_metaballs(&far.curve(2), &mb, &opts()).maybe);
    let e = Ellipsoid { center: [0.0; 3], radii: [2.0, 1.0, 1.0], axes: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], dim: 2 };
    assert!(!touches_curve_ellipsoid(&far.curve(2), &e, &opts()).maybe);
    // Inside the support but below the threshold: strength too weak.
    let weak = metaballs(vec![ball([0.0, 0.0, 0.0], 1.0, 0.3)], 0.5);
    let near = RefCurve { pts: vec![[-1.0, 0.0, 0.0], [0.0, 0.1, 0.0], [1.0, 0.0, 0.0]], w: vec![1.0; 3] };
    assert!(!touches_curve_metaballs(&near.curve(2), &weak, &opts()).maybe);
    // Through the support annulus of a lone ball but outside radius R/2.
    let lone = metaballs(vec![ball([0.0, 0.0, 0.0], 1.0, 1.0)], 0.5);
    let chord = RefCurve { pts: vec![[-1.0, 0.7, 0.0], [1.0, 0.7, 0.0]], w: vec![1.0; 2] };
    assert!(!touches_curve_metaballs(&chord.curve(2), &lone, &opts()).maybe);
}

/// Brute-force distance from a curve to the metaball solid in 2D: the
/// iso-contour sampled along rays from every center (all crossings of
/// F = T, bisected), the curve sampled densely, then the best pair polished
/// by nested golden sections over (t, ray angle).
fn brute_force_metaball_distance_2d(rc: &RefCurve, mb: &Metaballs) -> f64 {
    let balls = &mb.balls;
    let t_level = mb.threshold;
    let reach: f64 = balls.iter().map(|b| dist(&b.center, &[0.0; 3]) + b.radius).fold(0.0, f64::max) * 2.0;
    let ray = |c: &V, a: f64, r: f64| [c[0] + r * a.cos(), c[1] + r * a.sin(), 0.0];
    // Contour point near radius r0 along the ray at angle a from c.
    let contour = |c: &V, a: f64, r0: f64| -> Option<f64> {
        let g = |r: f64| field(balls, &ray(c, a, r)) - t_level;
        let mut h = 1e-3;
        for _ in 0..12 {
            let (lo, hi) = ((r0 - h).max(0.0), r0 + h);
            if g(lo) * g(hi) <= 0.0 {
                let (mut lo, mut hi) = (lo, hi);
                let glo = g(lo);
                for _ in 0..100 {
                    let m = 0.5 * (lo + hi);
                    if (g(m) < 0.0) == (glo < 0.0) {
                        lo = m;
                    } else {
                        hi = m;
                    }
                }
                return Some(0.5 * (lo + hi));
            }
            h *= 2.0;
        }
        None
    };
    let mut cloud: Vec<(usize, f64, f64)> = Vec::new();
    for (bi, b) in balls.iter().enumerate() {
        for k in 0..1500 {
            let a = k as f64 / 1500.0 * std::f64::consts::TAU;
            let steps = 1500;
            let mut prev = field(balls, &b.center) - t_level;
            for j in 1..=steps {
                let r = reach * j as f64 / steps as f64;
                let v = field(balls, &ray(&b.center, a, r)) - t_level;
                if v * prev < 0.0 {
                    if let Some(rr) = contour(&b.center, a, r) {
                        cloud.push((bi, a, rr));
                    }
                }
                prev = v;
            }
        }
    }
    let samples: Vec<(f64, V)> = (0..=1500).map(|i| i as f64 / 1500.0).map(|t| (t, rc.eval(t))).collect();
    let mut best = (f64::INFINITY, 0.0, 0usize, 0.0, 0.0);
    for &(bi, a, r) in &cloud {
        let y = ray(&balls[bi].center, a, r);
        for (t, x) in &samples {
            let d = dist(x, &y);
            if d < best.0 {
                best = (d, *t, bi, a, r);
            }
        }
    }
    let (_, t0, bi, a0, r0) = best;
    let c = balls[bi].center;
    let mut inner = |t: f64| -> f64 {
        let x = rc.eval(t);
        let (_, v) = golden(a0 - 0.02, a0 + 0.02, &mut |a| match contour(&c, a, r0) {
            Some(r) => dist(&x, &ray(&c, a, r)),
            None => f64::INFINITY,
        });
        v
    };
    let (_, d) = golden((t0 - 2e-3).max(0.0), (t0 + 2e-3).min(1.0), &mut inner);
    d
}

#[test]
fn distance_to_overlapping_metaballs_2d() {
    let mut rng = ChaCha8Rng::seed_from_u64(41);
    let mut done = 0;
    for case in 0..40 {
        let count = 2 + case % 2;
        let mb = random_metaballs(&mut rng, 2, count);
        let rc = random_cubic(&mut rng, 2, -4.0, 4.0);
        let curve = rc.curve(2);
        let inter = intersection_curve_metaballs(&curve, &mb, &opts(), &mut QueryStats::default()).unwrap();
        if inter.intersects {
            continue;
        }
        let mut st = QueryStats::default();
        let d = distance_curve_metaballs(&curve, &mb, &opts(), &mut st).unwrap();
        let want = brute_force_metaball_distance_2d(&rc, &mb);
        assert!((d.distance - want).abs() < 1e-7, "case {case}: {} vs {want}", d.distance);
        let (pa, pb) = d.closest.clone().unwrap();
        assert!((field(&mb.balls, &pb.point) - mb.threshold).abs() < 1e-8, "case {case}");
        assert!((dist(&pa.point, &rc.eval(pa.param[0]))) < 1e-12);
        assert!((dist(&pa.point, &pb.point) - d.distance).abs() < 1e-12);
        done += 1;
    }
    assert!(done >= 8, "{done}");
    // A curve hugging the neck between two equal balls.
    let mb = metaballs(vec![ball([-0.6, 0.0, 0.0], 1.0, 1.0), ball([0.6, 0.0, 0.0], 1.0, 1.0)], 0.5);
    let rc = RefCurve { pts: vec![[-1.5, 1.2, 0.0], [-0.5, 0.5, 0.0], [0.5, 0.5, 0.0], [1.5, 1.2, 0.0]], w: vec![1.0, 1.2, 1.2, 1.0] };
    let curve = rc.curve(2);
    assert!(!intersection_curve_metaballs(&curve, &mb, &opts(), &mut QueryStats::default()).unwrap().intersects);
    let d = distance_curve_metaballs(&curve, &mb, &opts(), &mut QueryStats::default()).unwrap();
    let want = brute_force_metaball_distance_2d(&rc, &mb);
    assert!((d.distance - want).abs() < 1e-7, "neck: {} vs {want}", d.distance);
}

#[test]
fn distance_to_overlapping_metaballs_3d() {
    let balls = vec![ball([-0.5, 0.0, 0.0], 1.2, 1.0), ball([0.5, 0.2, 0.1], 1.0, 1.2), ball([0.0, 0.6, -0.3], 0.9, 0.8)];
    let mb = metaballs(balls.clone(), 0.45);
    let rc = RefCurve { pts: vec![[-2.0, 1.5, 1.2], [-0.5, 1.2, 0.9], [0.7, 1.6, 1.1], [2.0, 1.0, 1.3]], w: vec![1.0, 0.8, 1.4, 1.0] };
    let curve = rc.curve(3);
    assert!(!intersection_curve_metaballs(&curve, &mb, &opts(), &mut QueryStats::default()).unwrap().intersects);
    let d = distance_curve_metaballs(&curve, &mb, &opts(), &mut QueryStats::default()).unwrap();
    // Reference: the surface as first crossings along rays from each center
    // (dense in angles), the curve densely, then Nelder–Mead on (t, θ, φ).
    let dir = |th: f64, ph: f64| [th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()];
    let hit = |c: &V, u: &V| -> Option<f64> {
        let g = |r: f64| field(&balls, &[c[0] + r * u[0], c[1] + r * u[1], c[2] + r * u[2]]) - 0.45;
        let steps = 400;
        let mut prev = g(0.0);
        for j in 1..=steps {
            let r = 4.0 * j as f64 / steps as f64;
            let v = g(r);
            if prev * v < 0.0 {
                let (mut lo, mut hi) = (r - 4.0 / steps as f64, r);
                for _ in 0..80 {
                    let m = 0.5 * (lo + hi);
                    if (g(m) < 0.0) == (prev < 0.0) {
                        lo = m;
                    } else {
                        hi = m;
                    }
                }
                return Some(0.5 * (lo + hi));
            }
            prev = v;
        }
        None
    };
    let samples: Vec<(f64, V)> = (0..=400).map(|i| i as f64 / 400.0).map(|t| (t, rc.eval(t))).collect();
    let mut best = (f64::INFINITY, vec![0.0; 3], 0usize);
    for (bi, b) in balls.iter().enumerate() {
        for i in 0..=60 {
            for j in 0..120 {
                let (th, ph) = (std::f64::consts::PI * i as f64 / 60.0, std::f64::consts::TAU * j as f64 / 120.0);
                let u = dir(th, ph);
                if let Some(r) = hit(&b.center, &u) {
                    let y = [b.center[0] + r * u[0], b.center[1] + r * u[1], b.center[2] + r * u[2]];
                    for (t, x) in &samples {
                        let dd = dist(x, &y);
                        if dd < best.0 {
                            best = (dd, vec![*t, th, ph], bi);
                        }
                    }
                }
            }
        }
    }
    let c = balls[best.2].center;
    let obj = |p: &[f64]| -> f64 {
        let t = p[0].clamp(0.0, 1.0);
        let u = dir(p[1], p[2]);
        match hit(&c, &u) {
            Some(r) => dist(&rc.eval(t), &[c[0] + r * u[0], c[1] + r * u[1], c[2] + r * u[2]]),
            None => f64::INFINITY,
        }
    };
    let p0 = best.1.clone();
    let simplex = vec![p0.clone(), vec![p0[0] + 0.01, p0[1], p0[2]], vec![p0[0], p0[1] + 0.03, p0[2]], vec![p0[0], p0[1], p0[2] + 0.03]];
    let (_, want) = nelder_mead(simplex, &obj, 600);
    assert!((d.distance - want).abs() < 1e-7, "{} vs {want}", d.distance);
    let (_, pb) = d.closest.unwrap();
    assert!((field(&balls, &pb.point) - 0.45).abs() < 1e-8);
}

#[test]
fn negative_strength_ball_carves_a_hole() {
    let balls = vec![ball([0.0, 0.0, 0.0], 2.0, 1.5), ball([0.3, 0.1, 0.0], 1.0, -1.0)];
    let mb = metaballs(balls.clone(), 0.5);
    let mut rng = ChaCha8Rng::seed_from_u64(111);
    let mut compared = 0;
    for case in 0..40 {
        let rc = random_cubic(&mut rng, 2, -1.8, 1.8);
        let got = intersection_curve_metaballs(&rc.curve(2), &mb, &opts(), &mut QueryStats::default()).unwrap();
        let reference = sampled_roots(|t| field(&balls, &rc.eval(t)) - 0.5, 6000, 1e-6);
        if reference.ambiguous {
            continue;
        }
        assert_same_roots(&crossing_params(&got), &reference.roots, 1e-8, &format!("case {case}"));
        assert_inside_matches(&got, |t| field(&balls, &rc.eval(t)) >= 0.5, &format!("case {case}"));
        compared += 1;
    }
    assert!(compared > 25, "{compared}");
    // A small curve in the hole: the distance to the surrounding solid.
    let rc = RefCurve { pts: vec![[0.27, 0.08, 0.0], [0.3, 0.13, 0.0], [0.33, 0.1, 0.0]], w: vec![1.0, 1.3, 1.0] };
    assert!((0..=20).all(|i| field(&balls, &rc.eval(i as f64 / 20.0)) < 0.5));
    let inter = intersection_curve_metaballs(&rc.curve(2), &mb, &opts(), &mut QueryStats::default()).unwrap();
    assert!(!inter.intersects, "{inter:?}");
    let d = distance_curve_metaballs(&rc.curve(2), &mb, &opts(), &mut QueryStats::default()).unwrap();
    let want = brute_force_metaball_distance_2d(&rc, &mb);
    assert!((d.distance - want).abs() < 1e-7, "{} vs {want}", d.distance);
}

#[test]
fn separate_balls_are_spheres() {
    let balls = vec![ball([-3.0, 0.0, 0.0], 1.0, 1.0), ball([2.0, 1.0, 0.0], 1.5, 2.0), ball([0.0, -4.0, 0.0], 1.0, 0.2)];
    let mb = metaballs(balls, 0.5);
    let rc = RefCurve { pts: vec![[-3.0, 2.0, 0.0], [0.0, 3.0, 0.0], [1.0, -2.0, 0.0], [3.0, 3.0, 0.0]], w: vec![1.0, 0.6, 1.5, 1.0] };
    let d = distance_curve_metaballs(&rc.curve(2), &mb, &opts(), &mut QueryStats::default()).unwrap();
    // Ball 1 alone: f(s) = T/q = 1/4 → s*, radius R sqrt(s*); ball 2 too weak.
    let s_star = {
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..200 {
            let m: f64 = 0.5 * (lo + hi);
            if (1.0 - m).powi(2) * (1.0 - 4.0 * m / 9.0) > 0.25 {
                lo = m;
            } else {
                hi = m;
            }
        }
        lo
    };
    let spheres = [([-3.0, 0.0, 0.0], 0.5), ([2.0, 1.0, 0.0], 1.5 * f64::sqrt(s_star))];
    let mut want = f64::INFINITY;
    for (c, r) in spheres {
        let mut phi = |t: f64| dist(&rc.eval(t), &c) - r;
        let i = (0..=4000).min_by(|&a, &b| phi(a as f64 / 4000.0).total_cmp(&phi(b as f64 / 4000.0))).unwrap();
        let (_, m) = golden(((i as f64 - 1.0) / 4000.0).max(0.0), ((i as f64 + 1.0) / 4000.0).min(1.0), &mut phi);
        want = want.min(m);
    }
    assert!((d.distance - want.max(0.0)).abs() < 1e-8, "{} vs {want}", d.distance);
    // An empty solid.
    let weak = metaballs(vec![ball([0.0; 3], 1.0, 0.2), ball([0.5, 0.0, 0.0], 1.0, 0.2)], 0.5);
    let d = distance_curve_metaballs(&rc.curve(2), &weak, &opts(), &mut QueryStats::default()).unwrap();
    assert!(d.distance.is_infinite() && !d.intersects && d.closest.is_none());
}

#[test]
fn nurbs_like_multi_piece_curve() {
    // Two pieces meeting on the iso-surface of a lone ball: one crossing at the joint.
    let mb = metaballs(vec![ball([0.0; 3], 2.0, 1.0)], 0.5);
    let a = RationalBezierCurve::new(&[[-2.0, 0.0, 0.0], [-1.5, 0.1, 0.0], [-1.0, 0.0, 0.0]], Some(&[1.0, 1.2, 1.0]), 2);
    let b = RationalBezierCurve::new(&[[-1.0, 0.0, 0.0], [-0.5, -0.1, 0.0], [0.0, 0.0, 0.0]], Some(&[1.0, 0.9, 1.0]), 2);
    let curve = Curve { pieces: vec![CurvePiece { bezier: a, t0: 0.0, t1: 0.5 }, CurvePiece { bezier: b, t0: 0.5, t1: 2.0 }] };
    let got = intersection_curve_metaballs(&curve, &mb, &opts(), &mut QueryStats::default()).unwrap();
    assert_eq!(got.points.len(), 1, "{got:?}");
    assert!((got.points[0].param[0] - 0.5).abs() < 1e-9);
    assert_eq!(got.inside.len(), 1);
    assert!((got.inside[0][0] - 0.5).abs() < 1e-9 && got.inside[0][1] == 2.0);
}

// ---------------------------------------------------------------------------
// Ellipsoids.
// ---------------------------------------------------------------------------

fn random_ellipsoid(rng: &mut ChaCha8Rng, dim: usize) -> Ellipsoid {
    Ellipsoid {
        center: random_point(rng, dim, -0.3, 0.3),
        radii: [rng.gen_range(0.4..1.6), rng.gen_range(0.4..1.6), if dim == 3 { rng.gen_range(0.4..1.6) } else { 1.0 }],
        axes: random_axes(rng, dim),
        dim,
    }
}

#[test]
fn rotated_ellipsoid_crossings_match_the_sampled_implicit() {
    let mut rng = ChaCha8Rng::seed_from_u64(51);
    let mut compared = 0;
    let mut per_crossing: Vec<f64> = Vec::new();
    for case in 0..120 {
        let dim = if case % 2 == 0 { 2 } else { 3 };
        let e = random_ellipsoid(&mut rng, dim);
        let rc = random_cubic(&mut rng, dim, -1.8, 1.8);
        let curve = rc.curve(dim);
        let mut st = QueryStats::default();
        let got = intersection_curve_ellipsoid(&curve, &e, &opts(), &mut st).unwrap();
        let reference = sampled_roots(|t| ellipsoid_implicit(&e, &rc.eval(t)), 5000, 1e-5);
        if reference.ambiguous {
            continue;
        }
        assert_same_roots(&crossing_params(&got), &reference.roots, 1e-8, &format!("case {case}"));
        for p in &got.points {
            assert!(ellipsoid_implicit(&e, &p.point).abs() < 1e-7);
            assert!(dist(&p.point, &rc.eval(p.param[0])) < 1e-12);
        }
        assert_inside_matches(&got, |t| ellipsoid_implicit(&e, &rc.eval(t)) < 0.0, &format!("case {case}"));
        if !got.points.is_empty() {
            per_crossing.push(st.subdivisions as f64 / got.points.len() as f64);
        }
        compared += 1;
    }
    assert!(compared > 80);
    per_crossing.sort_by(|a, b| a.total_cmp(b));
    eprintln!("ellipsoid: median subdivisions per crossing = {} over {} queries", per_crossing[per_crossing.len() / 2], per_crossing.len());
}

#[test]
fn tangent_line_to_a_rotated_ellipsoid() {
    let mut rng = ChaCha8Rng::seed_from_u64(61);
    for case in 0..10 {
        let e = random_ellipsoid(&mut rng, 3);
        // A boundary point and a tangent direction there.
        let u = {
            let v = random_point(&mut rng, 3, -1.0, 1.0);
            let n = dot(&v, &v).sqrt();
            [v[0] / n, v[1] / n, v[2] / n]
        };
        let mut p = e.center;
        let mut grad = [0.0; 3];
        for i in 0..3 {
            for c in 0..3 {
                p[c] += e.radii[i] * u[i] * e.axes[i][c];
                grad[c] += u[i] / e.radii[i] * e.axes[i][c];
            }
        }
        let w = random_point(&mut rng, 3, -1.0, 1.0);
        let k = dot(&w, &grad) / dot(&grad, &grad);
        let tdir = [w[0] - k * grad[0], w[1] - k * grad[1], w[2] - k * grad[2]];
        let line = RefCurve {
            pts: (0..4)
                .map(|j| {
                    let s = -1.0 + 2.0 * j as f64 / 3.0;
                    [p[0] + s * tdir[0], p[1] + s * tdir[1], p[2] + s * tdir[2]]
                })
                .collect(),
            w: vec![1.0; 4],
        };
        let got = intersection_curve_ellipsoid(&line.curve(3), &e, &opts(), &mut QueryStats::default()).unwrap();
        assert_eq!(got.points.len(), 1, "case {case}: {got:?}");
        assert_eq!(got.points[0].tangent, Some(true));
        assert!((got.points[0].param[0] - 0.5).abs() < 1e-4, "case {case}: {got:?}");
        let d = distance_curve_ellipsoid(&line.curve(3), &e, &opts(), &mut QueryStats::default()).unwrap();
        assert_eq!(d.distance, 0.0);
        assert!(d.intersects);
        // Moved off along the normal: the distance is the offset.
        let gn = dot(&grad, &grad).sqrt();
        let off = 0.01;
        let moved = RefCurve {
            pts: line.pts.iter().map(|q| [q[0] + off * grad[0] / gn, q[1] + off * grad[1] / gn, q[2] + off * grad[2] / gn]).collect(),
            w: vec![1.0; 4],
        };
        let got = intersection_curve_ellipsoid(&moved.curve(3), &e, &opts(), &mut QueryStats::default()).unwrap();
        assert!(!got.intersects);
        let d = distance_curve_ellipsoid(&moved.curve(3), &e, &opts(), &mut QueryStats::default()).unwrap();
        assert!((d.distance - off).abs() < 1e-9, "case {case}: {}", d.distance);
    }
}

/// The ellipse as four exact rational quadratic quarter arcs.
fn ellipse_arcs(e: &Ellipsoid) -> Vec<RefCurve> {
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let at = |u: f64, v: f64| -> V {
        let mut p = e.center;
        for c in 0..3 {
            p[c] += u * e.radii[0] * e.axes[0][c] + v * e.radii[1] * e.axes[1][c];
        }
        p
    };
    let corners = [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0), (1.0, 0.0)];
    (0..4)
        .map(|k| {
            let (a, b) = (corners[k], corners[k + 1]);
            RefCurve { pts: vec![at(a.0, a.1), at(a.0 + b.0, a.1 + b.1), at(b.0, b.1)], w: vec![1.0, s, 1.0] }
        })
        .collect()
}

#[test]
fn ellipse_as_rational_arcs_lies_on_the_boundary() {
    let mut rng = ChaCha8Rng::seed_from_u64(71);
    let e = random_ellipsoid(&mut rng, 2);
    let arcs = ellipse_arcs(&e);
    for a in &arcs {
        for i in 0..=20 {
            assert!(ellipsoid_implicit(&e, &a.eval(i as f64 / 20.0)).abs() < 1e-13);
        }
    }
    let pieces = arcs
        .iter()
        .enumerate()
        .map(|(k, a)| CurvePiece { bezier: RationalBezierCurve::new(&a.pts, Some(&a.w), 2), t0: k as f64, t1: k as f64 + 1.0 })
        .collect();
    let curve = Curve { pieces };
    let got = intersection_curve_ellipsoid(&curve, &e, &opts(), &mut QueryStats::default()).unwrap();
    assert!(got.intersects);
    assert!(got.points.is_empty(), "{got:?}");
    assert_eq!(got.inside, vec![[0.0, 4.0]]);
    let d = distance_curve_ellipsoid(&curve, &e, &opts(), &mut QueryStats::default()).unwrap();
    assert_eq!(d.distance, 0.0);
}

#[test]
fn distance_to_a_rotated_ellipse_2d() {
    let mut rng = ChaCha8Rng::seed_from_u64(81);
    let mut done = 0;
    for case in 0..30 {
        let e = random_ellipsoid(&mut rng, 2);
        let rc = random_cubic(&mut rng, 2, -3.5, 3.5);
        let curve = rc.curve(2);
        let inter = intersection_curve_ellipsoid(&curve, &e, &opts(), &mut QueryStats::default()).unwrap();
        let mut st = QueryStats::default();
        let d = distance_curve_ellipsoid(&curve, &e, &opts(), &mut st).unwrap();
        if inter.intersects {
            assert_eq!(d.distance, 0.0);
            continue;
        }
        // Brute force: the ellipse densely from its exact rational arcs, the
        // curve densely, then nested golden sections on (t, arc parameter).
        let arcs = ellipse_arcs(&e);
        let samples: Vec<(f64, V)> = (0..=1500).map(|i| i as f64 / 1500.0).map(|t| (t, rc.eval(t))).collect();
        let mut best = (f64::INFINITY, 0.0, 0usize, 0.0);
        for (k, a) in arcs.iter().enumerate() {
            for j in 0..=500 {
                let u = j as f64 / 500.0;
                let y = a.eval(u);
                for (t, x) in &samples {
                    let dd = dist(x, &y);
                    if dd < best.0 {
                        best = (dd, *t, k, u);
                    }
                }
            }
        }
        let (_, t0, k, u0) = best;
        // Polish on the arc and its neighbours (the foot may cross an arc end).
        let foot_dist = |x: &V| -> f64 {
            let mut m = f64::INFINITY;
            for dk in [3usize, 0, 1] {
                let a = &arcs[(k + dk) % 4];
                let (lo, hi) = if dk == 0 { ((u0 - 0.01).max(0.0), (u0 + 0.01).min(1.0)) } else { (0.0, 1.0) };
                let (_, v) = golden(lo, hi, &mut |u| dist(x, &a.eval(u)));
                m = m.min(v);
            }
            m
        };
        let (_, want) = golden((t0 - 2e-3).max(0.0), (t0 + 2e-3).min(1.0), &mut |t| foot_dist(&rc.eval(t)));
        assert!((d.distance - want).abs() < 1e-8, "case {case}: {} vs {want}", d.distance);
        let (pa, pb) = d.closest.unwrap();
        assert!(ellipsoid_implicit(&e, &pb.point).abs() < 1e-12);
        assert!((dist(&pa.point, &pb.point) - d.distance).abs() < 1e-12);
        done += 1;
    }
    assert!(done > 10, "{done}");
}

#[test]
fn distance_to_a_rotated_ellipsoid_3d() {
    let mut rng = ChaCha8Rng::seed_from_u64(91);
    let mut done = 0;
    for case in 0..16 {
        let e = random_ellipsoid(&mut rng, 3);
        let rc = random_cubic(&mut rng, 3, -3.0, 3.0);
        let curve = rc.curve(3);
        let inter = intersection_curve_ellipsoid(&curve, &e, &opts(), &mut QueryStats::default()).unwrap();
        if inter.intersects {
            continue;
        }
        let d = distance_curve_ellipsoid(&curve, &e, &opts(), &mut QueryStats::default()).unwrap();
        let surf = |th: f64, ph: f64| -> V {
            let u = [th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()];
            let mut p = e.center;
            for i in 0..3 {
                for c in 0..3 {
                    p[c] += e.radii[i] * u[i] * e.axes[i][c];
                }
            }
            p
        };
        let samples: Vec<(f64, V)> = (0..=300).map(|i| i as f64 / 300.0).map(|t| (t, rc.eval(t))).collect();
        let mut best = (f64::INFINITY, vec![0.0; 3]);
        for i in 0..=90 {
            for j in 0..180 {
                let (th, ph) = (std::f64::consts::PI * i as f64 / 90.0, std::f64::consts::TAU * j as f64 / 180.0);
                let y = surf(th, ph);
                for (t, x) in &samples {
                    let dd = dist(x, &y);
                    if dd < best.0 {
                        best = (dd, vec![*t, th, ph]);
                    }
                }
            }
        }
        let obj = |p: &[f64]| dist(&rc.eval(p[0].clamp(0.0, 1.0)), &surf(p[1], p[2]));
        let p0 = best.1.clone();
        let simplex =
            vec![p0.clone(), vec![p0[0] + 0.005, p0[1], p0[2]], vec![p0[0], p0[1] + 0.02, p0[2]], vec![p0[0], p0[1], p0[2] + 0.02]];
        let (_, want) = nelder_mead(simplex, &obj, 800);
        assert!((d.distance - want).abs() < 1e-7, "case {case}: {} vs {want}", d.distance);
        assert!(d.distance <= want + 1e-9, "case {case}: not the minimum");
        done += 1;
    }
    assert!(done >= 6, "{done}");
}

#[test]
fn ellipsoid_sphere_agrees_with_the_sphere_kernels() {
    // An ellipsoid with equal radii and rotated axes is a sphere.
    let mut rng = ChaCha8Rng::seed_from_u64(101);
    for case in 0..30 {
        let dim = 2 + case % 2;
        let c = random_point(&mut rng, dim, -0.3, 0.3);
        let r = rng.gen_range(0.5..1.5);
        let e = Ellipsoid { center: c, radii: [r, r, r], axes: random_axes(&mut rng, dim), dim };
        let s = Sphere { center: c, radius: r };
        let rc = random_cubic(&mut rng, dim, -2.0, 2.0);
        let curve = rc.curve(dim);
        let a = intersection_curve_ellipsoid(&curve, &e, &opts(), &mut QueryStats::default()).unwrap();
        let b = intersection_curve_sphere(&curve, &s, &opts(), &mut QueryStats::default()).unwrap();
        assert_same_roots(&crossing_params(&a), &crossing_params(&b), 1e-9, &format!("case {case}"));
        let da = distance_curve_ellipsoid(&curve, &e, &opts(), &mut QueryStats::default()).unwrap();
        let db = distance_curve_sphere(&curve, &s, &opts(), &mut QueryStats::default()).unwrap();
        assert!((da.distance - db.distance).abs() < 2.0 * TOL, "case {case}: {} vs {}", da.distance, db.distance);
    }
}
