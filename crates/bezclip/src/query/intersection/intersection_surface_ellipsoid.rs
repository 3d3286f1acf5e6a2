//! Where a surface meets the boundary of a solid ellipsoid (any
//! orientation): the intersection curves and the isolated touchings.
//!
//! The surface is mapped exactly into the frame where the ellipsoid is the
//! unit ball ([`map_surface_to_unit_frame`]: homogeneous control points
//! transformed, weights and parameters unchanged) and the sphere kernel
//! ([`intersection_surface_sphere`]) traces the zero set of
//! N' = Σ_i X'_i² - W² there; vertices are mapped back by the inverse map
//! x = c + Σ_i r_i y'_i a_i (the same surface point).
//!
//! Tolerance: the unit-frame tolerance is tol' = tol / r_max; a unit-frame
//! length δ' is a model length of at most r_max·δ', so every vertex is
//! within tol of both shapes and every chord within tol of the true curve.

use crate::math::Vec3;
use crate::query::intersection::intersection_surface_sphere::intersection_surface_sphere;
use crate::query::touches::touches_curve_ellipsoid::{from_frame, max_radius, UNIT_BALL};
use crate::query::touches::touches_surface_ellipsoid::map_surface_to_unit_frame;
use crate::query::{QueryError, QueryOptions, QueryStats, SurfaceIntersectResult};
use crate::shape::Ellipsoid;
use crate::surface::Surface;

/// A unit-frame point back in model space.
fn to_model(e: &Ellipsoid, y: &Vec3) -> Vec3 {
    let mut s = [0.0; 3];
    for i in 0..e.dim {
        s[i] = y[i] * e.radii[i];
    }
    from_frame(e, &s)
}

/// `intersect` of a surface with a solid ellipsoid: curves whose chords are
/// within the tolerance of the true intersection, and touching points.
///
/// # Errors
/// As [`intersection_surface_sphere`].
pub fn intersection_surface_ellipsoid(
    surface: &Surface,
    ellipsoid: &Ellipsoid,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<SurfaceIntersectResult, QueryError> {
    let mapped = map_surface_to_unit_frame(surface, ellipsoid);
    let unit = QueryOptions::with_tolerance(opts.tolerance / max_radius(ellipsoid));
    let mut out = intersection_surface_sphere(&mapped, &UNIT_BALL, &unit, stats)?;
    for c in out.curves.iter_mut() {
        for p in c.xyz.iter_mut() {
            *p = to_model(ellipsoid, p);
        }
    }
    for p in out.points.iter_mut() {
        p.point = to_model(ellipsoid, &p.point);
    }
    Ok(out)
}
