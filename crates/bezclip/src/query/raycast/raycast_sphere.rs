//! A ray against a sphere (a disk in 2D), in closed form.
//!
//! With unit D and w = O - c, the foot of the center is at t* = -D·w, at
//! perpendicular distance h = |w + t*·D|. For h < r the ray crosses the
//! sphere at t* ∓ sqrt((r - h)(r + h)) (the factored form keeps the
//! difference accurate); for |h - r| <= tol it touches once at t*
//! (`tangent: true`); else it misses. Hits with t < 0 (behind the origin)
//! are dropped: a ray starting inside meets the sphere once, going out.

use super::{finish_hits, RayHit, UnitRay};
use crate::math;
use crate::query::{Place, QueryOptions};
use crate::shape::Sphere;

/// Every hit of the ray on the sphere, sorted by distance.
pub fn raycast_sphere_hits(ray: &UnitRay, sphere: &Sphere, opts: &QueryOptions) -> Vec<RayHit> {
    let tol = opts.tolerance;
    let w = math::sub(&ray.origin, &sphere.center);
    let tf = -math::dot(&ray.direction, &w);
    let foot = math::add_scaled(&w, &ray.direction, tf);
    let h = math::norm(&foot);
    let r = sphere.radius;
    let hit = |t: f64, tangent: bool| {
        let point = ray.at(t);
        let normal = math::normalize(&math::sub(&point, &sphere.center));
        let mut at = Place::at(point);
        at.tangent = Some(tangent);
        RayHit { distance: t, at, normal }
    };
    let hits = if (h - r).abs() <= tol {
        vec![hit(tf, true)]
    } else if h < r {
        let half = ((r - h) * (r + h)).sqrt();
        vec![hit(tf - half, false), hit(tf + half, false)]
    } else {
        Vec::new()
    };
    finish_hits(hits, tol)
}
