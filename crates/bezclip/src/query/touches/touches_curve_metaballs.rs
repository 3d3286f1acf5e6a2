//! The quick test for a curve and metaballs, and the field helpers shared by
//! the metaball kernels.
//!
//! # The field
//!
//! F(x) = Σ_i q_i f(s_i), s_i = |x - c_i|² / R_i², with the cubic Bernstein
//! polynomial f(s) = Σ_k d_k B_k³(s), d = (1, 5/27, 0, 0), for s <= 1 and 0
//! beyond; the solid is F >= T. In closed form
//! f(s) = (1 - s)² (1 - 4s/9): f(0) = 1, f(1) = f'(1) = 0, and f is strictly
//! decreasing on \[0, 1\] (f'(s) = -(1 - s)(22 - 12 s)/9). So each ball's
//! influence ends smoothly on its support sphere |x - c_i| = R_i.
//!
//! # Where the solid can be
//!
//! Let Q = Σ q_i⁺ over the balls that reach a region (q⁺ = max(q, 0): a
//! negative strength only lowers F). At a point of the solid
//! Σ q_i f(s_i) >= T; if every f(s_i) were below T/Q the sum would be below
//! T·Σ q_i⁺/Q <= T. Hence some ball has f(s_i) >= T/Q, i.e.
//! s_i <= s*(T/Q) with s* = f⁻¹ (f decreasing):
//!
//! ```text
//! solid ∩ region ⊆ ∪_i B(c_i, ρ_i),   ρ_i = R_i sqrt(s*(T/Q)).
//! ```
//!
//! For a lone ball (Q = q) this is exact: the solid is the ball of radius
//! R sqrt(s*(T/q)), R/2 for q = 1, T = 1/2 (f(1/4) = 1/2).
//!
//! # `touches`
//!
//! For each Bézier piece: the balls whose support sphere, grown by the
//! tolerance, may touch the piece are found by the sphere kernel's test
//! (control box, then the signs of the sphere test numerator N_e of
//! equation 9). If their positive strengths sum to less than T the field
//! stays below T on the piece; else the piece may meet the solid only if it
//! may touch one of the spheres B(c_i, ρ_i + tol) (same sphere test). False
//! is a proof that no point of the curve is within tol of the solid; the
//! control-box test is part of it, so it is at least as sharp as a box test.

use crate::bernstein::{Bernstein, Coeffs};
use crate::clip::{find_roots, RootOptions, SolveStats};
use crate::curve::{Curve, RationalBezierCurve};
use crate::math::{self, Vec3};
use crate::query::touches::touches_curve_sphere::sphere_test_numerator;
use crate::query::{QueryOptions, TouchesResult};
use crate::shape::{Metaballs, Sphere, METABALL_FIELD};

/// An upper bound of max_{s ∈ \[0,1\]} 2 |f'(s)| sqrt(s) (the true maximum is
/// about 1.5836, near s = 0.254): |∇(q f(s))| <= q · this / R.
pub(crate) const FIELD_SLOPE_BOUND: f64 = 1.6;

/// The field profile f as a cubic Bernstein polynomial in s = (r/R)².
pub(crate) fn field_profile() -> Bernstein {
    Bernstein::new(&METABALL_FIELD)
}

/// s* with f(s*) = y for y ∈ (0, 1] (f is strictly decreasing from 1 to 0 on
/// \[0, 1\]): the one zero of the cubic f - y, by the clipping solver. 0 for
/// y >= 1, 1 for y <= 0.
pub(crate) fn iso_level(y: f64) -> f64 {
    if y >= 1.0 {
        return 0.0;
    }
    if y <= 0.0 {
        return 1.0;
    }
    let p = field_profile().shift(-y);
    let roots = find_roots(&p, &RootOptions::new(1e-15, 0.0), &mut SolveStats::default()).ok();
    roots.and_then(|r| r.roots.first().map(|r| r.t)).unwrap_or(1.0).clamp(0.0, 1.0)
}

/// Sum of the positive strengths of the listed balls.
pub(crate) fn positive_strength(mb: &Metaballs, balls: impl Iterator<Item = usize>) -> f64 {
    balls.map(|i| mb.balls[i].strength.max(0.0)).sum()
}

/// (F(x), ∇F(x), ∇²F(x)) with the closed forms f' = -(1-s)(22-12s)/9,
/// f'' = (34 - 24 s)/9 (zero outside every support).
pub(crate) fn field_derivatives(mb: &Metaballs, x: &Vec3) -> (f64, Vec3, [[f64; 3]; 3]) {
    let mut value = 0.0;
    let mut grad = [0.0; 3];
    let mut hess = [[0.0; 3]; 3];
    for b in &mb.balls {
        let d = math::sub(x, &b.center);
        let r2 = b.radius * b.radius;
        let s = math::dot(&d, &d) / r2;
        if s >= 1.0 {
            continue;
        }
        let f = (1.0 - s) * (1.0 - s) * (1.0 - 4.0 * s / 9.0);
        let f1 = -(1.0 - s) * (22.0 - 12.0 * s) / 9.0;
        let f2 = (34.0 - 24.0 * s) / 9.0;
        value += b.strength * f;
        let g = 2.0 * b.strength * f1 / r2;
        let h = 4.0 * b.strength * f2 / (r2 * r2);
        for i in 0..3 {
            grad[i] += g * d[i];
            for j in 0..3 {
                hess[i][j] += h * d[i] * d[j] + if i == j { g } else { 0.0 };
            }
        }
    }
    (value, grad, hess)
}

/// First-order gap from x to the iso-surface F = T: |F - T| / |∇F|
/// (infinite where ∇F = 0 and F ≠ T).
pub(crate) fn first_order_gap(mb: &Metaballs, x: &Vec3) -> f64 {
    let (v, g, _) = field_derivatives(mb, x);
    let gn = math::norm(&g);
    let dv = (v - mb.threshold).abs();
    if dv == 0.0 {
        0.0
    } else if gn > 0.0 {
        dv / gn
    } else {
        f64::INFINITY
    }
}

/// One piece and the balls, as the metaball kernels see them: W² and each
/// ball's support numerator N_i = Σ_c (X_c - c_{i,c} W)² - R_i² W²
/// ([`sphere_test_numerator`]; s_i - 1 = N_i / (R_i² W²)).
pub(crate) struct PieceBalls {
    /// W(t)².
    pub w2: Bernstein,
    /// N_i for each ball.
    pub support: Vec<Bernstein>,
}

impl PieceBalls {
    /// W² and the support numerators of every ball on `piece`.
    pub fn new(piece: &RationalBezierCurve, mb: &Metaballs) -> Self {
        let w2 = piece.weight().square();
        let support = mb.balls.iter().map(|b| sphere_test_numerator(piece, &Sphere { center: b.center, radius: b.radius })).collect();
        Self { w2, support }
    }

    /// The sphere test numerator of ball i's center with radius rho:
    /// N_i + (R_i² - ρ²) W².
    pub fn sphere_numerator(&self, mb: &Metaballs, i: usize, rho: f64) -> Bernstein {
        let r = mb.balls[i].radius;
        self.support[i].add_scaled(&self.w2, r * r - rho * rho)
    }
}

/// Box test then sign test: may the piece meet the ball B(center, radius)?
fn may_touch_sphere(piece: &RationalBezierCurve, numerator: &Bernstein, center: &Vec3, radius: f64) -> bool {
    let (lo, hi) = piece.control_box();
    math::box_distance(&lo, &hi, center) <= radius && numerator.bounds().0 <= 0.0
}

/// The balls whose support sphere grown by `tol` may touch the piece.
pub(crate) fn reachable_balls(piece: &RationalBezierCurve, pb: &PieceBalls, mb: &Metaballs, tol: f64) -> Vec<usize> {
    (0..mb.balls.len())
        .filter(|&i| {
            let b = &mb.balls[i];
            let grown = b.radius + tol;
            may_touch_sphere(piece, &pb.sphere_numerator(mb, i, grown), &b.center, grown)
        })
        .collect()
}

/// False proves that no point of the piece is within `tol` of the solid
/// (see the module docs).
pub(crate) fn piece_may_meet(piece: &RationalBezierCurve, pb: &PieceBalls, mb: &Metaballs, tol: f64) -> bool {
    let t = mb.threshold;
    if t <= 0.0 {
        // F = 0 >= T away from every ball: the solid is unbounded.
        return true;
    }
    let reach = reachable_balls(piece, pb, mb, tol);
    let q = positive_strength(mb, reach.iter().copied());
    if q < t {
        return false;
    }
    let s_star = iso_level(t / q);
    // A relative allowance for the roundoff in s*.
    let scale = s_star.sqrt() * (1.0 + 1e-12) + 1e-15;
    reach.iter().any(|&i| {
        let b = &mb.balls[i];
        if b.strength <= 0.0 {
            return false;
        }
        let rho = b.radius * scale + tol;
        may_touch_sphere(piece, &pb.sphere_numerator(mb, i, rho), &b.center, rho)
    })
}

/// `touches`: false proves that the curve stays farther than the tolerance
/// from the solid { F >= T }; never false where they meet.
pub fn touches_curve_metaballs(curve: &Curve, metaballs: &Metaballs, opts: &QueryOptions) -> TouchesResult {
    let maybe = curve.pieces.iter().any(|p| {
        let pb = PieceBalls::new(&p.bezier, metaballs);
        piece_may_meet(&p.bezier, &pb, metaballs, opts.tolerance)
    });
    TouchesResult { maybe }
}

/// The coefficient-wise ratio bound of a rational Bernstein function:
/// min_k a_k / b_k <= A/B on \[0, 1\] when every b_k > 0 (A/B is a convex
/// combination of the a_k/b_k with weights b_k B_k / B). B is elevated to
/// the degree of A (or A to that of B) first.
pub(crate) fn ratio_lower_bound(a: &Bernstein, b: &Bernstein) -> f64 {
    let d = a.degree().max(b.degree());
    let a = if a.degree() < d { a.elevate_to(d) } else { a.clone() };
    let b = if b.degree() < d { b.elevate_to(d) } else { b.clone() };
    let ratios: Coeffs = a.coeffs().iter().zip(b.coeffs()).map(|(x, y)| x / y).collect();
    ratios.iter().fold(f64::INFINITY, |m, &r| m.min(r))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slope_bound_covers_the_profile() {
        let mut m = 0.0f64;
        for i in 0..=100_000 {
            let s = i as f64 / 100_000.0;
            m = m.max(2.0 * ((1.0 - s) * (22.0 - 12.0 * s) / 9.0) * s.sqrt());
        }
        assert!(m < FIELD_SLOPE_BOUND && m > 1.58, "{m}");
    }

    #[test]
    fn iso_level_inverts_the_profile() {
        assert!((iso_level(0.5) - 0.25).abs() < 1e-15);
        assert_eq!(iso_level(1.0), 0.0);
        for y in [0.01, 0.2, 0.37, 0.9] {
            let s = iso_level(y);
            assert!(((1.0 - s).powi(2) * (1.0 - 4.0 * s / 9.0) - y).abs() < 1e-14, "{y}");
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let mb = Metaballs {
            balls: vec![
                crate::shape::Ball { center: [0.1, -0.2, 0.3], radius: 1.3, strength: 1.2 },
                crate::shape::Ball { center: [0.7, 0.1, 0.0], radius: 0.9, strength: -0.4 },
            ],
            threshold: 0.5,
        };
        let x = [0.4, 0.0, 0.2];
        let (v, g, h) = field_derivatives(&mb, &x);
        assert!((v - mb.field(&x)).abs() < 1e-14);
        let e = 1e-6;
        for i in 0..3 {
            let mut xp = x;
            let mut xm = x;
            xp[i] += e;
            xm[i] -= e;
            assert!(((mb.field(&xp) - mb.field(&xm)) / (2.0 * e) - g[i]).abs() < 1e-7);
            let (_, gp, _) = field_derivatives(&mb, &xp);
            let (_, gm, _) = field_derivatives(&mb, &xm);
            for j in 0..3 {
                assert!(((gp[j] - gm[j]) / (2.0 * e) - h[i][j]).abs() < 1e-6);
            }
        }
    }
}
