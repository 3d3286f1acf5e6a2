//! Tensor-product Bernstein polynomials on \[0, 1\]².
//!
//! ```text
//! p(u, v) = Σ_{i=0..m} Σ_{j=0..n} c_ij B_i^m(u) B_j^n(v)
//! ```
//!
//! Index i runs with u (degree m), j with v (degree n); coefficients are
//! stored row-major, `c[i * (n + 1) + j]`. The control net (i/m, j/n, c_ij)
//! bounds the graph, so min/max of the coefficients bound p on the square.

use super::{binomial, Bernstein};

/// A polynomial in (u, v) on \[0, 1\]² in the tensor-product Bernstein basis.
#[derive(Clone, Debug, PartialEq)]
pub struct Bernstein2 {
    degree_u: usize,
    degree_v: usize,
    coeffs: Vec<f64>,
}

impl Bernstein2 {
    /// From row-major coefficients, (degree_u + 1) × (degree_v + 1).
    ///
    /// # Panics
    /// If the length does not fit the degrees.
    pub fn new(degree_u: usize, degree_v: usize, coeffs: Vec<f64>) -> Self {
        assert_eq!(coeffs.len(), (degree_u + 1) * (degree_v + 1), "coefficient count does not fit the degrees");
        Self { degree_u, degree_v, coeffs }
    }

    /// The constant `value` at degrees (m, n).
    pub fn constant(value: f64, degree_u: usize, degree_v: usize) -> Self {
        Self::new(degree_u, degree_v, vec![value; (degree_u + 1) * (degree_v + 1)])
    }

    /// Degree in u.
    pub fn degree_u(&self) -> usize {
        self.degree_u
    }

    /// Degree in v.
    pub fn degree_v(&self) -> usize {
        self.degree_v
    }

    /// Row-major coefficients.
    pub fn coeffs(&self) -> &[f64] {
        &self.coeffs
    }

    /// c_ij.
    pub fn coeff(&self, i: usize, j: usize) -> f64 {
        self.coeffs[i * (self.degree_v + 1) + j]
    }

    /// p(u, v): de Casteljau in v along each row, then in u.
    pub fn eval(&self, u: f64, v: f64) -> f64 {
        let nv = self.degree_v + 1;
        let col: Vec<f64> = (0..=self.degree_u).map(|i| Bernstein::new(&self.coeffs[i * nv..(i + 1) * nv]).eval(v)).collect();
        Bernstein::new(&col).eval(u)
    }

    /// The univariate polynomial in u along the row of fixed v (an iso-curve).
    pub fn at_v(&self, v: f64) -> Bernstein {
        let nv = self.degree_v + 1;
        let col: Vec<f64> = (0..=self.degree_u).map(|i| Bernstein::new(&self.coeffs[i * nv..(i + 1) * nv]).eval(v)).collect();
        Bernstein::new(&col)
    }

    /// The univariate polynomial in v along fixed u.
    pub fn at_u(&self, u: f64) -> Bernstein {
        let nv = self.degree_v + 1;
        let row: Vec<f64> = (0..nv)
            .map(|j| {
                let col: Vec<f64> = (0..=self.degree_u).map(|i| self.coeffs[i * nv + j]).collect();
                Bernstein::new(&col).eval(u)
            })
            .collect();
        Bernstein::new(&row)
    }

    /// p restricted to \[u0, u1\] × \[v0, v1\], reparametrized to \[0, 1\]².
    pub fn restrict(&self, u0: f64, u1: f64, v0: f64, v1: f64) -> Bernstein2 {
        let (m, n) = (self.degree_u, self.degree_v);
        let nv = n + 1;
        let mut c = self.coeffs.clone();
        if v0 > 0.0 || v1 < 1.0 {
            for i in 0..=m {
                super::restrict_in_place(&mut c[i * nv..(i + 1) * nv], v0, v1);
            }
        }
        if u0 > 0.0 || u1 < 1.0 {
            let mut col = vec![0.0; m + 1];
            for j in 0..nv {
                for i in 0..=m {
                    col[i] = c[i * nv + j];
                }
                super::restrict_in_place(&mut col, u0, u1);
                for i in 0..=m {
                    c[i * nv + j] = col[i];
                }
            }
        }
        Bernstein2 { degree_u: m, degree_v: n, coeffs: c }
    }

    /// ∂p/∂u at degrees (m - 1, n).
    pub fn derivative_u(&self) -> Bernstein2 {
        let (m, n) = (self.degree_u, self.degree_v);
        if m == 0 {
            return Bernstein2::constant(0.0, 0, n);
        }
        let nv = n + 1;
        let mut c = Vec::with_capacity(m * nv);
        for i in 0..m {
            for j in 0..nv {
                c.push(m as f64 * (self.coeffs[(i + 1) * nv + j] - self.coeffs[i * nv + j]));
            }
        }
        Bernstein2::new(m - 1, n, c)
    }

    /// ∂p/∂v at degrees (m, n - 1).
    pub fn derivative_v(&self) -> Bernstein2 {
        let (m, n) = (self.degree_u, self.degree_v);
        if n == 0 {
            return Bernstein2::constant(0.0, m, 0);
        }
        let nv = n + 1;
        let mut c = Vec::with_capacity((m + 1) * n);
        for i in 0..=m {
            for j in 0..n {
                c.push(n as f64 * (self.coeffs[i * nv + j + 1] - self.coeffs[i * nv + j]));
            }
        }
        Bernstein2::new(m, n - 1, c)
    }

    /// p · q at degrees (m + m', n + n').
    pub fn mul(&self, other: &Bernstein2) -> Bernstein2 {
        let (m1, n1, m2, n2) = (self.degree_u, self.degree_v, other.degree_u, other.degree_v);
        let (m, n) = (m1 + m2, n1 + n2);
        let mut c = vec![0.0; (m + 1) * (n + 1)];
        for i1 in 0..=m1 {
            for j1 in 0..=n1 {
                let a = binomial(m1, i1) * binomial(n1, j1) * self.coeff(i1, j1);
                if a == 0.0 {
                    continue;
                }
                for i2 in 0..=m2 {
                    for j2 in 0..=n2 {
                        c[(i1 + i2) * (n + 1) + j1 + j2] += a * binomial(m2, i2) * binomial(n2, j2) * other.coeff(i2, j2);
                    }
                }
            }
        }
        for i in 0..=m {
            for j in 0..=n {
                c[i * (n + 1) + j] /= binomial(m, i) * binomial(n, j);
            }
        }
        Bernstein2::new(m, n, c)
    }

    /// The same polynomial at degrees (m + ru, n + rv).
    pub fn elevate(&self, ru: usize, rv: usize) -> Bernstein2 {
        let ones = Bernstein2::constant(1.0, ru, rv);
        if ru == 0 && rv == 0 {
            return self.clone();
        }
        self.mul(&ones)
    }

    /// p + s·q at the larger degrees.
    pub fn add_scaled(&self, other: &Bernstein2, s: f64) -> Bernstein2 {
        let m = self.degree_u.max(other.degree_u);
        let n = self.degree_v.max(other.degree_v);
        let a = self.elevate(m - self.degree_u, n - self.degree_v);
        let b = other.elevate(m - other.degree_u, n - other.degree_v);
        let c = a.coeffs.iter().zip(&b.coeffs).map(|(x, y)| x + s * y).collect();
        Bernstein2::new(m, n, c)
    }

    /// p + q.
    pub fn add(&self, other: &Bernstein2) -> Bernstein2 {
        self.add_scaled(other, 1.0)
    }

    /// p - q.
    pub fn sub(&self, other: &Bernstein2) -> Bernstein2 {
        self.add_scaled(other, -1.0)
    }

    /// s·p.
    pub fn scale(&self, s: f64) -> Bernstein2 {
        Bernstein2::new(self.degree_u, self.degree_v, self.coeffs.iter().map(|c| c * s).collect())
    }

    /// (min c_ij, max c_ij): bounds of p on the square.
    pub fn bounds(&self) -> (f64, f64) {
        super::coeff_bounds(&self.coeffs)
    }

    /// The u-projection of the control net: for each i, (min_j c_ij, max_j c_ij),
    /// the band that bivariate clipping in u intersects with the axis.
    pub fn u_envelope(&self) -> (Vec<f64>, Vec<f64>) {
        let nv = self.degree_v + 1;
        (0..=self.degree_u).map(|i| super::coeff_bounds(&self.coeffs[i * nv..(i + 1) * nv])).unzip()
    }

    /// The v-projection of the control net: for each j, (min_i c_ij, max_i c_ij).
    pub fn v_envelope(&self) -> (Vec<f64>, Vec<f64>) {
        let nv = self.degree_v + 1;
        (0..nv)
            .map(|j| {
                (0..=self.degree_u)
                    .map(|i| self.coeffs[i * nv + j])
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)))
            })
            .unzip()
    }
}

/// The tensor product p(u)·q(v) of two univariate polynomials.
pub fn tensor(p: &Bernstein, q: &Bernstein) -> Bernstein2 {
    let mut c = Vec::with_capacity(p.coeffs().len() * q.coeffs().len());
    for a in p.coeffs() {
        for b in q.coeffs() {
            c.push(a * b);
        }
    }
    Bernstein2::new(p.degree(), q.degree(), c)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Bernstein2 {
        Bernstein2::new(2, 1, vec![1.0, -0.5, 0.3, 2.0, -1.2, 0.8])
    }

    #[test]
    fn eval_restrict_product_derivatives() {
        let p = sample();
        let q = tensor(&Bernstein::new(&[0.5, 1.5]), &Bernstein::new(&[2.0, -1.0, 0.25]));
        let pq = p.mul(&q);
        let r = p.restrict(0.2, 0.7, 0.1, 0.9);
        let du = p.derivative_u();
        let dv = p.derivative_v();
        let h = 1e-6;
        for (u, v) in [(0.1, 0.2), (0.5, 0.5), (0.9, 0.33), (0.0, 1.0)] {
            assert!((pq.eval(u, v) - p.eval(u, v) * q.eval(u, v)).abs() < 1e-12);
            assert!((r.eval(u, v) - p.eval(0.2 + 0.5 * u, 0.1 + 0.8 * v)).abs() < 1e-12);
            let fu = (p.eval(u + h, v) - p.eval(u - h, v)) / (2.0 * h);
            let fv = (p.eval(u, v + h) - p.eval(u, v - h)) / (2.0 * h);
            assert!((du.eval(u, v) - fu).abs() < 1e-6 && (dv.eval(u, v) - fv).abs() < 1e-6);
            assert!((p.at_v(v).eval(u) - p.eval(u, v)).abs() < 1e-13);
            assert!((p.at_u(u).eval(v) - p.eval(u, v)).abs() < 1e-13);
            let e = p.elevate(2, 3);
            assert!((e.eval(u, v) - p.eval(u, v)).abs() < 1e-12);
        }
    }
}
