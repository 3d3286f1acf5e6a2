//! First contact of a swept sphere with a surface (one patch or a
//! many-patch model).
//!
//! Subdivision in (s, u, v) ([`super::sweep`]): the parts are sub-patches
//! (the patch restricted to a (u, v) box, with its place in the surface's
//! parameters); a part is tested against the ball B(m, r + ρ) of a path
//! piece by the sign test of equation 11
//! (`BallTest`, the test of `patch_may_touch_sphere` prepared once per
//! sub-patch: the control box first, then every
//! coefficient of N_e = Σ_c (X_c - m_c W)² - (r + ρ + tol)² W² beyond its
//! roundoff bound). Failing sub-patches are split in four down to the cap
//! scale, so the test stays sharp near the contact. Leaves are decided by
//! the surface–point distance kernel on the surviving sub-patches.
//!
//! No hit: the clearance is the branch and bound minimum of the gap
//! (`sweep::min_gap_sweep`) with the same parts and the same
//! distance kernel.

use crate::bernstein::bivariate::Bernstein2;
use crate::math::{self, Vec3};
use crate::query::curve_roots::FORMATION_ULPS;
use crate::query::distance::distance_surface_point::closest_points_surface_point;
use crate::query::{Place, QueryError, QueryOptions, QueryStats};
use crate::shape::{Sphere, SweptSphere};
use crate::surface::{RationalBezierSurface, Surface, SurfacePatch};

use super::sweep::{first_contact_sweep, min_gap_sweep, SweepTarget};
use super::FirstContactResult;

/// A sub-patch and where it sits in the surface's parameters, with the
/// sphere test of equation 11 prepared for any ball (see `BallTest`).
#[derive(Clone, Debug)]
pub(crate) struct SubPatch {
    /// The patch restricted to its box, on \[0, 1\]², with its surface map.
    patch: SurfacePatch,
    /// Its control box.
    lo: Vec3,
    hi: Vec3,
    /// Diagonal of its control box.
    size: f64,
    /// Formed on the first ball that the control box does not rule out.
    test: std::sync::Arc<std::sync::OnceLock<BallTest>>,
    /// The parent's test and this part's local box in the parent, to
    /// derive the test from (when the parent's was formed).
    parent: Option<(std::sync::Arc<std::sync::OnceLock<BallTest>>, [f64; 4])>,
}

impl SubPatch {
    fn new(bezier: RationalBezierSurface, u_range: [f64; 2], v_range: [f64; 2]) -> Self {
        Self::child(bezier, u_range, v_range, None)
    }

    /// A sub-patch on the local box `[u0, u1] × [v0, v1]` of a parent.
    fn child(
        bezier: RationalBezierSurface,
        u_range: [f64; 2],
        v_range: [f64; 2],
        parent: Option<(std::sync::Arc<std::sync::OnceLock<BallTest>>, [f64; 4])>,
    ) -> Self {
        let (lo, hi) = bezier.control_box();
        let test = std::sync::Arc::new(std::sync::OnceLock::new());
        Self { parent, size: math::dist(&lo, &hi), lo, hi, test, patch: SurfacePatch { bezier, u_range, v_range } }
    }
}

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
/// |S - m| > R on the whole sub-patch, as in `patch_may_touch_sphere`.
#[derive(Debug)]
pub(crate) struct BallTest {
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

impl BallTest {
    fn with_polynomials(origin: Vec3, a: Bernstein2, b: [Bernstein2; 3], w2: Bernstein2, a_err: f64, b_err: [f64; 3], w2_err: f64) -> Self {
        let (a_max, w2_max) = (a.max_abs(), w2.max_abs());
        let b_max = std::array::from_fn(|c| b[c].max_abs());
        Self { origin, a, b, w2, a_max, b_max, w2_max, a_err, b_err, w2_err }
    }

    fn new(patch: &RationalBezierSurface, origin: &Vec3) -> Self {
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
    fn restrict(&self, u0: f64, u1: f64, v0: f64, v1: f64, origin: &Vec3) -> Self {
        let eps = f64::EPSILON;
        let grow = 4.0 * (self.a.degree_u() + self.a.degree_v()) as f64 * eps;
        let a = self.a.restrict(u0, u1, v0, v1);
        let b: [Bernstein2; 3] = std::array::from_fn(|c| self.b[c].restrict(u0, u1, v0, v1));
        // A polynomial patch's W² is a constant: restricting it changes nothing.
        let w2 =
            if self.w2.coeffs().iter().all(|&c| c == self.w2.coeffs()[0]) { self.w2.clone() } else { self.w2.restrict(u0, u1, v0, v1) };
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
        let mut a_moved = a.add_scaled(&b[0], -2.0 * d[0]).add_scaled(&b[1], -2.0 * d[1]).add_scaled(&b[2], -2.0 * d[2]);
        a_moved = a_moved.add_scaled(&w2, dd);
        let b_moved: [Bernstein2; 3] = std::array::from_fn(|c| b[c].add_scaled(&w2, -d[c]));
        Self::with_polynomials(*origin, a_moved, b_moved, w2, a_err, b_err, w2_err)
    }

    /// False proves |S - ball.center| > ball.radius on the whole sub-patch.
    fn may_meet(&self, ball: &Sphere) -> bool {
        let d = math::sub(&ball.center, &self.origin);
        let r2 = ball.radius * ball.radius;
        let d2 = math::dot(&d, &d);
        let c_w = d2 - r2;
        let eps = f64::EPSILON;
        let err = self.a_err
            + (d2 + r2) * self.w2_err
            + (0..3).map(|c| 2.0 * d[c].abs() * self.b_err[c]).sum::<f64>()
            + 4.0 * eps * (self.a_max + (0..3).map(|c| 2.0 * d[c].abs() * self.b_max[c]).sum::<f64>() + (d2 + r2) * self.w2_max);
        let (a, w2) = (self.a.coeffs(), self.w2.coeffs());
        let (b0, b1, b2) = (self.b[0].coeffs(), self.b[1].coeffs(), self.b[2].coeffs());
        let (e0, e1, e2) = (2.0 * d[0], 2.0 * d[1], 2.0 * d[2]);
        (0..a.len()).any(|k| a[k] + c_w * w2[k] - e0 * b0[k] - e1 * b1[k] - e2 * b2[k] <= err)
    }
}

/// Gauss–Newton steps polishing a foot point.
const POLISH_STEPS: usize = 32;

/// The foot of x on `patch` polished from the distance kernel's place (the
/// kernel pins the *distance* to the tolerance; near a minimum that leaves
/// the foot point's parameters to about sqrt(tol)): Gauss–Newton on
/// min |S(u, v) - x|², each step solving (JᵀJ) δ = Jᵀ(x - S) with
/// J = (S_u, S_v), kept inside the patch and only while the distance does
/// not grow. Returns the (distance, place).
fn polish_foot(patch: &SurfacePatch, x: &Vec3, place: Place) -> (f64, Place) {
    let [u0, u1] = patch.u_range;
    let [v0, v1] = patch.v_range;
    let local = |p: f64, a: f64, b: f64| if b > a { ((p - a) / (b - a)).clamp(0.0, 1.0) } else { 0.0 };
    let (mut s, mut t) = (local(place.param[0], u0, u1), local(place.param[1], v0, v1));
    let b = &patch.bezier;
    let mut best = (math::dist(&b.eval(s, t), x), s, t);
    for _ in 0..POLISH_STEPS {
        let p = b.eval(s, t);
        let (su, sv) = b.partials(s, t);
        let e = math::sub(x, &p);
        let (a11, a12, a22) = (math::dot(&su, &su), math::dot(&su, &sv), math::dot(&sv, &sv));
        let (g1, g2) = (math::dot(&su, &e), math::dot(&sv, &e));
        let det = a11 * a22 - a12 * a12;
        if det.is_nan() || det <= 0.0 {
            break;
        }
        let ds = (a22 * g1 - a12 * g2) / det;
        let dt = (a11 * g2 - a12 * g1) / det;
        let (ns, nt) = ((s + ds).clamp(0.0, 1.0), (t + dt).clamp(0.0, 1.0));
        let d = math::dist(&b.eval(ns, nt), x);
        if d.is_nan() || d > best.0 {
            break;
        }
        best = (d, ns, nt);
        let moved = (ns - s).abs() + (nt - t).abs();
        (s, t) = (ns, nt);
        if moved <= 4.0 * f64::EPSILON {
            break;
        }
    }
    let (d, s, t) = best;
    let mut out = place;
    out.param = crate::query::Params::from_slice(&patch.to_surface_params(s, t));
    out.point = b.eval(s, t);
    (d, out)
}

/// Above this many live parts, the distance from a point to them is taken
/// on the whole surface (one kernel call) instead of part by part (small
/// parts near the contact are cheap to ask one by one).
const WHOLE_SURFACE_PARTS: usize = 1;

/// The patch a place lies on: of those whose parameter box holds its
/// parameters, the one that puts them nearest its point (the patches of a
/// list of surfaces share parameter boxes).
fn patch_of<'a>(surface: &'a Surface, place: &Place) -> Option<&'a SurfacePatch> {
    let (u, v) = (place.param[0], place.param[1]);
    let local = |x: f64, [a, b]: [f64; 2]| if b > a { (x - a) / (b - a) } else { 0.0 };
    surface
        .patches
        .iter()
        .filter(|p| (p.u_range[0]..=p.u_range[1]).contains(&u) && (p.v_range[0]..=p.v_range[1]).contains(&v))
        .map(|p| (math::dist(&p.bezier.eval(local(u, p.u_range), local(v, p.v_range)), &place.point), p))
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, p)| p)
}

/// The surface as a sweep target.
pub(crate) struct SurfaceTarget<'a> {
    /// The surface.
    pub surface: &'a Surface,
}

impl SweepTarget for SurfaceTarget<'_> {
    type Part = SubPatch;

    /// The distance is a global minimum (exact to the tolerance).
    fn certified_distance(&self) -> bool {
        true
    }

    fn parts(&self) -> Vec<SubPatch> {
        self.surface.patches.iter().map(|p| SubPatch::new(p.bezier.clone(), p.u_range, p.v_range)).collect()
    }

    fn may_meet(&self, part: &SubPatch, ball: &Sphere, tol: f64) -> bool {
        let grown = Sphere { center: ball.center, radius: ball.radius + tol };
        if math::box_distance(&part.lo, &part.hi, &grown.center) > grown.radius {
            return false;
        }
        let mid = math::scale(&math::add_scaled(&part.lo, &part.hi, 1.0), 0.5);
        part.test
            .get_or_init(|| match &part.parent {
                Some((p, [u0, u1, v0, v1])) if p.get().is_some() => p.get().expect("formed").restrict(*u0, *u1, *v0, *v1, &mid),
                _ => BallTest::new(&part.patch.bezier, &mid),
            })
            .may_meet(&grown)
    }

    fn split(&self, part: &SubPatch) -> Option<Vec<SubPatch>> {
        let [u0, u1] = part.patch.u_range;
        let [v0, v1] = part.patch.v_range;
        let (um, vm) = (0.5 * (u0 + u1), 0.5 * (v0 + v1));
        let b = &part.patch.bezier;
        let sub = |s0: f64, s1: f64, t0: f64, t1: f64, ur: [f64; 2], vr: [f64; 2]| {
            SubPatch::child(b.restrict(s0, s1, t0, t1), ur, vr, Some((part.test.clone(), [s0, s1, t0, t1])))
        };
        Some(vec![
            sub(0.0, 0.5, 0.0, 0.5, [u0, um], [v0, vm]),
            sub(0.5, 1.0, 0.0, 0.5, [um, u1], [v0, vm]),
            sub(0.0, 0.5, 0.5, 1.0, [u0, um], [vm, v1]),
            sub(0.5, 1.0, 0.5, 1.0, [um, u1], [vm, v1]),
        ])
    }

    fn size(&self, part: &SubPatch) -> f64 {
        part.size
    }

    fn distance(
        &self,
        parts: &[SubPatch],
        x: &Vec3,
        opts: &QueryOptions,
        stats: &mut QueryStats,
    ) -> Result<Option<(f64, Place)>, QueryError> {
        if parts.len() > WHOLE_SURFACE_PARTS {
            // One query on the whole surface (its hierarchy prunes far
            // patches) costs less than one per live part, and its minimum
            // is the true distance, never above the parts'.
            let c = closest_points_surface_point(self.surface, x, opts, stats)?;
            let Some(place) = c.places.into_iter().next() else { return Ok(None) };
            return Ok(Some(match patch_of(self.surface, &place) {
                Some(patch) => polish_foot(patch, x, place),
                None => (c.distance, place),
            }));
        }
        let mut best: Option<(f64, Place)> = None;
        for part in parts {
            if best.as_ref().is_some_and(|b| math::box_distance(&part.lo, &part.hi, x) > b.0) {
                continue;
            }
            let one = Surface::new(vec![part.patch.clone()]);
            let c = closest_points_surface_point(&one, x, opts, stats)?;
            if let Some(place) = c.places.into_iter().next() {
                let (d, place) = polish_foot(&part.patch, x, place);
                if best.as_ref().is_none_or(|b| d < b.0) {
                    best = Some((d, place));
                }
            }
        }
        Ok(best)
    }
}

/// `first_contact` of a swept sphere with a surface.
///
/// # Errors
/// The solver's caps.
pub fn first_contact_surface(
    swept: &SweptSphere,
    surface: &Surface,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<FirstContactResult, QueryError> {
    let target = SurfaceTarget { surface };
    if let Some(c) = first_contact_sweep(&swept.path, swept.radius, &target, opts, stats)? {
        return Ok(FirstContactResult::hit(c));
    }
    let (gap, at) = min_gap_sweep(&swept.path, swept.radius, &target, opts, stats)?
        .ok_or_else(|| crate::query::distance::distance_surface_point::no_patches("first_contact"))?;
    Ok(FirstContactResult::miss(gap.max(0.0), at))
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

    #[test]
    fn a_derived_test_is_the_fresh_one() {
        let p = patch();
        let root = BallTest::new(&p, &[0.1, -0.2, 0.3]);
        let sub = p.restrict(0.25, 0.5, 0.5, 1.0);
        let o = [-0.4, 0.3, 0.2];
        let derived = root.restrict(0.25, 0.5, 0.5, 1.0, &o);
        let fresh = BallTest::new(&sub, &o);
        let close = |x: &Bernstein2, y: &Bernstein2, err: f64| x.coeffs().iter().zip(y.coeffs()).all(|(a, b)| (a - b).abs() <= err + 1e-14);
        assert!(close(&derived.a, &fresh.a, derived.a_err + fresh.a_err));
        for c in 0..3 {
            assert!(close(&derived.b[c], &fresh.b[c], derived.b_err[c] + fresh.b_err[c]));
        }
        assert!(close(&derived.w2, &fresh.w2, derived.w2_err + fresh.w2_err));
    }

    #[test]
    fn a_derived_test_of_a_polynomial_patch_is_the_fresh_one() {
        let pts: Vec<Vec<Vec3>> =
            (0..4).map(|i| (0..4).map(|j| [i as f64 * 0.5, j as f64 * 0.4, ((i * 5 + j * 3) % 4) as f64 * 0.2]).collect()).collect();
        let p = RationalBezierSurface::new(&pts, None);
        let o = [0.3, 0.5, 0.1];
        let derived = BallTest::new(&p, &[0.1, -0.2, 0.3]).restrict(0.5, 0.75, 0.25, 0.5, &o);
        let fresh = BallTest::new(&p.restrict(0.5, 0.75, 0.25, 0.5), &o);
        let close = |x: &Bernstein2, y: &Bernstein2, err: f64| x.coeffs().iter().zip(y.coeffs()).all(|(a, b)| (a - b).abs() <= err + 1e-14);
        assert!(close(&derived.a, &fresh.a, derived.a_err + fresh.a_err));
        for c in 0..3 {
            assert!(close(&derived.b[c], &fresh.b[c], derived.b_err[c] + fresh.b_err[c]));
        }
        assert!(close(&derived.w2, &fresh.w2, derived.w2_err + fresh.w2_err));
    }

    #[test]
    fn the_test_never_rules_out_a_ball_that_meets_the_patch() {
        let p = patch();
        let sub = p.restrict(0.25, 0.5, 0.5, 1.0);
        let derived = BallTest::new(&p, &[0.0; 3]).restrict(0.25, 0.5, 0.5, 1.0, &[-0.4, 0.3, 0.2]);
        for k in 0..200 {
            let (u, v) = ((k % 13) as f64 / 12.0, (k / 13 % 16) as f64 / 15.0);
            let x = sub.eval(u, v);
            let c = [x[0] + 0.3, x[1] - 0.1, x[2] + 0.2];
            let touching = Sphere { center: c, radius: math::dist(&x, &c) };
            assert!(derived.may_meet(&touching), "ball through S({u}, {v}) ruled out");
        }
    }
}
