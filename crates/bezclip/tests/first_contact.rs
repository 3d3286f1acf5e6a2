//! `first_contact` of swept spheres, checked against closed forms and
//! against references written here, independent of the library:
//!
//! - closed forms: a ball falling straight onto a plane patch, a ball on a
//!   parabola against a plane, against a plane patch and against the exact
//!   sphere octant (the quartic |C(t)|² = (r + R)² solved by dense sampling
//!   and bisection of its power form), an arc around a cylinder patch at
//!   constant clearance, straight paths against points and balls (the
//!   quadratic |A + s(B - A) - Q|² = ρ² by the formula);
//! - the no-tunnelling case: a fast ball against a thin wall of two patches
//!   1e-6 apart, and against a single patch with a tiny ball;
//! - meshes and metaballs: dense sampling of the path with a point–triangle
//!   distance (and a metaball field) written here, bisection between the
//!   last clear and the first touching sample;
//! - no-hit clearance: dense sampling of the path, each sample's gap by a
//!   dense (u, v) grid polished by Newton's method on the patch written
//!   here, then a golden-section polish in time.

use bezclip::curve::{Curve, RationalBezierCurve};
use bezclip::motion::parabola;
use bezclip::query::dispatch::{run, Answer, Op};
use bezclip::query::first_contact::FirstContactResult;
use bezclip::query::{QueryOptions, QueryStats};
use bezclip::shape::{Ball, Metaballs, Plane, Point, Shape, Sphere, SweptSphere, TriangleMesh};
use bezclip::surface::{RationalBezierSurface, Surface};

mod support;
use support::{add, cross, dist, dot, norm, scale, sub};

type V = [f64; 3];

const TOL: f64 = 1e-9;

fn first_contact(swept: &SweptSphere, b: &Shape, tol: f64) -> FirstContactResult {
    let mut stats = QueryStats::default();
    match run(Op::FirstContact, &Shape::SweptSphere(swept.clone()), b, &QueryOptions::with_tolerance(tol), &mut stats) {
        Ok(Answer::FirstContact(r)) => r,
        other => panic!("first_contact failed: {other:?}"),
    }
}

fn segment_path(a: V, b: V) -> Curve {
    Curve::from_bezier(RationalBezierCurve::new(&[a, b], None, 3))
}

/// The flat bicubic patch z = h over [x0, x1] × [y0, y1], control points
/// spaced unevenly in x (a non-uniform but exact parametrization).
fn flat_patch(x0: f64, x1: f64, y0: f64, y1: f64, h: f64) -> Surface {
    let xs = [0.0, 0.2, 0.7, 1.0];
    let pts: Vec<Vec<V>> = (0..4).map(|i| (0..4).map(|j| [x0 + (x1 - x0) * xs[i], y0 + (y1 - y0) * j as f64 / 3.0, h]).collect()).collect();
    Surface::from_bezier(RationalBezierSurface::new(&pts, None))
}

/// The vertical plane patch x = x0 over y, z in [-1, 1] (bilinear).
fn wall(x0: f64) -> Surface {
    let pts = vec![vec![[x0, -1.0, -1.0], [x0, -1.0, 1.0]], vec![[x0, 1.0, -1.0], [x0, 1.0, 1.0]]];
    Surface::from_bezier(RationalBezierSurface::new(&pts, None))
}

/// The exact octant of the sphere of radius R about the origin (rational
/// biquadratic, pole at u = 1).
fn octant(radius: f64) -> Surface {
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let arc = [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
    let aw = [1.0, s, 1.0];
    let pts: Vec<Vec<V>> = (0..3)
        .map(|i| {
            (0..3)
                .map(|j| {
                    let p: V = arc[j];
                    let q = match i {
                        0 => p,
                        1 => [p[0], p[1], 1.0],
                        _ => [0.0, 0.0, 1.0],
                    };
                    scale(&q, radius)
                })
                .collect()
        })
        .collect();
    let w: Vec<Vec<f64>> = (0..3).map(|i| (0..3).map(|j| aw[i] * aw[j]).collect()).collect();
    Surface::from_bezier(RationalBezierSurface::new(&pts, Some(&w)))
}

/// The quarter cylinder x² + y² = R², 0 <= z <= 2.
fn quarter_cylinder(radius: f64) -> Surface {
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let arc = [[1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let aw = [1.0, s, 1.0];
    let p: Vec<Vec<V>> = (0..3).map(|i| (0..2).map(|j| [radius * arc[i][0], radius * arc[i][1], 2.0 * j as f64]).collect()).collect();
    let w: Vec<Vec<f64>> = (0..3).map(|i| vec![aw[i]; 2]).collect();
    Surface::from_bezier(RationalBezierSurface::new(&p, Some(&w)))
}

/// The quarter circle of radius R at height z, from angle 0 to 90°.
fn quarter_arc(radius: f64, z: f64) -> Curve {
    let s = std::f64::consts::FRAC_1_SQRT_2;
    Curve::from_bezier(RationalBezierCurve::new(&[[radius, 0.0, z], [radius, radius, z], [0.0, radius, z]], Some(&[1.0, s, 1.0]), 3))
}

fn assert_hit(r: &FirstContactResult, time: f64, time_tol: f64, what: &str) -> bezclip::query::first_contact::SweptPlace {
    let c = r.contact.clone().unwrap_or_else(|| panic!("{what}: expected a hit at {time}, got {r:?}"));
    assert!((c.time - time).abs() <= time_tol, "{what}: time {} vs {time} (off {:e})", c.time, (c.time - time).abs());
    c
}

// ---------------------------------------------------------------------------
// Closed forms.

#[test]
fn ball_falling_straight_onto_a_plane_patch() {
    // x(t) = (0.3, -0.2, h - g t²/2) on [0, 1]; the ball (radius r) touches
    // z = 0 when h - g t²/2 = r: t = sqrt(2 (h - r) / g).
    let (h, g, r) = (2.0, 9.81, 0.25);
    let path = parabola(&[0.3, -0.2, h], &[0.0, 0.0, 0.0], &[0.0, 0.0, -g], 0.0, 1.0, 3);
    let swept = SweptSphere { radius: r, path };
    let res = first_contact(&swept, &Shape::Surface(flat_patch(-1.0, 1.0, -1.0, 1.0, 0.0)), TOL);
    let t = (2.0 * (h - r) / g).sqrt();
    let c = assert_hit(&res, t, 2.0 * TOL / (g * t), "falling ball");
    assert!(dist(&c.at.point, &[0.3, -0.2, 0.0]) <= 1e-6, "contact point {:?}", c.at.point);
    assert!((c.center[2] - r).abs() <= 2.0 * TOL);
    // The contact place lies on the patch (z = 0) and its param maps there.
    assert!(c.at.point[2].abs() <= TOL && c.at.param.len() == 2);
}

#[test]
fn ball_on_a_parabola_against_a_plane_and_a_plane_patch() {
    // x(t) = (vx t, 0, h + vz t - g t²/2): z = r at
    // t = (vz + sqrt(vz² + 2 g (h - r))) / g.
    let (h, vx, vz, g, r) = (1.0, 2.0, 3.0, 9.81, 0.1);
    let path = parabola(&[0.0, 0.0, h], &[vx, 0.0, vz], &[0.0, 0.0, -g], 0.0, 1.5, 3);
    let t = (vz + (vz * vz + 2.0 * g * (h - r)).sqrt()) / g;
    let swept = SweptSphere { radius: r, path };
    let plane = Shape::Plane(Plane { origin: [0.0, 0.0, 0.0], normal: [0.0, 0.0, 2.0] });
    let speed = (vx * vx + (vz - g * t).powi(2)).sqrt();
    let c = assert_hit(&first_contact(&swept, &plane, TOL), t, 2.0 * TOL / speed, "plane");
    assert!(dist(&c.at.point, &[vx * t, 0.0, 0.0]) <= 4.0 * TOL);
    let c = assert_hit(&first_contact(&swept, &Shape::Surface(flat_patch(0.0, 4.0, -1.0, 1.0, 0.0)), TOL), t, 2.0 * TOL / speed, "patch");
    assert!(dist(&c.at.point, &[vx * t, 0.0, 0.0]) <= 1e-6);
    // Below the path: the plane z = -5 is never reached within 1.5 s.
    let low = Shape::Plane(Plane { origin: [0.0, 0.0, -10.0], normal: [0.0, 0.0, 1.0] });
    let res = first_contact(&swept, &low, TOL);
    assert!(!res.is_hit());
    let (gap, at) = res.clearance.expect("clearance");
    let z_end = h + vz * 1.5 - 0.5 * g * 1.5 * 1.5;
    assert!((gap - (z_end + 10.0 - r)).abs() <= TOL, "clearance {gap}");
    assert!((at.time - 1.5).abs() <= 1e-9);
}

/// The first root in [0, T] of f by dense sampling and bisection.
fn first_root(f: impl Fn(f64) -> f64, t_end: f64, n: usize) -> Option<f64> {
    let mut prev = (0.0, f(0.0));
    if prev.1 <= 0.0 {
        return Some(0.0);
    }
    for i in 1..=n {
        let t = t_end * i as f64 / n as f64;
        let y = f(t);
        if y <= 0.0 {
            let (mut a, mut b) = (prev.0, t);
            for _ in 0..200 {
                let m = 0.5 * (a + b);
                if f(m) > 0.0 {
                    a = m;
                } else {
                    b = m;
                }
            }
            return Some(0.5 * (a + b));
        }
        prev = (t, y);
    }
    None
}

#[test]
fn ball_on_a_parabola_against_a_sphere_patch_and_a_sphere() {
    // The center reaches |C(t)| = r + R: the quartic in t, solved here by
    // sampling and bisection of its power form.
    let (radius, r, g) = (1.0, 0.2, 9.81);
    let x0 = [-1.5, 0.4, 2.0];
    let v = [3.0, 0.5, 1.0];
    let path = parabola(&x0, &v, &[0.0, 0.0, -g], 0.0, 1.0, 3);
    let c_of = |t: f64| [x0[0] + v[0] * t, x0[1] + v[1] * t, x0[2] + v[2] * t - 0.5 * g * t * t];
    let t = first_root(|t| norm(&c_of(t)) - (r + radius), 1.0, 10000).expect("the path meets the ball");
    let center = c_of(t);
    assert!(center.iter().all(|&x| x > 0.0), "the contact must fall in the octant: {center:?}");
    let swept = SweptSphere { radius: r, path };
    let vel = [v[0], v[1], v[2] - g * t];
    let ttol = 2.0 * TOL / norm(&vel);
    let c = assert_hit(&first_contact(&swept, &Shape::Surface(octant(radius)), TOL), t, ttol, "octant");
    let foot = scale(&center, radius / norm(&center));
    assert!(dist(&c.at.point, &foot) <= 1e-6, "octant contact {:?} vs {foot:?}, center {:?} vs {center:?}", c.at, c.center);
    let c = assert_hit(&first_contact(&swept, &Shape::Sphere(Sphere { center: [0.0; 3], radius }), TOL), t, ttol, "sphere");
    assert!(dist(&c.at.point, &scale(&center, radius / norm(&center))) <= 4.0 * TOL);
}

#[test]
fn arc_around_a_cylinder_patch_at_constant_clearance() {
    // The center runs on a quarter circle of radius 2 at z = 1 around the
    // quarter cylinder of radius 1: the gap is 2 - 1 - r everywhere.
    let r = 0.5;
    let swept = SweptSphere { radius: r, path: quarter_arc(2.0, 1.0) };
    let res = first_contact(&swept, &Shape::Surface(quarter_cylinder(1.0)), TOL);
    assert!(!res.is_hit(), "{res:?}");
    let (gap, at) = res.clearance.expect("clearance");
    assert!((gap - 0.5).abs() <= TOL, "clearance {gap}");
    assert!((norm(&[at.center[0], at.center[1], 0.0]) - 2.0).abs() <= TOL);
    assert!((norm(&[at.at.point[0], at.at.point[1], 0.0]) - 1.0).abs() <= TOL);
    // A ball of radius 1 (gap 0) touches from the start.
    let swept = SweptSphere { radius: 1.0, path: quarter_arc(2.0, 1.0) };
    let c = assert_hit(&first_contact(&swept, &Shape::Surface(quarter_cylinder(1.0)), TOL), 0.0, 1e-12, "touching arc");
    assert!(dist(&c.at.point, &[1.0, 0.0, 1.0]) <= 1e-6);
}

#[test]
fn fast_ball_never_tunnels_through_a_thin_wall() {
    // Two patches 1e-6 apart; a ball of radius 1e-3 crossing 20 units in
    // the path's unit time touches the first wall when its center reaches
    // x = 1 - r: s = (11 - r) / 20.
    let r = 1e-3;
    let walls = Surface::new([wall(1.0), wall(1.0 + 1e-6)].into_iter().flat_map(|s| s.patches).collect());
    let swept = SweptSphere { radius: r, path: segment_path([-10.0, 0.1, 0.2], [10.0, 0.1, 0.2]) };
    let c = assert_hit(&first_contact(&swept, &Shape::Surface(walls), TOL), (11.0 - r) / 20.0, 2.0 * TOL / 20.0, "thin wall");
    assert!(dist(&c.at.point, &[1.0, 0.1, 0.2]) <= 1e-6);
    // The second wall alone, from the other side: first contact on x = 1 + 1e-6 + r.
    let back = SweptSphere { radius: r, path: segment_path([10.0, 0.1, 0.2], [-10.0, 0.1, 0.2]) };
    assert_hit(&first_contact(&back, &Shape::Surface(wall(1.0 + 1e-6)), TOL), (9.0 - 1e-6 - r) / 20.0, 2.0 * TOL / 20.0, "back wall");
    // A single zero-thickness patch and a tiny ball passing through it fast.
    let tiny = SweptSphere { radius: 1e-7, path: segment_path([-100.0, 0.3, -0.4], [100.0, 0.3, -0.4]) };
    assert_hit(&first_contact(&tiny, &Shape::Surface(wall(0.5)), TOL), (100.5 - 1e-7) / 200.0, 2.0 * TOL / 200.0, "tiny ball");
}

#[test]
fn straight_paths_against_points_and_balls() {
    // |A + s(B - A) - Q|² = ρ²: s = (-b - sqrt(b² - ac)) / a with
    // a = |B - A|², b = (B - A)·(A - Q), c = |A - Q|² - ρ².
    let (a, b) = ([-2.0, 0.3, 0.1], [3.0, -0.2, 0.4]);
    let q = [0.5, 0.5, 0.5];
    for (r, big) in [(0.4, 0.0), (0.1, 0.35), (0.05, 0.0)] {
        let rho: f64 = r + big;
        let d = sub(&b, &a);
        let aq = sub(&a, &q);
        let (qa, qb, qc) = (dot(&d, &d), dot(&d, &aq), dot(&aq, &aq) - rho * rho);
        let disc = qb * qb - qa * qc;
        let swept = SweptSphere { radius: r, path: segment_path(a, b) };
        let target = if big > 0.0 { Shape::Sphere(Sphere { center: q, radius: big }) } else { Shape::Point(Point { at: q }) };
        let res = first_contact(&swept, &target, TOL);
        if disc > 0.0 {
            let s = (-qb - disc.sqrt()) / qa;
            let c = assert_hit(&res, s, 2.0 * TOL / qa.sqrt(), "straight");
            assert!((dist(&c.center, &q) - rho).abs() <= 2.0 * TOL);
        } else {
            assert!(!res.is_hit());
            // The closest approach of the line: the foot of q.
            let s = -qb / qa;
            let foot = add(&a, &scale(&d, s));
            let (gap, at) = res.clearance.unwrap();
            assert!((gap - (dist(&foot, &q) - rho)).abs() <= TOL, "clearance {gap}");
            assert!((at.time - s).abs() <= 1e-6);
        }
    }
}

// ---------------------------------------------------------------------------
// Meshes and metaballs against dense sampling.

/// Point–triangle distance written independently: the projection onto the
/// plane when it falls inside (barycentric signs), else the nearest edge.
fn ref_point_triangle(p: &V, a: &V, b: &V, c: &V) -> f64 {
    let n = cross(&sub(b, a), &sub(c, a));
    let nn = dot(&n, &n);
    let h = dot(&sub(p, a), &n) / nn;
    let f = sub(p, &scale(&n, h));
    let inside = [(a, b), (b, c), (c, a)].iter().all(|(u, v)| dot(&cross(&sub(v, u), &sub(&f, u)), &n) >= 0.0);
    if inside {
        return h.abs() * nn.sqrt();
    }
    let seg = |u: &V, v: &V| {
        let d = sub(v, u);
        let t = (dot(&sub(p, u), &d) / dot(&d, &d)).clamp(0.0, 1.0);
        dist(p, &add(u, &scale(&d, t)))
    };
    seg(a, b).min(seg(b, c)).min(seg(c, a))
}

/// A bumpy height-field mesh over [-1, 1]²: z = 0.2 sin(2x) cos(3y).
fn bumpy_mesh(n: usize) -> TriangleMesh {
    let mut vertices = Vec::new();
    for i in 0..=n {
        for j in 0..=n {
            let (x, y) = (-1.0 + 2.0 * i as f64 / n as f64, -1.0 + 2.0 * j as f64 / n as f64);
            vertices.push([x, y, 0.2 * (2.0 * x).sin() * (3.0 * y).cos()]);
        }
    }
    let mut triangles = Vec::new();
    let id = |i: usize, j: usize| i * (n + 1) + j;
    for i in 0..n {
        for j in 0..n {
            triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    TriangleMesh { vertices, triangles }
}

fn mesh_gap(mesh: &TriangleMesh, x: &V) -> f64 {
    mesh.triangles
        .iter()
        .map(|t| ref_point_triangle(x, &mesh.vertices[t[0]], &mesh.vertices[t[1]], &mesh.vertices[t[2]]))
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn mesh_first_contact_matches_dense_sampling() {
    let mesh = bumpy_mesh(8);
    let r = 0.15;
    for (k, (x0, v)) in
        [([-1.2, -0.3, 1.0], [2.0, 0.6, 1.0]), ([0.9, 0.8, 0.9], [-1.5, -1.2, 0.5]), ([-0.5, 0.1, 1.5], [0.4, 0.0, 0.0])].iter().enumerate()
    {
        let g = [0.0, 0.0, -9.81];
        let path = parabola(x0, v, &g, 0.0, 0.8, 3);
        let pos = |t: f64| add(&add(x0, &scale(v, t)), &scale(&g, 0.5 * t * t));
        let t_ref = first_root(|t| mesh_gap(&mesh, &pos(t)) - r, 0.8, 4000).expect("the ball lands on the mesh");
        let swept = SweptSphere { radius: r, path };
        let c = assert_hit(&first_contact(&swept, &Shape::TriangleMesh(mesh.clone()), TOL), t_ref, 1e-7, &format!("mesh case {k}"));
        assert!((mesh_gap(&mesh, &c.center) - r).abs() <= 2.0 * TOL, "gap at contact");
        assert!((dist(&c.center, &c.at.point) - r).abs() <= 2.0 * TOL);
    }
}

#[test]
fn mesh_clearance_matches_dense_sampling() {
    let mesh = bumpy_mesh(6);
    let r = 0.1;
    let (a, b) = ([-1.5, -0.2, 0.6], [1.5, 0.4, 0.45]);
    let swept = SweptSphere { radius: r, path: segment_path(a, b) };
    let res = first_contact(&swept, &Shape::TriangleMesh(mesh.clone()), TOL);
    assert!(!res.is_hit());
    let (gap, _) = res.clearance.unwrap();
    let pos = |s: f64| add(&a, &scale(&sub(&b, &a), s));
    let reference = golden_min(|s| mesh_gap(&mesh, &pos(s)) - r, 4000);
    assert!((gap - reference).abs() <= 4.0 * TOL, "clearance {gap} vs {reference}");
}

/// The global minimum of f on [0, 1]: dense samples, then golden section
/// around the best one.
fn golden_min(f: impl Fn(f64) -> f64, n: usize) -> f64 {
    let mut best = (0.0, f(0.0));
    for i in 1..=n {
        let s = i as f64 / n as f64;
        let y = f(s);
        if y < best.1 {
            best = (s, y);
        }
    }
    let h = 1.0 / n as f64;
    let (mut lo, mut hi) = ((best.0 - h).max(0.0), (best.0 + h).min(1.0));
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..200 {
        let x1 = hi - phi * (hi - lo);
        let x2 = lo + phi * (hi - lo);
        if f(x1) <= f(x2) {
            hi = x2;
        } else {
            lo = x1;
        }
    }
    f(0.5 * (lo + hi)).min(best.1)
}

fn field(balls: &[(V, f64, f64)], x: &V) -> f64 {
    balls
        .iter()
        .map(|(c, rad, q)| {
            let s = dot(&sub(x, c), &sub(x, c)) / (rad * rad);
            if s > 1.0 {
                0.0
            } else {
                // Σ d_k B_k³(s), d = (1, 5/27, 0, 0).
                q * ((1.0 - s).powi(3) + 5.0 / 27.0 * 3.0 * s * (1.0 - s).powi(2))
            }
        })
        .sum()
}

#[test]
fn metaballs_first_contact() {
    // One ball (q = 1, T = 1/2) is the sphere of radius R/2: closed form.
    let (big, r) = (1.0, 0.1);
    let one = Metaballs { balls: vec![Ball { center: [0.0; 3], radius: 2.0 * big, strength: 1.0 }], threshold: 0.5 };
    let (a, b) = ([-2.0, 0.3, 0.1], [3.0, -0.2, 0.4]);
    let d = sub(&b, &a);
    let (qa, qb, qc) = (dot(&d, &d), dot(&d, &a), dot(&a, &a) - (r + big) * (r + big));
    let s = (-qb - (qb * qb - qa * qc).sqrt()) / qa;
    let swept = SweptSphere { radius: r, path: segment_path(a, b) };
    let c = assert_hit(&first_contact(&swept, &Shape::Metaballs(one), TOL), s, 4.0 * TOL / qa.sqrt(), "one metaball");
    assert!((norm(&c.at.point) - big).abs() <= 1e-6);
    // Two overlapping balls and a tiny swept ball: the contact is where
    // the field along the path first reaches T (dense sampling here).
    let balls = [([0.0, 0.0, 0.0], 1.0, 1.0), ([0.8, 0.1, 0.0], 1.0, 1.0)];
    let mb = Metaballs { balls: balls.iter().map(|(c, rad, q)| Ball { center: *c, radius: *rad, strength: *q }).collect(), threshold: 0.5 };
    let r = 1e-7;
    let (a, b) = ([-1.0, 0.9, 0.2], [2.0, -0.3, -0.1]);
    let pos = |s: f64| add(&a, &scale(&sub(&b, &a), s));
    let s_ref = first_root(|s| 0.5 - field(&balls, &pos(s)), 1.0, 20000).expect("the path enters the blob");
    let swept = SweptSphere { radius: r, path: segment_path(a, b) };
    let c = assert_hit(&first_contact(&swept, &Shape::Metaballs(mb), TOL), s_ref, 1e-6, "two metaballs");
    assert!((field(&balls, &c.at.point) - 0.5).abs() <= 1e-6);
}

// ---------------------------------------------------------------------------
// No-hit clearance against a surface.

/// A bicubic bump: z = 0.3 at the four middle control points, 0 around.
fn bump() -> Surface {
    let pts: Vec<Vec<V>> = (0..4)
        .map(|i| {
            (0..4)
                .map(|j| {
                    [
                        -1.0 + 2.0 * i as f64 / 3.0,
                        -1.0 + 2.0 * j as f64 / 3.0,
                        if (1..3).contains(&i) && (1..3).contains(&j) { 0.6 } else { 0.0 },
                    ]
                })
                .collect()
        })
        .collect();
    Surface::from_bezier(RationalBezierSurface::new(&pts, None))
}

/// The bump evaluated by power-form Bernstein sums (independent).
fn bump_eval(u: f64, v: f64) -> V {
    let b = |t: f64| [(1.0 - t).powi(3), 3.0 * t * (1.0 - t).powi(2), 3.0 * t * t * (1.0 - t), t.powi(3)];
    let (bu, bv) = (b(u), b(v));
    let mut p = [0.0; 3];
    for i in 0..4 {
        for j in 0..4 {
            let q = [
                -1.0 + 2.0 * i as f64 / 3.0,
                -1.0 + 2.0 * j as f64 / 3.0,
                if (1..3).contains(&i) && (1..3).contains(&j) { 0.6 } else { 0.0 },
            ];
            p = add(&p, &scale(&q, bu[i] * bv[j]));
        }
    }
    p
}

/// dist(x, bump) by a 40 × 40 grid and Newton polish on (u, v) with
/// central-difference derivatives, clamped to the square.
fn bump_distance(x: &V) -> f64 {
    let mut best = (0.0, 0.0, f64::INFINITY);
    for i in 0..=40 {
        for j in 0..=40 {
            let (u, v) = (i as f64 / 40.0, j as f64 / 40.0);
            let d = dist(&bump_eval(u, v), x);
            if d < best.2 {
                best = (u, v, d);
            }
        }
    }
    let (mut u, mut v) = (best.0, best.1);
    let f = |u: f64, v: f64| {
        let d = sub(&bump_eval(u, v), x);
        dot(&d, &d)
    };
    for _ in 0..50 {
        let h = 1e-5;
        let fu = (f(u + h, v) - f(u - h, v)) / (2.0 * h);
        let fv = (f(u, v + h) - f(u, v - h)) / (2.0 * h);
        let fuu = (f(u + h, v) - 2.0 * f(u, v) + f(u - h, v)) / (h * h);
        let fvv = (f(u, v + h) - 2.0 * f(u, v) + f(u, v - h)) / (h * h);
        let fuv = (f(u + h, v + h) - f(u + h, v - h) - f(u - h, v + h) + f(u - h, v - h)) / (4.0 * h * h);
        let det = fuu * fvv - fuv * fuv;
        if det <= 0.0 {
            break;
        }
        let du = (fvv * fu - fuv * fv) / det;
        let dv = (fuu * fv - fuv * fu) / det;
        u = (u - du).clamp(0.0, 1.0);
        v = (v - dv).clamp(0.0, 1.0);
        if du.abs() + dv.abs() < 1e-14 {
            break;
        }
    }
    f(u, v).sqrt().min(best.2)
}

#[test]
fn surface_clearance_matches_dense_sampling() {
    let r = 0.1;
    let (x0, v, g) = ([-1.2, -0.3, 1.2], [2.5, 0.5, 0.0], [0.0, 0.0, -1.0]);
    let path = parabola(&x0, &v, &g, 0.0, 1.0, 3);
    let swept = SweptSphere { radius: r, path };
    let res = first_contact(&swept, &Shape::Surface(bump()), TOL);
    assert!(!res.is_hit(), "{res:?}");
    let (gap, at) = res.clearance.unwrap();
    let pos = |t: f64| add(&add(&x0, &scale(&v, t)), &scale(&g, 0.5 * t * t));
    let reference = golden_min(|t| bump_distance(&pos(t)) - r, 200);
    assert!((gap - reference).abs() <= 1e-8, "clearance {gap} vs {reference}");
    assert!((dist(&at.center, &at.at.point) - r - gap).abs() <= 2.0 * TOL);
    // Lower the path onto the bump: a hit, at the first root of the
    // sampled gap.
    let (x1, g1) = ([-1.2, -0.3, 0.8], [0.0, 0.0, -4.0]);
    let pos = |t: f64| add(&add(&x1, &scale(&v, t)), &scale(&g1, 0.5 * t * t));
    let t_ref = first_root(|t| bump_distance(&pos(t)) - r, 1.0, 400).expect("lands");
    let swept = SweptSphere { radius: r, path: parabola(&x1, &v, &g1, 0.0, 1.0, 3) };
    assert_hit(&first_contact(&swept, &Shape::Surface(bump()), TOL), t_ref, 1e-7, "bump");
}

/// Straight paths onto the bump from head-on to grazing, and just past it:
/// the walk of conservative advancement and the halving after a stalled
/// walk must both land on the first root of the sampled gap, and a path
/// that clears the top by a little must not be called a hit.
#[test]
fn straight_paths_onto_a_bump_from_head_on_to_grazing() {
    let r = 0.1;
    // The bump's top is z ≈ 0.3375 at (0, 0); a ball touches it from above
    // at a center height of about 0.4375.
    let cases: [(V, V); 6] = [
        ([0.0, 0.0, 1.5], [0.0, 0.0, -0.5]),    // head-on onto the top
        ([-1.2, 0.1, 1.2], [0.4, 0.0, 0.0]),    // 45-ish degrees
        ([-1.5, -0.2, 0.9], [1.0, 0.3, 0.2]),   // shallow
        ([-1.5, 0.0, 0.47], [1.5, 0.0, 0.42]),  // grazing over the top
        ([-1.5, 0.3, 0.43], [1.5, -0.1, 0.43]), // grazing, a little lower
        ([-1.5, 0.0, 0.5], [1.5, 0.0, 0.5]),    // clears the top
    ];
    for (k, (a, b)) in cases.iter().enumerate() {
        let swept = SweptSphere { radius: r, path: segment_path(*a, *b) };
        let pos = |t: f64| add(a, &scale(&sub(b, a), t));
        let reference = first_root(|t| bump_distance(&pos(t)) - r, 1.0, 2000);
        let res = first_contact(&swept, &Shape::Surface(bump()), TOL);
        match reference {
            Some(t_ref) => {
                let c = assert_hit(&res, t_ref, 1e-6, &format!("path {k}"));
                assert!((bump_distance(&c.center) - r).abs() <= 1e-8, "path {k}: gap at the contact {:e}", bump_distance(&c.center) - r);
            }
            None => {
                assert!(!res.is_hit(), "path {k}: {res:?}");
                let (gap, _) = res.clearance.expect("a clearance");
                let sampled = golden_min(|t| bump_distance(&pos(t)) - r, 200);
                assert!((gap - sampled).abs() <= 1e-8, "path {k}: clearance {gap} vs {sampled}");
            }
        }
    }
}

// ---------------------------------------------------------------------------
// Through the document: FORMAT.md's fields.

#[test]
fn document_first_contact_fields() {
    // A ball of radius 0.5 moving along x from -3 to 3 past a point at
    // (0, 0.4): it touches when |x| = sqrt(0.25 - 0.16) = 0.3, s = 2.7 / 6.
    // Past a point at (0, 2): no hit, clearance 1.5 at s = 1/2.
    let text = r#"{ "version": 1, "tolerance": 1e-10,
      "shapes": {
        "ball": { "type": "swept_sphere", "radius": 0.5,
                  "path": { "type": "bezier_curve", "points": [[-3, 0], [3, 0]] } },
        "near": { "type": "point", "at": [0, 0.4] },
        "far": { "type": "point", "at": [0, 2] } },
      "queries": [ { "id": "near", "op": "first_contact", "a": "ball", "b": "near" },
                   { "id": "far", "op": "first_contact", "a": "ball", "b": "far" } ] }"#;
    let out: serde_json::Value = serde_json::from_str(&bezclip::document::run_text(text).unwrap()).unwrap();
    let near = &out["results"][0];
    assert_eq!(near["hit"], true);
    assert!((near["time"].as_f64().unwrap() - 2.7 / 6.0).abs() <= 1e-10);
    assert_eq!(near["center"].as_array().unwrap().len(), 2);
    assert!((near["center"][0].as_f64().unwrap() + 0.3).abs() <= 1e-9);
    assert_eq!(near["at"]["point"], serde_json::json!([0.0, 0.4]));
    assert!(near.get("clearance").is_none());
    let far = &out["results"][1];
    assert_eq!(far["hit"], false);
    assert!((far["clearance"].as_f64().unwrap() - 1.5).abs() <= 1e-10);
    assert!((far["clearance_time"].as_f64().unwrap() - 0.5).abs() <= 1e-9);
    assert!(far.get("time").is_none());
    // A pair first_contact does not take is refused before anything runs.
    let bad = text.replace(r#""b": "far""#, r#""b": "ball""#);
    let lines = bezclip::document::run_text(&bad).unwrap_err();
    assert_eq!(lines.len(), 1, "{lines:?}");
    assert!(lines[0].starts_with("queries[1]"), "{lines:?}");
}

// ---------------------------------------------------------------------------
// Curves.

#[test]
fn curve_targets_closed_forms_and_sampling() {
    let r = 0.3;
    let path = segment_path([-2.0, 0.0, 0.0], [2.0, 0.0, 0.0]);
    let swept = SweptSphere { radius: r, path: path.clone() };
    // A straight quadratic at x = 1, z = 0.1 across the path: the ball
    // touches it when sqrt((1 - x)² + 0.01) = r.
    let bar = Curve::from_bezier(RationalBezierCurve::new(&[[1.0, -1.0, 0.1], [1.0, 0.0, 0.1], [1.0, 1.0, 0.1]], None, 3));
    let x = 1.0 - (r * r - 0.01f64).sqrt();
    let c = assert_hit(&first_contact(&swept, &Shape::Curve(bar), TOL), (x + 2.0) / 4.0, 2.0 * TOL / 4.0, "bar");
    assert!(dist(&c.at.point, &[1.0, 0.0, 0.1]) <= 1e-6);
    assert!((c.at.param[0] - 0.5).abs() <= 1e-6);
    // A segment at x = 0.5, z = 1 along y: clearance 1 - r at s = 2.5 / 4.
    let high = Curve::from_bezier(RationalBezierCurve::new(&[[0.5, -1.0, 1.0], [0.5, 1.0, 1.0]], None, 3));
    let res = first_contact(&swept, &Shape::Curve(high), TOL);
    assert!(!res.is_hit());
    let (gap, at) = res.clearance.unwrap();
    assert!((gap - (1.0 - r)).abs() <= TOL, "clearance {gap}");
    assert!((at.time - 2.5 / 4.0).abs() <= 1e-6 && dist(&at.at.point, &[0.5, 0.0, 1.0]) <= 1e-6);
    // The exact quarter circle of radius 1 in z = 0 and a slanted path: the
    // reference gap is the closed-form distance to the arc (the circle
    // where the angle falls in [0, 90°], else the nearer end point).
    let arc = quarter_arc(1.0, 0.0);
    let (a, b) = ([2.0, 1.5, 0.2], [-0.5, 0.1, 0.1]);
    let pos = |s: f64| add(&a, &scale(&sub(&b, &a), s));
    let arc_gap = |p: &V| {
        let ang = p[1].atan2(p[0]);
        let d = if (0.0..=std::f64::consts::FRAC_PI_2).contains(&ang) {
            ((p[0].hypot(p[1]) - 1.0).powi(2) + p[2] * p[2]).sqrt()
        } else {
            dist(p, &[1.0, 0.0, 0.0]).min(dist(p, &[0.0, 1.0, 0.0]))
        };
        d - r
    };
    let s_ref = first_root(|s| arc_gap(&pos(s)), 1.0, 20000).expect("the ball reaches the arc");
    let swept = SweptSphere { radius: r, path: segment_path(a, b) };
    let c = assert_hit(&first_contact(&swept, &Shape::Curve(arc), TOL), s_ref, 1e-8, "arc");
    assert!((arc_gap(&c.center)).abs() <= 2.0 * TOL);
}

#[test]
fn a_ball_rolling_just_above_a_patch_finishes() {
    // The center at height r + 3·tol over a flat patch for the whole path:
    // only intervals a few tolerances long can be cleared. The sweep either
    // answers (no hit, clearance 3·tol) or stops at its cap with an error;
    // it never runs on.
    let r = 0.25;
    let swept = SweptSphere { radius: r, path: segment_path([-0.9, 0.0, r + 3.0 * TOL], [0.9, 0.1, r + 3.0 * TOL]) };
    let mut stats = QueryStats::default();
    let a = Shape::SweptSphere(swept);
    match run(Op::FirstContact, &a, &Shape::Surface(flat_patch(-1.0, 1.0, -1.0, 1.0, 0.0)), &QueryOptions::with_tolerance(TOL), &mut stats)
    {
        Ok(Answer::FirstContact(res)) => {
            assert!(!res.is_hit());
            let (gap, _) = res.clearance.unwrap();
            assert!((gap - 3.0 * TOL).abs() <= TOL, "clearance {gap}");
        }
        Err(e) => assert!(e.to_string().contains("pieces"), "{e}"),
        other => panic!("{other:?}"),
    }
}
