//! `distance` between two surfaces (figure 6 of the paper: several
//! rational quadratic patches against a patch): the global minimum of
//! |A(s, t) - B(u, v)| over every pair of patches, edges and corners
//! included, by branch and bound over pairs of sub-patches with lower
//! bounds from the control nets (boxes and separating slabs along the
//! normals) and Gauss-Newton polishing of the four-parameter stationary
//! system ([`crate::query::param_pairs`]). Patch pairs are seeded through
//! the second surface's hierarchy (only pairs whose boxes are nearer than
//! an attained distance, [`seed_pairs`]) with the gap of their control
//! boxes, and taken best first, so far pairs are never opened. Within the tolerance of 0 the surfaces meet.

use crate::query::distance::distance_curve_point::result_from_gap;
use crate::query::distance::distance_surface_point::no_patches;
use crate::query::param_pairs::{min_distance, seed_pairs, Piece};
use crate::query::{DistanceResult, Place, QueryError, QueryOptions, QueryStats};
use crate::surface::Surface;

/// `distance` between surfaces `a` and `b`; `closest` places carry the
/// surfaces' (u, v).
///
/// # Errors
/// [`crate::query::param_pairs::MAX_PAIR_BOXES`] exceeded (surfaces at a
/// constant distance along a whole curve); a surface without patches.
pub fn distance_surface_surface(
    a: &Surface,
    b: &Surface,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<DistanceResult, QueryError> {
    if a.patches.is_empty() || b.patches.is_empty() {
        return Err(no_patches("distance"));
    }
    let pa: Vec<Piece> = a.patches.iter().map(|p| Piece::Patch(&p.bezier)).collect();
    let pb: Vec<Piece> = b.patches.iter().map(|p| Piece::Patch(&p.bezier)).collect();
    let ba = a.bvh();
    let a_boxes: Vec<_> = (0..pa.len()).map(|i| *ba.patch_box(i)).collect();
    let centers = |s: &Surface| -> Vec<crate::math::Vec3> { s.patches.iter().map(|p| p.bezier.eval(0.5, 0.5)).collect() };
    let pairs = seed_pairs(&a_boxes, &centers(a), b.bvh(), &centers(b));
    let best = min_distance(&pa, &pb, &pairs, opts.tolerance, stats)?;
    let place = |s: &Surface, (k, p, x): (usize, [f64; 2], crate::math::Vec3)| {
        let uv = s.patches[k].to_surface_params(p[0], p[1]);
        Place { param: smallvec::smallvec![uv[0], uv[1]], point: x, ..Default::default() }
    };
    Ok(result_from_gap(best.d2.sqrt(), place(a, best.a), place(b, best.b), opts, None))
}
