//! `first_contact`: when a ball moving along a rational path first touches
//! a shape, and how close it comes when it never does.
//!
//! A swept sphere is a ball of radius r whose center follows the path C(s)
//! (a rational Bézier or NURBS curve; s is time). Its gap to a shape B is
//!
//! ```text
//! g(s) = dist(C(s), B) - r,
//! ```
//!
//! and the first contact is the earliest s with g(s) <= 0 (to the
//! tolerance). Nothing steps along the path: every answer is a Bernstein
//! problem.
//!
//! - **Point, sphere** ([`first_contact_point()`], [`first_contact_sphere()`]):
//!   e(s) = |C(s) - Q|² - (r + R)² is one Bernstein numerator per path
//!   piece (the sphere test of equation 9); its first zero comes from the
//!   clipping solver.
//! - **Plane** ([`first_contact_plane()`]): the signed distance d(s) (equation
//!   6) meets ±r: the first zero of d - r or d + r.
//! - **Surface** ([`first_contact_surface()`], `contact_clip.rs`): one
//!   trivariate numerator N(s, u, v) = W²(|C - S|² - r²) per path piece
//!   and patch, clipped in (s, u, v) in order of first s and finished by a
//!   certified Newton end game; a miss's clearance by branch and bound on
//!   the same squared distance (`clearance_clip.rs`).
//!   The subdivision below is their fallback.
//! - **Curve, surface, mesh, metaballs** (the `*_curve`, `*_surface`,
//!   `*_mesh`, `*_metaballs` files): subdivision of s, each path piece
//!   bounded by the ball of its control points (center m, radius ρ: the
//!   path piece lies in it), the target split into parts (sub-curves,
//!   sub-patches, triangles, balls) that are tested against the ball of
//!   radius r + ρ about m by the sign tests of equations 9 and 11 (or the
//!   closed-form triangle distance, or the field bound). A proof of "no
//!   point within r + ρ" clears the whole s-interval; the rest is split,
//!   left half first, down to ρ <= tol/4, where the exact distance (the
//!   existing point-distance kernels, over the surviving parts only)
//!   decides: g(a) <= tol is the first contact. A thin wall is never
//!   tunnelled: an interval is dropped only on a proof ([`sweep`]).
//!
//! When there is no hit, `clearance` is the global minimum of g over the
//! path: by the existing curve distance kernels where one exists (curve to
//! point, plane, curve, metaballs: the clearance is their distance minus r),
//! else by branch and bound with the same tests (`sweep::min_gap_sweep`).
//!
//! Tolerance: the time is located to tol / |C'| (the ball center within tol
//! of where the gap first reaches zero within tol); the clearance is within
//! tol of the true minimum.

mod clearance_clip;
mod contact_clip;
pub mod first_contact_curve;
pub mod first_contact_mesh;
pub mod first_contact_metaballs;
pub mod first_contact_plane;
pub mod first_contact_point;
pub mod first_contact_sphere;
pub mod first_contact_surface;
pub mod sweep;

pub use first_contact_curve::first_contact_curve;
pub use first_contact_mesh::first_contact_mesh;
pub use first_contact_metaballs::first_contact_metaballs;
pub use first_contact_plane::first_contact_plane;
pub use first_contact_point::first_contact_point;
pub use first_contact_sphere::first_contact_sphere;
pub use first_contact_surface::first_contact_surface;

use crate::math::Vec3;
use crate::query::Place;

/// An entry of a min-heap (`BinaryHeap` pops the greatest): the least key
/// first. The trivariate searches keep their cells in these, keyed by the
/// first time (contact) or the lower bound (clearance).
pub(crate) struct LeastFirst<T> {
    pub key: f64,
    pub item: T,
}

impl<T> PartialEq for LeastFirst<T> {
    fn eq(&self, other: &Self) -> bool {
        self.key.total_cmp(&other.key).is_eq()
    }
}
impl<T> Eq for LeastFirst<T> {}
impl<T> PartialOrd for LeastFirst<T> {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl<T> Ord for LeastFirst<T> {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        other.key.total_cmp(&self.key)
    }
}

/// What a convex model g·d + λd²/2 can drop below its value at a point
/// `at` of \[0, 1\] along one coordinate (g the slope there, λ > 0 a lower
/// bound of the curvature): its least value over d ∈ \[-at, 1 - at\].
pub(crate) fn convex_drop(at: f64, g: f64, lambda: f64) -> f64 {
    let d = (-g / lambda).clamp(-at, 1.0 - at);
    g * d + 0.5 * lambda * d * d
}

/// The ball at one time of its path, and the place of `b` it is nearest.
#[derive(Clone, Debug, PartialEq)]
pub struct SweptPlace {
    /// Path parameter (time).
    pub time: f64,
    /// Ball center C(time).
    pub center: Vec3,
    /// The nearest place on `b` (where the ball touches it, for a contact).
    pub at: Place,
}

impl SweptPlace {
    /// Unit normal of `b` toward the ball at this place: (center - at) / |center - at|
    /// (None where the center lies on `b`).
    pub fn normal(&self) -> Option<Vec3> {
        let d = crate::math::sub(&self.center, &self.at.point);
        let n = crate::math::norm(&d);
        (n > 0.0).then(|| crate::math::scale(&d, 1.0 / n))
    }
}

/// Answer of `first_contact`.
#[derive(Clone, Debug, PartialEq)]
pub struct FirstContactResult {
    /// The first contact (`hit`), with `time`, `center` and `at`.
    pub contact: Option<SweptPlace>,
    /// When there is no hit: the smallest gap g along the whole path (> 0)
    /// and where it occurs.
    pub clearance: Option<(f64, SweptPlace)>,
}

impl FirstContactResult {
    /// A hit.
    pub fn hit(contact: SweptPlace) -> Self {
        Self { contact: Some(contact), clearance: None }
    }

    /// No hit, with the clearance (the minimum gap) and where it occurs.
    pub fn miss(gap: f64, at: SweptPlace) -> Self {
        Self { contact: None, clearance: Some((gap, at)) }
    }

    /// True when the ball touches `b` somewhere along the path.
    pub fn is_hit(&self) -> bool {
        self.contact.is_some()
    }
}
