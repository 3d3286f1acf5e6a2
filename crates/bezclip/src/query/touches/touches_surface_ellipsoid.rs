//! The quick test for a surface and a solid ellipsoid, and the affine map
//! of a patch into the frame where the ellipsoid is the unit ball.
//!
//! # The map (section 4 of the paper)
//!
//! With center c, orthonormal axis rows a_i and semi-axes r_i, the map
//! x ↦ x', x'_i = ((x - c)·a_i) / r_i takes the ellipsoid onto the unit
//! ball. It acts on a rational patch through its homogeneous control
//! points: with Y_c = X_c - c_c W,
//!
//! ```text
//! X'_i = Σ_c a_{i,c} Y_c / r_i,   W' = W,
//! ```
//!
//! so the mapped patch X'/W is exactly the image of the patch at the same
//! (u, v) ([`map_patch_to_unit_frame`]). The sphere test against the unit
//! ball, N' = Σ_i X'_i² - W² (degrees (2m, 2n)), has the sign of
//! Σ_i ((S - c)·a_i / r_i)² - 1: negative inside the ellipsoid.
//!
//! # `touches`
//!
//! For each patch: false when its control box misses the ellipsoid's
//! bounding box grown by tol (so the test is at least as sharp as a
//! bounding-box test); else the sign test of the mapped patch against the
//! unit ball grown by tol / r_min ([`patch_may_touch_sphere`]: the mapped
//! control box, then every coefficient of N' beyond its roundoff). A model
//! gap δ is at least δ / r_max and at most δ / r_min in the unit frame, so
//! false proves that no point of the patch is within tol of the solid.

use crate::math;
use crate::query::touches::touches_curve_ellipsoid::{min_radius, UNIT_BALL};
use crate::query::touches::touches_surface_sphere::patch_may_touch_sphere;
use crate::query::{QueryOptions, TouchesResult};
use crate::shape::Ellipsoid;
use crate::surface::{RationalBezierSurface, Surface, SurfacePatch};

/// One patch mapped exactly into the frame where `e` is the unit ball:
/// X'_i = Σ_c a_{i,c} (X_c - c_c W) / r_i, W unchanged (module doc).
pub fn map_patch_to_unit_frame(patch: &RationalBezierSurface, e: &Ellipsoid) -> RationalBezierSurface {
    let x = patch.numerators();
    let w = patch.weight();
    let y = [x[0].add_scaled(w, -e.center[0]), x[1].add_scaled(w, -e.center[1]), x[2].add_scaled(w, -e.center[2])];
    let zero = y[0].scale(0.0);
    let mut mapped = [zero.clone(), zero.clone(), zero];
    for (i, m) in mapped.iter_mut().enumerate().take(e.dim) {
        let r = e.radii[i];
        *m = y[0].scale(e.axes[i][0] / r).add_scaled(&y[1], e.axes[i][1] / r).add_scaled(&y[2], e.axes[i][2] / r);
    }
    RationalBezierSurface::from_homogeneous(mapped, w.clone())
}

/// The whole surface mapped into the unit-ball frame of `e` (same patches,
/// same parameter ranges).
pub fn map_surface_to_unit_frame(surface: &Surface, e: &Ellipsoid) -> Surface {
    Surface::new(
        surface
            .patches
            .iter()
            .map(|p| SurfacePatch { bezier: map_patch_to_unit_frame(&p.bezier, e), u_range: p.u_range, v_range: p.v_range })
            .collect(),
    )
}

/// Half extents of the ellipsoid's axis-aligned bounding box:
/// h_j = sqrt(Σ_i (r_i a_{i,j})²).
pub(crate) fn ellipsoid_half_extents(e: &Ellipsoid) -> math::Vec3 {
    let mut h = [0.0; 3];
    for (j, hj) in h.iter_mut().enumerate() {
        *hj = (0..e.dim).map(|i| (e.radii[i] * e.axes[i][j]).powi(2)).sum::<f64>().sqrt();
    }
    h
}

/// May this patch come within `tol` of the solid ellipsoid? False is a
/// proof (module doc).
pub fn patch_may_touch_ellipsoid(patch: &RationalBezierSurface, e: &Ellipsoid, tol: f64) -> bool {
    let h = ellipsoid_half_extents(e);
    let (lo, hi) = patch.control_box();
    if !(0..3).all(|j| lo[j] <= e.center[j] + h[j] + tol && hi[j] >= e.center[j] - h[j] - tol) {
        return false;
    }
    patch_may_touch_sphere(&map_patch_to_unit_frame(patch, e), &UNIT_BALL, tol / min_radius(e))
}

/// `touches`: false proves that no point of the surface is within the
/// tolerance of the solid ellipsoid.
pub fn touches_surface_ellipsoid(surface: &Surface, ellipsoid: &Ellipsoid, opts: &QueryOptions) -> TouchesResult {
    TouchesResult { maybe: surface.patches.iter().any(|p| patch_may_touch_ellipsoid(&p.bezier, ellipsoid, opts.tolerance)) }
}
