//! `raycast` against closed forms and independent sampling:
//!
//! - the exact rational biquadratic sphere octant and the whole unit sphere
//!   made of eight of them: hit distances from the quadratic |O + tD|² = 1
//!   solved here; all hits sorted, each once (seams crossed once);
//! - a flat patch: t = n·(o - O)/(n·D) by hand;
//! - a grazing ray (tangent to the octant at (1,1,1)/√3): one hit,
//!   `tangent: true`, within the tolerance of both the ray and the sphere;
//! - metaballs: one ball is the sphere of radius R/2; two overlapping balls
//!   against a dense sampling of the field F along the ray (FORMAT.md's
//!   formula evaluated here) with bisection;
//! - triangle meshes (a cube), spheres, planes, a 2D parabola: closed forms;
//! - ray marching: never beyond the first hit, and at it to the tolerance;
//! - the document: `all` validated, the result fields written.

use bezclip::query::raycast::march::{distance_lower_bound, march};
use bezclip::query::raycast::raycast_surface::PreparedSurface;
use bezclip::query::raycast::{raycast, RaycastResult, UnitRay};
use bezclip::query::{QueryOptions, QueryStats};
use bezclip::shape::{Ball, Metaballs, Plane, Ray, Shape, Sphere, TriangleMesh};
use bezclip::surface::{RationalBezierSurface, Surface, SurfacePatch};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

type V3 = [f64; 3];

fn dot(a: &V3, b: &V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn norm(a: &V3) -> f64 {
    dot(a, a).sqrt()
}
fn unit(a: &V3) -> V3 {
    let n = norm(a);
    [a[0] / n, a[1] / n, a[2] / n]
}
fn at(o: &V3, d: &V3, t: f64) -> V3 {
    [o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]]
}

/// The octant x, y, z >= 0 of the unit sphere, reflected by `signs`.
fn octant(signs: V3) -> RationalBezierSurface {
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let arc = [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
    let aw = [1.0, s, 1.0];
    let pts: Vec<Vec<V3>> = (0..3)
        .map(|i| {
            (0..3)
                .map(|j| {
                    let p = arc[j];
                    let q = match i {
                        0 => p,
                        1 => [p[0], p[1], 1.0],
                        _ => [0.0, 0.0, 1.0],
                    };
                    [q[0] * signs[0], q[1] * signs[1], q[2] * signs[2]]
                })
                .collect()
        })
        .collect();
    let w: Vec<Vec<f64>> = (0..3).map(|i| (0..3).map(|j| aw[i] * aw[j]).collect()).collect();
    RationalBezierSurface::new(&pts, Some(&w))
}

fn sphere_model() -> Surface {
    let mut patches = Vec::new();
    for sx in [1.0, -1.0] {
        for sy in [1.0, -1.0] {
            for sz in [1.0, -1.0] {
                patches.push(SurfacePatch { bezier: octant([sx, sy, sz]), u_range: [0.0, 1.0], v_range: [0.0, 1.0] });
            }
        }
    }
    Surface::new(patches)
}

/// Both roots of |O + tD - c|² = r² (unit D), or none.
fn sphere_roots(o: &V3, d: &V3, c: &V3, r: f64) -> Option<(f64, f64)> {
    let w = [o[0] - c[0], o[1] - c[1], o[2] - c[2]];
    let b = dot(d, &w);
    let disc = b * b - (dot(&w, &w) - r * r);
    (disc > 0.0).then(|| (-b - disc.sqrt(), -b + disc.sqrt()))
}

fn cast(ray: Ray, shape: &Shape, tol: f64, all: bool) -> RaycastResult {
    let opts = QueryOptions::with_tolerance(tol).with_all_hits(all);
    raycast(&ray, shape, &opts, &mut QueryStats::default()).unwrap()
}

const TOL: f64 = 1e-9;

#[test]
fn ray_against_the_sphere_octant_hits_at_the_closed_form_distance() {
    let surf = Shape::Surface(Surface::from_bezier(octant([1.0, 1.0, 1.0])));
    // Straight down at (0.3, 0.4): by hand, z = sqrt(1 - 0.09 - 0.16) = sqrt(0.75).
    let r = cast(Ray { origin: [0.3, 0.4, 5.0], direction: [0.0, 0.0, -2.0] }, &surf, TOL, false);
    let h = r.first.expect("hit");
    assert!((h.distance - (5.0 - 0.75f64.sqrt())).abs() <= TOL, "{}", h.distance);
    assert_eq!(h.at.tangent, Some(false));
    assert_eq!(h.at.param.len(), 2);
    let p = octant([1.0, 1.0, 1.0]).eval(h.at.param[0], h.at.param[1]);
    assert!(norm(&[p[0] - 0.3, p[1] - 0.4, p[2] - 0.75f64.sqrt()]) <= 4.0 * TOL);
    // Random rays from outside aimed at points of the octant.
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut checked = 0;
    for _ in 0..300 {
        let target = unit(&[rng.gen_range(0.05..1.0), rng.gen_range(0.05..1.0), rng.gen_range(0.05..1.0)]);
        let o = [rng.gen_range(-3.0..3.0), rng.gen_range(-3.0..3.0), rng.gen_range(-3.0..3.0)];
        if norm(&o) < 1.2 {
            continue;
        }
        let d = unit(&[target[0] - o[0], target[1] - o[1], target[2] - o[2]]);
        let (t0, t1) = sphere_roots(&o, &d, &[0.0; 3], 1.0).expect("aimed at the sphere");
        // Expected hits: the sphere's roots that lie in the octant (away from its edges).
        let inside = |t: f64| at(&o, &d, t).iter().all(|&x| x > 1e-6);
        let near_edge = |t: f64| at(&o, &d, t).iter().any(|&x| x.abs() <= 1e-6);
        if near_edge(t0) || near_edge(t1) {
            continue;
        }
        let want: Vec<f64> = [t0, t1].into_iter().filter(|&t| t >= 0.0 && inside(t)).collect();
        let r = cast(Ray { origin: o, direction: d }, &surf, TOL, true);
        let got: Vec<f64> = r.all.unwrap().iter().map(|h| h.distance).collect();
        assert_eq!(got.len(), want.len(), "o={o:?} d={d:?} got {got:?} want {want:?}");
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).abs() <= TOL, "o={o:?} d={d:?} got {g} want {w}");
        }
        checked += 1;
    }
    assert!(checked > 200);
}

#[test]
fn rays_against_a_flat_patch() {
    // The square [0, 2]² at z = 0.5, bilinear.
    let pts = vec![vec![[0.0, 0.0, 0.5], [0.0, 2.0, 0.5]], vec![[2.0, 0.0, 0.5], [2.0, 2.0, 0.5]]];
    let surf = Shape::Surface(Surface::from_bezier(RationalBezierSurface::new(&pts, None)));
    // From (0.5, 1.5, 3) toward (1, -1, -1): t = (0.5 - 3)/(-1/√3) = 2.5·√3, at (3, -1, 0.5): outside.
    let d = unit(&[1.0, -1.0, -1.0]);
    assert!(cast(Ray { origin: [0.5, 1.5, 3.0], direction: d }, &surf, TOL, false).first.is_none());
    // From (0.5, 1.5, 1.5) toward (1, -1, -1): t = √3, at (1.5, 0.5, 0.5), u = 0.75, v = 0.25.
    let h = cast(Ray { origin: [0.5, 1.5, 1.5], direction: d }, &surf, TOL, false).first.expect("hit");
    assert!((h.distance - 3f64.sqrt()).abs() <= TOL);
    assert!((h.at.param[0] - 0.75).abs() <= TOL && (h.at.param[1] - 0.25).abs() <= TOL);
    assert_eq!(h.at.tangent, Some(false));
    // Pointing away: nothing.
    assert!(cast(Ray { origin: [0.5, 1.5, 1.5], direction: [0.0, 0.0, 1.0] }, &surf, TOL, true).all.unwrap().is_empty());
    // Starting on the patch: distance 0.
    let h = cast(Ray { origin: [1.0, 1.0, 0.5], direction: [0.0, 0.3, -1.0] }, &surf, TOL, false).first.expect("hit");
    assert!(h.distance.abs() <= TOL);
    // In the patch's plane, from outside: it enters at the edge x = 0, 1 from the origin.
    let h = cast(Ray { origin: [-1.0, 1.0, 0.5], direction: [1.0, 0.0, 0.0] }, &surf, TOL, false).first.expect("hit");
    assert!((h.distance - 1.0).abs() <= TOL, "{}", h.distance);
}

#[test]
fn a_grazing_ray_touches_the_octant_once() {
    let surf = Shape::Surface(Surface::from_bezier(octant([1.0, 1.0, 1.0])));
    let p = unit(&[1.0, 1.0, 1.0]);
    for dir in [[1.0, -1.0, 0.0], [1.0, 1.0, -2.0], [0.0, 1.0, -1.0]] {
        let d = unit(&dir);
        let o = at(&p, &d, -2.0);
        let r = cast(Ray { origin: o, direction: d }, &surf, TOL, true);
        let hits = r.all.unwrap();
        assert_eq!(hits.len(), 1, "dir {dir:?}: {hits:?}");
        let h = &hits[0];
        assert_eq!(h.at.tangent, Some(true), "dir {dir:?}");
        // Within the tolerance of the sphere and of the ray ...
        assert!((norm(&h.at.point) - 1.0).abs() <= TOL, "{:?}", h.at.point);
        let foot = at(&o, &d, dot(&d, &[h.at.point[0] - o[0], h.at.point[1] - o[1], h.at.point[2] - o[2]]));
        assert!(norm(&[h.at.point[0] - foot[0], h.at.point[1] - foot[1], h.at.point[2] - foot[2]]) <= TOL);
        // ... hence within sqrt(2·r·2·tol) of the touching point along the ray.
        assert!((h.distance - 2.0).abs() <= (4.0 * TOL).sqrt() * 1.01, "{}", h.distance);
    }
    // Random touching points and tangent directions, away from the octant's
    // edges, on the whole patch and on its ray pieces (where a touching may
    // fall on a seam between pieces).
    let Shape::Surface(s) = &surf else { unreachable!() };
    let pieces = PreparedSurface::for_many_rays(s);
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    for _ in 0..40 {
        let q = unit(&[rng.gen_range(0.2..1.0), rng.gen_range(0.2..1.0), rng.gen_range(0.2..1.0)]);
        let r = [rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)];
        let d = unit(&[r[0] - dot(&r, &q) * q[0], r[1] - dot(&r, &q) * q[1], r[2] - dot(&r, &q) * q[2]]);
        let o = at(&q, &d, -2.0);
        let whole = cast(Ray { origin: o, direction: d }, &surf, TOL, true).all.unwrap();
        let cut = pieces
            .hits(&UnitRay { origin: o, direction: d }, true, &QueryOptions::with_tolerance(TOL), &mut QueryStats::default())
            .unwrap();
        for hits in [whole, cut] {
            assert_eq!(hits.len(), 1, "q {q:?} d {d:?}: {hits:?}");
            assert_eq!(hits[0].at.tangent, Some(true));
            assert!((norm(&hits[0].at.point) - 1.0).abs() <= TOL);
            assert!((hits[0].distance - 2.0).abs() <= (4.0 * TOL).sqrt() * 1.01, "{}", hits[0].distance);
        }
    }
    // Just outside: no hit; just inside (by 100 tol): two crossings.
    let d = unit(&[1.0, -1.0, 0.0]);
    let out = at(&at(&p, &p, 1e-6), &d, -2.0);
    assert!(cast(Ray { origin: out, direction: d }, &surf, TOL, true).all.unwrap().is_empty());
    let inn = at(&at(&p, &p, -1e-7), &d, -2.0);
    let hits = cast(Ray { origin: inn, direction: d }, &surf, TOL, true).all.unwrap();
    assert_eq!(hits.len(), 2, "{hits:?}");
    let half = (1.0f64 - (1.0 - 1e-7f64).powi(2)).sqrt();
    assert!((hits[0].distance - (2.0 - half)).abs() <= 1e-8 && (hits[1].distance - (2.0 + half)).abs() <= 1e-8, "{hits:?}");
}

#[test]
fn all_hits_through_the_sphere_model_are_sorted_and_once() {
    let pieces = PreparedSurface::for_many_rays(&sphere_model());
    let model = Shape::Surface(sphere_model());
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut rays: Vec<(V3, V3)> = vec![
        ([-5.0, 0.0, 0.0], [1.0, 0.0, 0.0]), // along an axis: through two poles and seams
        ([0.0, -3.0, 0.0], [0.0, 1.0, 0.0]),
        ([-4.0, 0.0, 0.3], [1.0, 0.0, 0.0]), // along the seam y = 0
        ([0.2, 0.1, 3.0], [0.0, 0.0, -1.0]),
    ];
    for _ in 0..100 {
        let o = [rng.gen_range(-4.0..4.0), rng.gen_range(-4.0..4.0), rng.gen_range(-4.0..4.0)];
        let target = [rng.gen_range(-0.9..0.9), rng.gen_range(-0.9..0.9), rng.gen_range(-0.9..0.9)];
        rays.push((o, [target[0] - o[0], target[1] - o[1], target[2] - o[2]]));
    }
    for (o, d) in rays {
        let d = unit(&d);
        let Some((t0, t1)) = sphere_roots(&o, &d, &[0.0; 3], 1.0) else { continue };
        let want: Vec<f64> = [t0, t1].into_iter().filter(|&t| t >= 0.0).collect();
        let r = cast(Ray { origin: o, direction: d }, &model, TOL, true);
        let got: Vec<f64> = r.all.as_ref().unwrap().iter().map(|h| h.distance).collect();
        assert_eq!(got.len(), want.len(), "o={o:?} d={d:?}: {got:?} vs {want:?}");
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).abs() <= TOL, "o={o:?} d={d:?}: {g} vs {w}");
        }
        let first = r.first.unwrap();
        assert!((first.distance - want[0]).abs() <= TOL);
        // First-hit mode gives the same first hit.
        let f = cast(Ray { origin: o, direction: d }, &model, TOL, false);
        assert!((f.first.unwrap().distance - want[0]).abs() <= TOL);
        assert!(f.all.is_none());
        // The ray pieces (poles and seams inside the octants too) agree.
        let cut = pieces
            .hits(&UnitRay { origin: o, direction: d }, true, &QueryOptions::with_tolerance(TOL), &mut QueryStats::default())
            .unwrap();
        assert_eq!(cut.len(), want.len(), "pieces: o={o:?} d={d:?}: {cut:?} vs {want:?}");
        for (g, w) in cut.iter().zip(&want) {
            assert!((g.distance - w).abs() <= TOL, "pieces: o={o:?} d={d:?}: {} vs {w}", g.distance);
        }
    }
}

/// FORMAT.md's field of the balls at x, written out here.
fn field(balls: &[(V3, f64, f64)], x: &V3) -> f64 {
    balls
        .iter()
        .map(|(c, r, q)| {
            let s = ((x[0] - c[0]).powi(2) + (x[1] - c[1]).powi(2) + (x[2] - c[2]).powi(2)) / (r * r);
            if s > 1.0 {
                0.0
            } else {
                // d = (1, 5/27, 0, 0): B0³ + 5/27·B1³.
                q * ((1.0 - s).powi(3) + 5.0 / 27.0 * 3.0 * s * (1.0 - s).powi(2))
            }
        })
        .sum()
}

fn metaballs(balls: &[(V3, f64, f64)], threshold: f64) -> Shape {
    Shape::Metaballs(Metaballs {
        balls: balls.iter().map(|&(center, radius, strength)| Ball { center, radius, strength }).collect(),
        threshold,
    })
}

#[test]
fn one_metaball_is_the_sphere_of_half_its_radius() {
    let balls = [([0.5, -0.2, 0.1], 2.0, 1.0)];
    let mb = metaballs(&balls, 0.5);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut hits = 0;
    for _ in 0..200 {
        let o = [rng.gen_range(-4.0..4.0), rng.gen_range(-4.0..4.0), rng.gen_range(-4.0..4.0)];
        let target = [rng.gen_range(-1.0..2.0), rng.gen_range(-1.5..1.0), rng.gen_range(-1.0..1.0)];
        let d = unit(&[target[0] - o[0], target[1] - o[1], target[2] - o[2]]);
        let want: Vec<f64> = match sphere_roots(&o, &d, &balls[0].0, 1.0) {
            Some((a, b)) => [a, b].into_iter().filter(|&t| t >= 0.0).collect(),
            None => Vec::new(),
        };
        let r = cast(Ray { origin: o, direction: d }, &mb, TOL, true);
        let got: Vec<f64> = r.all.unwrap().iter().map(|h| h.distance).collect();
        assert_eq!(got.len(), want.len(), "o={o:?}: {got:?} vs {want:?}");
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).abs() <= TOL, "{g} vs {w}");
        }
        hits += got.len();
    }
    assert!(hits > 100);
}

#[test]
fn two_overlapping_metaballs_against_dense_sampling() {
    let balls = [([0.0, 0.0, 0.0], 1.5, 1.0), ([1.2, 0.3, 0.0], 1.2, 0.8)];
    let threshold = 0.4;
    let mb = metaballs(&balls, threshold);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut total = 0;
    for _ in 0..60 {
        let o = [rng.gen_range(-4.0..4.0), rng.gen_range(-4.0..4.0), rng.gen_range(-3.0..3.0)];
        let target = [rng.gen_range(-0.5..1.7), rng.gen_range(-0.6..0.8), rng.gen_range(-0.5..0.5)];
        let d = unit(&[target[0] - o[0], target[1] - o[1], target[2] - o[2]]);
        // Dense sampling of F - T along [0, 12] and bisection of each sign change.
        let g = |t: f64| field(&balls, &at(&o, &d, t)) - threshold;
        let n = 200_000;
        let mut want = Vec::new();
        let mut prev = g(0.0);
        for k in 1..=n {
            let t = 12.0 * k as f64 / n as f64;
            let cur = g(t);
            if (prev < 0.0) != (cur < 0.0) {
                let (mut a, mut b) = (12.0 * (k - 1) as f64 / n as f64, t);
                for _ in 0..80 {
                    let m = 0.5 * (a + b);
                    if (g(m) < 0.0) == (g(a) < 0.0) {
                        a = m;
                    } else {
                        b = m;
                    }
                }
                want.push(0.5 * (a + b));
            }
            prev = cur;
        }
        let r = cast(Ray { origin: o, direction: d }, &mb, TOL, true);
        let got: Vec<f64> = r.all.unwrap().iter().map(|h| h.distance).collect();
        assert_eq!(got.len(), want.len(), "o={o:?} d={d:?}: {got:?} vs {want:?}");
        for (gt, w) in got.iter().zip(&want) {
            assert!((gt - w).abs() <= TOL, "{gt} vs {w}");
        }
        let first = cast(Ray { origin: o, direction: d }, &mb, TOL, false).first.map(|h| h.distance);
        assert_eq!(first.is_some(), !want.is_empty());
        if let Some(f) = first {
            assert!((f - want[0]).abs() <= TOL);
        }
        total += want.len();
    }
    assert!(total > 40, "{total}");
}

fn cube() -> Shape {
    // The cube [0, 1]³, two triangles per face.
    let mut vertices = Vec::new();
    for x in [0.0, 1.0] {
        for y in [0.0, 1.0] {
            for z in [0.0, 1.0] {
                vertices.push([x, y, z]);
            }
        }
    }
    let idx = |x: usize, y: usize, z: usize| x * 4 + y * 2 + z;
    let mut triangles = Vec::new();
    for axis in 0..3 {
        for side in 0..2 {
            let corner = |a: usize, b: usize| {
                let mut c = [0usize; 3];
                c[axis] = side;
                c[(axis + 1) % 3] = a;
                c[(axis + 2) % 3] = b;
                idx(c[0], c[1], c[2])
            };
            triangles.push([corner(0, 0), corner(1, 0), corner(1, 1)]);
            triangles.push([corner(0, 0), corner(1, 1), corner(0, 1)]);
        }
    }
    Shape::TriangleMesh(TriangleMesh { vertices, triangles })
}

#[test]
fn rays_against_a_cube_mesh() {
    let mesh = cube();
    // Along x through the middle: faces x = 0 and x = 1, at 2 and 3.
    let r = cast(Ray { origin: [-2.0, 0.3, 0.6], direction: [4.0, 0.0, 0.0] }, &mesh, TOL, true);
    let d: Vec<f64> = r.all.unwrap().iter().map(|h| h.distance).collect();
    assert_eq!(d.len(), 2);
    assert!((d[0] - 2.0).abs() <= TOL && (d[1] - 3.0).abs() <= TOL);
    // Through a face diagonal (a shared edge) and out through the opposite one: once each.
    let r = cast(Ray { origin: [-1.0, 0.5, 0.5], direction: [1.0, 0.0, 0.0] }, &mesh, TOL, true);
    assert_eq!(r.all.unwrap().len(), 2);
    // Oblique: from (0.5, 0.5, 3) toward (0.1, -0.2, -1): enters at z = 1 at t = 2·|d|.
    let dir = [0.1, -0.2, -1.0];
    let r = cast(Ray { origin: [0.5, 0.5, 3.0], direction: dir }, &mesh, TOL, false);
    assert!((r.first.unwrap().distance - 2.0 * norm(&dir)).abs() <= TOL);
    // Missing the cube.
    assert!(cast(Ray { origin: [2.0, 2.0, 2.0], direction: [1.0, 0.0, 0.0] }, &mesh, TOL, false).first.is_none());
}

#[test]
fn rays_against_spheres_planes_and_a_parabola() {
    let s = Shape::Sphere(Sphere { center: [1.0, 2.0, 3.0], radius: 0.5 });
    let r = cast(Ray { origin: [1.0, 2.0, 0.0], direction: [0.0, 0.0, 1.0] }, &s, TOL, true);
    let d: Vec<f64> = r.all.unwrap().iter().map(|h| h.distance).collect();
    assert_eq!(d, vec![2.5, 3.5]);
    // Tangent: the ray at distance 0.5 from the center.
    let r = cast(Ray { origin: [1.5, 0.0, 3.0], direction: [0.0, 1.0, 0.0] }, &s, TOL, true);
    let hits = r.all.unwrap();
    assert_eq!(hits.len(), 1);
    assert_eq!(hits[0].at.tangent, Some(true));
    assert!((hits[0].distance - 2.0).abs() <= TOL);
    // Starting inside: one hit going out.
    let r = cast(Ray { origin: [1.0, 2.0, 3.0], direction: [0.0, -1.0, 0.0] }, &s, TOL, true);
    assert_eq!(r.all.unwrap().len(), 1);

    let p = Shape::Plane(Plane { origin: [0.0, 0.0, 1.0], normal: [0.0, 0.0, 2.0] });
    let r = cast(Ray { origin: [0.0, 0.0, 3.0], direction: [1.0, 0.0, -1.0] }, &p, TOL, false);
    assert!((r.first.unwrap().distance - 2.0 * 2f64.sqrt()).abs() <= TOL);
    assert!(cast(Ray { origin: [0.0, 0.0, 3.0], direction: [1.0, 0.0, 0.0] }, &p, TOL, false).first.is_none());

    // y = x² for x in [-1, 1] (quadratic Bézier (-1,1), (0,-1), (1,1)); the ray y = 0.25 from x = -2.
    let c = bezclip::curve::Curve::from_bezier(bezclip::curve::RationalBezierCurve::new(
        &[[-1.0, 1.0, 0.0], [0.0, -1.0, 0.0], [1.0, 1.0, 0.0]],
        None,
        2,
    ));
    let r = cast(Ray { origin: [-2.0, 0.25, 0.0], direction: [1.0, 0.0, 0.0] }, &Shape::Curve(c), TOL, true);
    let d: Vec<f64> = r.all.unwrap().iter().map(|h| h.distance).collect();
    assert_eq!(d.len(), 2);
    assert!((d[0] - 1.5).abs() <= TOL && (d[1] - 2.5).abs() <= TOL, "{d:?}");
}

#[test]
fn ray_marching_stops_at_the_first_hit_and_never_beyond() {
    let model = sphere_model();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for _ in 0..20 {
        let o = [rng.gen_range(-4.0..4.0), rng.gen_range(-4.0..4.0), 3.0];
        let target = [rng.gen_range(-0.6..0.6), rng.gen_range(-0.6..0.6), rng.gen_range(-0.6..0.6)];
        let d = unit(&[target[0] - o[0], target[1] - o[1], target[2] - o[2]]);
        let (t0, _) = sphere_roots(&o, &d, &[0.0; 3], 1.0).unwrap();
        let ray = UnitRay::new(&Ray { origin: o, direction: d });
        let m = march(&model, &ray, 1e-6);
        let (t, _, _) = m.hit.expect("marching hits");
        // The bound is safe: t never passes the first hit, and at the end the point is within
        // 2 tol of the surface, i.e. within 2 tol / cos θ of the hit along the ray.
        let p = at(&o, &d, t0);
        let cos = dot(&d, &p).abs();
        assert!(t <= t0 + 1e-12 && t0 - t <= 2e-6 / cos + 1e-12, "t {t} vs {t0}");
        assert!(m.steps >= 1);
    }
    // The bound itself is below the true distance |q| - 1 (outside).
    for _ in 0..50 {
        let q = [rng.gen_range(-3.0..3.0), rng.gen_range(-3.0..3.0), rng.gen_range(-3.0..3.0)];
        let b = distance_lower_bound(&model, &q, 1e-6);
        assert!(b.distance <= (norm(&q) - 1.0).abs() + 1e-12, "{q:?}: {} vs {}", b.distance, norm(&q) - 1.0);
        assert!(b.distance >= 0.5 * (norm(&q) - 1.0).abs() - 1e-6, "too loose: {q:?}");
    }
}

#[test]
fn the_document_takes_all_and_checks_it() {
    let doc = r#"{ "version": 1, "tolerance": 1e-9,
      "shapes": { "r": { "type": "ray", "origin": [0, 0, -3], "direction": [0, 0, 2] },
                  "s": { "type": "sphere", "center": [0, 0, 0], "radius": 1 },
                  "p": { "type": "point", "at": [0, 0, 0] } },
      "queries": [ { "id": "first", "op": "raycast", "a": "r", "b": "s" },
                   { "id": "every", "op": "raycast", "a": "r", "b": "s", "all": true } ] }"#;
    let out: serde_json::Value = serde_json::from_str(&bezclip::document::run_text(doc).unwrap()).unwrap();
    let r0 = &out["results"][0];
    assert_eq!(r0["hit"], true);
    assert_eq!(r0["distance"], 2.0);
    assert_eq!(r0["at"]["point"], serde_json::json!([0.0, 0.0, -1.0]));
    assert_eq!(r0["at"]["tangent"], false);
    assert!(r0.get("hits").is_none());
    let r1 = &out["results"][1];
    let d: Vec<f64> = r1["hits"].as_array().unwrap().iter().map(|h| h["distance"].as_f64().unwrap()).collect();
    assert_eq!(d, vec![2.0, 4.0]);

    let bad = doc
        .replace(r#""all": true"#, r#""all": "yes""#)
        .replace(r#"{ "id": "first", "op": "raycast", "a": "r", "b": "s" }"#, r#"{ "id": "first", "op": "raycast", "a": "r", "b": "p" }"#);
    let lines = bezclip::document::run_text(&bad).unwrap_err();
    assert!(lines.iter().any(|l| l.starts_with("queries[1].all: must be true or false")), "{lines:?}");
    assert!(lines.iter().any(|l| l.starts_with("queries[0].op: raycast is not supported")), "{lines:?}");
    let bad = doc.replace(r#""op": "raycast", "a": "r", "b": "s", "all": true"#, r#""op": "distance", "a": "r", "b": "s", "all": true"#);
    let lines = bezclip::document::run_text(&bad).unwrap_err();
    assert!(lines.iter().any(|l| l.starts_with("queries[1].all: only raycast takes")), "{lines:?}");
    // A miss.
    let miss = doc.replace(r#""direction": [0, 0, 2]"#, r#""direction": [0, 1, 0]"#);
    let out: serde_json::Value = serde_json::from_str(&bezclip::document::run_text(&miss).unwrap()).unwrap();
    assert_eq!(out["results"][0]["hit"], false);
    assert!(out["results"][0].get("distance").is_none());
    assert_eq!(out["results"][1]["hits"], serde_json::json!([]));
}

#[test]
fn net_helpers_agree_with_the_bernstein2_methods() {
    use bezclip::bernstein::bivariate::{net_mean_gradient, restrict_net_u_in_place, restrict_net_v_in_place, Bernstein2};
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for (m, n) in [(1, 1), (3, 3), (2, 5), (4, 1)] {
        let c: Vec<f64> = (0..(m + 1) * (n + 1)).map(|_| rng.gen_range(-1.0..1.0)).collect();
        let p = Bernstein2::new(m, n, c.clone());
        let (a, b) = (0.2, 0.7);
        // Each against direct evaluation: p restricted to [a, b] in u at (s, t) is p(a + s(b - a), t).
        let mut cu = c.clone();
        restrict_net_u_in_place(&mut cu, n + 1, a, b);
        let mut cv = c.clone();
        restrict_net_v_in_place(&mut cv, n + 1, a, b);
        let (pu, pv) = (Bernstein2::new(m, n, cu), Bernstein2::new(m, n, cv));
        for (s, t) in [(0.0, 0.0), (0.3, 0.9), (1.0, 0.5), (0.6, 0.1)] {
            assert!((pu.eval(s, t) - p.eval(a + s * (b - a), t)).abs() < 1e-14);
            assert!((pv.eval(s, t) - p.eval(s, a + t * (b - a))).abs() < 1e-14);
        }
        // The mean gradient is (∫∫ p_u, ∫∫ p_v): by a midpoint rule on a fine grid of differences.
        let (gu, gv) = net_mean_gradient(&c, m, n);
        let k = 400;
        let (mut su, mut sv) = (0.0, 0.0);
        for j in 0..k {
            let t = (j as f64 + 0.5) / k as f64;
            su += (p.eval(1.0, t) - p.eval(0.0, t)) / k as f64;
            sv += (p.eval(t, 1.0) - p.eval(t, 0.0)) / k as f64;
        }
        assert!((gu - su).abs() < 1e-5 && (gv - sv).abs() < 1e-5, "{gu} {su} {gv} {sv}");
    }
}

/// S(u, v) of a rational patch by direct sums of the Bernstein basis (no de Casteljau).
fn direct_eval(p: &[Vec<V3>], w: &[Vec<f64>], u: f64, v: f64) -> V3 {
    let bern = |n: usize, i: usize, t: f64| {
        let c = (0..i).fold(1.0, |acc, k| acc * (n - k) as f64 / (k + 1) as f64);
        c * t.powi(i as i32) * (1.0 - t).powi((n - i) as i32)
    };
    let (m, n) = (p.len() - 1, p[0].len() - 1);
    let (mut x, mut den) = ([0.0; 3], 0.0);
    for i in 0..=m {
        for j in 0..=n {
            let b = bern(m, i, u) * bern(n, j, v) * w[i][j];
            den += b;
            for c in 0..3 {
                x[c] += b * p[i][j][c];
            }
        }
    }
    [x[0] / den, x[1] / den, x[2] / den]
}

#[test]
fn random_rational_bicubics_against_a_tessellation_polished_by_newton() {
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    let (mut compared, mut hits) = (0, 0);
    for case in 0..12 {
        let p: Vec<Vec<V3>> = (0..4)
            .map(|i| {
                (0..4)
                    .map(|j| {
                        [i as f64 / 3.0 + rng.gen_range(-0.1..0.1), j as f64 / 3.0 + rng.gen_range(-0.1..0.1), rng.gen_range(-0.4..0.4)]
                    })
                    .collect()
            })
            .collect();
        let w: Vec<Vec<f64>> = (0..4).map(|_| (0..4).map(|_| rng.gen_range(0.5..2.0)).collect()).collect();
        let surface = Surface::from_bezier(RationalBezierSurface::new(&p, Some(&w)));
        // The ray pieces of many-ray use (a single patch: 8 × 8 pieces).
        let pieces = PreparedSurface::for_many_rays(&surface);
        assert!(pieces.patches().len() > 1);
        let surf = Shape::Surface(surface);
        let k = 96;
        let grid: Vec<Vec<V3>> =
            (0..=k).map(|i| (0..=k).map(|j| direct_eval(&p, &w, i as f64 / k as f64, j as f64 / k as f64)).collect()).collect();
        for _ in 0..40 {
            let o =
                [rng.gen_range(-1.0..2.0), rng.gen_range(-1.0..2.0), rng.gen_range(1.5..3.0) * if rng.gen_bool(0.5) { 1.0 } else { -1.0 }];
            let target = [rng.gen_range(0.0..1.0), rng.gen_range(0.0..1.0), rng.gen_range(-0.3..0.3)];
            let d = unit(&[target[0] - o[0], target[1] - o[1], target[2] - o[2]]);
            // Approximate hits on the tessellation, then Newton on S(u, v) - O - tD = 0.
            let mut approx: Vec<(f64, f64, f64)> = Vec::new();
            for i in 0..k {
                for j in 0..k {
                    for tri in [[(i, j), (i + 1, j), (i + 1, j + 1)], [(i, j), (i + 1, j + 1), (i, j + 1)]] {
                        let q: Vec<V3> = tri.iter().map(|&(a, b)| grid[a][b]).collect();
                        let e1 = [q[1][0] - q[0][0], q[1][1] - q[0][1], q[1][2] - q[0][2]];
                        let e2 = [q[2][0] - q[0][0], q[2][1] - q[0][1], q[2][2] - q[0][2]];
                        let pv = [d[1] * e2[2] - d[2] * e2[1], d[2] * e2[0] - d[0] * e2[2], d[0] * e2[1] - d[1] * e2[0]];
                        let det = dot(&e1, &pv);
                        if det.abs() < 1e-14 {
                            continue;
                        }
                        let s = [o[0] - q[0][0], o[1] - q[0][1], o[2] - q[0][2]];
                        let b1 = dot(&s, &pv) / det;
                        let qv = [s[1] * e1[2] - s[2] * e1[1], s[2] * e1[0] - s[0] * e1[2], s[0] * e1[1] - s[1] * e1[0]];
                        let b2 = dot(&d, &qv) / det;
                        if b1 < 0.0 || b2 < 0.0 || b1 + b2 > 1.0 {
                            continue;
                        }
                        let t = dot(&e2, &qv) / det;
                        let uv = |c: usize| (tri[c].0 as f64 / k as f64, tri[c].1 as f64 / k as f64);
                        let (u0, v0) = uv(0);
                        let (u1, v1) = uv(1);
                        let (u2, v2) = uv(2);
                        approx.push((t, u0 + b1 * (u1 - u0) + b2 * (u2 - u0), v0 + b1 * (v1 - v0) + b2 * (v2 - v0)));
                    }
                }
            }
            let mut exact: Vec<(f64, f64, f64, f64)> = Vec::new(); // (t, u, v, |N·D|)
            let mut doubtful = false;
            for (mut t, mut u, mut v) in approx {
                let h = 1e-6;
                let mut cosine = 1.0;
                for _ in 0..30 {
                    let s0 = direct_eval(&p, &w, u, v);
                    let f = [s0[0] - o[0] - t * d[0], s0[1] - o[1] - t * d[1], s0[2] - o[2] - t * d[2]];
                    let su = direct_eval(&p, &w, u + h, v);
                    let sm = direct_eval(&p, &w, u - h, v);
                    let sv = direct_eval(&p, &w, u, v + h);
                    let sn = direct_eval(&p, &w, u, v - h);
                    let cu: V3 = std::array::from_fn(|c| (su[c] - sm[c]) / (2.0 * h));
                    let cv: V3 = std::array::from_fn(|c| (sv[c] - sn[c]) / (2.0 * h));
                    let nrm = unit(&[cu[1] * cv[2] - cu[2] * cv[1], cu[2] * cv[0] - cu[0] * cv[2], cu[0] * cv[1] - cu[1] * cv[0]]);
                    cosine = dot(&nrm, &d).abs();
                    // Solve [cu cv -d] (du, dv, dt) = -f by Cramer's rule.
                    let md = [-d[0], -d[1], -d[2]];
                    let det3 = |a: &V3, b: &V3, c: &V3| {
                        a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0])
                    };
                    let dd = det3(&[cu[0], cv[0], md[0]], &[cu[1], cv[1], md[1]], &[cu[2], cv[2], md[2]]);
                    let nf = [-f[0], -f[1], -f[2]];
                    let du = det3(&[nf[0], cv[0], md[0]], &[nf[1], cv[1], md[1]], &[nf[2], cv[2], md[2]]) / dd;
                    let dv = det3(&[cu[0], nf[0], md[0]], &[cu[1], nf[1], md[1]], &[cu[2], nf[2], md[2]]) / dd;
                    let dt = det3(&[cu[0], cv[0], nf[0]], &[cu[1], cv[1], nf[1]], &[cu[2], cv[2], nf[2]]) / dd;
                    u += du;
                    v += dv;
                    t += dt;
                }
                if cosine < 0.05 || !(0.01..=0.99).contains(&u) || !(0.01..=0.99).contains(&v) || t < 0.01 {
                    doubtful = true;
                }
                if !exact.iter().any(|e| (e.0 - t).abs() < 1e-7) {
                    exact.push((t, u, v, cosine));
                }
            }
            if doubtful {
                continue; // near a silhouette, an edge or the origin: the tessellation cannot be trusted
            }
            exact.sort_by(|a, b| a.0.total_cmp(&b.0));
            let r = cast(Ray { origin: o, direction: d }, &surf, TOL, true);
            let whole = r.all.unwrap();
            let cut = pieces
                .hits(&UnitRay { origin: o, direction: d }, true, &QueryOptions::with_tolerance(TOL), &mut QueryStats::default())
                .unwrap();
            for (got, how) in [(whole, "whole"), (cut, "pieces")] {
                assert_eq!(
                    got.len(),
                    exact.len(),
                    "case {case} ({how}): o={o:?} d={d:?}: {:?} vs {exact:?}",
                    got.iter().map(|h| h.distance).collect::<Vec<_>>()
                );
                for (g, e) in got.iter().zip(&exact) {
                    assert!((g.distance - e.0).abs() <= TOL, "case {case} ({how}): {} vs {}", g.distance, e.0);
                    assert!((g.at.param[0] - e.1).abs() <= 1e-7 && (g.at.param[1] - e.2).abs() <= 1e-7, "case {case} ({how})");
                    assert_eq!(g.at.tangent, Some(false), "case {case} ({how})");
                }
            }
            compared += 1;
            hits += exact.len();
        }
    }
    assert!(compared > 200 && hits > 100, "{compared} rays, {hits} hits");
}

/// The triangle (0, 0, 0), (2, 0, 0), (0, 2, 0) in z = 0.
fn flat_triangle() -> Shape {
    Shape::TriangleMesh(TriangleMesh { vertices: vec![[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]], triangles: vec![[0, 1, 2]] })
}

#[test]
fn a_ray_in_the_plane_of_a_triangle_hits_where_it_enters_it_regression_coplanar_skipped() {
    // Before the fix every ray in the plane was skipped (det = 0).
    let tri = flat_triangle();
    let s2 = std::f64::consts::SQRT_2;
    // (origin, direction, expected first distance or None), by hand.
    let cases: [([f64; 3], [f64; 3], Option<f64>); 11] = [
        // Across: enters on edge x = 0 at (0, 0.5), one unit along.
        ([-1.0, 0.5, 0.0], [1.0, 0.0, 0.0], Some(1.0)),
        // Along edge AB from outside: enters at the vertex A.
        ([-1.0, 0.0, 0.0], [3.0, 0.0, 0.0], Some(1.0)),
        // Along edge BC (x + y = 2) from beyond B.
        ([3.0, -1.0, 0.0], [-1.0, 1.0, 0.0], Some(s2)),
        // Through the vertex C only (x - y = -2 touches the triangle at C).
        ([-1.0, 1.0, 0.0], [1.0, 1.0, 0.0], Some(s2)),
        // Within half a tolerance of C, outside: grazes it.
        ([-1.0, 2.0 + 0.5 * TOL, 0.0], [1.0, 0.0, 0.0], Some(1.0)),
        // Half a tolerance above the plane, across.
        ([-1.0, 0.5, 0.5 * TOL], [1.0, 0.0, 0.0], Some(1.0)),
        // From inside the triangle: at once.
        ([0.5, 0.5, 0.0], [1.0, 0.0, 0.0], Some(0.0)),
        // Tilted by 1e-12 (the height changes by 2e-12 across: coplanar).
        ([-1.0, 0.5, 0.0], [1.0, 0.0, 1e-12], Some(1.0)),
        // In the plane, passing C by 1e-6; and far away; and pointing away.
        ([-1.0, 2.0 + 1e-6, 0.0], [1.0, 0.0, 0.0], None),
        ([-1.0, 3.0, 0.0], [1.0, -0.1, 0.0], None),
        ([-1.0, 0.5, 0.0], [-1.0, 0.0, 0.0], None),
    ];
    for (k, (origin, direction, expect)) in cases.into_iter().enumerate() {
        for all in [false, true] {
            let r = cast(Ray { origin, direction }, &tri, TOL, all);
            match expect {
                None => assert!(r.first.is_none(), "case {k}: {:?}", r.first),
                Some(d) => {
                    let h = r.first.clone().unwrap_or_else(|| panic!("case {k}: no hit"));
                    assert!((h.distance - d).abs() <= TOL, "case {k}: {} vs {d}", h.distance);
                    assert_eq!(h.at.tangent, Some(true), "case {k}");
                    let want = UnitRay::new(&Ray { origin, direction }).at(d);
                    assert!(norm(&[h.at.point[0] - want[0], h.at.point[1] - want[1], h.at.point[2] - want[2]]) <= TOL, "case {k}");
                    if all {
                        assert_eq!(r.all.unwrap().len(), 1, "case {k}: all hits report the stretch once");
                    }
                }
            }
        }
    }
    // A ray 1e-6 above the plane, parallel: misses.
    assert!(cast(Ray { origin: [-1.0, 0.5, 1e-6], direction: [1.0, 0.0, 0.0] }, &tri, TOL, false).first.is_none());
    // Steeper tilts are ordinary crossings (the plane z = 0 at x = 1 - 1 = 0.5).
    let r = cast(Ray { origin: [0.0, 0.5, 0.5e-3], direction: [1.0, 0.0, -1e-3] }, &tri, TOL, true);
    let h = r.first.unwrap();
    assert_eq!(h.at.tangent, Some(false));
    assert!((h.distance - 0.5 * (1.0f64 + 1e-6).sqrt()).abs() <= TOL, "{}", h.distance);
}

#[test]
fn a_ray_sliding_across_coplanar_triangles_and_along_a_cube_face_is_one_hit() {
    // A square of two triangles in z = 0 (diagonal from (0, 0) to (1, 1)):
    // the ray crosses both, and the diagonal, in the plane.
    let square = Shape::TriangleMesh(TriangleMesh {
        vertices: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
    });
    let r = cast(Ray { origin: [-1.0, 0.3, 0.0], direction: [1.0, 0.0, 0.0] }, &square, TOL, true);
    let all = r.all.unwrap();
    assert_eq!(all.len(), 1, "{all:?}");
    assert!((all[0].distance - 1.0).abs() <= TOL);
    // Along the cube's face z = 0 (through the faces x = 0 and x = 1 at
    // their lower edges): it reaches the cube at (0, 0.5, 0) and stays on
    // it to (1, 0.5, 0): one hit.
    let r = cast(Ray { origin: [-1.0, 0.5, 0.0], direction: [1.0, 0.0, 0.0] }, &cube(), TOL, true);
    let all = r.all.unwrap();
    assert_eq!(all.len(), 1, "{all:?}");
    assert!((all[0].distance - 1.0).abs() <= TOL);
    // Just above that face, inside the cube: the faces x = 0 and 1, crossed.
    let r = cast(Ray { origin: [-1.0, 0.5, 1e-3], direction: [1.0, 0.0, 0.0] }, &cube(), TOL, true);
    let d: Vec<f64> = r.all.unwrap().iter().map(|h| h.distance).collect();
    assert_eq!(d.len(), 2, "{d:?}");
    assert!((d[0] - 1.0).abs() <= TOL && (d[1] - 2.0).abs() <= TOL);
}
