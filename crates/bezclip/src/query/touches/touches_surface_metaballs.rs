//! The quick test for a surface and metaballs, and the per-patch support
//! numerators the surface metaball kernels share.
//!
//! On a patch S = X / W, ball i (center c_i, radius R_i) has
//! s_i = A_i / (R_i² W²), A_i = Σ_c (X_c - c_{i,c} W)², and its support
//! numerator N_i = A_i - R_i² W² (the sphere test of equation 11 with
//! radius R_i, degrees (2m, 2n)) is negative exactly where s_i < 1.
//!
//! `touches` (as for curves, see
//! [`touches_curve_metaballs`](crate::query::touches::touches_curve_metaballs)):
//! the balls whose support sphere grown by tol may touch the patch are
//! found by the sphere sign test ([`patch_may_touch_sphere`]: control box,
//! then the coefficients of N_i). If their positive strengths sum to
//! Q < T, F < T on the patch; else the solid near the patch lies in the
//! union of the balls B(c_i, ρ_i), ρ_i = R_i·√(s*(T/Q)), and the patch may
//! meet it only if it may touch one of them grown by tol (same test).
//! False proves that no point of the patch is within tol of the solid; the
//! control-box test is part of it (at least as sharp as a bounding-box
//! test).

use crate::query::touches::touches_curve_metaballs::{iso_level, positive_strength};
use crate::query::touches::touches_surface_sphere::patch_may_touch_sphere;
use crate::query::{QueryOptions, TouchesResult};
use crate::shape::{Metaballs, Sphere};
use crate::surface::{RationalBezierSurface, Surface};

/// The balls whose support sphere grown by `tol` may touch the patch.
pub(crate) fn reachable_balls_surface(patch: &RationalBezierSurface, mb: &Metaballs, tol: f64) -> Vec<usize> {
    (0..mb.balls.len())
        .filter(|&i| {
            let b = &mb.balls[i];
            patch_may_touch_sphere(patch, &Sphere { center: b.center, radius: b.radius }, tol)
        })
        .collect()
}

/// False proves that no point of the patch is within `tol` of the solid
/// { F >= T } (module doc).
pub fn patch_may_meet_metaballs(patch: &RationalBezierSurface, mb: &Metaballs, tol: f64) -> bool {
    let t = mb.threshold;
    if t <= 0.0 {
        // F = 0 >= T away from every ball: the solid is unbounded.
        return true;
    }
    let reach = reachable_balls_surface(patch, mb, tol);
    let q = positive_strength(mb, reach.iter().copied());
    if q < t {
        return false;
    }
    // A relative allowance for the roundoff in s*.
    let scale = iso_level(t / q).sqrt() * (1.0 + 1e-12) + 1e-15;
    reach.iter().any(|&i| {
        let b = &mb.balls[i];
        b.strength > 0.0 && patch_may_touch_sphere(patch, &Sphere { center: b.center, radius: b.radius * scale }, tol)
    })
}

/// `touches`: false proves that the surface stays farther than the
/// tolerance from the solid { F >= T }; never false where they meet.
pub fn touches_surface_metaballs(surface: &Surface, metaballs: &Metaballs, opts: &QueryOptions) -> TouchesResult {
    TouchesResult { maybe: surface.patches.iter().any(|p| patch_may_meet_metaballs(&p.bezier, metaballs, opts.tolerance)) }
}
