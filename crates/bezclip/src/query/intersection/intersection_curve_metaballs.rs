//! Where a curve crosses the iso-surface F = T of metaballs, and the
//! parameter intervals inside the solid F >= T (section 5 of the paper).
//!
//! # The function along a piece
//!
//! On a Bézier piece P = X/W, ball i has s_i(t) = A_i(t) / (R_i² W(t)²) with
//! A_i = Σ_c (X_c - c_{i,c} W)², and its support numerator
//! N_i = A_i - R_i² W² (the sphere test of equation 9 with radius R_i) is
//! negative exactly where s_i < 1.
//!
//! 1. **Support intervals.** The zeros of every N_i (clipping solver; the
//!    sign test skips balls that never or always reach) cut the piece into
//!    elementary intervals; on each, the set of active balls (N_i < 0) is
//!    fixed. Each interior cut counts as one subdivision.
//! 2. **One polynomial per elementary interval.** On \[a, b\], with the
//!    restrictions (toolkit [`Bernstein::restrict`]) of N_i and W² to it,
//!
//!    ```text
//!    W⁶ (F - T) = Σ_{i active} q_i f[A_i/R_i², -N_i/R_i²] - T (W²)³,
//!    ```
//!
//!    where f[u, v] = Σ_k d_k C(3,k) u^k v^(3-k) is the homogeneous
//!    composition [`compose_homogeneous`] (u + v = W², so
//!    f[u, v] = W⁶ f(s_i)). This is ONE Bernstein polynomial of degree 6n
//!    (the paper's degree-6 function of equation 17 for a line); W⁶ > 0, so
//!    its zeros are the crossings. They are found by the clipping solver
//!    (a touching is one zero with `tangent: true`).
//! 3. **Merging.** A zero found at a cut from both sides is one zero; a
//!    zero at a piece joint is one zero.
//!
//! # Tolerances
//!
//! Parameters are located to tol / (speed bound of the piece), so points
//! are within tol. Near the iso-surface |F - T| ≈ |∇F| · gap and
//! |∇F| <= Γ = Σ_active |q_i| · 1.6 / R_i, so the solver's value tolerance
//! is tol · Γ · min W⁶; a touching it reports is kept only when the
//! first-order gap |F - T| / |∇F| at the point is within tol (nothing
//! reported lies farther than tol from the surface).
//!
//! A lone ball of strength q gives exactly the sphere of radius
//! R sqrt(s*(T/q)) (R/2 for q = 1, T = 1/2): f(s_i) = T is a polynomial
//! identity in s_i, so the zeros are those of |P - c|² - R² s*.

use crate::bernstein::compose::compose_homogeneous;
use crate::bernstein::Bernstein;
use crate::clip::{find_roots_with_envelope, RootOptions};
use crate::curve::{Curve, RationalBezierCurve};
use crate::query::curve_roots::CurveZero;
use crate::query::intersection::intersection_curve_sphere::assemble_crossings;
use crate::query::touches::touches_curve_metaballs::{
    field_profile, first_order_gap, piece_may_meet, positive_strength, PieceBalls, FIELD_SLOPE_BOUND,
};
use crate::query::touches::touches_curve_sphere::sphere_test_envelope;
use crate::query::{IntersectResult, QueryError, QueryOptions, QueryStats};
use crate::shape::Metaballs;
use crate::shape::Sphere;

/// A zero in one piece's local parameter.
#[derive(Clone, Copy, Debug)]
struct LocalZero {
    s: f64,
    tangent: bool,
}

/// The zeros of F - T along the curve (curve parameters) and the stretches
/// where F = T within tolerance, by support intervals and one composed
/// polynomial per elementary interval (module docs).
pub(crate) fn metaball_zeros(
    curve: &Curve,
    mb: &Metaballs,
    tol: f64,
    stats: &mut QueryStats,
) -> Result<(Vec<CurveZero>, Vec<[f64; 2]>), QueryError> {
    let mut zeros: Vec<CurveZero> = Vec::new();
    let mut stretches: Vec<[f64; 2]> = Vec::new();
    let f = field_profile();
    for (pi, cp) in curve.pieces.iter().enumerate() {
        let piece = &cp.bezier;
        let pb = PieceBalls::new(piece, mb);
        if !piece_may_meet(piece, &pb, mb, tol) {
            continue;
        }
        let ptol = piece.param_tolerance(tol);
        let (local, local_stretches) = piece_zeros(piece, &pb, mb, &f, tol, ptol, stats)?;
        let width = cp.t1 - cp.t0;
        for z in local {
            let t = cp.to_curve_param(z.s);
            let joint = zeros.last().is_some_and(|l| l.piece + 1 == pi && z.s <= ptol && (l.t - t).abs() <= width * 2.0 * ptol);
            if joint {
                let last = zeros.last_mut().unwrap();
                last.tangent &= z.tangent;
                continue;
            }
            zeros.push(CurveZero { t, piece: pi, s: z.s, tangent: z.tangent });
        }
        for iv in local_stretches {
            let (t0, t1) = (cp.to_curve_param(iv[0]), cp.to_curve_param(iv[1]));
            match stretches.last_mut() {
                Some(last) if (last[1] - t0).abs() <= width * 2.0 * ptol => last[1] = t1,
                _ => stretches.push([t0, t1]),
            }
        }
    }
    Ok((zeros, stretches))
}

/// The zeros of F - T on one piece (local parameter), see the module docs.
fn piece_zeros(
    piece: &RationalBezierCurve,
    pb: &PieceBalls,
    mb: &Metaballs,
    f: &Bernstein,
    tol: f64,
    ptol: f64,
    stats: &mut QueryStats,
) -> Result<(Vec<LocalZero>, Vec<[f64; 2]>), QueryError> {
    // 1. Support intervals: cut at every zero of every N_i.
    let mut cuts: Vec<f64> = vec![0.0, 1.0];
    let mut candidates: Vec<usize> = Vec::new();
    for (i, n) in pb.support.iter().enumerate() {
        let (lo, hi) = n.bounds();
        if lo > 0.0 {
            continue;
        }
        candidates.push(i);
        if hi < 0.0 {
            continue;
        }
        let support = Sphere { center: mb.balls[i].center, radius: mb.balls[i].radius };
        let envelope = sphere_test_envelope(piece, &support, tol);
        let roots = find_roots_with_envelope(n, &envelope.elevate_to(n.degree()), &RootOptions::new(ptol, 0.0), stats)?;
        cuts.extend(roots.roots.iter().map(|z| z.t));
        for iv in roots.zero_intervals {
            cuts.push(iv[0]);
            cuts.push(iv[1]);
        }
    }
    cuts.sort_by(|a, b| a.total_cmp(b));
    cuts.dedup_by(|a, b| *a - *b <= f64::EPSILON);
    stats.subdivisions += cuts.len().saturating_sub(2) as u64;

    // 2. One composed polynomial per elementary interval.
    let t = mb.threshold;
    let mut zeros: Vec<LocalZero> = Vec::new();
    let mut stretches: Vec<[f64; 2]> = Vec::new();
    for w in cuts.windows(2) {
        let (a, b) = (w[0], w[1]);
        if b <= a {
            continue;
        }
        let mid = 0.5 * (a + b);
        let active: Vec<usize> = candidates.iter().copied().filter(|&i| pb.support[i].eval(mid) < 0.0).collect();
        if t > 0.0 && positive_strength(mb, active.iter().copied()) < t {
            continue; // F <= Σ q⁺ < T on the whole interval.
        }
        if active.is_empty() {
            continue; // F = 0 ≠ T (T <= 0 here: inside, no crossing).
        }
        let w2 = pb.w2.restrict(a, b);
        let w6 = w2.mul(&w2).mul(&w2);
        let mut g = w6.scale(-t);
        let mut slope = 0.0;
        for &i in &active {
            let ball = &mb.balls[i];
            let r2 = ball.radius * ball.radius;
            let n = pb.support[i].restrict(a, b);
            let v = n.scale(-1.0 / r2);
            let u = n.scale(1.0 / r2).add(&w2);
            g = g.add_scaled(&compose_homogeneous(f, &u, &v), ball.strength);
            slope += ball.strength.abs() * FIELD_SLOPE_BOUND / ball.radius;
        }
        // |F - T| <= slope·tol on the surface's tol-neighbourhood, times W⁶.
        let envelope = w6.scale(tol * slope).elevate_to(g.degree());
        let width = b - a;
        let roots = find_roots_with_envelope(&g, &envelope, &RootOptions::new(ptol / width, 0.0), stats)?;
        zeros.extend(roots.roots.iter().map(|r| LocalZero { s: a + r.t * width, tangent: r.tangent }));
        stretches.extend(roots.zero_intervals.iter().map(|iv| [a + iv[0] * width, a + iv[1] * width]));
    }

    // 3. Merge zeros found at a cut from both sides; keep touchings that are
    //    within tol of the surface.
    zeros.sort_by(|x, y| x.s.total_cmp(&y.s));
    let mut merged: Vec<LocalZero> = Vec::with_capacity(zeros.len());
    for z in zeros {
        match merged.last_mut() {
            Some(last) if z.s - last.s <= 2.0 * ptol => {
                if last.tangent && z.tangent {
                    // Both sides saw a touching at the cut: a crossing if F - T changes sign across it.
                    let h = (16.0 * ptol).min(0.25);
                    let side = |s: f64| mb.field(&piece.eval(s.clamp(0.0, 1.0))) - t;
                    let (l, r) = (side(last.s - h), side(z.s + h));
                    if last.s - h >= 0.0 && z.s + h <= 1.0 && l * r < 0.0 {
                        last.tangent = false;
                    }
                } else {
                    last.tangent = false;
                }
            }
            _ => merged.push(z),
        }
    }
    merged.retain(|z| !z.tangent || first_order_gap(mb, &piece.eval(z.s)) <= tol);
    stretches.sort_by(|x, y| x[0].total_cmp(&y[0]));
    let mut joined: Vec<[f64; 2]> = Vec::with_capacity(stretches.len());
    for s in stretches {
        match joined.last_mut() {
            Some(last) if s[0] <= last[1] + 2.0 * ptol => last[1] = last[1].max(s[1]),
            _ => joined.push(s),
        }
    }
    merged.retain(|z| !joined.iter().any(|s| z.s >= s[0] - 2.0 * ptol && z.s <= s[1] + 2.0 * ptol));
    Ok((merged, joined))
}

/// `intersect` of a curve with metaballs: the crossing and touching points
/// of the iso-surface F = T (sorted by parameter) and the intervals inside
/// the solid F >= T.
pub fn intersection_curve_metaballs(
    curve: &Curve,
    metaballs: &Metaballs,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<IntersectResult, QueryError> {
    let (zeros, stretches) = metaball_zeros(curve, metaballs, opts.tolerance, stats)?;
    let inside_at = |t: f64| metaballs.field(&curve.eval(t)) >= metaballs.threshold;
    Ok(assemble_crossings(curve, &zeros, &stretches, inside_at))
}
