//! Stationary points of the distance from a surface to a point (equations
//! 12 and 13 of the paper).
//!
//! For a patch S = X / W (equation 10) and the point Q, with
//! Y = X - Q·W (the numerators of S - Q) and the quotient-rule numerators
//! H^u = X_u W - X W_u, H^v = X_v W - X W_v (so S_u = H^u / W²),
//!
//! ```text
//! f(u, v) = Σ_c H^u_c Y_c = W³ · S_u·(S - Q) = W³ · D_u / 2,
//! g(u, v) = Σ_c H^v_c Y_c = W³ · S_v·(S - Q) = W³ · D_v / 2,     D = |S - Q|²,
//! ```
//!
//! are tensor-product Bernstein polynomials of degrees (3m - 1, 3n) and
//! (3m, 3n - 1) ((2m - 1, 2n) and (2m, 2n - 1) for a polynomial patch).
//! Since W > 0, their common zeros in \[0, 1\]² are the stationary points of D
//! on the patch; [`crate::clip::bivariate`] finds them (clip u with f's and
//! g's u-projections, then v). At a stationary point the Jacobian of (f, g)
//! is W³/2 times the Hessian of D, so it classifies each: positive definite
//! a min, negative definite a max, indefinite a saddle; a singular one
//! (a focal point) is classified by probing D around the point.
//!
//! `min` and `max` are the global ones over the whole surface: the patch
//! edges are curve problems ([`extrema_curve_point`] on the iso-curves
//! u = 0, 1 and v = 0, 1, which include the corners).
//!
//! # Degenerate cases
//! - f ≡ 0 within its roundoff (D does not depend on u: Q on the axis of a
//!   surface of revolution whose u runs around it, e.g. a cylinder): the
//!   stationary set is the lines v = v* where the edge curve u = u0 is
//!   stationary. Each is reported once: `param` = \[u0, v*\],
//!   `param_interval` = \[u0, u1\] (the u-range of the line).
//! - g ≡ 0: likewise the lines u = u*, `param` = \[u*, v0\],
//!   `param_interval` = \[v0, v1\].
//! - both (Q at the center of a spherical patch): D is constant; the patch
//!   is reported once, `param` = \[u0, v0\], `param_interval` = \[u0, u1\],
//!   kind `saddle` (as a curve's stretch). [`SurfaceStretch`] (from
//!   [`surface_stationary_points`]) keeps the full description.
//! - A cell whose image is one point to the tolerance (the pole of a sphere
//!   patch, where a whole edge maps to one point) is one stationary point.
//! - At a singular point of the parametrization (S_u × S_v = 0: the pole)
//!   f and g can vanish although the distance on the surface is not
//!   stationary (at the pole g ≡ 0 along the edge and f = 0 where the
//!   meridian is perpendicular to S - Q); such a zero is kept only if S - Q
//!   is along the surface normal there (taken at a nearby regular point).
//!
//! Tolerance: the parameter tolerance of each patch is tol / (estimate of
//! max |S_u|, |S_v| from the control net: 4·m·(w_i+1/w_i)·|ΔP|, the end
//! derivatives of the iso-curves, capped by the rigorous bound), and every zero is polished by
//! Newton's method, so points are within tol; the value tolerance of f and g
//! is their formation roundoff (an envelope restricted with each cell)
//! plus the cells' own roundoff.

use crate::bernstein::bivariate::{dot, Bernstein2};
use crate::clip::bivariate::{find_common_zeros_judged, BivariateOptions, CommonZeros, ParamBox, Verdict};
use crate::curve::Curve;
use crate::math::{self, Vec3};
use crate::query::curve_roots::FORMATION_ULPS;
use crate::query::extrema::extrema_curve_point::extrema_curve_point;
use crate::query::surface_roots::{point_cell_judge, surface_stationary, Found, StationaryKernel, MAX_PARAM_TOL, SPEED_SAFETY};
use crate::query::{ExtremaResult, ExtremumKind, Place, QueryError, QueryOptions, QueryStats};
use crate::surface::{RationalBezierSurface, Surface};

pub use crate::query::surface_roots::{cell_is_point, POINT_CELL_TOLS};
pub(crate) use crate::query::surface_roots::{edge_map, patch_edges, place_on_patch};

/// Equations 12 and 13 on one patch for one point.
#[derive(Clone, Debug)]
pub struct PatchSystem {
    /// f = Σ_c H^u_c Y_c (W³·S_u·(S - Q)).
    pub f: Bernstein2,
    /// g = Σ_c H^v_c Y_c (W³·S_v·(S - Q)).
    pub g: Bernstein2,
    /// Bounds of the terms of Y_c (|X_c| + |Q_c|·W), of H^u_c and of H^v_c:
    /// the factors of the envelopes.
    term_bounds: [Vec<Bernstein2>; 3],
    /// Y_c = X_c - Q_c·W.
    pub offsets: [Bernstein2; 3],
    /// Solver options: parameter tolerance tol / |S_u|max, tol / |S_v|max.
    pub options: BivariateOptions,
}

impl PatchSystem {
    /// Forms f, g and their envelopes for `patch` and `q`, with geometric
    /// tolerance `tol`.
    ///
    /// H^u_c = X_c,u·W - X_c·W_u is formed as its two products (for a
    /// polynomial patch, X_c,u·w); the envelope of f bounds the roundoff of
    /// forming it: K·ε·Σ_c (|X_c| + |Q_c|·W)·(|X_c,u·W| + |X_c·W_u|), the
    /// magnitudes taken coefficientwise, K = [`FORMATION_ULPS`]·(deg_u +
    /// deg_v + 2); likewise for g.
    pub fn new(patch: &RationalBezierSurface, q: &Vec3, tol: f64) -> Self {
        let x = patch.numerators();
        let w = patch.weight();
        let polynomial = patch.is_polynomial();
        // (H_c, bound of its terms) for each coordinate, in u or v.
        let partial = |xc: &Bernstein2, in_u: bool| -> (Bernstein2, Bernstein2) {
            let d = if in_u { xc.derivative_u() } else { xc.derivative_v() };
            if polynomial {
                let w0 = w.coeffs()[0];
                let bound = if in_u { xc.derivative_u_bound() } else { xc.derivative_v_bound() }.scale(w0.abs());
                return (d.scale(w0), bound);
            }
            let wd = if in_u { w.derivative_u() } else { w.derivative_v() };
            let a = dot(std::slice::from_ref(&d), std::slice::from_ref(w));
            let b = dot(std::slice::from_ref(xc), std::slice::from_ref(&wd));
            let bound = Bernstein2::combine(1.0, &a.abs(), 1.0, &b.abs());
            (Bernstein2::combine(1.0, &a, -1.0, &b), bound)
        };
        let (mut hu, mut hub, mut hv, mut hvb) =
            (Vec::with_capacity(3), Vec::with_capacity(3), Vec::with_capacity(3), Vec::with_capacity(3));
        for xc in x {
            let (h, b) = partial(xc, true);
            hu.push(h);
            hub.push(b);
            let (h, b) = partial(xc, false);
            hv.push(h);
            hvb.push(b);
        }
        let offsets = [x[0].add_scaled(w, -q[0]), x[1].add_scaled(w, -q[1]), x[2].add_scaled(w, -q[2])];
        let f = dot(&offsets, &hu);
        let g = dot(&offsets, &hv);
        let yb = [x[0].abs().add_scaled(w, q[0].abs()), x[1].abs().add_scaled(w, q[1].abs()), x[2].abs().add_scaled(w, q[2].abs())];
        let (wmin, _) = w.bounds();
        let bound = |h: &[Bernstein2]| h.iter().map(|p| p.max_abs() * p.max_abs()).sum::<f64>().sqrt() / (wmin * wmin);
        let (est_u, est_v) = crate::surface::net_speeds(patch);
        let speed_u = bound(&hu).min(SPEED_SAFETY * est_u);
        let speed_v = bound(&hv).min(SPEED_SAFETY * est_v);
        let ptol = |s: f64| if s > 0.0 { (tol / s).min(MAX_PARAM_TOL) } else { MAX_PARAM_TOL };
        let options = BivariateOptions::new([ptol(speed_u), ptol(speed_v)], [0.0, 0.0]);
        Self { f, g, term_bounds: [yb.to_vec(), hub, hvb], offsets, options }
    }

    /// The factor K·ε of an envelope of `p`'s degrees.
    fn envelope_scale(p: &Bernstein2) -> f64 {
        FORMATION_ULPS * f64::EPSILON * (p.degree_u() + p.degree_v() + 2) as f64
    }

    /// The formation roundoff envelopes of f and g (coefficientwise, >= 0,
    /// their degrees): K·ε·Σ_c Yb_c·Hb_c.
    pub fn envelopes(&self) -> (Bernstein2, Bernstein2) {
        let [yb, hub, hvb] = &self.term_bounds;
        (dot(yb, hub).scale(Self::envelope_scale(&self.f)), dot(yb, hvb).scale(Self::envelope_scale(&self.g)))
    }

    /// False when f and g certainly do not vanish identically: some
    /// coefficient of each exceeds a bound of every envelope coefficient
    /// (K·ε·Σ_c max Yb_c · max Hb_c: a product's coefficients are convex
    /// combinations of products of coefficients) plus the roundoff. Then
    /// the envelopes are not needed for the vanishing test.
    pub fn may_vanish(&self) -> bool {
        let [yb, hub, hvb] = &self.term_bounds;
        let bound = |h: &[Bernstein2], p: &Bernstein2| {
            let e: f64 = yb.iter().zip(h).map(|(a, b)| a.max_abs() * b.max_abs()).sum::<f64>() * Self::envelope_scale(p);
            e + crate::clip::ROUNDOFF_ULPS * f64::EPSILON * (p.degree_u() + p.degree_v() + 2) as f64 * p.max_abs()
        };
        self.f.max_abs() <= bound(hub, &self.f) || self.g.max_abs() <= bound(hvb, &self.g)
    }

    /// The common zeros of f and g (stationary points of D on the patch),
    /// with a caller's judge (see [`find_common_zeros_judged`]).
    /// `minima_only`: the caller needs the minima only (a distance), so the
    /// envelopes serve the vanishing test alone
    /// ([`BivariateOptions::envelopes_in_cells`]).
    pub fn solve(
        &self,
        minima_only: bool,
        stats: &mut QueryStats,
        judge: impl FnMut(&ParamBox) -> Verdict,
    ) -> Result<crate::clip::bivariate::CommonZeros, QueryError> {
        let opts = BivariateOptions { envelopes_in_cells: !minima_only, ..self.options };
        if minima_only && !self.may_vanish() {
            return Ok(find_common_zeros_judged(&self.f, &self.g, None, &opts, stats, judge)?);
        }
        let (fe, ge) = self.envelopes();
        Ok(find_common_zeros_judged(&self.f, &self.g, Some((&fe, &ge)), &opts, stats, judge)?)
    }

    /// True when one side of the cell is converged and the other is not
    /// (the cells along a collapsed edge).
    pub fn is_thin(&self, cell: &ParamBox) -> bool {
        crate::query::surface_roots::is_thin(self.options.param_tol, cell)
    }
}

/// A stretch of stationary points (see the module doc): the box
/// `u` × `v` in surface parameters, with one of them degenerate for a line.
#[derive(Clone, Debug, PartialEq)]
pub struct SurfaceStretch {
    /// Surface u range (u0 = u1 for a line u = u*).
    pub u: [f64; 2],
    /// Surface v range (v0 = v1 for a line v = v*).
    pub v: [f64; 2],
    /// The place reported for it (its first point).
    pub place: Place,
    /// Its distance (the same all along it).
    pub distance: f64,
}

/// A stationary point, end or edge extremum, with its distance.
#[derive(Clone, Debug)]
pub struct SurfaceCandidate {
    /// The place (surface parameters).
    pub place: Place,
    /// |S - Q| there.
    pub distance: f64,
}

/// Everything [`extrema_surface_point`] finds.
#[derive(Clone, Debug)]
pub struct SurfaceStationary {
    /// Isolated stationary points, each once.
    pub points: Vec<SurfaceCandidate>,
    /// Stretches (lines, or whole patches) of stationary points.
    pub stretches: Vec<SurfaceStretch>,
    /// The global min and max of the distance on each patch's edges
    /// (corners included).
    pub edge_extremes: Vec<SurfaceCandidate>,
}

/// The point kernel for [`surface_stationary`]: φ = |S - q|.
struct PointKernel<'a> {
    q: &'a Vec3,
}

impl StationaryKernel for PointKernel<'_> {
    fn solve(&self, patch: &RationalBezierSurface, tol: f64, stats: &mut QueryStats) -> Result<CommonZeros, QueryError> {
        let sys = PatchSystem::new(patch, self.q, tol);
        sys.solve(false, stats, point_cell_judge(patch, sys.options.param_tol, tol))
    }

    fn curve_extrema(&self, curve: &Curve, opts: &QueryOptions, stats: &mut QueryStats) -> Result<ExtremaResult, QueryError> {
        extrema_curve_point(curve, self.q, opts, stats)
    }

    fn value(&self, point: &Vec3) -> f64 {
        math::dist(point, self.q)
    }

    /// S - Q must be along the surface normal: its tangential part within
    /// [`POINT_CELL_TOLS`] tolerances.
    fn normal_ok(&self, point: &Vec3, normal: &Vec3, tol: f64) -> bool {
        let r = math::sub(point, self.q);
        math::norm(&math::cross(&r, normal)) <= POINT_CELL_TOLS * tol
    }
}

/// Every stationary point of |S - q| on every patch (each once, sorted by
/// surface parameters), the stretches, and the edge extremes.
///
/// # Errors
/// The solver's caps ([`crate::clip::bivariate::MAX_CELLS`] cells per
/// patch; a curve of stationary points that neither function's vanishing
/// explains, e.g. a surface of revolution parametrized obliquely to its
/// axis with Q on the axis); [`QueryError::Unsupported`] for a surface
/// without patches.
pub fn surface_stationary_points(
    surface: &Surface,
    q: &Vec3,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<SurfaceStationary, QueryError> {
    if surface.patches.is_empty() {
        return Err(crate::query::distance::distance_surface_point::no_patches("extrema"));
    }
    let mut out = SurfaceStationary { points: Vec::new(), stretches: Vec::new(), edge_extremes: Vec::new() };
    for found in surface_stationary(surface, &PointKernel { q }, opts, stats)? {
        match found {
            Found::Edge { patch, local: (s, t) } => {
                let place = place_on_patch(&surface.patches[patch], s, t);
                out.edge_extremes.push(SurfaceCandidate { distance: math::dist(&place.point, q), place });
            }
            Found::Whole { patch } => {
                let patch = &surface.patches[patch];
                let mut place = place_on_patch(patch, 0.0, 0.0);
                place.kind = Some(ExtremumKind::Saddle);
                place.param_interval = Some(patch.u_range);
                let distance = math::dist(&place.point, q);
                out.stretches.push(SurfaceStretch { u: patch.u_range, v: patch.v_range, place, distance });
            }
            Found::Line { patch, local: (s, tt), along_v, kind, .. } => {
                let patch = &surface.patches[patch];
                let mut place = place_on_patch(patch, s, tt);
                place.kind = kind;
                let [su, sv] = patch.to_surface_params(s, tt);
                let (u, v) = if along_v { (patch.u_range, [sv, sv]) } else { ([su, su], patch.v_range) };
                place.param_interval = Some(if along_v { patch.u_range } else { patch.v_range });
                let distance = math::dist(&place.point, q);
                out.stretches.push(SurfaceStretch { u, v, place, distance });
            }
            Found::Point { patch, local: (s, t), kind, .. } => {
                let mut place = place_on_patch(&surface.patches[patch], s, t);
                place.kind = Some(kind);
                let distance = math::dist(&place.point, q);
                out.points.push(SurfaceCandidate { place, distance });
            }
        }
    }
    let by_param = |a: &Place, b: &Place| a.param[0].total_cmp(&b.param[0]).then(a.param[1].total_cmp(&b.param[1]));
    out.points.sort_by(|a, b| by_param(&a.place, &b.place));
    Ok(out)
}

/// `extrema` of a surface against a point: every stationary point of the
/// distance (min / max / saddle), and the global min and max over the
/// surface, edges and corners included. Stretches are reported once each
/// (see the module doc).
///
/// # Errors
/// As [`surface_stationary_points`].
pub fn extrema_surface_point(
    surface: &Surface,
    q: &Vec3,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<ExtremaResult, QueryError> {
    let st = surface_stationary_points(surface, q, opts, stats)?;
    let mut extrema: Vec<Place> = st.points.iter().map(|c| c.place.clone()).collect();
    extrema.extend(st.stretches.iter().map(|s| s.place.clone()));
    extrema.sort_by(|a, b| a.param[0].total_cmp(&b.param[0]).then(a.param[1].total_cmp(&b.param[1])));
    let all: Vec<(&Place, f64)> = st
        .points
        .iter()
        .map(|c| (&c.place, c.distance))
        .chain(st.stretches.iter().map(|s| (&s.place, s.distance)))
        .chain(st.edge_extremes.iter().map(|c| (&c.place, c.distance)))
        .collect();
    let min = all.iter().min_by(|a, b| a.1.total_cmp(&b.1)).expect("a surface has edges");
    let max = all.iter().max_by(|a, b| a.1.total_cmp(&b.1)).expect("a surface has edges");
    let finish = |p: &Place, kind: ExtremumKind| {
        let mut p = p.clone();
        p.kind = Some(kind);
        p
    };
    Ok(ExtremaResult { extrema, min: finish(min.0, ExtremumKind::Min), max: finish(max.0, ExtremumKind::Max) })
}
