//! Where a surface meets the iso-surface F = T of metaballs: the
//! intersection curves on the exact field, and the isolated touchings.
//!
//! # The function on a cell
//!
//! On a patch, ball i has the support numerator N_i = A_i - R_i² W²
//! (negative where s_i = A_i / (R_i² W²) < 1, see
//! [`touches_surface_metaballs`](crate::query::touches::touches_surface_metaballs)).
//! On a cell of the parameter square where the set of active balls is fixed
//! (every coefficient of N_i restricted to it of one sign),
//!
//! ```text
//! N = W⁶ (T - F) = T·(W²)³ - Σ_{i active} q_i f[A_i/R_i², -N_i/R_i²],
//! ```
//!
//! with f[u, v] = Σ_k d_k C(3,k) u^k v^(3-k) the homogeneous composition
//! ([`compose_homogeneous2`]; u + v = W², so f[u, v] = W⁶ f(s_i)): ONE
//! Bernstein2 of degrees (6m, 6n), the surface form of the curve kernel's
//! degree-6n polynomial, negative inside the solid. Such a cell is exact.
//! Where a support sphere crosses the cell (the coefficient ratios of
//! N_i / W², a convex combination, bound s_i - 1 to \[lo, hi\] with
//! lo < 0 < hi) the ball is either left out, an error of at most
//! |q_i|·lo² (f(s) <= (1 - s)² on \[0, 1\]), or kept as a polynomial, an
//! error of at most |q_i|·hi²·max(5/9, |1 - 4(1 + hi)/9|) (the polynomial
//! continued beyond s = 1), whichever is smaller; the error times W⁶ goes
//! into the envelope and the cell is inexact (split until empty, inside or
//! tiny; f and f' vanish at s = 1, so the error falls as the square of the
//! cell size). Once the error is under `EXACT_SHARE` of tol·Γ the cell
//! counts as exact: its polynomial is that close to W⁶ (T - F), so arcs
//! traced on it stay within the tolerance band.
//!
//! # Tolerance
//!
//! |F - T| <= Γ·gap with Γ = Σ |q_i|·1.6/R_i over the balls that reach the
//! cell, so the envelope is W⁶·(tol·Γ + error) plus the roundoff of the
//! composition; along iso-parameter lines the curve kernel
//! (`metaball_zeros`) finds the crossings exactly. Touchings are kept
//! when their first-order gap |F - T| / |∇F| is within tol.
//!
//! A lone ball of strength q is the sphere of radius R·√(s*(T/q)): f(s) = T
//! is a polynomial identity in s, so the curves are those of that sphere.

use crate::bernstein::bivariate::{ratio_bounds, Bernstein2};
use crate::bernstein::compose::compose_homogeneous2;
use crate::bernstein::Bernstein;
use crate::curve::{Curve, RationalBezierCurve};
use crate::math::Vec3;
use crate::query::curve_roots::FORMATION_ULPS;
use crate::query::intersection::intersection_curve_metaballs::metaball_zeros;
use crate::query::surface_tracing::{merge_radius_for, trace_surface, CellFunction, Prefilter, TracedField};
use crate::query::touches::touches_curve_metaballs::{field_derivatives, field_profile, first_order_gap, FIELD_SLOPE_BOUND};
use crate::query::touches::touches_surface_metaballs::{patch_may_meet_metaballs, reachable_balls_surface};
use crate::query::touches::touches_surface_sphere::sphere_test_numerator_surface;
use crate::query::{QueryError, QueryOptions, QueryStats, SurfaceIntersectResult};
use crate::shape::{Metaballs, Sphere};
use crate::surface::{RationalBezierSurface, Surface};

/// A ball's s - 1 within this of 0 (relative) counts as crossing the cell.
const SUPPORT_MARGIN: f64 = 1e-12;

/// A touching on an iso-line is re-checked at these many parameter
/// tolerances to either side.
const RECHECK_PTOLS: [f64; 4] = [4.0, 16.0, 64.0, 256.0];

/// A cell crossed by a support sphere counts as exact when the error of
/// its polynomial is at most this share of tol·Γ.
const EXACT_SHARE: f64 = 1.0 / 16.0;

/// The metaball field on one patch as a traced field.
pub(crate) struct MetaballField<'a> {
    mb: &'a Metaballs,
    tol: f64,
    /// The balls whose support may reach the patch.
    balls: Vec<usize>,
    /// N_i for each of them, degrees (2m, 2n).
    support: Vec<Bernstein2>,
    /// W² at the degrees of N_i.
    w2: Bernstein2,
    /// W⁶ at degrees (6m, 6n).
    w6: Bernstein2,
    profile: Bernstein,
    roundoff: f64,
}

impl<'a> MetaballField<'a> {
    /// The support numerators of the balls that reach `patch`.
    pub fn new(patch: &RationalBezierSurface, mb: &'a Metaballs, tol: f64) -> Self {
        let balls = reachable_balls_surface(patch, mb, tol);
        let support: Vec<Bernstein2> = balls
            .iter()
            .map(|&i| sphere_test_numerator_surface(patch, &Sphere { center: mb.balls[i].center, radius: mb.balls[i].radius }))
            .collect();
        let w = patch.weight();
        let w2 = w.mul(w).elevate_to(2 * patch.degree_u(), 2 * patch.degree_v());
        let w6 = w2.mul(&w2).mul(&w2);
        // Roundoff of the composition: three levels of products of
        // polynomials bounded by 2|N_i|/R² + W², each coefficient a sum of
        // (2m + 1)(2n + 1) terms.
        let terms = ((2 * patch.degree_u() + 1) * (2 * patch.degree_v() + 1) * 3 + 8) as f64;
        let w2max = w2.max_abs();
        let mut scale = mb.threshold.abs() * w2max.powi(3);
        for (k, &i) in balls.iter().enumerate() {
            let b = &mb.balls[i];
            scale += b.strength.abs() * (2.0 * support[k].max_abs() / (b.radius * b.radius) + w2max).powi(3);
        }
        let roundoff = FORMATION_ULPS * f64::EPSILON * terms * scale;
        Self { mb, tol, balls, support, w2, w6, profile: field_profile(), roundoff }
    }
}

impl TracedField for MetaballField<'_> {
    fn on_cell(&self, u0: f64, u1: f64, v0: f64, v1: f64) -> CellFunction {
        let w2 = self.w2.restrict(u0, u1, v0, v1);
        let w6 = self.w6.restrict(u0, u1, v0, v1);
        let mut n = w6.scale(self.mb.threshold);
        let (mut err, mut slope, mut exact) = (0.0, 0.0, true);
        for (k, &i) in self.balls.iter().enumerate() {
            let b = &self.mb.balls[i];
            let r2 = b.radius * b.radius;
            let ni = self.support[k].restrict(u0, u1, v0, v1);
            // s - 1 = N_i / (R² W²): bounded by the coefficient ratios.
            let (lo, hi) = ratio_bounds(&ni, &w2);
            let (lo, hi) = (lo / r2, hi / r2);
            if lo > SUPPORT_MARGIN {
                continue;
            }
            slope += b.strength.abs() * FIELD_SLOPE_BOUND / b.radius;
            if hi >= -SUPPORT_MARGIN {
                exact = false;
                let keep = b.strength.abs() * hi * hi * (5.0f64 / 9.0).max((1.0 - 4.0 * (1.0 + hi) / 9.0).abs());
                let drop = b.strength.abs() * lo * lo;
                if drop < keep {
                    err += drop;
                    continue;
                }
                err += keep;
            }
            let u = ni.scale(1.0 / r2).add(&w2);
            let v = ni.scale(-1.0 / r2);
            n = n.add_scaled(&compose_homogeneous2(&self.profile, &u, &v), -b.strength);
        }
        // A support crossing whose error is a small share of the tolerance
        // band leaves the polynomial good enough to certify and refine on.
        if !exact && err <= EXACT_SHARE * self.tol * slope {
            exact = true;
        }
        let mut env = w6.scale(self.tol * slope + err);
        for e in env.coeffs_mut() {
            *e += self.roundoff;
        }
        CellFunction { n, env, exact }
    }

    fn roundoff(&self) -> f64 {
        self.roundoff
    }

    fn line_zeros(&self, line: &RationalBezierCurve, stats: &mut QueryStats) -> Result<Vec<(f64, bool)>, QueryError> {
        let (zeros, _stretches) = metaball_zeros(&Curve::from_bezier(line.clone()), self.mb, self.tol, stats)?;
        // A crossing next to a support cut can come back flagged as a
        // touching at the cut (where the support sphere meets the iso-surface
        // the field is within the envelope along a stretch): F - T changing
        // sign across it, at one of [`RECHECK_PTOLS`] parameter tolerances to
        // either side, makes it a crossing, placed by bisection there.
        let ptol = line.param_tolerance(self.tol);
        let side = |t: f64| self.mb.field(&line.eval(t)) - self.mb.threshold;
        Ok(zeros
            .iter()
            .map(|z| {
                if !z.tangent {
                    return (z.t, false);
                }
                for k in RECHECK_PTOLS {
                    let (a, b) = (z.t - k * ptol, z.t + k * ptol);
                    if a < 0.0 || b > 1.0 {
                        break;
                    }
                    let (fa, fb) = (side(a), side(b));
                    if fa * fb < 0.0 {
                        let (mut lo, mut hi) = (a, b);
                        for _ in 0..200 {
                            let m = 0.5 * (lo + hi);
                            if m <= lo || m >= hi || hi - lo <= 1e-3 * ptol {
                                break;
                            }
                            if (side(m) < 0.0) == (fa < 0.0) {
                                lo = m;
                            } else {
                                hi = m;
                            }
                        }
                        return (0.5 * (lo + hi), false);
                    }
                }
                (z.t, true)
            })
            .collect())
    }

    fn gradient(&self, x: &Vec3) -> Vec3 {
        let (_, g, _) = field_derivatives(self.mb, x);
        [-g[0], -g[1], -g[2]]
    }

    fn gap(&self, x: &Vec3) -> f64 {
        first_order_gap(self.mb, x)
    }

    fn merge_radius(&self, tol: f64) -> f64 {
        let r = self.balls.iter().fold(0.0f64, |m, &i| m.max(self.mb.balls[i].radius));
        merge_radius_for(r, tol)
    }

    fn solid(&self) -> bool {
        true
    }
}

/// `intersect` of a surface with metaballs: the curves where the surface
/// crosses the iso-surface F = T (chords within the tolerance), the
/// touching points, and `intersects` also where a part of the surface lies
/// inside the solid.
///
/// # Errors
/// The tracer's cap on cells; the curve kernel's errors.
pub fn intersection_surface_metaballs(
    surface: &Surface,
    metaballs: &Metaballs,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<SurfaceIntersectResult, QueryError> {
    let tol = opts.tolerance;
    let make = |patch: &RationalBezierSurface| {
        if !patch_may_meet_metaballs(patch, metaballs, tol) {
            return Prefilter::Skip;
        }
        Prefilter::Trace(MetaballField::new(patch, metaballs, tol))
    };
    trace_surface(surface, make, tol, tol, stats)
}
