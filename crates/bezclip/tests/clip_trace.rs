//! The step-by-step replay of Bézier clipping (clip::trace) against closed
//! forms: roots of a product of known linear factors, and a circle crossed
//! by a line-like conic.

use bezclip::bernstein::Bernstein;
use bezclip::clip::trace::{trace_curve_sphere, trace_roots, TraceAction};
use bezclip::curve::{Curve, RationalBezierCurve};
use bezclip::shape::Sphere;

/// (t - r0)(t - r1)... in Bernstein form: t - r is the line with coefficients [-r, 1 - r].
fn with_roots(roots: &[f64]) -> Bernstein {
    roots.iter().fold(Bernstein::constant(1.0, 0), |p, &r| p.mul(&Bernstein::new(&[-r, 1.0 - r])))
}

#[test]
fn roots_of_known_factors_and_every_step_is_recorded() {
    let roots = [0.15, 0.5, 0.8, 0.81];
    let p = with_roots(&roots);
    let tr = trace_roots(&p, 1e-14, 1e-12, 10_000);
    assert!(!tr.truncated);
    assert_eq!(tr.roots.len(), roots.len(), "{:?}", tr.roots);
    for (got, want) in tr.roots.iter().zip(roots) {
        assert!((got - want).abs() < 1e-10, "{got} vs {want}");
    }
    assert_eq!(tr.steps[0].coeffs, p.coeffs());
    let clips = tr.steps.iter().filter(|s| matches!(s.action, TraceAction::Clip { .. })).count();
    assert!(clips >= roots.len(), "{clips} clips");
    for s in &tr.steps {
        assert!(0.0 <= s.t0 && s.t0 <= s.t1 && s.t1 <= 1.0);
        match s.action {
            TraceAction::Clip { t0, t1 } => {
                assert!(s.t0 <= t0 && t0 <= t1 && t1 <= s.t1);
                // Nothing clipped away held a root.
                for r in roots {
                    assert!(!(s.t0 < r && r < t0 || t1 < r && r < s.t1), "clip [{t0}, {t1}] of [{}, {}] lost {r}", s.t0, s.t1);
                }
            }
            TraceAction::Discard => {
                for r in roots {
                    assert!(!(s.t0 < r && r < s.t1), "discarded a root {r}");
                }
            }
            TraceAction::Split { at } => assert!(s.t0 < at && at < s.t1),
            TraceAction::Root { t } => assert!(roots.iter().any(|r| (r - t).abs() < 1e-10)),
        }
    }
}

#[test]
fn no_roots_is_one_discard() {
    let p = Bernstein::new(&[1.0, 0.3, 0.2, 2.0]);
    let tr = trace_roots(&p, 1e-12, 1e-12, 100);
    assert!(tr.roots.is_empty());
    assert_eq!(tr.steps.len(), 1);
    assert_eq!(tr.steps[0].action, TraceAction::Discard);
}

#[test]
fn the_step_cap_truncates() {
    let p = with_roots(&[0.2, 0.6]);
    let tr = trace_roots(&p, 1e-14, 1e-13, 3);
    assert_eq!(tr.steps.len(), 3);
    assert!(tr.truncated);
}

#[test]
fn a_segment_through_a_circle() {
    // The straight quadratic from (-2, 0.5) to (2, 0.5) (middle point on the chord, uniform speed)
    // meets the unit circle where x = ±sqrt(1 - 0.25), i.e. t = (2 ± sqrt(0.75)) / 4.
    let pts = [[-2.0, 0.5, 0.0], [0.0, 0.5, 0.0], [2.0, 0.5, 0.0]];
    let curve = Curve::from_bezier(RationalBezierCurve::new(&pts, None, 2));
    let sphere = Sphere { center: [0.0, 0.0, 0.0], radius: 1.0 };
    let traces = trace_curve_sphere(&curve, &sphere, 1e-10, 10_000);
    assert_eq!(traces.len(), 1);
    let want = [(2.0 - 0.75f64.sqrt()) / 4.0, (2.0 + 0.75f64.sqrt()) / 4.0];
    assert_eq!(traces[0].roots.len(), 2, "{:?}", traces[0].roots);
    for (got, w) in traces[0].roots.iter().zip(want) {
        assert!((got - w).abs() < 1e-9, "{got} vs {w}");
    }
}

#[test]
fn a_wide_band_keeps_one_root_per_crossing() {
    // The band holds ~1e-7 of t around each root while pieces shrink to 1e-14: many
    // narrow root pieces, one root each.
    let p = with_roots(&[0.3, 0.7]);
    let tr = trace_roots(&p, 1e-8, 1e-14, 100_000);
    assert!(!tr.truncated);
    assert_eq!(tr.roots.len(), 2, "{:?}", tr.roots);
    assert!((tr.roots[0] - 0.3).abs() < 1e-6 && (tr.roots[1] - 0.7).abs() < 1e-6, "{:?}", tr.roots);
}
