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
//! units of the edge lengths); hits on a shared edge or vertex are one hit.
//!
//! A ray *in the plane* of a triangle meets it along a segment (or not at
//! all), and Möller–Trumbore divides by det ≈ 0 there. With n̂ the unit
//! normal and L the longest edge, the ray counts as coplanar when its height
//! above the plane changes by at most the tolerance across the triangle,
//! |n̂·D|·L <= tol (a tolerance relative to the triangle's size, as the
//! barycentric slack is). Then the points of the ray within the tolerance of
//! the triangle are the interval of t where every linear constraint
//!
//! ```text
//! m̂ᵢ·(O + tD - Pᵢ) >= -tol  (i = 1, 2, 3),    |n̂·(O + tD - A)| <= tol
//! ```
//!
//! holds (m̂ᵢ the in-plane unit normal of edge i pointing inside, Pᵢ its
//! start): a Liang–Barsky clip of t ∈ \[0, ∞) by five half-lines. A
//! non-empty interval \[t_in, t_out\] is one touching hit at t_in (the
//! ray enters the triangle there: on an edge, at a vertex, or at its origin
//! when that lies on the triangle), `tangent: true`; a ray along an edge
//! within the tolerance grazes it; a ray in the plane that passes the
//! triangle by more than the tolerance misses. In all-hits mode the
//! coplanar stretch is reported once: hits inside it (its exit, where a
//! neighbouring triangle of the same plane is entered) are the same
//! contact and are dropped. A degenerate triangle (|e₁ × e₂| <=
//! 4ε·|e₁||e₂|, no plane) is skipped. Reference: T. Möller, B. Trumbore,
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
        // Coplanar stretches [t_in, t_out] (module doc).
        let mut stretches: Vec<(f64, f64)> = Vec::new();
        let _ = self.bvh.traverse(&ray.origin, &inv, tol, f64::INFINITY, |k, limit| -> Result<f64, ()> {
            let mut limit = limit;
            if let Some((h, t_out)) = triangle_hit(ray, &self.tris[k], k, tol) {
                if h.distance >= -tol {
                    if !all {
                        limit = limit.min(h.distance + 2.0 * MERGE_TOLERANCES * tol);
                    }
                    if let Some(t_out) = t_out {
                        stretches.push((h.distance, t_out));
                    }
                    hits.push(h);
                }
            }
            Ok(limit)
        });
        // Chain overlapping stretches, then drop the hits strictly inside
        // one (beyond its entry): the ray is on the mesh all along it.
        stretches.sort_by(|a, b| a.0.total_cmp(&b.0));
        let merge = MERGE_TOLERANCES * tol;
        let mut chained: Vec<(f64, f64)> = Vec::with_capacity(stretches.len());
        for (a, b) in stretches {
            match chained.last_mut() {
                Some(last) if a <= last.1 + merge => last.1 = last.1.max(b),
                _ => chained.push((a, b)),
            }
        }
        hits.retain(|h| !chained.iter().any(|&(a, b)| h.distance > a + merge && h.distance <= b + merge));
        let mut hits = finish_hits(hits, tol);
        if !all {
            hits.truncate(1);
        }
        hits
    }
}

/// Möller–Trumbore on one triangle (module doc); `param` is empty, the
/// place's `kind` unused; the triangle's index is not reported. A coplanar
/// ray's hit comes with the end of its stretch on the triangle.
fn triangle_hit(ray: &UnitRay, tri: &[Vec3; 3], _index: usize, tol: f64) -> Option<(RayHit, Option<f64>)> {
    let e1 = math::sub(&tri[1], &tri[0]);
    let e2 = math::sub(&tri[2], &tri[0]);
    let (l1, l2) = (math::norm(&e1), math::norm(&e2));
    let cross = math::cross(&e1, &e2);
    let area2 = math::norm(&cross);
    if area2.is_nan() || area2 <= 4.0 * f64::EPSILON * l1 * l2 {
        return None;
    }
    let n = math::scale(&cross, 1.0 / area2);
    let longest = l1.max(l2).max(math::dist(&tri[1], &tri[2]));
    if math::dot(&n, &ray.direction).abs() * longest <= tol {
        return coplanar_hit(ray, tri, &n, tol).map(|(h, t_out)| (h, Some(t_out)));
    }
    let p = math::cross(&ray.direction, &e2);
    let det = math::dot(&e1, &p);
    if det == 0.0 {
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
    let point = ray.at(t);
    let mut at = Place::at(point);
    at.tangent = Some(false);
    Some((RayHit { distance: t, at, normal: n }, None))
}

/// A ray (nearly) in the plane of the triangle, unit normal `n`: the
/// Liang–Barsky clip of the module doc. The hit at the entry (a touching)
/// and the exit distance.
fn coplanar_hit(ray: &UnitRay, tri: &[Vec3; 3], n: &Vec3, tol: f64) -> Option<(RayHit, f64)> {
    // t in `range` with a + b·t >= -slack.
    fn clip(range: &mut (f64, f64), a: f64, b: f64, slack: f64) -> bool {
        if b > 0.0 {
            range.0 = range.0.max((-slack - a) / b);
        } else if b < 0.0 {
            range.1 = range.1.min((-slack - a) / b);
        } else if a < -slack {
            return false;
        }
        range.0 <= range.1
    }
    let h = math::dot(n, &math::sub(&ray.origin, &tri[0]));
    let dn = math::dot(n, &ray.direction);
    // The edge margins m̂ᵢ·(O + tD - Pᵢ) = a + b·t (inside positive).
    let edges: [(f64, f64); 3] = std::array::from_fn(|i| {
        let (p, q) = (tri[i], tri[(i + 1) % 3]);
        // In-plane inward normal of edge pq (the triangle winds about n).
        let m = math::normalize(&math::cross(n, &math::sub(&q, &p)));
        (math::dot(&m, &math::sub(&ray.origin, &p)), math::dot(&m, &ray.direction))
    });
    // Within the tolerance of the triangle: the stretch.
    let mut near = (0.0f64, f64::INFINITY);
    if !clip(&mut near, h, dn, tol) || !clip(&mut near, -h, -dn, tol) || !edges.iter().all(|&(a, b)| clip(&mut near, a, b, tol)) {
        return None;
    }
    // Where the ray enters the triangle itself, when it does (the slack
    // would move a shallow entry by tol / sin of the angle).
    let mut on = near;
    let t_in = if edges.iter().all(|&(a, b)| clip(&mut on, a, b, 0.0)) {
        on.0
    } else {
        // Grazing within the tolerance: the first place of the stretch
        // nearest the triangle, the largest smallest margin (a concave
        // piecewise linear function: at an end or where two margins cross).
        let margin = |t: f64| edges.iter().map(|&(a, b)| a + b * t).fold(f64::INFINITY, f64::min);
        let mut cands = vec![near.0, near.1];
        for i in 0..3 {
            for j in i + 1..3 {
                let (ai, bi) = edges[i];
                let (aj, bj) = edges[j];
                let t = (aj - ai) / (bi - bj);
                if t.is_finite() && t > near.0 && t < near.1 {
                    cands.push(t);
                }
            }
        }
        cands.retain(|t| t.is_finite());
        let best = cands.iter().map(|&t| margin(t)).fold(f64::NEG_INFINITY, f64::max);
        cands.into_iter().filter(|&t| margin(t) >= best - 1e-3 * tol).fold(f64::INFINITY, f64::min)
    };
    let mut at = Place::at(ray.at(t_in));
    at.tangent = Some(true);
    Some((RayHit { distance: t_in, at, normal: *n }, near.1))
}
