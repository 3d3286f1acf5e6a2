//! Stationary points of the signed distance from a surface to a plane.
//!
//! For a patch S = X / W and the plane through o with unit normal n, the
//! signed distance is f(u, v) = n·(S - o) = d / W with
//! d = Σ_c n_c (X_c - o_c W) (a [`Bernstein2`] of the patch's degrees). Its
//! partials are (d_u W - d W_u) / W² and (d_v W - d W_v) / W² (the bivariate
//! quotient rule), so the stationary points of f inside the patch are the
//! common zeros of the two numerators
//!
//! ```text
//! F = d_u W - d W_u,   G = d_v W - d W_v
//! ```
//!
//! (degrees (2m - 1, 2n) and (2m, 2n - 1); (m - 1, n) and (m, n - 1) for a
//! polynomial patch), found by [`crate::clip::bivariate`]. At a common zero
//! the Jacobian of (F, G) is W² times the Hessian of f, which classifies it
//! (positive definite: a min of the signed distance, negative definite: a
//! max, indefinite: a saddle); a singular one is classified by probing f.
//!
//! `min` and `max` are global over the whole surface: the patch edges are
//! curve problems ([`extrema_curve_plane`] on the iso-curves u = 0, 1 and
//! v = 0, 1, corners included).
//!
//! # Degenerate cases
//! - F ≡ 0 and G ≡ 0 (a flat patch parallel to the plane): f is constant;
//!   the patch is reported once, `param` = \[u0, v0\], `param_interval` =
//!   \[u0, u1\], kind `saddle` (as for a surface against a point).
//! - F ≡ 0 only (f depends on v alone, e.g. a cylinder whose axis runs with
//!   u, parallel to the plane): the lines v = v* where the edge u = 0 is
//!   stationary, each once, `param_interval` = \[u0, u1\]; G ≡ 0 likewise
//!   (the unit-sphere octant against z = h: f depends on the latitude
//!   only). A line whose image is one point (the collapsed edge at a pole)
//!   is an isolated point, without `param_interval`.
//! - A singular point of the parametrization (a collapsed edge: the pole of
//!   a sphere patch) makes F and G vanish along the collapsed edge; cells
//!   whose image is one point are one zero, and a zero there is kept only if
//!   the surface normal (taken at a nearby regular point) is along n.
//!
//! Tolerance: parameters to tol / (an estimate of max |S_u|, |S_v| from
//! the net), polished by Newton's method; the value tolerance of F and G is
//! their formation roundoff (envelopes restricted with each cell).

use crate::bernstein::bivariate::{dot, quotient_rule_numerator_u, quotient_rule_numerator_v, Bernstein2};
use crate::clip::bivariate::{find_common_zeros_judged, BivariateOptions, CommonZeros};
use crate::curve::Curve;
use crate::math::{self, Vec3};
use crate::query::curve_roots::FORMATION_ULPS;
use crate::query::extrema::extrema_curve_plane::extrema_curve_plane;
use crate::query::surface_roots::{
    place_on_patch, point_cell_judge, surface_stationary, Found, StationaryKernel, MAX_PARAM_TOL, POINT_CELL_TOLS, SPEED_SAFETY,
};
use crate::query::{ExtremaResult, ExtremumKind, Place, QueryError, QueryOptions, QueryStats};
use crate::shape::Plane;
use crate::surface::{RationalBezierSurface, Surface, SurfacePatch};

/// At a singular point the nearby normal must be along n to this sine.
const NORMAL_SINE: f64 = 1e-4;

/// The signed-distance numerator d = Σ_c n_c X_c - (n·o) W of a patch (at
/// the patch's degrees) and a coefficientwise bound of its terms.
pub fn signed_numerator2(patch: &RationalBezierSurface, normal: &Vec3, origin: &Vec3) -> (Bernstein2, Bernstein2) {
    let x = patch.numerators();
    let w = patch.weight();
    let no = math::dot(normal, origin);
    let d = x[0].scale(normal[0]).add_scaled(&x[1], normal[1]).add_scaled(&x[2], normal[2]).add_scaled(w, -no);
    let b = x[0]
        .abs()
        .scale(normal[0].abs())
        .add_scaled(&x[1].abs(), normal[1].abs())
        .add_scaled(&x[2].abs(), normal[2].abs())
        .add_scaled(&w.abs(), no.abs());
    (d, b)
}

/// The stationarity system of one patch against a plane.
#[derive(Clone, Debug)]
pub struct PlaneSystem {
    /// The signed-distance numerator d (f = d / W).
    pub d: Bernstein2,
    /// A bound of d's terms (for its roundoff).
    pub d_bound: Bernstein2,
    /// F = d_u W - d W_u.
    pub f: Bernstein2,
    /// G = d_v W - d W_v.
    pub g: Bernstein2,
    /// Formation roundoff envelopes of F and G.
    pub envelopes: (Bernstein2, Bernstein2),
    /// Solver options.
    pub options: BivariateOptions,
}

impl PlaneSystem {
    /// Forms d, F, G and the envelopes for `patch` against the plane
    /// (unit `normal`, `origin`) with geometric tolerance `tol`.
    pub fn new(patch: &RationalBezierSurface, normal: &Vec3, origin: &Vec3, tol: f64) -> Self {
        let w = patch.weight();
        let (d, db) = signed_numerator2(patch, normal, origin);
        let f = quotient_rule_numerator_u(&d, w);
        let g = quotient_rule_numerator_v(&d, w);
        let scale = |p: &Bernstein2| FORMATION_ULPS * f64::EPSILON * (p.degree_u() + p.degree_v() + 2) as f64;
        let (fe, ge) = if patch.is_polynomial() {
            let w0 = w.coeffs()[0].abs();
            (db.derivative_u_bound().scale(w0 * scale(&f)), db.derivative_v_bound().scale(w0 * scale(&g)))
        } else {
            let wa = w.abs();
            let term = |dd: Bernstein2, wd: Bernstein2| {
                let a = dot(std::slice::from_ref(&dd), std::slice::from_ref(&wa));
                let b = dot(std::slice::from_ref(&db), std::slice::from_ref(&wd));
                Bernstein2::combine(1.0, &a, 1.0, &b)
            };
            let fe = term(db.derivative_u_bound(), w.derivative_u_bound());
            let ge = term(db.derivative_v_bound(), w.derivative_v_bound());
            let (sf, sg) = (scale(&f), scale(&g));
            (fe.scale(sf), ge.scale(sg))
        };
        let (su, sv) = crate::surface::net_speeds(patch);
        let ptol = |s: f64| if s > 0.0 { (tol / (SPEED_SAFETY * s)).min(MAX_PARAM_TOL) } else { MAX_PARAM_TOL };
        let options = BivariateOptions::new([ptol(su), ptol(sv)], [0.0, 0.0]);
        Self { d, d_bound: db, f, g, envelopes: (fe, ge), options }
    }

    /// A bound of the formation roundoff of d's coefficients.
    pub fn d_roundoff(&self) -> f64 {
        FORMATION_ULPS * f64::EPSILON * (self.d.degree_u() + self.d.degree_v() + 2) as f64 * self.d_bound.max_abs()
    }
}

/// A candidate place with its signed distance, the patch it lies on and
/// its local parameters there.
#[derive(Clone, Debug)]
pub struct PlaneCandidate {
    /// The place (surface parameters).
    pub place: Place,
    /// The signed distance n·(S - o) there.
    pub value: f64,
    /// Index of the patch.
    pub patch: usize,
    /// Local (s, t) on that patch.
    pub local: (f64, f64),
}

/// Everything [`extrema_surface_plane`] finds.
#[derive(Clone, Debug, Default)]
pub struct PlaneStationary {
    /// Isolated interior stationary points, each once.
    pub points: Vec<PlaneCandidate>,
    /// Stretches (lines or whole patches) of stationary points, each once
    /// (its first point).
    pub stretches: Vec<PlaneCandidate>,
    /// The min and max of the signed distance on each patch's edges
    /// (corners included).
    pub edge_extremes: Vec<PlaneCandidate>,
}

/// The plane kernel for [`surface_stationary`]: φ = n·(S - o).
struct PlaneKernel<'a> {
    plane: &'a Plane,
    normal: Vec3,
}

impl StationaryKernel for PlaneKernel<'_> {
    fn solve(&self, patch: &RationalBezierSurface, tol: f64, stats: &mut QueryStats) -> Result<CommonZeros, QueryError> {
        let sys = PlaneSystem::new(patch, &self.normal, &self.plane.origin, tol);
        let (fe, ge) = &sys.envelopes;
        let judge = point_cell_judge(patch, sys.options.param_tol, tol);
        Ok(find_common_zeros_judged(&sys.f, &sys.g, Some((fe, ge)), &sys.options, stats, judge)?)
    }

    fn curve_extrema(&self, curve: &Curve, opts: &QueryOptions, stats: &mut QueryStats) -> Result<ExtremaResult, QueryError> {
        extrema_curve_plane(curve, self.plane, opts, stats)
    }

    fn value(&self, point: &Vec3) -> f64 {
        math::dot(&self.normal, &math::sub(point, &self.plane.origin))
    }

    /// The nearby normal must be along n (to the sine [`NORMAL_SINE`]).
    fn normal_ok(&self, _point: &Vec3, normal: &Vec3, _tol: f64) -> bool {
        math::norm(&math::cross(&self.normal, normal)) <= NORMAL_SINE
    }
}

fn candidate(patch: &SurfacePatch, k: usize, s: f64, t: f64, normal: &Vec3, origin: &Vec3) -> PlaneCandidate {
    let place = place_on_patch(patch, s, t);
    let value = math::dot(normal, &math::sub(&place.point, origin));
    PlaneCandidate { place, value, patch: k, local: (s, t) }
}

/// Every stationary point of the signed distance on every patch, the
/// stretches, and the edge extremes (see the module doc).
///
/// # Errors
/// The solver's caps; [`QueryError::Unsupported`] for a surface without
/// patches.
pub fn surface_plane_stationary(
    surface: &Surface,
    plane: &Plane,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<PlaneStationary, QueryError> {
    if surface.patches.is_empty() {
        return Err(QueryError::Unsupported { op: "extrema".into(), a: "surface without patches".into(), b: "plane".into() });
    }
    let tol = opts.tolerance;
    let normal = plane.unit_normal();
    let origin = plane.origin;
    let mut out = PlaneStationary::default();
    for found in surface_stationary(surface, &PlaneKernel { plane, normal }, opts, stats)? {
        match found {
            Found::Edge { patch: k, local: (s, t) } => out.edge_extremes.push(candidate(&surface.patches[k], k, s, t, &normal, &origin)),
            Found::Whole { patch: k } => {
                let patch = &surface.patches[k];
                let mut c = candidate(patch, k, 0.0, 0.0, &normal, &origin);
                c.place.kind = Some(ExtremumKind::Saddle);
                c.place.param_interval = Some(patch.u_range);
                out.stretches.push(c);
            }
            Found::Line { patch: k, local: (s, tt), along_v, kind, collapsed } => {
                let patch = &surface.patches[k];
                let mut c = candidate(patch, k, s, tt, &normal, &origin);
                c.place.kind = kind;
                // Where the line's image is one point (a collapsed edge: the
                // pole of a sphere patch), it is an isolated stationary point.
                if collapsed {
                    if !out.points.iter().any(|o| math::dist(&o.place.point, &c.place.point) <= POINT_CELL_TOLS * tol) {
                        out.points.push(c);
                    }
                    continue;
                }
                c.place.param_interval = Some(if along_v { patch.u_range } else { patch.v_range });
                out.stretches.push(c);
            }
            Found::Point { patch: k, local: (s, t), kind, point } => {
                if out.points.iter().any(|o| math::dist(&o.place.point, &point) <= POINT_CELL_TOLS * tol) {
                    continue;
                }
                let mut c = candidate(&surface.patches[k], k, s, t, &normal, &origin);
                c.place.kind = Some(kind);
                out.points.push(c);
            }
        }
    }
    let by_param = |a: &Place, b: &Place| a.param[0].total_cmp(&b.param[0]).then(a.param[1].total_cmp(&b.param[1]));
    out.points.sort_by(|a, b| by_param(&a.place, &b.place));
    Ok(out)
}

/// `extrema` of a surface against a plane: every stationary point of the
/// signed distance n·(S(u, v) - o) (min / max / saddle), stretches once
/// each, and the global min and max over the surface, edges and corners
/// included.
///
/// # Errors
/// As [`surface_plane_stationary`].
pub fn extrema_surface_plane(
    surface: &Surface,
    plane: &Plane,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<ExtremaResult, QueryError> {
    let st = surface_plane_stationary(surface, plane, opts, stats)?;
    Ok(assemble(&st))
}

/// The FORMAT.md answer from the stationary points.
pub(crate) fn assemble(st: &PlaneStationary) -> ExtremaResult {
    let mut extrema: Vec<Place> = st.points.iter().chain(&st.stretches).map(|c| c.place.clone()).collect();
    extrema.sort_by(|a, b| a.param[0].total_cmp(&b.param[0]).then(a.param[1].total_cmp(&b.param[1])));
    let (min, max) = global(st);
    let finish = |c: &PlaneCandidate, kind: ExtremumKind| {
        let mut p = c.place.clone();
        p.kind = Some(kind);
        p
    };
    ExtremaResult { extrema, min: finish(min, ExtremumKind::Min), max: finish(max, ExtremumKind::Max) }
}

/// The global min and max candidates of the signed distance.
pub(crate) fn global(st: &PlaneStationary) -> (&PlaneCandidate, &PlaneCandidate) {
    let all = || st.points.iter().chain(&st.stretches).chain(&st.edge_extremes);
    let min = all().min_by(|a, b| a.value.total_cmp(&b.value)).expect("a surface has edges");
    let max = all().max_by(|a, b| a.value.total_cmp(&b.value)).expect("a surface has edges");
    (min, max)
}
