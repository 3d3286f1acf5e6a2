//! Independent references for the curve / surface / mesh pair tests.
//!
//! Nothing here calls the code under test to make an expected answer:
//! patches and curves are evaluated by direct Bernstein sums, derivatives
//! by central differences, minima by dense sampling refined by a
//! Levenberg-Marquardt polish written here (finite-difference Jacobian,
//! box constraints by clamping), roots by dense sampling and bisection.
#![allow(dead_code)]

use rand::Rng;
use rand_chacha::ChaCha8Rng;

pub type V3 = [f64; 3];

pub fn sub(a: &V3, b: &V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
pub fn add(a: &V3, b: &V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
pub fn scale(a: &V3, s: f64) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
pub fn dot(a: &V3, b: &V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
pub fn cross(a: &V3, b: &V3) -> V3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
pub fn norm(a: &V3) -> f64 {
    dot(a, a).sqrt()
}
pub fn dist(a: &V3, b: &V3) -> f64 {
    norm(&sub(a, b))
}
pub fn unit(a: &V3) -> V3 {
    scale(a, 1.0 / norm(a))
}

fn binom(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

/// B_k^n(t) by the power formula.
pub fn basis(n: usize, k: usize, t: f64) -> f64 {
    binom(n, k) * t.powi(k as i32) * (1.0 - t).powi((n - k) as i32)
}

/// A rational patch evaluated by direct sums.
#[derive(Clone, Debug)]
pub struct RefPatch {
    pub pts: Vec<Vec<V3>>,
    pub w: Vec<Vec<f64>>,
}

impl RefPatch {
    pub fn polynomial(pts: Vec<Vec<V3>>) -> Self {
        let w = pts.iter().map(|r| vec![1.0; r.len()]).collect();
        Self { pts, w }
    }
    pub fn eval(&self, u: f64, v: f64) -> V3 {
        let (m, n) = (self.pts.len() - 1, self.pts[0].len() - 1);
        let mut num = [0.0; 3];
        let mut den = 0.0;
        for i in 0..=m {
            for j in 0..=n {
                let b = basis(m, i, u) * basis(n, j, v) * self.w[i][j];
                num = add(&num, &scale(&self.pts[i][j], b));
                den += b;
            }
        }
        scale(&num, 1.0 / den)
    }
    pub fn kernel_patch(&self) -> bezclip::surface::RationalBezierSurface {
        bezclip::surface::RationalBezierSurface::new(&self.pts, Some(&self.w))
    }
    pub fn points(&self) -> Vec<V3> {
        self.pts.iter().flatten().copied().collect()
    }
}

/// A surface of several patches for the kernel (patch k on u in
/// [2k, 2k + 1], so that a surface u names its patch even at u = 2k + 1).
pub fn kernel_surface(patches: &[RefPatch]) -> bezclip::surface::Surface {
    bezclip::surface::Surface::new(
        patches
            .iter()
            .enumerate()
            .map(|(k, p)| bezclip::surface::SurfacePatch {
                bezier: p.kernel_patch(),
                u_range: [2.0 * k as f64, 2.0 * k as f64 + 1.0],
                v_range: [0.0, 1.0],
            })
            .collect(),
    )
}

/// The point of [`kernel_surface`]'s surface parameters (u, v).
pub fn surface_point(patches: &[RefPatch], uv: &[f64]) -> V3 {
    let k = ((uv[0] / 2.0).floor() as usize).min(patches.len() - 1);
    patches[k].eval(uv[0] - 2.0 * k as f64, uv[1])
}

/// The exact sphere of center c and radius r as 8 rational biquadratic
/// patches (one per octant; u runs from the equator to the pole).
pub fn sphere_patches(c: &V3, r: f64) -> Vec<RefPatch> {
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let arc = [[1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let aw = [1.0, s, 1.0];
    let mut out = Vec::new();
    for sx in [1.0, -1.0] {
        for sy in [1.0, -1.0] {
            for sz in [1.0, -1.0] {
                let pts: Vec<Vec<V3>> = (0..3)
                    .map(|i| {
                        (0..3)
                            .map(|j| {
                                let [x, y] = arc[j];
                                let p = match i {
                                    0 => [x, y, 0.0],
                                    1 => [x, y, 1.0],
                                    _ => [0.0, 0.0, 1.0],
                                };
                                [c[0] + r * sx * p[0], c[1] + r * sy * p[1], c[2] + r * sz * p[2]]
                            })
                            .collect()
                    })
                    .collect();
                let w = (0..3).map(|i| (0..3).map(|j| aw[i] * aw[j]).collect()).collect();
                out.push(RefPatch { pts, w });
            }
        }
    }
    out
}

/// A random rational patch of degrees (m, n) near the unit cube, weights
/// log-uniform in [wlo, whi].
pub fn random_patch(rng: &mut ChaCha8Rng, m: usize, n: usize, wlo: f64, whi: f64) -> RefPatch {
    let pts = (0..=m)
        .map(|i| {
            (0..=n)
                .map(|j| {
                    [
                        i as f64 / m.max(1) as f64 + rng.gen_range(-0.2..0.2),
                        j as f64 / n.max(1) as f64 + rng.gen_range(-0.2..0.2),
                        rng.gen_range(-0.4..0.4),
                    ]
                })
                .collect()
        })
        .collect();
    let w = (0..=m).map(|_| (0..=n).map(|_| (rng.gen_range(wlo.ln()..=whi.ln())).exp()).collect()).collect();
    RefPatch { pts, w }
}

/// A rational curve evaluated by direct sums.
#[derive(Clone, Debug)]
pub struct RefCurve {
    pub pts: Vec<V3>,
    pub w: Vec<f64>,
}

impl RefCurve {
    pub fn eval(&self, t: f64) -> V3 {
        let n = self.pts.len() - 1;
        let mut num = [0.0; 3];
        let mut den = 0.0;
        for k in 0..=n {
            let b = basis(n, k, t) * self.w[k];
            num = add(&num, &scale(&self.pts[k], b));
            den += b;
        }
        scale(&num, 1.0 / den)
    }
    pub fn derivative(&self, t: f64) -> V3 {
        let h = 1e-6;
        let (a, b) = ((t - h).max(0.0), (t + h).min(1.0));
        scale(&sub(&self.eval(b), &self.eval(a)), 1.0 / (b - a))
    }
    pub fn kernel(&self) -> bezclip::curve::Curve {
        bezclip::curve::Curve::from_bezier(bezclip::curve::RationalBezierCurve::new(&self.pts, Some(&self.w), 3))
    }
}

pub fn random_curve(rng: &mut ChaCha8Rng, degree: usize, wlo: f64, whi: f64) -> RefCurve {
    let pts = (0..=degree).map(|_| [rng.gen_range(-0.2..1.2), rng.gen_range(-0.2..1.2), rng.gen_range(-1.0..1.0)]).collect();
    let w = (0..=degree).map(|_| (rng.gen_range(wlo.ln()..=whi.ln())).exp()).collect();
    RefCurve { pts, w }
}

/// Levenberg-Marquardt on |r(x)|² over [0,1]^k from x0 (finite-difference
/// Jacobian, clamped steps); the best x and |r|.
pub fn lm_min(k: usize, r: &dyn Fn(&[f64]) -> V3, x0: &[f64]) -> (Vec<f64>, f64) {
    let mut x = x0.to_vec();
    let f = |x: &[f64]| {
        let v = r(x);
        dot(&v, &v)
    };
    let mut fx = f(&x);
    let mut lambda = 1e-6;
    for _ in 0..200 {
        let rx = r(&x);
        let mut jac = vec![[0.0; 3]; k];
        for i in 0..k {
            let h = 1e-7;
            let mut xp = x.clone();
            let mut xm = x.clone();
            xp[i] = (x[i] + h).min(1.0);
            xm[i] = (x[i] - h).max(0.0);
            jac[i] = scale(&sub(&r(&xp), &r(&xm)), 1.0 / (xp[i] - xm[i]));
        }
        // Normal equations with damping on the free variables (those not at
        // a bound with the gradient pushing out), by Gauss elimination.
        let grad: Vec<f64> = (0..k).map(|i| dot(&jac[i], &rx)).collect();
        let free: Vec<usize> = (0..k).filter(|&i| !((x[i] <= 0.0 && grad[i] > 0.0) || (x[i] >= 1.0 && grad[i] < 0.0))).collect();
        let nf = free.len();
        if nf == 0 {
            break;
        }
        let mut a = vec![vec![0.0; nf + 1]; nf];
        for (p, &i) in free.iter().enumerate() {
            for (q, &j) in free.iter().enumerate() {
                a[p][q] = dot(&jac[i], &jac[j]);
            }
            a[p][p] *= 1.0 + lambda;
            a[p][p] += 1e-300;
            a[p][nf] = -grad[i];
        }
        for c in 0..nf {
            let p = (c..nf).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs())).unwrap();
            a.swap(c, p);
            for i in c + 1..nf {
                let q = a[i][c] / a[c][c];
                for j in c..=nf {
                    a[i][j] -= q * a[c][j];
                }
            }
        }
        let mut df = vec![0.0; nf];
        for c in (0..nf).rev() {
            let s: f64 = (c + 1..nf).map(|j| a[c][j] * df[j]).sum();
            df[c] = (a[c][nf] - s) / a[c][c];
        }
        let mut d = vec![0.0; k];
        for (p, &i) in free.iter().enumerate() {
            d[i] = df[p];
        }
        let y: Vec<f64> = (0..k).map(|i| (x[i] + d[i]).clamp(0.0, 1.0)).collect();
        if !y.iter().all(|v| v.is_finite()) {
            break;
        }
        let fy = f(&y);
        if fy < fx {
            let change = (0..k).map(|i| (y[i] - x[i]).abs()).fold(0.0, f64::max);
            x = y;
            fx = fy;
            lambda = (lambda * 0.3).max(1e-12);
            if change < 1e-15 {
                break;
            }
        } else {
            lambda *= 10.0;
            if lambda > 1e12 {
                break;
            }
        }
    }
    (x, fx.sqrt())
}

/// The minimum of |r(x)| over [0,1]^k: a grid of `n` per parameter, the
/// best `keep` samples polished by [`lm_min`].
pub fn dense_min(k: usize, n: usize, keep: usize, r: &dyn Fn(&[f64]) -> V3) -> (Vec<f64>, f64) {
    let mut samples: Vec<(f64, Vec<f64>)> = Vec::new();
    let total = (n + 1).pow(k as u32);
    for idx in 0..total {
        let mut x = vec![0.0; k];
        let mut q = idx;
        for xi in x.iter_mut() {
            *xi = (q % (n + 1)) as f64 / n as f64;
            q /= n + 1;
        }
        let v = r(&x);
        samples.push((dot(&v, &v), x));
    }
    samples.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut best = (samples[0].1.clone(), samples[0].0.sqrt());
    for (_, x) in samples.iter().take(keep) {
        let (y, d) = lm_min(k, r, x);
        if d < best.1 {
            best = (y, d);
        }
    }
    best
}

/// The distance from p to triangle abc (closest point by regions).
pub fn point_triangle_distance(p: &V3, a: &V3, b: &V3, c: &V3) -> f64 {
    let n = cross(&sub(b, a), &sub(c, a));
    let nn = dot(&n, &n);
    // Projection inside?
    let q = sub(p, &scale(&n, dot(&sub(p, a), &n) / nn));
    let inside = [(a, b), (b, c), (c, a)].iter().all(|(x, y)| dot(&cross(&sub(y, x), &sub(&q, x)), &n) >= 0.0);
    if inside {
        return dist(p, &q);
    }
    let seg = |x: &V3, y: &V3| {
        let d = sub(y, x);
        let t = (dot(&sub(p, x), &d) / dot(&d, &d)).clamp(0.0, 1.0);
        dist(p, &add(x, &scale(&d, t)))
    };
    seg(a, b).min(seg(b, c)).min(seg(c, a))
}

/// A hemisphere (z >= 0) of the unit sphere about c as a triangle mesh:
/// `lon` meridians, `bands` rings of quads (two triangles each) and a fan
/// at the pole.
pub fn hemisphere_mesh(c: &V3, r: f64, lon: usize, bands: usize) -> (Vec<V3>, Vec<[usize; 3]>) {
    let mut v = Vec::new();
    for b in 0..bands {
        let phi = b as f64 / bands as f64 * std::f64::consts::FRAC_PI_2;
        for l in 0..lon {
            let th = l as f64 / lon as f64 * std::f64::consts::TAU + 0.1;
            v.push([c[0] + r * phi.cos() * th.cos(), c[1] + r * phi.cos() * th.sin(), c[2] + r * phi.sin()]);
        }
    }
    v.push([c[0], c[1], c[2] + r]);
    let pole = v.len() - 1;
    let mut t = Vec::new();
    for b in 0..bands - 1 {
        for l in 0..lon {
            let (i0, i1) = (b * lon + l, b * lon + (l + 1) % lon);
            let (j0, j1) = (i0 + lon, i1 + lon);
            t.push([i0, i1, j1]);
            t.push([i0, j1, j0]);
        }
    }
    for l in 0..lon {
        t.push([(bands - 1) * lon + l, (bands - 1) * lon + (l + 1) % lon, pole]);
    }
    (v, t)
}

/// A wavy height field z = 0.15 sin(1.3 x) cos(0.9 y) + 0.05 sin(3.1 x + y)
/// over [0, n] × [0, n] as n² bicubic patches (control points sampled on
/// the field at thirds, shared along patch edges).
pub fn height_field(n: usize) -> Vec<RefPatch> {
    let f = |x: f64, y: f64| 0.15 * (1.3 * x).sin() * (0.9 * y).cos() + 0.05 * (3.1 * x + y).sin();
    let mut out = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let pts = (0..4)
                .map(|a| {
                    (0..4)
                        .map(|b| {
                            let (x, y) = (i as f64 + a as f64 / 3.0, j as f64 + b as f64 / 3.0);
                            [x, y, f(x, y)]
                        })
                        .collect()
                })
                .collect();
            out.push(RefPatch::polynomial(pts));
        }
    }
    out
}

/// B-spline basis N_{i,p}(t) by the Cox–de Boor recursion (the last knot
/// span closed on the right).
pub fn bspline_basis(knots: &[f64], i: usize, p: usize, t: f64) -> f64 {
    if p == 0 {
        let last = knots[knots.len() - 1];
        let inside = knots[i] <= t && (t < knots[i + 1] || (t == last && knots[i + 1] == last && knots[i] < last));
        return if inside { 1.0 } else { 0.0 };
    }
    let mut s = 0.0;
    let d1 = knots[i + p] - knots[i];
    if d1 > 0.0 {
        s += (t - knots[i]) / d1 * bspline_basis(knots, i, p - 1, t);
    }
    let d2 = knots[i + p + 1] - knots[i + 1];
    if d2 > 0.0 {
        s += (knots[i + p + 1] - t) / d2 * bspline_basis(knots, i + 1, p - 1, t);
    }
    s
}

/// A rational NURBS surface evaluated by Cox–de Boor.
#[derive(Clone, Debug)]
pub struct RefNurbs {
    pub p: usize,
    pub q: usize,
    pub ku: Vec<f64>,
    pub kv: Vec<f64>,
    pub pts: Vec<Vec<V3>>,
    pub w: Vec<Vec<f64>>,
}

impl RefNurbs {
    pub fn eval(&self, u: f64, v: f64) -> V3 {
        let mut num = [0.0; 3];
        let mut den = 0.0;
        for i in 0..self.pts.len() {
            let bu = bspline_basis(&self.ku, i, self.p, u);
            if bu == 0.0 {
                continue;
            }
            for j in 0..self.pts[0].len() {
                let b = bu * bspline_basis(&self.kv, j, self.q, v) * self.w[i][j];
                num = add(&num, &scale(&self.pts[i][j], b));
                den += b;
            }
        }
        scale(&num, 1.0 / den)
    }
    pub fn kernel(&self) -> bezclip::surface::Surface {
        bezclip::surface::nurbs::nurbs_surface_to_patches(self.p, self.q, &self.ku, &self.kv, &self.pts, Some(&self.w))
    }
}
