//! Surface-point kernels (`distance`, `extrema`) against independent
//! references written here.
//!
//! Nothing here calls the code under test to make an expected answer:
//! patches are evaluated by direct Bernstein sums (no de Casteljau, no
//! Bernstein2), derivatives by the basis derivatives and the quotient rule,
//! and the reference minimum is found by dense (u, v) grid sampling, every
//! grid local minimum polished by a projected Newton descent on D = |S - q|²,
//! the grid refined until the answer stops changing. Closed forms: the
//! exact unit-sphere octant (a rational biquadratic patch with a pole,
//! distance | |p| - 1 |), planes, a cylinder and a saddle.
//!
//! Conventions: tolerance = 1e-9 × the diagonal of the control box
//! (FORMAT.md's default), "size" that diagonal; an answer is wrong when its
//! distance is off by more than 1e-6 × size (the workloads README's rule).
//! Random cases are seeded (ChaCha8) so a failure reproduces exactly.

use bezclip::bernstein::bivariate::{tensor, Bernstein2};
use bezclip::bernstein::Bernstein;
use bezclip::clip::bivariate::{find_common_zeros, BivariateOptions, ZeroKind};
use bezclip::query::distance::distance_surface_point::{closest_points_surface_point, distance_surface_point};
use bezclip::query::extrema::extrema_surface_point::extrema_surface_point;
use bezclip::query::{ExtremumKind, QueryOptions, QueryStats};
use bezclip::shape::Shape;
use bezclip::surface::{RationalBezierSurface, Surface, SurfacePatch};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

mod support;
use support::{dist, dot, norm, sub};

type V3 = [f64; 3];

// ---------------------------------------------------------------------------
// The reference: a patch by direct sums.

/// C(n, k).
fn choose(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

/// (B_k^n(t), dB/dt, d²B/dt²) for k = 0..n, from the power form.
fn basis(n: usize, t: f64) -> Vec<[f64; 3]> {
    let s = 1.0 - t;
    let pw = |x: f64, e: i64| if e < 0 { 0.0 } else { x.powi(e as i32) };
    (0..=n)
        .map(|k| {
            let (k_, n_) = (k as i64, n as i64);
            let c = choose(n, k);
            let b = c * pw(t, k_) * pw(s, n_ - k_);
            // d/dt t^k s^(n-k) = k t^(k-1) s^(n-k) - (n-k) t^k s^(n-k-1)
            let d = c * (k as f64 * pw(t, k_ - 1) * pw(s, n_ - k_) - (n - k) as f64 * pw(t, k_) * pw(s, n_ - k_ - 1));
            let kk = k as f64;
            let nk = (n - k) as f64;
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

/// Value and derivatives of S at (u, v): (S, S_u, S_v, S_uu, S_uv, S_vv).
type Jet = [V3; 6];

impl RefPatch {
    fn new(pts: Vec<Vec<V3>>, w: Option<Vec<Vec<f64>>>) -> Self {
        let w = w.unwrap_or_else(|| pts.iter().map(|r| vec![1.0; r.len()]).collect());
        Self { pts, w }
    }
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
        dist(&lo, &hi)
    }
    fn jet(&self, u: f64, v: f64) -> Jet {
        let bu = basis(self.m(), u);
        let bv = basis(self.n(), v);
        // Homogeneous N (3) and W with derivatives (index: 0 val, 1 u, 2 v, 3 uu, 4 uv, 5 vv).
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
    fn eval(&self, u: f64, v: f64) -> V3 {
        self.jet(u, v)[0]
    }
}

/// D = |S - q|², its gradient and Hessian at (u, v).
fn d_jet(p: &RefPatch, q: &V3, u: f64, v: f64) -> (f64, [f64; 2], [[f64; 2]; 2]) {
    let j = p.jet(u, v);
    let r = sub(&j[0], q);
    let g = [2.0 * dot(&j[1], &r), 2.0 * dot(&j[2], &r)];
    let h = [
        [2.0 * (dot(&j[1], &j[1]) + dot(&j[3], &r)), 2.0 * (dot(&j[1], &j[2]) + dot(&j[4], &r))],
        [2.0 * (dot(&j[1], &j[2]) + dot(&j[4], &r)), 2.0 * (dot(&j[2], &j[2]) + dot(&j[5], &r))],
    ];
    (dot(&r, &r), g, h)
}

/// A projected Newton descent on D over [0, 1]² from (u, v): the local
/// minimum (u, v, D). Bound-constrained: a coordinate at a bound whose
/// gradient pushes outward is frozen; Newton on the free ones when the
/// reduced Hessian is positive definite, else steepest descent; every step
/// backtracked until D decreases.
fn descend(p: &RefPatch, q: &V3, mut u: f64, mut v: f64) -> (f64, f64, f64) {
    let mut d = d_jet(p, q, u, v).0;
    for _ in 0..200 {
        let (d0, g, h) = d_jet(p, q, u, v);
        d = d0;
        let x = [u, v];
        let free: Vec<bool> = (0..2).map(|k| !((x[k] <= 0.0 && g[k] > 0.0) || (x[k] >= 1.0 && g[k] < 0.0))).collect();
        let mut step = [0.0; 2];
        let idx: Vec<usize> = (0..2).filter(|&k| free[k]).collect();
        if idx.is_empty() {
            break;
        }
        let newton = if idx.len() == 2 {
            let det = h[0][0] * h[1][1] - h[0][1] * h[1][0];
            if h[0][0] > 0.0 && det > 0.0 {
                step = [-(h[1][1] * g[0] - h[0][1] * g[1]) / det, -(-h[1][0] * g[0] + h[0][0] * g[1]) / det];
                true
            } else {
                false
            }
        } else {
            let k = idx[0];
            if h[k][k] > 0.0 {
                step[k] = -g[k] / h[k][k];
                true
            } else {
                false
            }
        };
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
            let nd = d_jet(p, q, nu, nv).0;
            if nd < d || (nd == d && (nu, nv) == (u, v)) {
                let small = (nu - u).abs() < 1e-16 && (nv - v).abs() < 1e-16;
                u = nu;
                v = nv;
                d = nd;
                moved = !small;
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

/// Grid coordinates: n uniform intervals, plus lines at 10^-e from 0 and 1
/// (e = 1..10): rational patches with weights far apart move most near
/// their edges (a boundary layer a uniform grid steps over).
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

/// The reference global minimum of |S - q| over the patch: grid local minima
/// (every grid point no higher than its neighbours, on the grid of
/// [`grid_coords`]), each polished by [`descend`]; n doubled from 32 until
/// two levels agree to 1e-12 × size (at most 512). Returns (distance, u, v).
fn reference_min(p: &RefPatch, q: &V3) -> (f64, f64, f64) {
    let size = p.size();
    let mut last: Option<(f64, f64, f64)> = None;
    let mut n = 32usize;
    loop {
        let t = grid_coords(n);
        let k = t.len();
        let grid: Vec<Vec<f64>> = t.iter().map(|&u| t.iter().map(|&v| dist(&p.eval(u, v), q)).collect()).collect();
        let mut best = (f64::INFINITY, 0.0, 0.0);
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
                if !local {
                    continue;
                }
                let (u, v, d2) = descend(p, q, t[i], t[j]);
                let d = d2.max(0.0).sqrt();
                if d < best.0 {
                    best = (d, u, v);
                }
            }
        }
        if let Some(l) = last {
            if (l.0 - best.0).abs() <= 1e-12 * size || n >= 512 {
                return if l.0 < best.0 { l } else { best };
            }
        }
        last = Some(best);
        n *= 2;
    }
}

// ---------------------------------------------------------------------------
// Calling the kernels.

fn opts_for(size: f64) -> QueryOptions {
    QueryOptions::with_tolerance(1e-9 * size)
}

fn kernel_distance(s: &Surface, q: &V3, tol: f64) -> (f64, Vec<f64>, V3, QueryStats) {
    let mut stats = QueryStats::default();
    let r = distance_surface_point(s, q, &QueryOptions::with_tolerance(tol), &mut stats)
        .unwrap_or_else(|e| panic!("distance failed at {q:?}: {e}"));
    let (a, _) = r.closest.clone().expect("a closest pair");
    (r.distance, a.param.to_vec(), a.point, stats)
}

// ---------------------------------------------------------------------------
// Closed forms.

/// The exact octant of the unit sphere as a rational biquadratic patch
/// (u runs from the equator to the pole, where the row collapses).
fn octant() -> RefPatch {
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let arc = [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
    let aw = [1.0, s, 1.0];
    let pts: Vec<Vec<V3>> = (0..3)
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
    let w: Vec<Vec<f64>> = (0..3).map(|i| (0..3).map(|j| aw[i] * aw[j]).collect()).collect();
    RefPatch::new(pts, Some(w))
}

#[test]
fn octant_distance_is_the_radial_gap() {
    let oct = octant();
    let s = oct.kernel();
    let size = oct.size();
    let tol = 1e-9 * size;
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for k in 0..300 {
        // Directions inside the octant, radii from 0.01 to 3.
        let dir = loop {
            let d: V3 = [rng.gen_range(0.0..1.0), rng.gen_range(0.0..1.0), rng.gen_range(0.0..1.0)];
            if norm(&d) > 1e-3 {
                break d;
            }
        };
        let r = if k % 3 == 0 { rng.gen_range(0.01..1.0) } else { rng.gen_range(0.5..3.0) };
        let q = [dir[0] / norm(&dir) * r, dir[1] / norm(&dir) * r, dir[2] / norm(&dir) * r];
        let (d, _, point, _) = kernel_distance(&s, &q, tol);
        let want = (norm(&q) - 1.0).abs();
        let want = if want <= tol { 0.0 } else { want };
        assert!((d - want).abs() <= tol, "q={q:?}: {d} vs {want}");
        assert!((norm(&point) - 1.0).abs() < 1e-12 && (dist(&point, &q) - d).abs() <= 2.0 * tol, "{point:?}");
    }
}

/// Minimizers placed exactly on the lines of the screening quadtree
/// (parameters k/16, k/32), where a cell's minimum of D sits on its face
/// and the neighbour holds the stationary point: the radial gap, and the
/// closest place at the radial projection (within ten tolerances).
#[test]
fn octant_minima_on_the_screening_grid_lines() {
    let oct = octant();
    let s = oct.kernel();
    let tol = 1e-9 * oct.size();
    for (i, j) in [(1, 1), (8, 4), (8, 8), (4, 12), (12, 3), (5, 16), (16, 7), (3, 9)] {
        for scale in [0.25, 0.6, 1.4, 2.5] {
            let (u, v) = (i as f64 / 32.0, j as f64 / 16.0);
            let foot = oct.eval(u, v);
            let q = [foot[0] * scale, foot[1] * scale, foot[2] * scale];
            let (d, _, point, _) = kernel_distance(&s, &q, tol);
            let want = (scale - 1.0f64).abs();
            assert!((d - want).abs() <= tol, "({u}, {v}) x {scale}: {d} vs {want}");
            assert!(dist(&point, &foot) <= 10.0 * tol, "({u}, {v}) x {scale}: {point:?} vs {foot:?}");
        }
    }
}

#[test]
fn octant_center_is_detected_and_exact() {
    let s = octant().kernel();
    let mut stats = QueryStats::default();
    let c = closest_points_surface_point(&s, &[0.0, 0.0, 0.0], &opts_for(3f64.sqrt()), &mut stats).unwrap();
    assert_eq!(c.distance, 1.0);
    assert!(c.uniform, "f and g vanish identically: every point is closest");
    assert!(stats.subdivisions < 64, "{stats:?}");
    let mut stats = QueryStats::default();
    let e = extrema_surface_point(&s, &[0.0, 0.0, 0.0], &opts_for(3f64.sqrt()), &mut stats).unwrap();
    assert_eq!(e.extrema.len(), 1, "{:?}", e.extrema);
    assert!(e.extrema[0].param_interval.is_some());
}

#[test]
fn octant_pole_and_axis() {
    let s = octant().kernel();
    let tol = 1e-9 * 3f64.sqrt();
    for z in [0.3, 1.0, 1.7, 2.5] {
        let (d, _, point, st) = kernel_distance(&s, &[0.0, 0.0, z], tol);
        let want = (z - 1.0f64).abs();
        assert!((d - if want <= tol { 0.0 } else { want }).abs() <= tol, "z={z}: {d} vs {want}");
        assert!(dist(&point, &[0.0, 0.0, 1.0]) <= 1e-6, "{point:?}");
        assert!(st.subdivisions < 200, "{st:?}");
    }
}

// ---------------------------------------------------------------------------
// The shared workloads.

struct Workload {
    surfaces: std::collections::BTreeMap<String, Surface>,
    points: std::collections::BTreeMap<String, V3>,
    queries: Vec<(String, String, String)>,
    expected: Vec<(f64, f64)>,
    tolerance: f64,
}

fn load_workload(name: &str) -> Option<Workload> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/workloads");
    let text = std::fs::read_to_string(dir.join(format!("{name}.json"))).ok()?;
    let expected = std::fs::read_to_string(dir.join(format!("{name}.expected.json"))).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let e: serde_json::Value = serde_json::from_str(&expected).unwrap();
    // The document reader builds the shapes (queries checked apart: the
    // surface pair may not be routed yet).
    let mut shapes_only = v.clone();
    shapes_only["queries"] = serde_json::json!([]);
    let doc = bezclip::document::parse_value(&shapes_only).unwrap_or_else(|e| panic!("{name}: {:?}", e.lines()));
    let mut surfaces = std::collections::BTreeMap::new();
    let mut points = std::collections::BTreeMap::new();
    for (k, s) in doc.shapes {
        match s {
            Shape::Surface(s) => {
                surfaces.insert(k, s);
            }
            Shape::Point(p) => {
                points.insert(k, p.at);
            }
            _ => {}
        }
    }
    let queries = v["queries"]
        .as_array()
        .unwrap()
        .iter()
        .map(|q| (q["id"].as_str().unwrap().to_string(), q["a"].as_str().unwrap().to_string(), q["b"].as_str().unwrap().to_string()))
        .collect();
    let expected =
        e["results"].as_array().unwrap().iter().map(|r| (r["distance"].as_f64().unwrap(), r["bench"]["size"].as_f64().unwrap())).collect();
    Some(Workload { surfaces, points, queries, expected, tolerance: doc.tolerance })
}

fn median(mut x: Vec<f64>) -> f64 {
    x.sort_by(|a, b| a.total_cmp(b));
    if x.is_empty() {
        return f64::NAN;
    }
    x[x.len() / 2]
}

/// Runs a workload through the kernel: (wrong answers, report line).
fn run_workload(name: &str) -> Option<(usize, String)> {
    let w = load_workload(name)?;
    let opts = QueryOptions::with_tolerance(w.tolerance);
    let mut wrong = Vec::new();
    let mut micros = Vec::new();
    let mut subdivisions = Vec::new();
    let mut clips = Vec::new();
    for (k, (id, a, b)) in w.queries.iter().enumerate() {
        let s = &w.surfaces[a];
        let q = &w.points[b];
        let mut stats = QueryStats::default();
        let t0 = Instant::now();
        let r = distance_surface_point(s, q, &opts, &mut stats).unwrap_or_else(|e| panic!("{id}: {e}"));
        micros.push(t0.elapsed().as_secs_f64() * 1e6);
        subdivisions.push(stats.subdivisions as f64);
        clips.push(stats.clips as f64);
        let (want, size) = w.expected[k];
        if (r.distance - want).abs() > 1e-6 * size {
            wrong.push(format!("{id}: {} vs {want}", r.distance));
        }
    }
    let line = format!(
        "{name}: {} queries, {} wrong, median {:.1} µs, median subdivisions {}, median clips {}, max subdivisions {}",
        w.queries.len(),
        wrong.len(),
        median(micros),
        median(subdivisions.clone()),
        median(clips),
        subdivisions.iter().fold(0.0f64, |m, x| m.max(*x))
    );
    for l in wrong.iter().take(20) {
        eprintln!("  {l}");
    }
    Some((wrong.len(), line))
}

#[test]
fn workload_w3_point_bicubic() {
    let Some((wrong, line)) = run_workload("w3_point_bicubic") else { return };
    println!("{line}");
    assert_eq!(wrong, 0, "{line}");
}

#[test]
fn workload_w4_point_octant() {
    let Some((wrong, line)) = run_workload("w4_point_octant") else { return };
    println!("{line}");
    assert_eq!(wrong, 0, "{line}");
}

// ---------------------------------------------------------------------------
// Random rational patches against the sampled reference.

fn random_patch(rng: &mut ChaCha8Rng, m: usize, n: usize, weights: bool) -> RefPatch {
    // A wavy graph-like patch over [0, 2]² with random heights and jitter.
    let pts: Vec<Vec<V3>> = (0..=m)
        .map(|i| {
            (0..=n)
                .map(|j| {
                    let x = 2.0 * i as f64 / m.max(1) as f64 + rng.gen_range(-0.2..0.2);
                    let y = 2.0 * j as f64 / n.max(1) as f64 + rng.gen_range(-0.2..0.2);
                    [x, y, rng.gen_range(-1.0..1.0)]
                })
                .collect()
        })
        .collect();
    let w = if weights {
        // log-uniform in [1e-2, 1e2]
        Some((0..=m).map(|_| (0..=n).map(|_| 10f64.powf(rng.gen_range(-2.0..2.0))).collect()).collect())
    } else {
        None
    };
    RefPatch::new(pts, w)
}

/// A query point for a patch: near the surface, far from it, on it.
fn random_query(rng: &mut ChaCha8Rng, p: &RefPatch, kind: usize) -> V3 {
    let (u, v) = (rng.gen_range(0.0..1.0), rng.gen_range(0.0..1.0));
    let s = p.eval(u, v);
    let off = |r: f64, rng: &mut ChaCha8Rng| -> V3 { [rng.gen_range(-r..r), rng.gen_range(-r..r), rng.gen_range(-r..r)] };
    match kind % 4 {
        0 => s,
        1 => {
            let o = off(0.3, rng);
            [s[0] + o[0], s[1] + o[1], s[2] + o[2]]
        }
        2 => {
            let o = off(3.0, rng);
            [1.0 + o[0], 1.0 + o[1], o[2]]
        }
        _ => {
            // Outside the parameter square's image: minima on edges and corners.
            [rng.gen_range(-1.5..3.5), rng.gen_range(-1.5..3.5), rng.gen_range(-0.5..0.5)]
        }
    }
}

/// Compares the kernel with the reference on one (patch, point): the
/// distance within 1e-6·size, the reported point on the surface at its
/// parameters, and its distance the reported one.
fn check_against_reference(p: &RefPatch, q: &V3, label: &str, where_: &mut [usize; 3]) -> Result<QueryStats, String> {
    let size = p.size();
    let tol = 1e-9 * size;
    let (d, param, point, stats) = kernel_distance(&p.kernel(), q, tol);
    let (want, ru, rv) = reference_min(p, q);
    let on_side = |t: f64| t == 0.0 || t == 1.0;
    where_[on_side(ru) as usize + on_side(rv) as usize] += 1;
    let on = p.eval(param[0], param[1]);
    if dist(&on, &point) > 1e-9 * size {
        return Err(format!("{label}: point {point:?} is not S{param:?} = {on:?}"));
    }
    // A kernel distance below the reference's, at a point that the
    // reference's own evaluation puts on the patch at that distance and
    // from which the reference's descent stays at that distance, is a
    // minimum the sampled reference missed (with weights near 1e-2 and 1e2
    // a grid can step over a narrow basin): the reference is then an upper
    // bound only. Any other difference is a failure.
    let reference_missed = d < want - 1e-6 * size && (dist(&on, q) - d).abs() <= 2.0 * tol && {
        let (_, _, d2) = descend(p, q, param[0], param[1]);
        (d2.max(0.0).sqrt() - d).abs() <= 1e-6 * size
    };
    if (d - want).abs() > 1e-6 * size && !(want <= tol && d == 0.0) && !reference_missed {
        return Err(format!("{label}: distance {d} vs reference {want} at ({ru}, {rv}); kernel at {param:?}"));
    }
    if d > 0.0 && (dist(&point, q) - d).abs() > 2.0 * tol {
        return Err(format!("{label}: |point - q| = {} but distance {d}", dist(&point, q)));
    }
    Ok(stats)
}

#[test]
fn random_rational_patches_match_the_reference() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x5EED_5AFA);
    let mut failures = Vec::new();
    let mut cases = 0;
    // Where the reference minimum lies: interior, on an edge, at a corner.
    let mut where_ = [0usize; 3];
    for case in 0..400 {
        let (m, n) = (1 + case % 4, 1 + (case / 4) % 4);
        let rational = case % 5 != 0;
        let p = random_patch(&mut rng, m, n, rational);
        for k in 0..2 {
            let q = random_query(&mut rng, &p, case + k);
            cases += 1;
            if let Err(e) = check_against_reference(&p, &q, &format!("case {case}.{k} ({m},{n}) rational {rational}"), &mut where_) {
                failures.push(e);
            }
        }
    }
    println!("{cases} cases; minima interior, on edges, at corners: {where_:?}");
    assert!(where_.iter().all(|&k| k >= 50), "too few of one kind: {where_:?}");
    assert!(failures.is_empty(), "{} of {cases} differ:\n{}", failures.len(), failures.join("\n"));
}

/// Degree 5 in u or v (with 1 to 5 in the other), rational with weights in
/// [1e-2, 1e2] or polynomial: the nets of D are of degree 10 there, rows of
/// 11 values that the toolkit handles at any length (not the unrolled
/// lengths of bicubics), against the same dense reference.
#[test]
fn random_degree_five_patches_match_the_reference() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x5EED_0005);
    let mut failures = Vec::new();
    let mut where_ = [0usize; 3];
    let mut cases = 0;
    for case in 0..120 {
        let k = 1 + case % 5;
        let (m, n) = if case % 2 == 0 { (5, k) } else { (k, 5) };
        let p = random_patch(&mut rng, m, n, case % 4 != 0);
        let q = random_query(&mut rng, &p, case);
        cases += 1;
        if let Err(e) = check_against_reference(&p, &q, &format!("case {case} ({m},{n})"), &mut where_) {
            failures.push(e);
        }
    }
    println!("{cases} cases; minima interior, on edges, at corners: {where_:?}");
    assert!(where_.iter().all(|&k| k >= 10), "too few of one kind: {where_:?}");
    assert!(failures.is_empty(), "{} of {cases} differ:\n{}", failures.len(), failures.join("\n"));
}

// ---------------------------------------------------------------------------
// Planes, cylinders, saddles.

/// The square [0, 1]² × {0} as a bilinear patch, optionally with weights
/// (a rational bilinear patch of a planar quadrilateral is the same square,
/// reparametrized).
fn square(weights: Option<Vec<Vec<f64>>>) -> RefPatch {
    let pts = vec![vec![[0.0, 0.0, 0.0], [0.0, 1.0, 0.0]], vec![[1.0, 0.0, 0.0], [1.0, 1.0, 0.0]]];
    RefPatch::new(pts, weights)
}

#[test]
fn planes_interior_edge_and_corner_minima() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for p in [square(None), square(Some(vec![vec![1.0, 5.0], vec![0.2, 2.0]]))] {
        let s = p.kernel();
        let tol = 1e-9 * p.size();
        for _ in 0..200 {
            let q: V3 = [rng.gen_range(-1.0..2.0), rng.gen_range(-1.0..2.0), rng.gen_range(-1.0..1.0)];
            let dx = (-q[0]).max(q[0] - 1.0).max(0.0);
            let dy = (-q[1]).max(q[1] - 1.0).max(0.0);
            let want = (dx * dx + dy * dy + q[2] * q[2]).sqrt();
            let (d, _, point, _) = kernel_distance(&s, &q, tol);
            assert!((d - want).abs() <= tol, "{q:?}: {d} vs {want}");
            let foot = [q[0].clamp(0.0, 1.0), q[1].clamp(0.0, 1.0), 0.0];
            assert!(dist(&point, &foot) <= 1e-7, "{q:?}: {point:?} vs {foot:?}");
        }
    }
}

/// A quarter cylinder x² + y² = 1, x, y >= 0, z in [0, 2]: u (degree 2,
/// rational) runs around the axis, v (degree 1) along it.
fn cylinder() -> RefPatch {
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let arc = [[1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let pts: Vec<Vec<V3>> = arc.iter().map(|a| vec![[a[0], a[1], 0.0], [a[0], a[1], 2.0]]).collect();
    let w = vec![vec![1.0, 1.0], vec![s, s], vec![1.0, 1.0]];
    RefPatch::new(pts, Some(w))
}

#[test]
fn cylinder_distance_and_axis() {
    let c = cylinder();
    let s = c.kernel();
    let tol = 1e-9 * c.size();
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    for _ in 0..200 {
        let (a, r, z) = (rng.gen_range(0.0..std::f64::consts::FRAC_PI_2), rng.gen_range(0.0..3.0), rng.gen_range(0.0..2.0));
        let q = [r * a.cos(), r * a.sin(), z];
        let want = (r - 1.0f64).abs();
        let (d, _, _, _) = kernel_distance(&s, &q, tol);
        assert!((d - if want <= tol { 0.0 } else { want }).abs() <= tol, "{q:?}: {d} vs {want}");
    }
    // On the axis every point of a circle is closest: f ≡ 0 (D depends on z only).
    for (z, want) in [(0.7, 1.0), (2.0, 1.0), (-1.0, 2f64.sqrt()), (3.5, (1.0f64 + 2.25).sqrt())] {
        let mut stats = QueryStats::default();
        let c = closest_points_surface_point(&s, &[0.0, 0.0, z], &QueryOptions::with_tolerance(tol), &mut stats).unwrap();
        assert!((c.distance - want).abs() <= tol, "z={z}: {} vs {want}", c.distance);
        assert_eq!(c.places[0].param[0], 0.0, "the first of the equal ones: {:?}", c.places);
        assert!(stats.subdivisions < 16, "{stats:?}");
        let mut stats = QueryStats::default();
        let e = extrema_surface_point(&s, &[0.0, 0.0, z], &QueryOptions::with_tolerance(tol), &mut stats).unwrap();
        if (0.0..2.0).contains(&z) && z > 0.0 {
            assert_eq!(e.extrema.len(), 1, "z={z}: {:?}", e.extrema);
            assert_eq!(e.extrema[0].param_interval, Some([0.0, 1.0]));
            assert_eq!(e.extrema[0].kind, Some(ExtremumKind::Min));
            assert!((e.extrema[0].param[1] - z / 2.0).abs() < 1e-9, "{:?}", e.extrema[0]);
        }
        assert!((dist(&e.min.point, &[0.0, 0.0, z]) - want).abs() <= 2.0 * tol);
    }
}

/// z = x² - y² over [-1, 1]², x = 2u - 1, y = 2v - 1 (biquadratic).
fn saddle() -> RefPatch {
    let t = [-1.0, 0.0, 1.0];
    let a = [1.0, -1.0, 1.0];
    let pts = (0..3).map(|i| (0..3).map(|j| [t[i], t[j], a[i] - a[j]]).collect()).collect();
    RefPatch::new(pts, None)
}

#[test]
fn saddle_surface_extrema_and_equal_minima() {
    // From q = (0, 0, 1): D = x² + y² + (x² - y² - 1)². Stationary points:
    // (0, 0) a saddle (D = 1 - x² + 3y² + ...), (±1/√2, 0) two equal minima
    // (D = 3/4). On the boundary the maximum is D = 5 at (0, ±1).
    let p = saddle();
    let s = p.kernel();
    let q = [0.0, 0.0, 1.0];
    let opts = opts_for(p.size());
    let mut stats = QueryStats::default();
    let e = extrema_surface_point(&s, &q, &opts, &mut stats).unwrap();
    let h = 0.5 / 2f64.sqrt();
    let want = [(0.5 - h, 0.5, ExtremumKind::Min), (0.5, 0.5, ExtremumKind::Saddle), (0.5 + h, 0.5, ExtremumKind::Min)];
    assert_eq!(e.extrema.len(), 3, "{:?}", e.extrema);
    for (got, w) in e.extrema.iter().zip(want) {
        assert!((got.param[0] - w.0).abs() < 1e-9 && (got.param[1] - w.1).abs() < 1e-9, "{got:?} vs {w:?}");
        assert_eq!(got.kind, Some(w.2), "{got:?}");
    }
    assert!((dist(&e.min.point, &q) - 0.75f64.sqrt()).abs() < 1e-12);
    assert!((dist(&e.max.point, &q) - 5f64.sqrt()).abs() < 1e-12, "{:?}", e.max);
    assert!((e.max.param[0] - 0.5).abs() < 1e-9 && (e.max.param[1] == 0.0 || e.max.param[1] == 1.0), "{:?}", e.max);
    // distance: the two equal minima, the first (smaller u) reported.
    let c = closest_points_surface_point(&s, &q, &opts, &mut stats).unwrap();
    assert_eq!(c.places.len(), 2, "{:?}", c.places);
    assert!((c.places[0].param[0] - (0.5 - h)).abs() < 1e-9 && (c.places[1].param[0] - (0.5 + h)).abs() < 1e-9);
    let r = distance_surface_point(&s, &q, &opts, &mut stats).unwrap();
    assert_eq!(r.closest.unwrap().0.param, c.places[0].param);
    assert!((r.distance - 0.75f64.sqrt()).abs() < 1e-12);
}

#[test]
fn octant_extrema_skip_the_pole_artifact() {
    // Off the axis the pole is not stationary on the sphere, although the
    // parametric equations vanish there (g ≡ 0 along the collapsed edge).
    let o = octant();
    let s = o.kernel();
    let opts = opts_for(o.size());
    for q in [[0.2, 0.1, 0.5], [0.05, 0.02, 1.5], [0.6, 0.5, 0.4]] {
        let mut stats = QueryStats::default();
        let e = extrema_surface_point(&s, &q, &opts, &mut stats).unwrap();
        let foot = {
            let r = norm(&q);
            [q[0] / r, q[1] / r, q[2] / r]
        };
        assert_eq!(e.extrema.len(), 1, "{q:?}: {:?}", e.extrema);
        // D = 1 + |q|² - 2 q·S on the sphere: smallest where S is along q,
        // inside the sphere as outside.
        assert_eq!(e.extrema[0].kind, Some(ExtremumKind::Min), "{q:?}: {:?}", e.extrema);
        assert!(dist(&e.extrema[0].point, &foot) < 1e-8, "{q:?}: {:?}", e.extrema);
    }
    // On the axis g ≡ 0: D depends on the latitude only.
    let mut stats = QueryStats::default();
    let e = extrema_surface_point(&s, &[0.0, 0.0, 0.5], &opts, &mut stats).unwrap();
    assert!(e.extrema.iter().all(|p| p.param_interval == Some([0.0, 1.0])), "{:?}", e.extrema);
    assert!(dist(&e.min.point, &[0.0, 0.0, 1.0]) < 1e-8, "{:?}", e.min);
}

#[test]
fn split_surface_reports_surface_parameters() {
    // The same patch as two patches (u in [0, 0.5] and [0.5, 1], surface
    // parameters [2, 3] and [3, 4]): the same distance, parameters mapped.
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    for case in 0..40 {
        let p = random_patch(&mut rng, 3, 3, case % 2 == 0);
        let whole = RationalBezierSurface::new(&p.pts, Some(&p.w));
        let halves = Surface::new(vec![
            SurfacePatch { bezier: whole.restrict(0.0, 0.5, 0.0, 1.0), u_range: [2.0, 3.0], v_range: [0.0, 1.0] },
            SurfacePatch { bezier: whole.restrict(0.5, 1.0, 0.0, 1.0), u_range: [3.0, 4.0], v_range: [0.0, 1.0] },
        ]);
        let q = random_query(&mut rng, &p, case);
        let tol = 1e-9 * p.size();
        let (d1, param1, _, _) = kernel_distance(&Surface::from_bezier(whole), &q, tol);
        let (d2, param2, point2, _) = kernel_distance(&halves, &q, tol);
        assert!((d1 - d2).abs() <= 2.0 * tol, "case {case}: {d1} vs {d2}");
        assert!((2.0..=4.0).contains(&param2[0]), "{param2:?}");
        let on = p.eval((param2[0] - 2.0) / 2.0, param2[1]);
        assert!(dist(&on, &point2) < 1e-8, "case {case}: {param1:?} {param2:?}");
    }
}

// ---------------------------------------------------------------------------
// Extrema of random patches against a Newton reference.

/// All stationary points of D in [0, 1]² by Newton on ∇D = 0 from a 24×24
/// grid of starts, kept when they converge inside, deduplicated.
fn reference_stationary(p: &RefPatch, q: &V3) -> Vec<(f64, f64, ExtremumKind)> {
    let mut out: Vec<(f64, f64, ExtremumKind)> = Vec::new();
    let n = 24;
    for i in 0..n {
        for j in 0..n {
            let (mut u, mut v) = ((i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64);
            let mut ok = false;
            for _ in 0..60 {
                let (_, g, h) = d_jet(p, q, u, v);
                let det = h[0][0] * h[1][1] - h[0][1] * h[1][0];
                if det == 0.0 {
                    break;
                }
                let du = -(h[1][1] * g[0] - h[0][1] * g[1]) / det;
                let dv = -(-h[1][0] * g[0] + h[0][0] * g[1]) / det;
                u += du;
                v += dv;
                if !(-0.5..1.5).contains(&u) || !(-0.5..1.5).contains(&v) {
                    break;
                }
                if du.abs() < 1e-14 && dv.abs() < 1e-14 {
                    ok = true;
                    break;
                }
            }
            if !ok || !(0.0..=1.0).contains(&u) || !(0.0..=1.0).contains(&v) {
                continue;
            }
            if out.iter().any(|o| (o.0 - u).abs() < 1e-7 && (o.1 - v).abs() < 1e-7) {
                continue;
            }
            let (_, _, h) = d_jet(p, q, u, v);
            let det = h[0][0] * h[1][1] - h[0][1] * h[1][0];
            let kind = if det < 0.0 {
                ExtremumKind::Saddle
            } else if h[0][0] > 0.0 {
                ExtremumKind::Min
            } else {
                ExtremumKind::Max
            };
            out.push((u, v, kind));
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    out
}

#[test]
fn random_patch_extrema_match_newton_reference() {
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let mut problems = Vec::new();
    let mut total = 0;
    let mut kinds = [0usize; 3];
    for case in 0..240 {
        let (m, n) = (3 + case % 2, 3 + (case / 2) % 2);
        let mut p = random_patch(&mut rng, m, n, case % 3 != 0);
        // Wavier: heights doubled, so that points see several extrema.
        p.pts.iter_mut().flatten().for_each(|x| x[2] *= 2.0);
        let q = random_query(&mut rng, &p, 1 + case % 2);
        let opts = opts_for(p.size());
        let mut stats = QueryStats::default();
        let e = extrema_surface_point(&p.kernel(), &q, &opts, &mut stats).unwrap_or_else(|e| panic!("case {case}: {e}"));
        let want = reference_stationary(&p, &q);
        total += want.len();
        for w in &want {
            kinds[match w.2 {
                ExtremumKind::Min => 0,
                ExtremumKind::Max => 1,
                ExtremumKind::Saddle => 2,
            }] += 1;
        }
        // Points within 1e-6 of the boundary may be missed by either side
        // (a stationary point just outside); everything else one to one.
        let inner = |u: f64, v: f64| u > 1e-6 && u < 1.0 - 1e-6 && v > 1e-6 && v < 1.0 - 1e-6;
        for w in want.iter().filter(|w| inner(w.0, w.1)) {
            match e.extrema.iter().find(|g| (g.param[0] - w.0).abs() < 1e-6 && (g.param[1] - w.1).abs() < 1e-6) {
                None => {
                    problems.push(format!("case {case}: missed {w:?} (got {:?})", e.extrema.iter().map(|g| &g.param).collect::<Vec<_>>()))
                }
                Some(g) if g.kind != Some(w.2) => problems.push(format!("case {case}: {w:?} classified {:?}", g.kind)),
                _ => {}
            }
        }
        for g in e.extrema.iter().filter(|g| inner(g.param[0], g.param[1])) {
            if !want.iter().any(|w| (g.param[0] - w.0).abs() < 1e-6 && (g.param[1] - w.1).abs() < 1e-6) {
                // Not found by the reference's starts: check it is stationary.
                let (_, grad, _) = d_jet(&p, &q, g.param[0], g.param[1]);
                let j = p.jet(g.param[0], g.param[1]);
                let scale = norm(&j[1]).max(norm(&j[2])) * dist(&j[0], &q).max(p.size());
                if grad[0].hypot(grad[1]) > 1e-7 * scale {
                    problems.push(format!("case {case}: spurious {g:?}, |∇D| = {}", grad[0].hypot(grad[1])));
                }
            }
        }
    }
    println!("{total} reference stationary points (min, max, saddle: {kinds:?})");
    assert!(total > 200 && kinds.iter().all(|&k| k > 10), "the reference found too few stationary points ({total}) for a meaningful test");
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

// ---------------------------------------------------------------------------
// The bivariate solver on products of lines (closed-form common zeros).

/// The line a·u + b·v + c as a degree-(1, 1) Bernstein2.
fn plane_fn(a: f64, b: f64, c: f64) -> Bernstein2 {
    let one = Bernstein::new(&[1.0, 1.0]);
    let u = tensor(&Bernstein::new(&[0.0, 1.0]), &one);
    let v = tensor(&one, &Bernstein::new(&[0.0, 1.0]));
    u.scale(a).add(&v.scale(b)).add(&Bernstein2::constant(c, 1, 1))
}

#[test]
fn bivariate_solver_finds_line_intersections() {
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    for case in 0..300 {
        let lines: Vec<(f64, f64, f64)> = (0..4)
            .map(|_| {
                let (a, b) = (rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0));
                let (u0, v0) = (rng.gen_range(0.0..1.0), rng.gen_range(0.0..1.0));
                (a, b, -(a * u0 + b * v0))
            })
            .collect();
        let f = plane_fn(lines[0].0, lines[0].1, lines[0].2).mul(&plane_fn(lines[1].0, lines[1].1, lines[1].2));
        let g = plane_fn(lines[2].0, lines[2].1, lines[2].2).mul(&plane_fn(lines[3].0, lines[3].1, lines[3].2));
        let mut want = Vec::new();
        for lf in &lines[..2] {
            for lg in &lines[2..] {
                let det = lf.0 * lg.1 - lf.1 * lg.0;
                if det.abs() < 1e-3 {
                    continue;
                }
                let u = (-lf.2 * lg.1 + lf.1 * lg.2) / det;
                let v = (-lf.0 * lg.2 + lf.2 * lg.0) / det;
                // Away from the square's boundary, so the count is sharp.
                if u > 1e-6 && u < 1.0 - 1e-6 && v > 1e-6 && v < 1.0 - 1e-6 {
                    want.push((u, v));
                }
            }
        }
        // Intersections closer than 1e-6 to each other are one in either count.
        if want.iter().enumerate().any(|(i, a)| want[..i].iter().any(|b| (a.0 - b.0).abs() + (a.1 - b.1).abs() < 1e-6)) {
            continue;
        }
        let mut st = bezclip::clip::SolveStats::default();
        let z = find_common_zeros(&f, &g, None, &BivariateOptions::new([1e-12; 2], [0.0; 2]), &mut st).unwrap();
        let near_parallel = |l: &(f64, f64, f64), k: &(f64, f64, f64)| (l.0 * k.1 - l.1 * k.0).abs() < 1e-3;
        if lines[..2].iter().any(|l| lines[2..].iter().any(|k| near_parallel(l, k))) {
            continue;
        }
        assert_eq!(z.zeros.len(), want.len(), "case {case}: {:?} vs {want:?}", z.zeros);
        for w in &want {
            assert!(
                z.zeros.iter().any(|g| (g.u - w.0).abs() < 1e-9 && (g.v - w.1).abs() < 1e-9 && g.kind == ZeroKind::Isolated),
                "case {case}: {w:?} not in {:?}",
                z.zeros
            );
        }
    }
}

// ---------------------------------------------------------------------------
// The screening quadtree and the convexity certificate (issue 3/5 speed work):
// points near random rational bicubics, where cells around the minimum are
// proven convex and their stationary point taken by Newton's method, and
// mirrored equal minima on a rational patch.

#[test]
fn certified_cells_near_random_rational_bicubics_match_the_reference() {
    let mut rng = ChaCha8Rng::seed_from_u64(0xCE27_1F1E);
    let (mut failures, mut grid_misses, mut cases, mut without_solver) = (Vec::new(), Vec::new(), 0, 0);
    let mut where_ = [0usize; 3];
    for case in 0..150 {
        let p = random_patch(&mut rng, 3, 3, true);
        for k in 0..2 {
            // A surface point pushed off by 10^-4 .. 10^-0.5 of the patch's scale.
            let (u, v) = (rng.gen_range(0.0..1.0), rng.gen_range(0.0..1.0));
            let s = p.eval(u, v);
            let r = 10f64.powf(rng.gen_range(-4.0..-0.5));
            let q = [s[0] + rng.gen_range(-r..r), s[1] + rng.gen_range(-r..r), s[2] + rng.gen_range(-r..r)];
            cases += 1;
            match check_against_reference(&p, &q, &format!("case {case}.{k}"), &mut where_) {
                Ok(stats) => without_solver += (stats.clips == 0) as usize,
                Err(e) => {
                    // The grid can step over a narrow valley of a patch with
                    // weights 1e4 apart. A kernel answer *below* the grid's is
                    // a grid miss when the reference's own evaluation and
                    // descent confirm it: S at the kernel's parameters is at
                    // that distance and the descent from there stays there.
                    let size = p.size();
                    let (d, param, _, _) = kernel_distance(&p.kernel(), &q, 1e-9 * size);
                    let (want, _, _) = reference_min(&p, &q);
                    let (_, _, d2) = descend(&p, &q, param[0], param[1]);
                    let confirmed = d < want
                        && (dist(&p.eval(param[0], param[1]), &q) - d).abs() <= 1e-6 * size
                        && (d2.max(0.0).sqrt() - d).abs() <= 1e-6 * size;
                    if confirmed {
                        grid_misses.push(e);
                    } else {
                        failures.push(e);
                    }
                }
            }
        }
    }
    println!("{cases} cases, {without_solver} without a clip; minima interior, on edges, at corners: {where_:?}");
    println!("grid misses (kernel lower, confirmed by the reference's descent): {grid_misses:?}");
    assert!(grid_misses.len() <= 2, "the reference grid missed {} minima", grid_misses.len());
    assert!(failures.is_empty(), "{} of {cases} differ:\n{}", failures.len(), failures.join("\n"));
    assert!(without_solver > 0, "no case was settled by the certified cells alone");
}

/// The saddle of [`saddle`] with weights symmetric under u -> 1 - u: the
/// patch is its own mirror image in x = 0, so from a point on that plane
/// the minima come in mirrored pairs.
#[test]
fn mirrored_equal_minima_on_a_rational_patch_are_both_reported() {
    let t = [-1.0, 0.0, 1.0];
    let a = [1.0, -1.0, 1.0];
    let pts = (0..3).map(|i| (0..3).map(|j| [t[i], t[j], a[i] - a[j]]).collect()).collect();
    let w = vec![vec![1.0, 0.5, 2.0], vec![3.0, 1.5, 6.0], vec![1.0, 0.5, 2.0]];
    let p = RefPatch::new(pts, Some(w));
    let s = p.kernel();
    let opts = opts_for(p.size());
    let tol = 1e-9 * p.size();
    for q in [[0.0, 0.0, 1.0], [0.0, 0.3, 1.2], [0.0, -0.2, 0.8]] {
        let (want, ru, _) = reference_min(&p, &q);
        let mut stats = QueryStats::default();
        let c = closest_points_surface_point(&s, &q, &opts, &mut stats).unwrap();
        assert!((c.distance - want).abs() <= 1e-6 * p.size(), "{q:?}: {} vs {want}", c.distance);
        assert!((ru - 0.5).abs() > 1e-3, "{q:?}: the reference minimum is on the mirror plane, the case tests nothing");
        assert_eq!(c.places.len(), 2, "{q:?}: {:?}", c.places);
        let (a, b) = (&c.places[0], &c.places[1]);
        assert!((a.param[0] + b.param[0] - 1.0).abs() < 1e-6 && (a.param[1] - b.param[1]).abs() < 1e-6, "{q:?}: {:?}", c.places);
        for pl in &c.places {
            assert!((dist(&pl.point, &q) - want).abs() <= 2.0 * tol, "{q:?}: {pl:?}");
        }
    }
}
