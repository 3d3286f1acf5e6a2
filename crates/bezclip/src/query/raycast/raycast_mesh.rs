//! A ray against a triangle mesh: Möller–Trumbore per triangle, triangles
//! found through a BVH of their boxes.
//!
//! For a triangle (A, B, C) with edges e₁ = B - A, e₂ = C - A, Cramer's rule
//! on O + tD = A + b₁e₁ + b₂e₂ gives, with p = D × e₂, det = e₁·p,
//! s = O - A, q = s × e₁:
//!
//! ```text
//! b₁ = s·p / det,   b₂ = D·q / det,   t = e₂·q / det,
//! ```
//!
//! a hit when b₁ >= 0, b₂ >= 0, b₁ + b₂ <= 1 (each to the tolerance, in
//! units of the edge lengths). A ray in the plane of a triangle
//! (|det| <= ε·|e₁||e₂|) meets it along a segment and is skipped; hits on a
//! shared edge or vertex are one hit. Reference: T. Möller, B. Trumbore,
//! "Fast, minimum storage ray-triangle intersection", J. Graphics Tools 2(1),
//! 1997, doi:10.1080/10867651.1997.10487468.

use super::bvh::Bvh;
use super::{finish_hits, inverse_direction, RayHit, UnitRay, MERGE_TOLERANCES};
use crate::math::{self, Vec3};
use crate::query::{Place, QueryOptions};
use crate::shape::TriangleMesh;

/// A mesh ready for many rays.
#[derive(Clone, Debug)]
pub struct PreparedMesh {
    tris: Vec<[Vec3; 3]>,
    bvh: Bvh,
}

impl PreparedMesh {
    /// Copies the triangles and builds the hierarchy.
    pub fn new(mesh: &TriangleMesh) -> Self {
        let tris: Vec<[Vec3; 3]> = mesh.triangles.iter().map(|t| [mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]]).collect();
        let boxes: Vec<(Vec3, Vec3)> = tris.iter().map(|t| math::bounding_box(t)).collect();
        Self { bvh: Bvh::new(&boxes), tris }
    }

    /// Every hit (`all`) or the first, sorted by distance, each once.
    pub fn hits(&self, ray: &UnitRay, all: bool, opts: &QueryOptions) -> Vec<RayHit> {
        let tol = opts.tolerance;
        let inv = inverse_direction(&ray.direction);
        let mut hits = Vec::new();
        let _ = self.bvh.traverse(&ray.origin, &inv, tol, f64::INFINITY, |k, limit| -> Result<f64, ()> {
            let mut limit = limit;
            if let Some(h) = triangle_hit(ray, &self.tris[k], k, tol) {
                if h.distance >= -tol {
                    if !all {
                        limit = limit.min(h.distance + 2.0 * MERGE_TOLERANCES * tol);
                    }
                    hits.push(h);
                }
            }
            Ok(limit)
        });
        let mut hits = finish_hits(hits, tol);
        if !all {
            hits.truncate(1);
        }
        hits
    }
}

/// Möller–Trumbore on one triangle (module doc); `param` is empty, the
/// place's `kind` unused; the triangle's index is not reported.
fn triangle_hit(ray: &UnitRay, tri: &[Vec3; 3], _index: usize, tol: f64) -> Option<RayHit> {
    let e1 = math::sub(&tri[1], &tri[0]);
    let e2 = math::sub(&tri[2], &tri[0]);
    let p = math::cross(&ray.direction, &e2);
    let det = math::dot(&e1, &p);
    let (l1, l2) = (math::norm(&e1), math::norm(&e2));
    if det.abs() <= 4.0 * f64::EPSILON * l1 * l2 {
        return None;
    }
    let inv = 1.0 / det;
    let s = math::sub(&ray.origin, &tri[0]);
    let b1 = math::dot(&s, &p) * inv;
    let q = math::cross(&s, &e1);
    let b2 = math::dot(&ray.direction, &q) * inv;
    // Barycentric slack: tol in units of the longer edge.
    let slack = tol / l1.max(l2);
    if b1 < -slack || b2 < -slack || b1 + b2 > 1.0 + slack {
        return None;
    }
    let t = math::dot(&e2, &q) * inv;
    let n = math::normalize(&math::cross(&e1, &e2));
    let point = ray.at(t);
    let mut at = Place::at(point);
    at.tangent = Some(false);
    Some(RayHit { distance: t, at, normal: n })
}
