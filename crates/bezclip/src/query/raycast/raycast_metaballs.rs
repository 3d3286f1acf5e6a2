//! A ray against metaballs (Nishita and Nakamae 1994).
//!
//! Along the ray P(t) = O + tD (unit D), ball i (center c, radius R) has
//! s_i(t) = |P(t) - c|² / R², a quadratic, and its support s_i <= 1 is the
//! interval \[t* - h, t* + h\] (t* = D·(c - O), h² = R² - |c - O|² + t*²;
//! closed form). On its support, with τ ∈ \[0, 1\] and t = t0 + τ (t1 - t0),
//!
//! ```text
//! s_i(τ) = γ + (1 - γ)(2τ - 1)²,  γ = p²/R²   (p: the ray's distance from c)
//! q_i f(s_i(τ))                              (degree 6)
//! ```
//!
//! with f the cubic profile of FORMAT.md, f = B₀³ + (5/27)·B₁³ =
//! (1 - s)²·(1 - 4s/9): one degree-6 term per ball and ray, a combination
//! of two fixed polynomials (`ball_term`; the same polynomial as the
//! toolkit's `compose` of f with s_i). The ends of all supports, clipped to t >= 0, cut the ray
//! into spans on which the set of active balls is fixed; on a span the
//! field minus the threshold, F - T = Σ_active q_i f(s_i) - T, is the sum
//! of the active terms restricted to it (toolkit restriction): one
//! degree-6 Bernstein polynomial per span. Its zeros are found by the
//! clipping solver (a touching is one zero with `tangent: true`); a
//! first-hit query stops at the first span with a zero. A span whose
//! positive strengths add up to less than T holds no zero and is skipped.
//!
//! # Tolerances
//! Near the iso-surface |F - T| ≈ |∇F|·gap with |∇F| <= Γ = Σ_active
//! |q_i|·1.6/R_i, so the value tolerance is tol·Γ and the parameter
//! tolerance tol/(b - a); a touching is kept only when the first-order gap
//! |F - T|/|∇F| at its point is within tol. Zeros found at a cut from both
//! sides are one hit (the field is C¹ there: f(1) = f'(1) = 0).
//!
//! Reference: T. Nishita, E. Nakamae, "A method for displaying metaballs by
//! using Bézier clipping", Computer Graphics Forum 13(3), 1994,
//! doi:10.1111/1467-8659.1330271.

use super::{finish_hits, RayHit, UnitRay};
use crate::bernstein::{restrict_in_place, Bernstein};
use crate::clip::{find_roots, RootOptions};
use crate::math;
use crate::query::touches::touches_curve_metaballs::{field_derivatives, first_order_gap, FIELD_SLOPE_BOUND};
use crate::query::{Place, QueryError, QueryOptions, QueryStats};
use crate::shape::{Ball, Metaballs};
use smallvec::SmallVec;

/// The support interval \[t0, t1\] of every ball along the ray (t1 >= 0),
/// as (t0, t1, ball index, distance of the ray from the center).
fn supports(ray: &UnitRay, mb: &Metaballs) -> SmallVec<[(f64, f64, usize, f64); 8]> {
    let mut out = SmallVec::new();
    for (i, b) in mb.balls.iter().enumerate() {
        let w = math::sub(&b.center, &ray.origin);
        let tc = math::dot(&w, &ray.direction);
        let foot = math::add_scaled(&w, &ray.direction, -tc);
        let p = math::norm(&foot);
        if p >= b.radius {
            continue;
        }
        let h = ((b.radius - p) * (b.radius + p)).sqrt();
        if tc + h < 0.0 {
            continue;
        }
        out.push((tc - h, tc + h, i, p));
    }
    out
}

/// Every zero of F - T along the ray (first only unless `all`), sorted.
pub fn raycast_metaballs_hits(
    ray: &UnitRay,
    mb: &Metaballs,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<Vec<RayHit>, QueryError> {
    let tol = opts.tolerance;
    let sup = supports(ray, mb);
    let mut cuts: SmallVec<[f64; 16]> = SmallVec::new();
    for &(t0, t1, _, _) in &sup {
        cuts.push(t0.max(0.0));
        cuts.push(t1);
    }
    cuts.sort_by(|a, b| a.total_cmp(b));
    cuts.dedup();
    stats.subdivisions += cuts.len().saturating_sub(2) as u64;
    let threshold = mb.threshold;
    // Each ball's term q f(s(τ)) on its whole support, once per ray; a span
    // takes the restriction of each active term.
    let terms: SmallVec<[Bernstein; 8]> = sup.iter().map(|&(_, _, i, p)| ball_term(&mb.balls[i], p)).collect();
    let mut hits: Vec<RayHit> = Vec::new();
    for w in cuts.windows(2) {
        let (a, b) = (w[0], w[1]);
        if b <= a {
            continue;
        }
        let mid = 0.5 * (a + b);
        let active: SmallVec<[usize; 16]> = (0..sup.len()).filter(|&k| sup[k].0 <= mid && mid <= sup[k].1).collect();
        let positive: f64 = active.iter().map(|&k| mb.balls[sup[k].2].strength.max(0.0)).sum();
        if threshold > 0.0 && positive < threshold {
            continue; // F <= Σ q⁺ < T on the whole span.
        }
        let mut g = Bernstein::constant(-threshold, 6);
        let mut slope = 0.0;
        for &k in &active {
            let (t0, t1, i, _) = sup[k];
            let ball = &mb.balls[i];
            let mut span = [0.0; 7];
            span.copy_from_slice(terms[k].coeffs());
            let width = t1 - t0;
            restrict_in_place(&mut span, ((a - t0) / width).clamp(0.0, 1.0), ((b - t0) / width).clamp(0.0, 1.0));
            g.coeffs_mut().iter_mut().zip(&span).for_each(|(x, y)| *x += y);
            slope += ball.strength.abs() * FIELD_SLOPE_BOUND / ball.radius;
        }
        let width = b - a;
        let roots = find_roots(&g, &RootOptions::new(tol / width, tol * slope), stats)?;
        let before = hits.len();
        let found = roots.roots.iter().map(|r| (r.t, r.tangent)).chain(roots.zero_intervals.iter().map(|iv| (iv[0], true)));
        for (t, tangent) in found {
            let point = ray.at(a + t * width);
            // A touching counts only within tol of the iso-surface.
            if !tangent || first_order_gap(mb, &point) <= tol {
                hits.push(metaball_hit(ray, mb, a + t * width, tangent));
            }
        }
        if !opts.all_hits && hits.len() > before {
            break;
        }
    }
    let mut hits = finish_hits(hits, tol);
    if !opts.all_hits {
        hits.truncate(1);
    }
    Ok(hits)
}

/// q f(s(τ)) of one ball along the ray on its support \[t0, t1\]
/// (t = t0 + τ (t1 - t0)), with p the ray's distance from the center. The
/// support is symmetric about the foot of the center, so
/// s(τ) = γ + (1 - γ)(2τ - 1)² with γ = p²/R², and with ω = 4τ(1 - τ)
/// (Bernstein coefficients 0, 2, 0), 1 - s = (1 - γ) ω and
/// 1 - 4s/9 = 5/9 + (4/9)(1 - γ) ω. Hence
///
/// ```text
/// q f(s) = q (1 - γ)² ((5/9) ω² + (4/9)(1 - γ) ω³)
/// ```
///
/// a combination of the two fixed degree-6 polynomials ω² and ω³
/// ([`support_powers`]): the same polynomial as the toolkit's `compose` of
/// f with the quadratic s (Bernstein coefficients 1, 2γ - 1, 1), for 14
/// multiply-adds a ball.
fn ball_term(ball: &Ball, p: f64) -> Bernstein {
    let [w2, w3] = support_powers();
    let g = 1.0 - (p / ball.radius).powi(2);
    let (a, b) = (ball.strength * g * g * 5.0 / 9.0, ball.strength * g * g * g * 4.0 / 9.0);
    Bernstein::new(&std::array::from_fn::<f64, 7, _>(|k| a * w2.coeffs()[k] + b * w3.coeffs()[k]))
}

/// ω² (elevated to degree 6) and ω³ for ω = 4τ(1 - τ): toolkit products,
/// formed once.
fn support_powers() -> &'static [Bernstein; 2] {
    static POWERS: std::sync::OnceLock<[Bernstein; 2]> = std::sync::OnceLock::new();
    POWERS.get_or_init(|| {
        let omega = Bernstein::new(&[0.0, 2.0, 0.0]);
        let w2 = omega.square();
        [w2.elevate_to(6), w2.mul(&omega)]
    })
}

/// The hit at distance t; the normal is -∇F/|∇F| (outward from the solid).
fn metaball_hit(ray: &UnitRay, mb: &Metaballs, t: f64, tangent: bool) -> RayHit {
    let point = ray.at(t);
    let (_, g, _) = field_derivatives(mb, &point);
    let len = math::norm(&g);
    let normal = if len > 0.0 { math::scale(&g, -1.0 / len) } else { [0.0; 3] };
    let mut at = Place::at(point);
    at.tangent = Some(tangent);
    RayHit { distance: t, at, normal }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bernstein::compose::compose;
    use crate::query::touches::touches_curve_metaballs::field_profile;

    #[test]
    fn a_ball_term_is_the_field_of_the_ball_along_its_support() {
        let ray = UnitRay { origin: [-3.0, 0.2, 0.1], direction: math::normalize(&[1.0, 0.1, -0.05]) };
        let ball = Ball { center: [0.3, 0.4, -0.2], radius: 1.3, strength: 0.8 };
        let mb = Metaballs { balls: vec![ball], threshold: 0.5 };
        let &(t0, t1, _, p) = &supports(&ray, &mb)[0];
        let term = ball_term(&ball, p);
        let gamma = (p / ball.radius).powi(2);
        let composed = compose(&field_profile(), &Bernstein::new(&[1.0, 2.0 * gamma - 1.0, 1.0])).scale(ball.strength);
        assert_eq!(composed.degree(), 6);
        for (x, y) in term.coeffs().iter().zip(composed.coeffs()) {
            assert!((x - y).abs() < 1e-15, "{x} {y}");
        }
        for k in 0..=10 {
            let tau = k as f64 / 10.0;
            let x = ray.at(t0 + tau * (t1 - t0));
            let s = math::dist(&x, &ball.center).powi(2) / (ball.radius * ball.radius);
            let direct = ball.strength * (1.0 - s).powi(2) * (1.0 - 4.0 * s / 9.0);
            assert!((term.eval(tau) - direct).abs() < 1e-13, "{tau}: {} vs {direct}", term.eval(tau));
        }
    }
}
