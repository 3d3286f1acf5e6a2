//! Rational Bézier curves in homogeneous form.
//!
//! ```text
//! P(t) = X(t) / W(t),  X_c(t) = Σ w_k P_k,c B_k^n(t),  W(t) = Σ w_k B_k^n(t)
//! ```
//!
//! (equation 1 of the paper). Each coordinate numerator X_c and the weight W
//! are [`Bernstein`] polynomials, so every query function (a distance, a
//! sphere test, a tangency condition) is built from them with the toolkit.
//! When all weights are equal the curve is polynomial: W is stored as a
//! degree-0 constant, which keeps the query polynomials at their lower
//! polynomial degrees (2n for |P-Q|² instead of 2n, 2n-1 for P'·(P-Q)
//! instead of 3n-1).

use crate::bernstein::rational::quotient_rule_numerator;
use std::sync::OnceLock;

use crate::bernstein::{abs_coeffs, Bernstein};
use crate::math::Vec3;

/// Polynomials derived from a curve, formed once.
#[derive(Clone, Debug, PartialEq)]
struct Derived {
    /// Hodograph numerators X_c'W - X_cW' (P' = these / W²).
    hodograph: [Bernstein; 3],
    /// Coefficientwise bounds |X_c'|·|W| + |X_c|·|W'| of the terms of the
    /// hodograph numerators: the scale of their roundoff.
    hodograph_abs: [Bernstein; 3],
    /// The tangency condition split by the query point (see
    /// [`RationalBezierCurve::tangency_numerator`]): Σ_c X_c H_c and W·H_c.
    tangency: (Bernstein, [Bernstein; 3]),
    /// An upper bound of |P'| on \[0, 1\].
    speed_bound: f64,
}

impl Derived {
    fn new(x: &[Bernstein; 3], w: &Bernstein, dim: usize) -> Self {
        let hodograph = [quotient_rule_numerator(&x[0], w), quotient_rule_numerator(&x[1], w), quotient_rule_numerator(&x[2], w)];
        let term_bound = |xc: &Bernstein| {
            let dx = abs_coeffs(&xc.derivative());
            if w.degree() == 0 {
                dx.scale(w.coeffs()[0].abs())
            } else {
                dx.mul(&abs_coeffs(w)).add(&abs_coeffs(xc).mul(&abs_coeffs(&w.derivative())))
            }
        };
        let hodograph_abs = [term_bound(&x[0]), term_bound(&x[1]), term_bound(&x[2])];
        let d = dim.min(3);
        let xh = crate::bernstein::dot(&x[..d], &hodograph[..d]);
        let wh = [w.mul(&hodograph[0]), w.mul(&hodograph[1]), w.mul(&hodograph[2])];
        let degree = xh.degree().max(wh[0].degree());
        let tangency = (xh.elevate_to(degree), wh.map(|p| p.elevate_to(degree)));
        let (wmin, _) = w.bounds();
        let h = hodograph.iter().map(|p| p.max_abs() * p.max_abs()).sum::<f64>().sqrt();
        Self { hodograph, hodograph_abs, tangency, speed_bound: h / (wmin * wmin) }
    }
}

/// The squared offset Σ_c (X_c - q_c W)² expanded by the query point,
/// Σ_c X_c² - 2 Σ_c q_c (X_c W) + |q|² W², its terms formed once (all of
/// degree 2n), with the coefficient maxima that bound their roundoff.
#[derive(Clone, Debug, PartialEq)]
struct SquareTerms {
    /// Σ_c X_c².
    squares: Bernstein,
    /// X_c W.
    cross: [Bernstein; 3],
    /// W².
    weight_square: Bernstein,
    /// max_k |X_c coefficient k|.
    x_max: [f64; 3],
    /// max_k W coefficient k.
    w_max: f64,
}

impl SquareTerms {
    fn new(x: &[Bernstein; 3], w: &Bernstein, dim: usize) -> Self {
        let degree = 2 * x[0].degree().max(w.degree());
        let d = dim.min(3);
        let squares = crate::bernstein::dot(&x[..d], &x[..d]).elevate_to(degree);
        let cross = std::array::from_fn(|c| if c < d { x[c].mul(w).elevate_to(degree) } else { Bernstein::new(&[0.0]) });
        Self {
            squares,
            cross,
            weight_square: w.square().elevate_to(degree),
            x_max: std::array::from_fn(|c| x[c].max_abs()),
            w_max: w.max_abs(),
        }
    }
}

/// A rational Bézier curve in 2D or 3D (2D curves have a zero z).
#[derive(Clone, Debug, PartialEq)]
pub struct RationalBezierCurve {
    dim: usize,
    /// Homogeneous coordinate numerators X_c, c < 3 (z is zero in 2D).
    x: [Bernstein; 3],
    /// Weight polynomial W (> 0 on \[0, 1\]); degree 0 for a polynomial curve.
    w: Bernstein,
    /// Derived polynomials, formed on first use (a restricted piece that is
    /// only tested never pays for them).
    derived: OnceLock<Derived>,
    /// The expansion of the squared offset, formed on first use; not by a
    /// restricted piece ([`Self::restrict`]), which is formed for a query
    /// or two and forms its offsets directly.
    square_terms: Option<OnceLock<SquareTerms>>,
}

impl RationalBezierCurve {
    /// The curve through control points `control_points` (each of `dim` = 2 or
    /// 3 coordinates) with positive `weights` (all 1 when `None`).
    ///
    /// Inputs are trusted (validated at the document edge): finite numbers,
    /// weights > 0, at least one point.
    pub fn new(control_points: &[Vec3], weights: Option<&[f64]>, dim: usize) -> Self {
        let n1 = control_points.len();
        let uniform = match weights {
            None => Some(1.0),
            Some(w) if w.iter().all(|&x| x == w[0]) => Some(w[0]),
            Some(_) => None,
        };
        let coord = |c: usize| -> Bernstein {
            let v: Vec<f64> = (0..n1)
                .map(|k| match uniform {
                    Some(_) => control_points[k][c],
                    None => weights.unwrap()[k] * control_points[k][c],
                })
                .collect();
            Bernstein::new(&v)
        };
        let x = [coord(0), coord(1), coord(2)];
        let w = match uniform {
            Some(_) => Bernstein::new(&[1.0]),
            None => Bernstein::new(weights.unwrap()),
        };
        Self::from_homogeneous(x, w, dim)
    }

    /// From homogeneous numerators and weight polynomial (same degree, or W of
    /// degree 0).
    pub fn from_homogeneous(x: [Bernstein; 3], w: Bernstein, dim: usize) -> Self {
        Self { dim, x, w, derived: OnceLock::new(), square_terms: Some(OnceLock::new()) }
    }

    /// 2 or 3.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Degree n.
    pub fn degree(&self) -> usize {
        self.x[0].degree()
    }

    /// True when W is constant (a polynomial curve).
    pub fn is_polynomial(&self) -> bool {
        self.w.degree() == 0
    }

    /// Homogeneous numerators X_c.
    pub fn numerators(&self) -> &[Bernstein; 3] {
        &self.x
    }

    /// The weight polynomial W.
    pub fn weight(&self) -> &Bernstein {
        &self.w
    }

    /// Hodograph numerators X_c'W - X_cW' (P'(t) = these / W(t)²).
    pub fn hodograph_numerators(&self) -> &[Bernstein; 3] {
        &self.derived().hodograph
    }

    /// Coefficientwise bounds of the terms of the hodograph numerators
    /// (|X_c'|·|W| + |X_c|·|W'|), for roundoff envelopes.
    pub fn hodograph_term_bounds(&self) -> &[Bernstein; 3] {
        &self.derived().hodograph_abs
    }

    /// The control points P_k (homogeneous numerators divided by weights).
    pub fn control_points(&self) -> Vec<Vec3> {
        let n1 = self.degree() + 1;
        (0..n1)
            .map(|k| {
                let w = self.weight_at(k);
                [self.x[0].coeffs()[k] / w, self.x[1].coeffs()[k] / w, self.x[2].coeffs()[k] / w]
            })
            .collect()
    }

    /// The weights w_k.
    pub fn weights(&self) -> Vec<f64> {
        (0..=self.degree()).map(|k| self.weight_at(k)).collect()
    }

    fn weight_at(&self, k: usize) -> f64 {
        if self.is_polynomial() {
            self.w.coeffs()[0]
        } else {
            self.w.coeffs()[k]
        }
    }

    /// P(t).
    pub fn eval(&self, t: f64) -> Vec3 {
        let w = self.w.eval(t);
        [self.x[0].eval(t) / w, self.x[1].eval(t) / w, self.x[2].eval(t) / w]
    }

    /// P'(t).
    pub fn derivative(&self, t: f64) -> Vec3 {
        let w = self.w.eval(t);
        let w2 = w * w;
        let h = &self.derived().hodograph;
        [h[0].eval(t) / w2, h[1].eval(t) / w2, h[2].eval(t) / w2]
    }

    /// P''(t) by central differences of P' (for Newton polishing and
    /// classification only; not used where exactness matters).
    pub fn second_derivative(&self, t: f64) -> Vec3 {
        let h = 1e-5;
        let a = self.derivative(t + h);
        let b = self.derivative(t - h);
        [(a[0] - b[0]) / (2.0 * h), (a[1] - b[1]) / (2.0 * h), (a[2] - b[2]) / (2.0 * h)]
    }

    /// The piece on \[a, b\] as a curve on \[0, 1\].
    pub fn restrict(&self, a: f64, b: f64) -> RationalBezierCurve {
        let w = if self.is_polynomial() { self.w.clone() } else { self.w.restrict(a, b) };
        let x = [self.x[0].restrict(a, b), self.x[1].restrict(a, b), self.x[2].restrict(a, b)];
        Self { square_terms: None, ..Self::from_homogeneous(x, w, self.dim) }
    }

    /// Axis-aligned box of the control points (it contains the curve).
    pub fn control_box(&self) -> (Vec3, Vec3) {
        crate::math::bounding_box(&self.control_points())
    }

    /// An upper bound of |P'(t)| on \[0, 1\] from the coefficients:
    /// max|hodograph coefficients| / min(W)².
    pub fn speed_bound(&self) -> f64 {
        self.derived().speed_bound
    }

    fn derived(&self) -> &Derived {
        self.derived.get_or_init(|| Derived::new(&self.x, &self.w, self.dim))
    }

    /// The numerator of the tangency condition P'·(P - q) (equation 5):
    /// Σ_c (X_c - q_c W)·H_c = Σ_c X_c H_c - Σ_c q_c (W H_c), from products
    /// formed once per curve, so a query costs one linear combination.
    /// Same roundoff as forming the products per query: the terms are the
    /// same, only summed in another order.
    pub fn tangency_numerator(&self, q: &Vec3) -> Bernstein {
        let (xh, wh) = &self.derived().tangency;
        let mut c = crate::bernstein::Coeffs::from_slice(xh.coeffs());
        for k in 0..self.dim {
            let qk = q[k];
            if qk != 0.0 {
                for (ci, wi) in c.iter_mut().zip(wh[k].coeffs()) {
                    *ci -= qk * wi;
                }
            }
        }
        Bernstein::from_coeffs(c)
    }

    /// P(0) (the first control point).
    pub fn start_point(&self) -> Vec3 {
        let w = self.weight_at(0);
        [self.x[0].coeffs()[0] / w, self.x[1].coeffs()[0] / w, self.x[2].coeffs()[0] / w]
    }

    /// P(1) (the last control point).
    pub fn end_point(&self) -> Vec3 {
        let n = self.degree();
        let w = self.weight_at(n);
        [self.x[0].coeffs()[n] / w, self.x[1].coeffs()[n] / w, self.x[2].coeffs()[n] / w]
    }

    /// Parameter tolerance matching a geometric tolerance: `tol / speed bound`.
    pub fn param_tolerance(&self, tol: f64) -> f64 {
        let s = self.speed_bound();
        if s > 0.0 {
            (tol / s).min(1e-3)
        } else {
            1e-3
        }
    }

    /// Σ_c (X_c - q_c W)² + a·W², the numerator of |P(t) - q|² + a (over
    /// W², degree 2n), as one linear combination of terms formed once per
    /// curve, with W² at that degree and a bound of the numerator's
    /// roundoff on every coefficient:
    /// 4·((2n + 1) + d + 2)·ε·B with B = Σ_c max|X_c|² +
    /// 2 Σ_c |q_c|·max|X_c|·max W + (|q|² + |a|)·max W², the formation
    /// error of the products plus that of the combination. The expansion
    /// cancels where |q| is large against the distance: callers compare
    /// the bound with their tolerance and form the offsets directly when
    /// it is too large.
    /// `None` for a restricted piece.
    pub fn offset_square_numerator(&self, q: &Vec3, a: f64) -> Option<(Bernstein, f64, &Bernstein)> {
        let terms = self.square_terms.as_ref()?.get_or_init(|| SquareTerms::new(&self.x, &self.w, self.dim));
        let d = self.dim;
        let q2: f64 = q[..d].iter().map(|v| v * v).sum();
        let mut c = crate::bernstein::Coeffs::from_slice(terms.squares.coeffs());
        for (ci, wi) in c.iter_mut().zip(terms.weight_square.coeffs()) {
            *ci += (q2 + a) * wi;
        }
        let mut bound = (q2 + a.abs()) * terms.w_max * terms.w_max;
        for k in 0..d {
            if q[k] != 0.0 {
                for (ci, ti) in c.iter_mut().zip(terms.cross[k].coeffs()) {
                    *ci -= 2.0 * q[k] * ti;
                }
            }
            bound += terms.x_max[k] * (terms.x_max[k] + 2.0 * q[k].abs() * terms.w_max);
        }
        let ulps = (terms.squares.degree() + d + 3) as f64;
        Some((Bernstein::from_coeffs(c), crate::bernstein::FORMATION_ULPS * ulps * f64::EPSILON * bound, &terms.weight_square))
    }

    /// Y_c = X_c - q_c W: the numerators of P(t) - q.
    pub fn offset_numerators(&self, q: &Vec3) -> [Bernstein; 3] {
        // One pass per component where X_c has W's degree (an unused
        // coordinate may be stored at degree 0).
        let w = self.w.coeffs();
        std::array::from_fn(|c| {
            let x = &self.x[c];
            if x.degree() == self.w.degree() {
                Bernstein::from_coeffs(x.coeffs().iter().zip(w).map(|(x, w)| x - q[c] * w).collect())
            } else {
                x.add_scaled(&self.w, -q[c])
            }
        })
    }

    /// Coefficientwise bounds |X_c| + |q_c|·W of the terms of Y_c (for
    /// roundoff envelopes: Y_c cancels where the curve passes near q).
    pub fn offset_term_bounds(&self, q: &Vec3) -> [Bernstein; 3] {
        let b = |c: usize| abs_coeffs(&self.x[c]).add_scaled(&self.w, q[c].abs());
        [b(0), b(1), b(2)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quarter_circle_is_exact() {
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let c = RationalBezierCurve::new(&[[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]], Some(&[1.0, s, 1.0]), 2);
        for i in 0..=20 {
            let p = c.eval(i as f64 / 20.0);
            assert!((p[0].hypot(p[1]) - 1.0).abs() < 1e-15);
            let d = c.derivative(i as f64 / 20.0);
            assert!((p[0] * d[0] + p[1] * d[1]).abs() < 1e-14);
        }
        let r = c.restrict(0.25, 0.5);
        assert!((crate::math::dist(&r.eval(0.5), &c.eval(0.375))) < 1e-15);
        assert_eq!(c.weights()[1], s);
    }

    #[test]
    fn offset_square_expansion_matches_the_distance() {
        let rational = RationalBezierCurve::new(
            &[[0.3, -0.8, 0.1], [1.2, 0.4, -0.6], [-0.5, 0.9, 0.7], [0.8, -0.2, 0.4]],
            Some(&[0.7, 2.5, 0.4, 1.3]),
            3,
        );
        let planar = RationalBezierCurve::new(&[[-1.0, 1.0, 0.0], [0.0, -1.0, 0.0], [1.0, 1.0, 0.0]], None, 2);
        for (curve, q, a) in [(&rational, [0.4, 0.1, -0.3], -0.09), (&rational, [-2.0, 3.0, 1.0], 0.0), (&planar, [0.0, 0.4, 0.0], -0.16)] {
            let (numerator, roundoff, w2) = curve.offset_square_numerator(&q, a).expect("a whole curve caches its expansion");
            // A bound of a few hundred ulps of the numerator's scale, not a
            // vacuous one.
            assert!(roundoff > 0.0 && roundoff < 1e-12 * numerator.max_abs().max(1.0), "{roundoff}");
            for i in 0..=16 {
                let t = i as f64 / 16.0;
                // Independently: |P(t) - q|² + a from the point, times W².
                let w = curve.weight().eval(t);
                let want = (crate::math::dist(&curve.eval(t), &q).powi(2) + a) * w * w;
                assert!((numerator.eval(t) - want).abs() <= roundoff + 1e-14 * want.abs().max(1.0), "at {t}");
                assert!((w2.eval(t) - w * w).abs() <= 1e-14 * w * w);
            }
        }
        // A restricted piece forms its offsets directly.
        assert!(rational.restrict(0.2, 0.4).offset_square_numerator(&[0.0; 3], 0.0).is_none());
    }

    #[test]
    fn polynomial_curve_keeps_a_constant_weight() {
        let c = RationalBezierCurve::new(&[[0.0, 0.0, 0.0], [1.0, 2.0, 0.0], [2.0, 0.0, 0.0]], Some(&[2.0, 2.0, 2.0]), 2);
        assert!(c.is_polynomial());
        assert_eq!(c.hodograph_numerators()[0].degree(), 1);
        assert_eq!(c.eval(0.5), [1.0, 1.0, 0.0]);
    }
}
