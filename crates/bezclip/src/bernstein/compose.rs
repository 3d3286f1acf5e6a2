//! Composition of a Bernstein polynomial with polynomial arguments.
//!
//! For f(s) = Σ_{k=0..m} c_k B_k^m(s) and two polynomials u(t), v(t) (any
//! Bernstein degrees), the *homogeneous composition* is
//!
//! ```text
//! f[u, v](t) = Σ_k c_k C(m,k) u(t)^k v(t)^(m-k).
//! ```
//!
//! It is computed by de Casteljau's algorithm with polynomial arguments:
//! b_k⁽⁰⁾ = c_k (constants) and
//!
//! ```text
//! b_k⁽ʳ⁾ = v · b_k⁽ʳ⁻¹⁾ + u · b_{k+1}⁽ʳ⁻¹⁾,   f[u, v] = b_0⁽ᵐ⁾,
//! ```
//!
//! which is the ordinary de Casteljau step with (1 - s, s) replaced by
//! (v, u). Every step is a toolkit product and sum, so the result is a
//! [`Bernstein`] polynomial of degree m · max(deg u, deg v). Special cases:
//!
//! - [`compose`]: f∘s with u = s, v = 1 - s (an ordinary composition);
//! - [`compose_rational`]: D^m · f(N/D) with u = N, v = D - N, the
//!   numerator of f evaluated at a rational argument N/D over the common
//!   denominator D^m (the metaball field along a rational curve);
//! - [`compose_homogeneous`]: u, v given directly, when D - N is known more
//!   accurately than by subtraction (e.g. v = -(sphere test numerator)).
//!
//! The identities hold for all t (they are polynomial identities; nothing
//! requires s(t) to stay in \[0, 1\]). In floating point the cost is
//! O(m²) products and the rounding error is that of the products and sums
//! (a few ulps of the largest term per step; all terms are non-negative
//! combinations when u, v and the c_k are).

use super::Bernstein;

/// Σ_k c_k C(m,k) u^k v^(m-k) for f = Σ c_k B_k^m: de Casteljau with the
/// polynomial arguments (v, u) in place of (1 - s, s). Degree
/// m · max(deg u, deg v) (0 for a constant f).
pub fn compose_homogeneous(f: &Bernstein, u: &Bernstein, v: &Bernstein) -> Bernstein {
    let m = f.degree();
    let mut b: Vec<Bernstein> = f.coeffs().iter().map(|&c| Bernstein::new(&[c])).collect();
    for r in 1..=m {
        for k in 0..=m - r {
            b[k] = b[k].mul(v).add(&b[k + 1].mul(u));
        }
    }
    b.swap_remove(0)
}

/// f∘s: the polynomial t ↦ f(s(t)), degree deg f · deg s.
///
/// ```
/// use bezclip::bernstein::Bernstein;
/// use bezclip::bernstein::compose::compose;
/// let f = Bernstein::new(&[1.0, -2.0, 0.5]);
/// let s = Bernstein::new(&[0.2, 1.3]);
/// let g = compose(&f, &s);
/// assert!((g.eval(0.4) - f.eval(s.eval(0.4))).abs() < 1e-14);
/// ```
pub fn compose(f: &Bernstein, s: &Bernstein) -> Bernstein {
    let one_minus = Bernstein::constant(1.0, 0).sub(s);
    compose_homogeneous(f, s, &one_minus)
}

/// D^m · f(N/D) as one polynomial (degree m · max(deg N, deg D)), for
/// f of degree m: the numerator of f at the rational argument N/D over the
/// common denominator D^m.
pub fn compose_rational(f: &Bernstein, num: &Bernstein, den: &Bernstein) -> Bernstein {
    compose_homogeneous(f, num, &den.sub(num))
}

/// The bivariate [`compose_homogeneous`]: Σ_k c_k C(m,k) u^k v^(m-k) for
/// f = Σ c_k B_k^m and tensor-product polynomials u(s, t), v(s, t), by de
/// Casteljau with the polynomial arguments (v, u). Degrees
/// m · (max deg_u, max deg_v) of u and v (the metaball field on a patch:
/// u = A/R², v = -N/R², u + v = W²).
pub fn compose_homogeneous2(
    f: &Bernstein,
    u: &super::bivariate::Bernstein2,
    v: &super::bivariate::Bernstein2,
) -> super::bivariate::Bernstein2 {
    use super::bivariate::Bernstein2;
    let m = f.degree();
    let mut b: Vec<Bernstein2> = f.coeffs().iter().map(|&c| Bernstein2::constant(c, 0, 0)).collect();
    for r in 1..=m {
        for k in 0..=m - r {
            b[k] = b[k].mul(v).add(&b[k + 1].mul(u));
        }
    }
    b.swap_remove(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn composition_matches_pointwise_evaluation() {
        let f = Bernstein::new(&[1.0, 5.0 / 27.0, 0.0, 0.0]);
        let s = Bernstein::new(&[0.3, -0.4, 1.2, 0.9, 0.1]);
        let g = compose(&f, &s);
        assert_eq!(g.degree(), 12);
        for i in 0..=20 {
            let t = i as f64 / 20.0;
            assert!((g.eval(t) - f.eval(s.eval(t))).abs() < 1e-13, "t={t}");
        }
    }

    #[test]
    fn rational_composition_clears_the_denominator() {
        let f = Bernstein::new(&[0.7, -1.0, 2.0, 0.25]);
        let n = Bernstein::new(&[0.5, 2.0, -0.3]);
        let d = Bernstein::new(&[1.0, 0.6, 1.4]);
        let g = compose_rational(&f, &n, &d);
        for i in 0..=20 {
            let t = i as f64 / 20.0;
            let dd = d.eval(t);
            let want = dd.powi(3) * f.eval(n.eval(t) / dd);
            assert!((g.eval(t) - want).abs() < 1e-12, "t={t}");
        }
    }

    #[test]
    fn constant_and_linear_outer_polynomials() {
        let s = Bernstein::new(&[0.1, 0.9, 0.4]);
        assert_eq!(compose(&Bernstein::new(&[2.5]), &s).coeffs(), &[2.5]);
        let g = compose(&Bernstein::new(&[1.0, 3.0]), &s);
        for i in 0..=10 {
            let t = i as f64 / 10.0;
            assert!((g.eval(t) - (1.0 + 2.0 * s.eval(t))).abs() < 1e-14);
        }
    }

    #[test]
    fn bivariate_homogeneous_composition() {
        use crate::bernstein::bivariate::Bernstein2;
        let f = Bernstein::new(&[1.0, 5.0 / 27.0, 0.0, 0.0]);
        let u = Bernstein2::new(1, 2, vec![0.1, 0.4, 0.3, 0.7, 0.2, 0.5]);
        let v = Bernstein2::new(2, 1, vec![0.9, 0.6, 0.2, 0.8, 0.3, 0.4]);
        let g = compose_homogeneous2(&f, &u, &v);
        assert_eq!((g.degree_u(), g.degree_v()), (6, 6));
        for (s, t) in [(0.0, 0.0), (0.3, 0.8), (1.0, 0.25), (0.6, 0.6)] {
            let (a, b) = (u.eval(s, t), v.eval(s, t));
            let want = a.powi(0) * b.powi(3) + 5.0 / 27.0 * 3.0 * a * b * b;
            assert!((g.eval(s, t) - want).abs() < 1e-14, "{s} {t}");
        }
    }
}
