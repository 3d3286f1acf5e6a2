//! The quick test: may two surfaces meet at all.
//!
//! Each patch lies in the convex hull of its control net. For every pair of
//! patches whose control boxes come within the tolerance (found through
//! the second surface's bounding volume hierarchy), the nets are tested
//! for a separating slab wider than the tolerance along each patch's normal
//! at its center and along the line between the centers: min n·P - max n·Q
//! over the nets (both ways). False (a proof) when every pair is separated,
//! so the test is at least as sharp as the box test and never false where
//! the surfaces meet.

use crate::math::Vec3;
use crate::query::param_pairs::separation_along;
use crate::query::{QueryOptions, TouchesResult};
use crate::surface::{RationalBezierSurface, Surface};

/// The control points of a patch, its center point and unit-free normal
/// there.
pub(crate) struct NetProbe {
    /// The control points.
    pub points: Vec<Vec3>,
    /// S(1/2, 1/2).
    pub center: Vec3,
    /// S_u × S_v at the center.
    pub normal: Vec3,
}

impl NetProbe {
    /// Of this patch.
    pub fn new(patch: &RationalBezierSurface) -> Self {
        let (su, sv) = patch.partials(0.5, 0.5);
        Self {
            points: patch.control_points().into_iter().flatten().collect(),
            center: patch.eval(0.5, 0.5),
            normal: crate::math::cross(&su, &sv),
        }
    }

    /// True when a slab wider than `tol` separates the two nets.
    pub fn separated(&self, other: &NetProbe, tol: f64) -> bool {
        let coord_max = self.points.iter().chain(&other.points).flat_map(|p| p.iter()).fold(0.0f64, |m, x| m.max(x.abs()));
        let reach = tol + 16.0 * f64::EPSILON * coord_max;
        let gap = crate::math::sub(&self.center, &other.center);
        [self.normal, other.normal, gap]
            .iter()
            .any(|d| separation_along(d, &self.points, &other.points) > reach || separation_along(d, &other.points, &self.points) > reach)
    }
}

/// `touches` between two surfaces: false proves they do not come within
/// the tolerance of each other.
pub fn touches_surface_surface(a: &Surface, b: &Surface, opts: &QueryOptions) -> TouchesResult {
    let tol = opts.tolerance;
    let (ba, bb) = (a.bvh(), b.bvh());
    let probes_b: Vec<std::cell::OnceCell<NetProbe>> = (0..b.patches.len()).map(|_| std::cell::OnceCell::new()).collect();
    let maybe = (0..a.patches.len()).any(|i| {
        let bi = *ba.patch_box(i);
        let pa = NetProbe::new(&a.patches[i].bezier);
        bb.search(
            |bx| bx.gap(&bi) <= tol,
            |j| {
                let pb = probes_b[j].get_or_init(|| NetProbe::new(&b.patches[j].bezier));
                !pa.separated(pb, tol)
            },
        )
    });
    TouchesResult { maybe }
}
