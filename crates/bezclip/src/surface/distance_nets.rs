//! The squared-distance nets of a patch, formed once for every center:
//! the sphere test of equation 11 (`touches`, first contact's sub-patches)
//! and the nets of the point search (|X - qW|² and W²) become one linear
//! combination of five nets per center. See [`DistanceNets`].

use crate::bernstein::bivariate::Bernstein2;
use crate::bernstein::FORMATION_ULPS;
use crate::math::{self, Vec3};
use crate::shape::Sphere;
use crate::surface::RationalBezierSurface;

/// The sphere-test numerator of equation 11 for every ball at once. With
/// Y_c = X_c - o_c·W (the patch about the middle o of its box) and
/// d = m - o for a ball (m, R),
///
/// ```text
/// N_e = Σ_c (Y_c - d_c W)² - R² W² = A - 2 Σ_c d_c B_c + (|d|² - R²) W²,
/// A = Σ_c Y_c²,  B_c = Y_c W,
/// ```
///
/// formed by toolkit products (degrees (2m, 2n)) for a whole patch; a
/// sub-patch's are its parent's restricted to the sub-box (restriction
/// commutes with products) and moved to the sub-patch's own middle o' by
/// the same identity with δ = o' - o (A' = A - 2 δ·B + |δ|² W²,
/// B' = B - δ W²). A ball then costs one linear combination of their
/// coefficients. Each of A, B_c, W² carries an absolute bound of its
/// coefficients' errors: the products' roundoff at formation (products of
/// coefficient bounds bound the coefficients of products, F·ε·K per term,
/// F = [`FORMATION_ULPS`], K = (m+1)(n+1) + 8), grown at every restriction
/// by 4·(2m + 2n)·ε·max|p| and at every move by 4·ε of the magnitudes
/// combined. "Every coefficient of N_e above its error bound" proves
/// |S - m| > R on the whole sub-patch, as in
/// [`crate::query::touches::touches_surface_sphere::patch_may_touch_sphere`].
#[derive(Clone, Debug)]
pub struct DistanceNets {
    origin: Vec3,
    a: Bernstein2,
    b: [Bernstein2; 3],
    w2: Bernstein2,
    /// Largest |coefficient| of A, B_c, W².
    a_max: f64,
    b_max: [f64; 3],
    w2_max: f64,
    /// Absolute error bounds of the coefficients of A, B_c, W².
    a_err: f64,
    b_err: [f64; 3],
    w2_err: f64,
}

impl DistanceNets {
    fn with_polynomials(origin: Vec3, a: Bernstein2, b: [Bernstein2; 3], w2: Bernstein2, a_err: f64, b_err: [f64; 3], w2_err: f64) -> Self {
        let (a_max, w2_max) = (a.max_abs(), w2.max_abs());
        let b_max = std::array::from_fn(|c| b[c].max_abs());
        Self { origin, a, b, w2, a_max, b_max, w2_max, a_err, b_err, w2_err }
    }

    /// The nets of `patch` about `origin` (four toolkit products).
    pub fn new(patch: &RationalBezierSurface, origin: &Vec3) -> Self {
        let (du, dv) = (2 * patch.degree_u(), 2 * patch.degree_v());
        let x = patch.numerators();
        let w = patch.weight();
        let y: [Bernstein2; 3] = std::array::from_fn(|c| x[c].add_scaled(w, -origin[c]));
        let wmax = w.max_abs();
        let ym: [f64; 3] = std::array::from_fn(|c| y[c].max_abs());
        let ybm: [f64; 3] = std::array::from_fn(|c| x[c].max_abs() + origin[c].abs() * wmax);
        let k = ((patch.degree_u() + 1) * (patch.degree_v() + 1) + 8) as f64;
        let fe = FORMATION_ULPS * f64::EPSILON;
        let a = y[0].mul(&y[0]).add(&y[1].mul(&y[1])).add(&y[2].mul(&y[2])).elevate_to(du, dv);
        let (b, w2) = if patch.is_polynomial() {
            // W is the constant w: B_c = w·Y_c and W² = w², elevated by the
            // toolkit.
            let w0 = w.coeffs()[0];
            (std::array::from_fn(|c| y[c].scale(w0).elevate_to(du, dv)), Bernstein2::constant(w0 * w0, du, dv))
        } else {
            (std::array::from_fn(|c| y[c].mul(w).elevate_to(du, dv)), w.mul(w).elevate_to(du, dv))
        };
        let a_err = fe * (2.0 * (0..3).map(|c| ym[c] * ybm[c]).sum::<f64>() + k * ym.iter().map(|v| v * v).sum::<f64>());
        let b_err = std::array::from_fn(|c| fe * k * (ym[c] + ybm[c]) * wmax);
        let w2_err = fe * k * wmax * wmax;
        Self::with_polynomials(*origin, a, b, w2, a_err, b_err, w2_err)
    }

    /// The test of the sub-patch on \[u0, u1\] × \[v0, v1\] (local
    /// parameters) about `origin`, from this one (see the type's doc).
    pub fn restrict(&self, u0: f64, u1: f64, v0: f64, v1: f64, origin: &Vec3) -> Self {
        let eps = f64::EPSILON;
        let grow = 4.0 * (self.a.degree_u() + self.a.degree_v()) as f64 * eps;
        let a = self.a.restrict(u0, u1, v0, v1);
        let b: [Bernstein2; 3] = std::array::from_fn(|c| self.b[c].restrict(u0, u1, v0, v1));
        // A polynomial patch's W² is a constant: restricting it changes nothing.
        let w2 = if self.constant_weight() { self.w2.clone() } else { self.w2.restrict(u0, u1, v0, v1) };
        let (am, wm) = (a.max_abs(), w2.max_abs());
        let bm: [f64; 3] = std::array::from_fn(|c| b[c].max_abs());
        let d = math::sub(origin, &self.origin);
        let dd = math::dot(&d, &d);
        let w2_err = self.w2_err + grow * wm;
        let b_err_r: [f64; 3] = std::array::from_fn(|c| self.b_err[c] + grow * bm[c]);
        let a_err_r = self.a_err + grow * am;
        let a_err = a_err_r
            + (0..3).map(|c| 2.0 * d[c].abs() * b_err_r[c]).sum::<f64>()
            + dd * w2_err
            + 4.0 * eps * (am + (0..3).map(|c| 2.0 * d[c].abs() * bm[c]).sum::<f64>() + dd * wm);
        let b_err = std::array::from_fn(|c| b_err_r[c] + d[c].abs() * w2_err + 4.0 * eps * (bm[c] + d[c].abs() * wm));
        // The move to `origin` in place: A' = A - 2 δ·B + |δ|² W², B' = B - δ W²
        // (all nets at the same degrees).
        let (mut a, mut b) = (a, b);
        {
            let w = w2.coeffs();
            let [b0, b1, b2] = &mut b;
            let (b0, b1, b2) = (b0.coeffs_mut(), b1.coeffs_mut(), b2.coeffs_mut());
            for (k, x) in a.coeffs_mut().iter_mut().enumerate() {
                *x += -2.0 * (d[0] * b0[k] + d[1] * b1[k] + d[2] * b2[k]) + dd * w[k];
                b0[k] -= d[0] * w[k];
                b1[k] -= d[1] * w[k];
                b2[k] -= d[2] * w[k];
            }
        }
        Self::with_polynomials(*origin, a, b, w2, a_err, b_err, w2_err)
    }

    /// The error bound of every coefficient of N_e for a ball about
    /// `center` of radius r (the type's doc).
    pub fn numerator_error(&self, center: &Vec3, r: f64) -> f64 {
        let d = math::sub(center, &self.origin);
        let (r2, d2) = (r * r, math::dot(&d, &d));
        let eps = f64::EPSILON;
        self.a_err
            + (d2 + r2) * self.w2_err
            + (0..3).map(|c| 2.0 * d[c].abs() * self.b_err[c]).sum::<f64>()
            + 4.0 * eps * (self.a_max + (0..3).map(|c| 2.0 * d[c].abs() * self.b_max[c]).sum::<f64>() + (d2 + r2) * self.w2_max)
    }

    /// The coefficients of N_e for the ball about `center` of radius r, in
    /// order.
    fn numerator<'a>(&'a self, center: &Vec3, r: f64) -> impl Iterator<Item = f64> + 'a {
        let d = math::sub(center, &self.origin);
        let c_w = math::dot(&d, &d) - r * r;
        let (e0, e1, e2) = (2.0 * d[0], 2.0 * d[1], 2.0 * d[2]);
        let [b0, b1, b2] = &self.b;
        let b = b0.coeffs().iter().zip(b1.coeffs()).zip(b2.coeffs());
        self.a.coeffs().iter().zip(self.w2.coeffs()).zip(b).map(move |((a, w), ((x, y), z))| a + c_w * w - e0 * x - e1 * y - e2 * z)
    }

    /// False proves |S - ball.center| > ball.radius on the whole sub-patch
    /// (every coefficient of N_e above its error bound; stops at the first
    /// that is not).
    pub fn may_meet(&self, ball: &Sphere) -> bool {
        let err = self.numerator_error(&ball.center, ball.radius);
        self.numerator(&ball.center, ball.radius).any(|x| x <= err)
    }

    /// |X - qW|² (N_e for r = 0, degrees (2m, 2n)) and the error bound of
    /// its coefficients.
    pub fn squared_offset(&self, q: &Vec3) -> (Bernstein2, f64) {
        let c = self.numerator(q, 0.0).collect();
        (Bernstein2::new(self.a.degree_u(), self.a.degree_v(), c), self.numerator_error(q, 0.0))
    }

    /// True when W² is one constant (a polynomial patch, and its sub-patches).
    fn constant_weight(&self) -> bool {
        self.w2.coeffs().iter().all(|&c| c == self.w2.coeffs()[0])
    }

    /// W² (a (0, 0) constant when every coefficient is one value: a
    /// polynomial patch).
    pub fn weight_squared(&self) -> Bernstein2 {
        if self.constant_weight() {
            Bernstein2::constant(self.w2.coeffs()[0], 0, 0)
        } else {
            self.w2.clone()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn patch() -> RationalBezierSurface {
        let pts: Vec<Vec<Vec3>> = (0..4)
            .map(|i| (0..3).map(|j| [i as f64 * 0.7 - 1.0, j as f64 * 0.9 - 0.8, ((i * 3 + j * 5) % 7) as f64 * 0.15]).collect())
            .collect();
        let w: Vec<Vec<f64>> = (0..4).map(|i| (0..3).map(|j| 0.5 + ((i + 2 * j) % 4) as f64 * 0.4).collect()).collect();
        RationalBezierSurface::new(&pts, Some(&w))
    }

    /// Every net of `derived` within the two error bounds of `fresh`'s.
    fn assert_same_nets(derived: &DistanceNets, fresh: &DistanceNets) {
        let close = |x: &Bernstein2, y: &Bernstein2, err: f64| x.coeffs().iter().zip(y.coeffs()).all(|(a, b)| (a - b).abs() <= err + 1e-14);
        assert!(close(&derived.a, &fresh.a, derived.a_err + fresh.a_err));
        for c in 0..3 {
            assert!(close(&derived.b[c], &fresh.b[c], derived.b_err[c] + fresh.b_err[c]));
        }
        assert!(close(&derived.w2, &fresh.w2, derived.w2_err + fresh.w2_err));
    }

    #[test]
    fn a_derived_test_is_the_fresh_one() {
        let p = patch();
        let root = DistanceNets::new(&p, &[0.1, -0.2, 0.3]);
        let sub = p.restrict(0.25, 0.5, 0.5, 1.0);
        let o = [-0.4, 0.3, 0.2];
        let derived = root.restrict(0.25, 0.5, 0.5, 1.0, &o);
        let fresh = DistanceNets::new(&sub, &o);
        assert_same_nets(&derived, &fresh);
    }

    #[test]
    fn a_derived_test_of_a_polynomial_patch_is_the_fresh_one() {
        let pts: Vec<Vec<Vec3>> =
            (0..4).map(|i| (0..4).map(|j| [i as f64 * 0.5, j as f64 * 0.4, ((i * 5 + j * 3) % 4) as f64 * 0.2]).collect()).collect();
        let p = RationalBezierSurface::new(&pts, None);
        let o = [0.3, 0.5, 0.1];
        let derived = DistanceNets::new(&p, &[0.1, -0.2, 0.3]).restrict(0.5, 0.75, 0.25, 0.5, &o);
        let fresh = DistanceNets::new(&p.restrict(0.5, 0.75, 0.25, 0.5), &o);
        assert_same_nets(&derived, &fresh);
    }

    #[test]
    fn the_test_never_rules_out_a_ball_that_meets_the_patch() {
        let p = patch();
        let sub = p.restrict(0.25, 0.5, 0.5, 1.0);
        let derived = DistanceNets::new(&p, &[0.0; 3]).restrict(0.25, 0.5, 0.5, 1.0, &[-0.4, 0.3, 0.2]);
        for k in 0..200 {
            let (u, v) = ((k % 13) as f64 / 12.0, (k / 13 % 16) as f64 / 15.0);
            let x = sub.eval(u, v);
            let c = [x[0] + 0.3, x[1] - 0.1, x[2] + 0.2];
            let touching = Sphere { center: c, radius: math::dist(&x, &c) };
            assert!(derived.may_meet(&touching), "ball through S({u}, {v}) ruled out");
        }
    }

    #[test]
    fn the_squared_offset_is_the_direct_one() {
        let pts: Vec<Vec<Vec3>> =
            (0..4).map(|i| (0..3).map(|j| [3.0 + i as f64 * 0.4, -2.0 + j as f64 * 0.5, ((i * j) as f64).sin() * 0.3]).collect()).collect();
        let w: Vec<Vec<f64>> = (0..4).map(|i| (0..3).map(|j| 0.5 + 0.3 * ((i + 2 * j) % 3) as f64).collect()).collect();
        for weights in [None, Some(&w[..])] {
            let patch = RationalBezierSurface::new(&pts, weights);
            let (lo, hi) = patch.control_box();
            let nets = DistanceNets::new(&patch, &math::midpoint(&lo, &hi));
            let q = [3.5, -1.6, 0.4];
            let (d2, err) = nets.squared_offset(&q);
            let w2 = nets.weight_squared();
            assert_eq!(weights.is_none(), w2.degree_u() == 0);
            for (u, v) in [(0.0, 0.0), (0.3, 0.7), (0.9, 0.1), (1.0, 1.0)] {
                let s = patch.eval(u, v);
                let ww = patch.weight().eval(u, v);
                let want = ((s[0] - q[0]).powi(2) + (s[1] - q[1]).powi(2) + (s[2] - q[2]).powi(2)) * ww * ww;
                assert!((d2.eval(u, v) - want).abs() <= 1e-12, "{u} {v}: {} vs {want}", d2.eval(u, v));
                assert!((w2.eval(u, v) - ww * ww).abs() <= 1e-12);
            }
            // A bound of a few hundred ulps of the squared sizes: the tests stay sharp.
            assert!(err > 0.0 && err < 1e-11, "{err}");
        }
    }
}
