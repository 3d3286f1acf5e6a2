//! `distance` between a surface and a triangle mesh, without tessellating
//! the surface: each triangle ABC is the collapsed bilinear patch with net
//! \[\[A, A\], \[B, C\]\] (exactly the triangle, (1 - u)A + u((1 - v)B + vC)),
//! and the (triangle, patch) pairs whose boxes are nearer than an attained
//! distance (seeded through the surface's hierarchy), with the gap of their
//! boxes, go to the branch and bound over sub-patch pairs
//! ([`crate::query::param_pairs`]): control-net lower bounds, Gauss-Newton
//! polishing, best first. Within the tolerance of 0 they meet.

use crate::math::Vec3;
use crate::query::distance::distance_curve_point::result_from_gap;
use crate::query::distance::distance_surface_point::no_patches;
use crate::query::param_pairs::{min_distance, seed_pairs, Piece};
use crate::query::{DistanceResult, Place, QueryError, QueryOptions, QueryStats};
use crate::shape::TriangleMesh;
use crate::surface::bvh::Aabb;
use crate::surface::{RationalBezierSurface, Surface};

/// Triangle f of the mesh as the collapsed bilinear patch \[\[A, A\], \[B, C\]\].
pub fn triangle_patch(mesh: &TriangleMesh, f: usize) -> RationalBezierSurface {
    let [a, b, c] = mesh.triangles[f].map(|i| mesh.vertices[i]);
    RationalBezierSurface::new(&[vec![a, a], vec![b, c]], None)
}

/// The box of triangle f.
pub fn triangle_box(mesh: &TriangleMesh, f: usize) -> Aabb {
    Aabb::of_points(&mesh.triangles[f].map(|i| mesh.vertices[i]))
}

/// The closest places (on the surface, on the mesh) and their distance.
fn closest(surface: &Surface, mesh: &TriangleMesh, opts: &QueryOptions, stats: &mut QueryStats) -> Result<(f64, Place, Place), QueryError> {
    if surface.patches.is_empty() {
        return Err(no_patches("distance"));
    }
    let tris: Vec<RationalBezierSurface> = (0..mesh.triangles.len()).map(|f| triangle_patch(mesh, f)).collect();
    let pa: Vec<Piece> = surface.patches.iter().map(|p| Piece::Patch(&p.bezier)).collect();
    let pb: Vec<Piece> = tris.iter().map(Piece::Patch).collect();
    // Triangles on side a of the seeding, patches (with the hierarchy) on b.
    let boxes: Vec<Aabb> = (0..pb.len()).map(|f| triangle_box(mesh, f)).collect();
    let mids: Vec<Vec3> = (0..pb.len()).map(|f| tris[f].eval(0.5, 0.5)).collect();
    let centers: Vec<Vec3> = surface.patches.iter().map(|p| p.bezier.eval(0.5, 0.5)).collect();
    let pairs: Vec<(usize, usize, f64)> =
        seed_pairs(&boxes, &mids, surface.bvh(), &centers).into_iter().map(|(f, k, g)| (k, f, g)).collect();
    if pairs.is_empty() {
        return Err(QueryError::Unsupported { op: "distance".into(), a: "surface".into(), b: "triangle mesh without triangles".into() });
    }
    let best = min_distance(&pa, &pb, &pairs, opts.tolerance, stats)?;
    let (k, p, x): (usize, [f64; 2], Vec3) = best.a;
    let uv = surface.patches[k].to_surface_params(p[0], p[1]);
    let on_surface = Place { param: smallvec::smallvec![uv[0], uv[1]], point: x, ..Default::default() };
    Ok((best.d2.sqrt(), on_surface, Place::at(best.b.2)))
}

/// `distance` with a surface `a` and a mesh `b`.
///
/// # Errors
/// [`crate::query::param_pairs::MAX_PAIR_BOXES`] exceeded; a surface
/// without patches or a mesh without triangles.
pub fn distance_surface_mesh(
    surface: &Surface,
    mesh: &TriangleMesh,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<DistanceResult, QueryError> {
    let (d, a, b) = closest(surface, mesh, opts, stats)?;
    Ok(result_from_gap(d, a, b, opts, None))
}

/// `distance` with a mesh `a` and a surface `b` (the places swapped).
///
/// # Errors
/// As [`distance_surface_mesh`].
pub fn distance_mesh_surface(
    mesh: &TriangleMesh,
    surface: &Surface,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<DistanceResult, QueryError> {
    let (d, a, b) = closest(surface, mesh, opts, stats)?;
    Ok(result_from_gap(d, b, a, opts, None))
}
