//! `distance` between a curve and a surface: the global minimum of
//! |P(t) - S(u, v)| over every curve piece and patch, edges and end points
//! included, by branch and bound over (t, u, v) boxes with rigorous lower
//! bounds from the control nets and Gauss-Newton polishing
//! ([`crate::query::param_pairs`]). Within the tolerance of 0 the shapes
//! meet: distance 0, `intersects`, the closest places kept (they say where).

use crate::curve::Curve;
use crate::query::distance::distance_curve_point::result_from_gap;
use crate::query::distance::distance_surface_point::no_patches;
use crate::query::param_pairs::{min_distance, seed_pairs, Piece};
use crate::query::{DistanceResult, Place, QueryError, QueryOptions, QueryStats};
use crate::surface::bvh::Aabb;
use crate::surface::Surface;

/// The closest places (on the curve, on the surface) and their distance.
pub(crate) fn closest_curve_surface(
    curve: &Curve,
    surface: &Surface,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<(f64, Place, Place), QueryError> {
    if surface.patches.is_empty() {
        return Err(no_patches("distance"));
    }
    let a: Vec<Piece> = curve.pieces.iter().map(|p| Piece::Curve(&p.bezier)).collect();
    let b: Vec<Piece> = surface.patches.iter().map(|p| Piece::Patch(&p.bezier)).collect();
    let boxes: Vec<Aabb> = curve
        .pieces
        .iter()
        .map(|p| {
            let (lo, hi) = p.bezier.control_box();
            Aabb { lo, hi }
        })
        .collect();
    let mids: Vec<crate::math::Vec3> = curve.pieces.iter().map(|p| p.bezier.eval(0.5)).collect();
    let centers: Vec<crate::math::Vec3> = surface.patches.iter().map(|p| p.bezier.eval(0.5, 0.5)).collect();
    let pairs = seed_pairs(&boxes, &mids, surface.bvh(), &centers);
    let best = min_distance(&a, &b, &pairs, opts.tolerance, stats)?;
    let (ia, pa, xa) = best.a;
    let (ib, pb, xb) = best.b;
    let t = curve.pieces[ia].to_curve_param(pa[0]);
    let uv = surface.patches[ib].to_surface_params(pb[0], pb[1]);
    let on_curve = Place::on_curve(t, xa);
    let on_surface = Place { param: smallvec::smallvec![uv[0], uv[1]], point: xb, ..Default::default() };
    Ok((best.d2.sqrt(), on_curve, on_surface))
}

/// `distance` with a curve `a` and a surface `b`.
///
/// # Errors
/// [`crate::query::param_pairs::MAX_PAIR_BOXES`] exceeded; a surface
/// without patches.
pub fn distance_curve_surface(
    curve: &Curve,
    surface: &Surface,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<DistanceResult, QueryError> {
    let (d, a, b) = closest_curve_surface(curve, surface, opts, stats)?;
    Ok(result_from_gap(d, a, b, opts, None))
}

/// `distance` with a surface `a` and a curve `b` (the places swapped).
///
/// # Errors
/// As [`distance_curve_surface`].
pub fn distance_surface_curve(
    surface: &Surface,
    curve: &Curve,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<DistanceResult, QueryError> {
    let (d, a, b) = closest_curve_surface(curve, surface, opts, stats)?;
    Ok(result_from_gap(d, b, a, opts, None))
}
