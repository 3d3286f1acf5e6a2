//! First contact of a swept sphere with a surface (one patch or a
//! many-patch model).
//!
//! First by trivariate Bézier clipping (`contact_clip.rs`: the
//! squared gap N(s, u, v) of each path piece and patch as one Bernstein
//! polynomial), and for a miss the clearance by branch and bound on the
//! same squared distance (`clearance_clip.rs`). What those leave
//! undecided (past their cell caps) is answered by the subdivision below.
//!
//! Subdivision in (s, u, v) ([`super::sweep`]): the parts are sub-patches
//! (the patch restricted to a (u, v) box, with its place in the surface's
//! parameters); a part is tested against the ball B(m, r + ρ) of a path
//! piece by the sign test of equation 11
//! ([`DistanceNets`], the test of `patch_may_touch_sphere` prepared once per
//! sub-patch: the control box first, then every
//! coefficient of N_e = Σ_c (X_c - m_c W)² - (r + ρ + tol)² W² beyond its
//! roundoff bound). Failing sub-patches are split in four down to the cap
//! scale, so the test stays sharp near the contact. Leaves are decided by
//! the surface–point distance kernel on the surviving sub-patches.
//!
//! No hit: the clearance is the branch and bound minimum of the gap
//! (`sweep::min_gap_sweep`) with the same parts and the same
//! distance kernel.

use crate::math::{self, Vec3};
use crate::query::distance::distance_surface_point::closest_points_surface_point;
use crate::query::{Place, QueryError, QueryOptions, QueryStats};
use crate::shape::{Sphere, SweptSphere};
use crate::surface::distance_nets::DistanceNets;
use crate::surface::{RationalBezierSurface, Surface, SurfacePatch};

use super::clearance_clip::{min_gap_clip, Clearance};
use super::contact_clip::{first_contact_clip, ClipOutcome};
use super::sweep::{first_contact_sweep, min_gap_sweep, SweepTarget};
use super::FirstContactResult;

/// A sub-patch and where it sits in the surface's parameters, with the
/// sphere test of equation 11 prepared for any ball (see `DistanceNets`).
#[derive(Clone, Debug)]
pub(crate) struct SubPatch {
    /// The patch restricted to its box, on \[0, 1\]², with its surface map
    /// (shared: parts are cloned into every s-interval that keeps them).
    patch: std::sync::Arc<SurfacePatch>,
    /// Its control box.
    lo: Vec3,
    hi: Vec3,
    /// Diagonal of its control box.
    size: f64,
    /// Formed on the first ball that the control box does not rule out.
    test: std::sync::Arc<std::sync::OnceLock<DistanceNets>>,
    /// The parent's test and this part's local box in the parent, to
    /// derive the test from (when the parent's was formed).
    parent: Option<(std::sync::Arc<std::sync::OnceLock<DistanceNets>>, [f64; 4])>,
    /// Its four quarters, formed on the first split and shared by every
    /// s-interval that splits it again.
    children: std::sync::Arc<std::sync::OnceLock<Vec<SubPatch>>>,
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
        parent: Option<(std::sync::Arc<std::sync::OnceLock<DistanceNets>>, [f64; 4])>,
    ) -> Self {
        let (lo, hi) = bezier.control_box();
        let test = std::sync::Arc::new(std::sync::OnceLock::new());
        let patch = std::sync::Arc::new(SurfacePatch { bezier, u_range, v_range });
        Self { parent, size: math::dist(&lo, &hi), lo, hi, test, patch, children: std::sync::Arc::default() }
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

/// The patch a place lies on ([`Surface::patch_at`], to a roundoff margin:
/// the place is a point of the patch, inside its control box).
fn patch_of<'a>(surface: &'a Surface, place: &Place) -> Option<&'a SurfacePatch> {
    let margin = 1e-12 * (1.0 + math::norm(&place.point));
    surface.patch_at([place.param[0], place.param[1]], &place.point, margin).map(|k| &surface.patches[k])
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
        let mid = math::midpoint(&part.lo, &part.hi);
        part.test
            .get_or_init(|| match &part.parent {
                Some((p, [u0, u1, v0, v1])) if p.get().is_some() => p.get().expect("formed").restrict(*u0, *u1, *v0, *v1, &mid),
                _ => DistanceNets::new(&part.patch.bezier, &mid),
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
        let quarters = part.children.get_or_init(|| {
            vec![
                sub(0.0, 0.5, 0.0, 0.5, [u0, um], [v0, vm]),
                sub(0.5, 1.0, 0.0, 0.5, [um, u1], [v0, vm]),
                sub(0.0, 0.5, 0.5, 1.0, [u0, um], [vm, v1]),
                sub(0.5, 1.0, 0.5, 1.0, [um, u1], [vm, v1]),
            ]
        });
        Some(quarters.clone())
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
            let one = Surface::new(vec![(*part.patch).clone()]);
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
    match first_contact_clip(&swept.path, swept.radius, surface, opts.tolerance, stats) {
        ClipOutcome::Contact(c) => return Ok(FirstContactResult::hit(c)),
        ClipOutcome::Clear => {}
        ClipOutcome::Undecided => {
            if let Some(c) = first_contact_sweep(&swept.path, swept.radius, &target, opts, stats)? {
                return Ok(FirstContactResult::hit(c));
            }
        }
    }
    let clearance = match min_gap_clip(&swept.path, swept.radius, surface, opts.tolerance, stats) {
        Clearance::Found(gap, at) => Some((gap, at)),
        Clearance::Undecided(seed) => min_gap_sweep(&swept.path, swept.radius, &target, seed, opts, stats)?,
    };
    let (gap, at) = clearance.ok_or_else(|| crate::query::distance::distance_surface_point::no_patches("first_contact"))?;
    Ok(FirstContactResult::miss(gap.max(0.0), at))
}
