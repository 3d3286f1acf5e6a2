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
//!
//! A cut wholly inside one triangle (the surface pierces its interior
//! without crossing an edge: a bump poking through a large triangle) has no
//! ends. It is found on the part of the patch the triangle's sphere clipped
//! ([`sphere_clipped_part`]: the parameter rectangle of the sub-patches of
//! a 2^[`CLIP_DEPTH`] grid that pass the sign test of equation 11, which
//! holds every point of the patch on the triangle), when a patch edge
//! crosses the triangle or the signed distance d to the plane may have a
//! critical point there (neither ∂d/∂u nor ∂d/∂v one-signed: a loop
//! encloses one, a touching is one), intersected with the
//! triangle's plane by the plane kernel's tracer
//! (`PlaneField` and [`trace_surface`]: vertices within the tolerance of both,
//! chords within the tolerance of the true curve). A curve of that trace
//! whose vertices all lie on the triangle (to the tolerance) is a cut of
//! the triangle, reported as it was traced: a closed loop, or an open curve
//! from patch edge to patch edge (joined with the neighbouring patches'
//! pieces like the segments); the ends found on it are its own. Isolated
//! touchings of the plane on the triangle are touchings of the mesh
//! (`points`, `tangent`) unless an end lies within the touching's merge
//! radius. Limit: a loop that comes within the tolerance of an edge from
//! inside is reported as the loop and the edge's touching is absorbed.

use crate::bernstein::bivariate::Bernstein2;
use crate::curve::RationalBezierCurve;
use crate::math::{self, Vec3};
use crate::query::distance::distance_surface_point::no_patches;
use crate::query::extrema::extrema_surface_plane::signed_numerator2;
use crate::query::intersection::intersection_curve_plane::intersection_curve_plane;
use crate::query::intersection::intersection_curve_surface::curve_patch_roots;
use crate::query::intersection::intersection_surface_plane::PlaneField;
use crate::query::surface_roots::patch_edges;
use crate::query::surface_tracing::{merge_radius_for, trace_surface, Prefilter};
use crate::query::touches::touches_surface_mesh::{patches_near_triangle, triangle_sphere};
use crate::query::touches::touches_surface_sphere::patch_may_touch_sphere;
use crate::query::{IntersectionCurve, Place, QueryError, QueryOptions, QueryStats, SurfaceIntersectResult};
use crate::shape::{Plane, Sphere, TriangleMesh};
use crate::surface::{RationalBezierSurface, Surface, SurfacePatch};

/// Depth of the grid of sub-patches tested against a triangle's bounding
/// sphere to bound the part of a patch under the triangle: 2³ = 8 cells a
/// side (at most 85 sign tests), enough to shrink the traced part to about
/// the triangle's size on a patch several times larger.
pub const CLIP_DEPTH: usize = 3;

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

/// The ends of triangle f's cut with one patch, and whether a patch edge
/// crosses the triangle.
fn cut_ends(v: &[Vec3; 3], patch: &SurfacePatch, opts: &QueryOptions, stats: &mut QueryStats) -> Result<(Vec<End>, bool), QueryError> {
    let tol = opts.tolerance;
    let mut ends = Vec::new();
    let mut patch_edge = false;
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
        for (curve, map) in patch_edges(bez) {
            for p in intersection_curve_plane(&curve, &plane, opts, stats)?.points {
                if in_triangle(&p.point, v, tol) {
                    patch_edge = true;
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
    Ok((out, patch_edge))
}

/// The parameter rectangle \[u0, u1, v0, v1\] of the sub-patches (of a
/// grid 2^[`CLIP_DEPTH`] a side) that may meet `sphere` within `tol` by the
/// sign test of equation 11, or `None` when none does. Every point of the
/// patch in the sphere lies in a cell that passes, so in the rectangle.
pub fn sphere_clipped_part(patch: &RationalBezierSurface, sphere: &Sphere, tol: f64) -> Option<[f64; 4]> {
    fn visit(patch: &RationalBezierSurface, sphere: &Sphere, tol: f64, cell: [f64; 4], depth: usize, out: &mut Option<[f64; 4]>) {
        let [u0, u1, v0, v1] = cell;
        if !patch_may_touch_sphere(&patch.restrict(u0, u1, v0, v1), sphere, tol) {
            return;
        }
        if depth == CLIP_DEPTH {
            let r = out.get_or_insert(cell);
            *r = [r[0].min(u0), r[1].max(u1), r[2].min(v0), r[3].max(v1)];
            return;
        }
        let (um, vm) = (0.5 * (u0 + u1), 0.5 * (v0 + v1));
        for c in [[u0, um, v0, vm], [um, u1, v0, vm], [u0, um, vm, v1], [um, u1, vm, v1]] {
            visit(patch, sphere, tol, c, depth + 1, out);
        }
    }
    let mut out = None;
    visit(patch, sphere, tol, [0.0, 1.0, 0.0, 1.0], 0, &mut out);
    out
}

/// The cuts of triangle `v` (bounding sphere `sphere`) with one patch that
/// cross none of its edges: curves of the triangle's plane on the patch
/// lying on the triangle, and touchings (module doc).
fn interior_cuts(
    v: &[Vec3; 3],
    patch: &SurfacePatch,
    sphere: &Sphere,
    patch_edge: bool,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<(Vec<IntersectionCurve>, Vec<End>, f64), QueryError> {
    let tol = opts.tolerance;
    let none = Ok((Vec::new(), Vec::new(), 0.0));
    let cross = math::cross(&math::sub(&v[1], &v[0]), &math::sub(&v[2], &v[0]));
    let nn = math::norm(&cross);
    if nn.is_nan() || nn <= 0.0 {
        return none;
    }
    let normal = math::scale(&cross, 1.0 / nn);
    // Without a patch edge crossing the triangle, a cut that crosses no
    // triangle edge is a closed loop or a touching inside the part: it
    // encloses (or is) a critical point of d. A Bernstein2 whose
    // coefficients are >= 0 and not all 0 is > 0 inside the square, so a
    // one-signed ∂d/∂u or ∂d/∂v proves there is none (on the whole patch
    // first, then on the part).
    let no_critical_point = |p: &RationalBezierSurface| {
        let (d, _) = signed_numerator2(p, &normal, &v[0]);
        let monotone = |g: Bernstein2| {
            let (lo, hi) = g.bounds();
            (lo >= 0.0 && hi > 0.0) || (hi <= 0.0 && lo < 0.0)
        };
        monotone(d.derivative_u()) || monotone(d.derivative_v())
    };
    if !patch_edge && no_critical_point(&patch.bezier) {
        return none;
    }
    let Some([u0, u1, v0, v1]) = sphere_clipped_part(&patch.bezier, sphere, tol) else {
        return none;
    };
    let part = patch.bezier.restrict(u0, u1, v0, v1);
    if !patch_edge && no_critical_point(&part) {
        return none;
    }
    let (lo, hi) = part.control_box();
    let merge = merge_radius_for(math::dist(&lo, &hi), tol);
    let [su0, sv0] = patch.to_surface_params(u0, v0);
    let [su1, sv1] = patch.to_surface_params(u1, v1);
    let sub = Surface::new(vec![SurfacePatch { bezier: part, u_range: [su0, su1], v_range: [sv0, sv1] }]);
    let make = |p: &RationalBezierSurface| {
        // All control points beyond tol on one side: no meeting.
        let (mut below, mut above) = (f64::INFINITY, f64::NEG_INFINITY);
        for q in p.control_points().iter().flatten() {
            let h = math::dot(&normal, &math::sub(q, &v[0]));
            below = below.min(h);
            above = above.max(h);
        }
        if below > tol || above < -tol {
            return Prefilter::Skip;
        }
        Prefilter::Trace(PlaneField::new(p, &normal, &v[0], tol))
    };
    let traced = trace_surface(&sub, make, tol, tol, stats)?;
    let loops: Vec<IntersectionCurve> = traced.curves.into_iter().filter(|c| c.xyz.iter().all(|p| in_triangle(p, v, tol))).collect();
    let touchings: Vec<End> = traced
        .points
        .iter()
        .filter(|p| in_triangle(&p.point, v, tol))
        .map(|p| End { uv: [p.param[0], p.param[1]], xyz: p.point })
        .collect();
    Ok((loops, touchings, merge))
}

/// Distance from x to the polyline `c` (closed or open).
fn polyline_gap(x: &Vec3, c: &IntersectionCurve) -> f64 {
    let k = c.xyz.len();
    let chords = if c.closed { k } else { k.saturating_sub(1).max(1) };
    (0..chords)
        .map(|i| {
            let (a, b) = (c.xyz[i], c.xyz[(i + 1) % k]);
            let ab = math::sub(&b, &a);
            let l2 = math::dot(&ab, &ab);
            let s = if l2 > 0.0 { (math::dot(&math::sub(x, &a), &ab) / l2).clamp(0.0, 1.0) } else { 0.0 };
            math::dist(x, &math::add_scaled(&a, &ab, s))
        })
        .fold(f64::INFINITY, f64::min)
}

/// Joins pieces (segments and open traced curves, two vertices or more)
/// sharing ends (within `join`) into polylines.
fn join_segments(mut segs: Vec<Vec<End>>, join: f64) -> Vec<IntersectionCurve> {
    let near = |a: &End, b: &End| math::dist(&a.xyz, &b.xyz) <= join;
    let mut curves = Vec::new();
    while let Some(first) = segs.pop() {
        let mut line: std::collections::VecDeque<End> = first.into_iter().collect();
        loop {
            let back = *line.back().expect("two ends");
            let Some(k) = segs.iter().position(|s| near(&s[0], &back) || near(&s[s.len() - 1], &back)) else {
                break;
            };
            let mut s = segs.swap_remove(k);
            if !near(&s[0], &back) {
                s.reverse();
            }
            line.extend(s.into_iter().skip(1));
        }
        loop {
            let front = *line.front().expect("two ends");
            let Some(k) = segs.iter().position(|s| near(&s[0], &front) || near(&s[s.len() - 1], &front)) else {
                break;
            };
            let mut s = segs.swap_remove(k);
            if near(&s[0], &front) {
                s.reverse();
            }
            s.pop();
            for e in s.into_iter().rev() {
                line.push_front(e);
            }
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
/// triangle crossing, joined into polylines, and the traced loops inside
/// one triangle) and `points` (isolated touchings). See the module doc.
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
    let join = 8.0 * tol;
    let mut segs: Vec<Vec<End>> = Vec::new();
    let mut lone: Vec<End> = Vec::new();
    let mut loops: Vec<IntersectionCurve> = Vec::new();
    for f in 0..mesh.triangles.len() {
        let v: [Vec3; 3] = mesh.triangles[f].map(|i| mesh.vertices[i]);
        let sphere = triangle_sphere(mesh, f);
        for k in patches_near_triangle(surface, mesh, f, tol) {
            let (mut ends, patch_edge) = cut_ends(&v, &surface.patches[k], opts, stats)?;
            let (inner, touchings, merge) = interior_cuts(&v, &surface.patches[k], &sphere, patch_edge, opts, stats)?;
            // Ends on a traced cut inside the triangle are the cut's.
            ends.retain(|e| !inner.iter().any(|c| polyline_gap(&e.xyz, c) <= join + tol));
            for t in touchings {
                if !ends.iter().any(|e| math::dist(&e.xyz, &t.xyz) <= merge) && !inner.iter().any(|c| polyline_gap(&t.xyz, c) <= merge) {
                    lone.push(t);
                }
            }
            for c in inner {
                if c.closed {
                    loops.push(c);
                } else {
                    segs.push(c.uv.iter().zip(&c.xyz).map(|(uv, xyz)| End { uv: *uv, xyz: *xyz }).collect());
                }
            }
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
                            [a, b] => segs.push(vec![*a, *b]),
                            [a] => lone.push(*a),
                            _ => unreachable!("chunks of two"),
                        }
                    }
                }
            }
        }
    }
    // A lone end on a segment's end is that segment's, not a touching.
    lone.retain(|e| !segs.iter().any(|s| [s[0], s[s.len() - 1]].iter().any(|x| math::dist(&x.xyz, &e.xyz) <= join)));
    let mut points: Vec<Place> = Vec::new();
    for e in lone {
        if !points.iter().any(|p| math::dist(&p.point, &e.xyz) <= join) {
            points.push(Place { param: smallvec::smallvec![e.uv[0], e.uv[1]], point: e.xyz, tangent: Some(true), ..Default::default() });
        }
    }
    points.sort_by(|a, b| a.param[0].total_cmp(&b.param[0]).then(a.param[1].total_cmp(&b.param[1])));
    let mut curves = join_segments(segs, join);
    curves.extend(loops);
    curves.sort_by(|a, b| a.uv[0][0].total_cmp(&b.uv[0][0]).then(a.uv[0][1].total_cmp(&b.uv[0][1])));
    Ok(SurfaceIntersectResult { intersects: !curves.is_empty() || !points.is_empty(), points, curves })
}
