//! NURBS surfaces split into rational Bézier patches by knot insertion.
//!
//! # Method
//!
//! A NURBS surface of degrees (p, q) with control net P_ij, weights w_ij
//! (i = 0..nu runs with u, j = 0..nv with v) and knot vectors U (nu + p + 1
//! knots) and V (nv + q + 1 knots) is the projection of the tensor-product
//! polynomial B-spline with homogeneous control points (w_ij·P_ij, w_ij). On
//! every pair of non-empty knot spans \[U_a, U_{a+1}\] × \[V_b, V_{b+1}\] of the
//! domain \[U_p, U_nu\] × \[V_q, V_nv\] that B-spline is one polynomial of
//! degree (p, q), and its tensor Bernstein coefficients are what knot
//! insertion gives when all four span ends are raised to full multiplicity.
//! Knot insertion acts on one parameter at a time and is linear in the
//! control points, so the conversion is done in two passes of the curve
//! algorithm (Boehm's, as in [`crate::curve::nurbs`]):
//!
//! 1. every row i (fixed i, a B-spline curve in v with homogeneous 4-vector
//!    points) is split into the q + 1 Bézier points of each non-empty v span;
//! 2. for each v span, the nu rows of q + 1 homogeneous points are taken as
//!    the control points (vectors of length 4(q + 1)) of one B-spline curve
//!    in u, which is split the same way: that is every column converted in u
//!    at once, with the same arithmetic per column.
//!
//! Each span is converted on its own from the degree + 1 control points and
//! 2·degree knots acting on it, so knot vectors need not be clamped (a partial
//! end multiplicity is raised like an interior knot) and repeated interior
//! knots only mean fewer insertions (none at multiplicity = degree, where the
//! patch net is a sub-net of the NURBS net). Every insertion step is a convex
//! combination of neighbouring homogeneous points, so the conversion is
//! numerically stable; it never divides by a weight.
//!
//! The curve module's insertion helper is private and works on 4-vectors, so
//! `span_bezier` restates the same Boehm steps here, in place, for control
//! points that are vectors of any length (it is the only duplicated insertion
//! math; the two could share one crate-level helper).
//!
//! Patches come out u-major: the patch of u span a and v span b (counting
//! non-empty spans only, in increasing order) is `patches[a * sv + b]`, sv the
//! number of non-empty v spans. Each keeps its span knots as `u_range` /
//! `v_range`, so local (s, t) ∈ \[0, 1\]² maps back to
//! (U_a + s·(U_{a+1} - U_a), V_b + t·(V_{b+1} - V_b)), and the ranges tile the
//! domain exactly (shared ends are the same knot values).
//!
//! # Cost
//!
//! At most 2(d - 1) insertions per span of degree d, each d blends. Pass 1
//! costs O(nu·sv·q²) 4-vector blends, pass 2 O(su·sv·p²·(q + 1)) (su, sv the
//! non-empty span counts): O(p²q) work per patch, done once when a shape is
//! built. Memory is the patches plus one strip of nu·(q + 1) points per v span.
//!
//! # Assumptions
//!
//! Inputs are trusted (checked at the document edge): each knot vector passes
//! [`crate::curve::nurbs::validate_nurbs_curve`] for its degree and point
//! count, the net is rectangular (nu × nv) with finite coordinates, and the
//! weights (when given, nu × nv) are finite and positive. When all weights are
//! equal (or absent) the surface is polynomial: the conversion then runs on
//! the plain points and every patch is a polynomial patch (constant weight,
//! see [`RationalBezierSurface::is_polynomial`]); so is any patch of a
//! rational surface whose Bézier weights come out all equal.

use super::{RationalBezierSurface, Surface, SurfacePatch};
use crate::bernstein::bivariate::Bernstein2;
use crate::math::Vec3;

/// dst ← keep·dst + take·other, component-wise.
fn mix(dst: &mut [f64], other: &[f64], keep: f64, take: f64) {
    for (d, o) in dst.iter_mut().zip(other) {
        *d = keep * *d + take * o;
    }
}

/// The degree + 1 Bézier control points of the non-empty span
/// \[knots\[k\], knots\[k + 1\]\] (degree ≤ k < n) of a B-spline of degree `p`
/// whose control points are `dim`-vectors stored one after another in
/// `points` (n·dim values). Returns (p + 1)·dim values.
///
/// Boehm's insertion on the local B-spline: the p + 1 points q_0..q_p acting
/// on the span and its 2p knots t_0..t_{2p-1} (t_{p-1} = a < t_p = b). In
/// blossom terms q_i = f(t_i, …, t_{i+p-1}); inserting a replaces, in every
/// q_i (i < p), the knot t_i by a, and inserting b replaces t_{i+p-1} by b in
/// every q_i (i > 0). After raising both ends to multiplicity p,
/// q_i = f(a^{p-i}, b^i), the Bézier points of the span. Steps whose blend
/// factor would be exactly 0 or 1 (knots already at a or b) are skipped, so a
/// span with both ends at full multiplicity returns its points unchanged.
fn span_bezier(p: usize, knots: &[f64], points: &[f64], dim: usize, k: usize) -> Vec<f64> {
    let mut t: Vec<f64> = knots[k + 1 - p..=k + p].to_vec();
    let mut q: Vec<f64> = points[(k - p) * dim..(k + 1) * dim].to_vec();
    let (a, b) = (t[p - 1], t[p]);
    // Left end: t[p - m..p] = a; one insertion blends q_i with q_{i+1} for
    // i < p - m (increasing i reads q_{i+1} before it changes) and shifts the
    // left knots down, a entering at p - 1.
    let mult_a = t[..p].iter().rev().take_while(|&&x| x == a).count();
    for m in mult_a..p {
        for i in 0..p - m {
            let alpha = (a - t[i]) / (t[i + p] - t[i]);
            let (lo, hi) = q.split_at_mut((i + 1) * dim);
            mix(&mut lo[i * dim..], &hi[..dim], 1.0 - alpha, alpha);
        }
        t[..p].rotate_left(1);
        t[p - 1] = a;
    }
    // Right end, mirrored: t[p..p + m] = b; blends q_i with q_{i-1} for
    // i > m (decreasing i), b entering at p.
    let mult_b = t[p..].iter().take_while(|&&x| x == b).count();
    for m in mult_b..p {
        for i in (m + 1..=p).rev() {
            let alpha = (b - t[i - 1]) / (t[i + p - 1] - t[i - 1]);
            let (lo, hi) = q.split_at_mut(i * dim);
            mix(&mut hi[..dim], &lo[(i - 1) * dim..], alpha, 1.0 - alpha);
        }
        t[p..].rotate_right(1);
        t[p] = b;
    }
    q
}

/// Indices k of the non-empty spans \[knots\[k\], knots\[k + 1\]\] of the domain
/// \[knots\[p\], knots\[n\]\], in increasing order.
fn spans(p: usize, knots: &[f64], n: usize) -> Vec<usize> {
    (p..n).filter(|&k| knots[k] < knots[k + 1]).collect()
}

/// The patch of (p + 1) × (q + 1) coefficients `c` (row-major, `dim` values
/// each: (X, Y, Z) for a polynomial surface, (wX, wY, wZ, w) otherwise).
fn make_patch(p: usize, q: usize, dim: usize, c: &[f64], u_range: [f64; 2], v_range: [f64; 2]) -> SurfacePatch {
    let at = |i: usize, j: usize| &c[(i * (q + 1) + j) * dim..(i * (q + 1) + j + 1) * dim];
    let net = |scale: f64| -> Vec<Vec<Vec3>> {
        (0..=p).map(|i| (0..=q).map(|j| std::array::from_fn(|x| at(i, j)[x] / scale)).collect()).collect()
    };
    let bezier = if dim == 3 {
        RationalBezierSurface::new(&net(1.0), None)
    } else if c.chunks_exact(4).all(|h| h[3] == c[3]) {
        RationalBezierSurface::new(&net(c[3]), None)
    } else {
        let coord = |x: usize| Bernstein2::new(p, q, c.chunks_exact(4).map(|h| h[x]).collect());
        RationalBezierSurface::from_homogeneous([coord(0), coord(1), coord(2)], coord(3))
    };
    SurfacePatch { bezier, u_range, v_range }
}

/// The Bézier patches of a NURBS surface, each mapped back to its knot spans.
///
/// `control_points[i][j]` (nu × nv, i runs with u) with knot vectors of
/// nu + degree_u + 1 and nv + degree_v + 1 knots and optional positive
/// weights `[i][j]`. One patch of degree (degree_u, degree_v) per pair of
/// non-empty spans of the domain \[knots_u\[degree_u\], knots_u\[nu\]\] ×
/// \[knots_v\[degree_v\], knots_v\[nv\]\], u-major, with `u_range` / `v_range` the
/// span knots (see the module documentation for the method, order and
/// assumptions). Inputs are trusted.
pub fn nurbs_surface_to_patches(
    degree_u: usize,
    degree_v: usize,
    knots_u: &[f64],
    knots_v: &[f64],
    control_points: &[Vec<Vec3>],
    weights: Option<&[Vec<f64>]>,
) -> Surface {
    let (p, q) = (degree_u, degree_v);
    let (nu, nv) = (control_points.len(), control_points[0].len());
    let rational = weights.is_some_and(|w| w.iter().flatten().any(|&x| x != w[0][0]));
    let dim = if rational { 4 } else { 3 };
    let (spans_u, spans_v) = (spans(p, knots_u, nu), spans(q, knots_v, nv));
    // Pass 1, rows in v: strips[b] holds, for each row i, the q + 1 Bézier
    // points of v span b (so a strip is nu points of (q + 1)·dim values).
    let strip_point = (q + 1) * dim;
    let mut strips: Vec<Vec<f64>> = vec![Vec::with_capacity(nu * strip_point); spans_v.len()];
    let mut row = Vec::with_capacity(nv * dim);
    for (i, points) in control_points.iter().enumerate() {
        row.clear();
        for (j, pt) in points.iter().enumerate() {
            if rational {
                let w = weights.unwrap()[i][j];
                row.extend_from_slice(&[w * pt[0], w * pt[1], w * pt[2], w]);
            } else {
                row.extend_from_slice(pt);
            }
        }
        for (strip, &k) in strips.iter_mut().zip(&spans_v) {
            strip.extend(span_bezier(q, knots_v, &row, dim, k));
        }
    }
    // Pass 2, columns in u: each strip is a B-spline curve in u.
    let mut patches: Vec<Option<SurfacePatch>> = vec![None; spans_u.len() * spans_v.len()];
    for (b, (strip, &kv)) in strips.iter().zip(&spans_v).enumerate() {
        for (a, &ku) in spans_u.iter().enumerate() {
            let c = span_bezier(p, knots_u, strip, strip_point, ku);
            let (u_range, v_range) = ([knots_u[ku], knots_u[ku + 1]], [knots_v[kv], knots_v[kv + 1]]);
            patches[a * spans_v.len() + b] = Some(make_patch(p, q, dim, &c, u_range, v_range));
        }
    }
    Surface::new(patches.into_iter().flatten().collect())
}

/// The non-empty domain span \[knots\[k\], knots\[k + 1\]\] holding t: the last
/// one starting at or before t (so the first for t before the domain).
fn span_of(p: usize, knots: &[f64], n: usize, t: f64) -> usize {
    let s = spans(p, knots, n);
    s.iter().rev().copied().find(|&k| knots[k] <= t).unwrap_or(s[0])
}

/// de Boor's algorithm on the p + 1 homogeneous points `d` acting on span k.
fn de_boor(p: usize, knots: &[f64], k: usize, d: &mut [[f64; 4]], t: f64) -> [f64; 4] {
    for r in 1..=p {
        for j in (r..=p).rev() {
            let i = k - p + j;
            let alpha = (t - knots[i]) / (knots[i + p + 1 - r] - knots[i]);
            d[j] = std::array::from_fn(|x| (1.0 - alpha) * d[j - 1][x] + alpha * d[j][x]);
        }
    }
    d[p]
}

/// S(u, v) of a NURBS surface by tensor de Boor evaluation on the homogeneous
/// control points (de Boor in v on the degree_u + 1 rows acting at u, then in
/// u), independently of [`nurbs_surface_to_patches`]: the reference the patch
/// decomposition is tested against.
///
/// (u, v) is expected in the domain; outside it the polynomial of the
/// nearest end span is extrapolated. Same inputs as
/// [`nurbs_surface_to_patches`], trusted.
#[allow(clippy::too_many_arguments)]
pub fn nurbs_surface_point(
    degree_u: usize,
    degree_v: usize,
    knots_u: &[f64],
    knots_v: &[f64],
    control_points: &[Vec<Vec3>],
    weights: Option<&[Vec<f64>]>,
    u: f64,
    v: f64,
) -> Vec3 {
    let (p, q) = (degree_u, degree_v);
    let (nu, nv) = (control_points.len(), control_points[0].len());
    let (ku, kv) = (span_of(p, knots_u, nu, u), span_of(q, knots_v, nv, v));
    let mut col: Vec<[f64; 4]> = (ku - p..=ku)
        .map(|i| {
            let mut row: Vec<[f64; 4]> = (kv - q..=kv)
                .map(|j| {
                    let (c, w) = (control_points[i][j], weights.map_or(1.0, |w| w[i][j]));
                    [w * c[0], w * c[1], w * c[2], w]
                })
                .collect();
            de_boor(q, knots_v, kv, &mut row, v)
        })
        .collect();
    let h = de_boor(p, knots_u, ku, &mut col, u);
    [h[0] / h[3], h[1] / h[3], h[2] / h[3]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn span_bezier_of_a_uniform_quadratic_is_the_midpoint_net() {
        // Scalar points 0, 4, 0 on knots 0..6: span [2, 3] has Bézier points
        // 2, 4, 2 (edge midpoints and the middle point).
        let c = span_bezier(2, &[0.0, 1.0, 2.0, 3.0, 4.0, 5.0], &[0.0, 4.0, 0.0], 1, 2);
        assert_eq!(c, vec![2.0, 4.0, 2.0]);
    }

    #[test]
    fn span_bezier_matches_the_curve_module() {
        // Degree 3, unclamped, a double interior knot: same Bézier points as
        // the curve conversion (which works on 4-vectors).
        let knots = [-1.0, -0.5, 0.0, 0.0, 1.0, 1.5, 3.0, 3.5, 4.0, 5.0, 6.0];
        let pts: Vec<Vec3> = (0..7).map(|i| [i as f64, ((i * i) % 5) as f64, (3 - i) as f64]).collect();
        let w = [1.0, 2.0, 0.5, 1.0, 3.0, 0.25, 1.5];
        let flat: Vec<f64> = pts.iter().zip(&w).flat_map(|(p, &w)| [w * p[0], w * p[1], w * p[2], w]).collect();
        let pieces = crate::curve::nurbs::nurbs_to_bezier_pieces(3, &knots, &pts, Some(&w), 3);
        let ks = spans(3, &knots, 7);
        assert_eq!(ks.len(), pieces.len());
        for (&k, piece) in ks.iter().zip(&pieces) {
            assert_eq!((knots[k], knots[k + 1]), (piece.t0, piece.t1));
            let c = span_bezier(3, &knots, &flat, 4, k);
            for (h, want) in c.chunks_exact(4).zip(piece.bezier.control_points()) {
                for x in 0..3 {
                    assert!((h[x] / h[3] - want[x]).abs() < 1e-13);
                }
            }
        }
    }
}
