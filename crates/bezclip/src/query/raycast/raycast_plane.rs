//! A ray against a plane, in closed form: n·(O + tD - o) = 0 gives
//! t = n·(o - O) / (n·D). A ray parallel to the plane (|n·D| <= ε) misses
//! it, or lies in it (|n·(O - o)| <= tol): then it meets it at once, at its
//! origin, reported as a touching.

use super::{finish_hits, RayHit, UnitRay};
use crate::math;
use crate::query::{Place, QueryOptions};
use crate::shape::Plane;

/// The hit of the ray on the plane (at most one).
pub fn raycast_plane_hits(ray: &UnitRay, plane: &Plane, opts: &QueryOptions) -> Vec<RayHit> {
    let n = plane.unit_normal();
    let nd = math::dot(&n, &ray.direction);
    let gap = math::dot(&n, &math::sub(&plane.origin, &ray.origin));
    let (t, tangent) = if nd.abs() <= f64::EPSILON {
        if gap.abs() > opts.tolerance {
            return Vec::new();
        }
        (0.0, true)
    } else {
        (gap / nd, false)
    };
    let point = ray.at(t);
    let mut at = Place::at(point);
    at.tangent = Some(tangent);
    finish_hits(vec![RayHit { distance: t, at, normal: n }], opts.tolerance)
}
