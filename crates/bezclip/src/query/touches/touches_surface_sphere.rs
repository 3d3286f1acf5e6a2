//! The quick test: may a surface meet a ball at all (equation 11).
//!
//! For a patch S = X / W (homogeneous numerators X_c and weight W, each a
//! [`Bernstein2`] of degrees (m, n)),
//!
//! ```text
//! e(u, v, R) = |S(u, v) - c|² - R² = N_e(u, v) / W(u, v)²,
//! N_e = Σ_c (X_c - c_c W)² - R² W²,
//! ```
//!
//! a tensor-product Bernstein polynomial of degrees (2m, 2n) (equation 11 of
//! the paper: the curve test of equation 9 with a second parameter). W > 0,
//! so N_e has the sign of e. If every coefficient of N_e is positive, e > 0
//! on the whole patch (the convex-hull property of the control net): the
//! patch stays outside the ball. A patch wholly inside the ball has
//! negative coefficients, so it is never rejected.
//!
//! `touches` walks the surface's bounding volume hierarchy
//! ([`crate::surface::bvh`]), skipping subtrees whose box is farther than
//! R + tol from the center, and tests each patch left: first the box of its control
//! points against the ball (false when the box is farther than R + tol from
//! the center, so the test is at least as sharp as a bounding-box test),
//! then the coefficients of N_e for the ball grown by the tolerance against
//! a bound of their roundoff ([`sphere_test_roundoff_bound`]): "all beyond
//! roundoff positive" proves that no point of the patch is within the
//! tolerance of the ball.

use crate::bernstein::bivariate::{dot, Bernstein2};
use crate::math;
use crate::query::curve_roots::FORMATION_ULPS;
use crate::query::{QueryOptions, TouchesResult};
use crate::shape::Sphere;
use crate::surface::{RationalBezierSurface, Surface};

/// N_e = Σ_c (X_c - c_c W)² - R² W²: the numerator of e(u, v, R)
/// (equation 11), degrees (2m, 2n).
/// One toolkit dot of (Y_0, Y_1, Y_2, W) with (Y_0, Y_1, Y_2, -R²W); for a
/// polynomial patch (W the constant w) the dot of Y with itself less R²w².
pub fn sphere_test_numerator_surface(patch: &RationalBezierSurface, sphere: &Sphere) -> Bernstein2 {
    let y = offset_numerators(patch, &sphere.center);
    let w = patch.weight();
    let r2 = sphere.radius * sphere.radius;
    if w.degree_u() == 0 && w.degree_v() == 0 {
        let mut n = dot(&y, &y);
        let c = r2 * w.coeffs()[0] * w.coeffs()[0];
        n.coeffs_mut().iter_mut().for_each(|x| *x -= c);
        return n;
    }
    let [y0, y1, y2] = y;
    dot(&[y0.clone(), y1.clone(), y2.clone(), w.clone()], &[y0, y1, y2, w.scale(-r2)])
}

/// [`sphere_test_numerator_surface`] and its envelope for the geometric
/// tolerance `tol`, at the same degrees (2m, 2n), coefficientwise:
///
/// ```text
/// E = (2·R·tol + tol²)·W²                                  (| |S - c| - R | <= tol)
///   + 2·F·ε·Σ_c |Y_c|·yb_c + F·K·ε·(Σ_c |Y_c|² + R²·W²)   (roundoff of forming N_e)
/// ```
///
/// with Y_c = X_c - c_c W, yb_c = |X_c| + |c_c|·W the scale of Y_c's
/// roundoff, products of coefficient magnitudes, F = [`FORMATION_ULPS`] and
/// K = (m + 1)(n + 1) + 4 (terms per product coefficient, plus the sum of
/// three squares and the weight term). |N_e(u, v)| <= E(u, v) is "zero
/// within the tolerance": on a piece where every coefficient of N_e exceeds
/// that of E, e > 0 beyond the tolerance. With `tol = 0` the envelope is
/// the roundoff bound alone.
pub fn sphere_test_surface(patch: &RationalBezierSurface, sphere: &Sphere, tol: f64) -> (Bernstein2, Bernstein2) {
    let c = &sphere.center;
    let r2 = sphere.radius * sphere.radius;
    let x = patch.numerators();
    let w = patch.weight();
    let y = offset_numerators(patch, c);
    let ya: [Bernstein2; 3] = [abs(&y[0]), abs(&y[1]), abs(&y[2])];
    let yb: [Bernstein2; 3] =
        [abs(&x[0]).add_scaled(w, c[0].abs()), abs(&x[1]).add_scaled(w, c[1].abs()), abs(&x[2]).add_scaled(w, c[2].abs())];
    let w2 = w.mul(w);
    let squares = ya[0].mul(&ya[0]).add(&ya[1].mul(&ya[1])).add(&ya[2].mul(&ya[2]));
    let cross = ya[0].mul(&yb[0]).add(&ya[1].mul(&yb[1])).add(&ya[2].mul(&yb[2]));
    let k = ((patch.degree_u() + 1) * (patch.degree_v() + 1) + 4) as f64 * f64::EPSILON;
    let numerator = y[0].mul(&y[0]).add(&y[1].mul(&y[1])).add(&y[2].mul(&y[2])).add_scaled(&w2, -r2);
    let envelope = cross
        .scale(2.0 * FORMATION_ULPS * f64::EPSILON)
        .add_scaled(&squares, FORMATION_ULPS * k)
        .add_scaled(&w2, FORMATION_ULPS * k * r2 + 2.0 * sphere.radius * tol + tol * tol);
    (numerator, envelope)
}

/// Y_c = X_c - c_c W: the numerators of S(u, v) - c.
fn offset_numerators(patch: &RationalBezierSurface, q: &math::Vec3) -> [Bernstein2; 3] {
    let x = patch.numerators();
    let w = patch.weight();
    [x[0].add_scaled(w, -q[0]), x[1].add_scaled(w, -q[1]), x[2].add_scaled(w, -q[2])]
}

/// The polynomial of coefficient magnitudes |c_ij| (a coefficientwise bound
/// of |p| and the carrier of roundoff bounds).
fn abs(p: &Bernstein2) -> Bernstein2 {
    Bernstein2::new(p.degree_u(), p.degree_v(), p.coeffs().iter().map(|c| c.abs()).collect())
}

/// The largest coefficient of the roundoff part of [`sphere_test_surface`]'s
/// envelope, bounded without forming it: a product of polynomials whose
/// coefficients are bounded by A and B has coefficients bounded by A·B, so
///
/// ```text
/// ρ = F·ε·(2·Σ_c max|Y_c|·max yb_c + K·(Σ_c max|Y_c|² + R²·max W²)).
/// ```
pub fn sphere_test_roundoff_bound(patch: &RationalBezierSurface, sphere: &Sphere) -> f64 {
    let c = &sphere.center;
    let x = patch.numerators();
    let w = patch.weight();
    let wmax = w.bounds().1;
    let max_abs = |p: &Bernstein2| p.coeffs().iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let y = offset_numerators(patch, c);
    let (mut cross, mut squares) = (0.0, 0.0);
    for k in 0..3 {
        let ym = max_abs(&y[k]);
        cross += ym * (max_abs(&x[k]) + c[k].abs() * wmax);
        squares += ym * ym;
    }
    let k = ((patch.degree_u() + 1) * (patch.degree_v() + 1) + 4) as f64 * f64::EPSILON;
    let r2 = sphere.radius * sphere.radius;
    FORMATION_ULPS * (2.0 * f64::EPSILON * cross + k * (squares + r2 * wmax * wmax))
}

/// May this patch come within `tol` of the ball? False is a proof: either
/// the control box is farther than R + tol from the center, or every
/// coefficient of N_e for the radius R + tol exceeds the bound of its
/// roundoff ([`sphere_test_roundoff_bound`]). True at once, before N_e is
/// formed, when a corner of the patch (a control point on the surface)
/// lies in the ball.
pub fn patch_may_touch_sphere(patch: &RationalBezierSurface, sphere: &Sphere, tol: f64) -> bool {
    let grown = Sphere { center: sphere.center, radius: sphere.radius + tol };
    let (lo, hi) = patch.control_box();
    if math::box_distance(&lo, &hi, &grown.center) > grown.radius {
        return false;
    }
    if patch.corners().iter().any(|p| math::dist(p, &sphere.center) <= sphere.radius) {
        return true;
    }
    let rho = sphere_test_roundoff_bound(patch, &grown);
    sphere_test_numerator_surface(patch, &grown).bounds().0 <= rho
}

/// `touches`: false proves that no point of the surface is within the
/// tolerance of the ball (solid: a surface inside the ball touches it).
/// Each patch left by the hierarchy is tested as in
/// [`patch_may_touch_sphere`], with N_e formed from the patch's
/// [`crate::surface::distance_nets::DistanceNets`] (one linear combination
/// of five nets for each center, against their error bound).
pub fn touches_surface_sphere(surface: &Surface, sphere: &Sphere, opts: &QueryOptions) -> TouchesResult {
    let tol = opts.tolerance;
    // Subtrees whose box is farther than R + tol from the center are skipped
    // whole (the box test of each patch, applied to groups of patches).
    let reach = sphere.radius + tol;
    let maybe = surface.bvh().search(
        |b| b.distance_to_point(&sphere.center) <= reach,
        |k| {
            // (The hierarchy has tested the patch's control box; a corner
            // inside the ball is a coefficient of N_e below zero, where the
            // scan stops.)
            surface.distance_nets(k).may_meet(&Sphere { center: sphere.center, radius: reach })
        },
    );
    TouchesResult { maybe }
}
