//! A triangle mesh against a surface (figure 6 of the paper: a hemisphere
//! of triangles against a patch): `intersect` (segments joined into
//! polylines), `distance` and `touches`, against closed forms (a plane
//! patch cuts the mesh edges at points found here by linear
//! interpolation; an exact rational sphere's gap to a triangle is the
//! point-triangle distance of its center less the radius) and dense
//! references. `touches` is checked on every case.

#[path = "support/surf.rs"]
mod surf;

use bezclip::query::dispatch::{run, Answer, Op};
use bezclip::query::{QueryOptions, QueryStats};
use bezclip::shape::{Shape, TriangleMesh};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use surf::*;

const TOL: f64 = 1e-9;

fn mesh(c: &V3, r: f64) -> TriangleMesh {
    // 12 meridians, 5 bands: 4 rings of quads and a pole fan, 108 triangles.
    let (vertices, triangles) = hemisphere_mesh(c, r, 12, 5);
    TriangleMesh { vertices, triangles }
}

fn ask(op: Op, s: &[RefPatch], m: &TriangleMesh, swap: bool) -> Answer {
    let mut stats = QueryStats::default();
    let (a, b) = (Shape::Surface(kernel_surface(s)), Shape::TriangleMesh(m.clone()));
    let (a, b) = if swap { (b, a) } else { (a, b) };
    run(op, &a, &b, &QueryOptions::with_tolerance(TOL), &mut stats).unwrap()
}

fn touches(s: &[RefPatch], m: &TriangleMesh) -> bool {
    match ask(Op::Touches, s, m, false) {
        Answer::Touches(t) => t.maybe,
        other => panic!("{other:?}"),
    }
}

/// The points where the mesh's edges cross z = h (each edge once).
fn edge_crossings(m: &TriangleMesh, h: f64) -> Vec<V3> {
    let mut edges: Vec<(usize, usize)> = Vec::new();
    for t in &m.triangles {
        for k in 0..3 {
            let (a, b) = (t[k].min(t[(k + 1) % 3]), t[k].max(t[(k + 1) % 3]));
            if !edges.contains(&(a, b)) {
                edges.push((a, b));
            }
        }
    }
    let mut out = Vec::new();
    for (a, b) in edges {
        let (p, q) = (m.vertices[a], m.vertices[b]);
        if (p[2] - h) * (q[2] - h) < 0.0 {
            let s = (h - p[2]) / (q[2] - p[2]);
            out.push(add(&p, &scale(&sub(&q, &p), s)));
        }
    }
    out
}

#[test]
fn a_plane_patch_cuts_the_hemisphere_mesh_in_one_closed_polyline_through_the_edge_crossings() {
    let m = mesh(&[0.0; 3], 1.0);
    for h in [0.13, 0.5, 0.77] {
        let plane = RefPatch::polynomial(vec![vec![[-2.0, -2.0, h], [-2.0, 2.0, h]], vec![[2.0, -2.0, h], [2.0, 2.0, h]]]);
        let Answer::SurfaceIntersect(res) = ask(Op::Intersect, std::slice::from_ref(&plane), &m, false) else { panic!() };
        assert!(res.intersects);
        assert!(res.points.is_empty(), "h {h}: {:?}", res.points);
        assert_eq!(res.curves.len(), 1, "h {h}: {} curves", res.curves.len());
        let c = &res.curves[0];
        assert!(c.closed, "h {h}");
        let expect = edge_crossings(&m, h);
        assert_eq!(c.xyz.len(), expect.len(), "h {h}");
        for p in &expect {
            assert!(c.xyz.iter().any(|q| dist(p, q) <= 4.0 * TOL), "h {h}: missing {p:?}");
        }
        for (uv, p) in c.uv.iter().zip(&c.xyz) {
            assert!(dist(&plane.eval(uv[0], uv[1]), p) <= 4.0 * TOL);
        }
        // Consecutive vertices share a triangle (the polyline walks the cut).
        for k in 0..c.xyz.len() {
            let (p, q) = (c.xyz[k], c.xyz[(k + 1) % c.xyz.len()]);
            assert!(dist(&p, &q) < 0.6, "h {h}: jump {p:?} -> {q:?}");
        }
        assert!(touches(std::slice::from_ref(&plane), &m));
    }
    // Above the pole: no cut, the gap is h - 1 (the pole vertex).
    let plane = RefPatch::polynomial(vec![vec![[-2.0, -2.0, 1.3], [-2.0, 2.0, 1.3]], vec![[2.0, -2.0, 1.3], [2.0, 2.0, 1.3]]]);
    let Answer::SurfaceIntersect(res) = ask(Op::Intersect, std::slice::from_ref(&plane), &m, false) else { panic!() };
    assert!(!res.intersects && res.curves.is_empty());
    for swap in [false, true] {
        let Answer::Distance(d) = ask(Op::Distance, std::slice::from_ref(&plane), &m, swap) else { panic!() };
        assert!((d.distance - 0.3).abs() <= 2.0 * TOL, "{}", d.distance);
        let (pa, pb) = d.closest.unwrap();
        let on_mesh = if swap { pa } else { pb };
        assert!(dist(&on_mesh.point, &[0.0, 0.0, 1.0]) <= 4.0 * TOL);
    }
    assert!(!touches(std::slice::from_ref(&plane), &m));
}

#[test]
fn an_exact_sphere_against_the_mesh_gap_is_the_point_triangle_distance_less_the_radius() {
    let m = mesh(&[0.0; 3], 1.0);
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let (mut met, mut apart) = (0, 0);
    for case in 0..12 {
        let dir = unit(&[rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), rng.gen_range(0.2..1.0)]);
        let r = rng.gen_range(0.2..0.6);
        let c = scale(&dir, 1.0 + r + rng.gen_range(-0.3..0.5));
        let sphere = sphere_patches(&c, r);
        let exact = m
            .triangles
            .iter()
            .map(|t| point_triangle_distance(&c, &m.vertices[t[0]], &m.vertices[t[1]], &m.vertices[t[2]]))
            .fold(f64::INFINITY, f64::min)
            - r;
        let Answer::Distance(d) = ask(Op::Distance, &sphere, &m, false) else { panic!() };
        let t = touches(&sphere, &m);
        let Answer::SurfaceIntersect(x) = ask(Op::Intersect, &sphere, &m, false) else { panic!() };
        if exact > 1e-6 {
            assert!((d.distance - exact).abs() <= 2.0 * TOL, "case {case}: {} vs {exact}", d.distance);
            assert!(!x.intersects, "case {case}");
            apart += 1;
        } else if exact < -1e-6 {
            met += 1;
            assert!(d.intersects, "case {case}");
            assert!(t, "case {case}: touches false where they meet");
            // The cut: every vertex on the sphere and on a triangle.
            assert!(x.intersects && !x.curves.is_empty(), "case {case}");
            for cv in &x.curves {
                for p in &cv.xyz {
                    assert!((dist(p, &c) - r).abs() <= 4.0 * TOL, "case {case}");
                    let on_mesh = m
                        .triangles
                        .iter()
                        .map(|t| point_triangle_distance(p, &m.vertices[t[0]], &m.vertices[t[1]], &m.vertices[t[2]]))
                        .fold(f64::INFINITY, f64::min);
                    assert!(on_mesh <= 4.0 * TOL, "case {case}: {on_mesh}");
                }
            }
        }
    }
    assert!(met >= 2 && apart >= 2, "{met} {apart}");
}

#[test]
fn a_wavy_patch_against_the_mesh_matches_the_dense_reference() {
    let m = mesh(&[0.0; 3], 1.0);
    let mut rng = ChaCha8Rng::seed_from_u64(37);
    for case in 0..6 {
        let mut p = random_patch(&mut rng, 3, 3, 0.2, 5.0);
        for row in p.pts.iter_mut() {
            for q in row.iter_mut() {
                q[0] = 2.0 * q[0] - 1.0;
                q[1] = 2.0 * q[1] - 1.0;
                q[2] += 1.1 + 0.2 * case as f64;
            }
        }
        let Answer::Distance(d) = ask(Op::Distance, std::slice::from_ref(&p), &m, false) else { panic!() };
        // Reference: each mesh vertex and a dense grid of triangle points
        // against the patch, polished.
        let mut dref = f64::INFINITY;
        for t in &m.triangles {
            let [a, b, c] = t.map(|i| m.vertices[i]);
            let r = |x: &[f64]| {
                let q = add(&scale(&a, 1.0 - x[0]), &scale(&add(&scale(&b, 1.0 - x[1]), &scale(&c, x[1])), x[0]));
                sub(&q, &p.eval(x[2], x[3]))
            };
            dref = dref.min(dense_min(4, 4, 3, &r).1);
        }
        let got = if d.intersects { 0.0 } else { d.distance };
        assert!(got <= dref + 2.0 * TOL, "case {case}: {got} vs {dref}");
        let (pa, pb) = d.closest.unwrap();
        assert!((dist(&p.eval(pa.param[0], pa.param[1]), &pb.point) - got).abs() <= 2.0 * TOL);
        if got > dref - 1e-9 {
            assert!((got - dref).abs() <= 1e-7, "case {case}: {got} vs {dref}");
        }
        if d.intersects {
            assert!(touches(std::slice::from_ref(&p), &m), "case {case}");
        }
    }
}

/// q(t) = 4t(1 - t) in cubic Bernstein form: (4/3)(B₁ + B₂).
const Q3: [f64; 4] = [0.0, 4.0 / 3.0, 4.0 / 3.0, 0.0];

/// A bicubic bump over the square [x0, x0 + 2] × [y0, y0 + 2]:
/// z = a·q(u)·q(v) - h with x = x0 + 2u, y = y0 + 2v (its rim at z = -h,
/// its top a - h at u = v = 1/2).
fn bump(x0: f64, y0: f64, a: f64, h: f64) -> RefPatch {
    RefPatch::polynomial(
        (0..4).map(|i| (0..4).map(|j| [x0 + 2.0 * i as f64 / 3.0, y0 + 2.0 * j as f64 / 3.0, a * Q3[i] * Q3[j] - h]).collect()).collect(),
    )
}

/// Two large triangles in z = 0; the first holds the square
/// [-1.2, 0.8] × [-1.4, 0.6] far from its edges.
fn big_flat_mesh() -> TriangleMesh {
    TriangleMesh {
        vertices: vec![[-5.0, -5.0, 0.0], [5.0, -5.0, 0.0], [0.0, 6.0, 0.0], [8.0, 6.0, 0.0]],
        triangles: vec![[0, 1, 2], [1, 3, 2]],
    }
}

#[test]
fn a_bump_piercing_the_interior_of_one_big_triangle_is_one_closed_loop_regression_interior_cut() {
    // Before the fix the triangle's edges saw nothing and the cut was lost.
    let m = big_flat_mesh();
    let (x0, y0) = (-1.2, -1.4);
    for (a, h) in [(2.0, 1.0), (1.5, 0.4), (3.0, 2.7)] {
        let p = bump(x0, y0, a, h);
        let q = |t: f64| 4.0 * t * (1.0 - t);
        // The height above z = 0 of the surface over (x, y), and its gradient.
        let height = |x: f64, y: f64| a * q((x - x0) / 2.0) * q((y - y0) / 2.0) - h;
        let slope = |x: f64, y: f64| {
            let (u, v) = ((x - x0) / 2.0, (y - y0) / 2.0);
            let dq = |t: f64| 4.0 - 8.0 * t;
            (a * dq(u) * q(v) / 2.0).hypot(a * q(u) * dq(v) / 2.0)
        };
        let Answer::SurfaceIntersect(res) = ask(Op::Intersect, std::slice::from_ref(&p), &m, false) else { panic!() };
        assert!(res.intersects, "a {a} h {h}");
        assert!(res.points.is_empty(), "a {a} h {h}: {:?}", res.points);
        assert_eq!(res.curves.len(), 1, "a {a} h {h}");
        let c = &res.curves[0];
        assert!(c.closed && c.xyz.len() >= 8, "a {a} h {h}: {} vertices", c.xyz.len());
        for (uv, x) in c.uv.iter().zip(&c.xyz) {
            assert!(dist(&p.eval(uv[0], uv[1]), x) <= 4.0 * TOL, "a {a} h {h}");
            assert!(x[2].abs() <= TOL, "a {a} h {h}: off the triangle by {}", x[2]);
        }
        // Chords: the midpoint's gap to the true curve of the plane
        // (first order: |height| / |gradient|).
        for k in 0..c.xyz.len() {
            let mid = scale(&add(&c.xyz[k], &c.xyz[(k + 1) % c.xyz.len()]), 0.5);
            let gap = height(mid[0], mid[1]).abs() / slope(mid[0], mid[1]);
            assert!(gap <= TOL, "a {a} h {h}: chord {k} off by {gap}");
        }
        // The loop's reach: q(u) = h / a on v = 1/2 (and u = 1/2), each
        // extreme within the tolerance of a vertex on a chord.
        let s = (1.0 - h / a).sqrt();
        let (lo, hi) = (x0 + 1.0 - s, x0 + 1.0 + s);
        let ext = |k: usize, f: fn(f64, f64) -> f64| c.xyz.iter().map(|x| x[k]).fold(c.xyz[0][k], f);
        assert!((ext(0, f64::min) - lo).abs() <= 2.0 * TOL && (ext(0, f64::max) - hi).abs() <= 2.0 * TOL, "a {a} h {h}");
        assert!((ext(1, f64::min) - (lo - x0 + y0)).abs() <= 2.0 * TOL, "a {a} h {h}");
        assert!((ext(1, f64::max) - (hi - x0 + y0)).abs() <= 2.0 * TOL, "a {a} h {h}");
        assert!(touches(std::slice::from_ref(&p), &m), "a {a} h {h}");
        for swap in [false, true] {
            let Answer::Distance(d) = ask(Op::Distance, std::slice::from_ref(&p), &m, swap) else { panic!() };
            assert!(d.intersects && d.distance <= TOL, "a {a} h {h}: {}", d.distance);
        }
    }
}

#[test]
fn a_bump_touching_or_just_missing_a_big_triangle_inside_is_a_touching_or_the_exact_gap() {
    let m = big_flat_mesh();
    let (x0, y0) = (-1.2, -1.4);
    let top = [x0 + 1.0, y0 + 1.0, 0.0];
    // The top touches the plane: one touching at the top.
    let p = bump(x0, y0, 2.0, 2.0);
    let Answer::SurfaceIntersect(res) = ask(Op::Intersect, std::slice::from_ref(&p), &m, false) else { panic!() };
    assert!(res.intersects && res.curves.is_empty(), "{:?}", res.curves);
    assert_eq!(res.points.len(), 1, "{:?}", res.points);
    assert_eq!(res.points[0].tangent, Some(true));
    assert!(dist(&res.points[0].point, &top) <= 4.0 * TOL, "{:?}", res.points[0].point);
    assert!(touches(std::slice::from_ref(&p), &m));
    let Answer::Distance(d) = ask(Op::Distance, std::slice::from_ref(&p), &m, false) else { panic!() };
    assert!(d.intersects && d.distance <= TOL);
    // Just below: the gap is the top's depth, between the top and its foot
    // on the triangle, far from the triangle's edges and vertices.
    for gap in [1e-3, 0.25] {
        let p = bump(x0, y0, 2.0, 2.0 + gap);
        let Answer::SurfaceIntersect(res) = ask(Op::Intersect, std::slice::from_ref(&p), &m, false) else { panic!() };
        assert!(!res.intersects && res.curves.is_empty() && res.points.is_empty(), "gap {gap}");
        for swap in [false, true] {
            let Answer::Distance(d) = ask(Op::Distance, std::slice::from_ref(&p), &m, swap) else { panic!() };
            assert!(!d.intersects && (d.distance - gap).abs() <= 2.0 * TOL, "gap {gap}: {}", d.distance);
            let (pa, pb) = d.closest.unwrap();
            let (on_surface, on_mesh) = if swap { (pb, pa) } else { (pa, pb) };
            assert!(dist(&on_mesh.point, &top) <= 1e-4, "gap {gap}: {:?}", on_mesh.point);
            assert!((dist(&on_surface.point, &on_mesh.point) - gap).abs() <= 2.0 * TOL);
        }
    }
}

/// `p` split at u = s by de Casteljau's construction: the patches on
/// [0, s] and [s, 1] (polynomial).
fn split_u(p: &RefPatch, s: f64) -> (RefPatch, RefPatch) {
    let n = p.pts.len();
    let (mut lo, mut hi) = (vec![Vec::new(); n], vec![Vec::new(); n]);
    for j in 0..p.pts[0].len() {
        let mut col: Vec<V3> = (0..n).map(|i| p.pts[i][j]).collect();
        let mut left = vec![col[0]];
        let mut right = vec![col[n - 1]];
        for _ in 1..n {
            col = col.windows(2).map(|w| add(&scale(&w[0], 1.0 - s), &scale(&w[1], s))).collect();
            left.push(col[0]);
            right.push(col[col.len() - 1]);
        }
        right.reverse();
        for i in 0..n {
            lo[i].push(left[i]);
            hi[i].push(right[i]);
        }
    }
    (RefPatch::polynomial(lo), RefPatch::polynomial(hi))
}

#[test]
fn a_bump_of_two_patches_piercing_one_triangle_is_one_closed_loop_across_the_seam() {
    let m = big_flat_mesh();
    let (x0, y0, a, h) = (-1.2, -1.4, 2.0, 1.0);
    let (p0, p1) = split_u(&bump(x0, y0, a, h), 0.45);
    let patches = [p0, p1];
    let q = |t: f64| 4.0 * t * (1.0 - t);
    let height = |x: f64, y: f64| a * q((x - x0) / 2.0) * q((y - y0) / 2.0) - h;
    let slope = |x: f64, y: f64| {
        let (u, v) = ((x - x0) / 2.0, (y - y0) / 2.0);
        let dq = |t: f64| 4.0 - 8.0 * t;
        (a * dq(u) * q(v) / 2.0).hypot(a * q(u) * dq(v) / 2.0)
    };
    let Answer::SurfaceIntersect(res) = ask(Op::Intersect, &patches, &m, false) else { panic!() };
    assert!(res.intersects && res.points.is_empty(), "{:?}", res.points);
    assert_eq!(res.curves.len(), 1, "{:?}", res.curves.iter().map(|c| (c.closed, c.xyz.len())).collect::<Vec<_>>());
    let c = &res.curves[0];
    assert!(c.closed && c.xyz.len() >= 8, "{} vertices", c.xyz.len());
    for (uv, x) in c.uv.iter().zip(&c.xyz) {
        assert!(dist(&surface_point(&patches, uv), x) <= 4.0 * TOL);
        assert!(x[2].abs() <= TOL, "off the triangle by {}", x[2]);
    }
    for k in 0..c.xyz.len() {
        let mid = scale(&add(&c.xyz[k], &c.xyz[(k + 1) % c.xyz.len()]), 0.5);
        let gap = height(mid[0], mid[1]).abs() / slope(mid[0], mid[1]);
        assert!(gap <= TOL, "chord {k} off by {gap}");
    }
    let s = (1.0 - h / a).sqrt();
    let xs: Vec<f64> = c.xyz.iter().map(|x| x[0]).collect();
    assert!((xs.iter().copied().fold(f64::INFINITY, f64::min) - (x0 + 1.0 - s)).abs() <= 2.0 * TOL);
    assert!((xs.iter().copied().fold(f64::NEG_INFINITY, f64::max) - (x0 + 1.0 + s)).abs() <= 2.0 * TOL);
}

/// Distance from x to the polylines of an intersect answer.
fn gap_to_curves(x: &V3, curves: &[bezclip::query::IntersectionCurve]) -> f64 {
    let mut best = f64::INFINITY;
    for c in curves {
        let k = c.xyz.len();
        let chords = if c.closed { k } else { k - 1 };
        for i in 0..chords.max(1) {
            let (a, b) = (c.xyz[i], c.xyz[(i + 1) % k]);
            let ab = sub(&b, &a);
            let l2 = dot(&ab, &ab);
            let s = if l2 > 0.0 { (dot(&sub(x, &a), &ab) / l2).clamp(0.0, 1.0) } else { 0.0 };
            best = best.min(dist(x, &add(&a, &scale(&ab, s))));
        }
    }
    best
}

#[test]
fn random_rational_bumps_through_a_big_triangle_match_dense_sign_changes() {
    // The rim control points sit at z = -0.5 (so the whole patch boundary
    // does), the inner four are random: every cut is inside the triangle,
    // one or more closed loops. Reference: sign changes of z on a dense
    // (u, v) grid, each a point near the true cut.
    let m = big_flat_mesh();
    let mut rng = ChaCha8Rng::seed_from_u64(43);
    let (mut cut, mut apart) = (0, 0);
    for case in 0..10 {
        let pts: Vec<Vec<V3>> = (0..4)
            .map(|i| {
                (0..4)
                    .map(|j| {
                        let inner = (1..3).contains(&i) && (1..3).contains(&j);
                        let z = if inner { rng.gen_range(-0.6..1.6) } else { -0.5 };
                        [-1.2 + 2.0 * i as f64 / 3.0, -1.4 + 2.0 * j as f64 / 3.0, z]
                    })
                    .collect()
            })
            .collect();
        let w: Vec<Vec<f64>> = (0..4).map(|_| (0..4).map(|_| rng.gen_range(0.5..2.0)).collect()).collect();
        let p = RefPatch { pts, w };
        const N: usize = 240;
        let grid: Vec<Vec<V3>> = (0..=N).map(|i| (0..=N).map(|j| p.eval(i as f64 / N as f64, j as f64 / N as f64)).collect()).collect();
        let mut crossings = Vec::new();
        for i in 0..=N {
            for j in 0..=N {
                for (a, b) in [(i + 1, j), (i, j + 1)] {
                    if a <= N && b <= N && grid[i][j][2] * grid[a][b][2] < 0.0 {
                        let (za, zb) = (grid[i][j][2], grid[a][b][2]);
                        let s = za / (za - zb);
                        let (u, v) = ((i as f64 + s * (a - i) as f64) / N as f64, (j as f64 + s * (b - j) as f64) / N as f64);
                        crossings.push(p.eval(u, v));
                    }
                }
            }
        }
        let top = grid.iter().flatten().map(|x| x[2]).fold(f64::NEG_INFINITY, f64::max);
        let Answer::SurfaceIntersect(res) = ask(Op::Intersect, std::slice::from_ref(&p), &m, false) else { panic!() };
        if top < -1e-3 {
            // Below the plane everywhere sampled (the sampling's margin).
            assert!(!res.intersects, "case {case}: top {top}");
            apart += 1;
            continue;
        }
        if crossings.is_empty() {
            continue;
        }
        cut += 1;
        assert!(res.intersects && !res.curves.is_empty(), "case {case}");
        for c in &res.curves {
            assert!(c.closed, "case {case}");
            for (uv, x) in c.uv.iter().zip(&c.xyz) {
                assert!(dist(&p.eval(uv[0], uv[1]), x) <= 4.0 * TOL, "case {case}");
                assert!(x[2].abs() <= TOL, "case {case}: {}", x[2]);
            }
        }
        // Every sampled crossing lies near a reported curve (the grid's
        // own accuracy: spacing 2/240 in space, linear interpolation).
        let worst = crossings.iter().map(|x| gap_to_curves(x, &res.curves)).fold(0.0, f64::max);
        assert!(worst <= 2e-3, "case {case}: a sampled crossing {worst} from the answer");
        assert!(touches(std::slice::from_ref(&p), &m), "case {case}");
    }
    assert!(cut >= 3 && apart >= 1, "{cut} {apart}");
}
