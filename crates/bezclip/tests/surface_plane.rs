//! Surface-plane kernels (`extrema`, `distance`) against independent
//! references written here.
//!
//! The reference evaluates a patch by direct Bernstein sums (power-form
//! basis, no de Casteljau, no Bernstein2), derivatives by the quotient rule,
//! and finds the global min / max of the signed distance f = n·(S - o) by a
//! dense (u, v) grid (plus boundary-layer lines near the edges), every grid
//! local extremum polished by a projected Newton descent on ±f. Closed
//! forms: the exact unit-sphere octant against z = h and a tilted plane,
//! flat patches parallel to (or lying in) the plane.
//!
//! Conventions: tolerance = 1e-9 × the control box diagonal ("size"); an
//! answer is wrong when off by more than 1e-6 × size.

use bezclip::query::distance::distance_surface_plane::distance_surface_plane;
use bezclip::query::extrema::extrema_surface_plane::extrema_surface_plane;
use bezclip::query::{ExtremumKind, QueryOptions, QueryStats};
use bezclip::shape::Plane;
use bezclip::surface::{RationalBezierSurface, Surface, SurfacePatch};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

mod support;
use support::{dot, sub};

type V3 = [f64; 3];

fn unit(a: &V3) -> V3 {
    let l = dot(a, a).sqrt();
    [a[0] / l, a[1] / l, a[2] / l]
}

fn choose(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

/// (B, B', B'') for k = 0..n at t, from the power form.
fn basis(n: usize, t: f64) -> Vec<[f64; 3]> {
    let s = 1.0 - t;
    let pw = |x: f64, e: i64| if e < 0 { 0.0 } else { x.powi(e as i32) };
    (0..=n)
        .map(|k| {
            let (k_, n_) = (k as i64, n as i64);
            let c = choose(n, k);
            let kk = k as f64;
            let nk = (n - k) as f64;
            let b = c * pw(t, k_) * pw(s, n_ - k_);
            let d = c * (kk * pw(t, k_ - 1) * pw(s, n_ - k_) - nk * pw(t, k_) * pw(s, n_ - k_ - 1));
            let d2 = c
                * (kk * (kk - 1.0) * pw(t, k_ - 2) * pw(s, n_ - k_) - 2.0 * kk * nk * pw(t, k_ - 1) * pw(s, n_ - k_ - 1)
                    + nk * (nk - 1.0) * pw(t, k_) * pw(s, n_ - k_ - 2));
            [b, d, d2]
        })
        .collect()
}

#[derive(Clone, Debug)]
struct RefPatch {
    pts: Vec<Vec<V3>>,
    w: Vec<Vec<f64>>,
}

impl RefPatch {
    fn m(&self) -> usize {
        self.pts.len() - 1
    }
    fn n(&self) -> usize {
        self.pts[0].len() - 1
    }
    fn kernel(&self) -> Surface {
        Surface::from_bezier(RationalBezierSurface::new(&self.pts, Some(&self.w)))
    }
    fn size(&self) -> f64 {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in self.pts.iter().flatten() {
            for c in 0..3 {
                lo[c] = lo[c].min(p[c]);
                hi[c] = hi[c].max(p[c]);
            }
        }
        dot(&sub(&hi, &lo), &sub(&hi, &lo)).sqrt()
    }
    /// (S, S_u, S_v, S_uu, S_uv, S_vv).
    fn jet(&self, u: f64, v: f64) -> [V3; 6] {
        let bu = basis(self.m(), u);
        let bv = basis(self.n(), v);
        let mut nn = [[0.0f64; 3]; 6];
        let mut ww = [0.0f64; 6];
        for i in 0..=self.m() {
            for j in 0..=self.n() {
                let wij = self.w[i][j];
                let d = [
                    bu[i][0] * bv[j][0],
                    bu[i][1] * bv[j][0],
                    bu[i][0] * bv[j][1],
                    bu[i][2] * bv[j][0],
                    bu[i][1] * bv[j][1],
                    bu[i][0] * bv[j][2],
                ];
                for k in 0..6 {
                    ww[k] += wij * d[k];
                    for c in 0..3 {
                        nn[k][c] += wij * self.pts[i][j][c] * d[k];
                    }
                }
            }
        }
        let mut s = [[0.0; 3]; 6];
        for c in 0..3 {
            let w = ww[0];
            let s0 = nn[0][c] / w;
            let su = (nn[1][c] - s0 * ww[1]) / w;
            let sv = (nn[2][c] - s0 * ww[2]) / w;
            let suu = (nn[3][c] - 2.0 * su * ww[1] - s0 * ww[3]) / w;
            let suv = (nn[4][c] - su * ww[2] - sv * ww[1] - s0 * ww[4]) / w;
            let svv = (nn[5][c] - 2.0 * sv * ww[2] - s0 * ww[5]) / w;
            let vals = [s0, su, sv, suu, suv, svv];
            for k in 0..6 {
                s[k][c] = vals[k];
            }
        }
        s
    }
}

/// φ = sign·f (f the signed distance to the plane n, o), gradient, Hessian.
fn phi_jet(p: &RefPatch, n: &V3, o: &V3, sign: f64, u: f64, v: f64) -> (f64, [f64; 2], [[f64; 2]; 2]) {
    let j = p.jet(u, v);
    let f = dot(n, &sub(&j[0], o));
    let g = [dot(n, &j[1]), dot(n, &j[2])];
    let h = [[dot(n, &j[3]), dot(n, &j[4])], [dot(n, &j[4]), dot(n, &j[5])]];
    (sign * f, [sign * g[0], sign * g[1]], [[sign * h[0][0], sign * h[0][1]], [sign * h[1][0], sign * h[1][1]]])
}

/// Projected Newton descent of φ on [0, 1]² from (u, v): (u, v, φ).
fn descend(p: &RefPatch, n: &V3, o: &V3, sign: f64, mut u: f64, mut v: f64) -> (f64, f64, f64) {
    let mut d = phi_jet(p, n, o, sign, u, v).0;
    for _ in 0..200 {
        let (d0, g, h) = phi_jet(p, n, o, sign, u, v);
        d = d0;
        let x = [u, v];
        let idx: Vec<usize> = (0..2).filter(|&k| !((x[k] <= 0.0 && g[k] > 0.0) || (x[k] >= 1.0 && g[k] < 0.0))).collect();
        if idx.is_empty() {
            break;
        }
        let mut step = [0.0; 2];
        let mut newton = false;
        if idx.len() == 2 {
            let det = h[0][0] * h[1][1] - h[0][1] * h[1][0];
            if h[0][0] > 0.0 && det > 0.0 {
                step = [-(h[1][1] * g[0] - h[0][1] * g[1]) / det, -(-h[1][0] * g[0] + h[0][0] * g[1]) / det];
                newton = true;
            }
        } else if h[idx[0]][idx[0]] > 0.0 {
            step[idx[0]] = -g[idx[0]] / h[idx[0]][idx[0]];
            newton = true;
        }
        if !newton {
            let gn = idx.iter().map(|&k| g[k] * g[k]).sum::<f64>().sqrt();
            if gn == 0.0 {
                break;
            }
            for &k in &idx {
                step[k] = -g[k] / gn * 0.1;
            }
        }
        let mut t = 1.0;
        let mut moved = false;
        for _ in 0..60 {
            let nu = (u + t * step[0]).clamp(0.0, 1.0);
            let nv = (v + t * step[1]).clamp(0.0, 1.0);
            let nd = phi_jet(p, n, o, sign, nu, nv).0;
            if nd < d {
                moved = (nu - u).abs() > 1e-16 || (nv - v).abs() > 1e-16;
                u = nu;
                v = nv;
                d = nd;
                break;
            }
            t *= 0.5;
        }
        if !moved {
            break;
        }
    }
    (u, v, d)
}

fn grid_coords(n: usize) -> Vec<f64> {
    let mut t: Vec<f64> = (0..=n).map(|i| i as f64 / n as f64).collect();
    for e in 1..=10 {
        let d = 10f64.powi(-e);
        t.push(d);
        t.push(1.0 - d);
    }
    t.sort_by(|a, b| a.total_cmp(b));
    t.dedup();
    t
}

/// Reference global min (sign = 1) or max (sign = -1) of f: every grid
/// local minimum of sign·f polished; returns f there.
fn reference_extreme(p: &RefPatch, n: &V3, o: &V3, sign: f64) -> f64 {
    let t = grid_coords(128);
    let k = t.len();
    let grid: Vec<Vec<f64>> = t.iter().map(|&u| t.iter().map(|&v| phi_jet(p, n, o, sign, u, v).0).collect()).collect();
    let mut best = f64::INFINITY;
    for i in 0..k {
        for j in 0..k {
            let g = grid[i][j];
            let mut local = true;
            for di in -1i64..=1 {
                for dj in -1i64..=1 {
                    let (a, b) = (i as i64 + di, j as i64 + dj);
                    if (di, dj) != (0, 0) && a >= 0 && b >= 0 && a < k as i64 && b < k as i64 && grid[a as usize][b as usize] < g {
                        local = false;
                    }
                }
            }
            if local {
                best = best.min(descend(p, n, o, sign, t[i], t[j]).2);
            }
        }
    }
    sign * best
}

fn random_patch(rng: &mut ChaCha8Rng, m: usize, n: usize) -> RefPatch {
    let pts = (0..=m)
        .map(|_| (0..=n).map(|_| [rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)]).collect())
        .collect();
    let w = (0..=m).map(|_| (0..=n).map(|_| 10f64.powf(rng.gen_range(-1.0..1.0))).collect()).collect();
    RefPatch { pts, w }
}

fn octant() -> RefPatch {
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let arc = [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
    let aw = [1.0, s, 1.0];
    let pts = (0..3)
        .map(|i| {
            (0..3)
                .map(|j| {
                    let p: V3 = arc[j];
                    match i {
                        0 => p,
                        1 => [p[0], p[1], 1.0],
                        _ => [0.0, 0.0, 1.0],
                    }
                })
                .collect()
        })
        .collect();
    let w = (0..3).map(|i| (0..3).map(|j| aw[i] * aw[j]).collect()).collect();
    RefPatch { pts, w }
}

fn signed(pl: &Plane, x: &V3) -> f64 {
    dot(&unit(&pl.normal), &sub(x, &pl.origin))
}

#[test]
fn random_rational_patches_against_random_planes() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_91a4e);
    let mut cases = 0;
    let mut crossings = 0;
    let mut interior = 0;
    for (m, n) in [(1, 1), (1, 2), (2, 1), (2, 2), (2, 3), (3, 2), (3, 3)] {
        for _ in 0..12 {
            let p = random_patch(&mut rng, m, n);
            let normal: V3 = [rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)];
            let origin: V3 = [rng.gen_range(-1.5..1.5), rng.gen_range(-1.5..1.5), rng.gen_range(-1.5..1.5)];
            let pl = Plane { origin, normal };
            let nu = unit(&normal);
            let size = p.size();
            let opts = QueryOptions::with_tolerance(1e-9 * size);
            let s = p.kernel();
            let mut stats = QueryStats::default();
            let e = extrema_surface_plane(&s, &pl, &opts, &mut stats).unwrap_or_else(|err| panic!("({m},{n}) {err}"));
            let rmin = reference_extreme(&p, &nu, &origin, 1.0);
            let rmax = reference_extreme(&p, &nu, &origin, -1.0);
            let kmin = signed(&pl, &e.min.point);
            let kmax = signed(&pl, &e.max.point);
            assert!((kmin - rmin).abs() <= 1e-6 * size, "({m},{n}) min {kmin} vs {rmin}");
            assert!((kmax - rmax).abs() <= 1e-6 * size, "({m},{n}) max {kmax} vs {rmax}");
            assert_eq!(e.min.kind, Some(ExtremumKind::Min));
            assert_eq!(e.max.kind, Some(ExtremumKind::Max));
            // Every reported interior stationary point is stationary (the
            // reference gradient, relative to |S_u|, |S_v|) and its kind
            // agrees with the reference Hessian where that is clear.
            for x in &e.extrema {
                interior += 1;
                let (u, v) = (x.param[0], x.param[1]);
                let j = p.jet(u, v);
                let g = [dot(&nu, &j[1]), dot(&nu, &j[2])];
                let sc = [dot(&j[1], &j[1]).sqrt(), dot(&j[2], &j[2]).sqrt()];
                assert!(g[0].abs() <= 1e-6 * sc[0].max(1e-300) && g[1].abs() <= 1e-6 * sc[1].max(1e-300), "({m},{n}) not stationary {g:?}");
                let (_, _, h) = phi_jet(&p, &nu, &origin, 1.0, u, v);
                let det = h[0][0] * h[1][1] - h[0][1] * h[1][0];
                let scale = (h[0][0].abs() + h[1][1].abs() + h[0][1].abs()).powi(2);
                if det.abs() > 1e-6 * scale {
                    let want = if det < 0.0 {
                        ExtremumKind::Saddle
                    } else if h[0][0] > 0.0 {
                        ExtremumKind::Min
                    } else {
                        ExtremumKind::Max
                    };
                    assert_eq!(x.kind, Some(want), "({m},{n}) kind at ({u},{v})");
                }
            }
            // Distance.
            let d = distance_surface_plane(&s, &pl, &opts, &mut stats).unwrap();
            let want = if rmin <= 0.0 && rmax >= 0.0 { 0.0 } else { rmin.abs().min(rmax.abs()) };
            assert!((d.distance - want).abs() <= 1e-6 * size, "({m},{n}) distance {} vs {want}", d.distance);
            let (a, b) = d.closest.clone().expect("closest places");
            assert_eq!(a.param.len(), 2);
            assert!((signed(&pl, &b.point)).abs() <= 1e-9 * size.max(1.0) * 10.0, "foot on the plane");
            if want == 0.0 {
                crossings += 1;
                assert!(d.intersects);
                assert!(
                    signed(&pl, &a.point).abs() <= 10.0 * opts.tolerance,
                    "({m},{n}) crossing place |f| = {}",
                    signed(&pl, &a.point).abs()
                );
            } else {
                assert!(!d.intersects);
                assert!((signed(&pl, &a.point).abs() - d.distance).abs() <= 1e-6 * size);
            }
            cases += 1;
        }
    }
    assert!(interior > 10, "interior stationary points checked: {interior}");
    assert!(crossings > 5 && crossings < cases - 5, "a mix of crossings ({crossings}) and gaps out of {cases}");
}

#[test]
fn sphere_octant_against_horizontal_planes() {
    let p = octant();
    let s = p.kernel();
    let opts = QueryOptions::with_tolerance(1e-9);
    for h in [1.5, 1.0 + 1e-3, 3.0] {
        let pl = Plane { origin: [0.0, 0.0, h], normal: [0.0, 0.0, 1.0] };
        let mut stats = QueryStats::default();
        let e = extrema_surface_plane(&s, &pl, &opts, &mut stats).unwrap();
        // max of z - h is at the pole, 1 - h; min on the equator, -h.
        assert!((e.max.point[2] - 1.0).abs() <= 1e-9, "pole {:?}", e.max.point);
        assert!((e.min.point[2]).abs() <= 1e-9);
        // The pole: the collapsed edge is one stationary point, no stretch.
        let poles: Vec<_> = e.extrema.iter().filter(|x| x.kind == Some(ExtremumKind::Max) && (x.point[2] - 1.0).abs() <= 1e-9).collect();
        assert_eq!(poles.len(), 1, "{:?}", e.extrema);
        assert!(poles[0].param_interval.is_none());
        let d = distance_surface_plane(&s, &pl, &opts, &mut stats).unwrap();
        assert!((d.distance - (h - 1.0)).abs() <= 1e-9, "h {h}: {}", d.distance);
        assert!(!d.intersects);
        let (a, b) = d.closest.unwrap();
        assert!((a.point[2] - 1.0).abs() <= 1e-9 && (b.point[2] - h).abs() <= 1e-12);
    }
    // Below the equator: the whole equator is closest.
    let pl = Plane { origin: [0.0, 0.0, -0.25], normal: [0.0, 0.0, 1.0] };
    let mut stats = QueryStats::default();
    let d = distance_surface_plane(&s, &pl, &opts, &mut stats).unwrap();
    assert!((d.distance - 0.25).abs() <= 1e-9);
    // Crossing and touching.
    for h in [0.5, 0.999, 1.0, 0.0] {
        let pl = Plane { origin: [0.0, 0.0, h], normal: [0.0, 0.0, 1.0] };
        let d = distance_surface_plane(&s, &pl, &opts, &mut stats).unwrap();
        assert_eq!(d.distance, 0.0, "h {h}");
        assert!(d.intersects);
        let (a, _) = d.closest.unwrap();
        assert!((a.point[2] - h).abs() <= 1e-8, "h {h}: {:?}", a.point);
    }
}

#[test]
fn sphere_octant_against_a_tilted_plane() {
    let p = octant();
    let s = p.kernel();
    let opts = QueryOptions::with_tolerance(1e-9);
    let n = unit(&[1.0, 1.0, 1.0]);
    // Plane n·x = 2: the closest point is n itself (an interior max of n·x - 2).
    let pl = Plane { origin: [2.0 * n[0], 2.0 * n[1], 2.0 * n[2]], normal: [1.0, 1.0, 1.0] };
    let mut stats = QueryStats::default();
    let e = extrema_surface_plane(&s, &pl, &opts, &mut stats).unwrap();
    let interior: Vec<_> = e.extrema.iter().filter(|x| x.kind == Some(ExtremumKind::Max)).collect();
    assert_eq!(interior.len(), 1, "{:?}", e.extrema);
    for c in 0..3 {
        assert!((interior[0].point[c] - n[c]).abs() <= 1e-8);
    }
    assert!((signed(&pl, &e.max.point) + 1.0).abs() <= 1e-9);
    let d = distance_surface_plane(&s, &pl, &opts, &mut stats).unwrap();
    assert!((d.distance - 1.0).abs() <= 1e-9);
    // Plane n·x = 0.9: crossing inside with no ... the edges cross too.
    let pl = Plane { origin: [0.9 * n[0], 0.9 * n[1], 0.9 * n[2]], normal: [1.0, 1.0, 1.0] };
    let d = distance_surface_plane(&s, &pl, &opts, &mut stats).unwrap();
    assert_eq!(d.distance, 0.0);
    assert!(signed(&pl, &d.closest.unwrap().0.point).abs() <= 1e-8);
    // Plane n·x = 0.99: a closed crossing loop inside, the edges (max n·x =
    // √2/√3 ≈ 0.816 on the edges) all below it.
    let pl = Plane { origin: [0.99 * n[0], 0.99 * n[1], 0.99 * n[2]], normal: [1.0, 1.0, 1.0] };
    let d = distance_surface_plane(&s, &pl, &opts, &mut stats).unwrap();
    assert_eq!(d.distance, 0.0);
    assert!(d.intersects);
    assert!(signed(&pl, &d.closest.unwrap().0.point).abs() <= 1e-8);
}

#[test]
fn flat_patch_parallel_to_the_plane() {
    // A biquadratic flat patch at z = 2 (rational weights) over z = 0.
    let pts: Vec<Vec<V3>> = (0..3).map(|i| (0..3).map(|j| [i as f64 * 0.5, j as f64 * 0.5 + 0.1 * i as f64, 2.0]).collect()).collect();
    let w = vec![vec![1.0, 2.0, 0.5], vec![3.0, 1.0, 1.0], vec![0.7, 1.2, 4.0]];
    let p = RefPatch { pts, w };
    let s = p.kernel();
    let opts = QueryOptions::with_tolerance(1e-9 * p.size());
    let mut stats = QueryStats::default();
    for (origin, normal, want) in [([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 2.0), ([0.0, 0.0, 5.0], [0.0, 0.0, -3.0], 3.0)] {
        let pl = Plane { origin, normal };
        let e = extrema_surface_plane(&s, &pl, &opts, &mut stats).unwrap();
        assert!(e.extrema.len() <= 1, "the face is reported once at most: {:?}", e.extrema);
        if let Some(x) = e.extrema.first() {
            assert!(x.param_interval.is_some());
        }
        assert!((signed(&pl, &e.min.point).abs() - want).abs() <= 1e-9);
        assert!((signed(&pl, &e.max.point).abs() - want).abs() <= 1e-9);
        let d = distance_surface_plane(&s, &pl, &opts, &mut stats).unwrap();
        assert!((d.distance - want).abs() <= 1e-9, "{}", d.distance);
        assert!(!d.intersects);
    }
    // The plane through the patch: it lies in the plane.
    let pl = Plane { origin: [0.0, 0.0, 2.0], normal: [0.0, 0.0, 1.0] };
    let d = distance_surface_plane(&s, &pl, &opts, &mut stats).unwrap();
    assert_eq!(d.distance, 0.0);
    assert!(d.intersects);
    // A bilinear polynomial patch parallel to the plane.
    let p =
        RefPatch { pts: vec![vec![[0.0, 0.0, 1.0], [0.0, 1.0, 1.0]], vec![[1.0, 0.0, 1.0], [1.0, 1.0, 1.0]]], w: vec![vec![1.0; 2]; 2] };
    let s = p.kernel();
    let pl = Plane { origin: [0.0, 0.0, 0.0], normal: [0.0, 0.0, 1.0] };
    let e = extrema_surface_plane(&s, &pl, &opts, &mut stats).unwrap();
    assert!(e.extrema.len() <= 1);
    let d = distance_surface_plane(&s, &pl, &opts, &mut stats).unwrap();
    assert!((d.distance - 1.0).abs() <= 1e-9);
}

#[test]
fn a_surface_of_several_patches_answers_as_the_whole() {
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    for _ in 0..10 {
        let p = random_patch(&mut rng, 2, 3);
        let whole = RationalBezierSurface::new(&p.pts, Some(&p.w));
        let split = Surface::new(vec![
            SurfacePatch { bezier: whole.restrict(0.0, 0.4, 0.0, 1.0), u_range: [0.0, 0.4], v_range: [0.0, 1.0] },
            SurfacePatch { bezier: whole.restrict(0.4, 1.0, 0.0, 0.7), u_range: [0.4, 1.0], v_range: [0.0, 0.7] },
            SurfacePatch { bezier: whole.restrict(0.4, 1.0, 0.7, 1.0), u_range: [0.4, 1.0], v_range: [0.7, 1.0] },
        ]);
        let normal: V3 = [rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)];
        let origin: V3 = [rng.gen_range(-1.5..1.5), rng.gen_range(-1.5..1.5), rng.gen_range(-1.5..1.5)];
        let pl = Plane { origin, normal };
        let size = p.size();
        let opts = QueryOptions::with_tolerance(1e-9 * size);
        let mut stats = QueryStats::default();
        let a = extrema_surface_plane(&Surface::from_bezier(whole.clone()), &pl, &opts, &mut stats).unwrap();
        let b = extrema_surface_plane(&split, &pl, &opts, &mut stats).unwrap();
        assert!((signed(&pl, &a.min.point) - signed(&pl, &b.min.point)).abs() <= 1e-6 * size);
        assert!((signed(&pl, &a.max.point) - signed(&pl, &b.max.point)).abs() <= 1e-6 * size);
        // Surface parameters: the split's places evaluate on the whole patch.
        for x in b.extrema.iter().chain([&b.min, &b.max]) {
            let q = p.jet(x.param[0], x.param[1])[0];
            assert!(dot(&sub(&q, &x.point), &sub(&q, &x.point)).sqrt() <= 1e-8 * size, "param {:?}", x.param);
        }
        let da = distance_surface_plane(&Surface::from_bezier(whole), &pl, &opts, &mut stats).unwrap();
        let db = distance_surface_plane(&split, &pl, &opts, &mut stats).unwrap();
        assert!((da.distance - db.distance).abs() <= 1e-6 * size);
        assert_eq!(da.intersects, db.intersects);
    }
}

#[test]
fn cylinder_parallel_to_the_plane_has_a_line_of_maxima() {
    // y² + z² = 1 for x in [0, 2], the arc from 45° to 135° (top at v = 1/2).
    let s2 = std::f64::consts::FRAC_1_SQRT_2;
    let arc = [[s2, s2], [0.0, 2.0 * s2], [-s2, s2]];
    let pts: Vec<Vec<V3>> = (0..2).map(|i| arc.iter().map(|a| [2.0 * i as f64, a[0], a[1]]).collect()).collect();
    let w = vec![vec![1.0, s2, 1.0]; 2];
    let p = RefPatch { pts, w };
    let s = p.kernel();
    let opts = QueryOptions::with_tolerance(1e-9 * p.size());
    let mut stats = QueryStats::default();
    let pl = Plane { origin: [0.0, 0.0, 1.25], normal: [0.0, 0.0, 1.0] };
    let e = extrema_surface_plane(&s, &pl, &opts, &mut stats).unwrap();
    assert_eq!(e.extrema.len(), 1, "{:?}", e.extrema);
    let x = &e.extrema[0];
    assert_eq!(x.kind, Some(ExtremumKind::Max));
    assert_eq!(x.param_interval, Some([0.0, 1.0]));
    assert!((x.param[1] - 0.5).abs() <= 1e-6 && (x.point[2] - 1.0).abs() <= 1e-9);
    let d = distance_surface_plane(&s, &pl, &opts, &mut stats).unwrap();
    assert!((d.distance - 0.25).abs() <= 1e-9);
    let (a, b) = d.closest.unwrap();
    assert!((a.point[2] - 1.0).abs() <= 1e-9 && (b.point[2] - 1.25).abs() <= 1e-12);
}

#[test]
fn disjoint_patches_on_either_side_do_not_meet() {
    // Two bilinear patches, at z in [0.5, 0.8] and z in [-1.0, -0.3], apart.
    let quad = |z0: f64, z1: f64, x: f64| -> RationalBezierSurface {
        let pts = vec![vec![[x, 0.0, z0], [x, 1.0, z0]], vec![[x + 1.0, 0.0, z1], [x + 1.0, 1.0, z1]]];
        RationalBezierSurface::new(&pts, None)
    };
    let s = Surface::new(vec![
        SurfacePatch { bezier: quad(0.5, 0.8, 0.0), u_range: [0.0, 1.0], v_range: [0.0, 1.0] },
        SurfacePatch { bezier: quad(-0.3, -1.0, 3.0), u_range: [1.0, 2.0], v_range: [0.0, 1.0] },
    ]);
    let pl = Plane { origin: [0.0; 3], normal: [0.0, 0.0, 1.0] };
    let opts = QueryOptions::with_tolerance(1e-9);
    let mut stats = QueryStats::default();
    let d = distance_surface_plane(&s, &pl, &opts, &mut stats).unwrap();
    assert!((d.distance - 0.3).abs() <= 1e-12, "{d:?}");
    assert!(!d.intersects);
    let (a, _) = d.closest.unwrap();
    // The whole edge u = 1 (local u = 0 of the second patch) is closest.
    assert!(a.param[0] == 1.0 && (a.point[2] + 0.3).abs() <= 1e-12, "{a:?}");
    let e = extrema_surface_plane(&s, &pl, &opts, &mut stats).unwrap();
    assert!((e.min.point[2] + 1.0).abs() <= 1e-12 && (e.max.point[2] - 0.8).abs() <= 1e-12);
}
