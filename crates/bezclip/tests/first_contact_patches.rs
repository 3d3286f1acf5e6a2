//! `first_contact` of swept spheres with random rational patches, checked
//! against a reference written here (tests/support/surf.rs: patches and
//! paths by direct Bernstein sums, the gap at a time by a dense (u, v) grid
//! polished by Levenberg-Marquardt), never against the code under test.
//!
//! For each case the gap g(s) = dist(C(s), patch) - r is sampled densely
//! along the path. A reported hit at s must be a contact (|g(s)| within the
//! reference's accuracy), no sample before it may penetrate, and it may
//! not come after the first penetrating sample. A miss must have no
//! penetrating sample, and its clearance must match the sampled minimum.

#[path = "support/surf.rs"]
mod surf;

use bezclip::query::dispatch::{run, Answer, Op};
use bezclip::query::first_contact::FirstContactResult;
use bezclip::query::{QueryOptions, QueryStats};
use bezclip::shape::{Shape, SweptSphere};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use surf::*;

const TOL: f64 = 1e-9;

/// Samples of the path per case.
const SAMPLES: usize = 240;

/// Accuracy of the reference gap (the grid's best samples polished to
/// about 1e-12; the margin covers the odd sample whose polish stops early).
const REF_ACCURACY: f64 = 1e-7;

fn first_contact(path: &RefCurve, r: f64, patch: &RefPatch) -> (FirstContactResult, QueryStats) {
    let mut stats = QueryStats::default();
    let a = Shape::SweptSphere(SweptSphere { radius: r, path: path.kernel() });
    let b = Shape::Surface(kernel_surface(std::slice::from_ref(patch)));
    match run(Op::FirstContact, &a, &b, &QueryOptions::with_tolerance(TOL), &mut stats) {
        Ok(Answer::FirstContact(res)) => (res, stats),
        other => panic!("first_contact failed: {other:?}"),
    }
}

/// The reference gap at a center.
fn gap(patch: &RefPatch, x: &V3, r: f64) -> f64 {
    dense_min(2, 16, 3, &|uv: &[f64]| sub(&patch.eval(uv[0], uv[1]), x)).1 - r
}

/// A reported contact at `time` against the sampled gaps `samples` (s,
/// gap): no sample before it penetrates, and it is no later than the first
/// sample that does.
fn assert_first(samples: &[(f64, f64)], time: f64, what: &str) {
    for (s, g) in samples.iter().filter(|(s, _)| *s < time - 1e-9) {
        assert!(*g >= -REF_ACCURACY, "{what}: penetration at s = {s} (gap {g:e}) before the reported contact s = {time}");
    }
    if let Some((s, _)) = samples.iter().find(|(_, g)| *g < -REF_ACCURACY) {
        assert!(time <= s + 1e-9, "{what}: contact at {time} after the penetrating sample {s}");
    }
}

/// A path through the patch's region: from above it to below it (so that
/// most balls hit), as a segment, a parabola or a rational cubic; or a
/// segment passing above it (kind 3: most miss, some graze).
fn random_path(rng: &mut ChaCha8Rng, kind: usize) -> RefCurve {
    let mut p = |z: f64| [rng.gen_range(-0.3..1.3), rng.gen_range(-0.3..1.3), z + rng.gen_range(-0.3..0.3)];
    match kind {
        0 => RefCurve { pts: vec![p(1.2), p(-1.2)], w: vec![1.0, 1.0] },
        1 => RefCurve { pts: vec![p(1.2), p(1.0), p(-1.2)], w: vec![1.0, 1.0, 1.0] },
        3 => RefCurve { pts: vec![p(1.0), p(0.8)], w: vec![1.0, 1.0] },
        _ => {
            let pts = vec![p(1.2), p(0.4), p(-0.4), p(-1.2)];
            let w = (0..4).map(|_| rng.gen_range(0.5f64.ln()..2.0f64.ln()).exp()).collect();
            RefCurve { pts, w }
        }
    }
}

#[test]
fn first_contacts_with_random_rational_patches_match_dense_sampling() {
    let (hits, misses) = check_random_cases(20261213, 48, 0.2, &[0, 1, 2, 3]);
    // The paths are aimed through the patches: most hit, a few pass by.
    assert!(hits >= 24 && misses >= 4, "hits {hits}, misses {misses}");
}

/// Polynomial patches and paths, half of them passing above the patch: the
/// clearances of their misses come from the trivariate branch and bound.
#[test]
fn first_contacts_and_clearances_with_random_polynomial_patches_match_dense_sampling() {
    let (hits, misses) = check_random_cases(7, 36, 1.0, &[0, 1, 3, 3]);
    assert!(hits >= 12 && misses >= 8, "hits {hits}, misses {misses}");
}

/// Runs `count` random cases (patch weights log-uniform in [w, 1/w] for
/// w < 1, all 1 for w = 1; path kinds cycled from `kinds`) and checks each
/// against dense sampling (see the module doc): (hits, misses).
fn check_random_cases(seed: u64, count: usize, w: f64, kinds: &[usize]) -> (usize, usize) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut hits, mut misses) = (0, 0);
    for case in 0..count {
        let (m, n) = (1 + case % 3, 1 + (case / 3) % 3);
        let patch = random_patch(&mut rng, m, n, w.min(1.0 / w), w.max(1.0 / w));
        let path = random_path(&mut rng, kinds[case % kinds.len()]);
        let r = rng.gen_range(0.05..0.4);
        let (res, _) = first_contact(&path, r, &patch);
        let samples: Vec<(f64, f64)> = (0..=SAMPLES)
            .map(|k| {
                let s = k as f64 / SAMPLES as f64;
                (s, gap(&patch, &path.eval(s), r))
            })
            .collect();
        let first_penetration = samples.iter().find(|(_, g)| *g < -REF_ACCURACY).map(|(s, _)| *s);
        let what = format!("case {case}: degrees ({m}, {n}), r {r:.3}");
        match (&res.contact, &res.clearance) {
            (Some(c), _) => {
                hits += 1;
                let g = gap(&patch, &c.center, r);
                assert!(g.abs() <= REF_ACCURACY, "{what}: the gap at the reported contact s = {} is {g:e}", c.time);
                assert!(dist(&c.center, &path.eval(c.time)) <= 1e-9, "{what}: the center is not the path's");
                assert!((dist(&c.center, &c.at.point) - r).abs() <= 1e-7, "{what}: the place is not at the ball's radius");
                let (u, v) = (c.at.param[0], c.at.param[1]);
                assert!(dist(&patch.eval(u, v), &c.at.point) <= 1e-9, "{what}: the place is not the patch's at its (u, v)");
                assert_first(&samples, c.time, &what);
            }
            (None, Some((clearance, at))) => {
                misses += 1;
                assert!(first_penetration.is_none(), "{what}: a miss, but the ball penetrates at s = {first_penetration:?}");
                // The least sample, refined by golden sections between its
                // neighbours.
                let k = (0..samples.len()).min_by(|&i, &j| samples[i].1.total_cmp(&samples[j].1)).unwrap();
                let (mut lo, mut hi) = (samples[k.saturating_sub(1)].0, samples[(k + 1).min(SAMPLES)].0);
                let g_at = |s: f64| gap(&patch, &path.eval(s), r);
                let phi = 0.5 * (5f64.sqrt() - 1.0);
                for _ in 0..60 {
                    let (a, b) = (hi - phi * (hi - lo), lo + phi * (hi - lo));
                    if g_at(a) <= g_at(b) {
                        hi = b;
                    } else {
                        lo = a;
                    }
                }
                let sampled = g_at(0.5 * (lo + hi)).min(samples[k].1);
                assert!((clearance - sampled).abs() <= REF_ACCURACY, "{what}: clearance {clearance} vs the sampled minimum {sampled}");
                let g = gap(&patch, &at.center, r);
                assert!((g - clearance).abs() <= REF_ACCURACY, "{what}: the clearance is not the gap at its place ({g} vs {clearance})");
            }
            _ => panic!("{what}: neither a hit nor a clearance"),
        }
    }
    (hits, misses)
}

/// The flat bicubic patch z = 0 over [0, 1]², control points spaced
/// unevenly in u (an exact but non-uniform parametrization).
fn flat_patch() -> RefPatch {
    let xs = [0.0, 0.15, 0.6, 1.0];
    RefPatch::polynomial((0..4).map(|i| (0..4).map(|j| [xs[i], j as f64 / 3.0, 0.0]).collect()).collect())
}

fn segment(a: V3, b: V3) -> RefCurve {
    RefCurve { pts: vec![a, b], w: vec![1.0, 1.0] }
}

/// Closed forms where the contact lies on the patch's edge, at its corner,
/// on its face from below, and at the path's start (the ball starts
/// inside): the cases where the end game fixes a coordinate, or the first
/// cell is already a contact.
#[test]
fn edge_corner_face_and_start_contacts_match_closed_forms() {
    let patch = flat_patch();
    let r = 0.2;
    // Along x at z = 0 toward the edge x = 0: touches when the center is at
    // x = -r, s = (1 - r) / 1.5.
    let edge = first_contact(&segment([-1.0, 0.5, 0.0], [0.5, 0.5, 0.0]), r, &patch).0;
    let c = edge.contact.expect("edge hit");
    assert!((c.time - (1.0 - r) / 1.5).abs() <= 1e-8, "edge: s = {}", c.time);
    assert!(dist(&c.at.point, &[0.0, 0.5, 0.0]) <= 1e-6, "edge: at {:?}", c.at.point);
    // Along the diagonal at z = 0 toward the corner: touches when
    // |(x, x)| = r, x = -r/√2, s = (1 - r/√2) / 1.5.
    let corner = first_contact(&segment([-1.0, -1.0, 0.0], [0.5, 0.5, 0.0]), r, &patch).0;
    let c = corner.contact.expect("corner hit");
    assert!((c.time - (1.0 - r / 2f64.sqrt()) / 1.5).abs() <= 1e-8, "corner: s = {}", c.time);
    assert!(norm(&c.at.point) <= 1e-6, "corner: at {:?}", c.at.point);
    // Up from below through the face: touches at z = -r.
    let below = first_contact(&segment([0.3, 0.6, -1.0], [0.5, 0.4, 1.0]), r, &patch).0;
    let c = below.contact.expect("face hit");
    assert!((c.time - (1.0 - r) / 2.0).abs() <= 1e-8, "below: s = {}", c.time);
    assert!((c.center[2] + r).abs() <= 1e-8);
    // Starting inside (center 0.05 above the face, radius 0.2): s = 0.
    let inside = first_contact(&segment([0.3, 0.4, 0.05], [0.6, 0.5, 1.0]), r, &patch).0;
    let c = inside.contact.expect("a hit at the start");
    assert_eq!(c.time, 0.0, "inside: s = {}", c.time);
    assert!((c.at.point[2]).abs() <= 1e-12 && dist(&c.center, &c.at.point) <= r);
}

/// A model of nine bicubic patches (a height field over [0, 3]²), the
/// patches sharing edges: the cells of several patches wait in one queue,
/// and a contact or a clearance may lie on a seam.
#[test]
fn first_contacts_with_a_many_patch_model_match_dense_sampling() {
    let patches = height_field(3);
    let surface = Shape::Surface(kernel_surface(&patches));
    let gap = |x: &V3, r: f64| {
        patches.iter().map(|p| dense_min(2, 12, 2, &|uv: &[f64]| sub(&p.eval(uv[0], uv[1]), x)).1).fold(f64::INFINITY, f64::min) - r
    };
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let (mut hits, mut misses) = (0, 0);
    for case in 0..15 {
        let a = [rng.gen_range(0.2..2.8), rng.gen_range(0.2..2.8), rng.gen_range(0.6..1.0)];
        let low = if case % 3 == 0 { rng.gen_range(0.4..0.7) } else { -0.6 };
        let b = [rng.gen_range(0.2..2.8), rng.gen_range(0.2..2.8), low];
        let mid = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), a[2] + 0.3];
        let path = if case % 2 == 0 { segment(a, b) } else { RefCurve { pts: vec![a, mid, b], w: vec![1.0; 3] } };
        let r = rng.gen_range(0.1..0.25);
        let mut stats = QueryStats::default();
        let swept = Shape::SweptSphere(SweptSphere { radius: r, path: path.kernel() });
        let res = match run(Op::FirstContact, &swept, &surface, &QueryOptions::with_tolerance(TOL), &mut stats) {
            Ok(Answer::FirstContact(res)) => res,
            other => panic!("case {case}: {other:?}"),
        };
        let n = SAMPLES / 2;
        let samples: Vec<(f64, f64)> = (0..=n)
            .map(|k| {
                let s = k as f64 / n as f64;
                (s, gap(&path.eval(s), r))
            })
            .collect();
        let first_penetration = samples.iter().find(|(_, g)| *g < -REF_ACCURACY).map(|(s, _)| *s);
        match (&res.contact, &res.clearance) {
            (Some(c), _) => {
                hits += 1;
                let g = gap(&c.center, r);
                assert!(g.abs() <= REF_ACCURACY, "case {case}: the gap at the contact s = {} is {g:e}", c.time);
                assert!(dist(&surface_point(&patches, &c.at.param), &c.at.point) <= 1e-9, "case {case}: the place is not the model's");
                assert_first(&samples, c.time, &format!("case {case}"));
            }
            (None, Some((clearance, at))) => {
                misses += 1;
                assert!(first_penetration.is_none(), "case {case}: a miss, but the ball penetrates at {first_penetration:?}");
                let sampled = samples.iter().map(|(_, g)| *g).fold(f64::INFINITY, f64::min);
                assert!(*clearance <= sampled + REF_ACCURACY, "case {case}: clearance {clearance} above the sampled {sampled}");
                assert!((gap(&at.center, r) - clearance).abs() <= REF_ACCURACY, "case {case}: the clearance is not the gap at its place");
            }
            _ => panic!("case {case}: neither a hit nor a clearance"),
        }
    }
    assert!(hits >= 6 && misses >= 2, "hits {hits}, misses {misses}");
}
