//! The squared-distance nets of a patch, formed once for every center.
//!
//! With the patch S = X / W and any center c, the numerator of
//! |S - c|² - R² (equation 11) expands about a fixed origin o of the patch
//! (its first corner, so that every magnitude is of the patch's size):
//!
//! ```text
//! |X - cW|² - R²W² = A - 2 Σ_k c'_k B_k + (|c'|² - R²) C,   c' = c - o,
//! A = |X - oW|²,   B_k = (X_k - o_k W) W,   C = W²          (degrees (2m, 2n))
//! ```
//!
//! A, B_k and C are toolkit products ([`dot`], [`Bernstein2::mul`]) formed
//! once per patch ([`DistanceNets::new`]); a center then costs one linear
//! combination of five nets, 5 (2m + 1)(2n + 1) multiply-adds, instead of
//! four products of the patch's nets.
//!
//! # Roundoff
//! With M_k >= max |X_k - o_k W| + max (|X_k| + |o_k| W) (the size of the
//! shifted numerators and of their formation error), W_max = max W and
//! K = (m + 1)(n + 1) + 4 terms per product coefficient, every coefficient
//! of the combination is within
//!
//! ```text
//! ρ = (F (K + 2) + 5) ε (Σ_k (M_k + |c'_k| W_max)² + R² W_max²)
//! ```
//!
//! of the exact one (F = [`FORMATION_ULPS`]): the products' formation, the
//! shift by o and the five-term sum, each bounded by products of the
//! coefficient magnitudes ([`DistanceNets::roundoff`]).

use crate::bernstein::bivariate::{dot, Bernstein2};
use crate::math::Vec3;
use crate::query::curve_roots::FORMATION_ULPS;
use crate::surface::RationalBezierSurface;

/// A, B_k, C of one patch about its origin o (module doc).
#[derive(Clone, Debug)]
pub struct DistanceNets {
    corners: [Vec3; 4],
    origin: Vec3,
    degree_u: usize,
    degree_v: usize,
    a: Vec<f64>,
    b: [Vec<f64>; 3],
    c: Vec<f64>,
    /// W² at its own degrees ((0, 0) for a polynomial patch).
    w2: Bernstein2,
    /// M_k of the module doc.
    sizes: [f64; 3],
    w_max: f64,
    /// (F (K + 2) + 5) ε.
    ulps: f64,
}

impl DistanceNets {
    /// Forms the nets of `patch` (four toolkit products).
    pub fn new(patch: &RationalBezierSurface) -> Self {
        let corners = patch.corners();
        let origin = corners[0];
        let x = patch.numerators();
        let w = patch.weight();
        let shifted: [Bernstein2; 3] = std::array::from_fn(|k| x[k].add_scaled(w, -origin[k]));
        let a = dot(&shifted, &shifted);
        let b: [Bernstein2; 3] = std::array::from_fn(|k| shifted[k].mul(w));
        // At the degrees of A (a polynomial patch keeps W at degree (0, 0)).
        let w2 = w.mul(w);
        let c = w2.elevate_to(a.degree_u(), a.degree_v());
        let b = b.map(|p| p.elevate_to(a.degree_u(), a.degree_v()).coeffs().to_vec());
        let w_max = w.bounds().1;
        let sizes = std::array::from_fn(|k| {
            let formed = x[k].coeffs().iter().fold(0.0f64, |m, v| m.max(v.abs())) + origin[k].abs() * w_max;
            shifted[k].max_abs() + formed
        });
        let terms = ((patch.degree_u() + 1) * (patch.degree_v() + 1) + 4) as f64;
        Self {
            corners,
            origin,
            degree_u: a.degree_u(),
            degree_v: a.degree_v(),
            a: a.coeffs().to_vec(),
            b,
            c: c.coeffs().to_vec(),
            w2,
            sizes,
            w_max,
            ulps: (FORMATION_ULPS * (terms + 2.0) + 5.0) * f64::EPSILON,
        }
    }

    /// The patch's corners ([`RationalBezierSurface::corners`]).
    pub fn corners(&self) -> &[Vec3; 4] {
        &self.corners
    }

    /// Degrees (2m, 2n) of the nets.
    pub fn degrees(&self) -> (usize, usize) {
        (self.degree_u, self.degree_v)
    }

    /// The coefficients of |X - cW|² - r²W² into `out` (row-major, of
    /// [`DistanceNets::degrees`]); stops early and returns false as soon as
    /// a coefficient is <= `floor` (true: every coefficient exceeds it).
    pub fn numerator_above(&self, center: &Vec3, r: f64, floor: f64, out: &mut [f64]) -> bool {
        let d = [center[0] - self.origin[0], center[1] - self.origin[1], center[2] - self.origin[2]];
        let s = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] - r * r;
        let (b0, b1, b2) = (&self.b[0], &self.b[1], &self.b[2]);
        for (k, o) in out.iter_mut().enumerate().take(self.a.len()) {
            *o = self.a[k] - 2.0 * (d[0] * b0[k] + d[1] * b1[k] + d[2] * b2[k]) + s * self.c[k];
            if *o <= floor {
                return false;
            }
        }
        true
    }

    /// |X - cW|² (degrees (2m, 2n)): the numerator for r = 0, in full.
    pub fn squared_offset(&self, center: &Vec3) -> Bernstein2 {
        let mut out = vec![0.0; self.a.len()];
        self.numerator_above(center, 0.0, f64::NEG_INFINITY, &mut out);
        Bernstein2::new(self.degree_u, self.degree_v, out)
    }

    /// W² at its own degrees ((0, 0) for a polynomial patch).
    pub fn weight_squared(&self) -> &Bernstein2 {
        &self.w2
    }

    /// ρ of the module doc: the roundoff of every coefficient of the
    /// numerator for this center and radius.
    pub fn roundoff(&self, center: &Vec3, r: f64) -> f64 {
        let mut sum = r * r * self.w_max * self.w_max;
        for k in 0..3 {
            let t = self.sizes[k] + (center[k] - self.origin[k]).abs() * self.w_max;
            sum += t * t;
        }
        self.ulps * sum
    }

    /// Number of coefficients of each net.
    pub fn len(&self) -> usize {
        self.a.len()
    }

    /// Never empty (a patch has at least one coefficient).
    pub fn is_empty(&self) -> bool {
        self.a.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_expansion_is_the_direct_numerator() {
        let pts: Vec<Vec<Vec3>> =
            (0..4).map(|i| (0..3).map(|j| [3.0 + i as f64 * 0.4, -2.0 + j as f64 * 0.5, ((i * j) as f64).sin() * 0.3]).collect()).collect();
        let w: Vec<Vec<f64>> = (0..4).map(|i| (0..3).map(|j| 0.5 + 0.3 * ((i + 2 * j) % 3) as f64).collect()).collect();
        for weights in [None, Some(&w[..])] {
            let patch = RationalBezierSurface::new(&pts, weights);
            let nets = DistanceNets::new(&patch);
            let (center, r) = ([3.5, -1.6, 0.4], 0.7);
            let mut out = vec![0.0; nets.len()];
            nets.numerator_above(&center, r, f64::NEG_INFINITY, &mut out);
            let (m, n) = nets.degrees();
            let direct = Bernstein2::new(m, n, out);
            for (u, v) in [(0.0, 0.0), (0.3, 0.7), (0.9, 0.1), (1.0, 1.0)] {
                let s = patch.eval(u, v);
                let ww = patch.weight().eval(u, v);
                let want = ((s[0] - center[0]).powi(2) + (s[1] - center[1]).powi(2) + (s[2] - center[2]).powi(2) - r * r) * ww * ww;
                assert!((direct.eval(u, v) - want).abs() <= 1e-12, "{u} {v}: {} vs {want}", direct.eval(u, v));
            }
            // A bound of a few hundred ulps of the squared sizes: the test stays sharp.
            assert!(nets.roundoff(&center, r) > 0.0 && nets.roundoff(&center, r) < 1e-10);
        }
    }
}
