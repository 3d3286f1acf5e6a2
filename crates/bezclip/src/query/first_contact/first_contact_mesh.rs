//! First contact of a swept sphere with a triangle mesh.
//!
//! Subdivision in s ([`super::sweep`]) with the triangles as parts: a
//! triangle is tested against the ball B(m, r + ρ) of a path piece by its
//! exact distance to m ([`closest_point_on_triangle`], the closed form of
//! the Voronoi regions of a triangle: face, three edges, three vertices),
//! so the test is sharp and no triangle is ever split.
//!
//! No hit: the clearance is the branch and bound minimum of the gap
//! (`sweep::min_gap_sweep`) with the same closed form.

use crate::math::{self, Vec3};
use crate::query::{Place, QueryError, QueryOptions, QueryStats};
use crate::shape::{Sphere, SweptSphere, TriangleMesh};

use super::sweep::{first_contact_sweep, min_gap_sweep, SweepTarget};
use super::FirstContactResult;

/// The point of triangle (a, b, c) nearest to p: the closed form by the
/// Voronoi regions of the vertices, the edges and the face (barycentric
/// coordinates from dot products; exact up to roundoff). A degenerate
/// triangle (collinear or coincident vertices) is handled by its edges:
/// an edge's region is taken only where its length is not zero.
pub fn closest_point_on_triangle(p: &Vec3, a: &Vec3, b: &Vec3, c: &Vec3) -> Vec3 {
    let ab = math::sub(b, a);
    let ac = math::sub(c, a);
    let ap = math::sub(p, a);
    let d1 = math::dot(&ab, &ap);
    let d2 = math::dot(&ac, &ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return *a;
    }
    let bp = math::sub(p, b);
    let d3 = math::dot(&ab, &bp);
    let d4 = math::dot(&ac, &bp);
    if d3 >= 0.0 && d4 <= d3 {
        return *b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 && d1 - d3 > 0.0 {
        return math::add_scaled(a, &ab, d1 / (d1 - d3));
    }
    let cp = math::sub(p, c);
    let d5 = math::dot(&ab, &cp);
    let d6 = math::dot(&ac, &cp);
    if d6 >= 0.0 && d5 <= d6 {
        return *c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 && d2 - d6 > 0.0 {
        return math::add_scaled(a, &ac, d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 && (d4 - d3) + (d5 - d6) > 0.0 {
        let bc = math::sub(c, b);
        return math::add_scaled(b, &bc, (d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let sum = va + vb + vc;
    if sum.is_nan() || sum <= 0.0 || !sum.is_finite() {
        // Degenerate (zero area): the nearest of the three edges.
        let edges = [(a, b), (b, c), (c, a)];
        return edges
            .iter()
            .map(|(u, v)| closest_point_on_segment(p, u, v))
            .min_by(|x, y| math::dist(x, p).total_cmp(&math::dist(y, p)))
            .expect("three edges");
    }
    let v = vb / sum;
    let w = vc / sum;
    math::add_scaled(&math::add_scaled(a, &ab, v), &ac, w)
}

fn closest_point_on_segment(p: &Vec3, a: &Vec3, b: &Vec3) -> Vec3 {
    let ab = math::sub(b, a);
    let l2 = math::dot(&ab, &ab);
    if l2 == 0.0 {
        return *a;
    }
    let t = (math::dot(&math::sub(p, a), &ab) / l2).clamp(0.0, 1.0);
    math::add_scaled(a, &ab, t)
}

/// A mesh as a sweep target; parts are triangle indices.
pub(crate) struct MeshTarget<'a> {
    /// The mesh.
    pub mesh: &'a TriangleMesh,
}

impl MeshTarget<'_> {
    fn nearest(&self, k: usize, x: &Vec3) -> Vec3 {
        let [i, j, l] = self.mesh.triangles[k];
        let v = &self.mesh.vertices;
        closest_point_on_triangle(x, &v[i], &v[j], &v[l])
    }
}

impl SweepTarget for MeshTarget<'_> {
    type Part = usize;

    /// The distance is a global minimum (exact to the tolerance).
    fn certified_distance(&self) -> bool {
        true
    }

    fn parts(&self) -> Vec<usize> {
        (0..self.mesh.triangles.len()).collect()
    }

    fn may_meet(&self, part: &usize, ball: &Sphere, tol: f64) -> bool {
        math::dist(&self.nearest(*part, &ball.center), &ball.center) <= ball.radius + tol
    }

    fn split(&self, _part: &usize) -> Option<Vec<usize>> {
        None
    }

    fn size(&self, _part: &usize) -> f64 {
        0.0
    }

    fn distance(
        &self,
        parts: &[usize],
        x: &Vec3,
        _opts: &QueryOptions,
        _stats: &mut QueryStats,
    ) -> Result<Option<(f64, Place)>, QueryError> {
        Ok(parts
            .iter()
            .map(|&k| {
                let y = self.nearest(k, x);
                (math::dist(&y, x), Place::at(y))
            })
            .min_by(|a, b| a.0.total_cmp(&b.0)))
    }
}

/// `first_contact` of a swept sphere with a triangle mesh.
///
/// # Errors
/// None in practice (the signature is the kernels' one).
pub fn first_contact_mesh(
    swept: &SweptSphere,
    mesh: &TriangleMesh,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<FirstContactResult, QueryError> {
    let target = MeshTarget { mesh };
    if let Some(c) = first_contact_sweep(&swept.path, swept.radius, &target, opts, stats)? {
        return Ok(FirstContactResult::hit(c));
    }
    let (gap, at) = min_gap_sweep(&swept.path, swept.radius, &target, None, opts, stats)?.ok_or_else(|| QueryError::Unsupported {
        op: "first_contact".into(),
        a: "swept_sphere".into(),
        b: "triangle_mesh without triangles".into(),
    })?;
    Ok(FirstContactResult::miss(gap.max(0.0), at))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn degenerate_triangles_give_the_nearest_point_of_their_edges() {
        // Two coincident vertices: the triangle is the segment (1,0,0)-(0,1,0).
        let (a, b, c) = ([1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        for p in [[0.5, 0.5, 2.0], [2.0, -1.0, 0.0], [0.0, 2.0, 1.0], [1.0, 0.0, 0.0]] {
            // Independent reference: the segment's closed form.
            let t = ((1.0 - p[0] + p[1]) / 2.0f64).clamp(0.0, 1.0);
            let want = [1.0 - t, t, 0.0];
            for got in [
                closest_point_on_triangle(&p, &a, &b, &c),
                closest_point_on_triangle(&p, &c, &a, &b),
                closest_point_on_triangle(&p, &b, &c, &a),
            ] {
                assert!(math::dist(&got, &want) < 1e-15, "{p:?}: {got:?} vs {want:?}");
            }
        }
        // All three vertices equal: the point itself.
        let q = closest_point_on_triangle(&[3.0, 1.0, 0.0], &a, &a, &a);
        assert_eq!(q, a);
    }
}
