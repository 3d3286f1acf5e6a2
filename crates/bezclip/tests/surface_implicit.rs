//! Surfaces against planes (`intersect`), ellipsoids and metaballs
//! (`touches`, `intersect`, `distance`), checked against independent
//! references written here.
//!
//! The reference evaluates a patch by direct Bernstein sums (no de
//! Casteljau, no Bernstein2), has its own implicit functions (plane,
//! ellipsoid, metaball field) and its own point–ellipsoid distance
//! (bisection on the Lagrange multiplier). Intersection curves are checked
//! vertex by vertex (the vertex is the surface point at its (u, v) and lies
//! within the tolerance of the other shape), chord by chord (the chord's
//! midpoint projected onto the zero set by Newton's method in (u, v) is
//! within the tolerance), and for coverage (every sign change of the
//! implicit function along dense iso-parameter lines, bisected, lies within
//! the tolerance of a reported polyline). Closed forms: the exact unit
//! sphere octant (a rational biquadratic patch) against planes (circles of
//! known radius), a tangent plane (one touching), an ellipsoid that is a
//! sphere (the sphere's answers and |c| - 1 - r), a lone metaball (the
//! sphere of radius R/2). Every case where the shapes meet also checks that
//! `touches` says maybe.

use bezclip::query::distance::distance_surface_ellipsoid::distance_surface_ellipsoid;
use bezclip::query::distance::distance_surface_metaballs::distance_surface_metaballs;
use bezclip::query::intersection::intersection_surface_ellipsoid::intersection_surface_ellipsoid;
use bezclip::query::intersection::intersection_surface_metaballs::intersection_surface_metaballs;
use bezclip::query::intersection::intersection_surface_plane::intersection_surface_plane;
use bezclip::query::intersection::intersection_surface_sphere::intersection_surface_sphere;
use bezclip::query::touches::touches_surface_ellipsoid::touches_surface_ellipsoid;
use bezclip::query::touches::touches_surface_metaballs::touches_surface_metaballs;
use bezclip::query::touches::touches_surface_sphere::touches_surface_sphere;
use bezclip::query::{QueryOptions, QueryStats, SurfaceIntersectResult};
use bezclip::shape::{Ball, Ellipsoid, Metaballs, Plane, Sphere};
use bezclip::surface::{RationalBezierSurface, Surface, SurfacePatch};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

mod support;
use support::{dist, dot, norm, sub};

type V3 = [f64; 3];

fn unit(a: &V3) -> V3 {
    let l = norm(a);
    [a[0] / l, a[1] / l, a[2] / l]
}

fn choose(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

/// A surface the reference can evaluate at surface parameters.
trait Eval {
    fn eval(&self, u: f64, v: f64) -> V3;
}

/// A rational patch evaluated by direct Bernstein sums.
#[derive(Clone, Debug)]
struct RefPatch {
    pts: Vec<Vec<V3>>,
    w: Vec<Vec<f64>>,
}

impl Eval for RefPatch {
    fn eval(&self, u: f64, v: f64) -> V3 {
        RefPatch::eval(self, u, v)
    }
}

/// Two patches side by side in u: the first on u ∈ \[0, 1/2\], the second
/// on \[1/2, 1\] (they share the row u = 1/2).
struct RefPair(RefPatch, RefPatch);
impl Eval for RefPair {
    fn eval(&self, u: f64, v: f64) -> V3 {
        if u <= 0.5 {
            self.0.eval(2.0 * u, v)
        } else {
            self.1.eval(2.0 * u - 1.0, v)
        }
    }
}

impl RefPatch {
    fn eval(&self, u: f64, v: f64) -> V3 {
        let (m, n) = (self.pts.len() - 1, self.pts[0].len() - 1);
        let b = |n: usize, k: usize, t: f64| choose(n, k) * t.powi(k as i32) * (1.0 - t).powi((n - k) as i32);
        let (mut x, mut w) = ([0.0; 3], 0.0);
        for i in 0..=m {
            for j in 0..=n {
                let c = b(m, i, u) * b(n, j, v) * self.w[i][j];
                w += c;
                for k in 0..3 {
                    x[k] += c * self.pts[i][j][k];
                }
            }
        }
        [x[0] / w, x[1] / w, x[2] / w]
    }
    fn kernel(&self) -> Surface {
        Surface::from_bezier(RationalBezierSurface::new(&self.pts, Some(&self.w)))
    }
}

/// The exact unit-sphere octant x, y, z >= 0 (u from the equator to the
/// pole, v around).
fn octant() -> RefPatch {
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let arc = [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
    let aw = [1.0, s, 1.0];
    let pts = (0..3)
        .map(|i| {
            (0..3)
                .map(|j| {
                    let p: V3 = arc[j];
                    match i {
                        0 => p,
                        1 => [p[0], p[1], 1.0],
                        _ => [0.0, 0.0, 1.0],
                    }
                })
                .collect()
        })
        .collect();
    let w = (0..3).map(|i| (0..3).map(|j| aw[i] * aw[j]).collect()).collect();
    RefPatch { pts, w }
}

/// A random rational bicubic height field over [0, 2]² with waves of the
/// given amplitude, weights in [0.5, 2].
fn wavy(rng: &mut ChaCha8Rng, amplitude: f64) -> RefPatch {
    let pts = (0..4)
        .map(|i| (0..4).map(|j| [2.0 * i as f64 / 3.0, 2.0 * j as f64 / 3.0, amplitude * rng.gen_range(-1.0..1.0)]).collect())
        .collect();
    let w = (0..4).map(|_| (0..4).map(|_| 2f64.powf(rng.gen_range(-1.0..1.0))).collect()).collect();
    RefPatch { pts, w }
}

/// A random rotation (orthonormal rows) from a random unit quaternion.
fn rotation(rng: &mut ChaCha8Rng) -> [V3; 3] {
    let q: [f64; 4] = std::array::from_fn(|_| rng.gen_range(-1.0..1.0));
    let l = q.iter().map(|x| x * x).sum::<f64>().sqrt();
    let [a, b, c, d] = q.map(|x| x / l);
    [
        [a * a + b * b - c * c - d * d, 2.0 * (b * c - a * d), 2.0 * (b * d + a * c)],
        [2.0 * (b * c + a * d), a * a - b * b + c * c - d * d, 2.0 * (c * d - a * b)],
        [2.0 * (b * d - a * c), 2.0 * (c * d + a * b), a * a - b * b - c * c + d * d],
    ]
}

/// An implicit function of the other shape (negative inside) and the gap
/// in space from a point to its zero set.
trait Implicit {
    fn value(&self, x: &V3) -> f64;
    fn gradient(&self, x: &V3) -> V3 {
        let h = 1e-6;
        std::array::from_fn(|k| {
            let (mut a, mut b) = (*x, *x);
            a[k] += h;
            b[k] -= h;
            (self.value(&a) - self.value(&b)) / (2.0 * h)
        })
    }
    /// First-order gap |φ| / |∇φ| (exact to O(gap²) for the tiny gaps
    /// checked here).
    fn gap(&self, x: &V3) -> f64 {
        self.value(x).abs() / norm(&self.gradient(x))
    }
}

struct RefPlane {
    n: V3,
    o: V3,
}
impl Implicit for RefPlane {
    fn value(&self, x: &V3) -> f64 {
        dot(&self.n, &sub(x, &self.o))
    }
}

struct RefEllipsoid<'a>(&'a Ellipsoid);
impl RefEllipsoid<'_> {
    fn frame(&self, x: &V3) -> V3 {
        let d = sub(x, &self.0.center);
        std::array::from_fn(|i| dot(&d, &self.0.axes[i]))
    }
    /// The distance from x to the solid ellipsoid: the Lagrange multiplier
    /// τ of the foot z_i = r_i² y_i / (τ + r_i²) by bisection on
    /// Σ (r_i y_i / (τ + r_i²))² = 1.
    fn distance(&self, x: &V3) -> f64 {
        let y = self.frame(x);
        let r = self.0.radii;
        if (0..3).map(|i| (y[i] / r[i]).powi(2)).sum::<f64>() <= 1.0 {
            return 0.0;
        }
        let g = |t: f64| (0..3).map(|i| (r[i] * y[i] / (t + r[i] * r[i])).powi(2)).sum::<f64>() - 1.0;
        let (mut lo, mut hi) = (0.0, 1.0);
        while g(hi) > 0.0 {
            hi *= 2.0;
        }
        for _ in 0..200 {
            let m = 0.5 * (lo + hi);
            if g(m) > 0.0 {
                lo = m;
            } else {
                hi = m;
            }
        }
        let t = 0.5 * (lo + hi);
        let d: V3 = std::array::from_fn(|i| y[i] - r[i] * r[i] * y[i] / (t + r[i] * r[i]));
        norm(&d)
    }
}
impl Implicit for RefEllipsoid<'_> {
    fn value(&self, x: &V3) -> f64 {
        let y = self.frame(x);
        (0..3).map(|i| (y[i] / self.0.radii[i]).powi(2)).sum::<f64>() - 1.0
    }
}

struct RefBlobs<'a>(&'a Metaballs);
impl Implicit for RefBlobs<'_> {
    /// T - F, F = Σ q (1 - s)²(1 - 4s/9) for s < 1 (FORMAT.md's cubic
    /// Bernstein form d = (1, 5/27, 0, 0) written out).
    fn value(&self, x: &V3) -> f64 {
        let mut f = 0.0;
        for b in &self.0.balls {
            let s = dist(x, &b.center).powi(2) / (b.radius * b.radius);
            if s < 1.0 {
                let t = 1.0 - s;
                f += b.strength * (t * t * t + 3.0 * (5.0 / 27.0) * s * t * t);
            }
        }
        self.0.threshold - f
    }
}

/// φ(S(u, v)) and its (u, v) gradient by central differences.
fn g_uv(p: &dyn Eval, f: &dyn Implicit, u: f64, v: f64) -> (f64, [f64; 2]) {
    let h = 1e-7;
    let val = |u: f64, v: f64| f.value(&p.eval(u.clamp(0.0, 1.0), v.clamp(0.0, 1.0)));
    (val(u, v), [(val(u + h, v) - val(u - h, v)) / (2.0 * h), (val(u, v + h) - val(u, v - h)) / (2.0 * h)])
}

/// Newton onto the zero set of φ(S(u, v)) from uv (least-norm steps).
fn project(p: &dyn Eval, f: &dyn Implicit, mut uv: [f64; 2]) -> [f64; 2] {
    for _ in 0..50 {
        let (g, d) = g_uv(p, f, uv[0], uv[1]);
        let dd = d[0] * d[0] + d[1] * d[1];
        if dd == 0.0 {
            break;
        }
        let step = [g * d[0] / dd, g * d[1] / dd];
        uv = [(uv[0] - step[0]).clamp(0.0, 1.0), (uv[1] - step[1]).clamp(0.0, 1.0)];
        if step[0].abs().max(step[1].abs()) < 1e-15 {
            break;
        }
    }
    uv
}

/// The distance from m to the zero set near uv0 (a point of it): golden
/// section over the zero set parametrized by the projections of
/// uv0 + s·t (t the zero set's (u, v) tangent), |s| <= reach.
fn distance_to_zero_set(p: &dyn Eval, f: &dyn Implicit, uv0: [f64; 2], m: &V3, reach: f64) -> f64 {
    let (_, d) = g_uv(p, f, uv0[0], uv0[1]);
    let l = (d[0] * d[0] + d[1] * d[1]).sqrt();
    let t = [-d[1] / l, d[0] / l];
    let at = |s: f64| {
        let uv = project(p, f, [(uv0[0] + s * t[0]).clamp(0.0, 1.0), (uv0[1] + s * t[1]).clamp(0.0, 1.0)]);
        dist(&p.eval(uv[0], uv[1]), m)
    };
    let (mut a, mut b) = (-reach, reach);
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let (mut x1, mut x2) = (b - r * (b - a), a + r * (b - a));
    let (mut f1, mut f2) = (at(x1), at(x2));
    for _ in 0..60 {
        if f1 < f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - r * (b - a);
            f1 = at(x1);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + r * (b - a);
            f2 = at(x2);
        }
    }
    f1.min(f2).min(at(0.0))
}

fn point_segment(p: &V3, a: &V3, b: &V3) -> f64 {
    let ab = sub(b, a);
    let l2 = dot(&ab, &ab);
    let t = if l2 > 0.0 { (dot(&sub(p, a), &ab) / l2).clamp(0.0, 1.0) } else { 0.0 };
    dist(p, &[a[0] + t * ab[0], a[1] + t * ab[1], a[2] + t * ab[2]])
}

/// Vertices, chords and coverage of the curves against the reference
/// (module doc); returns the largest chord error seen.
fn check_curves(p: &dyn Eval, f: &dyn Implicit, res: &SurfaceIntersectResult, tol: f64, lines: usize, what: &str) -> f64 {
    let mut worst = 0.0f64;
    for c in &res.curves {
        assert_eq!(c.uv.len(), c.xyz.len(), "{what}");
        assert!(c.uv.len() >= 2, "{what}: a curve of one vertex");
        for (uv, x) in c.uv.iter().zip(&c.xyz) {
            assert!(dist(&p.eval(uv[0], uv[1]), x) <= tol, "{what}: vertex {x:?} is not S{uv:?}");
            assert!(f.gap(x) <= tol, "{what}: vertex {x:?} is {} from the other shape", f.gap(x));
        }
        let n = c.uv.len();
        let pairs = if c.closed { n } else { n - 1 };
        for k in 0..pairs {
            let (a, b) = (k, (k + 1) % n);
            let mid: V3 = std::array::from_fn(|i| 0.5 * (c.xyz[a][i] + c.xyz[b][i]));
            let uv = project(p, f, [0.5 * (c.uv[a][0] + c.uv[b][0]), 0.5 * (c.uv[a][1] + c.uv[b][1])]);
            let on = p.eval(uv[0], uv[1]);
            assert!(f.gap(&on) <= 1e-3 * tol, "{what}: the projection did not converge");
            let mut err = dist(&on, &mid);
            if err > 0.5 * tol {
                let reach = (c.uv[a][0] - c.uv[b][0]).abs() + (c.uv[a][1] - c.uv[b][1]).abs();
                err = err.min(distance_to_zero_set(p, f, uv, &mid, reach));
            }
            worst = worst.max(err);
            assert!(err <= tol, "{what}: chord {k} is {err} from the curve");
        }
        if !c.closed {
            for uv in [c.uv[0], c.uv[n - 1]] {
                let edge = uv.iter().any(|&t| t <= 1e-9 || t >= 1.0 - 1e-9);
                assert!(edge, "{what}: an open curve ends inside the patch at {uv:?}");
            }
        }
    }
    // Coverage: sign changes along dense iso-lines.
    let samples = 400;
    for k in 1..lines {
        let c = k as f64 / lines as f64;
        for axis in 0..2 {
            let at = |t: f64| if axis == 0 { [c, t] } else { [t, c] };
            let val = |t: f64| {
                let uv = at(t);
                f.value(&p.eval(uv[0], uv[1]))
            };
            let mut prev = val(0.0);
            for s in 1..=samples {
                let t1 = s as f64 / samples as f64;
                let cur = val(t1);
                if prev * cur < 0.0 {
                    let (mut lo, mut hi) = (t1 - 1.0 / samples as f64, t1);
                    for _ in 0..100 {
                        let m = 0.5 * (lo + hi);
                        if (val(m) < 0.0) == (prev < 0.0) {
                            lo = m;
                        } else {
                            hi = m;
                        }
                    }
                    let uv = at(0.5 * (lo + hi));
                    let x = p.eval(uv[0], uv[1]);
                    let near = res.curves.iter().any(|cv| {
                        let n = cv.xyz.len();
                        (0..n).any(|i| {
                            let j = if i + 1 < n {
                                i + 1
                            } else if cv.closed {
                                0
                            } else {
                                i
                            };
                            point_segment(&x, &cv.xyz[i], &cv.xyz[j]) <= tol
                        })
                    });
                    assert!(near, "{what}: the crossing {x:?} (uv {uv:?}) is on no reported curve");
                }
                prev = cur;
            }
        }
    }
    worst
}

fn opts(tol: f64) -> QueryOptions {
    QueryOptions::with_tolerance(tol)
}

#[test]
fn planes_cut_the_octant_in_circles_of_known_radius() {
    let p = octant();
    let s = p.kernel();
    let tol = 1e-7;
    let cases: Vec<(V3, f64)> = vec![
        ([0.0, 0.0, 1.0], 0.2),
        ([0.0, 0.0, 1.0], 0.5),
        ([0.0, 0.0, 1.0], 0.85),
        (unit(&[1.0, 2.0, 2.0]), 0.5),
        (unit(&[1.0, 1.0, 0.3]), 0.9),
    ];
    for (n, d) in cases {
        let plane = Plane { origin: [n[0] * d, n[1] * d, n[2] * d], normal: n };
        let res = intersection_surface_plane(&s, &plane, &opts(tol), &mut QueryStats::default()).unwrap();
        assert!(res.intersects && res.points.is_empty(), "{n:?} {d}");
        assert_eq!(res.curves.len(), 1, "{n:?} {d}: one arc");
        let c = &res.curves[0];
        assert!(!c.closed);
        // The circle: center d·n, radius √(1 - d²), in the plane.
        let center = plane.origin;
        let rho = (1.0 - d * d).sqrt();
        let to_circle = |m: &V3| {
            let w = sub(m, &center);
            let a = dot(&w, &n);
            let b = norm(&sub(&w, &[a * n[0], a * n[1], a * n[2]]));
            (a * a + (b - rho).powi(2)).sqrt()
        };
        for k in 0..c.xyz.len() {
            assert!(to_circle(&c.xyz[k]) <= tol, "vertex off the circle");
            if k + 1 < c.xyz.len() {
                let mid: V3 = std::array::from_fn(|i| 0.5 * (c.xyz[k][i] + c.xyz[k + 1][i]));
                assert!(to_circle(&mid) <= tol, "chord off the circle by {}", to_circle(&mid));
            }
        }
        let f = RefPlane { n, o: plane.origin };
        check_curves(&p, &f, &res, tol, 16, "octant-plane");
    }
}

#[test]
fn a_flat_patch_in_the_plane_meets_it_everywhere() {
    let pts = vec![vec![[0.0, 0.0, 0.5], [0.0, 1.0, 0.5]], vec![[1.0, 0.0, 0.5], [1.0, 1.0, 0.5]]];
    let w = vec![vec![1.0, 2.0], vec![0.5, 1.0]];
    let p = RefPatch { pts, w };
    let on = Plane { origin: [0.0, 0.0, 0.5], normal: [0.0, 0.0, 2.0] };
    let res = intersection_surface_plane(&p.kernel(), &on, &opts(1e-9), &mut QueryStats::default()).unwrap();
    assert!(res.intersects && res.curves.is_empty());
    let off = Plane { origin: [0.0, 0.0, 0.5 + 1e-6], normal: [0.0, 0.0, 1.0] };
    let res = intersection_surface_plane(&p.kernel(), &off, &opts(1e-9), &mut QueryStats::default()).unwrap();
    assert!(!res.intersects && res.curves.is_empty() && res.points.is_empty());
    // Across the patch: the line x = 0.3.
    let across = Plane { origin: [0.3, 0.0, 0.0], normal: [1.0, 0.0, 0.0] };
    let res = intersection_surface_plane(&p.kernel(), &across, &opts(1e-9), &mut QueryStats::default()).unwrap();
    assert_eq!(res.curves.len(), 1);
    check_curves(&p, &RefPlane { n: [1.0, 0.0, 0.0], o: across.origin }, &res, 1e-9, 8, "flat patch");
}

#[test]
fn curves_join_across_the_seam_of_two_patches() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let a = wavy(&mut rng, 0.3);
    let mut b = wavy(&mut rng, 0.3);
    // B continues A: its first row is A's last row, shifted by 2 in x.
    for j in 0..4 {
        b.pts[0][j] = a.pts[3][j];
        b.w[0][j] = a.w[3][j];
        for i in 1..4 {
            b.pts[i][j][0] += 2.0;
        }
    }
    let surface = Surface::new(vec![
        SurfacePatch { bezier: RationalBezierSurface::new(&a.pts, Some(&a.w)), u_range: [0.0, 0.5], v_range: [0.0, 1.0] },
        SurfacePatch { bezier: RationalBezierSurface::new(&b.pts, Some(&b.w)), u_range: [0.5, 1.0], v_range: [0.0, 1.0] },
    ]);
    let pair = RefPair(a, b);
    let tol = 1e-6;
    // A plane across the seam, an ellipsoid and metaballs sitting on it.
    let plane = Plane { origin: [0.0, 1.0, 0.0], normal: unit(&[0.2, 1.0, 0.1]) };
    let res = intersection_surface_plane(&surface, &plane, &opts(tol), &mut QueryStats::default()).unwrap();
    assert_eq!(res.curves.len(), 1, "one curve across the seam");
    check_curves(&pair, &RefPlane { n: plane.normal, o: plane.origin }, &res, tol, 24, "seam plane");
    let z = pair.eval(0.5, 0.5)[2];
    let e = Ellipsoid { center: [2.0, 1.0, z], radii: [0.6, 0.4, 0.3], axes: rotation(&mut rng), dim: 3 };
    let res = intersection_surface_ellipsoid(&surface, &e, &opts(tol), &mut QueryStats::default()).unwrap();
    assert_eq!(res.curves.len(), 1, "one closed curve across the seam");
    assert!(res.curves[0].closed);
    check_curves(&pair, &RefEllipsoid(&e), &res, tol, 24, "seam ellipsoid");
    assert!(touches_surface_ellipsoid(&surface, &e, &opts(tol)).maybe);
    let mb = Metaballs {
        balls: vec![Ball { center: [1.8, 1.0, z], radius: 0.8, strength: 1.0 }, Ball { center: [2.3, 1.1, z], radius: 0.7, strength: 1.0 }],
        threshold: 0.5,
    };
    let res = intersection_surface_metaballs(&surface, &mb, &opts(tol), &mut QueryStats::default()).unwrap();
    assert_eq!(res.curves.len(), 1, "one closed curve across the seam");
    assert!(res.curves[0].closed);
    check_curves(&pair, &RefBlobs(&mb), &res, tol, 24, "seam metaballs");
    assert!(touches_surface_metaballs(&surface, &mb, &opts(tol)).maybe);
}

#[test]
fn a_plane_tangent_to_the_octant_touches_it_once() {
    let p = octant();
    let s = p.kernel();
    let tol = 1e-8;
    let n = unit(&[1.0, 1.0, 1.0]);
    let at = |d: f64| Plane { origin: [n[0] * d, n[1] * d, n[2] * d], normal: n };
    let res = intersection_surface_plane(&s, &at(1.0), &opts(tol), &mut QueryStats::default()).unwrap();
    assert!(res.intersects);
    assert!(res.curves.is_empty(), "{:?}", res.curves.len());
    assert_eq!(res.points.len(), 1);
    let t = &res.points[0];
    assert_eq!(t.tangent, Some(true));
    assert!(dist(&p.eval(t.param[0], t.param[1]), &t.point) <= tol);
    assert!((dot(&n, &t.point) - 1.0).abs() <= tol);
    // Within the width of the tolerance region around the contact.
    assert!(dist(&t.point, &n) <= 4.0 * (2.0 * tol).sqrt(), "{:?}", t.point);
    // Just off: nothing; just in: a small closed circle.
    let off = intersection_surface_plane(&s, &at(1.0 + 1e-4), &opts(tol), &mut QueryStats::default()).unwrap();
    assert!(!off.intersects && off.curves.is_empty() && off.points.is_empty());
    let inside = intersection_surface_plane(&s, &at(1.0 - 1e-3), &opts(tol), &mut QueryStats::default()).unwrap();
    assert_eq!(inside.curves.len(), 1);
    assert!(inside.curves[0].closed, "the small circle is closed");
    check_curves(&p, &RefPlane { n, o: at(1.0 - 1e-3).origin }, &inside, tol, 8, "near-tangent");
}

#[test]
fn planes_against_random_wavy_patches_match_the_reference() {
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let tol = 1e-6;
    for case in 0..6 {
        let p = wavy(&mut rng, 0.6);
        let n = unit(&[rng.gen_range(-0.4..0.4), rng.gen_range(-0.4..0.4), 1.0]);
        let o = [1.0, 1.0, rng.gen_range(-0.2..0.2)];
        let plane = Plane { origin: o, normal: n };
        let res = intersection_surface_plane(&p.kernel(), &plane, &opts(tol), &mut QueryStats::default()).unwrap();
        assert!(!res.curves.is_empty(), "wavy plane {case}: the plane passes through the patch");
        check_curves(&p, &RefPlane { n, o }, &res, tol, 24, &format!("wavy plane {case}"));
    }
}

#[test]
fn an_ellipsoid_that_is_a_sphere_gives_the_sphere_answers() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let p = octant();
    let s = p.kernel();
    let tol = 1e-7;
    for (center, r) in [([0.8, 0.5, 0.4], 0.3), ([1.0, 0.0, 0.0], 0.5), ([0.6, 0.6, 0.6], 0.4), ([0.4, 0.3, 0.2], 0.35)] {
        let e = Ellipsoid { center, radii: [r, r, r], axes: rotation(&mut rng), dim: 3 };
        let sphere = Sphere { center, radius: r };
        let a = intersection_surface_ellipsoid(&s, &e, &opts(tol), &mut QueryStats::default()).unwrap();
        let b = intersection_surface_sphere(&s, &sphere, &opts(tol), &mut QueryStats::default()).unwrap();
        assert_eq!(a.intersects, b.intersects);
        assert_eq!(a.curves.len(), b.curves.len(), "{center:?}");
        for (x, y) in a.curves.iter().zip(&b.curves) {
            assert_eq!(x.closed, y.closed);
        }
        assert_eq!(touches_surface_ellipsoid(&s, &e, &opts(tol)).maybe, touches_surface_sphere(&s, &sphere, &opts(tol)).maybe);
        assert!(!a.intersects || touches_surface_ellipsoid(&s, &e, &opts(tol)).maybe);
        // Closed form: every vertex on the sphere.
        for c in &a.curves {
            for x in &c.xyz {
                assert!((dist(x, &center) - r).abs() <= tol);
            }
        }
        check_curves(&p, &RefEllipsoid(&e), &a, tol, 12, "ellipsoid-sphere");
    }
    // Distance: |c| - 1 - r for a ball out along a direction of the octant.
    for (k, r) in [(1.5, 0.2), (2.0, 0.5), (1.2, 0.6)] {
        let dir = unit(&[1.0, 0.7, 0.4]);
        let center = [k * dir[0], k * dir[1], k * dir[2]];
        let e = Ellipsoid { center, radii: [r, r, r], axes: rotation(&mut rng), dim: 3 };
        let d = distance_surface_ellipsoid(&s, &e, &opts(tol), &mut QueryStats::default()).unwrap();
        let want = (k - 1.0 - r).max(0.0);
        assert!((d.distance - want).abs() <= tol, "{} vs {want}", d.distance);
        assert_eq!(d.intersects, want == 0.0);
        if want > 0.0 {
            let (a, b) = d.closest.clone().unwrap();
            assert!(dist(&a.point, &dir) <= 1e-3, "{:?}", a.point);
            assert!((dist(&a.point, &b.point) - d.distance).abs() <= tol);
        }
    }
}

/// Dense (u, v) sampling of the reference point–ellipsoid distance, the best
/// samples polished by a pattern search that halves its step.
fn reference_ellipsoid_distance(p: &RefPatch, e: &RefEllipsoid) -> f64 {
    let g = 60;
    let f = |u: f64, v: f64| e.distance(&p.eval(u.clamp(0.0, 1.0), v.clamp(0.0, 1.0)));
    let mut samples: Vec<(f64, f64, f64)> = Vec::new();
    for i in 0..=g {
        for j in 0..=g {
            let (u, v) = (i as f64 / g as f64, j as f64 / g as f64);
            samples.push((f(u, v), u, v));
        }
    }
    samples.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut best = f64::INFINITY;
    for &(d0, u0, v0) in samples.iter().take(12) {
        let (mut d, mut u, mut v) = (d0, u0, v0);
        let mut h = 1.0 / g as f64;
        while h > 1e-13 {
            let mut moved = false;
            for (du, dv) in [(h, 0.0), (-h, 0.0), (0.0, h), (0.0, -h), (h, h), (-h, -h), (h, -h), (-h, h)] {
                let (nu, nv) = ((u + du).clamp(0.0, 1.0), (v + dv).clamp(0.0, 1.0));
                let nd = f(nu, nv);
                if nd < d {
                    (d, u, v, moved) = (nd, nu, nv, true);
                }
            }
            if !moved {
                h *= 0.5;
            }
        }
        best = best.min(d);
    }
    best
}

#[test]
fn rotated_ellipsoids_against_wavy_patches() {
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let tol = 1e-6;
    let mut crossing = 0;
    for case in 0..6 {
        let p = wavy(&mut rng, 0.4);
        let s = p.kernel();
        let radii = [rng.gen_range(0.2..0.8), rng.gen_range(0.2..0.8), rng.gen_range(0.1..0.5)];
        let axes = rotation(&mut rng);
        // Crossing the patch near its middle.
        let center = [rng.gen_range(0.6..1.4), rng.gen_range(0.6..1.4), rng.gen_range(-0.2..0.2)];
        let e = Ellipsoid { center, radii, axes, dim: 3 };
        let res = intersection_surface_ellipsoid(&s, &e, &opts(tol), &mut QueryStats::default()).unwrap();
        let what = format!("ellipsoid {case}");
        check_curves(&p, &RefEllipsoid(&e), &res, tol, 24, &what);
        crossing += usize::from(!res.curves.is_empty());
        if res.intersects {
            assert!(touches_surface_ellipsoid(&s, &e, &opts(tol)).maybe, "{what}: the sign test said no");
            let d = distance_surface_ellipsoid(&s, &e, &opts(tol), &mut QueryStats::default()).unwrap();
            assert!(d.intersects && d.distance == 0.0, "{what}: they meet");
        }
        // The same ellipsoid lifted clear of the patch: the Euclidean gap.
        let lifted = Ellipsoid { center: [center[0], center[1], center[2] + 1.3], ..e };
        let d = distance_surface_ellipsoid(&s, &lifted, &opts(tol), &mut QueryStats::default()).unwrap();
        let want = reference_ellipsoid_distance(&p, &RefEllipsoid(&lifted));
        assert!(d.distance <= want + tol && d.distance >= want - tol, "{what}: {} vs reference {want}", d.distance);
        if want > tol {
            let (a, b) = d.closest.clone().unwrap();
            assert!(dist(&p.eval(a.param[0], a.param[1]), &a.point) <= tol);
            assert!(RefEllipsoid(&lifted).value(&b.point).abs() <= 1e-9, "the foot is on the ellipsoid");
            assert!((dist(&a.point, &b.point) - d.distance).abs() <= tol);
        }
        // And far away: the quick test proves no contact.
        let far = Ellipsoid { center: [center[0], center[1], center[2] + 5.0], ..e };
        assert!(!touches_surface_ellipsoid(&s, &far, &opts(tol)).maybe);
    }
    assert!(crossing >= 4, "only {crossing} of 6 ellipsoids cross their patch");
}

#[test]
fn an_ellipsoid_crossing_a_patch_cuts_one_closed_curve_and_a_patch_inside_meets_it() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let p = wavy(&mut rng, 0.1);
    let s = p.kernel();
    let tol = 1e-6;
    let z = p.eval(0.5, 0.5)[2];
    let e = Ellipsoid { center: [1.0, 1.0, z], radii: [0.3, 0.2, 0.5], axes: rotation(&mut rng), dim: 3 };
    let res = intersection_surface_ellipsoid(&s, &e, &opts(tol), &mut QueryStats::default()).unwrap();
    assert_eq!(res.curves.len(), 1);
    assert!(res.curves[0].closed);
    check_curves(&p, &RefEllipsoid(&e), &res, tol, 24, "closed egg");
    assert!(touches_surface_ellipsoid(&s, &e, &opts(tol)).maybe);
    // A patch wholly inside a large ellipsoid.
    let big = Ellipsoid { center: [1.0, 1.0, 0.0], radii: [3.0, 3.5, 2.0], axes: rotation(&mut rng), dim: 3 };
    let inside = intersection_surface_ellipsoid(&s, &big, &opts(tol), &mut QueryStats::default()).unwrap();
    assert!(inside.intersects && inside.curves.is_empty());
    assert!(touches_surface_ellipsoid(&s, &big, &opts(tol)).maybe);
    let d = distance_surface_ellipsoid(&s, &big, &opts(tol), &mut QueryStats::default()).unwrap();
    assert!(d.intersects && d.distance == 0.0);
}

#[test]
fn a_lone_metaball_is_the_sphere_of_half_its_radius() {
    let p = octant();
    let s = p.kernel();
    let tol = 1e-7;
    for (center, radius) in [([1.0, 0.3, 0.3], 0.6), ([0.5, 0.5, 0.7], 0.8), ([0.2, 0.9, 0.1], 0.5)] {
        let mb = Metaballs { balls: vec![Ball { center, radius, strength: 1.0 }], threshold: 0.5 };
        let sphere = Sphere { center, radius: radius / 2.0 };
        let a = intersection_surface_metaballs(&s, &mb, &opts(tol), &mut QueryStats::default()).unwrap();
        let b = intersection_surface_sphere(&s, &sphere, &opts(tol), &mut QueryStats::default()).unwrap();
        assert_eq!(a.intersects, b.intersects);
        assert_eq!(a.curves.len(), b.curves.len(), "{center:?}");
        for (x, y) in a.curves.iter().zip(&b.curves) {
            assert_eq!(x.closed, y.closed);
        }
        for c in &a.curves {
            for x in &c.xyz {
                assert!((dist(x, &center) - radius / 2.0).abs() <= tol, "closed form: on the sphere of radius R/2");
            }
        }
        assert!(!a.intersects || touches_surface_metaballs(&s, &mb, &opts(tol)).maybe);
        check_curves(&p, &RefBlobs(&mb), &a, tol, 12, "lone ball");
    }
    for (k, radius) in [(1.6, 0.4), (2.5, 1.0)] {
        let dir = unit(&[0.3, 1.0, 0.5]);
        let center = [k * dir[0], k * dir[1], k * dir[2]];
        let mb = Metaballs { balls: vec![Ball { center, radius, strength: 1.0 }], threshold: 0.5 };
        let d = distance_surface_metaballs(&s, &mb, &opts(tol), &mut QueryStats::default()).unwrap();
        let want = k - 1.0 - radius / 2.0;
        assert!((d.distance - want).abs() <= tol, "{} vs {want}", d.distance);
        assert!(!d.intersects);
        assert!(
            !touches_surface_metaballs(
                &s,
                &Metaballs { balls: vec![Ball { center: [5.0, 5.0, 5.0], radius, strength: 1.0 }], threshold: 0.5 },
                &opts(tol)
            )
            .maybe
        );
    }
}

/// Points of the iso-surface F = T: along rays from every ball center, the
/// outermost crossing by bisection.
fn iso_samples(mb: &Metaballs, rays: usize) -> Vec<V3> {
    let f = RefBlobs(mb);
    let mut out = Vec::new();
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    for b in &mb.balls {
        for k in 0..rays {
            let z = 1.0 - 2.0 * (k as f64 + 0.5) / rays as f64;
            let r = (1.0 - z * z).sqrt();
            let dir = [r * (golden * k as f64).cos(), r * (golden * k as f64).sin(), z];
            let at = |t: f64| [b.center[0] + t * dir[0], b.center[1] + t * dir[1], b.center[2] + t * dir[2]];
            // Outward from the farthest point still inside.
            let steps = 400;
            let reach = 2.0 * mb.balls.iter().map(|c| dist(&c.center, &b.center) + c.radius).fold(0.0, f64::max);
            let mut last_inside = None;
            for s in 0..=steps {
                let t = reach * s as f64 / steps as f64;
                if f.value(&at(t)) < 0.0 {
                    last_inside = Some(t);
                }
            }
            let Some(t0) = last_inside else { continue };
            let (mut lo, mut hi) = (t0, t0 + reach / steps as f64);
            for _ in 0..100 {
                let m = 0.5 * (lo + hi);
                if f.value(&at(m)) < 0.0 {
                    lo = m;
                } else {
                    hi = m;
                }
            }
            out.push(at(0.5 * (lo + hi)));
        }
    }
    out
}

#[test]
fn overlapping_metaballs_against_the_octant_and_wavy_patches() {
    let p = octant();
    let s = p.kernel();
    let tol = 1e-6;
    let blobs = |c1: V3, c2: V3| Metaballs {
        balls: vec![Ball { center: c1, radius: 0.6, strength: 1.0 }, Ball { center: c2, radius: 0.5, strength: 1.0 }],
        threshold: 0.5,
    };
    let mb = blobs([1.0, 0.3, 0.3], [0.7, 0.7, 0.2]);
    let res = intersection_surface_metaballs(&s, &mb, &opts(tol), &mut QueryStats::default()).unwrap();
    assert!(res.intersects && !res.curves.is_empty());
    assert!(touches_surface_metaballs(&s, &mb, &opts(tol)).maybe);
    check_curves(&p, &RefBlobs(&mb), &res, tol, 16, "blobs on the octant");
    let d = distance_surface_metaballs(&s, &mb, &opts(tol), &mut QueryStats::default()).unwrap();
    assert!(d.intersects && d.distance == 0.0);

    let mut rng = ChaCha8Rng::seed_from_u64(41);
    for case in 0..3 {
        let w = wavy(&mut rng, 0.3);
        let ws = w.kernel();
        let c1 = [rng.gen_range(0.6..1.4), rng.gen_range(0.6..1.4), rng.gen_range(-0.1..0.1)];
        let c2 = [c1[0] + rng.gen_range(-0.4..0.4), c1[1] + rng.gen_range(-0.4..0.4), rng.gen_range(-0.1..0.1)];
        let mb = blobs(c1, c2);
        let res = intersection_surface_metaballs(&ws, &mb, &opts(tol), &mut QueryStats::default()).unwrap();
        let what = format!("blobs on wavy {case}");
        assert!(!res.curves.is_empty(), "{what}: the blobs cross the patch");
        check_curves(&w, &RefBlobs(&mb), &res, tol, 24, &what);
        if res.intersects {
            assert!(touches_surface_metaballs(&ws, &mb, &opts(tol)).maybe, "{what}: the sign test said no");
        }
        // Lifted clear: the gap is attained and no larger than the brute
        // force over surface samples and iso-surface samples.
        let lift = |c: V3| [c[0], c[1], c[2] + 1.0];
        let up = blobs(lift(c1), lift(c2));
        let d = distance_surface_metaballs(&ws, &up, &opts(tol), &mut QueryStats::default()).unwrap();
        assert!(!d.intersects && d.distance > 0.0, "{what}");
        let (a, b) = d.closest.clone().unwrap();
        assert!(dist(&w.eval(a.param[0], a.param[1]), &a.point) <= tol);
        assert!(RefBlobs(&up).gap(&b.point) <= tol, "{what}: the foot is on the iso-surface");
        assert!((dist(&a.point, &b.point) - d.distance).abs() <= tol);
        let iso = iso_samples(&up, 1500);
        let g = 50;
        let mut brute = f64::INFINITY;
        for i in 0..=g {
            for j in 0..=g {
                let x = w.eval(i as f64 / g as f64, j as f64 / g as f64);
                for y in &iso {
                    brute = brute.min(dist(&x, y));
                }
            }
        }
        assert!(d.distance <= brute + tol, "{what}: {} above the brute force {brute}", d.distance);
        assert!(brute - d.distance <= 0.05, "{what}: {} far below the brute force {brute}", d.distance);
    }
}
