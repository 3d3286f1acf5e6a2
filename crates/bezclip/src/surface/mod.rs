//! Surfaces: rational tensor-product Bézier patches, and surfaces made of
//! patches (a NURBS surface split by knot insertion, or a many-patch model).
//!
//! A patch in homogeneous form (equation 10 of the paper),
//!
//! ```text
//! S(u, v) = X(u, v) / W(u, v),  X_c = Σ_ij w_ij P_ij,c B_i^m(u) B_j^n(v),
//!                               W   = Σ_ij w_ij B_i^m(u) B_j^n(v),
//! ```
//!
//! keeps each coordinate numerator and the weight as a [`Bernstein2`], so
//! every surface query builds its functions with the toolkit. A polynomial
//! patch (equal weights) keeps W as the (0, 0)-degree constant.

pub mod bvh;
pub mod distance_nets;
pub mod nurbs;
pub mod point_cells;

use crate::bernstein::bivariate::{Bernstein2, TensorBasis};
use crate::curve::RationalBezierCurve;
use crate::math::Vec3;

/// A rational tensor-product Bézier patch on \[0, 1\]² in 3D.
#[derive(Clone, Debug, PartialEq)]
pub struct RationalBezierSurface {
    /// Homogeneous coordinate numerators X_c.
    x: [Bernstein2; 3],
    /// Weight W (> 0); degree (0, 0) for a polynomial patch.
    w: Bernstein2,
}

impl RationalBezierSurface {
    /// The patch with control net `control_points[i][j]` (i runs with u,
    /// degree m = rows - 1; j with v, degree n = columns - 1) and positive
    /// weights (all 1 when `None`). Inputs are trusted (validated at the
    /// document edge): a rectangular non-empty net, finite numbers.
    pub fn new(control_points: &[Vec<Vec3>], weights: Option<&[Vec<f64>]>) -> Self {
        let m = control_points.len() - 1;
        let n = control_points[0].len() - 1;
        let uniform = match weights {
            None => true,
            Some(w) => w.iter().flatten().all(|&x| x == w[0][0]),
        };
        let weight_at = |i: usize, j: usize| weights.map_or(1.0, |w| w[i][j]);
        let coord = |c: usize| -> Bernstein2 {
            let mut v = Vec::with_capacity((m + 1) * (n + 1));
            for i in 0..=m {
                for j in 0..=n {
                    let p = control_points[i][j][c];
                    v.push(if uniform { p } else { weight_at(i, j) * p });
                }
            }
            Bernstein2::new(m, n, v)
        };
        let x = [coord(0), coord(1), coord(2)];
        let w = if uniform {
            Bernstein2::constant(1.0, 0, 0)
        } else {
            let mut v = Vec::with_capacity((m + 1) * (n + 1));
            for i in 0..=m {
                for j in 0..=n {
                    v.push(weight_at(i, j));
                }
            }
            Bernstein2::new(m, n, v)
        };
        Self { x, w }
    }

    /// From homogeneous numerators and the weight (same degrees, or W of
    /// degree (0, 0)).
    pub fn from_homogeneous(x: [Bernstein2; 3], w: Bernstein2) -> Self {
        Self { x, w }
    }

    /// Degree in u.
    pub fn degree_u(&self) -> usize {
        self.x[0].degree_u()
    }

    /// Degree in v.
    pub fn degree_v(&self) -> usize {
        self.x[0].degree_v()
    }

    /// True when W is constant.
    pub fn is_polynomial(&self) -> bool {
        self.w.degree_u() == 0 && self.w.degree_v() == 0
    }

    /// Homogeneous numerators X_c.
    pub fn numerators(&self) -> &[Bernstein2; 3] {
        &self.x
    }

    /// The weight W.
    pub fn weight(&self) -> &Bernstein2 {
        &self.w
    }

    fn weight_at(&self, i: usize, j: usize) -> f64 {
        if self.is_polynomial() {
            self.w.coeff(0, 0)
        } else {
            self.w.coeff(i, j)
        }
    }

    /// The control net P_ij (rows run with u).
    pub fn control_points(&self) -> Vec<Vec<Vec3>> {
        (0..=self.degree_u())
            .map(|i| {
                (0..=self.degree_v())
                    .map(|j| {
                        let w = self.weight_at(i, j);
                        [self.x[0].coeff(i, j) / w, self.x[1].coeff(i, j) / w, self.x[2].coeff(i, j) / w]
                    })
                    .collect()
            })
            .collect()
    }

    /// S(u, v).
    pub fn eval(&self, u: f64, v: f64) -> Vec3 {
        // One basis for the numerators (and a rational weight, of their
        // degrees): each value is Bernstein2::eval's, to the bit.
        let same = |p: &Bernstein2| (p.degree_u(), p.degree_v()) == (self.x[0].degree_u(), self.x[0].degree_v());
        if !(same(&self.x[1]) && same(&self.x[2]) && (self.is_polynomial() || same(&self.w))) {
            let w = self.w.eval(u, v);
            return [self.x[0].eval(u, v) / w, self.x[1].eval(u, v) / w, self.x[2].eval(u, v) / w];
        }
        let nets = [&self.x[0], &self.x[1], &self.x[2], &self.w];
        let [x, y, z, w] = if self.is_polynomial() {
            let [x, y, z] = crate::bernstein::bivariate::eval_nets([nets[0], nets[1], nets[2]], u, v);
            [x, y, z, self.w.coeffs()[0]]
        } else {
            crate::bernstein::bivariate::eval_nets(nets, u, v)
        };
        [x / w, y / w, z / w]
    }

    /// (∂S/∂u, ∂S/∂v) at (u, v), by the quotient rule.
    pub fn partials(&self, u: f64, v: f64) -> (Vec3, Vec3) {
        let w = self.w.eval(u, v);
        let (wu, wv) = (self.w.derivative_u().eval(u, v), self.w.derivative_v().eval(u, v));
        let mut su = [0.0; 3];
        let mut sv = [0.0; 3];
        for c in 0..3 {
            let x = self.x[c].eval(u, v);
            su[c] = (self.x[c].derivative_u().eval(u, v) * w - x * wu) / (w * w);
            sv[c] = (self.x[c].derivative_v().eval(u, v) * w - x * wv) / (w * w);
        }
        (su, sv)
    }

    /// (S, ∂S/∂u, ∂S/∂v) at (u, v) in one pass (the quotient rule on the
    /// values and gradients of the numerators and the weight; no net is
    /// formed).
    pub fn eval_with_partials(&self, u: f64, v: f64) -> (Vec3, Vec3, Vec3) {
        // One basis for the three numerators (and a rational weight).
        let basis = TensorBasis::new(self.degree_u(), self.degree_v(), u, v);
        let (w, wu, wv) = if self.is_polynomial() { (self.w.coeffs()[0], 0.0, 0.0) } else { basis.eval_with_gradient(self.w.coeffs()) };
        let (mut p, mut su, mut sv) = ([0.0; 3], [0.0; 3], [0.0; 3]);
        for c in 0..3 {
            let (x, xu, xv) = basis.eval_with_gradient(self.x[c].coeffs());
            p[c] = x / w;
            su[c] = (xu - p[c] * wu) / w;
            sv[c] = (xv - p[c] * wv) / w;
        }
        (p, su, sv)
    }

    /// The sub-patch on \[u0, u1\] × \[v0, v1\] as a patch on \[0, 1\]².
    pub fn restrict(&self, u0: f64, u1: f64, v0: f64, v1: f64) -> RationalBezierSurface {
        let w = if self.is_polynomial() { self.w.clone() } else { self.w.restrict(u0, u1, v0, v1) };
        Self { x: [self.x[0].restrict(u0, u1, v0, v1), self.x[1].restrict(u0, u1, v0, v1), self.x[2].restrict(u0, u1, v0, v1)], w }
    }

    /// Edge `e` as a curve: 0 is u = 0 and 1 is u = 1 (curves in v), 2 is
    /// v = 0 and 3 is v = 1 (curves in u); the order every edge loop uses.
    ///
    /// # Panics
    /// If e > 3.
    pub fn edge(&self, e: usize) -> RationalBezierCurve {
        match e {
            0 => self.iso_u(0.0),
            1 => self.iso_u(1.0),
            2 => self.iso_v(0.0),
            3 => self.iso_v(1.0),
            _ => panic!("a patch has edges 0 to 3, not {e}"),
        }
    }

    /// The iso-parameter curve u = const, as a rational Bézier curve in v.
    pub fn iso_u(&self, u: f64) -> RationalBezierCurve {
        let x = [self.x[0].at_u(u), self.x[1].at_u(u), self.x[2].at_u(u)];
        RationalBezierCurve::from_homogeneous(x, self.w.at_u(u), 3)
    }

    /// The iso-parameter curve v = const, as a rational Bézier curve in u.
    pub fn iso_v(&self, v: f64) -> RationalBezierCurve {
        let x = [self.x[0].at_v(v), self.x[1].at_v(v), self.x[2].at_v(v)];
        RationalBezierCurve::from_homogeneous(x, self.w.at_v(v), 3)
    }

    /// The four corners S(0, 0), S(0, 1), S(1, 0), S(1, 1) (corner control
    /// points, which lie on the patch).
    pub fn corners(&self) -> [Vec3; 4] {
        let (m, n) = (self.degree_u(), self.degree_v());
        [(0, 0), (0, n), (m, 0), (m, n)].map(|(i, j)| {
            let w = self.weight_at(i, j);
            [self.x[0].coeff(i, j) / w, self.x[1].coeff(i, j) / w, self.x[2].coeff(i, j) / w]
        })
    }

    /// Axis-aligned box of the control net (it contains the patch).
    pub fn control_box(&self) -> (Vec3, Vec3) {
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for i in 0..=self.degree_u() {
            for j in 0..=self.degree_v() {
                let w = self.weight_at(i, j);
                for c in 0..3 {
                    let p = self.x[c].coeff(i, j) / w;
                    lo[c] = lo[c].min(p);
                    hi[c] = hi[c].max(p);
                }
            }
        }
        (lo, hi)
    }
}

/// One patch of a surface and where it sits in the surface's parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct SurfacePatch {
    /// The patch on \[0, 1\]².
    pub bezier: RationalBezierSurface,
    /// Surface u at local u = 0 and 1.
    pub u_range: [f64; 2],
    /// Surface v at local v = 0 and 1.
    pub v_range: [f64; 2],
}

impl SurfacePatch {
    /// Surface parameters of local (s, t).
    pub fn to_surface_params(&self, s: f64, t: f64) -> [f64; 2] {
        let [u0, u1] = self.u_range;
        let [v0, v1] = self.v_range;
        [if s >= 1.0 { u1 } else { u0 + s * (u1 - u0) }, if t >= 1.0 { v1 } else { v0 + t * (v1 - v0) }]
    }
}

/// A surface made of rational Bézier patches, with a bounding volume
/// hierarchy over them built on first use ([`Surface::bvh`]) and each
/// patch's squared-distance nets ([`Surface::distance_nets`]).
#[derive(Clone, Debug)]
pub struct Surface {
    /// The patches (build with [`Surface::new`]; changing them after a
    /// query has built the hierarchy or the nets leaves those stale).
    pub patches: Vec<SurfacePatch>,
    bvh: std::sync::OnceLock<bvh::Bvh>,
    /// One cell per patch, each formed on its patch's first use.
    distance_nets: std::sync::OnceLock<Vec<std::sync::OnceLock<distance_nets::DistanceNets>>>,
    /// Each patch's four edge curves, likewise.
    edge_curves: std::sync::OnceLock<Vec<std::sync::OnceLock<[crate::curve::Curve; 4]>>>,
    /// Each patch's cell boxes for the point search, likewise.
    point_cells: std::sync::OnceLock<Vec<std::sync::OnceLock<point_cells::PatchCells>>>,
}

impl PartialEq for Surface {
    fn eq(&self, other: &Self) -> bool {
        self.patches == other.patches
    }
}

impl Surface {
    /// A surface of these patches.
    pub fn new(patches: Vec<SurfacePatch>) -> Self {
        Self {
            patches,
            bvh: std::sync::OnceLock::new(),
            distance_nets: std::sync::OnceLock::new(),
            edge_curves: std::sync::OnceLock::new(),
            point_cells: std::sync::OnceLock::new(),
        }
    }

    /// A single Bézier patch on \[0, 1\]².
    pub fn from_bezier(bezier: RationalBezierSurface) -> Self {
        Self::new(vec![SurfacePatch { bezier, u_range: [0.0, 1.0], v_range: [0.0, 1.0] }])
    }

    /// The hierarchy over the patches' control boxes (built once, on first
    /// use).
    pub fn bvh(&self) -> &bvh::Bvh {
        self.bvh.get_or_init(|| {
            bvh::Bvh::build(
                self.patches
                    .iter()
                    .map(|p| {
                        let (lo, hi) = p.bezier.control_box();
                        bvh::Aabb { lo, hi }
                    })
                    .collect(),
            )
        })
    }

    /// Patch k's squared-distance nets, for sphere tests and point
    /// distances against many centers: formed on the patch's first use
    /// (a query that visits two patches of a thousand forms two).
    ///
    /// # Panics
    /// If k is not a patch index.
    pub fn distance_nets(&self, k: usize) -> &distance_nets::DistanceNets {
        let cells = self.distance_nets.get_or_init(|| (0..self.patches.len()).map(|_| std::sync::OnceLock::new()).collect());
        cells[k].get_or_init(|| {
            let b = &self.patches[k].bezier;
            let (lo, hi) = b.control_box();
            distance_nets::DistanceNets::new(b, &crate::math::midpoint(&lo, &hi))
        })
    }

    /// Patch k's edges as curves ([`RationalBezierSurface::edge`]), formed
    /// on the patch's first use and kept with the polynomials a curve query
    /// derives from them once (its hodograph and tangency products), so
    /// that edge solves against many points form them once.
    ///
    /// # Panics
    /// If k is not a patch index.
    pub fn edge_curves(&self, k: usize) -> &[crate::curve::Curve; 4] {
        let cells = self.edge_curves.get_or_init(|| (0..self.patches.len()).map(|_| std::sync::OnceLock::new()).collect());
        cells[k].get_or_init(|| {
            let b = &self.patches[k].bezier;
            std::array::from_fn(|e| crate::curve::Curve::from_bezier(b.edge(e)))
        })
    }

    /// Patch k's cell boxes, leaf centers and net speeds for the point
    /// search ([`point_cells::PatchCells`]), formed on the patch's first
    /// use.
    ///
    /// # Panics
    /// If k is not a patch index.
    pub fn point_cells(&self, k: usize) -> &point_cells::PatchCells {
        let cells = self.point_cells.get_or_init(|| (0..self.patches.len()).map(|_| std::sync::OnceLock::new()).collect());
        cells[k].get_or_init(|| point_cells::PatchCells::new(&self.patches[k].bezier))
    }

    /// Forms every patch's distance nets, edge curves and point cells now (for a model
    /// that will answer many queries: a batch then does not pay them inside
    /// its first answers).
    pub fn prepare_distance_nets(&self) {
        for k in 0..self.patches.len() {
            self.distance_nets(k);
            self.edge_curves(k);
            self.point_cells(k);
        }
    }

    /// The patch a place on the surface lies on: of the patches whose
    /// control box is within `margin` of `point` (found through the
    /// hierarchy) and whose parameter box holds `param`, the one whose
    /// point at those parameters is nearest `point`; all patches are
    /// scanned when none such is near. `None` when no patch holds `param`.
    pub fn patch_at(&self, param: [f64; 2], point: &Vec3, margin: f64) -> Option<usize> {
        let [u, v] = param;
        let holds = |p: &SurfacePatch| (p.u_range[0]..=p.u_range[1]).contains(&u) && (p.v_range[0]..=p.v_range[1]).contains(&v);
        let local = |x: f64, [a, b]: [f64; 2]| if b > a { ((x - a) / (b - a)).clamp(0.0, 1.0) } else { 0.0 };
        let gap = |p: &SurfacePatch| crate::math::dist(&p.bezier.eval(local(u, p.u_range), local(v, p.v_range)), point);
        let mut best: Option<(f64, usize)> = None;
        let keep = |k: usize, best: &mut Option<(f64, usize)>| {
            let p = &self.patches[k];
            if holds(p) {
                let d = gap(p);
                if best.is_none_or(|(e, _)| d < e) {
                    *best = Some((d, k));
                }
            }
        };
        self.bvh().search(
            |b| b.distance_to_point(point) <= margin,
            |k| {
                keep(k, &mut best);
                false
            },
        );
        if best.is_none() {
            (0..self.patches.len()).for_each(|k| keep(k, &mut best));
        }
        best.map(|(_, k)| k)
    }

    /// All control points of all patches.
    pub fn control_points(&self) -> Vec<Vec3> {
        self.patches.iter().flat_map(|p| p.bezier.control_points().into_iter().flatten()).collect()
    }
}

/// Estimates of max |S_u| and max |S_v| from the control net: the largest
/// m·ρ·|P_i+1,j - P_ij| (ρ the ratio of the two weights, the larger over the
/// smaller), which is exactly |S_u| at the ends of each iso-curve
/// (S_u(0, v) of a rational curve is m·(w_1/w_0)·(P_1 - P_0)) and bounds it
/// for a polynomial patch. The rigorous bound max|H^u|/min W² grows with
/// (w_max/w_min)² and would put the parameter tolerance far below what the
/// geometry needs (and below the noise of the coefficients); since every
/// zero is polished by Newton's method, the parameter tolerance only
/// decides when two zeros are one.
pub fn net_speeds(patch: &RationalBezierSurface) -> (f64, f64) {
    let p = patch.control_points();
    let (m, n) = (patch.degree_u(), patch.degree_v());
    let w = patch.weight();
    let weight = |i: usize, j: usize| if patch.is_polynomial() { w.coeffs()[0] } else { w.coeff(i, j) };
    let (mut su, mut sv) = (0.0f64, 0.0f64);
    for i in 0..=m {
        for j in 0..=n {
            if i < m {
                let rho = (weight(i + 1, j) / weight(i, j)).max(weight(i, j) / weight(i + 1, j));
                su = su.max(m as f64 * rho * crate::math::dist(&p[i + 1][j], &p[i][j]));
            }
            if j < n {
                let rho = (weight(i, j + 1) / weight(i, j)).max(weight(i, j) / weight(i, j + 1));
                sv = sv.max(n as f64 * rho * crate::math::dist(&p[i][j + 1], &p[i][j]));
            }
        }
    }
    (su, sv)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The exact octant of the unit sphere as a rational biquadratic patch
    /// (degenerate at the pole).
    fn octant() -> RationalBezierSurface {
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let arc = [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
        let aw = [1.0, s, 1.0];
        let pts: Vec<Vec<Vec3>> = (0..3)
            .map(|i| {
                (0..3)
                    .map(|j| {
                        let p = arc[j];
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
        RationalBezierSurface::new(&pts, Some(&w))
    }

    #[test]
    fn the_octant_lies_on_the_unit_sphere() {
        let o = octant();
        for i in 0..=10 {
            for j in 0..=10 {
                let p = o.eval(i as f64 / 10.0, j as f64 / 10.0);
                assert!((crate::math::norm(&p) - 1.0).abs() < 1e-14);
            }
        }
        let (su, sv) = o.partials(0.3, 0.6);
        let p = o.eval(0.3, 0.6);
        let (p1, su1, sv1) = o.eval_with_partials(0.3, 0.6);
        assert!(crate::math::dist(&p, &p1) < 1e-15 && crate::math::dist(&su, &su1) < 1e-13 && crate::math::dist(&sv, &sv1) < 1e-13);
        assert!(crate::math::dot(&su, &p).abs() < 1e-13 && crate::math::dot(&sv, &p).abs() < 1e-13);
        let r = o.restrict(0.2, 0.5, 0.1, 0.9);
        assert!(crate::math::dist(&r.eval(0.5, 0.5), &o.eval(0.35, 0.5)) < 1e-14);
        let c = o.iso_u(0.4);
        assert!(crate::math::dist(&c.eval(0.7), &o.eval(0.4, 0.7)) < 1e-14);
        let c = o.iso_v(0.4);
        assert!(crate::math::dist(&c.eval(0.7), &o.eval(0.7, 0.4)) < 1e-14);
    }
}
