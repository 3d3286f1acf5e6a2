//! Where a surface meets a triangle mesh, without tessellating the surface
//! (figure 6 of the paper: a hemisphere of triangles against a patch).
//!
//! For each triangle, the patches its bounding sphere may touch are found
//! by the sign test of equation 11 (through the surface's bounding volume
//! hierarchy, [`patches_near_triangle`]). Against each such patch, the ends
//! of the triangle's cut are the triangle's edges crossing the patch
//! ([`curve_patch_roots`], the edge as a degree-1 curve) and the patch's
//! edges crossing the triangle (each edge curve against the triangle's
//! plane, by the curve solver, kept where inside the triangle to the
//! tolerance). Two ends make one segment (a chord of the true cut); more
//! are ordered along their widest spread and paired; a lone end is an
//! isolated touching (`points`, `tangent`). Segments sharing ends (within
//! a few tolerances) are joined into polylines, `closed` where they close.
//! A cut wholly inside one triangle (touching none of its edges nor a patch
//! edge) is not seen.

use crate::curve::{Curve, RationalBezierCurve};
use crate::math::{self, Vec3};
use crate::query::distance::distance_surface_point::no_patches;
use crate::query::intersection::intersection_curve_plane::intersection_curve_plane;
use crate::query::intersection::intersection_curve_surface::curve_patch_roots;
use crate::query::touches::touches_surface_mesh::patches_near_triangle;
use crate::query::{IntersectionCurve, Place, QueryError, QueryOptions, QueryStats, SurfaceIntersectResult};
use crate::shape::{Plane, TriangleMesh};
use crate::surface::SurfacePatch;

/// Local (s, t) on a patch of an edge curve's parameter.
type EdgeMap = Box<dyn Fn(f64) -> (f64, f64)>;

/// An end of a cut: surface parameters and the point.
#[derive(Clone, Copy, Debug)]
struct End {
    uv: [f64; 2],
    xyz: Vec3,
}

/// Barycentric inside test of p (near the plane of abc) with slack `tol`
/// in model units.
fn in_triangle(p: &Vec3, v: &[Vec3; 3], tol: f64) -> bool {
    let n = math::cross(&math::sub(&v[1], &v[0]), &math::sub(&v[2], &v[0]));
    let nn = math::norm(&n);
    if nn.is_nan() || nn <= 0.0 {
        return false;
    }
    (0..3).all(|i| {
        let (a, b) = (v[i], v[(i + 1) % 3]);
        let e = math::sub(&b, &a);
        let el = math::norm(&e);
        // Signed distance of p from edge ab, inside positive.
        let d = math::dot(&math::cross(&e, &math::sub(p, &a)), &n) / (nn * el.max(f64::MIN_POSITIVE));
        d >= -tol
    })
}

/// The ends of triangle f's cut with one patch.
fn cut_ends(v: &[Vec3; 3], patch: &SurfacePatch, opts: &QueryOptions, stats: &mut QueryStats) -> Result<Vec<End>, QueryError> {
    let tol = opts.tolerance;
    let mut ends = Vec::new();
    let bez = &patch.bezier;
    for i in 0..3 {
        let edge = RationalBezierCurve::new(&[v[i], v[(i + 1) % 3]], None, 3);
        for r in curve_patch_roots(&edge, bez, tol, stats)? {
            ends.push(End { uv: patch.to_surface_params(r.uv[0], r.uv[1]), xyz: bez.eval(r.uv[0], r.uv[1]) });
        }
    }
    let normal = math::cross(&math::sub(&v[1], &v[0]), &math::sub(&v[2], &v[0]));
    if math::norm(&normal) > 0.0 {
        let plane = Plane { origin: v[0], normal };
        let edges: [(Curve, EdgeMap); 4] = [
            (Curve::from_bezier(bez.iso_u(0.0)), Box::new(|t| (0.0, t))),
            (Curve::from_bezier(bez.iso_u(1.0)), Box::new(|t| (1.0, t))),
            (Curve::from_bezier(bez.iso_v(0.0)), Box::new(|t| (t, 0.0))),
            (Curve::from_bezier(bez.iso_v(1.0)), Box::new(|t| (t, 1.0))),
        ];
        for (curve, map) in edges {
            for p in intersection_curve_plane(&curve, &plane, opts, stats)?.points {
                if in_triangle(&p.point, v, tol) {
                    let (s, t) = map(p.param[0]);
                    ends.push(End { uv: patch.to_surface_params(s, t), xyz: bez.eval(s, t) });
                }
            }
        }
    }
    let mut out: Vec<End> = Vec::with_capacity(ends.len());
    for e in ends {
        if !out.iter().any(|o| math::dist(&o.xyz, &e.xyz) <= 8.0 * tol) {
            out.push(e);
        }
    }
    Ok(out)
}

/// Joins segments sharing ends (within `join`) into polylines.
fn join_segments(mut segs: Vec<[End; 2]>, join: f64) -> Vec<IntersectionCurve> {
    let mut curves = Vec::new();
    while let Some(first) = segs.pop() {
        let mut line: std::collections::VecDeque<End> = first.into_iter().collect();
        loop {
            let back = *line.back().expect("two ends");
            let Some(k) = segs.iter().position(|s| math::dist(&s[0].xyz, &back.xyz) <= join || math::dist(&s[1].xyz, &back.xyz) <= join)
            else {
                break;
            };
            let s = segs.swap_remove(k);
            line.push_back(if math::dist(&s[0].xyz, &back.xyz) <= join { s[1] } else { s[0] });
        }
        loop {
            let front = *line.front().expect("two ends");
            let Some(k) = segs.iter().position(|s| math::dist(&s[0].xyz, &front.xyz) <= join || math::dist(&s[1].xyz, &front.xyz) <= join)
            else {
                break;
            };
            let s = segs.swap_remove(k);
            line.push_front(if math::dist(&s[0].xyz, &front.xyz) <= join { s[1] } else { s[0] });
        }
        let closed = line.len() > 3 && math::dist(&line[0].xyz, &line[line.len() - 1].xyz) <= join;
        if closed {
            line.pop_back();
        }
        curves.push(IntersectionCurve { uv: line.iter().map(|e| e.uv).collect(), xyz: line.iter().map(|e| e.xyz).collect(), closed });
    }
    curves.sort_by(|a, b| a.uv[0][0].total_cmp(&b.uv[0][0]).then(a.uv[0][1].total_cmp(&b.uv[0][1])));
    curves
}

/// `intersect` with a surface `a` and a mesh `b`: `curves` (a segment per
/// triangle crossing, joined into polylines) and `points` (isolated
/// touchings). See the module doc.
///
/// # Errors
/// The curve solvers' caps; a surface without patches.
pub fn intersection_surface_mesh(
    surface: &crate::surface::Surface,
    mesh: &TriangleMesh,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<SurfaceIntersectResult, QueryError> {
    if surface.patches.is_empty() {
        return Err(no_patches("intersect"));
    }
    let tol = opts.tolerance;
    let mut segs: Vec<[End; 2]> = Vec::new();
    let mut lone: Vec<End> = Vec::new();
    for f in 0..mesh.triangles.len() {
        let v: [Vec3; 3] = mesh.triangles[f].map(|i| mesh.vertices[i]);
        for k in patches_near_triangle(surface, mesh, f, tol) {
            let mut ends = cut_ends(&v, &surface.patches[k], opts, stats)?;
            match ends.len() {
                0 => {}
                1 => lone.push(ends[0]),
                _ => {
                    let (lo, hi) = math::bounding_box(&ends.iter().map(|e| e.xyz).collect::<Vec<_>>());
                    let d = math::sub(&hi, &lo);
                    let axis = (0..3).max_by(|&i, &j| d[i].total_cmp(&d[j])).expect("three axes");
                    ends.sort_by(|a, b| a.xyz[axis].total_cmp(&b.xyz[axis]));
                    for pair in ends.chunks(2) {
                        match pair {
                            [a, b] => segs.push([*a, *b]),
                            [a] => lone.push(*a),
                            _ => unreachable!("chunks of two"),
                        }
                    }
                }
            }
        }
    }
    let join = 8.0 * tol;
    // A lone end on a segment's end is that segment's, not a touching.
    lone.retain(|e| !segs.iter().any(|s| s.iter().any(|x| math::dist(&x.xyz, &e.xyz) <= join)));
    let mut points: Vec<Place> = Vec::new();
    for e in lone {
        if !points.iter().any(|p| math::dist(&p.point, &e.xyz) <= join) {
            points.push(Place { param: smallvec::smallvec![e.uv[0], e.uv[1]], point: e.xyz, tangent: Some(true), ..Default::default() });
        }
    }
    points.sort_by(|a, b| a.param[0].total_cmp(&b.param[0]).then(a.param[1].total_cmp(&b.param[1])));
    let curves = join_segments(segs, join);
    Ok(SurfaceIntersectResult { intersects: !curves.is_empty() || !points.is_empty(), points, curves })
}
