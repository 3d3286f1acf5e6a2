//! The Bernstein toolkit: the one place where polynomials are built.
//!
//! A [`Bernstein`] is a polynomial on \[0, 1\] written in the Bernstein basis of
//! degree n,
//!
//! ```text
//! p(t) = Σ_{k=0..n} c_k B_k^n(t),   B_k^n(t) = C(n,k) t^k (1-t)^(n-k).
//! ```
//!
//! Its control polygon is the points (k/n, c_k); the graph of p lies in their
//! convex hull, so `min c_k <= p(t) <= max c_k` on \[0, 1\] (the bound every
//! sign test of the paper uses). Every query builds its functions (distance,
//! sphere test, tangency condition, metaball field) from the operations here:
//! evaluation, split, restriction, product, derivative, degree elevation,
//! sums at unequal degrees. [`bivariate`] holds the tensor-product version
//! and [`rational`] numerator/denominator pairs.
//!
//! All operations are exact in exact arithmetic; in floating point the
//! de Casteljau based ones are backward stable (errors of a few ulps of the
//! largest |c_k| per level).

pub mod bivariate;
pub mod compose;
pub mod rational;
pub mod trivariate;

use smallvec::SmallVec;

/// Roundoff allowance, in ulps per basis function, for a polynomial formed by
/// products and sums of Bernstein coefficients (each coefficient of a
/// product of degrees n and m sums up to min(n, m) + 1 terms).
pub const FORMATION_ULPS: f64 = 4.0;

/// Coefficient storage: inline up to degree 15, on the heap beyond.
pub type Coeffs = SmallVec<[f64; 16]>;

/// Binomial coefficients C(n, k) for n < [`BINOMIAL_TABLE_SIZE`], exact in f64.
const BINOMIAL_TABLE_SIZE: usize = 64;

static BINOMIAL: [[f64; BINOMIAL_TABLE_SIZE]; BINOMIAL_TABLE_SIZE] = binomial_table();

const fn binomial_table() -> [[f64; BINOMIAL_TABLE_SIZE]; BINOMIAL_TABLE_SIZE] {
    let mut t = [[0.0; BINOMIAL_TABLE_SIZE]; BINOMIAL_TABLE_SIZE];
    let mut n = 0;
    while n < BINOMIAL_TABLE_SIZE {
        t[n][0] = 1.0;
        let mut k = 1;
        while k <= n {
            t[n][k] = t[n - 1][k - 1] + if k < n { t[n - 1][k] } else { 0.0 };
            k += 1;
        }
        n += 1;
    }
    t
}

/// C(n, k) as f64 (exact for n < 64; a correctly rounded product beyond).
pub fn binomial(n: usize, k: usize) -> f64 {
    if k > n {
        return 0.0;
    }
    if n < BINOMIAL_TABLE_SIZE {
        return BINOMIAL[n][k];
    }
    let k = k.min(n - k);
    let mut r = 1.0;
    for i in 0..k {
        r = r * (n - i) as f64 / (i + 1) as f64;
    }
    r.round()
}

/// A polynomial on \[0, 1\] in the Bernstein basis of its degree.
#[derive(Clone, Debug, PartialEq)]
pub struct Bernstein {
    coeffs: Coeffs,
}

impl Bernstein {
    /// The polynomial with these Bernstein coefficients (degree = len - 1).
    ///
    /// # Panics
    /// If `coeffs` is empty.
    pub fn new(coeffs: &[f64]) -> Self {
        assert!(!coeffs.is_empty(), "a Bernstein polynomial needs at least one coefficient");
        Self { coeffs: Coeffs::from_slice(coeffs) }
    }

    /// From owned storage (see [`Bernstein::new`]).
    pub fn from_coeffs(coeffs: Coeffs) -> Self {
        assert!(!coeffs.is_empty(), "a Bernstein polynomial needs at least one coefficient");
        Self { coeffs }
    }

    /// The constant `value`, written at `degree`.
    pub fn constant(value: f64, degree: usize) -> Self {
        Self { coeffs: smallvec::smallvec![value; degree + 1] }
    }

    /// Degree n (the basis degree, not necessarily the exact algebraic degree).
    pub fn degree(&self) -> usize {
        self.coeffs.len() - 1
    }

    /// The Bernstein coefficients c_0..c_n.
    pub fn coeffs(&self) -> &[f64] {
        &self.coeffs
    }

    /// Mutable coefficients.
    pub fn coeffs_mut(&mut self) -> &mut [f64] {
        &mut self.coeffs
    }

    /// p(t) by de Casteljau's algorithm (stable for t in \[0, 1\], valid for any t).
    pub fn eval(&self, t: f64) -> f64 {
        eval_coeffs(&self.coeffs, t)
    }

    /// (p(t), p'(t)) ([`eval_coeffs_with_derivative`]).
    pub fn eval_with_derivative(&self, t: f64) -> (f64, f64) {
        eval_coeffs_with_derivative(&self.coeffs, t)
    }

    /// The two halves at t: left is p on \[0, t\], right is p on \[t, 1\], each
    /// reparametrized to \[0, 1\] (one de Casteljau pass, [`split_in_place`]).
    pub fn split_at(&self, t: f64) -> (Bernstein, Bernstein) {
        let mut right = self.coeffs.clone();
        let mut left = self.coeffs.clone();
        split_in_place(&mut right, t, &mut left);
        (Bernstein { coeffs: left }, Bernstein { coeffs: right })
    }

    /// p restricted to \[a, b\] ⊆ \[0, 1\] and reparametrized to \[0, 1\].
    pub fn restrict(&self, a: f64, b: f64) -> Bernstein {
        let mut c = self.coeffs.clone();
        restrict_in_place(&mut c, a, b);
        Bernstein { coeffs: c }
    }

    /// p' as a polynomial of degree n - 1 (degree 0 and value 0 for a constant).
    pub fn derivative(&self) -> Bernstein {
        let n = self.degree();
        if n == 0 {
            return Bernstein::constant(0.0, 0);
        }
        let nf = n as f64;
        let coeffs = self.coeffs.windows(2).map(|w| nf * (w[1] - w[0])).collect();
        Bernstein { coeffs }
    }

    /// The same polynomial written at degree n + r.
    pub fn elevate(&self, r: usize) -> Bernstein {
        if r == 0 {
            return self.clone();
        }
        let n = self.degree();
        let m = n + r;
        let mut coeffs = Coeffs::with_capacity(m + 1);
        for k in 0..=m {
            let lo = k.saturating_sub(r);
            let hi = k.min(n);
            let mut acc = 0.0;
            for i in lo..=hi {
                acc += binomial(n, i) * binomial(r, k - i) * self.coeffs[i];
            }
            coeffs.push(acc / binomial(m, k));
        }
        Bernstein { coeffs }
    }

    /// The same polynomial written at `degree` (>= its degree).
    ///
    /// # Panics
    /// If `degree` is below the current degree.
    pub fn elevate_to(&self, degree: usize) -> Bernstein {
        assert!(degree >= self.degree(), "cannot elevate to a lower degree");
        self.elevate(degree - self.degree())
    }

    /// p · q at degree n + m (the binomial product formula).
    pub fn mul(&self, other: &Bernstein) -> Bernstein {
        let n = self.degree();
        let m = other.degree();
        if m == 0 {
            return self.scale(other.coeffs[0]);
        }
        if n == 0 {
            return other.scale(self.coeffs[0]);
        }
        let mut coeffs: Coeffs = smallvec::smallvec![0.0; n + m + 1];
        accumulate_product(&self.coeffs, &other.coeffs, &mut coeffs);
        divide_by_binomials(&mut coeffs);
        Bernstein { coeffs }
    }

    /// p².
    pub fn square(&self) -> Bernstein {
        self.mul(self)
    }

    /// p + q, written at the larger degree.
    pub fn add(&self, other: &Bernstein) -> Bernstein {
        self.combine(other, 1.0)
    }

    /// p - q, written at the larger degree.
    pub fn sub(&self, other: &Bernstein) -> Bernstein {
        self.combine(other, -1.0)
    }

    /// p + s·q at the larger degree.
    pub fn add_scaled(&self, other: &Bernstein, s: f64) -> Bernstein {
        self.combine(other, s)
    }

    fn combine(&self, other: &Bernstein, s: f64) -> Bernstein {
        let d = self.degree().max(other.degree());
        let a = if self.degree() < d { self.elevate_to(d) } else { self.clone() };
        let mut out = a;
        if other.degree() < d {
            let b = other.elevate_to(d);
            out.coeffs.iter_mut().zip(b.coeffs.iter()).for_each(|(x, y)| *x += s * y);
        } else {
            out.coeffs.iter_mut().zip(other.coeffs.iter()).for_each(|(x, y)| *x += s * y);
        }
        out
    }

    /// s · p.
    pub fn scale(&self, s: f64) -> Bernstein {
        Bernstein { coeffs: self.coeffs.iter().map(|c| c * s).collect() }
    }

    /// p + s (a constant shift: every coefficient moves by s).
    pub fn shift(&self, s: f64) -> Bernstein {
        Bernstein { coeffs: self.coeffs.iter().map(|c| c + s).collect() }
    }

    /// (min c_k, max c_k): bounds of p on \[0, 1\] by the convex hull property.
    pub fn bounds(&self) -> (f64, f64) {
        coeff_bounds(&self.coeffs)
    }

    /// max |c_k|: a bound of |p| on \[0, 1\] and the scale of its roundoff.
    pub fn max_abs(&self) -> f64 {
        self.coeffs.iter().fold(0.0, |m, c| m.max(c.abs()))
    }

    /// True when every coefficient is strictly positive or every one strictly
    /// negative: a proof that p has no zero on \[0, 1\].
    pub fn has_one_sign(&self) -> bool {
        let (lo, hi) = self.bounds();
        lo > 0.0 || hi < 0.0
    }

    /// A coefficientwise bound of |p'| for a p with nonnegative coefficients
    /// (n·max of neighbouring coefficients), at degree n - 1; used to carry
    /// roundoff bounds through a derivative.
    pub fn derivative_bound(&self) -> Bernstein {
        let n = self.degree();
        if n == 0 {
            return Bernstein::constant(0.0, 0);
        }
        let nf = n as f64;
        Bernstein { coeffs: self.coeffs.windows(2).map(|w| nf * w[0].abs().max(w[1].abs())).collect() }
    }

    /// The power-basis coefficients a_0..a_n with p(t) = Σ a_i t^i (for tests
    /// and references; ill-conditioned at high degree).
    pub fn to_power_basis(&self) -> Vec<f64> {
        let n = self.degree();
        let mut a = vec![0.0; n + 1];
        for k in 0..=n {
            // B_k^n = C(n,k) t^k Σ_j C(n-k, j) (-t)^j
            for j in 0..=n - k {
                let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
                a[k + j] += self.coeffs[k] * binomial(n, k) * binomial(n - k, j) * sign;
            }
        }
        a
    }
}

/// p(t) of a coefficient slice: the Horner form of [`eval_coeffs_with_derivative`]
/// on \[0, 1\] (n + 1 multiply-adds), de Casteljau elsewhere.
pub fn eval_coeffs(c: &[f64], t: f64) -> f64 {
    let n = c.len() - 1;
    if n == 0 {
        return c[0];
    }
    if n < BINOMIAL_TABLE_SIZE && (0.0..=1.0).contains(&t) {
        return horner_value(c, t);
    }
    let s = 1.0 - t;
    let mut b: Coeffs = Coeffs::from_slice(c);
    for m in (1..n + 1).rev() {
        de_casteljau_step(&mut b[..m + 1], s, t);
    }
    b[0]
}

/// (p(t), p'(t)) of coefficients `c` at t in \[0, 1\], by Horner's rule in
/// s = 1 - t with the powers of t carried along:
/// p = Σ C(n,k) c_k t^k s^(n-k) and p' = n Σ C(n-1,k) (c_{k+1} - c_k) t^k s^(n-1-k).
/// About 5n flops against de Casteljau's 1.5 n², no division; every factor
/// is in \[0, 1\], so the error is a few n ulps of Σ |c_k| B_k(t), as for
/// de Casteljau.
pub fn eval_coeffs_with_derivative(c: &[f64], t: f64) -> (f64, f64) {
    let n = c.len() - 1;
    if n == 0 {
        return (c[0], 0.0);
    }
    if n >= BINOMIAL_TABLE_SIZE || !(0.0..=1.0).contains(&t) {
        return de_casteljau_with_derivative(c, t);
    }
    let (bv, bd) = (&BINOMIAL[n], &BINOMIAL[n - 1]);
    let s = 1.0 - t;
    let (mut tk, mut v, mut d) = (1.0, c[0], c[1] - c[0]);
    for k in 1..n {
        tk *= t;
        v = v * s + bv[k] * tk * c[k];
        d = d * s + bd[k] * tk * (c[k + 1] - c[k]);
    }
    (v * s + tk * t * c[n], n as f64 * d)
}

/// Most coefficients a [`HornerJet`] holds in its own arrays (degree 15);
/// above it evaluates by [`eval_coeffs_with_derivative`].
const HORNER_JET_MAX: usize = 16;

/// (p(t), p'(t)) of one polynomial at many t: the Horner scheme of
/// [`eval_coeffs_with_derivative`] with its binomial products
/// C(n,k)·c_k and C(n-1,k)·(c_{k+1} - c_k) formed once, so that each
/// evaluation (a Newton step) costs about 4n flops. Same error bound.
pub struct HornerJet<'a> {
    c: &'a [f64],
    value: [f64; HORNER_JET_MAX],
    slope: [f64; HORNER_JET_MAX],
}

impl<'a> HornerJet<'a> {
    /// The jet of coefficients `c` (at least one).
    pub fn new(c: &'a [f64]) -> Self {
        let mut jet = Self { c, value: [0.0; HORNER_JET_MAX], slope: [0.0; HORNER_JET_MAX] };
        let n1 = c.len();
        if (2..=HORNER_JET_MAX).contains(&n1) {
            let n = n1 - 1;
            let (bv, bd) = (&BINOMIAL[n], &BINOMIAL[n - 1]);
            for k in 0..n1 {
                jet.value[k] = bv[k] * c[k];
            }
            for k in 0..n {
                jet.slope[k] = bd[k] * (c[k + 1] - c[k]);
            }
        }
        jet
    }

    /// (p(t), p'(t)); any real t (outside \[0, 1\] by de Casteljau).
    pub fn eval(&self, t: f64) -> (f64, f64) {
        let n1 = self.c.len();
        if !(2..=HORNER_JET_MAX).contains(&n1) || !(0.0..=1.0).contains(&t) {
            return eval_coeffs_with_derivative(self.c, t);
        }
        let n = n1 - 1;
        let s = 1.0 - t;
        let (mut tk, mut v, mut d) = (1.0, self.value[0], self.slope[0]);
        for k in 1..n {
            tk *= t;
            v = v * s + tk * self.value[k];
            d = d * s + tk * self.slope[k];
        }
        (v * s + tk * t * self.value[n], n as f64 * d)
    }
}

/// The Bernstein basis of degree n at t, B_0^n(t), …, B_n^n(t), into
/// `b[..n + 1]`, by de Casteljau's triangle B_i^r = (1 - t) B_i^{r-1} +
/// t B_{i-1}^{r-1} (any real t; every term in \[0, 1\] for t in \[0, 1\]).
///
/// # Panics
/// If `b` is shorter than n + 1.
pub fn basis_into(n: usize, t: f64, b: &mut [f64]) {
    let s = 1.0 - t;
    b[0] = 1.0;
    for r in 1..=n {
        b[r] = t * b[r - 1];
        for i in (1..r).rev() {
            b[i] = s * b[i] + t * b[i - 1];
        }
        b[0] *= s;
    }
}

/// The Bernstein basis of degree n at t and its derivative:
/// (B_0^n(t), …, B_n^n(t)) and (B_0^n'(t), …) with
/// B_i^n' = n (B_{i-1}^{n-1} - B_i^{n-1}), from de Casteljau's triangle
/// B_i^r = (1 - t) B_i^{r-1} + t B_{i-1}^{r-1} (any real t; every term
/// in \[0, 1\] for t in \[0, 1\]).
pub fn basis_with_derivative(n: usize, t: f64) -> (Coeffs, Coeffs) {
    let (mut b, mut d) = (Coeffs::from_elem(0.0, n + 1), Coeffs::from_elem(0.0, n + 1));
    basis_with_derivative_into(n, t, &mut b, &mut d);
    (b, d)
}

/// [`basis_with_derivative`] into `b` and `d` (each at least n + 1 long;
/// overwritten).
///
/// # Panics
/// If a slice is shorter than n + 1.
#[inline]
pub fn basis_with_derivative_into(n: usize, t: f64, b: &mut [f64], d: &mut [f64]) {
    if n == 3 {
        // Bicubic patches and cubic curves: the closed forms (each a few ulps).
        let [cb, cd, _] = cubic_basis_jet(t);
        b[..4].copy_from_slice(&cb);
        d[..4].copy_from_slice(&cd);
    } else if n == 0 {
        (b[0], d[0]) = (1.0, 0.0);
    } else {
        basis_into(n - 1, t, b);
        derivative_then_raise(n, t, b, d);
    }
}

/// The basis of degree n at t with its first and second derivatives, into
/// `b`, `d`, `dd` (each at least n + 1 long; overwritten):
/// B_i^n' = n (B_{i-1}^{n-1} - B_i^{n-1}) and
/// B_i^n'' = n (n - 1) (B_{i-2}^{n-2} - 2 B_{i-1}^{n-2} + B_i^{n-2}), from the
/// levels n - 2 and n - 1 of de Casteljau's triangle (see
/// [`basis_with_derivative`]).
///
/// # Panics
/// If a slice is shorter than n + 1.
pub fn basis_with_derivatives_into(n: usize, t: f64, b: &mut [f64], d: &mut [f64], dd: &mut [f64]) {
    if n == 3 {
        let [cb, cd, cdd] = cubic_basis_jet(t);
        b[..4].copy_from_slice(&cb);
        d[..4].copy_from_slice(&cd);
        dd[..4].copy_from_slice(&cdd);
        return;
    }
    dd[..=n].iter_mut().for_each(|x| *x = 0.0);
    if n == 0 {
        (b[0], d[0]) = (1.0, 0.0);
        return;
    }
    if n >= 2 {
        // Level n - 2 in d (free until the derivatives are written).
        basis_into(n - 2, t, d);
        let c = (n * (n - 1)) as f64;
        for k in 0..=n - 2 {
            dd[k] += c * d[k];
            dd[k + 1] -= 2.0 * c * d[k];
            dd[k + 2] += c * d[k];
        }
    }
    basis_into(n - 1, t, b);
    derivative_then_raise(n, t, b, d);
}

/// The cubic Bernstein basis at t with its first and second derivatives,
/// in closed form (s = 1 - t):
///
/// ```text
/// B   = (s³, 3ts², 3t²s, t³)
/// B'  = (-3s², 3s(s - 2t), 3t(2s - t), 3t²)
/// B'' = (6s, 6(t - 2s), 6(s - 2t), 6t)
/// ```
///
/// Each term has one sign on \[0, 1\] or is a difference of two terms of
/// the size of the result's scale, so it errs by a few ulps of 6 (as the
/// triangle's values do).
#[inline]
fn cubic_basis_jet(t: f64) -> [[f64; 4]; 3] {
    let s = 1.0 - t;
    let (ss, tt, ts) = (s * s, t * t, t * s);
    [
        [ss * s, 3.0 * ts * s, 3.0 * ts * t, tt * t],
        [-3.0 * ss, 3.0 * s * (s - 2.0 * t), 3.0 * t * (2.0 * s - t), 3.0 * tt],
        [6.0 * s, 6.0 * (t - 2.0 * s), 6.0 * (s - 2.0 * t), 6.0 * t],
    ]
}

/// With the level n - 1 of the basis in `b[..n]` (n >= 1): its derivative
/// B_i^n' = n (B_{i-1}^{n-1} - B_i^{n-1}) into `d[..=n]`, then `b` raised to
/// level n in place.
fn derivative_then_raise(n: usize, t: f64, b: &mut [f64], d: &mut [f64]) {
    let nf = n as f64;
    b[n] = 0.0;
    d[0] = -nf * b[0];
    for i in 1..=n {
        d[i] = nf * (b[i - 1] - b[i]);
    }
    let s = 1.0 - t;
    b[n] = t * b[n - 1];
    for i in (1..n).rev() {
        b[i] = s * b[i] + t * b[i - 1];
    }
    b[0] *= s;
}

/// (p(t), p'(t)) from one de Casteljau pass (any degree, any t).
fn de_casteljau_with_derivative(c: &[f64], t: f64) -> (f64, f64) {
    let n = c.len() - 1;
    let mut b: Coeffs = Coeffs::from_slice(c);
    let s = 1.0 - t;
    for r in 1..n {
        for k in 0..=n - r {
            b[k] = s * b[k] + t * b[k + 1];
        }
    }
    let d = n as f64 * (b[1] - b[0]);
    (s * b[0] + t * b[1], d)
}

/// p(t) by the Horner scheme of [`eval_coeffs_with_derivative`] (t in \[0, 1\], n < 64).
#[inline]
fn horner_value(c: &[f64], t: f64) -> f64 {
    let n = c.len() - 1;
    let bv = &BINOMIAL[n];
    let s = 1.0 - t;
    let (mut tk, mut v) = (1.0, c[0]);
    for k in 1..n + 1 {
        tk *= t;
        v = v * s + bv[k] * tk * c[k];
    }
    v
}

/// Splits coefficients on \[0, 1\] at s in one de Casteljau pass: `left`
/// (of the same length) receives p on \[0, s\] and `c` becomes p on
/// \[s, 1\], both reparametrized to \[0, 1\].
///
/// # Panics
/// If the lengths differ.
#[inline]
pub fn split_in_place(c: &mut [f64], s: f64, left: &mut [f64]) {
    assert_eq!(c.len(), left.len(), "split_in_place needs equal lengths");
    let n = c.len() - 1;
    left[0] = c[0];
    let r = 1.0 - s;
    for level in 1..n + 1 {
        for k in 0..n + 1 - level {
            c[k] = r * c[k] + s * c[k + 1];
        }
        left[level] = c[0];
    }
}

/// One de Casteljau level: row[k] = s·row[k] + t·row[k+1] for k < len - 1.
#[inline]
fn de_casteljau_step(row: &mut [f64], s: f64, t: f64) {
    let mut next = row[row.len() - 1];
    for x in row.iter_mut().rev().skip(1) {
        let cur = *x;
        *x = s * cur + t * next;
        next = cur;
    }
}

/// (min, max) of a coefficient slice.
pub fn coeff_bounds(c: &[f64]) -> (f64, f64) {
    c.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| (lo.min(x), hi.max(x)))
}

/// Restrict coefficients on \[0, 1\] to \[a, b\] (0 <= a < b <= 1), in place.
#[inline]
pub fn restrict_in_place(c: &mut [f64], a: f64, b: f64) {
    let n = c.len() - 1;
    if n == 0 {
        return;
    }
    // Keep [0, b], the left part of a split at b: level r replaces c[k]
    // (k >= r, highest first, so c[k-1] is still of level r - 1) by
    // s·c[k-1] + b·c[k]; afterwards c[k] is left coefficient k.
    if b < 1.0 {
        let s = 1.0 - b;
        for r in 1..n + 1 {
            for k in (r..n + 1).rev() {
                c[k] = s * c[k - 1] + b * c[k];
            }
        }
    }
    // Now c is p on [0, b]; keep [a/b, 1] of it (the right part of a split):
    // level m replaces c[k] (k < m, lowest first) by s·c[k] + t·c[k+1].
    if a > 0.0 {
        let t = a / b;
        let s = 1.0 - t;
        for m in (1..n + 1).rev() {
            for k in 0..m {
                c[k] = s * c[k] + t * c[k + 1];
            }
        }
    }
}

/// [`restrict_in_place`] on two coefficient lists of one degree at once (a
/// polynomial and its tolerance envelope): the two de Casteljau chains run
/// side by side.
///
/// # Panics
/// If the lengths differ.
pub fn restrict_pair_in_place(c: &mut [f64], e: &mut [f64], a: f64, b: f64) {
    assert_eq!(c.len(), e.len(), "restrict_pair_in_place needs equal lengths");
    let n = c.len() - 1;
    if n == 0 {
        return;
    }
    if b < 1.0 {
        let s = 1.0 - b;
        for r in 1..n + 1 {
            let (rc, re) = (&mut c[r - 1..], &mut e[r - 1..]);
            let (mut pc, mut pe) = (rc[0], re[0]);
            for (x, y) in rc[1..].iter_mut().zip(re[1..].iter_mut()) {
                let (cx, cy) = (*x, *y);
                *x = s * pc + b * cx;
                *y = s * pe + b * cy;
                pc = cx;
                pe = cy;
            }
        }
    }
    if a > 0.0 {
        let t = a / b;
        let s = 1.0 - t;
        for m in (1..n + 1).rev() {
            for k in 0..m {
                c[k] = s * c[k] + t * c[k + 1];
                e[k] = s * e[k] + t * e[k + 1];
            }
        }
    }
}

/// The polynomial whose coefficients are |c_k|: with nonnegative
/// coefficients it bounds |p| and is the usual carrier of roundoff bounds
/// (|p·q| <= |p|·|q| coefficientwise).
pub fn abs_coeffs(p: &Bernstein) -> Bernstein {
    Bernstein { coeffs: p.coeffs.iter().map(|c| c.abs()).collect() }
}

/// The dot product Σ_c x_c · y_c of two lists of polynomials, used for
/// P'·(P-Q) and |P-Q|². All x_c share one degree and all y_c another; the
/// products are accumulated in the scaled basis C(n,i)C(m,j) and normalized
/// once by C(n+m,k).
///
/// # Panics
/// If the lists differ in length or their degrees differ within a list.
pub fn dot(x: &[Bernstein], y: &[Bernstein]) -> Bernstein {
    assert_eq!(x.len(), y.len(), "dot needs lists of the same length");
    let n = x[0].degree();
    let m = y[0].degree();
    assert!(x.iter().all(|p| p.degree() == n) && y.iter().all(|p| p.degree() == m), "dot needs equal degrees within each list");
    let mut out: Coeffs = smallvec::smallvec![0.0; n + m + 1];
    for (a, b) in x.iter().zip(y) {
        accumulate_product(a.coeffs(), b.coeffs(), &mut out);
    }
    divide_by_binomials(&mut out);
    Bernstein { coeffs: out }
}

/// out[i + j] += C(n,i)·a_i · C(m,j)·b_j: the product in the scaled
/// (power-like) basis, before [`divide_by_binomials`].
#[inline]
fn accumulate_product(a: &[f64], b: &[f64], out: &mut [f64]) {
    let (n, m) = (a.len() - 1, b.len() - 1);
    let mut scaled: Coeffs = Coeffs::from_slice(b);
    for (j, v) in scaled.iter_mut().enumerate() {
        *v *= binomial(m, j);
    }
    for i in 0..n + 1 {
        let ai = binomial(n, i) * a[i];
        for (o, bj) in out[i..i + m + 1].iter_mut().zip(scaled.iter()) {
            *o += ai * bj;
        }
    }
}

/// c_k /= C(N, k), N = c.len() - 1: back from the scaled basis.
#[inline]
fn divide_by_binomials(c: &mut [f64]) {
    let total = c.len() - 1;
    for (k, v) in c.iter_mut().enumerate() {
        *v /= binomial(total, k);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn power_eval(a: &[f64], t: f64) -> f64 {
        a.iter().rev().fold(0.0, |acc, c| acc * t + c)
    }

    #[test]
    fn binomials_are_pascal() {
        assert_eq!(binomial(5, 2), 10.0);
        assert_eq!(binomial(10, 0), 1.0);
        assert_eq!(binomial(63, 31), 916312070471295267.0);
        assert_eq!(binomial(70, 3), 54740.0);
    }

    #[test]
    fn eval_matches_power_basis() {
        let p = Bernstein::new(&[1.0, -2.0, 0.5, 3.0, -1.0]);
        let a = p.to_power_basis();
        for i in 0..=10 {
            let t = i as f64 / 10.0;
            assert!((p.eval(t) - power_eval(&a, t)).abs() < 1e-12);
        }
    }

    #[test]
    fn split_and_restrict_reproduce_the_polynomial() {
        let p = Bernstein::new(&[0.3, -1.0, 2.0, 0.7, -0.2, 1.1]);
        let (l, r) = p.split_at(0.3);
        for i in 0..=10 {
            let s = i as f64 / 10.0;
            assert!((l.eval(s) - p.eval(0.3 * s)).abs() < 1e-13);
            assert!((r.eval(s) - p.eval(0.3 + 0.7 * s)).abs() < 1e-13);
        }
        let q = p.restrict(0.2, 0.65);
        for i in 0..=10 {
            let s = i as f64 / 10.0;
            assert!((q.eval(s) - p.eval(0.2 + 0.45 * s)).abs() < 1e-13);
        }
    }

    #[test]
    fn product_derivative_elevation() {
        let p = Bernstein::new(&[1.0, 2.0, -1.0]);
        let q = Bernstein::new(&[0.5, -0.5, 2.0, 1.0]);
        let pq = p.mul(&q);
        assert_eq!(pq.degree(), 5);
        let e = p.elevate(3);
        let d = q.derivative();
        let h = 1e-6;
        for i in 0..=10 {
            let t = i as f64 / 10.0;
            assert!((pq.eval(t) - p.eval(t) * q.eval(t)).abs() < 1e-13);
            assert!((e.eval(t) - p.eval(t)).abs() < 1e-13);
            let fd = (q.eval(t + h) - q.eval(t - h)) / (2.0 * h);
            assert!((d.eval(t) - fd).abs() < 1e-7);
            let (v, dv) = q.eval_with_derivative(t);
            assert!((v - q.eval(t)).abs() < 1e-14 && (dv - d.eval(t)).abs() < 1e-12);
        }
        let s = p.sub(&q);
        assert!((s.eval(0.37) - (p.eval(0.37) - q.eval(0.37))).abs() < 1e-13);
    }

    #[test]
    fn horner_jet_matches_de_casteljau() {
        // Degrees 1 to 20: the jet's own arrays up to 15, the fallback above.
        for n in 1..=20usize {
            let c: Vec<f64> = (0..=n).map(|k| ((k * 7 + 3) % 11) as f64 / 5.0 - 1.0).collect();
            let jet = HornerJet::new(&c);
            for t in [-0.25, 0.0, 0.1, 0.5, 0.73, 1.0, 1.5] {
                let (v, d) = jet.eval(t);
                let (rv, rd) = de_casteljau_with_derivative(&c, t);
                let scale = c.iter().map(|x| x.abs()).sum::<f64>() * (1.0 + t.abs()).powi(n as i32);
                assert!((v - rv).abs() <= 1e-13 * scale, "degree {n} at {t}: {v} vs {rv}");
                assert!((d - rd).abs() <= 1e-13 * n as f64 * scale, "degree {n} at {t}: {d} vs {rd}");
            }
        }
    }

    #[test]
    fn basis_matches_the_binomial_formula() {
        for n in 0..8usize {
            for t in [-0.3, 0.0, 0.2, 0.5, 0.77, 1.0, 1.4] {
                let (b, d) = basis_with_derivative(n, t);
                let mut direct = [0.0; 8];
                basis_into(n, t, &mut direct);
                for i in 0..=n {
                    assert!((direct[i] - b[i]).abs() <= 1e-15, "n {n} i {i} t {t}");
                    let c = binomial(n, i);
                    let exact = c * t.powi(i as i32) * (1.0 - t).powi((n - i) as i32);
                    // d/dt of C t^i (1-t)^(n-i), term by term.
                    let a = if i > 0 { i as f64 * t.powi(i as i32 - 1) * (1.0 - t).powi((n - i) as i32) } else { 0.0 };
                    let e = if i < n { (n - i) as f64 * t.powi(i as i32) * (1.0 - t).powi((n - i) as i32 - 1) } else { 0.0 };
                    assert!((b[i] - exact).abs() <= 1e-13 * (1.0 + exact.abs()), "n {n} i {i} t {t}");
                    assert!((d[i] - c * (a - e)).abs() <= 1e-12 * (1.0 + (c * (a - e)).abs()), "n {n} i {i} t {t}");
                }
            }
        }
    }

    /// The cubic closed forms against de Casteljau's triangle (the basis)
    /// and against the derivatives of the other degrees' path, raised:
    /// B_i^3' = 3 (B_{i-1}^2 - B_i^2), B_i^3'' = 6 (B_{i-2}^1 - 2 B_{i-1}^1 + B_i^1).
    #[test]
    fn cubic_closed_forms_match_the_triangle() {
        for k in 0..=40 {
            let t = -0.25 + 1.5 * k as f64 / 40.0;
            let [b, d, dd] = cubic_basis_jet(t);
            let mut tri = [0.0; 4];
            basis_into(3, t, &mut tri);
            let mut b2 = [0.0; 4];
            basis_into(2, t, &mut b2[..3]);
            let b1 = [1.0 - t, t];
            let at = |v: &[f64], i: isize| if i < 0 || i as usize >= v.len() { 0.0 } else { v[i as usize] };
            for i in 0..4isize {
                let di = 3.0 * (at(&b2[..3], i - 1) - at(&b2[..3], i));
                let ddi = 6.0 * (at(&b1, i - 2) - 2.0 * at(&b1, i - 1) + at(&b1, i));
                let i_ = i as usize;
                assert!((b[i_] - tri[i_]).abs() <= 1e-15 * 8.0, "t {t} i {i}");
                assert!((d[i_] - di).abs() <= 1e-14 * 8.0, "t {t} i {i}");
                assert!((dd[i_] - ddi).abs() <= 1e-14 * 8.0, "t {t} i {i}");
            }
        }
    }

    #[test]
    fn second_derivatives_of_the_basis_match_differences() {
        for n in 0..8usize {
            for t in [-0.2, 0.0, 0.3, 0.5, 0.9, 1.0] {
                let (mut b, mut d, mut dd) = ([0.0; 8], [0.0; 8], [0.0; 8]);
                basis_with_derivatives_into(n, t, &mut b, &mut d, &mut dd);
                let (b1, d1) = basis_with_derivative(n, t);
                let h = 1e-5;
                let (_, dp) = basis_with_derivative(n, t + h);
                let (_, dm) = basis_with_derivative(n, t - h);
                for i in 0..=n {
                    assert!((b[i] - b1[i]).abs() <= 1e-15 && (d[i] - d1[i]).abs() <= 1e-13, "n {n} i {i} t {t}");
                    let fd = (dp[i] - dm[i]) / (2.0 * h);
                    assert!((dd[i] - fd).abs() <= 1e-6 * (1.0 + fd.abs()), "n {n} i {i} t {t}: {} vs {fd}", dd[i]);
                }
            }
        }
    }

    #[test]
    fn dot_is_the_sum_of_products() {
        let x = [Bernstein::new(&[1.0, 2.0, -1.0]), Bernstein::new(&[0.5, 0.0, 3.0])];
        let y = [Bernstein::new(&[2.0, -1.0]), Bernstein::new(&[1.0, 4.0])];
        let d = dot(&x, &y);
        for i in 0..=10 {
            let t = i as f64 / 10.0;
            let want = x[0].eval(t) * y[0].eval(t) + x[1].eval(t) * y[1].eval(t);
            assert!((d.eval(t) - want).abs() < 1e-13);
        }
    }

    #[test]
    fn bounds_enclose_values() {
        let p = Bernstein::new(&[0.2, 1.5, -0.7, 0.4]);
        let (lo, hi) = p.bounds();
        for i in 0..=100 {
            let v = p.eval(i as f64 / 100.0);
            assert!(lo <= v && v <= hi);
        }
        assert!(Bernstein::new(&[0.1, 0.2, 3.0]).has_one_sign());
        assert!(!p.has_one_sign());
    }
}
