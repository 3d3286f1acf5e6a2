//! Surfaces against balls: `touches` and `intersect` (curves and touching
//! points), checked against references written here and independent of the
//! library:
//!
//! - patches are evaluated by direct sums of the Bernstein basis in power
//!   form (NURBS by Cox–de Boor recursion), partial derivatives by central
//!   differences; nothing calls the kernel's evaluators;
//! - curve counts, closedness and which crossing belongs to which curve come
//!   from marching squares on a dense uv grid of e(u, v) = |S - c|² - R²
//!   (saddle cells decided by the center value, crossings polished by
//!   bisection along the grid edges), trusted only where two grid
//!   resolutions agree;
//! - closed forms: a planar patch meets a ball in an exact circle (which
//!   arcs of it lie in the patch is decided by inverting the planar map
//!   along the circle), a ball tangent to a plane patch touches it at the
//!   foot of the center, a ball centered on the axis of a cylinder meets it
//!   in two circles, a ball inside a cylinder touching its wall touches it
//!   once;
//! - chord errors: each chord midpoint's distance to the true curve is
//!   found by projecting onto e = 0 and minimizing along the curve;
//! - the shared workload W7 against its expected curve counts.
//!
//! `touches` is checked on every case: never false where the shapes meet.

use bezclip::query::intersection::intersection_surface_sphere::intersection_surface_sphere;
use bezclip::query::touches::touches_surface_sphere::{patch_may_touch_sphere, sphere_test_numerator_surface, touches_surface_sphere};
use bezclip::query::SurfaceIntersectResult;
use bezclip::query::{QueryOptions, QueryStats};
use bezclip::shape::{Shape, Sphere};
use bezclip::surface::{RationalBezierSurface, Surface};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Value};

mod support;
use support::{add, cross, dist, dot, norm, scale, sub, unit};

type V = [f64; 3];

const TOL: f64 = 1e-9;

fn binom(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

// ---------------------------------------------------------------------------
// Independent surfaces.
// ---------------------------------------------------------------------------

/// A parametric surface on its domain [u0, u1] × [v0, v1].
trait RefSurface {
    fn eval(&self, u: f64, v: f64) -> V;
    fn domain(&self) -> [[f64; 2]; 2];
    /// Central-difference partials (clamped to the domain).
    fn partials(&self, u: f64, v: f64) -> (V, V) {
        let [[u0, u1], [v0, v1]] = self.domain();
        let h = 1e-6;
        let (ua, ub) = ((u - h * (u1 - u0)).max(u0), (u + h * (u1 - u0)).min(u1));
        let (va, vb) = ((v - h * (v1 - v0)).max(v0), (v + h * (v1 - v0)).min(v1));
        let su = scale(&sub(&self.eval(ub, v), &self.eval(ua, v)), 1.0 / (ub - ua));
        let sv = scale(&sub(&self.eval(u, vb), &self.eval(u, va)), 1.0 / (vb - va));
        (su, sv)
    }
}

/// A rational Bézier patch, evaluated as Σ w P B_i(u) B_j(v) / Σ w B_i B_j
/// with the basis in power form.
#[derive(Clone)]
struct RefPatch {
    p: Vec<Vec<V>>,
    w: Vec<Vec<f64>>,
}

impl RefPatch {
    fn kernel(&self) -> Surface {
        Surface::from_bezier(RationalBezierSurface::new(&self.p, Some(&self.w)))
    }
    fn bezier(&self) -> RationalBezierSurface {
        RationalBezierSurface::new(&self.p, Some(&self.w))
    }
    fn control_points(&self) -> Vec<V> {
        self.p.iter().flatten().copied().collect()
    }
}

fn bernstein(n: usize, i: usize, t: f64) -> f64 {
    binom(n, i) * t.powi(i as i32) * (1.0 - t).powi((n - i) as i32)
}

impl RefSurface for RefPatch {
    fn eval(&self, u: f64, v: f64) -> V {
        let (m, n) = (self.p.len() - 1, self.p[0].len() - 1);
        let mut num = [0.0; 3];
        let mut den = 0.0;
        for i in 0..=m {
            for j in 0..=n {
                let b = bernstein(m, i, u) * bernstein(n, j, v) * self.w[i][j];
                num = add(&num, &scale(&self.p[i][j], b));
                den += b;
            }
        }
        scale(&num, 1.0 / den)
    }
    fn domain(&self) -> [[f64; 2]; 2] {
        [[0.0, 1.0], [0.0, 1.0]]
    }
}

/// A NURBS surface by Cox–de Boor recursion.
struct RefNurbs {
    du: usize,
    dv: usize,
    ku: Vec<f64>,
    kv: Vec<f64>,
    p: Vec<Vec<V>>,
    w: Vec<Vec<f64>>,
}

fn cox_de_boor(k: &[f64], i: usize, p: usize, t: f64) -> f64 {
    if p == 0 {
        return if k[i] <= t && t < k[i + 1] { 1.0 } else { 0.0 };
    }
    let mut r = 0.0;
    if k[i + p] > k[i] {
        r += (t - k[i]) / (k[i + p] - k[i]) * cox_de_boor(k, i, p - 1, t);
    }
    if k[i + p + 1] > k[i + 1] {
        r += (k[i + p + 1] - t) / (k[i + p + 1] - k[i + 1]) * cox_de_boor(k, i + 1, p - 1, t);
    }
    r
}

impl RefNurbs {
    fn json(&self) -> Value {
        json!({ "type": "nurbs_surface", "degree_u": self.du, "degree_v": self.dv, "knots_u": self.ku, "knots_v": self.kv,
                "points": self.p, "weights": self.w })
    }
}

impl RefSurface for RefNurbs {
    fn eval(&self, u: f64, v: f64) -> V {
        let [[u0, u1], [v0, v1]] = self.domain();
        // The half-open basis vanishes at the far end: evaluate just inside.
        let u = u.min(u1 - 1e-14 * (u1 - u0));
        let v = v.min(v1 - 1e-14 * (v1 - v0));
        let mut num = [0.0; 3];
        let mut den = 0.0;
        for i in 0..self.p.len() {
            let bu = cox_de_boor(&self.ku, i, self.du, u);
            if bu == 0.0 {
                continue;
            }
            for j in 0..self.p[0].len() {
                let b = bu * cox_de_boor(&self.kv, j, self.dv, v) * self.w[i][j];
                num = add(&num, &scale(&self.p[i][j], b));
                den += b;
            }
        }
        scale(&num, 1.0 / den)
    }
    fn domain(&self) -> [[f64; 2]; 2] {
        let (nu, nv) = (self.p.len(), self.p[0].len());
        [[self.ku[self.du], self.ku[nu]], [self.kv[self.dv], self.kv[nv]]]
    }
}

fn gap(s: &dyn RefSurface, sph: &Sphere, u: f64, v: f64) -> f64 {
    let d = sub(&s.eval(u, v), &sph.center);
    dot(&d, &d) - sph.radius * sph.radius
}

// ---------------------------------------------------------------------------
// Marching squares.
// ---------------------------------------------------------------------------

/// One component of the zero set on the grid.
struct RefComponent {
    closed: bool,
    /// Crossings on grid edges (uv, point), polished by bisection.
    crossings: Vec<([f64; 2], V)>,
}

struct RefTopology {
    components: Vec<RefComponent>,
    /// Some grid value is negative (part of the surface inside the ball).
    any_inside: bool,
}

struct Dsu(Vec<usize>);
impl Dsu {
    fn find(&mut self, x: usize) -> usize {
        let mut r = x;
        while self.0[r] != r {
            r = self.0[r];
        }
        let mut y = x;
        while self.0[y] != r {
            let next = self.0[y];
            self.0[y] = r;
            y = next;
        }
        r
    }
    fn union(&mut self, a: usize, b: usize) {
        let (a, b) = (self.find(a), self.find(b));
        self.0[a] = b;
    }
}

fn bisect(f: &dyn Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let fa = f(a);
    for _ in 0..60 {
        let m = 0.5 * (a + b);
        if (f(m) < 0.0) == (fa < 0.0) {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

fn marching_squares(s: &dyn RefSurface, sph: &Sphere, g: usize) -> RefTopology {
    let [[u0, u1], [v0, v1]] = s.domain();
    let uu = |i: usize| u0 + (u1 - u0) * i as f64 / g as f64;
    let vv = |j: usize| v0 + (v1 - v0) * j as f64 / g as f64;
    let f: Vec<Vec<f64>> = (0..=g).map(|i| (0..=g).map(|j| gap(s, sph, uu(i), vv(j))).collect()).collect();
    let neg = |x: f64| x < 0.0;
    // Edge ids: horizontal (i, j)-(i+1, j), then vertical (i, j)-(i, j+1).
    let h_id = |i: usize, j: usize| i * (g + 1) + j;
    let v_id = |i: usize, j: usize| g * (g + 1) + i * g + j;
    let n_edges = 2 * g * (g + 1);
    let mut crossing = vec![false; n_edges];
    for i in 0..g {
        for j in 0..=g {
            crossing[h_id(i, j)] = neg(f[i][j]) != neg(f[i + 1][j]);
        }
    }
    for i in 0..=g {
        for j in 0..g {
            crossing[v_id(i, j)] = neg(f[i][j]) != neg(f[i][j + 1]);
        }
    }
    let mut dsu = Dsu((0..n_edges).collect());
    for i in 0..g {
        for j in 0..g {
            let (b, t, l, r) = (h_id(i, j), h_id(i, j + 1), v_id(i, j), v_id(i + 1, j));
            let on: Vec<usize> = [b, r, t, l].into_iter().filter(|&e| crossing[e]).collect();
            if on.len() == 2 {
                dsu.union(on[0], on[1]);
            } else if on.len() == 4 {
                let center = gap(s, sph, 0.5 * (uu(i) + uu(i + 1)), 0.5 * (vv(j) + vv(j + 1)));
                if neg(center) == neg(f[i][j]) {
                    // Corner (i, j) joins (i+1, j+1) through the center.
                    dsu.union(b, r);
                    dsu.union(l, t);
                } else {
                    dsu.union(b, l);
                    dsu.union(r, t);
                }
            }
        }
    }
    let mut by_root: std::collections::BTreeMap<usize, RefComponent> = Default::default();
    for e in 0..n_edges {
        if !crossing[e] {
            continue;
        }
        let (uv, boundary) = if e < g * (g + 1) {
            let (i, j) = (e / (g + 1), e % (g + 1));
            let u = bisect(&|u| gap(s, sph, u, vv(j)), uu(i), uu(i + 1));
            ([u, vv(j)], j == 0 || j == g)
        } else {
            let k = e - g * (g + 1);
            let (i, j) = (k / g, k % g);
            let v = bisect(&|v| gap(s, sph, uu(i), v), vv(j), vv(j + 1));
            ([uu(i), v], i == 0 || i == g)
        };
        let root = dsu.find(e);
        let c = by_root.entry(root).or_insert(RefComponent { closed: true, crossings: Vec::new() });
        c.closed &= !boundary;
        c.crossings.push((uv, s.eval(uv[0], uv[1])));
    }
    let any_inside = f.iter().flatten().any(|&x| x < 0.0);
    RefTopology { components: by_root.into_values().collect(), any_inside }
}

/// The reference topology where two resolutions agree on the count and
/// the closedness, else None (a near-tangent configuration the grid cannot
/// decide).
fn trusted_topology(s: &dyn RefSurface, sph: &Sphere, g: usize) -> Option<RefTopology> {
    let a = marching_squares(s, sph, g);
    let b = marching_squares(s, sph, 2 * g + 1);
    let closed = |t: &RefTopology| {
        let mut c: Vec<bool> = t.components.iter().map(|c| c.closed).collect();
        c.sort();
        c
    };
    (a.components.len() == b.components.len() && closed(&a) == closed(&b)).then_some(b)
}

/// Each reference component's crossings lie on one kernel curve (nearest
/// vertex within the longest chord), different components on different
/// curves, every curve is some component's, and closedness agrees.
fn check_topology(res: &SurfaceIntersectResult, topo: &RefTopology, what: &str) {
    assert_eq!(
        res.curves.len(),
        topo.components.len(),
        "{what}: curve count (closed: {:?} vs ref {:?})",
        res.curves.iter().map(|c| c.closed).collect::<Vec<_>>(),
        topo.components.iter().map(|c| c.closed).collect::<Vec<_>>()
    );
    let mut owner = vec![usize::MAX; res.curves.len()];
    for (k, comp) in topo.components.iter().enumerate() {
        let mut mine: Option<usize> = None;
        for (_, p) in comp.crossings.iter().step_by(1 + comp.crossings.len() / 200) {
            let (mut best, mut bd) = (usize::MAX, f64::INFINITY);
            for (ci, c) in res.curves.iter().enumerate() {
                for q in &c.xyz {
                    let d = dist(p, q);
                    if d < bd {
                        (best, bd) = (ci, d);
                    }
                }
            }
            let c = &res.curves[best];
            let longest = (1..c.xyz.len()).map(|i| dist(&c.xyz[i - 1], &c.xyz[i])).fold(dist(&c.xyz[0], &c.xyz[c.xyz.len() - 1]), f64::max);
            assert!(bd <= longest + 1e-9, "{what}: reference crossing {p:?} is {bd:e} from every curve (longest chord {longest:e})");
            match mine {
                None => mine = Some(best),
                Some(m) => assert_eq!(m, best, "{what}: one reference component lies on two curves"),
            }
        }
        let m = mine.unwrap();
        assert_eq!(owner[m], usize::MAX, "{what}: two reference components on one curve");
        owner[m] = k;
        assert_eq!(res.curves[m].closed, comp.closed, "{what}: closedness of curve {m}");
    }
}

// ---------------------------------------------------------------------------
// Accuracy of vertices, chords and points.
// ---------------------------------------------------------------------------

/// Projects (u, v) onto e = 0 along the uv gradient of e.
fn project(s: &dyn RefSurface, sph: &Sphere, mut uv: [f64; 2]) -> [f64; 2] {
    let [[u0, u1], [v0, v1]] = s.domain();
    for _ in 0..60 {
        let p = s.eval(uv[0], uv[1]);
        let d = sub(&p, &sph.center);
        let e = dot(&d, &d) - sph.radius * sph.radius;
        let (su, sv) = s.partials(uv[0], uv[1]);
        let g = [2.0 * dot(&d, &su), 2.0 * dot(&d, &sv)];
        let gg = g[0] * g[0] + g[1] * g[1];
        if gg == 0.0 {
            break;
        }
        let step = [e * g[0] / gg, e * g[1] / gg];
        uv = [(uv[0] - step[0]).clamp(u0, u1), (uv[1] - step[1]).clamp(v0, v1)];
        if step[0].abs().max(step[1].abs()) < 1e-16 {
            break;
        }
    }
    uv
}

/// Distance from `m` to the true intersection curve near the uv point
/// `uv0`: project onto the curve, then minimize the distance along it
/// (golden section over offsets along the curve's uv tangent, each
/// re-projected) within `reach`.
fn distance_to_curve(s: &dyn RefSurface, sph: &Sphere, m: &V, uv0: [f64; 2], reach: f64) -> f64 {
    let q0 = project(s, sph, uv0);
    let p = s.eval(q0[0], q0[1]);
    let (su, sv) = s.partials(q0[0], q0[1]);
    let d = sub(&p, &sph.center);
    let g = [dot(&d, &su), dot(&d, &sv)];
    let gn = (g[0] * g[0] + g[1] * g[1]).sqrt();
    let t = [-g[1] / gn, g[0] / gn];
    let f = |sig: f64| {
        let q = project(s, sph, [q0[0] + sig * t[0], q0[1] + sig * t[1]]);
        dist(&s.eval(q[0], q[1]), m)
    };
    let (mut a, mut b) = (-reach, reach);
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let (mut x1, mut x2) = (b - r * (b - a), a + r * (b - a));
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..60 {
        if f1 < f2 {
            b = x2;
            (x2, f2) = (x1, f1);
            x1 = b - r * (b - a);
            f1 = f(x1);
        } else {
            a = x1;
            (x1, f1) = (x2, f2);
            x2 = a + r * (b - a);
            f2 = f(x2);
        }
    }
    f1.min(f2).min(dist(&p, m))
}

/// Chords accepted as ill-conditioned (see [`check_accuracy`]).
static ILL_CONDITIONED: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// sin θ of the angle between the surface and the sphere at uv.
fn grazing_sine(s: &dyn RefSurface, sph: &Sphere, uv: [f64; 2]) -> f64 {
    let (su, sv) = s.partials(uv[0], uv[1]);
    let n = unit(&cross(&su, &sv));
    let r = unit(&sub(&s.eval(uv[0], uv[1]), &sph.center));
    norm(&cross(&n, &r))
}

/// Every vertex on the surface at its parameters and on the sphere, every
/// `stride`-th chord (and every closing chord) within `tol` of the curve,
/// every touching point on both shapes; returns the largest chord error.
fn check_accuracy(s: &dyn RefSurface, sph: &Sphere, res: &SurfaceIntersectResult, tol: f64, stride: usize, what: &str) -> f64 {
    let mut worst = 0.0f64;
    for (ci, c) in res.curves.iter().enumerate() {
        assert_eq!(c.uv.len(), c.xyz.len());
        assert!(c.xyz.len() >= 2, "{what}: curve {ci} has {} vertices", c.xyz.len());
        for (uv, p) in c.uv.iter().zip(&c.xyz) {
            let q = s.eval(uv[0], uv[1]);
            assert!(dist(&q, p) <= tol, "{what}: vertex {p:?} is {:e} from S{uv:?}", dist(&q, p));
            let g = (dist(p, &sph.center) - sph.radius).abs();
            assert!(g <= tol, "{what}: vertex {p:?} is {g:e} off the sphere");
        }
        let n = c.xyz.len();
        let chords = if c.closed { n } else { n - 1 };
        for k in (0..chords).filter(|k| k % stride == 0 || *k == n - 1) {
            let (i, j) = (k, (k + 1) % n);
            let m = scale(&add(&c.xyz[i], &c.xyz[j]), 0.5);
            let uvm = [0.5 * (c.uv[i][0] + c.uv[j][0]), 0.5 * (c.uv[i][1] + c.uv[j][1])];
            let reach = (c.uv[i][0] - c.uv[j][0]).hypot(c.uv[i][1] - c.uv[j][1]);
            let e = distance_to_curve(s, sph, &m, uvm, reach);
            if e <= tol {
                worst = worst.max(e);
                continue;
            }
            // Where the surface meets the sphere at a grazing angle θ, a
            // point within the tolerance of the sphere may lie tol / sin θ
            // from the exact curve: there the chord must be within the
            // tolerance of both shapes, and within 2·tol / sin θ of the curve.
            let sin = grazing_sine(s, sph, project(s, sph, uvm));
            let on_sphere = (dist(&m, &sph.center) - sph.radius).abs();
            let on_surface = dist(&s.eval(uvm[0], uvm[1]), &m);
            assert!(
                sin < 0.05 && on_sphere <= tol && on_surface <= tol && e <= 2.0 * tol / sin,
                "{what}: chord {k} of curve {ci} ({n} vertices) has midpoint error {e:e} (sin θ {sin:e}, {on_sphere:e} off the sphere)"
            );
            ILL_CONDITIONED.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        }
    }
    for p in &res.points {
        assert_eq!(p.tangent, Some(true), "{what}: a touching point is tangent");
        let q = s.eval(p.param[0], p.param[1]);
        assert!(dist(&q, &p.point) <= tol, "{what}: point off its parameters");
        let g = (dist(&p.point, &sph.center) - sph.radius).abs();
        assert!(g <= tol, "{what}: touching point {:e} off the sphere", g);
    }
    worst
}

fn run(surface: &Surface, sph: &Sphere, tol: f64) -> SurfaceIntersectResult {
    let mut stats = QueryStats::default();
    let res = intersection_surface_sphere(surface, sph, &QueryOptions::with_tolerance(tol), &mut stats).expect("the kernel answers");
    // `touches` never says false where the shapes meet.
    let meet = res.intersects;
    let maybe = touches_surface_sphere(surface, sph, &QueryOptions::with_tolerance(tol)).maybe;
    assert!(maybe || !meet, "touches said false where intersect found contact");
    res
}

// ---------------------------------------------------------------------------
// Plane patches: exact circles.
// ---------------------------------------------------------------------------

/// A planar rational bicubic patch: in-plane coordinates i/3, j/3 plus a
/// jitter, mapped into the plane through `o` spanned by e1, e2.
struct Plane {
    o: V,
    e1: V,
    e2: V,
    n: V,
}

fn tilted_plane() -> Plane {
    let n = unit(&[0.3, -0.2, 1.0]);
    let e1 = unit(&cross(&[0.0, 1.0, 0.0], &n));
    let e2 = cross(&n, &e1);
    Plane { o: [0.2, -0.1, 0.4], e1, e2, n }
}

fn plane_patch(pl: &Plane, jitter: f64, rng: &mut ChaCha8Rng) -> RefPatch {
    let mut p = vec![vec![[0.0; 3]; 4]; 4];
    let mut w = vec![vec![1.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            let x = i as f64 / 3.0 + jitter * rng.gen_range(-1.0..1.0);
            let y = j as f64 / 3.0 + jitter * rng.gen_range(-1.0..1.0);
            p[i][j] = add(&pl.o, &add(&scale(&pl.e1, x), &scale(&pl.e2, y)));
            w[i][j] = rng.gen_range(0.6..1.8);
        }
    }
    RefPatch { p, w }
}

/// In-plane coordinates of a point of the plane.
fn plane_xy(pl: &Plane, p: &V) -> [f64; 2] {
    let d = sub(p, &pl.o);
    [dot(&d, &pl.e1), dot(&d, &pl.e2)]
}

/// The patch's outline in plane coordinates: its four edge curves, densely
/// sampled, as one closed polygon.
fn outline(s: &RefPatch, pl: &Plane) -> Vec<[f64; 2]> {
    let k = 1500;
    let mut out = Vec::with_capacity(4 * k);
    for t in 0..k {
        let f = t as f64 / k as f64;
        out.push(plane_xy(pl, &s.eval(f, 0.0)));
    }
    for t in 0..k {
        out.push(plane_xy(pl, &s.eval(1.0, t as f64 / k as f64)));
    }
    for t in 0..k {
        out.push(plane_xy(pl, &s.eval(1.0 - t as f64 / k as f64, 1.0)));
    }
    for t in 0..k {
        out.push(plane_xy(pl, &s.eval(0.0, 1.0 - t as f64 / k as f64)));
    }
    out
}

/// Winding number of a closed polygon around q (the patch region is the
/// inside of its outline: the planar map is one to one).
fn winding(poly: &[[f64; 2]], q: [f64; 2]) -> i32 {
    let mut w = 0;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        let side = (b[0] - a[0]) * (q[1] - a[1]) - (q[0] - a[0]) * (b[1] - a[1]);
        if a[1] <= q[1] && b[1] > q[1] && side > 0.0 {
            w += 1;
        } else if a[1] > q[1] && b[1] <= q[1] && side < 0.0 {
            w -= 1;
        }
    }
    w
}

/// The arcs of the circle (center `foot` in plane coordinates, radius rho)
/// inside the patch: (number of arcs, whole circle inside, inside angle).
fn circle_arcs_in_patch(s: &RefPatch, pl: &Plane, foot: [f64; 2], rho: f64) -> (usize, bool, f64) {
    let k = 8000;
    let poly = outline(s, pl);
    let inside: Vec<bool> = (0..k)
        .map(|t| {
            let th = 2.0 * std::f64::consts::PI * t as f64 / k as f64;
            winding(&poly, [foot[0] + rho * th.cos(), foot[1] + rho * th.sin()]) != 0
        })
        .collect();
    let runs = (0..k).filter(|&t| inside[t] && !inside[(t + k - 1) % k]).count();
    let all = inside.iter().all(|&x| x);
    let share = inside.iter().filter(|&&x| x).count() as f64 / k as f64;
    (if all { 1 } else { runs }, all, share * 2.0 * std::f64::consts::PI)
}

#[test]
fn plane_patch_meets_a_ball_in_an_exact_circle() {
    let pl = tilted_plane();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let s = plane_patch(&pl, 0.06, &mut rng);
    let surface = s.kernel();
    // (in-plane center, height above the plane, radius)
    let cases =
        [([0.5, 0.5], 0.1, 0.25), ([0.45, 0.55], -0.2, 0.3), ([0.0, 0.5], 0.15, 0.35), ([0.5, 0.5], 0.05, 0.61), ([1.02, 1.0], 0.0, 0.2)];
    for (k, &(xy, h, r)) in cases.iter().enumerate() {
        let center = add(&pl.o, &add(&add(&scale(&pl.e1, xy[0]), &scale(&pl.e2, xy[1])), &scale(&pl.n, h)));
        let sph = Sphere { center, radius: r };
        let rho = (r * r - h * h).sqrt();
        let res = run(&surface, &sph, TOL);
        let what = format!("plane case {k}");
        let (arcs, whole, angle) = circle_arcs_in_patch(&s, &pl, xy, rho);
        assert_eq!(res.curves.len(), arcs, "{what}: arcs");
        assert!(res.points.is_empty(), "{what}: no touching points");
        assert!(res.intersects);
        for c in &res.curves {
            assert_eq!(c.closed, whole, "{what}: closed exactly when the circle is inside the patch");
            let n = c.xyz.len();
            for p in &c.xyz {
                let dp = dot(&sub(p, &pl.o), &pl.n).abs();
                assert!(dp <= TOL, "{what}: vertex {dp:e} off the plane");
                assert!((dist(p, &center) - r).abs() <= TOL, "{what}: vertex off the sphere");
            }
            // Every chord midpoint within the tolerance of the circle (closed form).
            let chords = if c.closed { n } else { n - 1 };
            for i in 0..chords {
                let m = scale(&add(&c.xyz[i], &c.xyz[(i + 1) % n]), 0.5);
                let q = plane_xy(&pl, &m);
                let radial = (q[0] - xy[0]).hypot(q[1] - xy[1]) - rho;
                let off = dot(&sub(&m, &pl.o), &pl.n);
                let e = radial.hypot(off);
                assert!(e <= TOL, "{what}: chord {i}/{n} midpoint {e:e} from the circle");
            }
        }
        // The polylines cover the arcs inside the patch: their lengths add
        // up to the inside share of the circle.
        let length: f64 = res
            .curves
            .iter()
            .map(|c| {
                let n = c.xyz.len();
                let open: f64 = (1..n).map(|i| dist(&c.xyz[i - 1], &c.xyz[i])).sum();
                open + if c.closed { dist(&c.xyz[n - 1], &c.xyz[0]) } else { 0.0 }
            })
            .sum();
        let want = rho * angle;
        assert!((length - want).abs() <= 1e-3 * rho * 2.0 * std::f64::consts::PI, "{what}: length {length} vs {want}");
        check_accuracy(&s, &sph, &res, TOL, 997, &what);
    }
}

#[test]
fn ball_tangent_to_a_plane_patch_touches_it_once() {
    let pl = tilted_plane();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let s = plane_patch(&pl, 0.05, &mut rng);
    let surface = s.kernel();
    for (k, &(xy, r)) in [([0.5, 0.5], 0.3), ([0.3, 0.7], 0.8), ([0.61, 0.37], 0.05)].iter().enumerate() {
        let foot = add(&pl.o, &add(&scale(&pl.e1, xy[0]), &scale(&pl.e2, xy[1])));
        let what = format!("tangent case {k}");
        // Exactly tangent: one touching point at the foot of the center.
        let sph = Sphere { center: add(&foot, &scale(&pl.n, r)), radius: r };
        let res = run(&surface, &sph, TOL);
        assert!(res.intersects, "{what}");
        assert!(res.curves.is_empty(), "{what}: no curves, got {}", res.curves.len());
        assert_eq!(res.points.len(), 1, "{what}: one touching point");
        let p = &res.points[0];
        assert!(dist(&p.point, &foot) <= TOL, "{what}: touching {:e} from the foot", dist(&p.point, &foot));
        check_accuracy(&s, &sph, &res, TOL, 1, &what);
        // A gap of ten tolerances: nothing.
        let sph = Sphere { center: add(&foot, &scale(&pl.n, r + 10.0 * TOL)), radius: r };
        let res = run(&surface, &sph, TOL);
        assert!(!res.intersects && res.curves.is_empty() && res.points.is_empty(), "{what}: separated");
        // Ten tolerances deep: a circle too small to tell from a touching;
        // one of them either way.
        let sph = Sphere { center: add(&foot, &scale(&pl.n, r - 10.0 * TOL)), radius: r };
        let res = run(&surface, &sph, TOL);
        assert!(res.intersects, "{what}: shallow");
        assert_eq!(res.curves.len() + res.points.len(), 1, "{what}: shallow cut is one curve or one point");
        check_accuracy(&s, &sph, &res, TOL, 1, &what);
    }
}

#[test]
fn ball_touching_a_patch_edge_from_outside_is_one_point() {
    // An undistorted plane patch (its edges are straight segments).
    let pl = tilted_plane();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let s = plane_patch(&pl, 0.0, &mut rng);
    let surface = s.kernel();
    let r = 0.3;
    // In the plane, below the edge y = 0: it touches the edge at x = 0.4.
    let sph = Sphere { center: add(&pl.o, &add(&scale(&pl.e1, 0.4), &scale(&pl.e2, -r))), radius: r };
    let res = run(&surface, &sph, TOL);
    assert!(res.intersects && res.curves.is_empty(), "edge touching: curves {}", res.curves.len());
    assert_eq!(res.points.len(), 1);
    let want = add(&pl.o, &scale(&pl.e1, 0.4));
    let off = dist(&res.points[0].point, &want);
    println!("edge touching found {off:e} from the exact point");
    assert!(off <= TOL, "edge touching at {:?}", res.points[0].point);
    check_accuracy(&s, &sph, &res, TOL, 1, "edge touching");
}

// ---------------------------------------------------------------------------
// Cylinder patches.
// ---------------------------------------------------------------------------

/// The quarter cylinder x² + y² = 1, 0 <= z <= 2: exact rational quadratic
/// in u, cubic (linear in z) in v.
fn quarter_cylinder() -> RefPatch {
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let arc = [[1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let aw = [1.0, s, 1.0];
    let p = (0..3).map(|i| (0..4).map(|j| [arc[i][0], arc[i][1], 2.0 * j as f64 / 3.0]).collect()).collect();
    let w = (0..3).map(|i| vec![aw[i]; 4]).collect();
    RefPatch { p, w }
}

#[test]
fn cylinder_patch_against_balls() {
    let s = quarter_cylinder();
    let surface = s.kernel();
    // On the axis: two circles z = 1 ± √(R² - 1), each a quarter arc.
    let (z0, r) = (1.0, 1.2);
    let sph = Sphere { center: [0.0, 0.0, z0], radius: r };
    let res = run(&surface, &sph, TOL);
    assert_eq!(res.curves.len(), 2, "two circles");
    let h = (r * r - 1.0f64).sqrt();
    for c in &res.curves {
        assert!(!c.closed);
        let zk = if c.xyz[0][2] > z0 { z0 + h } else { z0 - h };
        let n = c.xyz.len();
        for p in &c.xyz {
            assert!((p[0].hypot(p[1]) - 1.0).abs() <= TOL && (p[2] - zk).abs() <= TOL, "vertex {p:?} off the circle z = {zk}");
        }
        for i in 1..n {
            let m = scale(&add(&c.xyz[i - 1], &c.xyz[i]), 0.5);
            let e = (m[0].hypot(m[1]) - 1.0).hypot(m[2] - zk);
            assert!(e <= TOL, "cylinder chord {i} midpoint {e:e} off the circle");
        }
        // End to end: the arc spans the quarter.
        let (a, b) = (c.xyz[0], c.xyz[n - 1]);
        assert!(a[1].atan2(a[0]).min(b[1].atan2(b[0])).abs() <= TOL);
        assert!((a[1].atan2(a[0]).max(b[1].atan2(b[0])) - std::f64::consts::FRAC_PI_2).abs() <= TOL);
    }
    check_accuracy(&s, &sph, &res, TOL, 499, "axis ball");

    // Centered on the surface: one closed loop.
    let q = std::f64::consts::FRAC_1_SQRT_2;
    let sph = Sphere { center: [q, q, 1.0], radius: 0.5 };
    let res = run(&surface, &sph, TOL);
    let topo = trusted_topology(&s, &sph, 200).expect("a clear reference");
    check_topology(&res, &topo, "ball on the wall");
    assert!(res.curves[0].closed);
    for p in &res.curves[0].xyz {
        assert!((p[0].hypot(p[1]) - 1.0).abs() <= TOL);
    }
    check_accuracy(&s, &sph, &res, TOL, 211, "ball on the wall");

    // Inside the cylinder, touching the wall from the concave side.
    let sph = Sphere { center: [0.5 * q, 0.5 * q, 1.0], radius: 0.5 };
    let res = run(&surface, &sph, TOL);
    assert!(res.intersects && res.curves.is_empty(), "inner touching: {} curves", res.curves.len());
    assert_eq!(res.points.len(), 1, "inner touching is one point");
    assert!(dist(&res.points[0].point, &[q, q, 1.0]) <= TOL, "inner touching at {:?}", res.points[0].point);
    check_accuracy(&s, &sph, &res, TOL, 1, "inner touching");

    // Near the axis, inside the control box but clear of the wall: the
    // sign test (not the box) rejects it.
    let sph = Sphere { center: [0.2, 0.2, 1.0], radius: 0.3 };
    assert!(
        !touches_surface_sphere(&surface, &sph, &QueryOptions::with_tolerance(TOL)).maybe,
        "sign test rejects a ball clear of the wall"
    );
    let res = run(&surface, &sph, TOL);
    assert!(!res.intersects);
}

// ---------------------------------------------------------------------------
// Random patches against marching squares.
// ---------------------------------------------------------------------------

fn wavy_patch(rng: &mut ChaCha8Rng) -> RefPatch {
    wavy_patch_with(rng, 0.35)
}

fn wavy_patch_with(rng: &mut ChaCha8Rng, amplitude: f64) -> RefPatch {
    let mut p = vec![vec![[0.0; 3]; 4]; 4];
    let mut w = vec![vec![1.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            p[i][j] = [
                i as f64 / 3.0 + rng.gen_range(-0.05..0.05),
                j as f64 / 3.0 + rng.gen_range(-0.05..0.05),
                rng.gen_range(-amplitude..amplitude),
            ];
            w[i][j] = rng.gen_range(0.5..2.0);
        }
    }
    RefPatch { p, w }
}

#[test]
fn random_patches_match_marching_squares() {
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let (mut compared, mut skipped) = (0, 0);
    let mut by_count = [0usize; 8];
    let mut closed = 0;
    for k in 0..60 {
        // Strongly waved patches (several loops and edge arcs per ball).
        let s = wavy_patch_with(&mut rng, if k % 2 == 0 { 0.35 } else { 0.9 });
        let surface = s.kernel();
        let uv: [f64; 2] = [rng.gen_range(-0.1..1.1), rng.gen_range(-0.1..1.1)];
        let on = s.eval(uv[0].clamp(0.0, 1.0), uv[1].clamp(0.0, 1.0));
        let center = add(&on, &[rng.gen_range(-0.1..0.1), rng.gen_range(-0.1..0.1), rng.gen_range(-0.25..0.25)]);
        let sph = if k % 3 == 2 {
            // A small ball near an interior point: mostly closed loops.
            let uv: [f64; 2] = [rng.gen_range(0.2..0.8), rng.gen_range(0.2..0.8)];
            let on = s.eval(uv[0], uv[1]);
            Sphere { center: add(&on, &[0.0, 0.0, rng.gen_range(-0.05..0.05)]), radius: rng.gen_range(0.06..0.2) }
        } else {
            Sphere { center, radius: rng.gen_range(0.1..0.9) }
        };
        let what = format!("random case {k}");
        let res = run(&surface, &sph, TOL);
        check_accuracy(&s, &sph, &res, TOL, 389, &what);
        match trusted_topology(&s, &sph, 120) {
            Some(topo) => {
                check_topology(&res, &topo, &what);
                assert_eq!(res.intersects, topo.any_inside || !res.points.is_empty(), "{what}: intersects");
                compared += 1;
                by_count[res.curves.len().min(7)] += 1;
                closed += res.curves.iter().filter(|c| c.closed).count();
            }
            None => skipped += 1,
        }
    }
    println!(
        "random patches: {compared} compared (cases by curve count 0..7+: {by_count:?}; {closed} closed curves), {skipped} undecided by the grid; {} ill-conditioned chords so far",
        ILL_CONDITIONED.load(std::sync::atomic::Ordering::Relaxed)
    );
    assert!(compared >= 50);
    assert!(by_count[2..].iter().sum::<usize>() >= 5, "several multi-curve cases");
    assert!(closed >= 10, "several closed loops");
}

#[test]
fn nurbs_surface_curves_join_across_seams() {
    // Bicubic, 5 × 5 points, one interior knot each way: 2 × 2 patches
    // meeting at u = 0.4 and v = 0.55.
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let p: Vec<Vec<V>> = (0..5).map(|i| (0..5).map(|j| [i as f64 / 4.0, j as f64 / 4.0, rng.gen_range(-0.15..0.15)]).collect()).collect();
    let w: Vec<Vec<f64>> = (0..5).map(|_| (0..5).map(|_| rng.gen_range(0.7..1.5)).collect()).collect();
    let reference = RefNurbs {
        du: 3,
        dv: 3,
        ku: vec![0.0, 0.0, 0.0, 0.0, 0.4, 1.0, 1.0, 1.0, 1.0],
        kv: vec![0.0, 0.0, 0.0, 0.0, 0.55, 1.0, 1.0, 1.0, 1.0],
        p,
        w,
    };
    let doc = bezclip::document::parse_value(&json!({ "version": 1, "shapes": { "s": reference.json() }, "queries": [] })).unwrap();
    let Shape::Surface(surface) = &doc.shapes["s"] else { panic!("a surface") };
    assert_eq!(surface.patches.len(), 4);
    // Loops around the seam crossing, across one seam, and across the border.
    for (k, &(uv, r)) in
        [([0.4, 0.55], 0.2), ([0.4, 0.2], 0.12), ([0.75, 0.55], 0.15), ([0.4, 0.95], 0.2), ([0.5, 0.5], 0.55)].iter().enumerate()
    {
        let on = reference.eval(uv[0], uv[1]);
        let sph = Sphere { center: add(&on, &[0.0, 0.0, 0.03]), radius: r };
        let what = format!("nurbs case {k}");
        let res = run(surface, &sph, TOL);
        let topo = trusted_topology(&reference, &sph, 150).expect("a clear reference");
        check_topology(&res, &topo, &what);
        check_accuracy(&reference, &sph, &res, TOL, 307, &what);
    }
}

#[test]
fn touches_and_the_trivial_cases() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let s = wavy_patch(&mut rng);
    let surface = s.kernel();
    let opts = QueryOptions::with_tolerance(TOL);
    // The numerator of equation 11 is W²·(|S - c|² - R²).
    let sph = Sphere { center: [0.3, 0.6, 0.1], radius: 0.4 };
    let n = sphere_test_numerator_surface(&s.bezier(), &sph);
    let wsum = |u: f64, v: f64| -> f64 {
        (0..4).flat_map(|i| (0..4).map(move |j| (i, j))).map(|(i, j)| bernstein(3, i, u) * bernstein(3, j, v) * s.w[i][j]).sum()
    };
    for (u, v) in [(0.1, 0.2), (0.5, 0.5), (0.93, 0.41), (0.0, 1.0)] {
        let want = wsum(u, v).powi(2) * gap(&s, &sph, u, v);
        assert!((n.eval(u, v) - want).abs() <= 1e-12, "N_e at ({u}, {v})");
    }
    // Wholly inside the ball: intersects, no curves, touches.
    let (lo, hi) = bbox(&s.control_points());
    let mid = scale(&add(&lo, &hi), 0.5);
    let big = Sphere { center: mid, radius: 2.0 * dist(&lo, &hi) };
    let res = run(&surface, &big, TOL);
    assert!(res.intersects && res.curves.is_empty() && res.points.is_empty());
    assert!(touches_surface_sphere(&surface, &big, &opts).maybe);
    // Inside, but not by the box test: a ball just containing the patch.
    let reach = s.control_points().iter().map(|p| dist(p, &mid)).fold(0.0, f64::max);
    let snug = Sphere { center: mid, radius: reach * 1.01 };
    let res = run(&surface, &snug, TOL);
    assert!(res.intersects && res.curves.is_empty(), "snug ball");
    // Far away, and just beyond the control box: false.
    let far = Sphere { center: [5.0, 5.0, 5.0], radius: 0.5 };
    assert!(!touches_surface_sphere(&surface, &far, &opts).maybe);
    assert!(!run(&surface, &far, TOL).intersects);
    let beyond = Sphere { center: [hi[0] + 0.3 + 2.0 * TOL, mid[1], mid[2]], radius: 0.3 };
    assert!(!touches_surface_sphere(&surface, &beyond, &opts).maybe, "the box test alone rejects it");
    // Random balls: touches never false where the reference grid finds a
    // point inside the ball (or the kernel finds contact).
    for _ in 0..200 {
        let center = [rng.gen_range(-0.5..1.5), rng.gen_range(-0.5..1.5), rng.gen_range(-0.8..0.8)];
        let sph = Sphere { center, radius: rng.gen_range(0.02..0.6) };
        let maybe = touches_surface_sphere(&surface, &sph, &opts).maybe;
        let grid_inside = (0..=40).any(|i| (0..=40).any(|j| gap(&s, &sph, i as f64 / 40.0, j as f64 / 40.0) <= 0.0));
        assert!(maybe || !grid_inside, "touches false for a ball holding a surface point");
    }
}

fn bbox(points: &[V]) -> (V, V) {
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

// ---------------------------------------------------------------------------
// The shared workload W7.
// ---------------------------------------------------------------------------

fn workload(name: &str) -> Option<(Value, Value)> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/workloads");
    let dir = if dir.exists() { dir } else { std::path::PathBuf::from("/work/shared/workloads") };
    let doc = std::fs::read_to_string(dir.join(format!("{name}.json"))).ok()?;
    let exp = std::fs::read_to_string(dir.join(format!("{name}.expected.json"))).ok()?;
    Some((serde_json::from_str(&doc).unwrap(), serde_json::from_str(&exp).unwrap()))
}

#[test]
fn w7_curve_counts_match_the_reference() {
    let Some((mut doc, expected)) = workload("w7_sphere_bicubic_x") else {
        eprintln!("W7 workload not found: skipped");
        return;
    };
    let queries = doc["queries"].as_array().unwrap().clone();
    let raw_shapes = doc["shapes"].clone();
    // The document reader refuses pairs the dispatcher does not route yet;
    // the shapes alone are read with it and the kernel is called directly.
    doc["queries"] = json!([]);
    let parsed = bezclip::document::parse_value(&doc).unwrap();
    let tol = parsed.tolerance;
    let mut agree = 0;
    let mut total = std::time::Duration::ZERO;
    let mut touches_time = std::time::Duration::ZERO;
    let (mut vertices, mut n_curves, mut worst) = (0usize, 0usize, 0.0f64);
    let mut stats = QueryStats::default();
    for (q, e) in queries.iter().zip(expected["results"].as_array().unwrap()) {
        assert_eq!(q["id"], e["id"]);
        let (a, b) = (q["a"].as_str().unwrap(), q["b"].as_str().unwrap());
        let (Shape::Surface(surface), Shape::Sphere(sph)) = (&parsed.shapes[a], &parsed.shapes[b]) else { panic!("surface and sphere") };
        let mut st = QueryStats::default();
        let t = std::time::Instant::now();
        let res = intersection_surface_sphere(surface, sph, &QueryOptions::with_tolerance(tol), &mut st).unwrap();
        total += t.elapsed();
        let t = std::time::Instant::now();
        for _ in 0..100 {
            std::hint::black_box(touches_surface_sphere(surface, sph, &QueryOptions::with_tolerance(tol)));
        }
        touches_time += t.elapsed() / 100;
        stats.absorb(st);
        let want = e["n_curves"].as_u64().unwrap() as usize;
        if res.curves.len() == want {
            agree += 1;
        } else {
            println!("{}: {} curves, reference {}", q["id"], res.curves.len(), want);
        }
        assert_eq!(res.intersects, e["intersects"].as_bool().unwrap(), "{}", q["id"]);
        assert!(touches_surface_sphere(surface, sph, &QueryOptions::with_tolerance(tol)).maybe, "{}: touches", q["id"]);
        // Accuracy against the independent evaluator, chords sampled.
        let shape = &raw_shapes[a];
        let reference = RefPatch {
            p: serde_json::from_value(shape["points"].clone()).unwrap(),
            w: serde_json::from_value(shape["weights"].clone()).unwrap(),
        };
        let stride = 1 + res.curves.iter().map(|c| c.xyz.len()).max().unwrap_or(0) / 40;
        worst = worst.max(check_accuracy(&reference, sph, &res, tol, stride, q["id"].as_str().unwrap()));
        vertices += res.curves.iter().map(|c| c.xyz.len()).sum::<usize>();
        n_curves += res.curves.len();
    }
    let n = queries.len();
    println!(
        "W7: {agree}/{n} curve counts agree; {n_curves} curves, {vertices} vertices; intersect {:.0} us per query, touches {:.2} us; worst sampled chord error {worst:e} (tol {tol:e}); {:?}",
        total.as_secs_f64() * 1e6 / n as f64,
        touches_time.as_secs_f64() * 1e6 / n as f64,
        stats
    );
    assert_eq!(agree, n, "W7 curve counts");
}

#[test]
fn touches_is_never_false_where_a_sampled_point_lies_in_the_ball() {
    // The cached sign test (the surface's distance nets) against dense
    // sampling of the reference patch: a sampled point inside the ball
    // means the shapes meet, so `touches` must say maybe; and it must
    // agree with the direct test of the patch's own nets where that one
    // proves no contact.
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let (mut inside, mut rejected, mut cases) = (0, 0, 0);
    for k in 0..40 {
        let s = wavy_patch_with(&mut rng, if k % 2 == 0 { 0.35 } else { 0.9 });
        let surface = s.kernel();
        let g = 60;
        let samples: Vec<V> =
            (0..=g).flat_map(|i| (0..=g).map(move |j| (i, j))).map(|(i, j)| s.eval(i as f64 / g as f64, j as f64 / g as f64)).collect();
        for _ in 0..25 {
            let center = [rng.gen_range(-0.4..1.4), rng.gen_range(-0.4..1.4), rng.gen_range(-1.2..1.2)];
            let sph = Sphere { center, radius: rng.gen_range(0.02..0.6) };
            let maybe = touches_surface_sphere(&surface, &sph, &QueryOptions::with_tolerance(TOL)).maybe;
            let nearest = samples.iter().map(|p| norm(&sub(p, &center))).fold(f64::INFINITY, f64::min);
            if nearest < sph.radius {
                inside += 1;
                assert!(maybe, "case {k}: a sampled point is {nearest} from the center of a ball of radius {}", sph.radius);
            }
            let direct = patch_may_touch_sphere(&s.bezier(), &sph, TOL);
            if !direct {
                assert!(
                    !maybe || nearest <= sph.radius + 0.05,
                    "case {k}: the direct test proves no contact, the cached one is far weaker"
                );
            }
            rejected += usize::from(!maybe);
            cases += 1;
        }
    }
    assert!(inside > 100 && rejected > 100, "{inside} meeting, {rejected} rejected of {cases}");
}
