//! NURBS surfaces split into rational Bézier patches (being written: for now
//! a clamped single-span surface becomes its one patch; others get no
//! patches, which the document runner reports as an error).

use super::{RationalBezierSurface, Surface, SurfacePatch};
use crate::math::Vec3;

/// The Bézier patches of a NURBS surface, each mapped back to its knot spans.
pub fn nurbs_surface_to_patches(
    degree_u: usize,
    degree_v: usize,
    knots_u: &[f64],
    knots_v: &[f64],
    control_points: &[Vec<Vec3>],
    weights: Option<&[Vec<f64>]>,
) -> Surface {
    let single = |p: usize, k: &[f64], count: usize| {
        count == p + 1 && k[..=p].iter().all(|&x| x == k[0]) && k[p + 1..].iter().all(|&x| x == k[p + 1])
    };
    if single(degree_u, knots_u, control_points.len()) && single(degree_v, knots_v, control_points[0].len()) {
        let bezier = RationalBezierSurface::new(control_points, weights);
        return Surface {
            patches: vec![SurfacePatch {
                bezier,
                u_range: [knots_u[0], knots_u[degree_u + 1]],
                v_range: [knots_v[0], knots_v[degree_v + 1]],
            }],
        };
    }
    Surface { patches: Vec::new() }
}
