//! Surface against surface: `distance` and `touches`, against closed forms
//! (exact rational spheres: gaps |c1 - c2| - r1 - r2; parallel plane
//! patches) and dense sampling references polished by an independent
//! Levenberg-Marquardt (tests/support/surf.rs). `touches` is checked on
//! every case: never false where the surfaces meet.

#[path = "support/surf.rs"]
mod surf;

use bezclip::query::dispatch::{run, Answer, Op};
use bezclip::query::{DistanceResult, QueryOptions, QueryStats};
use bezclip::shape::Shape;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use surf::*;

const TOL: f64 = 1e-9;

fn distance(a: &[RefPatch], b: &[RefPatch]) -> (DistanceResult, QueryStats) {
    let mut stats = QueryStats::default();
    let r = run(
        Op::Distance,
        &Shape::Surface(kernel_surface(a)),
        &Shape::Surface(kernel_surface(b)),
        &QueryOptions::with_tolerance(TOL),
        &mut stats,
    )
    .unwrap();
    match r {
        Answer::Distance(d) => (d, stats),
        other => panic!("{other:?}"),
    }
}

fn touches(a: &[RefPatch], b: &[RefPatch]) -> bool {
    let mut stats = QueryStats::default();
    match run(
        Op::Touches,
        &Shape::Surface(kernel_surface(a)),
        &Shape::Surface(kernel_surface(b)),
        &QueryOptions::with_tolerance(TOL),
        &mut stats,
    )
    .unwrap()
    {
        Answer::Touches(t) => t.maybe,
        other => panic!("{other:?}"),
    }
}

fn boxes_apart(a: &[RefPatch], b: &[RefPatch]) -> f64 {
    let pa: Vec<V3> = a.iter().flat_map(|p| p.points()).collect();
    let pb: Vec<V3> = b.iter().flat_map(|p| p.points()).collect();
    let bx = |p: &[V3]| {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for q in p {
            for c in 0..3 {
                lo[c] = lo[c].min(q[c]);
                hi[c] = hi[c].max(q[c]);
            }
        }
        (lo, hi)
    };
    let ((la, ha), (lb, hb)) = (bx(&pa), bx(&pb));
    (0..3).map(|c| (la[c] - hb[c]).max(lb[c] - ha[c]).max(0.0).powi(2)).sum::<f64>().sqrt()
}

#[test]
fn exact_sphere_gaps_are_the_closed_form() {
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    for case in 0..25 {
        let c1 = [rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)];
        let r1 = rng.gen_range(0.3..1.5);
        let r2 = rng.gen_range(0.3..1.5);
        let dir = unit(&[rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)]);
        let gap = if case % 5 == 4 { -0.2 } else { rng.gen_range(0.01..1.0) };
        let c2 = add(&c1, &scale(&dir, r1 + r2 + gap));
        let (s1, s2) = (sphere_patches(&c1, r1), sphere_patches(&c2, r2));
        let (d, _) = distance(&s1, &s2);
        let t = touches(&s1, &s2);
        if gap < 0.0 {
            assert!(d.intersects && d.distance == 0.0, "case {case}");
            assert!(t, "case {case}: touches false where they meet");
            continue;
        }
        assert!((d.distance - gap).abs() <= 2.0 * TOL, "case {case}: {} vs {gap}", d.distance);
        assert!(!d.intersects);
        let (pa, pb) = d.closest.unwrap();
        assert!(dist(&pa.point, &add(&c1, &scale(&dir, r1))) <= 1e-4, "case {case}");
        assert!(dist(&pb.point, &sub(&c2, &scale(&dir, r2))) <= 1e-4, "case {case}");
        assert!(dist(&surface_point(&s1, &pa.param), &pa.point) <= 4.0 * TOL);
        assert!(dist(&surface_point(&s2, &pb.param), &pb.point) <= 4.0 * TOL);
        // Sharper than boxes: far apart spheres are ruled out.
        if boxes_apart(&s1, &s2) > TOL {
            assert!(!t, "case {case}: boxes apart but touches");
        }
    }
}

#[test]
fn parallel_plane_patches_are_their_offset_apart_and_crossing_ones_meet() {
    let plane = |z: f64, tilt: f64| {
        RefPatch::polynomial(vec![vec![[0.0, 0.0, z], [0.0, 1.0, z + tilt]], vec![[1.0, 0.0, z], [1.0, 1.0, z + tilt]]])
    };
    let shifted =
        |z: f64, dx: f64| RefPatch::polynomial(vec![vec![[dx, 0.3, z], [dx, 1.3, z]], vec![[dx + 1.0, 0.3, z], [dx + 1.0, 1.3, z]]]);
    let (d, _) = distance(&[plane(0.0, 0.0)], &[shifted(0.25, 0.5)]);
    assert!((d.distance - 0.25).abs() <= 2.0 * TOL, "{}", d.distance);
    // Beside each other: the corner-to-edge gap.
    let (d, _) = distance(&[plane(0.0, 0.0)], &[shifted(0.0, 1.5)]);
    assert!((d.distance - 0.5).abs() <= 2.0 * TOL, "{}", d.distance);
    let (d, _) = distance(&[plane(0.0, 0.0)], &[plane(-0.5, 1.0)]);
    assert!(d.intersects && d.distance == 0.0);
    assert!(touches(&[plane(0.0, 0.0)], &[plane(-0.5, 1.0)]));
    assert!(!touches(&[plane(0.0, 0.0)], &[shifted(0.25, 0.5)]));
}

#[test]
fn rational_quadratic_patches_against_a_patch_match_the_dense_reference() {
    // Figure 6 of the paper: several rational quadratic patches against a
    // patch.
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    for case in 0..12 {
        let target = random_patch(&mut rng, 2 + case % 2, 2 + case % 3, 0.1, 10.0);
        let mut group = Vec::new();
        for k in 0..3 {
            let mut p = random_patch(&mut rng, 2, 2, 0.1, 10.0);
            let lift = if case % 3 == 0 { 0.1 } else { 0.8 + 0.3 * k as f64 };
            for row in p.pts.iter_mut() {
                for q in row.iter_mut() {
                    q[2] += lift;
                    q[0] += 0.3 * k as f64;
                }
            }
            group.push(p);
        }
        let (d, _) = distance(&group, std::slice::from_ref(&target));
        let got = if d.intersects { 0.0 } else { d.distance };
        let mut dref = f64::INFINITY;
        for p in &group {
            let r = |x: &[f64]| sub(&p.eval(x[0], x[1]), &target.eval(x[2], x[3]));
            dref = dref.min(dense_min(4, 10, 30, &r).1);
        }
        let (pa, pb) = d.closest.unwrap();
        let attained = dist(&surface_point(&group, &pa.param), &target.eval(pb.param[0], pb.param[1]));
        assert!((attained - got).abs() <= 2.0 * TOL, "case {case}: attained {attained} vs {got}");
        assert!(got <= dref + 2.0 * TOL, "case {case}: kernel {got} above reference {dref}");
        if got > dref - 1e-9 {
            assert!((got - dref).abs() <= 1e-7, "case {case}: {got} vs {dref}");
        }
        let t = touches(&group, std::slice::from_ref(&target));
        if d.intersects {
            assert!(t, "case {case}: touches false where they meet");
        }
        if boxes_apart(&group, std::slice::from_ref(&target)) > TOL {
            assert!(!t, "case {case}");
        }
    }
}

#[test]
fn touches_is_never_false_where_random_patches_meet() {
    let mut rng = ChaCha8Rng::seed_from_u64(29);
    let mut met = 0;
    for case in 0..60 {
        let a = random_patch(&mut rng, 1 + case % 5, 1 + (case / 5) % 5, 0.01, 100.0);
        let mut b = random_patch(&mut rng, 1 + (case / 2) % 5, 1 + case % 3, 0.01, 100.0);
        let lift = rng.gen_range(-0.5..1.0);
        for row in b.pts.iter_mut() {
            for q in row.iter_mut() {
                q[2] += lift;
            }
        }
        let (d, _) = distance(std::slice::from_ref(&a), std::slice::from_ref(&b));
        let t = touches(std::slice::from_ref(&a), std::slice::from_ref(&b));
        if d.intersects {
            met += 1;
            assert!(t, "case {case}: touches false where they meet");
        }
        if boxes_apart(&[a], &[b]) > TOL {
            assert!(!t);
        }
    }
    assert!(met > 5, "{met}");
}
