//! Rational functions N(t)/W(t) with a positive Bernstein denominator.
//!
//! A rational Bézier quantity (a coordinate, a signed distance f = d/g as in
//! equation 6 of the paper) is kept as a numerator/denominator pair. Its
//! derivative has the quotient-rule numerator of equation 7,
//!
//! ```text
//! (N/W)' = (N'W - NW') / W²,
//! ```
//!
//! and since W > 0 the zeros and signs of (N/W)' are those of N'W - NW'
//! (degree deg N + deg W - 1, or deg N - 1 when W is a constant).

use super::Bernstein;

/// N(t) / W(t) on \[0, 1\], W > 0 there.
#[derive(Clone, Debug, PartialEq)]
pub struct RationalBernstein {
    /// Numerator N.
    pub num: Bernstein,
    /// Denominator W (positive on \[0, 1\]).
    pub den: Bernstein,
}

impl RationalBernstein {
    /// N/W from its two parts.
    pub fn new(num: Bernstein, den: Bernstein) -> Self {
        Self { num, den }
    }

    /// N(t)/W(t).
    pub fn eval(&self, t: f64) -> f64 {
        self.num.eval(t) / self.den.eval(t)
    }

    /// The numerator N'W - NW' of the derivative (equation 7 of the paper).
    pub fn derivative_numerator(&self) -> Bernstein {
        quotient_rule_numerator(&self.num, &self.den)
    }
}

/// N'W - NW', the numerator of (N/W)'. When W is a constant (degree 0, the
/// polynomial case) this is N'·W at degree deg N - 1.
pub fn quotient_rule_numerator(num: &Bernstein, den: &Bernstein) -> Bernstein {
    if den.degree() == 0 {
        return num.derivative().scale(den.coeffs()[0]);
    }
    num.derivative().mul(den).sub(&num.mul(&den.derivative()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quotient_rule_matches_finite_differences() {
        let f = RationalBernstein::new(Bernstein::new(&[1.0, -2.0, 0.5, 3.0]), Bernstein::new(&[1.0, 0.3, 2.0, 0.7]));
        let d = f.derivative_numerator();
        let h = 1e-6;
        for i in 1..10 {
            let t = i as f64 / 10.0;
            let fd = (f.eval(t + h) - f.eval(t - h)) / (2.0 * h);
            let w = f.den.eval(t);
            assert!((d.eval(t) / (w * w) - fd).abs() < 1e-6, "t={t}");
        }
    }
}
