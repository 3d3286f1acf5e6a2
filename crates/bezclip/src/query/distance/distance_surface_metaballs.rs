//! The Euclidean distance between a surface and the metaball solid
//! { x : F(x) >= T }: min over surface points x of dist(x, solid), 0 when
//! they meet.
//!
//! 1. **Empty solid.** Positive strengths summing to less than T: F < T
//!    everywhere, the distance is +∞ (no closest pair).
//! 2. **Separate balls (exact).** When no two supports overlap, the solid
//!    is the union of the balls B(c_i, R_i·√(s*(T/q_i))) for q_i >= T (R/2
//!    for q = 1, T = 1/2), and the distance is the least surface–ball
//!    distance ([`distance_surface_sphere`], exact by the point kernel).
//! 3. **Overlapping balls: branch and bound over (u, v)**
//!    (`surface_solid_distance`) with the curve kernel's probes (the
//!    first crossing of F = T along segments to the ball centers by exact
//!    1D clipping, then Newton on the Lagrange conditions; every probe
//!    returns a point of the solid, so every upper bound is attained) and a
//!    rigorous lower bound per sub-patch: D_i, a lower bound of |S - c_i| on
//!    it from the coefficient ratios of A_i / W² (A_i = Σ_c (X_c - c_{i,c} W)²;
//!    a convex combination), gives F <= Σ q_i⁺ f(((D_i - δ)⁺ / R_i)²) within
//!    δ of the sub-patch, and the largest δ keeping that below T bounds the
//!    distance. From depth 4 on, a sub-patch whose center's own bound (the
//!    limit of subdivision there) is below the best distance is a leaf, as
//!    is one of side 2^-8 or beyond 1024 sub-patches; leaves are finished
//!    by the Newton polish from the closest of them. A sub-patch is probed
//!    only when its bound keeps it. A gap within the tolerance is a contact (0, `intersects`).
//!
//! **What is exact.** As for curves: the distance is attained, and proven
//! to within the tolerance where one ball governs the closest region; where
//! several balls shape it, the bound is not tight, the search stops at its
//! caps, and the answer is the best of Newton polishes from the closest
//! unproven sub-patches.

use crate::bernstein::bivariate::ratio_bounds;
use crate::math::Vec3;
use crate::query::distance::distance_curve_ellipsoid::{Probe, SolidOracle};
use crate::query::distance::distance_curve_metaballs::{field_gap_bound, separate_spheres, MetaballOracle};
use crate::query::distance::distance_surface_ellipsoid::{surface_result, surface_solid_distance, PatchSearchLimits, SurfaceOracle};
use crate::query::distance::distance_surface_sphere::distance_surface_sphere;
use crate::query::touches::touches_curve_metaballs::positive_strength;
use crate::query::touches::touches_surface_sphere::sphere_test_numerator_surface;
use crate::query::{DistanceResult, QueryError, QueryOptions, QueryStats};
use crate::shape::{Metaballs, Sphere};
use crate::surface::{RationalBezierSurface, Surface};

/// From this depth on, a sub-patch whose center cannot be proven by any
/// subdivision is a leaf (several balls shape the closest region).
const STALL_DEPTH: u32 = 4;

/// Sub-patches of side 2^-8 of a patch are leaves (the bound is first order
/// where it is not tight: proving a 2D region to the tolerance costs about
/// size/tol sub-patches); the Newton polish finishes from the closest.
const MAX_DEPTH: u32 = 8;

struct SurfaceMetaballOracle<'a> {
    inner: MetaballOracle<'a>,
    mb: &'a Metaballs,
}

impl SurfaceOracle for SurfaceMetaballOracle<'_> {
    fn probe(&self, x: &Vec3, stats: &mut QueryStats) -> Result<Option<Probe>, QueryError> {
        self.inner.probe(x, stats)
    }

    fn refine(&self, x: &Vec3, near: &Probe, stats: &mut QueryStats) -> Result<Option<Probe>, QueryError> {
        self.inner.refine(x, near, stats)
    }

    fn lower_bound(&self, sub: &RationalBezierSurface, _mid: &Vec3, _probe: Option<&Probe>) -> f64 {
        let w = sub.weight();
        let w2 = w.mul(w).elevate_to(2 * sub.degree_u(), 2 * sub.degree_v());
        let near: Vec<(f64, f64, f64)> = self
            .mb
            .balls
            .iter()
            .filter(|b| b.strength > 0.0)
            .map(|b| {
                let a = sphere_test_numerator_surface(sub, &Sphere { center: b.center, radius: 0.0 });
                (ratio_bounds(&a, &w2).0.max(0.0).sqrt(), b.radius, b.strength)
            })
            .collect();
        field_gap_bound(&near, self.mb.threshold)
    }

    const BOUND_USES_PROBE: bool = false;

    fn point_lower_bound(&self, x: &Vec3, probe: Option<&Probe>) -> f64 {
        self.inner.point_lower_bound(x, probe)
    }
}

/// `distance` between a surface and metaballs (module doc): 0 and
/// `intersects` when they meet; +∞ with no closest pair when the solid is
/// empty.
///
/// # Errors
/// [`QueryError::Unsupported`] for a surface without patches, or a
/// threshold <= 0 with the surface in a negative-strength hole.
pub fn distance_surface_metaballs(
    surface: &Surface,
    metaballs: &Metaballs,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<DistanceResult, QueryError> {
    if surface.patches.is_empty() {
        return Err(QueryError::Unsupported { op: "distance".into(), a: "surface without patches".into(), b: "metaballs".into() });
    }
    let t = metaballs.threshold;
    let empty = DistanceResult { distance: f64::INFINITY, intersects: false, closest: None, signed_distance: None };
    if t > 0.0 && positive_strength(metaballs, 0..metaballs.balls.len()) < t {
        return Ok(empty);
    }
    if t > 0.0 {
        if let Some(spheres) = separate_spheres(metaballs) {
            let mut best: Option<DistanceResult> = None;
            for s in &spheres {
                let mut r = distance_surface_sphere(surface, s, opts, stats)?;
                r.signed_distance = None;
                if best.as_ref().is_none_or(|b| r.distance < b.distance) {
                    best = Some(r);
                }
            }
            return Ok(best.unwrap_or(empty));
        }
    }
    let oracle = SurfaceMetaballOracle { inner: MetaballOracle::new(metaballs, 3, opts.tolerance), mb: metaballs };
    let best = surface_solid_distance(
        surface,
        &oracle,
        opts,
        stats,
        PatchSearchLimits { max_depth: MAX_DEPTH, max_nodes: 1 << 10, stall: Some(STALL_DEPTH) },
    )?;
    if !best.distance.is_finite() {
        if t <= 0.0 {
            return Err(QueryError::Unsupported {
                op: "distance".into(),
                a: "surface".into(),
                b: "metaballs with threshold <= 0 (the surface lies in a negative-strength hole)".into(),
            });
        }
        return Ok(empty);
    }
    Ok(surface_result(surface, &best, opts))
}
