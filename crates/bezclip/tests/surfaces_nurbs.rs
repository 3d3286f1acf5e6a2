//! NURBS surfaces split into rational Bézier patches
//! (`bezclip::surface::nurbs`): patches against tensor de Boor, tiling of
//! the domain, exact nets where no insertion is needed, and exact quadrics.

use bezclip::curve::nurbs::{nurbs_point, validate_nurbs_curve};
use bezclip::math::{dist, norm, Vec3};
use bezclip::surface::nurbs::{nurbs_surface_point, nurbs_surface_to_patches};
use bezclip::surface::{RationalBezierSurface, Surface};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::FRAC_1_SQRT_2;

#[derive(Clone)]
struct Case {
    p: usize,
    q: usize,
    ku: Vec<f64>,
    kv: Vec<f64>,
    pts: Vec<Vec<Vec3>>,
    w: Option<Vec<Vec<f64>>>,
}

impl Case {
    fn patches(&self) -> Surface {
        nurbs_surface_to_patches(self.p, self.q, &self.ku, &self.kv, &self.pts, self.w.as_deref())
    }

    fn point(&self, u: f64, v: f64) -> Vec3 {
        nurbs_surface_point(self.p, self.q, &self.ku, &self.kv, &self.pts, self.w.as_deref(), u, v)
    }

    fn nu(&self) -> usize {
        self.pts.len()
    }

    fn nv(&self) -> usize {
        self.pts[0].len()
    }
}

/// A valid knot vector for `n` points of degree `p`: clamped or not, with
/// repeated knots, a random scale and an offset in proportion to it (as in
/// the curve tests, so parameter rounding stays near 1e-14 relative).
fn random_knots(rng: &mut ChaCha8Rng, p: usize, n: usize, clamped: bool) -> Vec<f64> {
    let len = n + p + 1;
    loop {
        let scale = 10f64.powf(rng.gen_range(-2.0..2.0));
        let mut x = scale * rng.gen_range(-5.0..5.0);
        let mut knots = Vec::with_capacity(len);
        for i in 0..len {
            let repeat = (clamped && (i <= p || i > n)) || rng.gen_bool(0.3);
            if i > 0 && !repeat {
                x += scale * rng.gen_range(0.05..1.0);
            }
            knots.push(x);
        }
        if validate_nurbs_curve(p, &knots, n).is_ok() {
            return knots;
        }
    }
}

/// A random NURBS surface: degrees 1..=4 each way, clamped or not per
/// direction, repeated knots, weights none / all equal / log-uniform in
/// \[1e-2, 1e2\] / a product w_i·w_j.
fn random_case(rng: &mut ChaCha8Rng) -> Case {
    let (p, q) = (rng.gen_range(1..=4), rng.gen_range(1..=4));
    let (nu, nv) = (rng.gen_range(p + 1..=p + 5), rng.gen_range(q + 1..=q + 5));
    let clamped_u = rng.gen_bool(0.5);
    let clamped_v = rng.gen_bool(0.5);
    let ku = random_knots(rng, p, nu, clamped_u);
    let kv = random_knots(rng, q, nv, clamped_v);
    let pts = (0..nu).map(|_| (0..nv).map(|_| std::array::from_fn(|_| rng.gen_range(-5.0..5.0))).collect()).collect();
    let log_w = |rng: &mut ChaCha8Rng| 10f64.powf(rng.gen_range(-2.0..2.0));
    let w = match rng.gen_range(0..5) {
        0 => None,
        1 => Some(vec![vec![rng.gen_range(0.5..2.0); nv]; nu]),
        2 => {
            let wu: Vec<f64> = (0..nu).map(|_| log_w(rng)).collect();
            let wv: Vec<f64> = (0..nv).map(|_| log_w(rng)).collect();
            Some(wu.iter().map(|a| wv.iter().map(|b| a * b).collect()).collect())
        }
        _ => Some((0..nu).map(|_| (0..nv).map(|_| log_w(rng)).collect()).collect()),
    };
    Case { p, q, ku, kv, pts, w }
}

fn max_abs(pts: &[Vec<Vec3>]) -> f64 {
    pts.iter().flatten().flatten().fold(0.0f64, |m, &x| m.max(x.abs()))
}

fn spans(p: usize, knots: &[f64], n: usize) -> Vec<[f64; 2]> {
    (p..n).filter(|&k| knots[k] < knots[k + 1]).map(|k| [knots[k], knots[k + 1]]).collect()
}

/// The patches are one per pair of non-empty spans, u-major, with the span
/// knots as ranges, and the ranges chain from one domain end to the other.
fn assert_tiles(c: &Case, s: &Surface) {
    let (su, sv) = (spans(c.p, &c.ku, c.nu()), spans(c.q, &c.kv, c.nv()));
    assert_eq!(s.patches.len(), su.len() * sv.len());
    for (a, ur) in su.iter().enumerate() {
        for (b, vr) in sv.iter().enumerate() {
            let patch = &s.patches[a * sv.len() + b];
            assert_eq!((patch.u_range, patch.v_range), (*ur, *vr));
        }
    }
    for (ranges, lo, hi) in [(&su, c.ku[c.p], c.ku[c.nu()]), (&sv, c.kv[c.q], c.kv[c.nv()])] {
        assert_eq!(ranges[0][0], lo);
        assert_eq!(ranges[ranges.len() - 1][1], hi);
        assert!(ranges.iter().all(|r| r[0] < r[1]));
        assert!(ranges.windows(2).all(|r| r[0][1] == r[1][0]));
    }
}

#[test]
fn random_patches_match_tensor_de_boor() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x7375_7266);
    let (mut unclamped, mut rational, mut patches) = (0, 0, 0);
    for _ in 0..400 {
        let c = random_case(&mut rng);
        let s = c.patches();
        assert_tiles(&c, &s);
        let polynomial = c.w.as_ref().is_none_or(|w| w.iter().flatten().all(|&x| x == w[0][0]));
        let clamped = |p: usize, k: &[f64], n: usize| k[0] == k[p] && k[n] == k[n + p];
        if !clamped(c.p, &c.ku, c.nu()) || !clamped(c.q, &c.kv, c.nv()) {
            unclamped += 1;
        }
        if !polynomial {
            rational += 1;
        }
        let tol = 1e-12 * max_abs(&c.pts).max(1.0);
        for patch in &s.patches {
            patches += 1;
            assert_eq!((patch.bezier.degree_u(), patch.bezier.degree_v()), (c.p, c.q));
            if polynomial {
                assert!(patch.bezier.is_polynomial());
            }
            for i in 0..=8 {
                for j in 0..=8 {
                    let (s, t) = (i as f64 / 8.0, j as f64 / 8.0);
                    let [u, v] = patch.to_surface_params(s, t);
                    let got = patch.bezier.eval(s, t);
                    let want = c.point(u, v);
                    assert!(
                        dist(&got, &want) <= tol,
                        "degrees ({}, {}) knots {:?} / {:?} at ({u}, {v}): {got:?} vs {want:?}",
                        c.p,
                        c.q,
                        c.ku,
                        c.kv
                    );
                }
            }
        }
    }
    assert!(unclamped > 150 && rational > 150, "{unclamped} unclamped, {rational} rational");
    assert!(patches > 2000, "{patches} patches");
}

#[test]
fn surface_de_boor_matches_curve_de_boor_row_by_row() {
    // S = Σ_i N_i(u) W_i(v) C_i(v) / Σ_i N_i(u) W_i(v), with C_i the row curves
    // and W_i their weight functions: the surface reference against the
    // (Cox–de Boor tested) curve reference.
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    for _ in 0..200 {
        let c = random_case(&mut rng);
        let tol = 1e-12 * max_abs(&c.pts).max(1.0);
        let (u0, u1) = (c.ku[c.p], c.ku[c.nu()]);
        let (v0, v1) = (c.kv[c.q], c.kv[c.nv()]);
        for i in 0..=10 {
            for j in 0..=10 {
                let u = if i == 10 { u1 } else { u0 + (u1 - u0) * i as f64 / 10.0 };
                let v = if j == 10 { v1 } else { v0 + (v1 - v0) * j as f64 / 10.0 };
                let mut rows = Vec::new();
                let mut row_w = Vec::new();
                for (r, row) in c.pts.iter().enumerate() {
                    let w = c.w.as_ref().map(|w| w[r].as_slice());
                    rows.push(nurbs_point(c.q, &c.kv, row, w, v));
                    let wp: Vec<Vec3> = (0..c.nv()).map(|k| [w.map_or(1.0, |w| w[k]), 0.0, 0.0]).collect();
                    row_w.push(nurbs_point(c.q, &c.kv, &wp, None, v)[0]);
                }
                let want = nurbs_point(c.p, &c.ku, &rows, Some(&row_w), u);
                let got = c.point(u, v);
                assert!(dist(&got, &want) <= tol, "{got:?} vs {want:?}");
            }
        }
    }
}

#[test]
fn clamped_single_span_gives_back_the_control_net() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for p in 1..=4 {
        for q in 1..=4 {
            let pts: Vec<Vec<Vec3>> =
                (0..=p).map(|_| (0..=q).map(|_| std::array::from_fn(|_| rng.gen_range(-3.0..3.0))).collect()).collect();
            let knots = |d: usize, a: f64, b: f64| -> Vec<f64> { (0..2 * d + 2).map(|i| if i <= d { a } else { b }).collect() };
            let (ku, kv) = (knots(p, 0.0, 1.0), knots(q, -2.0, 5.0));
            let s = nurbs_surface_to_patches(p, q, &ku, &kv, &pts, None);
            assert_eq!(s.patches.len(), 1);
            let patch = &s.patches[0];
            assert_eq!((patch.u_range, patch.v_range), ([0.0, 1.0], [-2.0, 5.0]));
            assert!(patch.bezier.is_polynomial());
            assert_eq!(patch.bezier.control_points(), pts);
            assert_eq!(patch.bezier, RationalBezierSurface::new(&pts, None));
            // Rational: the same homogeneous coefficients as the direct patch.
            let w: Vec<Vec<f64>> = (0..=p).map(|_| (0..=q).map(|_| rng.gen_range(0.1..10.0)).collect()).collect();
            let s = nurbs_surface_to_patches(p, q, &ku, &kv, &pts, Some(&w));
            assert_eq!(s.patches.len(), 1);
            assert!(!s.patches[0].bezier.is_polynomial());
            assert_eq!(s.patches[0].bezier, RationalBezierSurface::new(&pts, Some(&w)));
            // Equal weights: a polynomial patch on the same net.
            let w = vec![vec![2.5; q + 1]; p + 1];
            let s = nurbs_surface_to_patches(p, q, &ku, &kv, &pts, Some(&w));
            assert!(s.patches[0].bezier.is_polynomial());
            assert_eq!(s.patches[0].bezier, RationalBezierSurface::new(&pts, None));
        }
    }
}

#[test]
fn full_multiplicity_knots_give_sub_nets() {
    // Degree (2, 3), interior knots at multiplicity = degree: every patch net
    // is a sub-net of the NURBS net, with no insertion (exact).
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let ku = [0.0, 0.0, 0.0, 1.0, 1.0, 3.0, 3.0, 3.0];
    let kv = [0.0, 0.0, 0.0, 0.0, 0.5, 0.5, 0.5, 2.0, 2.0, 2.0, 2.0];
    let pts: Vec<Vec<Vec3>> = (0..5).map(|_| (0..7).map(|_| std::array::from_fn(|_| rng.gen_range(-3.0..3.0))).collect()).collect();
    let w: Vec<Vec<f64>> = (0..5).map(|_| (0..7).map(|_| rng.gen_range(0.1..10.0)).collect()).collect();
    let s = nurbs_surface_to_patches(2, 3, &ku, &kv, &pts, Some(&w));
    assert_eq!(s.patches.len(), 4);
    for (n, patch) in s.patches.iter().enumerate() {
        let (a, b) = (n / 2, n % 2);
        let sub_p: Vec<Vec<Vec3>> = (0..3).map(|i| pts[2 * a + i][3 * b..3 * b + 4].to_vec()).collect();
        let sub_w: Vec<Vec<f64>> = (0..3).map(|i| w[2 * a + i][3 * b..3 * b + 4].to_vec()).collect();
        assert_eq!(patch.bezier, RationalBezierSurface::new(&sub_p, Some(&sub_w)));
        assert_eq!(patch.u_range, [ku[2 + 2 * a], ku[3 + 2 * a]]);
        assert_eq!(patch.v_range, [kv[3 + 3 * b], kv[4 + 3 * b]]);
    }
}

#[test]
fn uniform_bicubic_bspline_patch_is_the_textbook_net() {
    // One span of the uniform bicubic B-spline: the tensor product of the
    // curve's (1 4 1)/6, (2 1)/3, (1 2)/3, (1 4 1)/6 rules.
    let knots: Vec<f64> = (0..8).map(|i| i as f64).collect();
    let pts: Vec<Vec<Vec3>> = (0..4).map(|i| (0..4).map(|j| [i as f64, j as f64, ((i * 7 + j * 3) % 5) as f64]).collect()).collect();
    let s = nurbs_surface_to_patches(3, 3, &knots, &knots, &pts, None);
    assert_eq!(s.patches.len(), 1);
    assert_eq!((s.patches[0].u_range, s.patches[0].v_range), ([3.0, 4.0], [3.0, 4.0]));
    let m = [[1.0, 4.0, 1.0, 0.0], [0.0, 4.0, 2.0, 0.0], [0.0, 2.0, 4.0, 0.0], [0.0, 1.0, 4.0, 1.0]].map(|r| r.map(|x| x / 6.0));
    let net = s.patches[0].bezier.control_points();
    for a in 0..4 {
        for b in 0..4 {
            let want: Vec3 = std::array::from_fn(|x| (0..4).map(|i| (0..4).map(|j| m[a][i] * m[b][j] * pts[i][j][x]).sum::<f64>()).sum());
            assert!(dist(&net[a][b], &want) < 1e-14, "{:?} vs {want:?}", net[a][b]);
        }
    }
}

/// Boehm's insertion of `t` once into a homogeneous B-spline (test-side,
/// global form: knots[k] ≤ t < knots[k + 1]).
fn insert(p: usize, knots: &mut Vec<f64>, pts: &mut Vec<[f64; 4]>, t: f64) {
    let k = knots.partition_point(|&x| x <= t) - 1;
    let mut out = pts[..=k - p].to_vec();
    for i in k - p + 1..=k {
        let a = (t - knots[i]) / (knots[i + p] - knots[i]);
        out.push(std::array::from_fn(|x| (1.0 - a) * pts[i - 1][x] + a * pts[i][x]));
    }
    out.extend_from_slice(&pts[k..]);
    *pts = out;
    knots.insert(k + 1, t);
}

/// The surface with `t` inserted in u (`in_u`) or v.
fn refine(c: &Case, in_u: bool, t: f64) -> Case {
    let h: Vec<Vec<[f64; 4]>> = (0..c.nu())
        .map(|i| {
            (0..c.nv())
                .map(|j| {
                    let (p, w) = (c.pts[i][j], c.w.as_ref().map_or(1.0, |w| w[i][j]));
                    [w * p[0], w * p[1], w * p[2], w]
                })
                .collect()
        })
        .collect();
    let (mut ku, mut kv) = (c.ku.clone(), c.kv.clone());
    let h: Vec<Vec<[f64; 4]>> = if in_u {
        let mut cols = Vec::new();
        for j in 0..c.nv() {
            let mut k = c.ku.clone();
            let mut col: Vec<[f64; 4]> = h.iter().map(|r| r[j]).collect();
            insert(c.p, &mut k, &mut col, t);
            ku = k;
            cols.push(col);
        }
        (0..cols[0].len()).map(|i| cols.iter().map(|col| col[i]).collect()).collect()
    } else {
        h.into_iter()
            .map(|mut row| {
                let mut k = c.kv.clone();
                insert(c.q, &mut k, &mut row, t);
                kv = k;
                row
            })
            .collect()
    };
    let pts = h.iter().map(|r| r.iter().map(|x| [x[0] / x[3], x[1] / x[3], x[2] / x[3]]).collect()).collect();
    let w = h.iter().map(|r| r.iter().map(|x| x[3]).collect()).collect();
    Case { p: c.p, q: c.q, ku, kv, pts, w: Some(w) }
}

/// Drops the first `u.0` and last `u.1` control rows and knots in u, likewise
/// `v` in v: the surface on the smaller domain is unchanged (the dropped
/// points and knots do not act on it), and its knot vectors are no longer
/// clamped.
fn unclamp(c: &Case, u: (usize, usize), v: (usize, usize)) -> Case {
    let (nu, nv) = (c.nu(), c.nv());
    let pts = c.pts[u.0..nu - u.1].iter().map(|r| r[v.0..nv - v.1].to_vec()).collect();
    let w = c.w.as_ref().map(|w| w[u.0..nu - u.1].iter().map(|r| r[v.0..nv - v.1].to_vec()).collect());
    let ku = c.ku[u.0..c.ku.len() - u.1].to_vec();
    let kv = c.kv[v.0..c.kv.len() - v.1].to_vec();
    assert!(validate_nurbs_curve(c.p, &ku, nu - u.0 - u.1).is_ok() && validate_nurbs_curve(c.q, &kv, nv - v.0 - v.1).is_ok());
    Case { p: c.p, q: c.q, ku, kv, pts, w }
}

/// The unit sphere, degree (2, 2): a meridian half circle (5 points, u from
/// the south to the north pole) revolved by the 9-point full circle in v,
/// weights the products.
fn sphere() -> Case {
    let s = FRAC_1_SQRT_2;
    let meridian = [[0.0, -1.0], [1.0, -1.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let mw = [1.0, s, 1.0, s, 1.0];
    let circle = [[1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [-1.0, 1.0], [-1.0, 0.0], [-1.0, -1.0], [0.0, -1.0], [1.0, -1.0], [1.0, 0.0]];
    let cw = [1.0, s, 1.0, s, 1.0, s, 1.0, s, 1.0];
    let pts = meridian.iter().map(|[r, z]| circle.iter().map(|[x, y]| [r * x, r * y, *z]).collect()).collect();
    let w = mw.iter().map(|a| cw.iter().map(|b| a * b).collect()).collect();
    Case {
        p: 2,
        q: 2,
        ku: vec![0.0, 0.0, 0.0, 0.5, 0.5, 1.0, 1.0, 1.0],
        kv: vec![0.0, 0.0, 0.0, 0.25, 0.25, 0.5, 0.5, 0.75, 0.75, 1.0, 1.0, 1.0],
        pts,
        w: Some(w),
    }
}

/// Every patch of `c` on the unit sphere (|S| - 1 within 1e-14) on a dense
/// grid, and equal to the reference of `original` (the same surface).
fn assert_on_unit_sphere(c: &Case, original: &Case) {
    let s = c.patches();
    assert_tiles(c, &s);
    for patch in &s.patches {
        assert!(!patch.bezier.is_polynomial());
        for i in 0..=40 {
            for j in 0..=40 {
                let (a, b) = (i as f64 / 40.0, j as f64 / 40.0);
                let x = patch.bezier.eval(a, b);
                assert!((norm(&x) - 1.0).abs() <= 1e-14, "|{x:?}| - 1 = {:e}", norm(&x) - 1.0);
                let [u, v] = patch.to_surface_params(a, b);
                assert!(dist(&x, &original.point(u, v)) <= 1e-14);
            }
        }
    }
}

#[test]
fn nurbs_sphere_stays_on_the_sphere() {
    let c = sphere();
    let s = c.patches();
    assert_eq!(s.patches.len(), 8);
    assert_on_unit_sphere(&c, &c);
    // Knot insertion exercised: single and double knots inserted in both
    // directions (insertion keeps the surface), then unclamped ends.
    let mut r = c.clone();
    for (in_u, t) in [(true, 0.3), (true, 0.8), (false, 0.1), (false, 0.6), (false, 0.6), (false, 0.9)] {
        r = refine(&r, in_u, t);
    }
    assert_on_unit_sphere(&r, &c);
    assert_eq!(r.patches().patches.len(), 4 * 7);
    let open = unclamp(&r, (1, 1), (1, 1));
    assert_ne!(open.ku[0], open.ku[2]);
    assert_on_unit_sphere(&open, &c);
    let open = unclamp(&r, (2, 1), (1, 2));
    assert_on_unit_sphere(&open, &c);
}

#[test]
fn nurbs_cylinder_stays_on_the_cylinder() {
    // Degree (1, 2): a line in u (z from -1 to 2) times the 9-point circle.
    let sph = sphere();
    let circle: Vec<Vec3> = sph.pts[2].clone();
    let pts: Vec<Vec<Vec3>> = [-1.0, 2.0].iter().map(|&z| circle.iter().map(|p| [p[0], p[1], z]).collect()).collect();
    let w: Vec<Vec<f64>> = vec![sph.w.as_ref().unwrap()[2].clone(); 2];
    let c = Case { p: 1, q: 2, ku: vec![0.0, 0.0, 1.0, 1.0], kv: sph.kv.clone(), pts, w: Some(w) };
    let r = unclamp(&refine(&refine(&c, false, 0.4), false, 0.45), (0, 0), (1, 1));
    for case in [&c, &r] {
        let s = case.patches();
        assert_tiles(case, &s);
        for patch in &s.patches {
            for i in 0..=20 {
                for j in 0..=40 {
                    let (a, b) = (i as f64 / 20.0, j as f64 / 40.0);
                    let x = patch.bezier.eval(a, b);
                    let [u, v] = patch.to_surface_params(a, b);
                    assert!((x[0].hypot(x[1]) - 1.0).abs() <= 1e-14);
                    assert!((x[2] - (-1.0 + 3.0 * u)).abs() <= 1e-14);
                    assert!(dist(&x, &c.point(u, v)) <= 1e-14);
                }
            }
        }
    }
}
