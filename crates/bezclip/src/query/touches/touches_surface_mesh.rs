//! The quick test: may a surface meet a triangle mesh at all.
//!
//! For each triangle, its bounding sphere (centered at the centroid,
//! through the farthest vertex) is tested against the patches by the sign
//! test of equation 11 ([`patch_may_touch_sphere`], after the surface's
//! bounding volume hierarchy has dropped the patches whose box is farther
//! than R + tol); a patch passing it is tested against the triangle itself:
//! the boxes, and separating slabs along the triangle's normal, the patch
//! normal and the line between the centers. False (a proof) when every
//! pair is ruled out.

use crate::math::{self, Vec3};
use crate::query::touches::touches_surface_sphere::patch_may_touch_sphere;
use crate::query::touches::touches_surface_surface::NetProbe;
use crate::query::{QueryOptions, TouchesResult};
use crate::shape::{Sphere, TriangleMesh};
use crate::surface::Surface;

/// The bounding sphere of triangle f: centered at the centroid, through
/// the farthest vertex.
pub fn triangle_sphere(mesh: &TriangleMesh, f: usize) -> Sphere {
    let v: [Vec3; 3] = mesh.triangles[f].map(|i| mesh.vertices[i]);
    let center = math::scale(&math::add_scaled(&math::add_scaled(&v[0], &v[1], 1.0), &v[2], 1.0), 1.0 / 3.0);
    let radius = v.iter().map(|p| math::dist(p, &center)).fold(0.0, f64::max);
    // A point triangle has radius 0; the sign test wants a positive one.
    Sphere { center, radius: radius.max(f64::MIN_POSITIVE) }
}

/// The patches of `surface` that may meet triangle f within `tol`, each
/// once, in the hierarchy's order.
pub fn patches_near_triangle(surface: &Surface, mesh: &TriangleMesh, f: usize, tol: f64) -> Vec<usize> {
    let sphere = triangle_sphere(mesh, f);
    let tbox = crate::query::distance::distance_surface_mesh::triangle_box(mesh, f);
    let tri = NetProbe::new(&crate::query::distance::distance_surface_mesh::triangle_patch(mesh, f));
    let reach = sphere.radius + tol;
    let mut out = Vec::new();
    surface.bvh().search(
        |b| b.distance_to_point(&sphere.center) <= reach && b.gap(&tbox) <= tol,
        |k| {
            let patch = &surface.patches[k].bezier;
            if patch_may_touch_sphere(patch, &sphere, tol) && !NetProbe::new(patch).separated(&tri, tol) {
                out.push(k);
            }
            false
        },
    );
    out
}

/// `touches` between a surface and a mesh: false proves that no triangle
/// comes within the tolerance of the surface.
pub fn touches_surface_mesh(surface: &Surface, mesh: &TriangleMesh, opts: &QueryOptions) -> TouchesResult {
    let maybe = (0..mesh.triangles.len()).any(|f| !patches_near_triangle(surface, mesh, f, opts.tolerance).is_empty());
    TouchesResult { maybe }
}
