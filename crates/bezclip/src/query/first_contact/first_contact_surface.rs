//! First contact of a swept sphere with a surface (one patch or a
//! many-patch model).
//!
//! Subdivision in (s, u, v) ([`super::sweep`]): the parts are sub-patches
//! (the patch restricted to a (u, v) box, with its place in the surface's
//! parameters); a part is tested against the ball B(m, r + ρ) of a path
//! piece by the sign test of equation 11
//! ([`patch_may_touch_sphere`]: the control box first, then every
//! coefficient of N_e = Σ_c (X_c - m_c W)² - (r + ρ + tol)² W² beyond its
//! roundoff bound). Failing sub-patches are split in four down to the cap
//! scale, so the test stays sharp near the contact. Leaves are decided by
//! the surface–point distance kernel on the surviving sub-patches.
//!
//! No hit: the clearance is the branch and bound minimum of the gap
//! ([`super::sweep::min_gap_sweep`]) with the same parts and the same
//! distance kernel.

use crate::math::{self, Vec3};
use crate::query::distance::distance_surface_point::closest_points_surface_point;
use crate::query::touches::touches_surface_sphere::patch_may_touch_sphere;
use crate::query::{Place, QueryError, QueryOptions, QueryStats};
use crate::shape::{Sphere, SweptSphere};
use crate::surface::{RationalBezierSurface, Surface, SurfacePatch};

use super::sweep::{first_contact_sweep, min_gap_sweep, SweepTarget};
use super::FirstContactResult;

/// A sub-patch and where it sits in the surface's parameters.
#[derive(Clone, Debug)]
pub(crate) struct SubPatch {
    /// The patch restricted to its box, on \[0, 1\]², with its surface map.
    patch: SurfacePatch,
    /// Diagonal of its control box.
    size: f64,
}

impl SubPatch {
    fn new(bezier: RationalBezierSurface, u_range: [f64; 2], v_range: [f64; 2]) -> Self {
        let (lo, hi) = bezier.control_box();
        Self { size: math::dist(&lo, &hi), patch: SurfacePatch { bezier, u_range, v_range } }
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
        if !(det > 0.0) {
            break;
        }
        let ds = (a22 * g1 - a12 * g2) / det;
        let dt = (a11 * g2 - a12 * g1) / det;
        let (ns, nt) = ((s + ds).clamp(0.0, 1.0), (t + dt).clamp(0.0, 1.0));
        let d = math::dist(&b.eval(ns, nt), x);
        if !(d <= best.0) {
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

/// The surface as a sweep target.
pub(crate) struct SurfaceTarget<'a> {
    /// The surface.
    pub surface: &'a Surface,
}

impl SweepTarget for SurfaceTarget<'_> {
    type Part = SubPatch;

    fn parts(&self) -> Vec<SubPatch> {
        self.surface.patches.iter().map(|p| SubPatch::new(p.bezier.clone(), p.u_range, p.v_range)).collect()
    }

    fn may_meet(&self, part: &SubPatch, ball: &Sphere, tol: f64) -> bool {
        patch_may_touch_sphere(&part.patch.bezier, ball, tol)
    }

    fn split(&self, part: &SubPatch) -> Option<Vec<SubPatch>> {
        let [u0, u1] = part.patch.u_range;
        let [v0, v1] = part.patch.v_range;
        let (um, vm) = (0.5 * (u0 + u1), 0.5 * (v0 + v1));
        let b = &part.patch.bezier;
        Some(vec![
            SubPatch::new(b.restrict(0.0, 0.5, 0.0, 0.5), [u0, um], [v0, vm]),
            SubPatch::new(b.restrict(0.5, 1.0, 0.0, 0.5), [um, u1], [v0, vm]),
            SubPatch::new(b.restrict(0.0, 0.5, 0.5, 1.0), [u0, um], [vm, v1]),
            SubPatch::new(b.restrict(0.5, 1.0, 0.5, 1.0), [um, u1], [vm, v1]),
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
        let mut best: Option<(f64, Place)> = None;
        for part in parts {
            let (lo, hi) = part.patch.bezier.control_box();
            if best.as_ref().is_some_and(|b| math::box_distance(&lo, &hi, x) > b.0) {
                continue;
            }
            let one = Surface { patches: vec![part.patch.clone()] };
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
