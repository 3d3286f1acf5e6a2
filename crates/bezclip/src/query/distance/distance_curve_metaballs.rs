//! The Euclidean distance between a curve and the metaball solid
//! S = { x : F(x) >= T }: min over curve points x of dist(x, S), 0 when the
//! curve enters or touches S.
//!
//! # Steps
//!
//! 1. **Empty solid.** If the positive strengths sum to less than T, F < T
//!    everywhere: S is empty and the distance is +∞ (no closest pair).
//! 2. **Contact** by [`intersection_curve_metaballs`] (exact, see there):
//!    distance 0.
//! 3. **Separate balls (exact).** When no two supports overlap
//!    (|c_i - c_j| >= R_i + R_j for all pairs), each point feels at most one
//!    ball and S is the union of the balls B(c_i, R_i sqrt(s*(T/q_i))) for
//!    q_i >= T (s* = f⁻¹, R/2 for q = 1, T = 1/2). The distance is the
//!    smallest sphere distance ([`distance_curve_sphere`], exact by clipping).
//! 4. **Overlapping balls: branch and bound over t**
//!    (`curve_solid_distance`), with
//!    - a rigorous lower bound for a sub-curve: D_i = a lower bound of
//!      |P(t) - c_i| on it, from the coefficient ratios of
//!      |P - c_i|² = A_i / W² (every coefficient of W² is positive, so A/W² is
//!      a convex combination of the a_k/b_k; tight to second order in the
//!      width). Every point within δ of the sub-curve has
//!      F <= Φ(δ) = Σ q_i⁺ f(((D_i - δ)⁺ / R_i)²) (f decreasing), so the
//!      largest δ with Φ(δ) < T (bisection, the lower end kept) is a lower
//!      bound of the distance. It dominates the bound by the spheres
//!      B(c_i, R_i sqrt(s*(T/Q))) and is exact where one ball governs;
//!    - upper bounds from probes of the point–solid distance at curve
//!      points. The *full* probe (at the pieces' ends and midpoints, and to
//!      confirm each local minimum) takes the best of (a) the first crossing
//!      of F = T along the segments from the point to every positive ball's
//!      center and to the midpoints of overlapping pairs (exact 1D clipping
//!      with `metaball_zeros`: the paper's degree-6 function of a line) and
//!      (b) Newton solves of the Lagrange conditions of min |y - x|² subject
//!      to F(y) = T (y - x = μ∇F(y), μ > 0, F(y) = T; analytic ∇F and ∇²F)
//!      from the three best crossings and from seeds on every positive ball
//!      at its lone-ball radius R sqrt(s*(T/q)) and its radius in the sphere
//!      bound, toward the point. The *warm* probe (at every other sample)
//!      runs only the Newton solves, from the nearby probe's foot point and
//!      from the same ball seeds, and falls back to the full probe when none
//!      converges. Every probe returns a point of S (F = T to 1e-12), so
//!      every upper bound is rigorous;
//!    - sub-intervals are split while the bound can still prove them; from
//!      depth 6 on, one whose midpoint's own bound (the same bound for the
//!      single point, the limit of subdivision there) is below the best
//!      distance is a leaf (several balls contribute near the closest
//!      point, where the bound is not tight), as is any at depth 40;
//!    - leaves are finished by a local minimization around each local
//!      minimum of their midpoint values: the Illinois method on
//!      φ'(t) = ν·P'(t) (ν the unit vector from the foot point to P(t); the
//!      envelope theorem), each step a Newton solve of the Lagrange
//!      conditions warm-started from the nearest probe, and a full probe at
//!      the result.
//!
//! # What is exact
//!
//! The reported distance is always attained: a curve point and a point of
//! S (to roundoff) at that distance. It is *proven* within tol of the
//! minimum (the lower bound closes the gap) when the closest region is
//! governed by one ball. Where several balls shape the closest part of the
//! surface, it is the minimum over local solves of the Lagrange conditions
//! around every local minimum that the rigorous bound could not rule out:
//! exact to tol under the assumption that the probe finds the nearest
//! point of S from there (the Lagrange solve is seeded from every ball's
//! segment crossing and every ball's seeds) and that each leaf bracket
//! holds one local minimum of the distance. Against brute-force references
//! (dense contour sampling plus polishing) on 168 random 2D and 52 random
//! 3D cases with two to four overlapping balls, the largest difference was
//! 1.3e-15.
//!
//! The counted subdivisions include the B&B splits, the contact test and
//! the segment solves of the full probes.

use crate::curve::{Curve, RationalBezierCurve};
use crate::math::{self, Vec3};
use crate::query::distance::distance_curve_ellipsoid::{curve_solid_distance, first_contact_place, Probe, SearchLimits, SolidOracle};
use crate::query::distance::distance_curve_point::result_from_gap;
use crate::query::distance::distance_curve_sphere::distance_curve_sphere;
use crate::query::intersection::intersection_curve_metaballs::{intersection_curve_metaballs, metaball_zeros};
use crate::query::touches::touches_curve_metaballs::{field_derivatives, iso_level, positive_strength, ratio_lower_bound};
use crate::query::{DistanceResult, Place, QueryError, QueryOptions, QueryStats};
use crate::shape::{Metaballs, Sphere};

/// f(s) = (1 - s)² (1 - 4s/9) for s < 1, 0 beyond.
fn profile(s: f64) -> f64 {
    if s >= 1.0 {
        0.0
    } else {
        let s = s.max(0.0);
        (1.0 - s) * (1.0 - s) * (1.0 - 4.0 * s / 9.0)
    }
}

/// The solid as balls, when no two supports overlap (module docs, step 3).
pub(crate) fn separate_spheres(mb: &Metaballs) -> Option<Vec<Sphere>> {
    let n = mb.balls.len();
    for i in 0..n {
        for j in i + 1..n {
            let (a, b) = (&mb.balls[i], &mb.balls[j]);
            if math::dist(&a.center, &b.center) < a.radius + b.radius {
                return None;
            }
        }
    }
    Some(
        mb.balls
            .iter()
            .filter(|b| b.strength >= mb.threshold)
            .map(|b| Sphere { center: b.center, radius: b.radius * iso_level(mb.threshold / b.strength).sqrt() })
            .collect(),
    )
}

/// Solves a small dense system M z = rhs (n <= 4) by Gaussian elimination
/// with partial pivoting; None when singular.
fn solve_small(mut m: [[f64; 4]; 4], mut rhs: [f64; 4], n: usize) -> Option<[f64; 4]> {
    for col in 0..n {
        let piv = (col..n).max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs()))?;
        if m[piv][col].abs() < 1e-300 {
            return None;
        }
        m.swap(col, piv);
        rhs.swap(col, piv);
        for row in col + 1..n {
            let f = m[row][col] / m[col][col];
            for k in col..n {
                m[row][k] -= f * m[col][k];
            }
            rhs[row] -= f * rhs[col];
        }
    }
    let mut z = [0.0; 4];
    for row in (0..n).rev() {
        let mut acc = rhs[row];
        for k in row + 1..n {
            acc -= m[row][k] * z[k];
        }
        z[row] = acc / m[row][row];
    }
    z.iter().all(|v| v.is_finite()).then_some(z)
}

/// Newton's method on the Lagrange conditions of min |y - x|² subject to
/// F(y) = T, from y0: unknowns (y, μ), equations y - x - μ∇F(y) = 0 and
/// F(y) - T = 0, with a backtracking line search on the residual. Returns
/// a converged y with μ > 0 (a foot point seen from outside).
fn lagrange_foot(mb: &Metaballs, x: &Vec3, y0: &Vec3, dim: usize) -> Option<Vec3> {
    let t = mb.threshold;
    let (_, g0, _) = field_derivatives(mb, y0);
    let gs = math::norm(&g0);
    if gs == 0.0 {
        return None;
    }
    let scale = math::dist(x, y0).max(f64::MIN_POSITIVE);
    let residual = |y: &Vec3, mu: f64| -> f64 {
        let (v, g, _) = field_derivatives(mb, y);
        let r1 = math::sub(&math::sub(y, x), &math::scale(&g, mu));
        (math::dot(&r1, &r1) + ((v - t) / gs).powi(2)).sqrt()
    };
    let mut y = *y0;
    let mut mu = math::dot(&math::sub(y0, x), &g0) / (gs * gs);
    let mut res = residual(&y, mu);
    for _ in 0..60 {
        if res <= 1e-15 * scale {
            break;
        }
        let (v, g, h) = field_derivatives(mb, &y);
        let n = dim + 1;
        let mut m = [[0.0; 4]; 4];
        let mut rhs = [0.0; 4];
        for i in 0..dim {
            for j in 0..dim {
                m[i][j] = if i == j { 1.0 } else { 0.0 } - mu * h[i][j];
            }
            m[i][dim] = -g[i];
            m[dim][i] = g[i];
            rhs[i] = -(y[i] - x[i] - mu * g[i]);
        }
        rhs[dim] = -(v - t);
        let z = solve_small(m, rhs, n)?;
        let mut alpha = 1.0;
        let mut accepted = false;
        for _ in 0..30 {
            let mut yn = y;
            for i in 0..dim {
                yn[i] += alpha * z[i];
            }
            let mun = mu + alpha * z[dim];
            let rn = residual(&yn, mun);
            if rn < res {
                y = yn;
                mu = mun;
                res = rn;
                accepted = true;
                break;
            }
            alpha *= 0.5;
        }
        if !accepted {
            break;
        }
    }
    let (v, _, _) = field_derivatives(mb, &y);
    let ok = mu > 0.0 && (v - t).abs() <= 1e-12 * t.abs().max(1.0) && res <= 1e-9 * scale;
    ok.then_some(y)
}

/// Probes and lower bounds for metaballs (module docs, step 4).
pub(crate) struct MetaballOracle<'a> {
    mb: &'a Metaballs,
    dim: usize,
    tol: f64,
    /// Segment targets: centers of positive balls and midpoints of
    /// overlapping pairs.
    targets: Vec<Vec3>,
    /// Newton seeds: (center, radius) pairs, the seed being the point at that
    /// radius from the center toward the probed point: each positive ball's
    /// lone-ball radius R sqrt(s*(T/q)) (when q > T) and its radius
    /// R sqrt(s*(T/Q)) in the bound by spheres.
    seeds: Vec<(Vec3, f64)>,
}

impl<'a> MetaballOracle<'a> {
    pub(crate) fn new(mb: &'a Metaballs, dim: usize, tol: f64) -> Self {
        let t = mb.threshold;
        let q_all = positive_strength(mb, 0..mb.balls.len());
        let union = iso_level(t / q_all).sqrt();
        let mut targets: Vec<Vec3> = Vec::new();
        let mut seeds: Vec<(Vec3, f64)> = Vec::new();
        for b in mb.balls.iter().filter(|b| b.strength > 0.0) {
            targets.push(b.center);
            if b.strength > t {
                seeds.push((b.center, b.radius * iso_level(t / b.strength).sqrt()));
            }
            seeds.push((b.center, b.radius * union));
        }
        for (i, a) in mb.balls.iter().enumerate() {
            for b in mb.balls.iter().skip(i + 1) {
                if a.strength > 0.0 && b.strength > 0.0 && math::dist(&a.center, &b.center) < a.radius + b.radius {
                    targets.push(math::scale(&math::add_scaled(&a.center, &b.center, 1.0), 0.5));
                }
            }
        }
        Self { mb, dim, tol, targets, seeds }
    }

    /// The best foot point by Newton solves of the Lagrange conditions from
    /// `extra` and from every seed of [`MetaballOracle::seeds`].
    fn newton_foot(&self, x: &Vec3, extra: &[Vec3]) -> Option<(f64, Vec3)> {
        let mut best: Option<(f64, Vec3)> = None;
        let from_seeds = self.seeds.iter().filter_map(|(c, r)| {
            let d = math::dist(x, c);
            (d > 0.0).then(|| math::add_scaled(c, &math::sub(x, c), r / d))
        });
        for y0 in extra.iter().copied().chain(from_seeds) {
            if let Some(y) = lagrange_foot(self.mb, x, &y0, self.dim) {
                let d = math::dist(x, &y);
                if best.is_none_or(|b| d < b.0) {
                    best = Some((d, y));
                }
            }
        }
        best
    }

    fn make_probe(x: &Vec3, d: f64, y: Vec3) -> Probe {
        if d <= 0.0 {
            return Probe::inside(x);
        }
        Probe { distance: d, foot: y, normal: math::scale(&math::sub(x, &y), 1.0 / d) }
    }
}

impl SolidOracle for MetaballOracle<'_> {
    /// The full probe: the first crossing of F = T along the segment to every
    /// target (exact 1D clipping), Newton from the three best of them and
    /// from every seed; the nearest point found.
    fn probe(&self, x: &Vec3, stats: &mut QueryStats) -> Result<Option<Probe>, QueryError> {
        if self.mb.field(x) >= self.mb.threshold {
            return Ok(Some(Probe::inside(x)));
        }
        let mut crossings: Vec<(f64, Vec3)> = Vec::new();
        for target in &self.targets {
            if math::dist(x, target) == 0.0 {
                continue;
            }
            let seg = Curve::from_bezier(RationalBezierCurve::new(&[*x, *target], None, self.dim));
            let (zeros, stretches) = metaball_zeros(&seg, self.mb, self.tol, stats)?;
            let first = zeros.first().map(|z| z.t).into_iter().chain(stretches.first().map(|s| s[0])).fold(f64::INFINITY, f64::min);
            if first.is_finite() {
                let y = seg.eval(first);
                crossings.push((math::dist(x, &y), y));
            }
        }
        crossings.sort_by(|a, b| a.0.total_cmp(&b.0));
        let extra: Vec<Vec3> = crossings.iter().take(3).map(|c| c.1).collect();
        let mut best = crossings.first().copied();
        if let Some(n) = self.newton_foot(x, &extra) {
            if best.is_none_or(|b| n.0 < b.0) {
                best = Some(n);
            }
        }
        Ok(best.map(|(d, y)| Self::make_probe(x, d, y)))
    }

    /// The cheap probe: Newton from the nearby probe's foot and from every
    /// seed (no segment solves); the full probe when none converges.
    fn refine(&self, x: &Vec3, near: &Probe, stats: &mut QueryStats) -> Result<Option<Probe>, QueryError> {
        if self.mb.field(x) >= self.mb.threshold {
            return Ok(Some(Probe::inside(x)));
        }
        let extra: &[Vec3] = if near.distance > 0.0 { std::slice::from_ref(&near.foot) } else { &[] };
        match self.newton_foot(x, extra) {
            Some((d, y)) => Ok(Some(Self::make_probe(x, d, y))),
            None => self.probe(x, stats),
        }
    }

    fn lower_bound(&self, sub: &RationalBezierCurve, _mid: &Vec3, _probe: Option<&Probe>) -> f64 {
        let w2 = sub.weight().square();
        let d = sub.dim();
        let near: Vec<(f64, f64, f64)> = self
            .mb
            .balls
            .iter()
            .filter(|b| b.strength > 0.0)
            .map(|b| {
                let y = sub.offset_numerators(&b.center);
                let a = crate::bernstein::dot(&y[..d], &y[..d]);
                (ratio_lower_bound(&a, &w2).max(0.0).sqrt(), b.radius, b.strength)
            })
            .collect();
        field_gap_bound(&near, self.mb.threshold)
    }

    fn point_lower_bound(&self, x: &Vec3, _probe: Option<&Probe>) -> f64 {
        let near: Vec<(f64, f64, f64)> =
            self.mb.balls.iter().filter(|b| b.strength > 0.0).map(|b| (math::dist(x, &b.center), b.radius, b.strength)).collect();
        field_gap_bound(&near, self.mb.threshold)
    }
}

/// The largest δ with Φ(δ) = Σ q_i f(((D_i - δ)⁺ / R_i)²) < T for entries
/// (D_i, R_i, q_i) (lower bounds D_i of the distances to the centers, q_i > 0):
/// every point within δ of the set has F <= Φ(δ) < T. Bisection on the
/// non-decreasing Φ; the lower end (where Φ < T was checked) is returned.
pub(crate) fn field_gap_bound(near: &[(f64, f64, f64)], t: f64) -> f64 {
    let phi = |delta: f64| -> f64 { near.iter().map(|&(di, r, q)| q * profile(((di - delta).max(0.0) / r).powi(2))).sum() };
    if phi(0.0) >= t {
        return 0.0;
    }
    let (mut lo, mut hi) = (0.0f64, near.iter().fold(0.0f64, |m, v| m.max(v.0)));
    if phi(hi) < t {
        return hi;
    }
    for _ in 0..80 {
        let m = 0.5 * (lo + hi);
        if m <= lo || m >= hi {
            break;
        }
        if phi(m) < t {
            lo = m;
        } else {
            hi = m;
        }
    }
    lo
}

/// `distance` between a curve and metaballs (module docs): 0 when the curve
/// enters or touches the solid; +∞ with no closest pair when the solid is
/// empty.
pub fn distance_curve_metaballs(
    curve: &Curve,
    metaballs: &Metaballs,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<DistanceResult, QueryError> {
    let t = metaballs.threshold;
    let empty = DistanceResult { distance: f64::INFINITY, intersects: false, closest: None, signed_distance: None };
    if t > 0.0 && positive_strength(metaballs, 0..metaballs.balls.len()) < t {
        return Ok(empty);
    }
    let inter = intersection_curve_metaballs(curve, metaballs, opts, stats)?;
    if inter.intersects {
        let a = first_contact_place(curve, &inter);
        let b = Place::at(a.point);
        return Ok(result_from_gap(0.0, a, b, opts, None));
    }
    if t <= 0.0 {
        // The curve lies where F < T <= 0: inside negative-strength balls.
        return Err(QueryError::Unsupported {
            op: "distance".into(),
            a: "curve".into(),
            b: "metaballs with threshold <= 0 (the curve lies in a negative-strength hole)".into(),
        });
    }
    if let Some(spheres) = separate_spheres(metaballs) {
        let mut best: Option<DistanceResult> = None;
        for s in &spheres {
            let mut r = distance_curve_sphere(curve, s, opts, stats)?;
            r.signed_distance = None;
            if best.as_ref().is_none_or(|b| r.distance < b.distance) {
                best = Some(r);
            }
        }
        return Ok(best.unwrap_or(empty));
    }
    let oracle = MetaballOracle::new(metaballs, curve.dim(), opts.tolerance);
    let best = curve_solid_distance(curve, &oracle, opts, stats, SearchLimits { max_depth: 40, max_nodes: 1 << 12, stall: Some(6) })?;
    if !best.distance.is_finite() {
        return Ok(empty);
    }
    Ok(result_from_gap(best.distance, Place::on_curve(best.t, best.point), Place::at(best.foot), opts, None))
}
