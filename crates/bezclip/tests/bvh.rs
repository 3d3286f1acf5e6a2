//! The bounding volume hierarchy over a surface's patches: every answer
//! that walks it equals the brute-force answer over all patches one by one
//! (point distance, the sphere sign test, curve crossings), and its
//! searches return exactly the patches a linear scan selects.

#[path = "support/surf.rs"]
mod surf;

use bezclip::query::dispatch::{run, Answer, Op};
use bezclip::query::touches::touches_surface_sphere::patch_may_touch_sphere;
use bezclip::query::{QueryOptions, QueryStats};
use bezclip::shape::{Point, Shape, Sphere};
use bezclip::surface::bvh::Aabb;
use bezclip::surface::Surface;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use surf::*;

const TOL: f64 = 1e-9;

fn distance_to(s: &Surface, q: &V3) -> (f64, V3) {
    let mut stats = QueryStats::default();
    match run(Op::Distance, &Shape::Surface(s.clone()), &Shape::Point(Point { at: *q }), &QueryOptions::with_tolerance(TOL), &mut stats)
        .unwrap()
    {
        Answer::Distance(d) => (d.distance, d.closest.map(|c| c.0.point).unwrap_or(*q)),
        other => panic!("{other:?}"),
    }
}

#[test]
fn point_distance_through_the_hierarchy_equals_the_brute_force_minimum() {
    let field = height_field(8);
    let whole = kernel_surface(&field);
    let singles: Vec<Surface> = field.iter().map(|p| Surface::from_bezier(p.kernel_patch())).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(41);
    for case in 0..60 {
        let q = [rng.gen_range(-1.0..9.0), rng.gen_range(-1.0..9.0), rng.gen_range(-1.0..1.5)];
        let (d, at) = distance_to(&whole, &q);
        let brute = singles.iter().map(|s| distance_to(s, &q).0).fold(f64::INFINITY, f64::min);
        assert!((d - brute).abs() <= TOL, "case {case}: {d} vs {brute}");
        assert!((dist(&at, &q) - d).abs() <= 2.0 * TOL || d == 0.0, "case {case}");
    }
}

#[test]
fn the_sphere_sign_test_through_the_hierarchy_equals_the_test_on_every_patch() {
    let field = height_field(10);
    let whole = kernel_surface(&field);
    let opts = QueryOptions::with_tolerance(TOL);
    let mut rng = ChaCha8Rng::seed_from_u64(43);
    let (mut yes, mut no) = (0, 0);
    for case in 0..200 {
        let s = Sphere {
            center: [rng.gen_range(-1.0..11.0), rng.gen_range(-1.0..11.0), rng.gen_range(-1.5..1.5)],
            radius: rng.gen_range(0.05..1.0),
        };
        let mut stats = QueryStats::default();
        let Answer::Touches(t) = run(Op::Touches, &Shape::Surface(whole.clone()), &Shape::Sphere(s), &opts, &mut stats).unwrap() else {
            panic!()
        };
        let brute = whole.patches.iter().any(|p| patch_may_touch_sphere(&p.bezier, &s, TOL));
        assert_eq!(t.maybe, brute, "case {case}");
        if brute {
            yes += 1;
        } else {
            no += 1;
        }
    }
    assert!(yes > 20 && no > 20, "{yes} {no}");
}

#[test]
fn curve_crossings_through_the_hierarchy_equal_the_union_over_patches() {
    let field = height_field(6);
    let whole = kernel_surface(&field);
    let mut rng = ChaCha8Rng::seed_from_u64(47);
    let opts = QueryOptions::with_tolerance(TOL);
    let mut total = 0;
    for case in 0..20 {
        let c = RefCurve {
            pts: (0..4).map(|_| [rng.gen_range(0.0..6.0), rng.gen_range(0.0..6.0), rng.gen_range(-0.6..0.6)]).collect(),
            w: vec![1.0, 0.7, 1.3, 1.0],
        };
        let mut stats = QueryStats::default();
        let Answer::Intersect(all) =
            run(Op::Intersect, &Shape::Curve(c.kernel()), &Shape::Surface(whole.clone()), &opts, &mut stats).unwrap()
        else {
            panic!()
        };
        let mut brute: Vec<V3> = Vec::new();
        for p in &field {
            let Answer::Intersect(one) =
                run(Op::Intersect, &Shape::Curve(c.kernel()), &Shape::Surface(Surface::from_bezier(p.kernel_patch())), &opts, &mut stats)
                    .unwrap()
            else {
                panic!()
            };
            for q in one.points {
                if !brute.iter().any(|b| dist(b, &q.point) <= 1e-7) {
                    brute.push(q.point);
                }
            }
        }
        assert_eq!(all.points.len(), brute.len(), "case {case}");
        total += brute.len();
        for p in &all.points {
            assert!(brute.iter().any(|b| dist(b, &p.point) <= 1e-7), "case {case}");
        }
    }
    assert!(total > 10, "{total}");
}

#[test]
fn searches_return_exactly_the_linear_scan() {
    let field = height_field(12);
    let whole = kernel_surface(&field);
    let bvh = whole.bvh();
    assert_eq!(bvh.len(), 144);
    let boxes: Vec<Aabb> = field.iter().map(|p| Aabb::of_points(&p.points())).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(53);
    for _ in 0..50 {
        let q = [rng.gen_range(-1.0..13.0), rng.gen_range(-1.0..13.0), rng.gen_range(-1.0..1.0)];
        let r = rng.gen_range(0.1..3.0);
        let mut got = Vec::new();
        bvh.search(
            |b| b.distance_to_point(&q) <= r,
            |k| {
                got.push(k);
                false
            },
        );
        got.sort();
        let want: Vec<usize> = (0..boxes.len()).filter(|&k| boxes[k].distance_to_point(&q) <= r).collect();
        assert_eq!(got, want);
        // Best first, no cutoff: every patch, in nondecreasing bound.
        let mut seen = Vec::new();
        bvh.best_first(
            |b| b.distance_to_point(&q),
            |k, key| -> Result<f64, ()> {
                seen.push((k, key));
                Ok(f64::INFINITY)
            },
        )
        .unwrap();
        assert_eq!(seen.len(), 144);
        for w in seen.windows(2) {
            assert!(w[0].1 <= w[1].1);
        }
        for (k, key) in &seen {
            assert_eq!(*key, boxes[*k].distance_to_point(&q));
        }
    }
}

#[test]
fn pair_distances_seeded_through_the_hierarchy_equal_the_minimum_over_all_patch_pairs() {
    let field = height_field(5);
    let whole = kernel_surface(&field);
    let opts = QueryOptions::with_tolerance(TOL);
    let mut rng = ChaCha8Rng::seed_from_u64(59);
    let dist_of = |a: &Shape, b: &Shape| {
        let mut stats = QueryStats::default();
        match run(Op::Distance, a, b, &opts, &mut stats).unwrap() {
            Answer::Distance(d) => d.distance,
            other => panic!("{other:?}"),
        }
    };
    for case in 0..6 {
        let c = [rng.gen_range(0.5..4.5), rng.gen_range(0.5..4.5), rng.gen_range(0.6..1.2)];
        let ball = kernel_surface(&sphere_patches(&c, 0.3));
        let curve = RefCurve {
            pts: vec![[c[0] - 1.0, c[1], c[2]], [c[0], c[1] + 1.0, c[2] - 0.2], [c[0] + 1.0, c[1], c[2]]],
            w: vec![1.0, 2.0, 1.0],
        };
        let got = dist_of(&Shape::Surface(ball.clone()), &Shape::Surface(whole.clone()));
        let got_curve = dist_of(&Shape::Curve(curve.kernel()), &Shape::Surface(whole.clone()));
        let (mut brute, mut brute_curve) = (f64::INFINITY, f64::INFINITY);
        for p in &field {
            let one = Shape::Surface(Surface::from_bezier(p.kernel_patch()));
            brute = brute.min(dist_of(&Shape::Surface(ball.clone()), &one));
            brute_curve = brute_curve.min(dist_of(&Shape::Curve(curve.kernel()), &one));
        }
        assert!((got - brute).abs() <= 2.0 * TOL, "case {case}: {got} vs {brute}");
        assert!((got_curve - brute_curve).abs() <= 2.0 * TOL, "case {case}: {got_curve} vs {brute_curve}");
    }
}
