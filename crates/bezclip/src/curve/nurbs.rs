//! NURBS curves split into rational Bézier pieces by knot insertion.
//!
//! # Method
//!
//! A NURBS curve of degree p with control points P_i, weights w_i and knots
//! u_0 ≤ … ≤ u_{n+p} (n control points) is the projection of the polynomial
//! B-spline with homogeneous control points (w_i·P_i, w_i). On every
//! non-empty knot span \[u_k, u_{k+1}\] of the domain \[u_p, u_n\] that B-spline
//! is one polynomial of degree p, and its Bernstein coefficients on the span
//! are what knot insertion gives when both span ends are raised to full
//! multiplicity p (Boehm's algorithm): the p + 1 homogeneous points between
//! the two p-fold knots are the homogeneous Bézier control points of the
//! span. Each span is converted on its own from the p + 1 homogeneous
//! control points and 2p knots that act on it (u_{k-p+1} … u_{k+p}), so a
//! knot vector need not be clamped: a partial multiplicity at a domain end is
//! raised to p like any interior knot, and the control points and knots
//! outside the domain only enter through that insertion. Each piece keeps the
//! span's knots as its parameter range, so local s ∈ \[0, 1\] maps back to
//! t = u_k + s·(u_{k+1} - u_k).
//!
//! Every insertion step is a convex combination (α ∈ \[0, 1\]) of
//! neighbouring homogeneous points, so the conversion is numerically stable;
//! it does not divide by a weight until a piece's weights are known.
//!
//! # Cost
//!
//! At most 2(p - 1) insertions per span, each p blends of 4-vectors: O(p²)
//! work per span and O(n·p²) for the curve, done once when a shape is built.
//!
//! # Assumptions
//!
//! Inputs are trusted here: knots pass [`validate_nurbs_curve`], there are
//! n control points with finite coordinates, and weights (when given, one per
//! point) are finite and positive, as checked at the document edge. When all
//! weights are equal (or absent) the curve is polynomial: the conversion then
//! runs on the plain points and every piece is a polynomial Bézier curve
//! (constant weight), which keeps query polynomials at their lower degree.

use super::{CurvePiece, RationalBezierCurve};
use crate::bernstein::Bernstein;
use crate::math::Vec3;

/// A homogeneous point (w·x, w·y, w·z, w).
type Homogeneous = [f64; 4];

/// (1 - α)·a + α·b, exact at α = 0 and α = 1.
fn blend(a: &Homogeneous, b: &Homogeneous, alpha: f64) -> Homogeneous {
    let beta = 1.0 - alpha;
    [beta * a[0] + alpha * b[0], beta * a[1] + alpha * b[1], beta * a[2] + alpha * b[2], beta * a[3] + alpha * b[3]]
}

/// The homogeneous control points, and whether the curve is rational: when
/// all weights are equal (or absent) the curve is polynomial and the points
/// carry weight 1.
fn homogeneous_points(control_points: &[Vec3], weights: Option<&[f64]>) -> (Vec<Homogeneous>, bool) {
    let rational = match weights {
        None => false,
        Some(w) => w.iter().any(|&x| x != w[0]),
    };
    let pts = control_points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            if rational {
                let w = weights.unwrap()[i];
                [w * p[0], w * p[1], w * p[2], w]
            } else {
                [p[0], p[1], p[2], 1.0]
            }
        })
        .collect();
    (pts, rational)
}

/// Inserts knot `u` once into the local B-spline (`knots`, `points`) of
/// degree `p`, where `knots[m] ≤ u ≤ knots[m + 1]` and `knots[m] < knots[m + 1]`
/// (Boehm). The new knot goes to index m + 1.
fn insert_knot(p: usize, knots: &mut Vec<f64>, points: &mut Vec<Homogeneous>, m: usize, u: f64) {
    let mut out = Vec::with_capacity(points.len() + 1);
    out.extend_from_slice(&points[..=m - p]);
    for j in m - p + 1..=m {
        let alpha = (u - knots[j]) / (knots[j + p] - knots[j]);
        out.push(blend(&points[j - 1], &points[j], alpha));
    }
    out.extend_from_slice(&points[m..]);
    *points = out;
    knots.insert(m + 1, u);
}

/// The p + 1 homogeneous Bézier control points of the non-empty span
/// \[knots\[k\], knots\[k + 1\]\], p ≤ k < n.
fn span_bezier(p: usize, knots: &[f64], points: &[Homogeneous], k: usize) -> Vec<Homogeneous> {
    let (a, b) = (knots[k], knots[k + 1]);
    // The local B-spline: the p + 1 points acting on the span and their 2p + 2
    // knots (the outermost two do not affect the span; they keep the indexing
    // of a full knot vector).
    let mut t: Vec<f64> = knots[k - p..=k + p + 1].to_vec();
    let mut q: Vec<Homogeneous> = points[k - p..=k].to_vec();
    let mut m = p; // t[m] = a < t[m + 1] = b throughout
    let mult_a = (1..=p).rev().take_while(|&i| t[i] == a).count();
    for _ in mult_a..p {
        insert_knot(p, &mut t, &mut q, m, a);
        m += 1;
    }
    let mult_b = (m + 1..=m + p).take_while(|&i| t[i] == b).count();
    for _ in mult_b..p {
        insert_knot(p, &mut t, &mut q, m, b);
    }
    q[m - p..=m].to_vec()
}

/// The Bézier pieces of a NURBS curve, each mapped back to its knot span.
///
/// One piece per non-empty span \[knots\[k\], knots\[k + 1\]\] of the domain
/// \[knots\[degree\], knots\[n\]\] (n = `control_points.len()`), in order, with
/// `t0`/`t1` the span's knots: consecutive pieces share their end parameter
/// and together cover the domain. Pieces are of degree `degree`; a piece
/// whose weights are all equal is built as a polynomial curve. Inputs are
/// trusted (see the module documentation and [`validate_nurbs_curve`]).
pub fn nurbs_to_bezier_pieces(
    degree: usize,
    knots: &[f64],
    control_points: &[Vec3],
    weights: Option<&[f64]>,
    dim: usize,
) -> Vec<CurvePiece> {
    let p = degree;
    let n = control_points.len();
    let (hpts, rational) = homogeneous_points(control_points, weights);
    let mut pieces = Vec::new();
    for k in p..n {
        let (t0, t1) = (knots[k], knots[k + 1]);
        if t0 >= t1 {
            continue;
        }
        let bez = span_bezier(p, knots, &hpts, k);
        let bezier = if !rational {
            let pts: Vec<Vec3> = bez.iter().map(|h| [h[0], h[1], h[2]]).collect();
            RationalBezierCurve::new(&pts, None, dim)
        } else if bez.iter().all(|h| h[3] == bez[0][3]) {
            let w = bez[0][3];
            let pts: Vec<Vec3> = bez.iter().map(|h| [h[0] / w, h[1] / w, h[2] / w]).collect();
            RationalBezierCurve::new(&pts, None, dim)
        } else {
            let coord = |c: usize| Bernstein::new(&bez.iter().map(|h| h[c]).collect::<Vec<f64>>());
            RationalBezierCurve::from_homogeneous([coord(0), coord(1), coord(2)], coord(3), dim)
        };
        pieces.push(CurvePiece { bezier, t0, t1 });
    }
    pieces
}

/// The index k of the non-empty span \[knots\[k\], knots\[k + 1\]\] of the domain
/// holding t (the first or last span for t outside the domain).
fn find_span(p: usize, knots: &[f64], n: usize, t: f64) -> usize {
    // The last k with knots[k] <= t: inside the domain its span is non-empty.
    let mut k = knots.partition_point(|&x| x <= t).saturating_sub(1).clamp(p, n - 1);
    // Clamped to an empty span: before the domain move up to the first
    // non-empty span, at or past its end down to the last (the domain has
    // positive length, so both loops stop inside [p, n - 1]).
    if k == p {
        while knots[k] == knots[k + 1] {
            k += 1;
        }
    } else {
        while knots[k] == knots[k + 1] {
            k -= 1;
        }
    }
    k
}

/// P(t) of a NURBS curve by de Boor's algorithm on the homogeneous control
/// points, independently of [`nurbs_to_bezier_pieces`] (the reference the
/// decomposition is tested against).
///
/// t is expected in the domain \[knots\[degree\], knots\[n\]\]; outside it the
/// polynomial of the nearest end span is extrapolated. Inputs are trusted
/// (see [`validate_nurbs_curve`]).
pub fn nurbs_point(degree: usize, knots: &[f64], control_points: &[Vec3], weights: Option<&[f64]>, t: f64) -> Vec3 {
    let p = degree;
    let n = control_points.len();
    let k = find_span(p, knots, n, t);
    let mut d: Vec<Homogeneous> = (k - p..=k)
        .map(|i| {
            let c = &control_points[i];
            let w = weights.map_or(1.0, |w| w[i]);
            [w * c[0], w * c[1], w * c[2], w]
        })
        .collect();
    for r in 1..=p {
        for j in (r..=p).rev() {
            let i = k - p + j;
            let alpha = (t - knots[i]) / (knots[i + p + 1 - r] - knots[i]);
            d[j] = blend(&d[j - 1], &d[j], alpha);
        }
    }
    let h = d[p];
    [h[0] / h[3], h[1] / h[3], h[2] / h[3]]
}

/// Checks that a knot vector fits a degree and a control point count.
///
/// Requires degree ≥ 1, at least degree + 1 points, points + degree + 1
/// knots, all finite and non-decreasing, no knot repeated more than degree
/// times except a run at either end of the vector (up to degree + 1 times),
/// and a domain \[knots\[degree\], knots\[points\]\] of positive length. The
/// message names the offending values; the caller adds where they are.
pub fn validate_nurbs_curve(degree: usize, knots: &[f64], n_points: usize) -> Result<(), String> {
    if degree == 0 {
        return Err("degree must be at least 1 (got 0)".to_string());
    }
    if n_points <= degree {
        return Err(format!("a degree-{degree} curve needs at least {} control points (got {n_points})", degree + 1));
    }
    let expected = n_points + degree + 1;
    if knots.len() != expected {
        return Err(format!("knot vector needs {expected} knots (points + degree + 1), got {}", knots.len()));
    }
    if let Some(i) = knots.iter().position(|x| !x.is_finite()) {
        return Err(format!("knots must be finite (knots[{i}] = {})", knots[i]));
    }
    if let Some(i) = (1..knots.len()).find(|&i| knots[i] < knots[i - 1]) {
        return Err(format!("knots must be non-decreasing (knots[{i}] = {} < knots[{}] = {})", knots[i], i - 1, knots[i - 1]));
    }
    let last = knots.len() - 1;
    let mut start = 0;
    while start <= last {
        let mut end = start;
        while end < last && knots[end + 1] == knots[start] {
            end += 1;
        }
        let mult = end - start + 1;
        let at_end = start == 0 || end == last;
        if at_end && mult > degree + 1 {
            return Err(format!(
                "end knot {} has multiplicity {mult} (knots[{start}..={end}]), above degree + 1 = {}",
                knots[start],
                degree + 1
            ));
        }
        if !at_end && mult > degree {
            return Err(format!(
                "interior knot {} has multiplicity {mult} (knots[{start}..={end}]), above the degree {degree}",
                knots[start]
            ));
        }
        start = end + 1;
    }
    if knots[degree] >= knots[n_points] {
        return Err(format!(
            "empty domain: knots[{degree}] = {} and knots[{n_points}] = {} (knots[degree] < knots[points] needed)",
            knots[degree], knots[n_points]
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::dist;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Cox–de Boor basis functions, summed: a second, unrelated reference.
    fn basis(i: usize, p: usize, knots: &[f64], t: f64, span: usize) -> f64 {
        if p == 0 {
            return if i == span { 1.0 } else { 0.0 };
        }
        let mut v = 0.0;
        let d1 = knots[i + p] - knots[i];
        if d1 > 0.0 {
            v += (t - knots[i]) / d1 * basis(i, p - 1, knots, t, span);
        }
        let d2 = knots[i + p + 1] - knots[i + 1];
        if d2 > 0.0 {
            v += (knots[i + p + 1] - t) / d2 * basis(i + 1, p - 1, knots, t, span);
        }
        v
    }

    fn cox_de_boor_point(p: usize, knots: &[f64], pts: &[Vec3], w: Option<&[f64]>, t: f64) -> Vec3 {
        let span = find_span(p, knots, pts.len(), t);
        let mut num = [0.0; 3];
        let mut den = 0.0;
        for i in 0..pts.len() {
            let b = basis(i, p, knots, t, span) * w.map_or(1.0, |w| w[i]);
            for c in 0..3 {
                num[c] += b * pts[i][c];
            }
            den += b;
        }
        [num[0] / den, num[1] / den, num[2] / den]
    }

    struct Case {
        degree: usize,
        knots: Vec<f64>,
        points: Vec<Vec3>,
        weights: Option<Vec<f64>>,
        dim: usize,
    }

    /// A random valid NURBS curve: degree 1..=5, clamped or not, repeated
    /// knots, shifted and scaled knot range, log-uniform weights in
    /// \[1e-2, 1e2\] (or none).
    fn random_case(rng: &mut ChaCha8Rng) -> Case {
        loop {
            let degree = rng.gen_range(1..=5);
            let n = rng.gen_range(degree + 1..=degree + 8);
            let len = n + degree + 1;
            let clamped = rng.gen_bool(0.5);
            // Knot offset in proportion to the spacing: |knot| / span stays
            // below ~100, so parameter rounding stays near 1e-14 relative
            // (see `far_knot_offsets_cost_accuracy_in_proportion`).
            let scale = 10f64.powf(rng.gen_range(-2.0..2.0));
            let origin = scale * rng.gen_range(-5.0..5.0);
            let mut knots = Vec::with_capacity(len);
            let mut x: f64 = origin;
            for i in 0..len {
                let repeat = (clamped && (i <= degree || i >= len - degree - 1)) || rng.gen_bool(0.3);
                if i > 0 && !repeat {
                    x += scale * rng.gen_range(0.05..1.0);
                }
                knots.push(x);
            }
            if validate_nurbs_curve(degree, &knots, n).is_err() {
                continue;
            }
            let dim = rng.gen_range(2..=3);
            let points = (0..n)
                .map(|_| {
                    let z = if dim == 3 { rng.gen_range(-5.0..5.0) } else { 0.0 };
                    [rng.gen_range(-5.0..5.0), rng.gen_range(-5.0..5.0), z]
                })
                .collect();
            let weights = match rng.gen_range(0..4) {
                0 => None,
                1 => Some(vec![rng.gen_range(0.5..2.0); n]),
                _ => Some((0..n).map(|_| 10f64.powf(rng.gen_range(-2.0..2.0))).collect()),
            };
            return Case { degree, knots, points, weights, dim };
        }
    }

    fn max_abs(points: &[Vec3]) -> f64 {
        points.iter().flat_map(|p| p.iter()).fold(0.0f64, |m, &x| m.max(x.abs()))
    }

    #[test]
    fn random_nurbs_pieces_match_de_boor() {
        let mut rng = ChaCha8Rng::seed_from_u64(0x6e75_7262);
        let mut unclamped = 0;
        for _ in 0..400 {
            let c = random_case(&mut rng);
            let w = c.weights.as_deref();
            let n = c.points.len();
            let p = c.degree;
            let pieces = nurbs_to_bezier_pieces(p, &c.knots, &c.points, w, c.dim);
            if c.knots[0] != c.knots[p] || c.knots[n] != c.knots[n + p] {
                unclamped += 1;
            }
            // One piece per non-empty span, contiguous, covering the domain.
            let spans = (p..n).filter(|&k| c.knots[k] < c.knots[k + 1]).count();
            assert_eq!(pieces.len(), spans);
            assert_eq!(pieces[0].t0, c.knots[p]);
            assert_eq!(pieces[pieces.len() - 1].t1, c.knots[n]);
            for pair in pieces.windows(2) {
                assert_eq!(pair[0].t1, pair[1].t0);
            }
            let tol = 1e-12 * max_abs(&c.points).max(1.0);
            let polynomial = w.is_none_or(|w| w.iter().all(|&x| x == w[0]));
            for piece in &pieces {
                assert!(piece.t0 < piece.t1);
                assert_eq!(piece.bezier.degree(), p);
                assert_eq!(piece.bezier.dim(), c.dim);
                if polynomial {
                    assert!(piece.bezier.is_polynomial());
                }
                for i in 0..=40 {
                    let s = i as f64 / 40.0;
                    let t = piece.to_curve_param(s);
                    let got = piece.bezier.eval(s);
                    let want = nurbs_point(p, &c.knots, &c.points, w, t);
                    assert!(dist(&got, &want) <= tol, "degree {p} knots {:?} t {t}: {got:?} vs {want:?}", c.knots);
                    if c.dim == 2 {
                        assert_eq!(got[2], 0.0);
                    }
                }
            }
        }
        assert!(unclamped > 100, "only {unclamped} unclamped cases");
    }

    #[test]
    fn far_knot_offsets_cost_accuracy_in_proportion() {
        // Knots far from 0 relative to their spacing carry less relative
        // precision in t - u_i; both algorithms then agree to 1e-12 times
        // κ = max|knot| / shortest span, the conditioning of the parameter.
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for _ in 0..200 {
            let mut c = random_case(&mut rng);
            let offset = 10f64.powf(rng.gen_range(0.0..4.0)) * (c.knots[c.knots.len() - 1] - c.knots[0]);
            c.knots.iter_mut().for_each(|k| *k += offset);
            let w = c.weights.as_deref();
            let p = c.degree;
            let spans: Vec<f64> = c.knots.windows(2).map(|k| k[1] - k[0]).filter(|&d| d > 0.0).collect();
            let kappa = c.knots.iter().fold(0.0f64, |m, k| m.max(k.abs())) / spans.iter().fold(f64::INFINITY, |m, &d| m.min(d));
            let tol = 1e-12 * kappa.max(1.0) * max_abs(&c.points).max(1.0);
            for piece in nurbs_to_bezier_pieces(p, &c.knots, &c.points, w, c.dim) {
                for i in 0..=20 {
                    let s = i as f64 / 20.0;
                    let got = piece.bezier.eval(s);
                    let want = nurbs_point(p, &c.knots, &c.points, w, piece.to_curve_param(s));
                    assert!(dist(&got, &want) <= tol);
                }
            }
        }
    }

    #[test]
    fn de_boor_matches_cox_de_boor_basis() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for _ in 0..200 {
            let c = random_case(&mut rng);
            let w = c.weights.as_deref();
            let n = c.points.len();
            let (a, b) = (c.knots[c.degree], c.knots[n]);
            let tol = 1e-12 * max_abs(&c.points).max(1.0);
            for i in 0..=50 {
                let t = if i == 50 { b } else { a + (b - a) * i as f64 / 50.0 };
                let x = nurbs_point(c.degree, &c.knots, &c.points, w, t);
                let y = cox_de_boor_point(c.degree, &c.knots, &c.points, w, t);
                assert!(dist(&x, &y) <= tol, "{x:?} vs {y:?}");
            }
        }
    }

    #[test]
    fn curve_from_nurbs_evaluates_on_the_knot_range() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for _ in 0..100 {
            let c = random_case(&mut rng);
            let w = c.weights.as_deref();
            let n = c.points.len();
            let curve = super::super::Curve::from_nurbs(c.degree, &c.knots, &c.points, w, c.dim);
            assert_eq!(curve.domain(), (c.knots[c.degree], c.knots[n]));
            let (a, b) = curve.domain();
            let tol = 1e-12 * max_abs(&c.points).max(1.0);
            for i in 0..=30 {
                let t = a + (b - a) * i as f64 / 30.0;
                let x = curve.eval(t);
                let y = nurbs_point(c.degree, &c.knots, &c.points, w, t);
                assert!(dist(&x, &y) <= tol);
            }
        }
    }

    #[test]
    fn clamped_single_span_gives_back_the_bezier_points() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for p in 1..=5 {
            let pts: Vec<Vec3> = (0..=p).map(|_| [rng.gen_range(-3.0..3.0), rng.gen_range(-3.0..3.0), rng.gen_range(-3.0..3.0)]).collect();
            let mut knots = vec![0.0; p + 1];
            knots.extend(vec![1.0; p + 1]);
            let pieces = nurbs_to_bezier_pieces(p, &knots, &pts, None, 3);
            assert_eq!(pieces.len(), 1);
            assert_eq!((pieces[0].t0, pieces[0].t1), (0.0, 1.0));
            assert!(pieces[0].bezier.is_polynomial());
            assert_eq!(pieces[0].bezier.control_points(), pts);
            assert_eq!(pieces[0].bezier, RationalBezierCurve::new(&pts, None, 3));
            // Rational: the same homogeneous coefficients as the direct Bézier.
            let w: Vec<f64> = (0..=p).map(|_| rng.gen_range(0.1..10.0)).collect();
            let knots2: Vec<f64> = knots.iter().map(|k| 2.0 + 3.0 * k).collect();
            let pieces = nurbs_to_bezier_pieces(p, &knots2, &pts, Some(&w), 3);
            assert_eq!(pieces.len(), 1);
            assert_eq!((pieces[0].t0, pieces[0].t1), (2.0, 5.0));
            assert_eq!(pieces[0].bezier, RationalBezierCurve::new(&pts, Some(&w), 3));
            assert_eq!(pieces[0].bezier.weights(), w);
        }
    }

    #[test]
    fn uniform_cubic_bspline_pieces_are_the_textbook_bezier_points() {
        // Knots 0..=8, 5 points: the domain [3, 5] has 2 spans, each with the
        // classic (P0 + 4P1 + P2)/6, (2P1 + P2)/3, (P1 + 2P2)/3, (P1 + 4P2 + P3)/6.
        let pts: Vec<Vec3> = vec![[0.0, 0.0, 0.0], [6.0, 12.0, 0.0], [18.0, -6.0, 0.0], [24.0, 6.0, 0.0], [36.0, 0.0, 0.0]];
        let knots: Vec<f64> = (0..9).map(|i| i as f64).collect();
        let pieces = nurbs_to_bezier_pieces(3, &knots, &pts, None, 2);
        assert_eq!(pieces.len(), 2);
        for (j, piece) in pieces.iter().enumerate() {
            assert_eq!((piece.t0, piece.t1), (3.0 + j as f64, 4.0 + j as f64));
            let [p0, p1, p2, p3] = [pts[j], pts[j + 1], pts[j + 2], pts[j + 3]];
            let want: Vec<Vec3> = vec![
                std::array::from_fn(|c| (p0[c] + 4.0 * p1[c] + p2[c]) / 6.0),
                std::array::from_fn(|c| (2.0 * p1[c] + p2[c]) / 3.0),
                std::array::from_fn(|c| (p1[c] + 2.0 * p2[c]) / 3.0),
                std::array::from_fn(|c| (p1[c] + 4.0 * p2[c] + p3[c]) / 6.0),
            ];
            for (g, w) in piece.bezier.control_points().iter().zip(&want) {
                assert!(dist(g, w) < 1e-13, "{g:?} vs {w:?}");
            }
        }
    }

    #[test]
    fn nurbs_full_circle_is_exact() {
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let pts: Vec<Vec3> = vec![
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [-1.0, 1.0, 0.0],
            [-1.0, 0.0, 0.0],
            [-1.0, -1.0, 0.0],
            [0.0, -1.0, 0.0],
            [1.0, -1.0, 0.0],
            [1.0, 0.0, 0.0],
        ];
        let w = [1.0, s, 1.0, s, 1.0, s, 1.0, s, 1.0];
        let knots = [0.0, 0.0, 0.0, 0.25, 0.25, 0.5, 0.5, 0.75, 0.75, 1.0, 1.0, 1.0];
        validate_nurbs_curve(2, &knots, 9).unwrap();
        let pieces = nurbs_to_bezier_pieces(2, &knots, &pts, Some(&w), 2);
        assert_eq!(pieces.len(), 4);
        for (j, piece) in pieces.iter().enumerate() {
            assert_eq!((piece.t0, piece.t1), (0.25 * j as f64, 0.25 * (j + 1) as f64));
            assert!(!piece.bezier.is_polynomial());
            assert_eq!(piece.bezier.control_points(), pts[2 * j..=2 * j + 2].to_vec());
            for i in 0..=100 {
                let p = piece.bezier.eval(i as f64 / 100.0);
                assert!((p[0].hypot(p[1]) - 1.0).abs() < 1e-14, "{p:?}");
            }
        }
        let curve = super::super::Curve::from_nurbs(2, &knots, &pts, Some(&w), 2);
        for i in 0..=400 {
            let t = i as f64 / 400.0;
            let p = curve.eval(t);
            assert!((p[0].hypot(p[1]) - 1.0).abs() < 1e-14);
            let q = nurbs_point(2, &knots, &pts, Some(&w), t);
            assert!((q[0].hypot(q[1]) - 1.0).abs() < 1e-14);
            assert!(dist(&p, &q) < 1e-14);
        }
    }

    #[test]
    fn unclamped_ends_are_handled() {
        // Uniform quadratic B-spline with 3 points: a single span [2, 3] of
        // the unclamped knot vector 0..6, whose Bézier points are the edge
        // midpoints and the middle point.
        let pts: Vec<Vec3> = vec![[0.0, 0.0, 0.0], [2.0, 4.0, 0.0], [4.0, 0.0, 0.0]];
        let knots = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        validate_nurbs_curve(2, &knots, 3).unwrap();
        let pieces = nurbs_to_bezier_pieces(2, &knots, &pts, None, 2);
        assert_eq!(pieces.len(), 1);
        assert_eq!((pieces[0].t0, pieces[0].t1), (2.0, 3.0));
        assert_eq!(pieces[0].bezier.control_points(), vec![[1.0, 2.0, 0.0], [2.0, 4.0, 0.0], [3.0, 2.0, 0.0]]);
        // Partial end multiplicity and a zero-length span inside the domain.
        let knots = [0.0, 1.0, 1.0, 2.0, 2.0, 3.0, 4.0, 4.0, 5.0];
        let pts: Vec<Vec3> = (0..6).map(|i| [i as f64, (i * i % 5) as f64, 0.0]).collect();
        validate_nurbs_curve(2, &knots, 6).unwrap();
        let pieces = nurbs_to_bezier_pieces(2, &knots, &pts, Some(&[1.0, 2.0, 0.5, 1.0, 3.0, 1.0]), 2);
        let ranges: Vec<(f64, f64)> = pieces.iter().map(|p| (p.t0, p.t1)).collect();
        assert_eq!(ranges, vec![(1.0, 2.0), (2.0, 3.0), (3.0, 4.0)]);
    }

    #[test]
    fn de_boor_at_the_domain_ends_and_outside() {
        let knots = [0.0, 0.0, 0.0, 0.5, 0.5, 1.0, 1.0, 1.0];
        let pts: Vec<Vec3> = vec![[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [2.0, 0.0, 0.0], [3.0, 1.0, 0.0], [4.0, 0.0, 0.0]];
        assert_eq!(nurbs_point(2, &knots, &pts, None, 0.0), pts[0]);
        assert_eq!(nurbs_point(2, &knots, &pts, None, 0.5), pts[2]);
        assert_eq!(nurbs_point(2, &knots, &pts, None, 1.0), pts[4]);
        // Extrapolation uses the end spans' polynomials.
        let pieces = nurbs_to_bezier_pieces(2, &knots, &pts, None, 2);
        let x = nurbs_point(2, &knots, &pts, None, 1.25);
        assert!(dist(&x, &pieces[1].bezier.eval(1.5)) < 1e-13);
        let x = nurbs_point(2, &knots, &pts, None, -0.25);
        assert!(dist(&x, &pieces[0].bezier.eval(-0.5)) < 1e-13);
    }

    #[test]
    fn validation_accepts_good_knot_vectors() {
        assert_eq!(validate_nurbs_curve(3, &[0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0], 4), Ok(()));
        assert_eq!(validate_nurbs_curve(3, &[0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0], 4), Ok(()));
        assert_eq!(validate_nurbs_curve(2, &[0.0, 0.0, 0.0, 0.5, 0.5, 1.0, 1.0, 1.0], 5), Ok(()));
        assert_eq!(validate_nurbs_curve(1, &[0.0, 0.0, 1.0, 1.0], 2), Ok(()));
        assert_eq!(validate_nurbs_curve(2, &[0.0, 1.0, 1.0, 2.0, 3.0, 3.0, 3.0], 4), Ok(()));
    }

    fn err(degree: usize, knots: &[f64], n: usize) -> String {
        validate_nurbs_curve(degree, knots, n).unwrap_err()
    }

    #[test]
    fn validation_rejects_bad_knot_vectors() {
        assert_eq!(err(0, &[0.0, 1.0], 1), "degree must be at least 1 (got 0)");
        assert_eq!(err(3, &[0.0; 6], 2), "a degree-3 curve needs at least 4 control points (got 2)");
        assert_eq!(err(2, &[0.0, 0.0, 0.0, 1.0, 1.0], 3), "knot vector needs 6 knots (points + degree + 1), got 5");
        assert_eq!(err(1, &[0.0, f64::NAN, 1.0, 1.0], 2), "knots must be finite (knots[1] = NaN)");
        assert_eq!(err(1, &[0.0, 0.0, 1.0, f64::INFINITY], 2), "knots must be finite (knots[3] = inf)");
        assert_eq!(err(2, &[0.0, 0.0, 0.5, 0.2, 1.0, 1.0], 3), "knots must be non-decreasing (knots[3] = 0.2 < knots[2] = 0.5)");
        assert_eq!(
            err(2, &[0.0, 0.0, 0.0, 0.5, 0.5, 0.5, 1.0, 1.0, 1.0], 6),
            "interior knot 0.5 has multiplicity 3 (knots[3..=5]), above the degree 2"
        );
        assert_eq!(err(2, &[0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0], 4), "end knot 0 has multiplicity 4 (knots[0..=3]), above degree + 1 = 3");
        assert_eq!(err(1, &[0.0, 0.0, 1.0, 1.0, 1.0], 3), "end knot 1 has multiplicity 3 (knots[2..=4]), above degree + 1 = 2");
        assert_eq!(
            err(2, &[0.0, 0.5, 1.0, 1.0, 2.0, 3.0], 3),
            "empty domain: knots[2] = 1 and knots[3] = 1 (knots[degree] < knots[points] needed)"
        );
        assert!(err(2, &[1.0; 6], 3).contains("multiplicity 6"));
    }
}
