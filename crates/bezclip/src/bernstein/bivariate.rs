//! Tensor-product Bernstein polynomials on \[0, 1\]².
//!
//! ```text
//! p(u, v) = Σ_{i=0..m} Σ_{j=0..n} c_ij B_i^m(u) B_j^n(v)
//! ```
//!
//! Index i runs with u (degree m), j with v (degree n); coefficients are
//! stored row-major, `c[i * (n + 1) + j]`. The control net (i/m, j/n, c_ij)
//! bounds the graph, so min/max of the coefficients bound p on the square.

use super::{binomial, Bernstein, Coeffs};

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

    /// p(u, v) = Σ_i B_i(u) Σ_j B_j(v) c_ij, both bases from de Casteljau's
    /// triangle ([`super::basis_into`]).
    pub fn eval(&self, u: f64, v: f64) -> f64 {
        let [p] = eval_nets([self], u, v);
        p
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
        let mut r = self.clone();
        r.restrict_in_place(u0, u1, v0, v1);
        r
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
        let (m, n) = (self.degree_u + other.degree_u, self.degree_v + other.degree_v);
        let mut c = vec![0.0; (m + 1) * (n + 1)];
        let mut scratch = Vec::new();
        accumulate_product(&mut c, self, other, &mut scratch);
        normalize_product(&mut c, m, n);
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
        if (self.degree_u, self.degree_v) == (other.degree_u, other.degree_v) {
            return Bernstein2::combine(1.0, self, s, other);
        }
        // A constant is the same coefficient at every degree.
        if (other.degree_u, other.degree_v) == (0, 0) {
            let k = s * other.coeffs[0];
            return Bernstein2::new(m, n, self.coeffs.iter().map(|x| x + k).collect());
        }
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
    pub fn u_envelope(&self) -> (Coeffs, Coeffs) {
        net_envelope(&self.coeffs, self.degree_v + 1, true)
    }

    /// The v-projection of the control net: for each j, (min_i c_ij, max_i c_ij).
    pub fn v_envelope(&self) -> (Coeffs, Coeffs) {
        net_envelope(&self.coeffs, self.degree_v + 1, false)
    }

    /// The u-projection ([`Bernstein2::u_envelope`]) of a·p + b·q for p and
    /// q of the same degrees, without forming the combination (each
    /// coefficient a·p_ij + b·q_ij is computed as [`Bernstein2::combine`]
    /// would).
    ///
    /// # Panics
    /// If the degrees differ.
    pub fn combined_u_envelope(a: f64, p: &Bernstein2, b: f64, q: &Bernstein2) -> (Coeffs, Coeffs) {
        assert!(p.degree_u == q.degree_u && p.degree_v == q.degree_v, "combined envelopes need equal degrees");
        net_combined_envelope(a, &p.coeffs, b, &q.coeffs, p.degree_v + 1, true)
    }

    /// The v-projection ([`Bernstein2::v_envelope`]) of a·p + b·q (see
    /// [`Bernstein2::combined_u_envelope`]).
    ///
    /// # Panics
    /// If the degrees differ.
    pub fn combined_v_envelope(a: f64, p: &Bernstein2, b: f64, q: &Bernstein2) -> (Coeffs, Coeffs) {
        assert!(p.degree_u == q.degree_u && p.degree_v == q.degree_v, "combined envelopes need equal degrees");
        net_combined_envelope(a, &p.coeffs, b, &q.coeffs, p.degree_v + 1, false)
    }

    /// The sign that ∂/∂u (k = 0) or ∂/∂v (k = 1) of c = a·p + b·q keeps
    /// on the whole square, when every coefficient of that derivative net,
    /// m·(c_{i+1,j} - c_ij) or n·(c_{i,j+1} - c_ij), exceeds `margin` in
    /// absolute value with one sign: `Some(true)` for positive, `Some(false)`
    /// for negative, `None` otherwise (at the first coefficient that breaks
    /// it). A constant q (degrees (0, 0)) adds nothing; a direction of
    /// degree 0 gives `None`.
    ///
    /// # Panics
    /// If q is neither a constant nor of p's degrees, or k > 1.
    pub fn combined_partial_sign(a: f64, p: &Bernstein2, b: f64, q: &Bernstein2, k: usize, margin: f64) -> Option<bool> {
        let q_constant = q.degree_u == 0 && q.degree_v == 0;
        assert!(q_constant || (p.degree_u == q.degree_u && p.degree_v == q.degree_v), "combined partials need equal degrees");
        assert!(k < 2, "a partial derivative in u (0) or v (1)");
        let (m, n) = (p.degree_u, p.degree_v);
        let nv = n + 1;
        let (degree, step) = if k == 0 { (m, nv) } else { (n, 1) };
        if degree == 0 {
            return None;
        }
        let c = |x: usize| if q_constant { a * p.coeffs[x] } else { a * p.coeffs[x] + b * q.coeffs[x] };
        let threshold = margin / degree as f64;
        let mut sign = None;
        for i in 0..=m {
            for j in 0..=n {
                if (k == 0 && i == m) || (k == 1 && j == n) {
                    continue;
                }
                let x = i * nv + j;
                let d = c(x + step) - c(x);
                let positive = match sign {
                    None => {
                        if d.abs() <= threshold {
                            return None;
                        }
                        sign = Some(d > 0.0);
                        d > 0.0
                    }
                    Some(s) => s,
                };
                if !(if positive { d > threshold } else { d < -threshold }) {
                    return None;
                }
            }
        }
        sign
    }
}

/// [`Bernstein2::second_derivative_bounds`] of a row-major net of degrees
/// (m, n).
pub(crate) fn net_second_derivative_bounds(c: &[f64], m: usize, n: usize) -> (f64, f64, f64) {
    let nv = n + 1;
    let (ku, kv, kuv) = ((m * m.saturating_sub(1)) as f64, (n * n.saturating_sub(1)) as f64, (m * n) as f64);
    // Row by row (slices, so the loops carry no index checks): second
    // differences along each row (v), between three consecutive rows
    // (u), and mixed ones between two.
    let rows: smallvec::SmallVec<[&[f64]; 16]> = c.chunks_exact(nv).collect();
    let (mut duu, mut dvv, mut duv_lo, mut duv_hi) = (f64::INFINITY, f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for (i, r) in rows.iter().enumerate() {
        for w in r.windows(3) {
            let d = w[2] - 2.0 * w[1] + w[0];
            if d < dvv {
                dvv = d;
            }
        }
        if i + 2 <= m {
            for ((a, b), c) in r.iter().zip(rows[i + 1]).zip(rows[i + 2]) {
                let d = c - 2.0 * b + a;
                if d < duu {
                    duu = d;
                }
            }
        }
        if i < m {
            let next = rows[i + 1];
            for j in 0..n {
                let d = next[j + 1] - next[j] - r[j + 1] + r[j];
                if d < duv_lo {
                    duv_lo = d;
                }
                if d > duv_hi {
                    duv_hi = d;
                }
            }
        }
    }
    let buv = if m == 0 || n == 0 { 0.0 } else { kuv * duv_lo.abs().max(duv_hi.abs()) };
    (if m < 2 { 0.0 } else { ku * duu }, if n < 2 { 0.0 } else { kv * dvv }, buv)
}

/// The values at (u, v) of nets of equal degrees, from one pair of bases
/// (each value is [`Bernstein2::eval`]'s, to the bit: that is this for one
/// net).
///
/// # Panics
/// If the degrees differ.
pub fn eval_nets<const K: usize>(nets: [&Bernstein2; K], u: f64, v: f64) -> [f64; K] {
    let (m, n) = (nets[0].degree_u, nets[0].degree_v);
    assert!(nets.iter().all(|p| p.degree_u == m && p.degree_v == n), "eval_nets needs equal degrees");
    let (mut bu, mut bv): (Coeffs, Coeffs) = (smallvec::smallvec![0.0; m + 1], smallvec::smallvec![0.0; n + 1]);
    super::basis_into(m, u, &mut bu);
    super::basis_into(n, v, &mut bv);
    nets.map(|p| p.coeffs.chunks_exact(n + 1).zip(&bu).map(|(row, b)| b * row.iter().zip(&bv).map(|(c, w)| c * w).sum::<f64>()).sum())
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

// ---------------------------------------------------------------------------
// Operations for the bivariate clipping solver and the surface kernels.

impl Bernstein2 {
    /// Mutable row-major coefficients.
    pub fn coeffs_mut(&mut self) -> &mut [f64] {
        &mut self.coeffs
    }

    /// Row i (fixed i, j = 0..n): the coefficients along v.
    pub fn row(&self, i: usize) -> &[f64] {
        let nv = self.degree_v + 1;
        &self.coeffs[i * nv..(i + 1) * nv]
    }

    /// max |c_ij|: a bound of |p| on the square and the scale of its roundoff.
    pub fn max_abs(&self) -> f64 {
        self.coeffs.iter().fold(0.0, |m, c| m.max(c.abs()))
    }

    /// The polynomial with coefficients |c_ij| (a coefficientwise bound of
    /// |p|, the usual carrier of roundoff bounds: |p·q| <= |p|·|q|).
    pub fn abs(&self) -> Bernstein2 {
        Bernstein2::new(self.degree_u, self.degree_v, self.coeffs.iter().map(|c| c.abs()).collect())
    }

    /// A coefficientwise bound of the terms of ∂p/∂u: m·(|c_ij| + |c_i+1,j|)
    /// at degrees (m - 1, n). It bounds |∂p/∂u| and the differences
    /// m·(c_i+1,j - c_ij) err by up to an ulp of it, so it carries roundoff
    /// bounds through a derivative.
    pub fn derivative_u_bound(&self) -> Bernstein2 {
        let (m, n) = (self.degree_u, self.degree_v);
        if m == 0 {
            return Bernstein2::constant(0.0, 0, n);
        }
        let nv = n + 1;
        let mf = m as f64;
        let c = (0..m)
            .flat_map(|i| (0..nv).map(move |j| (i, j)))
            .map(|(i, j)| mf * (self.coeffs[i * nv + j].abs() + self.coeffs[(i + 1) * nv + j].abs()))
            .collect();
        Bernstein2::new(m - 1, n, c)
    }

    /// The bound of [`Bernstein2::derivative_u_bound`] for ∂p/∂v, at degrees
    /// (m, n - 1).
    pub fn derivative_v_bound(&self) -> Bernstein2 {
        let (m, n) = (self.degree_u, self.degree_v);
        if n == 0 {
            return Bernstein2::constant(0.0, m, 0);
        }
        let nv = n + 1;
        let nf = n as f64;
        let c = (0..=m)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .map(|(i, j)| nf * (self.coeffs[i * nv + j].abs() + self.coeffs[i * nv + j + 1].abs()))
            .collect();
        Bernstein2::new(m, n - 1, c)
    }

    /// (p, ∂p/∂u, ∂p/∂v) at (u, v), without forming the derivative nets:
    /// the net summed against the basis and its derivative in each
    /// direction ([`TensorBasis`]).
    pub fn eval_with_gradient(&self, u: f64, v: f64) -> (f64, f64, f64) {
        TensorBasis::new(self.degree_u, self.degree_v, u, v).eval_with_gradient(&self.coeffs)
    }

    /// (p, p_u, p_v, p_uu, p_uv, p_vv) at (u, v): the net summed against
    /// the basis and its first two derivatives in each direction
    /// ([`TensorJet`]).
    pub fn eval_with_hessian(&self, u: f64, v: f64) -> [f64; 6] {
        TensorJet::new(self.degree_u, self.degree_v, u, v).eval_with_hessian(&self.coeffs)
    }

    /// Bounds of the second derivatives over the square from the control
    /// net: (min p_uu, min p_vv, max |p_uv|), the coefficient ranges of the
    /// nets m(m-1)Δ²_u c (degrees (m-2, n)), n(n-1)Δ²_v c and mnΔ_uΔ_v c.
    /// A degree below 2 gives 0 for that second derivative.
    pub fn second_derivative_bounds(&self) -> (f64, f64, f64) {
        net_second_derivative_bounds(&self.coeffs, self.degree_u, self.degree_v)
    }

    /// [`Bernstein2::second_derivative_bounds`] of a·p + b·q for p and q of
    /// the same degrees, the combination formed on the stack (as
    /// [`Bernstein2::combine`] would form it), not on the heap.
    ///
    /// # Panics
    /// If the degrees differ.
    pub fn combined_second_derivative_bounds(a: f64, p: &Bernstein2, b: f64, q: &Bernstein2) -> (f64, f64, f64) {
        assert!(p.degree_u == q.degree_u && p.degree_v == q.degree_v, "combined bounds need equal degrees");
        let c: smallvec::SmallVec<[f64; 64]> = p.coeffs.iter().zip(&q.coeffs).map(|(x, y)| a * x + b * y).collect();
        net_second_derivative_bounds(&c, p.degree_u, p.degree_v)
    }

    /// The mean of (∂p/∂u, ∂p/∂v) over the square, exactly:
    /// ∫∫ p_u = ∫ (p(1, v) - p(0, v)) dv = mean_j c_mj - mean_j c_0j (each
    /// B_j^n integrates to 1/(n + 1)), and likewise in v. O(m + n); a cheap
    /// stand-in for the gradient at the center on a small square.
    pub fn mean_gradient(&self) -> (f64, f64) {
        let (m, nv) = (self.degree_u, self.degree_v + 1);
        let mean = |it: &mut dyn Iterator<Item = f64>, count: usize| it.sum::<f64>() / count as f64;
        let pu = if m == 0 { 0.0 } else { mean(&mut self.row(m).iter().copied(), nv) - mean(&mut self.row(0).iter().copied(), nv) };
        let pv = if nv == 1 {
            0.0
        } else {
            mean(&mut (0..=m).map(|i| self.coeffs[i * nv + nv - 1]), m + 1) - mean(&mut (0..=m).map(|i| self.coeffs[i * nv]), m + 1)
        };
        (pu, pv)
    }

    /// Restricts p in u to \[a, b\] ⊆ \[0, 1\] (v untouched), in place:
    /// de Casteljau in u with whole rows as the points (vectorizes along v).
    pub fn restrict_u_in_place(&mut self, a: f64, b: f64) {
        if (a <= 0.0 && b >= 1.0) || self.degree_u == 0 {
            return;
        }
        restrict_rows(&mut self.coeffs, self.degree_v + 1, a, b);
    }

    /// Restricts p in v to \[a, b\] ⊆ \[0, 1\] (u untouched), in place:
    /// each row (contiguous, fixed i) restricted as a univariate polynomial
    /// ([`super::restrict_in_place`]); no allocation.
    pub fn restrict_v_in_place(&mut self, a: f64, b: f64) {
        if (a <= 0.0 && b >= 1.0) || self.degree_v == 0 {
            return;
        }
        restrict_within_rows(&mut self.coeffs, self.degree_v + 1, a, b);
    }

    /// Restricts p to \[u0, u1\] × \[v0, v1\] in place (see
    /// [`Bernstein2::restrict`]); no allocation.
    pub fn restrict_in_place(&mut self, u0: f64, u1: f64, v0: f64, v1: f64) {
        self.restrict_u_in_place(u0, u1);
        self.restrict_v_in_place(v0, v1);
    }

    /// Makes `self` the restriction of `src` (of any degrees) to
    /// \[u0, u1\] × \[v0, v1\], reusing `self`'s storage.
    pub fn assign_restricted(&mut self, src: &Bernstein2, u0: f64, u1: f64, v0: f64, v1: f64) {
        self.assign(src);
        self.restrict_in_place(u0, u1, v0, v1);
    }

    /// The halves \[0, t\] and \[t, 1\] in u, each reparametrized to \[0, 1\],
    /// by one de Casteljau pass with whole rows as the points: the working
    /// net ends as the right half, and level k's first row is row k of the
    /// left half.
    pub fn split_u(&self, t: f64) -> (Bernstein2, Bernstein2) {
        let (mut left, mut right) = (self.clone(), self.clone());
        self.split_u_into(t, &mut left, &mut right);
        (left, right)
    }

    /// [`Bernstein2::split_u`] into existing storage (reused, no
    /// allocation once it is large enough).
    pub fn split_u_into(&self, t: f64, left: &mut Bernstein2, right: &mut Bernstein2) {
        right.assign(self);
        left.assign(self);
        // The row lengths of bicubic nets and their squares as constants
        // (the inlined loops unrolled); any other length the same way.
        let (r, l) = (&mut right.coeffs, &mut left.coeffs);
        match self.degree_v + 1 {
            4 => split_rows(r, l, 4, t),
            7 => split_rows(r, l, 7, t),
            nv => split_rows(r, l, nv, t),
        }
    }

    /// Makes self a copy of `other`, in its own storage.
    pub fn assign(&mut self, other: &Bernstein2) {
        self.degree_u = other.degree_u;
        self.degree_v = other.degree_v;
        self.coeffs.clear();
        self.coeffs.extend_from_slice(&other.coeffs);
    }

    /// The halves \[0, t\] and \[t, 1\] in v (see [`Bernstein2::split_u`]),
    /// row by row.
    pub fn split_v(&self, t: f64) -> (Bernstein2, Bernstein2) {
        let (mut left, mut right) = (self.clone(), self.clone());
        self.split_v_into(t, &mut left, &mut right);
        (left, right)
    }

    /// [`Bernstein2::split_v`] into existing storage (see
    /// [`Bernstein2::split_u_into`]).
    pub fn split_v_into(&self, t: f64, left: &mut Bernstein2, right: &mut Bernstein2) {
        right.assign(self);
        left.assign(self);
        let (r, l) = (&mut right.coeffs, &mut left.coeffs);
        split_within_rows(r, l, self.degree_v + 1, t);
    }

    /// p at every point of the grid `us` × `vs`, into `out` (row-major,
    /// `out[a * vs.len() + b]` = p(us\[a\], vs\[b\])): the Bernstein basis
    /// values at the grid's coordinates once, then two small matrix
    /// products, O(m·n·(|us| + |vs|)) instead of a de Casteljau per point.
    ///
    /// # Panics
    /// If `out` is shorter than the grid.
    pub fn eval_grid(&self, us: &[f64], vs: &[f64], out: &mut [f64]) {
        TensorGrid::new(self.degree_u, self.degree_v, us, vs).eval(&self.coeffs, out);
    }

    /// a·p + b·q for p and q of the same degrees (a coefficientwise
    /// combination: no elevation).
    ///
    /// # Panics
    /// If the degrees differ.
    pub fn combine(a: f64, p: &Bernstein2, b: f64, q: &Bernstein2) -> Bernstein2 {
        assert!(p.degree_u == q.degree_u && p.degree_v == q.degree_v, "combine needs equal degrees");
        Bernstein2::new(p.degree_u, p.degree_v, p.coeffs.iter().zip(&q.coeffs).map(|(x, y)| a * x + b * y).collect())
    }

    /// The same polynomial written at degrees (du, dv) >= its own.
    ///
    /// # Panics
    /// If a target degree is below the current one.
    pub fn elevate_to(&self, du: usize, dv: usize) -> Bernstein2 {
        assert!(du >= self.degree_u && dv >= self.degree_v, "cannot elevate to a lower degree");
        self.elevate(du - self.degree_u, dv - self.degree_v)
    }
}

/// De Casteljau at t on a polynomial whose Bernstein "coefficients" are
/// the rows of `right` (rows of `len` values; a copy of the net): `right`
/// becomes the part on \[t, 1\] and rows 1.. of `left` (a copy of the
/// net too, so its row 0 is already right) the part on \[0, t\]. Inlined,
/// so that a constant `len` unrolls the row operations.
#[inline(always)]
fn split_rows(right: &mut [f64], left: &mut [f64], len: usize, t: f64) {
    let m = right.len() / len - 1;
    let s = 1.0 - t;
    for level in 1..=m {
        for k in 0..=(m - level) {
            let (head, tail) = right.split_at_mut((k + 1) * len);
            for (x, y) in head[k * len..(k + 1) * len].iter_mut().zip(&tail[..len]) {
                *x = s * *x + t * y;
            }
        }
        left[level * len..(level + 1) * len].copy_from_slice(&right[..len]);
    }
}

/// [`super::split_in_place`] at t on each row of `right` (rows of `len`
/// values, the v direction of a row-major net), the left parts into
/// `left`'s rows; rows of 4 and 7 values as arrays of that length (the
/// inlined univariate loops unrolled).
fn split_within_rows(right: &mut [f64], left: &mut [f64], len: usize, t: f64) {
    fn fixed<const L: usize>(right: &mut [f64], left: &mut [f64], t: f64) {
        for (r, l) in right.chunks_exact_mut(L).zip(left.chunks_exact_mut(L)) {
            let (r, l): (&mut [f64; L], &mut [f64; L]) = (r.try_into().expect("a row"), l.try_into().expect("a row"));
            super::split_in_place(r, t, l);
        }
    }
    match len {
        4 => fixed::<4>(right, left, t),
        7 => fixed::<7>(right, left, t),
        _ => right.chunks_exact_mut(len).zip(left.chunks_exact_mut(len)).for_each(|(r, l)| super::split_in_place(r, t, l)),
    }
}

/// Restricts a polynomial whose Bernstein "coefficients" are the rows of
/// `c` (rows of `len` values) to \[a, b\] ⊆ \[0, 1\], in place: the steps of
/// [`super::restrict_in_place`] with each scalar operation done on a whole
/// row.
pub(crate) fn restrict_rows(c: &mut [f64], len: usize, a: f64, b: f64) {
    // The row lengths of bicubic nets and their squares (and the s-nets of
    // a bicubic's squared distance to a moving point, [`super::trivariate`])
    // as constants (the inlined loops unrolled); any other length the same
    // way.
    match len {
        4 => restrict_rows_of(c, 4, a, b),
        7 => restrict_rows_of(c, 7, a, b),
        49 => restrict_rows_of(c, 49, a, b),
        _ => restrict_rows_of(c, len, a, b),
    }
}

/// The steps of [`restrict_rows`]. Inlined, so that a constant `len`
/// unrolls the row operations.
#[inline(always)]
fn restrict_rows_of(c: &mut [f64], len: usize, a: f64, b: f64) {
    let n = c.len() / len - 1;
    if b < 1.0 {
        // Keep [0, b]: level r replaces row k (k >= r, highest first) by
        // (1 - b)·row[k-1] + b·row[k].
        let s = 1.0 - b;
        for r in 1..=n {
            for k in (r..=n).rev() {
                let (head, tail) = c.split_at_mut(k * len);
                let prev = &head[(k - 1) * len..k * len];
                for (x, p) in tail[..len].iter_mut().zip(prev) {
                    *x = s * p + b * *x;
                }
            }
        }
    }
    if a > 0.0 {
        // Keep [a/b, 1] of it: row[k] = (1 - t)·row[k] + t·row[k+1], k < level.
        let t = a / b;
        let s = 1.0 - t;
        for m in (1..=n).rev() {
            for k in 0..m {
                let (head, tail) = c.split_at_mut((k + 1) * len);
                let next = &tail[..len];
                for (x, q) in head[k * len..(k + 1) * len].iter_mut().zip(next) {
                    *x = s * *x + t * q;
                }
            }
        }
    }
}

/// Restricts each row of `c` (rows of `len` values, each a univariate
/// polynomial in v) to \[a, b\] ⊆ \[0, 1\], in place
/// ([`super::restrict_in_place`]; rows of 4 and 7 values as arrays of that
/// length, the inlined univariate loops unrolled).
pub(crate) fn restrict_within_rows(c: &mut [f64], len: usize, a: f64, b: f64) {
    fn fixed<const L: usize>(c: &mut [f64], a: f64, b: f64) {
        for r in c.chunks_exact_mut(L) {
            let r: &mut [f64; L] = r.try_into().expect("a row");
            super::restrict_in_place(r, a, b);
        }
    }
    match len {
        4 => fixed::<4>(c, a, b),
        7 => fixed::<7>(c, a, b),
        _ => c.chunks_exact_mut(len).for_each(|r| super::restrict_in_place(r, a, b)),
    }
}

/// The tensor-product basis at one point with first and second
/// derivatives in each direction ([`super::basis_with_derivatives_into`]):
/// like [`TensorBasis`], shared by the nets evaluated at the same point;
/// a net then costs 6 (m + 1)(n + 1) multiply-adds.
#[derive(Clone, Debug)]
pub struct TensorJet {
    u: [Coeffs; 3],
    v: [Coeffs; 3],
}

impl TensorJet {
    /// The basis of degrees (m, n) at (u, v) (any real u, v).
    pub fn new(m: usize, n: usize, u: f64, v: f64) -> Self {
        let zeros = |k: usize| -> Coeffs { smallvec::smallvec![0.0; k + 1] };
        let mut jet = Self { u: [zeros(m), zeros(m), zeros(m)], v: [zeros(n), zeros(n), zeros(n)] };
        let [bu, du, ddu] = &mut jet.u;
        super::basis_with_derivatives_into(m, u, bu, du, ddu);
        let [bv, dv, ddv] = &mut jet.v;
        super::basis_with_derivatives_into(n, v, bv, dv, ddv);
        jet
    }

    /// (p, p_u, p_v, p_uu, p_uv, p_vv) of the row-major net `c` of the
    /// jet's degrees.
    pub fn eval_with_hessian(&self, c: &[f64]) -> [f64; 6] {
        // Rows of bicubic nets at a constant length (the loops unrolled).
        match self.v[0].len() {
            4 => self.hessian_rows(c, 4),
            nv => self.hessian_rows(c, nv),
        }
    }

    /// [`TensorJet::eval_with_hessian`] with rows of `nv` coefficients.
    #[inline(always)]
    fn hessian_rows(&self, c: &[f64], nv: usize) -> [f64; 6] {
        let [bu, du, ddu] = &self.u;
        let [bv, dv, ddv] = &self.v;
        let (bv, dv, ddv) = (&bv[..nv], &dv[..nv], &ddv[..nv]);
        let mut out = [0.0; 6];
        for (((row, bu), du), ddu) in c.chunks_exact(nv).zip(bu).zip(du).zip(ddu) {
            let (mut r, mut rv, mut rvv) = (0.0, 0.0, 0.0);
            for (((x, bv), dv), ddv) in row.iter().zip(bv).zip(dv).zip(ddv) {
                r += bv * x;
                rv += dv * x;
                rvv += ddv * x;
            }
            out[0] += bu * r;
            out[1] += du * r;
            out[2] += bu * rv;
            out[3] += ddu * r;
            out[4] += du * rv;
            out[5] += bu * rvv;
        }
        out
    }
}

/// The tensor-product Bernstein basis of degrees (m, n) at every point of
/// a grid `us` × `vs` (the basis values at each coordinate once), shared by
/// the nets evaluated on the same grid (a patch's numerators and weight);
/// each net then costs two small matrix products,
/// O(m·n·|us| + n·|us|·|vs|).
#[derive(Clone, Debug)]
pub struct TensorGrid {
    n: usize,
    /// B_i^m(us\[a\]) at `bu[a * (m + 1) + i]`.
    bu: smallvec::SmallVec<[f64; 64]>,
    /// B_j^n(vs\[b\]) at `bv[b * (n + 1) + j]`.
    bv: smallvec::SmallVec<[f64; 64]>,
}

impl TensorGrid {
    /// The basis of degrees (m, n) on the grid `us` × `vs`.
    pub fn new(m: usize, n: usize, us: &[f64], vs: &[f64]) -> Self {
        let mut bu: smallvec::SmallVec<[f64; 64]> = smallvec::smallvec![0.0; us.len() * (m + 1)];
        for (&u, b) in us.iter().zip(bu.chunks_exact_mut(m + 1)) {
            super::basis_into(m, u, b);
        }
        let mut bv: smallvec::SmallVec<[f64; 64]> = smallvec::smallvec![0.0; vs.len() * (n + 1)];
        for (&v, b) in vs.iter().zip(bv.chunks_exact_mut(n + 1)) {
            super::basis_into(n, v, b);
        }
        Self { n, bu, bv }
    }

    /// The row-major net `c` of the grid's degrees at every grid point,
    /// into `out` (row-major: `out[a * |vs| + b]` = p(us\[a\], vs\[b\])).
    ///
    /// # Panics
    /// If `out` is shorter than the grid.
    pub fn eval(&self, c: &[f64], out: &mut [f64]) {
        let nv = self.n + 1;
        let m1 = c.len() / nv;
        let count_v = self.bv.len() / nv;
        let mut row: Coeffs = smallvec::smallvec![0.0; nv];
        for (bu, out_row) in self.bu.chunks_exact(m1).zip(out.chunks_mut(count_v)) {
            row.iter_mut().for_each(|x| *x = 0.0);
            for (ci, b) in c.chunks_exact(nv).zip(bu) {
                for (x, c) in row.iter_mut().zip(ci) {
                    *x += b * c;
                }
            }
            for (o, bj) in out_row.iter_mut().zip(self.bv.chunks_exact(nv)) {
                *o = row.iter().zip(bj).map(|(x, y)| x * y).sum();
            }
        }
    }
}

/// The tensor-product Bernstein basis and its first derivatives at one
/// point (u, v): B_i^m(u), B_i^m'(u), B_j^n(v), B_j^n'(v). Evaluating
/// several nets of degrees (m, n) at the same point (the numerators and
/// the weight of a patch, the two plane functions of a ray) shares it:
/// each net then costs 3 (m + 1)(n + 1) multiply-adds. The basis comes
/// from de Casteljau's triangle (every term in \[0, 1\] for u, v in
/// \[0, 1\]), so a value errs by a few (m + n) ulps of Σ |c_ij| B_i B_j.
#[derive(Clone, Debug)]
pub struct TensorBasis {
    bu: Coeffs,
    du: Coeffs,
    bv: Coeffs,
    dv: Coeffs,
}

impl TensorBasis {
    /// The basis of degrees (m, n) at (u, v) (any real u, v).
    #[inline]
    pub fn new(m: usize, n: usize, u: f64, v: f64) -> Self {
        let zeros = |len: usize| Coeffs::from_elem(0.0, len);
        let mut basis = Self { bu: zeros(m + 1), du: zeros(m + 1), bv: zeros(n + 1), dv: zeros(n + 1) };
        super::basis_with_derivative_into(m, u, &mut basis.bu, &mut basis.du);
        super::basis_with_derivative_into(n, v, &mut basis.bv, &mut basis.dv);
        basis
    }

    /// (p, ∂p/∂u, ∂p/∂v) of the row-major net `c` of the basis's degrees.
    pub fn eval_with_gradient(&self, c: &[f64]) -> (f64, f64, f64) {
        // Rows of bicubic nets at a constant length (the loops unrolled).
        match self.bv.len() {
            4 => self.eval_rows(c, 4),
            nv => self.eval_rows(c, nv),
        }
    }

    /// [`TensorBasis::eval_with_gradient`] with rows of `nv` coefficients.
    #[inline(always)]
    fn eval_rows(&self, c: &[f64], nv: usize) -> (f64, f64, f64) {
        let (bv, dv) = (&self.bv[..nv], &self.dv[..nv]);
        let (mut p, mut pu, mut pv) = (0.0, 0.0, 0.0);
        for ((row, bu), du) in c.chunks_exact(nv).zip(&self.bu).zip(&self.du) {
            let (mut r, mut rv) = (0.0, 0.0);
            for ((x, bv), dv) in row.iter().zip(bv).zip(dv) {
                r += bv * x;
                rv += dv * x;
            }
            p += bu * r;
            pu += du * r;
            pv += bu * rv;
        }
        (p, pu, pv)
    }
}

/// N_u·W - N·W_u: the numerator of ∂(N/W)/∂u (the bivariate quotient rule;
/// ∂(N/W)/∂u = this / W²). With W of degree (0, 0) (a polynomial patch)
/// this is N_u·W at degrees (m - 1, n); otherwise both products are at
/// degrees (m + m' - 1, n + n').
pub fn quotient_rule_numerator_u(num: &Bernstein2, den: &Bernstein2) -> Bernstein2 {
    if den.degree_u == 0 && den.degree_v == 0 {
        return num.derivative_u().scale(den.coeffs[0]);
    }
    let a = dot(std::slice::from_ref(&num.derivative_u()), std::slice::from_ref(den));
    let b = dot(std::slice::from_ref(num), std::slice::from_ref(&den.derivative_u()));
    Bernstein2::combine(1.0, &a, -1.0, &b)
}

/// N_v·W - N·W_v: the numerator of ∂(N/W)/∂v (see
/// [`quotient_rule_numerator_u`]).
pub fn quotient_rule_numerator_v(num: &Bernstein2, den: &Bernstein2) -> Bernstein2 {
    if den.degree_u == 0 && den.degree_v == 0 {
        return num.derivative_v().scale(den.coeffs[0]);
    }
    let a = dot(std::slice::from_ref(&num.derivative_v()), std::slice::from_ref(den));
    let b = dot(std::slice::from_ref(num), std::slice::from_ref(&den.derivative_v()));
    Bernstein2::combine(1.0, &a, -1.0, &b)
}

/// Σ_c x_c · y_c of two lists of tensor-product polynomials (all x_c of one
/// pair of degrees, all y_c of another), accumulated in the scaled basis
/// C(m,i)C(n,j) and normalized once: the form of S_u·(S - Q) and |S - Q|².
///
/// # Panics
/// If the lists differ in length or their degrees differ within a list.
pub fn dot(x: &[Bernstein2], y: &[Bernstein2]) -> Bernstein2 {
    assert_eq!(x.len(), y.len(), "dot needs lists of the same length");
    let (m1, n1) = (x[0].degree_u, x[0].degree_v);
    let (m2, n2) = (y[0].degree_u, y[0].degree_v);
    assert!(
        x.iter().all(|p| p.degree_u == m1 && p.degree_v == n1) && y.iter().all(|p| p.degree_u == m2 && p.degree_v == n2),
        "dot needs equal degrees within each list"
    );
    let (m, n) = (m1 + m2, n1 + n2);
    let mut c = vec![0.0; (m + 1) * (n + 1)];
    let mut scratch = Vec::new();
    for (p, q) in x.iter().zip(y) {
        accumulate_product(&mut c, p, q, &mut scratch);
    }
    normalize_product(&mut c, m, n);
    Bernstein2::new(m, n, c)
}

/// The scale factors C(m, i)·C(n, j) of a net of degrees (m, n), row-major.
fn scale_factors(m: usize, n: usize, out: &mut Vec<f64>) {
    out.clear();
    for i in 0..=m {
        let bi = binomial(m, i);
        out.extend((0..=n).map(|j| bi * binomial(n, j)));
    }
}

/// Adds p·q to `c` (degrees (m + m', n + n')) in the scaled basis:
/// c_(i1+i2)(j1+j2) += C(m,i1)C(n,j1) p_i1j1 · C(m',i2)C(n',j2) q_i2j2.
/// [`normalize_product`] divides by C(m+m', i)C(n+n', j) at the end.
/// `scratch` holds q's scaled net (reused across calls).
fn accumulate_product(c: &mut [f64], p: &Bernstein2, q: &Bernstein2, scratch: &mut Vec<f64>) {
    let (m1, n1, m2, n2) = (p.degree_u, p.degree_v, q.degree_u, q.degree_v);
    let nv = n1 + n2 + 1;
    let (r1, r2) = (n1 + 1, n2 + 1);
    scale_factors(m2, n2, scratch);
    for (s, y) in scratch.iter_mut().zip(&q.coeffs) {
        *s *= y;
    }
    for i1 in 0..=m1 {
        let bi = binomial(m1, i1);
        for j1 in 0..=n1 {
            let a = bi * binomial(n1, j1) * p.coeffs[i1 * r1 + j1];
            if a == 0.0 {
                continue;
            }
            for (i2, brow) in scratch.chunks_exact(r2).enumerate() {
                let base = (i1 + i2) * nv + j1;
                for (o, bv) in c[base..base + r2].iter_mut().zip(brow) {
                    *o += a * bv;
                }
            }
        }
    }
}

/// Divides a product accumulated by [`accumulate_product`] (degrees (m, n))
/// by its scale factors C(m, i)·C(n, j).
fn normalize_product(c: &mut [f64], m: usize, n: usize) {
    let nv = n + 1;
    for (i, row) in c.chunks_exact_mut(nv).enumerate().take(m + 1) {
        let bi = binomial(m, i);
        for (j, x) in row.iter_mut().enumerate() {
            *x /= bi * binomial(n, j);
        }
    }
}

/// (min, max) of the coefficient ratios a_ij / b_ij of two polynomials of
/// the same degrees with every b_ij > 0: bounds of a / b on the square
/// (a / b is a convex combination of the ratios, with weights b_ij B_ij / b).
///
/// # Panics
/// If the degrees differ.
pub fn ratio_bounds(a: &Bernstein2, b: &Bernstein2) -> (f64, f64) {
    assert!(a.degree_u() == b.degree_u() && a.degree_v() == b.degree_v(), "ratio_bounds needs equal degrees");
    a.coeffs().iter().zip(b.coeffs()).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (x, y)| {
        let r = x / y;
        (lo.min(r), hi.max(r))
    })
}

/// Restricts, in u, the polynomial of a row-major net kept outside a
/// [`Bernstein2`] (rows of `len` coefficients, one row per u index) to
/// \[a, b\] ⊆ \[0, 1\], in place: what [`Bernstein2::restrict_u_in_place`]
/// does, for callers that keep their nets in fixed-size buffers (the ray
/// kernel's cells).
pub fn restrict_net_u_in_place(c: &mut [f64], len: usize, a: f64, b: f64) {
    if (a <= 0.0 && b >= 1.0) || c.len() <= len {
        return;
    }
    restrict_rows(c, len, a, b);
}

/// Restricts, in v, the polynomial of a row-major net (rows of `len`
/// coefficients) to \[a, b\] ⊆ \[0, 1\], in place: each row restricted as a
/// univariate polynomial ([`super::restrict_in_place`]).
pub fn restrict_net_v_in_place(c: &mut [f64], len: usize, a: f64, b: f64) {
    if (a <= 0.0 && b >= 1.0) || len <= 1 {
        return;
    }
    restrict_within_rows(c, len, a, b);
}

/// The projection of a row-major net (rows of `len` coefficients, the
/// polynomial's degree in v plus one) along v (`in_u`: for each row i,
/// (min_j c_ij, max_j c_ij)) or along u (for each column j, (min_i c_ij,
/// max_i c_ij)): the lower and upper chains whose hull bivariate clipping
/// meets with the axis ([`crate::clip::bivariate::clip_envelope`]).
pub fn net_envelope(c: &[f64], len: usize, in_u: bool) -> (Coeffs, Coeffs) {
    match len {
        4 => envelope_of(c.len(), 4, in_u, |k| c[k]),
        _ => envelope_of(c.len(), len, in_u, |k| c[k]),
    }
}

/// [`net_envelope`] of a·p + b·q for nets p and q of one shape, without
/// forming the combination (each coefficient computed as a·p_ij + b·q_ij).
#[inline]
pub fn net_combined_envelope(a: f64, p: &[f64], b: f64, q: &[f64], len: usize, in_u: bool) -> (Coeffs, Coeffs) {
    assert_eq!(p.len(), q.len(), "combined envelopes need nets of one shape");
    // Rows of bicubic nets at a constant length (the loops unrolled).
    match len {
        4 => envelope_of(p.len(), 4, in_u, |k| a * p[k] + b * q[k]),
        _ => envelope_of(p.len(), len, in_u, |k| a * p[k] + b * q[k]),
    }
}

/// The envelope of the net of `size` coefficients whose k-th (row-major)
/// is `coeff(k)`.
#[inline(always)]
fn envelope_of(size: usize, len: usize, in_u: bool, coeff: impl Fn(usize) -> f64) -> (Coeffs, Coeffs) {
    let rows = size / len;
    let count = if in_u { rows } else { len };
    let filled = |x: f64| if count <= 16 { Coeffs::from_buf_and_len([x; 16], count) } else { Coeffs::from_elem(x, count) };
    let (mut lo, mut hi) = (filled(f64::INFINITY), filled(f64::NEG_INFINITY));
    let (l, h) = (&mut lo[..], &mut hi[..]);
    for i in 0..rows {
        for j in 0..len {
            let c = coeff(i * len + j);
            let k = if in_u { i } else { j };
            if c < l[k] {
                l[k] = c;
            }
            if c > h[k] {
                h[k] = c;
            }
        }
    }
    (lo, hi)
}

/// The mean of (∂p/∂u, ∂p/∂v) over the square for a row-major net of
/// degrees (m, n) kept outside a [`Bernstein2`] (see
/// [`Bernstein2::mean_gradient`]: mean of the last row minus mean of the
/// first, likewise for the columns).
pub fn net_mean_gradient(c: &[f64], m: usize, n: usize) -> (f64, f64) {
    let nv = n + 1;
    let pu = if m == 0 { 0.0 } else { (c[m * nv..].iter().sum::<f64>() - c[..nv].iter().sum::<f64>()) / nv as f64 };
    let pv = if n == 0 { 0.0 } else { (0..=m).map(|i| c[i * nv + n] - c[i * nv]).sum::<f64>() / (m + 1) as f64 };
    (pu, pv)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Bernstein2 {
        Bernstein2::new(2, 1, vec![1.0, -0.5, 0.3, 2.0, -1.2, 0.8])
    }

    #[test]
    fn quotient_rule_dot_gradient_and_in_place_restriction() {
        let n = sample();
        let w = Bernstein2::new(2, 1, vec![1.0, 0.5, 2.0, 0.7, 1.5, 0.9]);
        let qu = quotient_rule_numerator_u(&n, &w);
        let qv = quotient_rule_numerator_v(&n, &w);
        let h = 1e-6;
        let r = |u: f64, v: f64| n.eval(u, v) / w.eval(u, v);
        let d = dot(&[n.clone(), w.clone()], &[w.clone(), n.clone()]);
        for (u, v) in [(0.1, 0.2), (0.5, 0.5), (0.9, 0.33)] {
            let ww = w.eval(u, v);
            let fu = (r(u + h, v) - r(u - h, v)) / (2.0 * h);
            let fv = (r(u, v + h) - r(u, v - h)) / (2.0 * h);
            assert!((qu.eval(u, v) / (ww * ww) - fu).abs() < 1e-6);
            assert!((qv.eval(u, v) / (ww * ww) - fv).abs() < 1e-6);
            assert!((d.eval(u, v) - 2.0 * n.eval(u, v) * ww).abs() < 1e-12);
            let (p, pu, pv) = n.eval_with_gradient(u, v);
            assert!((p - n.eval(u, v)).abs() < 1e-14);
            assert!((pu - n.derivative_u().eval(u, v)).abs() < 1e-12 && (pv - n.derivative_v().eval(u, v)).abs() < 1e-12);
        }
        let mut a = n.clone();
        a.restrict_u_in_place(0.2, 0.7);
        a.restrict_v_in_place(0.1, 0.9);
        assert_eq!(a.coeffs().len(), n.coeffs().len());
        let b = n.restrict(0.2, 0.7, 0.1, 0.9);
        assert!(a.coeffs().iter().zip(b.coeffs()).all(|(x, y)| (x - y).abs() < 1e-14));
        let pw = Bernstein2::constant(2.0, 0, 0);
        let qp = quotient_rule_numerator_u(&n, &pw);
        assert!((qp.eval(0.3, 0.4) - 2.0 * n.derivative_u().eval(0.3, 0.4)).abs() < 1e-14);
        let (l, r) = n.split_u(0.3);
        let (bl, br) = n.split_v(0.6);
        let mut grid = [0.0; 6];
        n.eval_grid(&[0.0, 0.25, 1.0], &[0.4, 1.0], &mut grid);
        for (u, v) in [(0.1, 0.2), (0.5, 0.5), (0.9, 0.33)] {
            assert!((l.eval(u, v) - n.eval(0.3 * u, v)).abs() < 1e-14 && (r.eval(u, v) - n.eval(0.3 + 0.7 * u, v)).abs() < 1e-14);
            assert!((bl.eval(u, v) - n.eval(u, 0.6 * v)).abs() < 1e-14 && (br.eval(u, v) - n.eval(u, 0.6 + 0.4 * v)).abs() < 1e-14);
        }
        for (a, u) in [0.0, 0.25, 1.0].iter().enumerate() {
            for (b, v) in [0.4, 1.0].iter().enumerate() {
                assert!((grid[a * 2 + b] - n.eval(*u, *v)).abs() < 1e-14);
            }
        }
        let e = n.elevate(1, 2);
        let (h, step) = (1e-4, 1e-4);
        for (u, v) in [(0.2, 0.3), (0.7, 0.9)] {
            let [p, pu, pv, puu, puv, pvv] = e.eval_with_hessian(u, v);
            let (_, gu0, gv0) = e.eval_with_gradient(u, v);
            let (_, gu1, gv1) = e.eval_with_gradient(u + h, v);
            let (_, _, gv2) = e.eval_with_gradient(u, v + step);
            assert!((p - e.eval(u, v)).abs() < 1e-13 && (pu - gu0).abs() < 1e-12 && (pv - gv0).abs() < 1e-12);
            assert!(
                (puu - (gu1 - gu0) / h).abs() < 1e-2 && (puv - (gv1 - gv0) / h).abs() < 1e-2 && (pvv - (gv2 - gv0) / step).abs() < 1e-2
            );
            let (auu, avv, buv) = e.second_derivative_bounds();
            assert!(auu <= puu + 1e-12 && avv <= pvv + 1e-12 && puv.abs() <= buv + 1e-12);
        }
        let bound = n.derivative_u_bound();
        let du = n.derivative_u();
        assert!(du.coeffs().iter().zip(bound.coeffs()).all(|(x, y)| x.abs() <= *y));
    }

    #[test]
    /// Against the double sum Σ C(m,i) C(n,j) u^i (1-u)^(m-i) v^j (1-v)^(n-j) c_ij.
    fn eval_nets_matches_the_double_sum() {
        let binomial = |n: usize, k: usize| (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64);
        let basis = |n: usize, i: usize, t: f64| binomial(n, i) * t.powi(i as i32) * (1.0 - t).powi((n - i) as i32);
        for (m, n) in [(0, 0), (1, 3), (3, 3), (4, 2)] {
            let net =
                |k: usize| Bernstein2::new(m, n, (0..(m + 1) * (n + 1)).map(|i| ((i * 7 + k * 3) % 11) as f64 * 0.37 - 1.3).collect());
            let nets = [net(0), net(1), net(2)];
            for (u, v) in [(0.0, 0.0), (0.3, 0.8), (1.0, 0.45), (-0.2, 1.1)] {
                let got = eval_nets([&nets[0], &nets[1], &nets[2]], u, v);
                for (p, g) in nets.iter().zip(got) {
                    let want: f64 = (0..=m)
                        .flat_map(|i| (0..=n).map(move |j| (i, j)))
                        .map(|(i, j)| basis(m, i, u) * basis(n, j, v) * p.coeff(i, j))
                        .sum();
                    assert!((g - want).abs() <= 1e-13, "degrees ({m}, {n}) at ({u}, {v}): {g} vs {want}");
                    assert_eq!(g.to_bits(), p.eval(u, v).to_bits());
                }
            }
        }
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

    /// The partial-sign test against the partials sampled densely
    /// (derivative nets formed independently), for combinations with a
    /// net and with a constant; the `_into` splits equal the plain ones.
    #[test]
    fn combined_partial_sign_matches_sampled_partials() {
        // p rises from row to row (its u-differences are all positive); q's
        // differences take both signs in both directions.
        let p = Bernstein2::new(2, 2, vec![0.0, 0.1, 0.2, 1.0, 1.2, 1.1, 2.5, 2.4, 2.6]);
        let q = Bernstein2::new(2, 2, vec![0.0, 1.0, 0.0, 0.5, -1.0, 0.5, 0.0, 1.0, 0.0]);
        let one = Bernstein2::constant(3.0, 0, 0);
        for (a, b, other) in [(1.0, 0.0, &q), (1.0, -0.2, &q), (2.0, 5.0, &one), (1.0, 1.0, &q)] {
            let c = if other.degree_u() == 0 { p.scale(a) } else { Bernstein2::combine(a, &p, b, other) };
            let (du, dv) = (c.derivative_u(), c.derivative_v());
            for (k, d) in [(0, &du), (1, &dv)] {
                let sign = Bernstein2::combined_partial_sign(a, &p, b, other, k, 1e-9);
                let (lo, hi) = d.bounds();
                assert_eq!(
                    sign,
                    if lo > 1e-9 {
                        Some(true)
                    } else if hi < -1e-9 {
                        Some(false)
                    } else {
                        None
                    },
                    "{a} {b} {k}"
                );
                if let Some(positive) = sign {
                    for i in 0..=20 {
                        for j in 0..=20 {
                            let x = d.eval(i as f64 / 20.0, j as f64 / 20.0);
                            assert!(if positive { x > 0.0 } else { x < 0.0 });
                        }
                    }
                }
            }
        }
        let (mut l, mut r) = (Bernstein2::constant(0.0, 0, 0), Bernstein2::constant(0.0, 0, 0));
        p.split_v_into(0.3, &mut l, &mut r);
        assert_eq!((l, r), p.split_v(0.3));
    }

    /// Splits and restrictions at every row length, the unrolled ones (4
    /// and 7 values a row) included, against evaluation at the mapped
    /// parameters.
    #[test]
    fn splits_and_restrictions_at_fixed_and_other_row_lengths() {
        for (m, n) in [(3, 3), (6, 6), (2, 4), (6, 3), (3, 6), (1, 0)] {
            let coeffs = (0..(m + 1) * (n + 1)).map(|k| ((k * 37 % 11) as f64 - 5.0) * 0.3 + (k as f64).sin()).collect();
            let p = Bernstein2::new(m, n, coeffs);
            let (lu, ru) = p.split_u(0.3);
            let (lv, rv) = p.split_v(0.7);
            let r = p.restrict(0.2, 0.65, 0.1, 0.8);
            let mut net = p.coeffs().to_vec();
            restrict_net_u_in_place(&mut net, n + 1, 0.2, 0.65);
            restrict_net_v_in_place(&mut net, n + 1, 0.1, 0.8);
            let rn = Bernstein2::new(m, n, net);
            let scale = p.max_abs();
            for (u, v) in [(0.0, 0.0), (0.1, 0.9), (0.5, 0.5), (0.77, 0.23), (1.0, 1.0)] {
                let close = |a: f64, b: f64| (a - b).abs() <= 1e-13 * scale;
                assert!(close(lu.eval(u, v), p.eval(0.3 * u, v)) && close(ru.eval(u, v), p.eval(0.3 + 0.7 * u, v)), "({m}, {n}) u");
                assert!(close(lv.eval(u, v), p.eval(u, 0.7 * v)) && close(rv.eval(u, v), p.eval(u, 0.7 + 0.3 * v)), "({m}, {n}) v");
                let want = p.eval(0.2 + 0.45 * u, 0.1 + 0.7 * v);
                assert!(close(r.eval(u, v), want) && close(rn.eval(u, v), want), "({m}, {n}) restrict");
            }
        }
    }
}
