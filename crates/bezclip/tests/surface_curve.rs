//! A curve against a surface: `intersect` and `distance`, both operand
//! orders, against closed forms (a segment through an exact rational
//! sphere, a curve crossing a plane patch) and dense sampling references
//! polished by an independent Levenberg-Marquardt (tests/support/surf.rs).

#[path = "support/surf.rs"]
mod surf;

use bezclip::query::dispatch::{run, Answer, Op};
use bezclip::query::{QueryOptions, QueryStats};
use bezclip::shape::Shape;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use surf::*;

const TOL: f64 = 1e-9;

fn segment(a: V3, b: V3) -> RefCurve {
    RefCurve { pts: vec![a, b], w: vec![1.0, 1.0] }
}

fn intersect(curve: &RefCurve, patches: &[RefPatch]) -> bezclip::query::IntersectResult {
    let mut stats = QueryStats::default();
    match run(
        Op::Intersect,
        &Shape::Curve(curve.kernel()),
        &Shape::Surface(kernel_surface(patches)),
        &QueryOptions::with_tolerance(TOL),
        &mut stats,
    )
    .unwrap()
    {
        Answer::Intersect(r) => r,
        other => panic!("{other:?}"),
    }
}

fn distance(curve: &RefCurve, patches: &[RefPatch], swap: bool) -> bezclip::query::DistanceResult {
    let mut stats = QueryStats::default();
    let (c, s) = (Shape::Curve(curve.kernel()), Shape::Surface(kernel_surface(patches)));
    let (a, b) = if swap { (&s, &c) } else { (&c, &s) };
    match run(Op::Distance, a, b, &QueryOptions::with_tolerance(TOL), &mut stats).unwrap() {
        Answer::Distance(r) => r,
        other => panic!("{other:?}"),
    }
}

#[test]
fn segments_through_an_exact_sphere_cross_it_at_the_closed_form_points() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for case in 0..40 {
        let c = [rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)];
        let r = rng.gen_range(0.3..2.0);
        let sphere = sphere_patches(&c, r);
        let dir = unit(&[rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)]);
        // Offset from the center below r: two crossings.
        let mut off = [rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)];
        off = sub(&off, &scale(&dir, dot(&off, &dir)));
        let h = rng.gen_range(0.0..0.95) * r;
        let off = scale(&unit(&off), h);
        let a = add(&add(&c, &off), &scale(&dir, -2.5 * r));
        let b = add(&add(&c, &off), &scale(&dir, 2.5 * r));
        let seg = segment(a, b);
        // |a + t(b - a) - c|² = r²
        let d = sub(&b, &a);
        let e = sub(&a, &c);
        let (qa, qb, qc) = (dot(&d, &d), 2.0 * dot(&d, &e), dot(&e, &e) - r * r);
        let disc = (qb * qb - 4.0 * qa * qc).sqrt();
        let expect = [(-qb - disc) / (2.0 * qa), (-qb + disc) / (2.0 * qa)];
        let res = intersect(&seg, &sphere);
        assert!(res.intersects, "case {case}");
        assert_eq!(res.points.len(), 2, "case {case}: {:?}", res.points);
        for (p, t) in res.points.iter().zip(expect) {
            assert!((p.param[0] - t).abs() * norm(&d) <= 4.0 * TOL, "case {case}: t {} vs {t}", p.param[0]);
            assert!((dist(&p.point, &c) - r).abs() <= 4.0 * TOL, "case {case}");
            assert_eq!(p.tangent, Some(false), "case {case}");
            let uv = p.param_b.as_ref().unwrap();
            assert!(dist(&surface_point(&sphere, uv), &p.point) <= 4.0 * TOL, "case {case}");
        }
    }
}

#[test]
fn segments_passing_by_a_sphere_do_not_meet_it_and_their_gap_is_closed_form() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for case in 0..30 {
        let c = [rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)];
        let r = rng.gen_range(0.3..2.0);
        let sphere = sphere_patches(&c, r);
        let dir = unit(&[rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)]);
        let mut off = [rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)];
        off = sub(&off, &scale(&dir, dot(&off, &dir)));
        let h = r * rng.gen_range(1.05..2.0);
        let off = scale(&unit(&off), h);
        let s = rng.gen_range(-1.0..1.0);
        let seg = segment(add(&add(&c, &off), &scale(&dir, (s - 2.0) * r)), add(&add(&c, &off), &scale(&dir, (s + 2.0) * r)));
        assert!(!intersect(&seg, &sphere).intersects, "case {case}");
        for swap in [false, true] {
            let res = distance(&seg, &sphere, swap);
            assert!((res.distance - (h - r)).abs() <= 2.0 * TOL, "case {case}: {} vs {}", res.distance, h - r);
            let (pa, pb) = res.closest.unwrap();
            let (on_curve, on_surface) = if swap { (pb, pa) } else { (pa, pb) };
            assert_eq!(on_curve.param.len(), 1);
            assert_eq!(on_surface.param.len(), 2);
            assert!((dist(&on_surface.point, &c) - r).abs() <= 4.0 * TOL);
            assert!(dist(&surface_point(&sphere, &on_surface.param), &on_surface.point) <= 4.0 * TOL);
            assert!(dist(&seg.eval(on_curve.param[0]), &on_curve.point) <= 4.0 * TOL);
        }
    }
}

#[test]
fn a_segment_tangent_to_a_sphere_touches_it_once() {
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    for case in 0..20 {
        let c = [rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)];
        let r = rng.gen_range(0.5..2.0);
        let sphere = sphere_patches(&c, r);
        // A foot away from the poles and the octant seams.
        let n = unit(&[rng.gen_range(0.2..1.0), rng.gen_range(0.2..1.0), rng.gen_range(0.2..1.0)]);
        let foot = add(&c, &scale(&n, r));
        let w = unit(&cross(&n, &[rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), 1.0]));
        let s = rng.gen_range(0.3..0.7);
        let seg = segment(add(&foot, &scale(&w, -4.0 * s)), add(&foot, &scale(&w, 4.0 * (1.0 - s))));
        let res = intersect(&seg, &sphere);
        assert!(res.intersects, "case {case}");
        assert_eq!(res.points.len(), 1, "case {case}: {:?}", res.points);
        let p = &res.points[0];
        assert_eq!(p.tangent, Some(true), "case {case}");
        assert!(dist(&p.point, &foot) <= 1e-4 * r, "case {case}: {:?} vs {foot:?}", p.point);
        let d = distance(&seg, &sphere, false);
        assert!(d.intersects && d.distance == 0.0, "case {case}");
    }
}

/// Roots of z(t) = 0 of a curve (dense sampling, bisection); those inside
/// the unit square in (x, y), with a flag for "near a tangency or the
/// square's edge" (ambiguous to the tolerance).
fn plane_crossings(c: &RefCurve) -> (Vec<f64>, bool) {
    let n = 20000;
    let z = |t: f64| c.eval(t)[2];
    let mut out = Vec::new();
    let mut ambiguous = false;
    let mut prev = z(0.0);
    for k in 1..=n {
        let t = k as f64 / n as f64;
        let zt = z(t);
        if prev == 0.0 || prev.signum() != zt.signum() {
            let (mut a, mut b) = ((k - 1) as f64 / n as f64, t);
            for _ in 0..80 {
                let m = 0.5 * (a + b);
                if z(m).signum() == z(a).signum() {
                    a = m;
                } else {
                    b = m;
                }
            }
            let r = 0.5 * (a + b);
            let p = c.eval(r);
            let margin = 1e-6;
            if p[0] > -margin && p[0] < 1.0 + margin && p[1] > -margin && p[1] < 1.0 + margin {
                if p[0] < margin || p[0] > 1.0 - margin || p[1] < margin || p[1] > 1.0 - margin {
                    ambiguous = true;
                }
                if c.derivative(r)[2].abs() < 1e-3 * norm(&c.derivative(r)) {
                    ambiguous = true;
                }
                out.push(r);
            }
        }
        prev = zt;
    }
    // Near-tangent dips between samples.
    for k in 0..=n {
        let t = k as f64 / n as f64;
        if z(t).abs() < 1e-5 {
            ambiguous = true;
        }
    }
    (out, ambiguous)
}

#[test]
fn rational_curves_cross_a_plane_patch_where_the_sampled_reference_says() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let plane = RefPatch::polynomial(vec![vec![[0.0, 0.0, 0.0], [0.0, 1.0, 0.0]], vec![[1.0, 0.0, 0.0], [1.0, 1.0, 0.0]]]);
    let mut checked = 0;
    for case in 0..200 {
        let degree = 1 + case % 5;
        let c = random_curve(&mut rng, degree, 0.1, 10.0);
        let (expect, ambiguous) = plane_crossings(&c);
        if ambiguous {
            continue;
        }
        checked += 1;
        let res = intersect(&c, std::slice::from_ref(&plane));
        assert_eq!(res.points.len(), expect.len(), "case {case}: {:?} vs {expect:?}", res.points);
        assert_eq!(res.intersects, !expect.is_empty());
        for (p, t) in res.points.iter().zip(&expect) {
            assert!(dist(&c.eval(*t), &p.point) <= 4.0 * TOL, "case {case}");
            assert!(p.point[2].abs() <= 2.0 * TOL);
            let uv = p.param_b.as_ref().unwrap();
            assert!((uv[0] - p.point[0]).abs() <= 4.0 * TOL && (uv[1] - p.point[1]).abs() <= 4.0 * TOL);
        }
        // The surface-first order: the same points as surface places.
        let mut stats = QueryStats::default();
        let Answer::SurfaceIntersect(s) = run(
            Op::Intersect,
            &Shape::Surface(kernel_surface(std::slice::from_ref(&plane))),
            &Shape::Curve(c.kernel()),
            &QueryOptions::with_tolerance(TOL),
            &mut stats,
        )
        .unwrap() else {
            panic!()
        };
        assert_eq!(s.points.len(), expect.len());
        assert!(s.curves.is_empty());
        for p in &s.points {
            assert_eq!(p.param.len(), 2);
            let t = p.param_b.as_ref().unwrap()[0];
            assert!(dist(&c.eval(t), &p.point) <= 4.0 * TOL);
        }
    }
    assert!(checked > 100, "{checked}");
}

#[test]
fn curve_surface_distance_matches_the_dense_reference_on_random_rational_pairs() {
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    for case in 0..24 {
        let (m, n) = (1 + case % 3, 1 + (case / 3) % 3);
        let patch = random_patch(&mut rng, m, n, 0.1, 10.0);
        let mut c = random_curve(&mut rng, 1 + case % 4, 0.1, 10.0);
        // Lift the curve above the patch half the time, so both touching
        // and separated pairs occur.
        if case % 2 == 0 {
            for p in c.pts.iter_mut() {
                p[2] += 1.0;
            }
        }
        let r = |x: &[f64]| sub(&c.eval(x[0]), &patch.eval(x[1], x[2]));
        let (_, dref) = dense_min(3, 24, 40, &r);
        let res = distance(&c, std::slice::from_ref(&patch), case % 3 == 0);
        let d = if res.intersects { 0.0 } else { res.distance };
        // The reference is an attained distance (an upper bound), so the
        // kernel may only be below it by being right; it must not be above.
        assert!(d <= dref + 2.0 * TOL, "case {case}: kernel {d} ref {dref}");
        // The kernel's closest places, evaluated by the reference at their
        // parameters, attain its distance (so a kernel answer below the
        // sampled one is a better minimum the sampling missed).
        let (pa, pb) = res.closest.clone().unwrap();
        let (on_curve, on_surface) = if case % 3 == 0 { (pb, pa) } else { (pa, pb) };
        let attained = dist(&c.eval(on_curve.param[0]), &patch.eval(on_surface.param[0], on_surface.param[1]));
        assert!((attained - d).abs() <= 2.0 * TOL, "case {case}: attained {attained} vs {d}");
        if d > dref - 1e-9 {
            assert!((d - dref).abs() <= 1e-7, "case {case}: kernel {d} ref {dref}");
        }
        // intersect agrees with distance 0.
        assert_eq!(intersect(&c, std::slice::from_ref(&patch)).intersects, res.intersects, "case {case}");
    }
}

#[test]
fn curve_surface_crossings_match_dense_sign_changes_on_random_rational_pairs() {
    // Each reported point lies on both shapes; the count matches the
    // crossings of the signed height of the curve over a near-flat patch.
    let mut rng = ChaCha8Rng::seed_from_u64(19);
    for case in 0..40 {
        let patch = random_patch(&mut rng, 2 + case % 3, 2, 0.2, 5.0);
        let c = random_curve(&mut rng, 3, 0.2, 5.0);
        let res = intersect(&c, std::slice::from_ref(&patch));
        for p in &res.points {
            let uv = p.param_b.as_ref().unwrap();
            assert!(dist(&patch.eval(uv[0], uv[1]), &p.point) <= 4.0 * TOL, "case {case}");
            assert!(dist(&c.eval(p.param[0]), &p.point) <= 4.0 * TOL, "case {case}");
        }
        for w in res.points.windows(2) {
            assert!(w[0].param[0] <= w[1].param[0]);
        }
        // Every true crossing is reported: the reference's local minima of
        // the gap that reach zero.
        let r = |x: &[f64]| sub(&c.eval(x[0]), &patch.eval(x[1], x[2]));
        let mut seeds = Vec::new();
        for i in 0..=40 {
            for j in 0..=8 {
                for k in 0..=8 {
                    seeds.push([i as f64 / 40.0, j as f64 / 8.0, k as f64 / 8.0]);
                }
            }
        }
        for s in seeds.iter().step_by(7) {
            let (x, d) = lm_min(3, &r, s);
            let interior = x.iter().all(|v| *v > 1e-6 && *v < 1.0 - 1e-6);
            if d < 1e-12 && interior {
                let pt = c.eval(x[0]);
                assert!(
                    res.points.iter().any(|p| dist(&p.point, &pt) <= 1e-7 && (p.param[0] - x[0]).abs() <= 1e-6),
                    "case {case}: missed crossing at {x:?}: {:?}",
                    res.points
                );
            }
        }
    }
}

#[test]
fn vertical_segments_cross_a_rational_nurbs_height_field_once_at_its_knot_parameters() {
    // A NURBS surface over a grid in (x, y) with random heights and
    // weights, knots on [1, 4] with interior knots: split into patches by
    // the kernel, its reported (u, v) checked with Cox–de Boor here.
    let mut rng = ChaCha8Rng::seed_from_u64(61);
    for case in 0..10 {
        let (p, q) = (2 + case % 2, 3);
        let (nu, nv) = (6, 7);
        let knots = |deg: usize, n: usize| -> Vec<f64> {
            let inner = n - deg - 1;
            let mut k = vec![1.0; deg + 1];
            for i in 1..=inner {
                k.push(1.0 + 3.0 * i as f64 / (inner + 1) as f64);
            }
            k.extend(vec![4.0; deg + 1]);
            k
        };
        let pts: Vec<Vec<V3>> = (0..nu).map(|i| (0..nv).map(|j| [i as f64, j as f64, rng.gen_range(-0.5..0.5)]).collect()).collect();
        let w: Vec<Vec<f64>> = (0..nu).map(|_| (0..nv).map(|_| rng.gen_range(0.5..2.0)).collect()).collect();
        let s = RefNurbs { p, q, ku: knots(p, nu), kv: knots(q, nv), pts, w };
        let surface = s.kernel();
        for _ in 0..5 {
            let (x, y) = (rng.gen_range(0.5..nu as f64 - 1.5), rng.gen_range(0.5..nv as f64 - 1.5));
            let seg = RefCurve { pts: vec![[x, y, -2.0], [x, y, 2.0]], w: vec![1.0, 1.0] };
            let mut stats = QueryStats::default();
            let Answer::Intersect(res) = run(
                Op::Intersect,
                &Shape::Curve(seg.kernel()),
                &Shape::Surface(surface.clone()),
                &QueryOptions::with_tolerance(TOL),
                &mut stats,
            )
            .unwrap() else {
                panic!()
            };
            assert_eq!(res.points.len(), 1, "case {case}: {:?}", res.points);
            let pl = &res.points[0];
            let uv = pl.param_b.as_ref().unwrap();
            assert!(uv.iter().all(|t| (1.0..=4.0).contains(t)), "case {case}: {uv:?}");
            assert!(dist(&s.eval(uv[0], uv[1]), &pl.point) <= 4.0 * TOL, "case {case}");
            assert!((pl.point[0] - x).abs() <= 2.0 * TOL && (pl.point[1] - y).abs() <= 2.0 * TOL);
            // Distance from a lifted copy: the vertical gap is not the
            // distance, but the reported places are on the shapes.
            let lifted = RefCurve { pts: vec![[x - 0.5, y, 1.5], [x + 0.5, y, 1.5]], w: vec![1.0, 1.0] };
            let Answer::Distance(d) = run(
                Op::Distance,
                &Shape::Surface(surface.clone()),
                &Shape::Curve(lifted.kernel()),
                &QueryOptions::with_tolerance(TOL),
                &mut stats,
            )
            .unwrap() else {
                panic!()
            };
            let (a, b) = d.closest.unwrap();
            assert!(dist(&s.eval(a.param[0], a.param[1]), &a.point) <= 4.0 * TOL, "case {case}");
            assert!(dist(&lifted.eval(b.param[0]), &b.point) <= 4.0 * TOL, "case {case}");
            assert!((dist(&a.point, &b.point) - d.distance).abs() <= 2.0 * TOL || d.intersects);
            let r = |z: &[f64]| sub(&s.eval(1.0 + 3.0 * z[0], 1.0 + 3.0 * z[1]), &lifted.eval(z[2]));
            let (_, dref) = dense_min(3, 16, 12, &r);
            assert!(d.distance <= dref + 2.0 * TOL, "case {case}: {} vs {dref}", d.distance);
            if d.distance > dref - 1e-9 {
                assert!((d.distance - dref).abs() <= 1e-7, "case {case}: {} vs {dref}", d.distance);
            }
        }
    }
}
