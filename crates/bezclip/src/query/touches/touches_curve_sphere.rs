//! The quick test: may a curve meet a ball at all (equations 8 and 9).
//!
//! e(t, R) = |P(t) - c|² - R² = N_e(t) / W(t)² with
//! N_e = Σ_c Y_c² - R² W², a Bernstein polynomial of degree 2n. If every
//! coefficient of N_e is positive, e > 0 on \[0, 1\]: the curve stays outside
//! the ball. The test is combined with the control-box test (false when the
//! box of the control points misses the ball), so it is never less sharp.

use crate::bernstein::abs_coeffs;
use crate::bernstein::{dot, Bernstein};
use crate::curve::{Curve, RationalBezierCurve};
use crate::math;
use crate::query::curve_roots::FORMATION_ULPS;
use crate::query::{QueryOptions, TouchesResult};
use crate::shape::Sphere;

/// N_e = Σ_c (X_c - c_c W)² - R² W²: the numerator of e(t, R) (equation 9).
pub fn sphere_test_numerator(piece: &RationalBezierCurve, sphere: &Sphere) -> Bernstein {
    let y = piece.offset_numerators(&sphere.center);
    let d = piece.dim();
    dot(&y[..d], &y[..d]).sub(&piece.weight().square().scale(sphere.radius * sphere.radius))
}

/// The envelope of [`sphere_test_numerator`] for geometric tolerance `tol`:
/// 2·R·tol·W² (|P - c| - R within tol) plus the roundoff of forming N_e.
pub fn sphere_test_envelope(piece: &RationalBezierCurve, sphere: &Sphere, tol: f64) -> Bernstein {
    sphere_test(piece, sphere, tol).1
}

/// [`sphere_test_numerator`] and [`sphere_test_envelope`] together. First
/// from the curve's expansion by the center
/// ([`RationalBezierCurve::offset_square_numerator`], one linear
/// combination of terms formed once per curve) where its roundoff bound is
/// under 1 % of the geometric part everywhere; else from the offsets Y_c
/// and W² formed here. The roundoff of Σ Y_c² is, to first order,
/// ε·(2·Σ|Y_c|·yb_c + (2n+1)·Σ|Y_c|²) with yb_c = |X_c| + |c_c|·W the
/// error scale of Y_c (see [`crate::query::curve_roots::dot_roundoff_envelope`]).
/// Where a constant bound of that roundoff, from coefficient maxima alone,
/// is under 1 % of the geometric part everywhere, the constant is used (no
/// products); else the roundoff is carried as a polynomial.
pub fn sphere_test(piece: &RationalBezierCurve, sphere: &Sphere, tol: f64) -> (Bernstein, Bernstein) {
    let r2 = sphere.radius * sphere.radius;
    let geometric = 2.0 * sphere.radius * tol + tol * tol;
    // A center far off the curve's scale forms the offsets instead.
    if let Some((numerator, roundoff, w2)) = piece.offset_square_numerator(&sphere.center, -r2) {
        if roundoff <= 0.01 * geometric * w2.bounds().0 {
            return (numerator, w2.scale(geometric).shift(roundoff));
        }
    }
    let d = piece.dim();
    let y = piece.offset_numerators(&sphere.center);
    let w2 = piece.weight().square();
    let squares_deg = 2 * y[0].degree();
    let w2e = if w2.degree() < squares_deg { w2.elevate_to(squares_deg) } else { w2 };
    let numerator = dot(&y[..d], &y[..d]).add_scaled(&w2e, -r2);
    let k = (squares_deg as f64 + 1.0) * f64::EPSILON;
    // Constant bound: products of Bernstein polynomials have coefficients at
    // most the product of the factors' largest ones.
    let w_max = piece.weight().max_abs();
    let (mut cross, mut squares) = (0.0, 0.0);
    for c in 0..d {
        let y_max = y[c].max_abs();
        cross += y_max * (piece.numerators()[c].max_abs() + sphere.center[c].abs() * w_max);
        squares += y_max * y_max;
    }
    let roundoff = FORMATION_ULPS * (2.0 * f64::EPSILON * cross + k * (squares + r2 * w_max * w_max));
    let (w2_min, _) = w2e.bounds();
    if roundoff <= 0.01 * geometric * w2_min {
        return (numerator, w2e.scale(geometric).shift(roundoff));
    }
    let yb = piece.offset_term_bounds(&sphere.center);
    let ya: [Bernstein; 3] = [abs_coeffs(&y[0]), abs_coeffs(&y[1]), abs_coeffs(&y[2])];
    let cross = dot(&ya[..d], &yb[..d]);
    let squares = dot(&ya[..d], &ya[..d]);
    let mut envelope = cross.scale(2.0 * FORMATION_ULPS * f64::EPSILON);
    let scale_sq = FORMATION_ULPS * k;
    let scale_w2 = FORMATION_ULPS * k * r2 + geometric;
    for ((e, s), w) in envelope.coeffs_mut().iter_mut().zip(squares.coeffs()).zip(w2e.coeffs()) {
        *e += scale_sq * s + scale_w2 * w;
    }
    (numerator, envelope)
}

/// `touches`: false proves that no point of the curve is in the ball
/// (grown by the tolerance).
pub fn touches_curve_sphere(curve: &Curve, sphere: &Sphere, opts: &QueryOptions) -> TouchesResult {
    let grown = Sphere { center: sphere.center, radius: sphere.radius + opts.tolerance };
    let maybe = curve.pieces.iter().any(|p| {
        let (lo, hi) = p.bezier.control_box();
        if math::box_distance(&lo, &hi, &grown.center) > grown.radius {
            return false;
        }
        sphere_test_numerator(&p.bezier, &grown).bounds().0 <= 0.0
    });
    TouchesResult { maybe }
}
