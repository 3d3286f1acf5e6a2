//! Ray marching (sphere tracing) against a surface with a safe lower bound
//! of the distance: the slower alternative to clipping that the benchmarks
//! compare against it.
//!
//! # The bound
//! A patch lies in the convex hull of its control net, hence in the net's
//! axis-aligned box, so the distance from q to that box is a lower bound of
//! the distance to the patch. Subdividing a patch (de Casteljau, which
//! shrinks the nets toward the surface) gives sub-boxes whose distances are
//! larger and still bounds; a sub-box is never farther than its parent's
//! (a sub-net lies in the hull of the parent net). [`distance_lower_bound`]
//! refines by branch and bound: a box at least as far as the best leaf so
//! far is dropped; a box is a leaf when its diagonal is below
//! max(eps, [`REFINE_RATIO`]·its distance), so the bound is within a factor
//! 1 + [`REFINE_RATIO`] of the true distance (far away, coarse boxes
//! suffice) and within eps of it near the surface.
//!
//! # Sphere tracing
//! From t = 0 the ray steps by the bound L(t) (the open ball of radius L
//! about the current point holds no surface, so no hit is skipped) until
//! L <= tol (a hit, within 2·tol of the surface) or the ray leaves the
//! surface's box. Near a grazing hit the steps shrink: that is the cost the
//! benchmarks measure against clipping.

use super::{inverse_direction, ray_box, UnitRay};
use crate::math::{self, Vec3};
use crate::surface::{RationalBezierSurface, Surface};

/// A box whose diagonal is below this share of its distance is not
/// refined: the bound is then within 1 + 1/4 of the true distance.
pub const REFINE_RATIO: f64 = 0.25;

/// Most steps of one march (a grazing ray may need many; 2^14 bounds it).
pub const MAX_MARCH_STEPS: usize = 1 << 14;

/// Most boxes one bound may examine (2^16: refinement near the surface
/// visits a few dozen per level).
pub const MAX_BOUND_BOXES: usize = 1 << 16;

/// A patch piece with its parameter box and control-net box.
struct Piece {
    patch: RationalBezierSurface,
    u: [f64; 2],
    v: [f64; 2],
    lo: Vec3,
    hi: Vec3,
}

impl Piece {
    fn new(patch: RationalBezierSurface, u: [f64; 2], v: [f64; 2]) -> Self {
        let (lo, hi) = patch.control_box();
        Self { patch, u, v, lo, hi }
    }

    fn split(&self) -> [Piece; 4] {
        let (um, vm) = (0.5 * (self.u[0] + self.u[1]), 0.5 * (self.v[0] + self.v[1]));
        let q = |a: f64, b: f64, c: f64, d: f64, u: [f64; 2], v: [f64; 2]| Piece::new(self.patch.restrict(a, b, c, d), u, v);
        [
            q(0.0, 0.5, 0.0, 0.5, [self.u[0], um], [self.v[0], vm]),
            q(0.5, 1.0, 0.0, 0.5, [um, self.u[1]], [self.v[0], vm]),
            q(0.0, 0.5, 0.5, 1.0, [self.u[0], um], [vm, self.v[1]]),
            q(0.5, 1.0, 0.5, 1.0, [um, self.u[1]], [vm, self.v[1]]),
        ]
    }
}

/// The lower bound at one point, and where its nearest leaf lies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bound {
    /// A lower bound of the distance from the point to the surface.
    pub distance: f64,
    /// Patch index and the center (local u, v) of the nearest leaf box.
    pub nearest: (usize, [f64; 2]),
    /// Boxes examined.
    pub boxes: usize,
}

/// A lower bound of the distance from `q` to the surface, refined until
/// leaf boxes are below max(eps, [`REFINE_RATIO`]·distance) (module doc).
pub fn distance_lower_bound(surface: &Surface, q: &Vec3, eps: f64) -> Bound {
    let mut best = Bound { distance: f64::INFINITY, nearest: (0, [0.5, 0.5]), boxes: 0 };
    let mut stack: Vec<(usize, Piece)> = Vec::new();
    for (k, p) in surface.patches.iter().enumerate() {
        stack.push((k, Piece::new(p.bezier.clone(), [0.0, 1.0], [0.0, 1.0])));
    }
    while let Some((k, piece)) = stack.pop() {
        best.boxes += 1;
        let d = math::box_distance(&piece.lo, &piece.hi, q);
        if d >= best.distance {
            continue;
        }
        let diag = math::dist(&piece.lo, &piece.hi);
        if diag <= eps.max(REFINE_RATIO * d) || best.boxes >= MAX_BOUND_BOXES {
            best.distance = d;
            best.nearest = (k, [0.5 * (piece.u[0] + piece.u[1]), 0.5 * (piece.v[0] + piece.v[1])]);
            continue;
        }
        let mut kids = piece.split();
        // Nearest child last, so it is refined first (tightens `best` early).
        kids.sort_by(|a, b| math::box_distance(&b.lo, &b.hi, q).total_cmp(&math::box_distance(&a.lo, &a.hi, q)));
        stack.extend(kids.into_iter().map(|c| (k, c)));
    }
    best
}

/// The outcome of one march.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MarchResult {
    /// Distance along the ray and the nearest leaf (patch, local (u, v))
    /// at the hit, if the ray hit.
    pub hit: Option<(f64, usize, [f64; 2])>,
    /// Steps taken.
    pub steps: usize,
    /// Boxes examined by all the bounds.
    pub boxes: usize,
}

/// Sphere tracing along the ray (module doc): the first t where the bound
/// falls to `tol`, or no hit once the ray leaves the surface's box (or after
/// [`MAX_MARCH_STEPS`]).
pub fn march(surface: &Surface, ray: &UnitRay, tol: f64) -> MarchResult {
    let pts = surface.control_points();
    let (lo, hi) = math::bounding_box(&pts);
    let inv = inverse_direction(&ray.direction);
    let mut out = MarchResult { hit: None, steps: 0, boxes: 0 };
    let Some((t_in, t_out)) = ray_box(&ray.origin, &inv, &lo, &hi, tol) else {
        return out;
    };
    let mut t = t_in;
    while t <= t_out && out.steps < MAX_MARCH_STEPS {
        out.steps += 1;
        let b = distance_lower_bound(surface, &ray.at(t), tol);
        out.boxes += b.boxes;
        if b.distance <= tol {
            out.hit = Some((t, b.nearest.0, b.nearest.1));
            return out;
        }
        t += b.distance;
    }
    out
}
