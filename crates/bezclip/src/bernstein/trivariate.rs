//! Tensor-product Bernstein polynomials on \[0, 1\]³: the functions of a
//! path parameter s and surface parameters (u, v) that first contact
//! solves (the squared distance between a moving center and a patch).
//!
//! ```text
//! p(s, u, v) = Σ_i Σ_j Σ_k c_ijk B_i^p(s) B_j^m(u) B_k^n(v)
//! ```
//!
//! Axis 0 is s (degree p), axis 1 is u (degree m), axis 2 is v (degree n);
//! coefficients are stored `c[(i * (m + 1) + j) * (n + 1) + k]`, so each
//! s-index holds one bivariate net of [`Bernstein2`]'s layout. The control
//! net bounds the graph: min/max of the coefficients bound p on the cube,
//! and the coefficients' minimum over the other two axes, per index of
//! one axis, bounds p's projection onto that axis (the chain that clipping
//! meets with a level).

use super::bivariate::{net_second_derivative_bounds, restrict_rows, restrict_within_rows, Bernstein2, TensorJet};
use super::{binomial, Bernstein, Coeffs};

/// A polynomial in (s, u, v) on \[0, 1\]³ in the tensor-product Bernstein
/// basis.
#[derive(Clone, Debug, PartialEq)]
pub struct Bernstein3 {
    degree: [usize; 3],
    coeffs: Vec<f64>,
}

impl Bernstein3 {
    /// From coefficients in the layout of the module doc.
    ///
    /// # Panics
    /// If the length does not fit the degrees.
    pub fn new(degree: [usize; 3], coeffs: Vec<f64>) -> Self {
        assert_eq!(coeffs.len(), degree.iter().map(|d| d + 1).product::<usize>(), "coefficient count does not fit the degrees");
        Self { degree, coeffs }
    }

    /// p(s) q(u, v).
    pub fn outer(p: &Bernstein, q: &Bernstein2) -> Self {
        let mut coeffs = Vec::with_capacity(p.coeffs().len() * q.coeffs().len());
        for &a in p.coeffs() {
            coeffs.extend(q.coeffs().iter().map(|&b| a * b));
        }
        Self { degree: [p.degree(), q.degree_u(), q.degree_v()], coeffs }
    }

    /// Degrees (p, m, n) in s, u, v.
    pub fn degree(&self) -> [usize; 3] {
        self.degree
    }

    /// The coefficients.
    pub fn coeffs(&self) -> &[f64] {
        &self.coeffs
    }

    /// Distance between neighbours along each axis in the layout.
    fn strides(&self) -> [usize; 3] {
        let [_, m, n] = self.degree;
        [(m + 1) * (n + 1), n + 1, 1]
    }

    /// The offset of the first coefficient of every line along `axis`.
    fn line_starts(&self, axis: usize) -> impl Iterator<Item = usize> {
        let [p, m, n] = self.degree;
        let st = self.strides();
        let (r0, r1, s0, s1) = match axis {
            0 => (m + 1, n + 1, st[1], st[2]),
            1 => (p + 1, n + 1, st[0], st[2]),
            _ => (p + 1, m + 1, st[0], st[1]),
        };
        (0..r0).flat_map(move |a| (0..r1).map(move |b| a * s0 + b * s1))
    }

    /// The same polynomial at degrees `degree` (each >= its own), one axis
    /// at a time ([`Bernstein::elevate_to`] on every line).
    ///
    /// # Panics
    /// If a degree is below the current one.
    pub fn elevate_to(&self, degree: [usize; 3]) -> Self {
        let mut out = self.clone();
        for axis in 0..3 {
            assert!(degree[axis] >= out.degree[axis], "cannot elevate to a lower degree");
            if degree[axis] == out.degree[axis] {
                continue;
            }
            let mut next_degree = out.degree;
            next_degree[axis] = degree[axis];
            if out.degree[axis] == 0 {
                // A constant along the axis is the same coefficient at every degree.
                let n = next_degree[2];
                let reps = degree[axis] + 1;
                let coeffs = match axis {
                    0 => out.coeffs.iter().cycle().take(reps * out.coeffs.len()).copied().collect(),
                    1 => out.coeffs.chunks_exact(n + 1).flat_map(|row| row.iter().cycle().take(reps * (n + 1))).copied().collect(),
                    _ => out.coeffs.iter().flat_map(|&c| std::iter::repeat_n(c, reps)).collect(),
                };
                out = Self::new(next_degree, coeffs);
                continue;
            }
            let mut next = Self::new(next_degree, vec![0.0; next_degree.iter().map(|d| d + 1).product()]);
            let (from_stride, to_stride) = (out.strides()[axis], next.strides()[axis]);
            let starts: Vec<(usize, usize)> = out.line_starts(axis).zip(next.line_starts(axis)).collect();
            for (from, to) in starts {
                let line: Coeffs = (0..=out.degree[axis]).map(|k| out.coeffs[from + k * from_stride]).collect();
                let up = Bernstein::from_coeffs(line).elevate_to(degree[axis]);
                for (k, x) in up.coeffs().iter().enumerate() {
                    next.coeffs[to + k * to_stride] = *x;
                }
            }
            out = next;
        }
        out
    }

    /// p · q at the summed degrees (the binomial product formula in each
    /// axis).
    pub fn mul(&self, other: &Bernstein3) -> Self {
        dot(std::slice::from_ref(self), std::slice::from_ref(other))
    }

    /// The coefficients times C(p, i) C(m, j) C(n, k) (the scaled basis in
    /// which products are convolutions).
    fn binomial_scaled(&self) -> Vec<f64> {
        let mut c = self.coeffs.clone();
        scale_by_binomials(self.degree, &mut c, false);
        c
    }

    /// p + s·q, both written at the larger degree of each axis.
    pub fn add_scaled(&self, other: &Bernstein3, s: f64) -> Self {
        let d = [0, 1, 2].map(|a| self.degree[a].max(other.degree[a]));
        let mut out = self.elevate_to(d);
        let q = other.elevate_to(d);
        for (x, y) in out.coeffs.iter_mut().zip(&q.coeffs) {
            *x += s * y;
        }
        out
    }

    /// p + s (every coefficient moved by s).
    pub fn shift(&self, s: f64) -> Self {
        Self { degree: self.degree, coeffs: self.coeffs.iter().map(|c| c + s).collect() }
    }

    /// s·p.
    pub fn scale(&self, s: f64) -> Self {
        Self { degree: self.degree, coeffs: self.coeffs.iter().map(|c| s * c).collect() }
    }

    /// (min, max) of the coefficients: bounds of p on the cube.
    pub fn bounds(&self) -> (f64, f64) {
        super::coeff_bounds(&self.coeffs)
    }

    /// The largest coefficient magnitude.
    pub fn max_abs(&self) -> f64 {
        self.coeffs.iter().fold(0.0, |m, c| m.max(c.abs()))
    }

    /// For each axis and each index along it, the least coefficient over
    /// the other two axes: the lower chains of p's projections onto the
    /// axes (p at any point of the cube is above the hull of
    /// (k/deg, chain_k) of each); and the largest coefficient (p's upper
    /// bound), from the same pass.
    pub fn axis_minimums(&self) -> ([Coeffs; 3], f64) {
        let [p, m, n] = self.degree;
        let mut out: [Coeffs; 3] = [p, m, n].map(|d| smallvec::smallvec![f64::INFINITY; d + 1]);
        let mut max = f64::NEG_INFINITY;
        let [s_chain, u_chain, v_chain] = &mut out;
        for (net, s_min) in self.coeffs.chunks_exact((m + 1) * (n + 1)).zip(s_chain.iter_mut()) {
            for (row, u_min) in net.chunks_exact(n + 1).zip(u_chain.iter_mut()) {
                let (mut row_min, mut row_max) = (f64::INFINITY, f64::NEG_INFINITY);
                for (&c, v_min) in row.iter().zip(v_chain.iter_mut()) {
                    if c < *v_min {
                        *v_min = c;
                    }
                    if c < row_min {
                        row_min = c;
                    }
                    if c > row_max {
                        row_max = c;
                    }
                }
                if row_min < *u_min {
                    *u_min = row_min;
                }
                if row_min < *s_min {
                    *s_min = row_min;
                }
                if row_max > max {
                    max = row_max;
                }
            }
        }
        (out, max)
    }

    /// For each axis, the largest total variation Σ |c_{k+1} - c_k| of a
    /// line along it: how much p can change along that axis (subdivision
    /// splits the axis where it changes most).
    pub fn axis_variations(&self) -> [f64; 3] {
        let st = self.strides();
        [0, 1, 2].map(|axis| {
            let len = self.degree[axis];
            self.line_starts(axis)
                .map(|start| {
                    (0..len).map(|k| (self.coeffs[start + (k + 1) * st[axis]] - self.coeffs[start + k * st[axis]]).abs()).sum::<f64>()
                })
                .fold(0.0, f64::max)
        })
    }

    /// Restricts `axis` to \[a, b\] ⊆ \[0, 1\], reparametrized to \[0, 1\],
    /// in place ([`super::restrict_in_place`] on every line along it).
    pub fn restrict_in_place(&mut self, axis: usize, a: f64, b: f64) {
        if (a <= 0.0 && b >= 1.0) || self.degree[axis] == 0 {
            return;
        }
        let [_, m, n] = self.degree;
        let net = (m + 1) * (n + 1);
        match axis {
            // The s-nets are the "coefficients" of a polynomial in s; each
            // net's rows those of one in u; each row one in v.
            0 => restrict_rows(&mut self.coeffs, net, a, b),
            1 => self.coeffs.chunks_exact_mut(net).for_each(|c| restrict_rows(c, n + 1, a, b)),
            _ => restrict_within_rows(&mut self.coeffs, n + 1, a, b),
        }
    }

    /// ∂p/∂(axis) at one degree less along it: deg·Δc.
    pub fn derivative(&self, axis: usize) -> Self {
        let d = self.degree[axis];
        if d == 0 {
            let mut degree = self.degree;
            degree[axis] = 0;
            return Self::new(degree, vec![0.0; degree.iter().map(|x| x + 1).product()]);
        }
        let mut degree = self.degree;
        degree[axis] = d - 1;
        let mut out = Self::new(degree, vec![0.0; degree.iter().map(|x| x + 1).product()]);
        let (st, so) = (self.strides()[axis], out.strides()[axis]);
        let starts: Vec<(usize, usize)> = self.line_starts(axis).zip(out.line_starts(axis)).collect();
        for (from, to) in starts {
            for k in 0..d {
                out.coeffs[to + k * so] = d as f64 * (self.coeffs[from + (k + 1) * st] - self.coeffs[from + k * st]);
            }
        }
        out
    }

    /// The end (0 or 1) of `axis` where p is least at every point of the
    /// other two, when every coefficient of ∂p/∂(axis) is above `margin`
    /// (p rises along it: 0) or below -`margin` (p falls: 1); None when
    /// the derivative's coefficients change sign.
    pub fn least_end(&self, axis: usize, margin: f64) -> Option<f64> {
        let (lo, hi) = self.derivative(axis).bounds();
        if lo > margin {
            Some(0.0)
        } else if hi < -margin {
            Some(1.0)
        } else {
            None
        }
    }

    /// The bivariate net in (u, v) at s = t (the s-lines summed against
    /// the basis at t).
    pub fn at_s(&self, t: f64) -> Bernstein2 {
        let [p, m, n] = self.degree;
        let len = (m + 1) * (n + 1);
        let mut basis: Coeffs = smallvec::smallvec![0.0; p + 1];
        super::basis_into(p, t, &mut basis);
        let mut out = vec![0.0; len];
        for (b, net) in basis.iter().zip(self.coeffs.chunks_exact(len)) {
            for (o, c) in out.iter_mut().zip(net) {
                *o += b * c;
            }
        }
        Bernstein2::new(m, n, out)
    }

    /// The bivariate net at s-index i (the net of p at s = 0 for i = 0 and
    /// at s = 1 for i = p: exact values there, not bounds).
    pub fn s_net(&self, i: usize) -> Bernstein2 {
        let [_, m, n] = self.degree;
        let len = (m + 1) * (n + 1);
        Bernstein2::new(m, n, self.coeffs[i * len..(i + 1) * len].to_vec())
    }

    /// p at (s, u, v).
    pub fn eval(&self, s: f64, u: f64, v: f64) -> f64 {
        self.at_s(s).eval(u, v)
    }

    /// p, its gradient (∂s, ∂u, ∂v) and its Hessian (ss, su, sv, uu, uv, vv)
    /// at (s, u, v): the s-lines summed against the basis and its first two
    /// derivatives, then each net's jet in (u, v) ([`TensorJet`]).
    pub fn jet(&self, s: f64, u: f64, v: f64) -> (f64, [f64; 3], [f64; 6]) {
        let [p, m, n] = self.degree;
        let len = (m + 1) * (n + 1);
        let (mut b, mut d, mut dd): (Coeffs, Coeffs, Coeffs) =
            (smallvec::smallvec![0.0; p + 1], smallvec::smallvec![0.0; p + 1], smallvec::smallvec![0.0; p + 1]);
        super::basis_with_derivatives_into(p, s, &mut b, &mut d, &mut dd);
        let (mut g0, mut g1, mut g2) = (vec![0.0; len], vec![0.0; len], vec![0.0; len]);
        for (i, net) in self.coeffs.chunks_exact(len).enumerate() {
            for (k, c) in net.iter().enumerate() {
                g0[k] += b[i] * c;
                g1[k] += d[i] * c;
                g2[k] += dd[i] * c;
            }
        }
        let jet = TensorJet::new(m, n, u, v);
        let [f, fu, fv, fuu, fuv, fvv] = jet.eval_with_hessian(&g0);
        let [fs, fsu, fsv, _, _, _] = jet.eval_with_hessian(&g1);
        let fss = jet.eval_with_hessian(&g2)[0];
        (f, [fs, fu, fv], [fss, fsu, fsv, fuu, fuv, fvv])
    }

    /// Ranges of the second derivatives over the cube from the coefficients:
    /// (min, max) of the nets of p_ss, p_su, p_sv, p_uu, p_uv, p_vv (each
    /// value a convex combination of its net), in the order of
    /// [`Bernstein3::jet`]'s Hessian.
    pub fn second_derivative_ranges(&self) -> [(f64, f64); 6] {
        let d = [self.derivative(0), self.derivative(1), self.derivative(2)];
        [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)].map(|(a, b)| d[a].derivative(b).bounds())
    }

    /// Lower bounds of the (u, v) Hessian over the whole cube:
    /// (min p_uu, min p_vv, max |p_uv|), from each s-net's coefficient
    /// bounds (p's Hessian at any s is a convex combination of theirs).
    pub fn uv_second_derivative_bounds(&self) -> (f64, f64, f64) {
        let [_, m, n] = self.degree;
        let len = (m + 1) * (n + 1);
        self.coeffs
            .chunks_exact(len)
            .map(|net| net_second_derivative_bounds(net, m, n))
            .fold((f64::INFINITY, f64::INFINITY, 0.0), |(a, c, b), (x, z, y)| (a.min(x), c.min(z), f64::max(b, y)))
    }
}

/// Multiplies (or divides) a net of degrees `degree` by its binomials
/// C(p, i) C(m, j) C(n, k).
fn scale_by_binomials([p, m, n]: [usize; 3], c: &mut [f64], divide: bool) {
    let mut idx = 0;
    for i in 0..=p {
        for j in 0..=m {
            let bij = binomial(p, i) * binomial(m, j);
            for k in 0..=n {
                let f = bij * binomial(n, k);
                c[idx] = if divide { c[idx] / f } else { c[idx] * f };
                idx += 1;
            }
        }
    }
}

/// out += the convolution of rows a and b (bicubic rows of 4 written out;
/// any other length by loops).
#[inline]
fn convolve_rows(a: &[f64], b: &[f64], out: &mut [f64]) {
    if let (&[a0, a1, a2, a3], &[b0, b1, b2, b3], [o0, o1, o2, o3, o4, o5, o6]) = (a, b, &mut *out) {
        *o0 += a0 * b0;
        *o1 += a0 * b1 + a1 * b0;
        *o2 += a0 * b2 + a1 * b1 + a2 * b0;
        *o3 += a0 * b3 + a1 * b2 + a2 * b1 + a3 * b0;
        *o4 += a1 * b3 + a2 * b2 + a3 * b1;
        *o5 += a2 * b3 + a3 * b2;
        *o6 += a3 * b3;
        return;
    }
    for (ka, x) in a.iter().enumerate() {
        for (o, y) in out[ka..ka + b.len()].iter_mut().zip(b) {
            *o += x * y;
        }
    }
}

/// Σ_c x_c² of a list of trivariate polynomials of one triple of degrees:
/// [`dot`] of the list with itself, each pair of rows (in v) of a square
/// convolved once and counted twice.
///
/// # Panics
/// If the list is empty or degrees differ within it.
pub fn sum_of_squares(x: &[Bernstein3]) -> Bernstein3 {
    assert!(!x.is_empty(), "sum_of_squares needs a non-empty list");
    let da = x[0].degree;
    assert!(x.iter().all(|p| p.degree == da), "sum_of_squares needs equal degrees");
    let d = [2 * da[0], 2 * da[1], 2 * da[2]];
    let mut out = Bernstein3::new(d, vec![0.0; (d[0] + 1) * (d[1] + 1) * (d[2] + 1)]);
    let so = out.strides();
    let ra = da[2] + 1;
    let rows = (da[0] + 1) * (da[1] + 1);
    let mut twice = vec![0.0; ra];
    for p in x {
        let a = p.binomial_scaled();
        for r1 in 0..rows {
            let (i1, j1) = (r1 / (da[1] + 1), r1 % (da[1] + 1));
            let row1 = &a[r1 * ra..(r1 + 1) * ra];
            let start = 2 * i1 * so[0] + 2 * j1 * so[1];
            convolve_rows(row1, row1, &mut out.coeffs[start..start + 2 * ra - 1]);
            for (t, c) in twice.iter_mut().zip(row1) {
                *t = 2.0 * c;
            }
            for r2 in r1 + 1..rows {
                let (i2, j2) = (r2 / (da[1] + 1), r2 % (da[1] + 1));
                let start = (i1 + i2) * so[0] + (j1 + j2) * so[1];
                convolve_rows(&twice, &a[r2 * ra..(r2 + 1) * ra], &mut out.coeffs[start..start + 2 * ra - 1]);
            }
        }
    }
    scale_by_binomials(d, &mut out.coeffs, true);
    out
}

/// Σ_c x_c · y_c of two lists of trivariate polynomials (all x_c of one
/// triple of degrees, all y_c of another), accumulated in the scaled basis
/// and normalized once (as [`super::bivariate::dot`]): the form of
/// |X W_S - W_C Y|².
///
/// # Panics
/// If the lists differ in length or are empty, or degrees differ within a
/// list.
pub fn dot(x: &[Bernstein3], y: &[Bernstein3]) -> Bernstein3 {
    assert!(x.len() == y.len() && !x.is_empty(), "dot needs lists of one non-zero length");
    let (da, db) = (x[0].degree, y[0].degree);
    assert!(x.iter().all(|p| p.degree == da) && y.iter().all(|q| q.degree == db), "dot needs equal degrees within each list");
    let d = [da[0] + db[0], da[1] + db[1], da[2] + db[2]];
    let mut out = Bernstein3::new(d, vec![0.0; (d[0] + 1) * (d[1] + 1) * (d[2] + 1)]);
    let so = out.strides();
    let (ra, rb) = (da[2] + 1, db[2] + 1);
    for (p, q) in x.iter().zip(y) {
        let (a, b) = (p.binomial_scaled(), q.binomial_scaled());
        for (ia, net_a) in a.chunks_exact((da[1] + 1) * ra).enumerate() {
            for (ja, row_a) in net_a.chunks_exact(ra).enumerate() {
                for (ib, net_b) in b.chunks_exact((db[1] + 1) * rb).enumerate() {
                    for (jb, row_b) in net_b.chunks_exact(rb).enumerate() {
                        // One row of the product: the convolution of two rows in v.
                        let start = (ia + ib) * so[0] + (ja + jb) * so[1];
                        convolve_rows(row_a, row_b, &mut out.coeffs[start..start + ra + rb - 1]);
                    }
                }
            }
        }
    }
    scale_by_binomials(d, &mut out.coeffs, true);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An independent evaluation: the triple sum against the basis values
    /// B_i^d(t) = C(d, i) t^i (1 - t)^(d - i).
    fn direct(p: &Bernstein3, s: f64, u: f64, v: f64) -> f64 {
        let b = |d: usize, i: usize, t: f64| binomial(d, i) * t.powi(i as i32) * (1.0 - t).powi((d - i) as i32);
        let [dp, dm, dn] = p.degree();
        let mut acc = 0.0;
        for i in 0..=dp {
            for j in 0..=dm {
                for k in 0..=dn {
                    acc += p.coeffs()[(i * (dm + 1) + j) * (dn + 1) + k] * b(dp, i, s) * b(dm, j, u) * b(dn, k, v);
                }
            }
        }
        acc
    }

    fn sample(degree: [usize; 3], seed: u64) -> Bernstein3 {
        let mut x = seed;
        let count = degree.iter().map(|d| d + 1).product();
        let coeffs = (0..count)
            .map(|_| {
                x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                ((x >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
            })
            .collect();
        Bernstein3::new(degree, coeffs)
    }

    const POINTS: [[f64; 3]; 4] = [[0.0, 0.0, 0.0], [0.3, 0.7, 0.2], [1.0, 0.5, 0.9], [0.61, 1.0, 0.05]];

    #[test]
    fn eval_matches_the_triple_sum() {
        let p = sample([2, 3, 4], 1);
        for [s, u, v] in POINTS {
            assert!((p.eval(s, u, v) - direct(&p, s, u, v)).abs() < 1e-13);
        }
    }

    #[test]
    fn product_elevation_and_sum_are_pointwise() {
        let (p, q) = (sample([2, 1, 3], 2), sample([1, 3, 0], 3));
        let prod = p.mul(&q);
        assert_eq!(prod.degree(), [3, 4, 3]);
        let up = p.elevate_to([4, 2, 5]);
        let sum = p.add_scaled(&q, -2.5);
        for [s, u, v] in POINTS {
            let (a, b) = (direct(&p, s, u, v), direct(&q, s, u, v));
            assert!((direct(&prod, s, u, v) - a * b).abs() < 1e-12);
            assert!((direct(&up, s, u, v) - a).abs() < 1e-13);
            assert!((direct(&sum, s, u, v) - (a - 2.5 * b)).abs() < 1e-13);
        }
    }

    #[test]
    fn sum_of_squares_is_the_dot_with_itself() {
        let parts = [sample([2, 3, 3], 7), sample([2, 3, 3], 8)];
        let squares = sum_of_squares(&parts);
        for [s, u, v] in POINTS {
            let expected: f64 = parts.iter().map(|p| direct(p, s, u, v).powi(2)).sum();
            assert!((direct(&squares, s, u, v) - expected).abs() < 1e-12);
        }
    }

    #[test]
    fn jet_and_second_derivative_bounds_match_differences() {
        let p = sample([3, 2, 4], 9);
        let f = |x: [f64; 3]| direct(&p, x[0], x[1], x[2]);
        let x = [0.3, 0.55, 0.7];
        let (value, grad, hess) = p.jet(x[0], x[1], x[2]);
        assert!((value - f(x)).abs() < 1e-13);
        let h = 1e-4;
        let shifted = |a: usize, da: f64, b: usize, db: f64| {
            let mut y = x;
            y[a] += da;
            y[b] += db;
            f(y)
        };
        for a in 0..3 {
            let numeric = (shifted(a, h, a, 0.0) - shifted(a, -h, a, 0.0)) / (2.0 * h);
            assert!((grad[a] - numeric).abs() < 1e-6, "gradient {a}");
        }
        for (k, (a, b)) in [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)].into_iter().enumerate() {
            let numeric = (shifted(a, h, b, h) - shifted(a, h, b, -h) - shifted(a, -h, b, h) + shifted(a, -h, b, -h)) / (4.0 * h * h);
            assert!((hess[k] - numeric).abs() < 1e-4, "hessian {a}{b}: {} vs {numeric}", hess[k]);
        }
        // p + 30s rises along s (|∂p/∂s| <= 3·2 for coefficients in
        // [-1, 1]): least at s = 0, and its negation at s = 1; p itself is
        // not monotone beyond a margin of 100.
        let rising = p.add_scaled(&Bernstein3::outer(&Bernstein::new(&[0.0, 30.0]), &Bernstein2::constant(1.0, 0, 0)), 1.0);
        assert_eq!(rising.least_end(0, 0.0), Some(0.0));
        assert_eq!(rising.scale(-1.0).least_end(0, 0.0), Some(1.0));
        assert_eq!(p.least_end(0, 100.0), None);
        let ranges = p.second_derivative_ranges();
        for g in 0..=4 {
            let t = g as f64 / 4.0;
            let (_, _, hh) = p.jet(t, 1.0 - t, 0.5 * t);
            for (value, (lo, hi)) in hh.iter().zip(ranges) {
                assert!(*value >= lo - 1e-9 && *value <= hi + 1e-9);
            }
        }
    }

    #[test]
    fn outer_is_the_product_of_its_factors() {
        let p = Bernstein::new(&[1.0, -2.0, 0.5]);
        let q = Bernstein2::new(1, 2, vec![0.3, 0.1, -0.4, 2.0, 1.0, 0.0]);
        let o = Bernstein3::outer(&p, &q);
        for [s, u, v] in POINTS {
            assert!((direct(&o, s, u, v) - p.eval(s) * q.eval(u, v)).abs() < 1e-14);
        }
    }

    #[test]
    fn restriction_reparametrizes_each_axis() {
        let p = sample([3, 2, 4], 4);
        for axis in 0..3 {
            let (a, b) = (0.2, 0.7);
            let mut r = p.clone();
            r.restrict_in_place(axis, a, b);
            for x in POINTS {
                let mut y = x;
                y[axis] = a + (b - a) * x[axis];
                assert!((direct(&r, x[0], x[1], x[2]) - direct(&p, y[0], y[1], y[2])).abs() < 1e-13);
            }
        }
    }

    #[test]
    fn derivatives_match_central_differences() {
        let p = sample([3, 2, 4], 5);
        let h = 1e-6;
        for axis in 0..3 {
            let d = p.derivative(axis);
            let x = [0.4, 0.35, 0.6];
            let (mut lo, mut hi) = (x, x);
            lo[axis] -= h;
            hi[axis] += h;
            let numeric = (direct(&p, hi[0], hi[1], hi[2]) - direct(&p, lo[0], lo[1], lo[2])) / (2.0 * h);
            assert!((direct(&d, x[0], x[1], x[2]) - numeric).abs() < 1e-7);
        }
    }

    #[test]
    fn projections_and_hessian_bounds_hold_on_a_grid() {
        let p = sample([2, 3, 3], 6);
        let (uu, vv, uv) = p.uv_second_derivative_bounds();
        let (chains, top) = p.axis_minimums();
        assert_eq!(top, p.bounds().1);
        let g = 6;
        for a in 0..=g {
            for b in 0..=g {
                for c in 0..=g {
                    let x = [a, b, c].map(|k| k as f64 / g as f64);
                    let value = direct(&p, x[0], x[1], x[2]);
                    // Above the least coefficient of each projection.
                    for chain in &chains {
                        assert!(value >= chain.iter().cloned().fold(f64::INFINITY, f64::min) - 1e-12);
                    }
                    let net = p.at_s(x[0]);
                    let h = net.eval_with_hessian(x[1], x[2]);
                    assert!(h[3] >= uu - 1e-9 && h[5] >= vv - 1e-9 && h[4].abs() <= uv + 1e-9);
                }
            }
        }
        // The s-nets at the ends are p's values there.
        assert!((p.s_net(2).eval(0.3, 0.8) - direct(&p, 1.0, 0.3, 0.8)).abs() < 1e-13);
    }
}
