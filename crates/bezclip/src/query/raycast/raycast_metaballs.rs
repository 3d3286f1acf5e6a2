//! A ray against metaballs (Nishita and Nakamae 1994).
//!
//! Along the ray P(t) = O + tD (unit D), ball i (center c, radius R) has
//! s_i(t) = |P(t) - c|² / R², a quadratic, and its support s_i <= 1 is the
//! interval \[t* - h, t* + h\] (t* = D·(c - O), h² = R² - |c - O|² + t*²;
//! closed form). The ends of all supports, clipped to t >= 0, cut the ray
//! into spans on which the set of active balls is fixed. On a span
//! \[a, b\], with τ ∈ \[0, 1\] and t = a + τ(b - a),
//!
//! ```text
//! s_i(τ) = Σ_c ((P(a) - c)_c / R + τ (b - a) D_c / R)²     (toolkit dot: degree 2)
//! F(τ) - T = Σ_{i active} q_i f(s_i(τ)) - T                (degree 6)
//! ```
//!
//! with f the cubic profile of FORMAT.md, f = B₀³ + (5/27)·B₁³ =
//! (1 - s)²·(1 - 4s/9), composed with s_i as two toolkit products of
//! quadratics ([`profile_along`]; the same polynomial as the toolkit's
//! `compose`, at a sixth of its work): one degree-6 Bernstein polynomial per
//! span, the overlaps added. Its zeros are found by the clipping
//! solver (a touching is one zero with `tangent: true`); a first-hit query
//! stops at the first span with a zero. A span whose positive strengths add
//! up to less than T holds no zero and is skipped.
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
use crate::bernstein::{dot, Bernstein};
use crate::clip::{find_roots, RootOptions};
use crate::math;
use crate::query::touches::touches_curve_metaballs::{field_derivatives, first_order_gap, FIELD_SLOPE_BOUND};
use crate::query::{Place, QueryError, QueryOptions, QueryStats};
use crate::shape::Metaballs;

/// The support interval \[t0, t1\] of every ball along the ray (t1 >= 0),
/// as (t0, t1, ball index).
fn supports(ray: &UnitRay, mb: &Metaballs) -> Vec<(f64, f64, usize)> {
    let mut out = Vec::with_capacity(mb.balls.len());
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
        out.push((tc - h, tc + h, i));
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
    let mut cuts: Vec<f64> = Vec::with_capacity(2 * sup.len());
    for &(t0, t1, _) in &sup {
        cuts.push(t0.max(0.0));
        cuts.push(t1);
    }
    cuts.sort_by(|a, b| a.total_cmp(b));
    cuts.dedup();
    stats.subdivisions += cuts.len().saturating_sub(2) as u64;
    let threshold = mb.threshold;
    let mut hits: Vec<RayHit> = Vec::new();
    for w in cuts.windows(2) {
        let (a, b) = (w[0], w[1]);
        if b <= a {
            continue;
        }
        let mid = 0.5 * (a + b);
        let active = sup.iter().filter(|s| s.0 <= mid && mid <= s.1).map(|s| s.2);
        let mut g = Bernstein::constant(-threshold, 6);
        let mut slope = 0.0;
        let mut positive = 0.0;
        for i in active {
            let ball = &mb.balls[i];
            let p0 = math::sub(&ray.at(a), &ball.center);
            let p1 = math::sub(&ray.at(b), &ball.center);
            let r = ball.radius;
            let lin: [Bernstein; 3] = std::array::from_fn(|c| Bernstein::new(&[p0[c] / r, p1[c] / r]));
            let s = dot(&lin, &lin);
            g = g.add_scaled(&profile_along(&s), ball.strength);
            slope += ball.strength.abs() * FIELD_SLOPE_BOUND / r;
            positive += ball.strength.max(0.0);
        }
        if threshold > 0.0 && positive < threshold {
            continue; // F <= Σ q⁺ < T on the whole span.
        }
        let width = b - a;
        let roots = find_roots(&g, &RootOptions::new(tol / width, tol * slope), stats)?;
        let before = hits.len();
        for r in &roots.roots {
            hits.push(metaball_hit(ray, mb, a + r.t * width, r.tangent));
        }
        for iv in &roots.zero_intervals {
            hits.push(metaball_hit(ray, mb, a + iv[0] * width, true));
        }
        let kept: Vec<RayHit> =
            hits.drain(before..).filter(|h| h.at.tangent != Some(true) || first_order_gap(mb, &h.at.point) <= tol).collect();
        hits.extend(kept);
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

/// f(s(τ)) for FORMAT.md's profile f(s) = (1 - s)²·(1 - 4s/9) and a
/// quadratic s: two toolkit products (degree 6).
pub fn profile_along(s: &Bernstein) -> Bernstein {
    let one_minus = s.scale(-1.0).shift(1.0);
    let tail = s.scale(-4.0 / 9.0).shift(1.0);
    one_minus.square().mul(&tail)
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
    fn the_factored_profile_is_the_composition() {
        let s = Bernstein::new(&[0.9, -0.3, 0.6]);
        let a = profile_along(&s);
        let b = compose(&field_profile(), &s);
        assert_eq!(a.degree(), b.degree());
        for (x, y) in a.coeffs().iter().zip(b.coeffs()) {
            assert!((x - y).abs() < 1e-15, "{x} {y}");
        }
    }
}
