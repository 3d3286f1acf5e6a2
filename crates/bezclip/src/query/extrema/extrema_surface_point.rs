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
use crate::clip::bivariate::{find_common_zeros_judged, is_degenerate, BivariateOptions, CommonZero, ParamBox, Vanishing, Verdict};
use crate::curve::Curve;
use crate::math::{self, Vec3};
use crate::query::curve_roots::FORMATION_ULPS;
use crate::query::extrema::extrema_curve_point::extrema_curve_point;
use crate::query::{ExtremaResult, ExtremumKind, Place, QueryError, QueryOptions, QueryStats};
use crate::surface::{RationalBezierSurface, Surface, SurfacePatch};

/// A cell whose image (the control box of the restricted patch) is within
/// this many tolerances is one point (a collapsed edge: the pole of a
/// sphere patch).
pub const POINT_CELL_TOLS: f64 = 4.0;

/// Largest parameter tolerance (a patch that hardly moves still gets its
/// stationary points placed to 1e-3 of its parameters).
const MAX_PARAM_TOL: f64 = 1e-3;

/// Probing step (share of the unit square) for classifying a degenerate
/// stationary point by the distance around it.
const PROBE_STEP: f64 = 1e-4;

/// The parameter tolerance uses this multiple of the net's speed estimate
/// ([`net_speeds`](crate::surface::net_speeds)) where that is below the rigorous bound.
const SPEED_SAFETY: f64 = 4.0;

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
        let [pu, pv] = self.options.param_tol;
        (cell.width_u() <= pu) != (cell.width_v() <= pv)
    }
}

/// True when the image of `cell` (its restricted control box) is within
/// [`POINT_CELL_TOLS`] tolerances.
pub fn cell_is_point(patch: &RationalBezierSurface, cell: &ParamBox, tol: f64) -> bool {
    let (lo, hi) = patch.restrict(cell.u[0], cell.u[1], cell.v[0], cell.v[1]).control_box();
    math::dist(&lo, &hi) <= POINT_CELL_TOLS * tol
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

/// An edge of a patch as a curve, with the map from its curve parameter t
/// to the patch's local (s, t).
pub(crate) type PatchEdge = (Curve, fn(f64) -> (f64, f64));

/// The four edges of a patch: u = 0, u = 1 (curves in v), v = 0, v = 1.
pub(crate) fn patch_edges(patch: &RationalBezierSurface) -> [PatchEdge; 4] {
    [
        (Curve::from_bezier(patch.iso_u(0.0)), |t| (0.0, t)),
        (Curve::from_bezier(patch.iso_u(1.0)), |t| (1.0, t)),
        (Curve::from_bezier(patch.iso_v(0.0)), |t| (t, 0.0)),
        (Curve::from_bezier(patch.iso_v(1.0)), |t| (t, 1.0)),
    ]
}

/// A place on a patch at local (s, t).
pub(crate) fn place_on_patch(patch: &SurfacePatch, s: f64, t: f64) -> Place {
    Place { param: crate::query::Params::from_slice(&patch.to_surface_params(s, t)), point: patch.bezier.eval(s, t), ..Default::default() }
}

/// D = |S - Q|² at local (u, v).
fn dist2(patch: &RationalBezierSurface, q: &Vec3, u: f64, v: f64) -> f64 {
    let p = patch.eval(u, v);
    let d = math::sub(&p, q);
    math::dot(&d, &d)
}

/// min / max / saddle of a common zero of (f, g): by the Jacobian (W³/2
/// times the Hessian of D) where it is regular, else by probing D on a
/// small circle around the point.
pub fn classify(patch: &RationalBezierSurface, q: &Vec3, z: &CommonZero, tol: f64) -> ExtremumKind {
    let j = &z.jacobian;
    if !is_degenerate(j) {
        let (a, c) = (j[0][0], j[1][1]);
        let b = 0.5 * (j[0][1] + j[1][0]);
        let det = a * c - b * b;
        if det < 0.0 {
            return ExtremumKind::Saddle;
        }
        if det > 0.0 {
            return if a + c > 0.0 { ExtremumKind::Min } else { ExtremumKind::Max };
        }
    }
    let d0 = dist2(patch, q, z.u, z.v).sqrt();
    let eps = tol * 1e-3;
    let (mut up, mut down) = (true, true);
    for k in 0..8 {
        let a = k as f64 * std::f64::consts::FRAC_PI_4;
        let (u, v) = (z.u + PROBE_STEP * a.cos(), z.v + PROBE_STEP * a.sin());
        if !(0.0..=1.0).contains(&u) || !(0.0..=1.0).contains(&v) {
            continue;
        }
        let d = dist2(patch, q, u, v).sqrt() - d0;
        up &= d > eps;
        down &= d < -eps;
    }
    match (up, down) {
        (true, false) => ExtremumKind::Min,
        (false, true) => ExtremumKind::Max,
        _ => ExtremumKind::Saddle,
    }
}

/// A singular point of the parametrization: |S_u × S_v| below this share
/// of |S_u|·|S_v| (or a partial below it relative to the other).
const SINGULAR_SINE: f64 = 1e-8;

/// Step (share of the unit square) towards the patch center at which the
/// normal of a singular point is taken.
const NORMAL_PROBE: f64 = 1e-6;

/// True unless (u, v) is a singular point of the parametrization (a
/// collapsed edge: the pole of a sphere patch, where S_v = 0) at which
/// S - Q is not normal to the surface. There (f, g) vanish for a reason of
/// the parametrization only: at the pole g ≡ 0 along the edge, and f = 0
/// where the meridian is perpendicular to S - Q, but the distance on the
/// surface is not stationary unless S - Q is along the pole's normal. The
/// normal is taken at a nearby regular point; S - Q must be normal to it to
/// within [`POINT_CELL_TOLS`] tolerances.
fn geometrically_stationary(patch: &RationalBezierSurface, q: &Vec3, u: f64, v: f64, tol: f64) -> bool {
    let (su, sv) = patch.partials(u, v);
    let (nu, nv) = (math::norm(&su), math::norm(&sv));
    let n = math::cross(&su, &sv);
    if math::norm(&n) > SINGULAR_SINE * nu * nv && nu > 0.0 && nv > 0.0 {
        return true;
    }
    let (pu, pv) = (u + NORMAL_PROBE * (0.5 - u).signum(), v + NORMAL_PROBE * (0.5 - v).signum());
    let (a, b) = patch.partials(pu, pv);
    let normal = math::cross(&a, &b);
    let len = math::norm(&normal);
    if len == 0.0 {
        return true;
    }
    let r = math::sub(&patch.eval(u, v), q);
    let tangential = math::norm(&math::cross(&r, &math::scale(&normal, 1.0 / len)));
    tangential <= POINT_CELL_TOLS * tol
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
    let tol = opts.tolerance;
    let mut out = SurfaceStationary { points: Vec::new(), stretches: Vec::new(), edge_extremes: Vec::new() };
    for patch in &surface.patches {
        let bez = &patch.bezier;
        for (curve, map) in patch_edges(bez) {
            let e = extrema_curve_point(&curve, q, opts, stats)?;
            for p in [e.min, e.max] {
                let (s, t) = map(p.param[0]);
                let place = place_on_patch(patch, s, t);
                out.edge_extremes.push(SurfaceCandidate { distance: math::dist(&place.point, q), place });
            }
        }
        let sys = PatchSystem::new(bez, q, tol);
        let zeros =
            sys.solve(
                false,
                stats,
                |cell| if sys.is_thin(cell) && cell_is_point(bez, cell, tol) { Verdict::Accept } else { Verdict::Continue },
            )?;
        match zeros.vanishing {
            Vanishing::Neither => {}
            Vanishing::Both => {
                let mut place = place_on_patch(patch, 0.0, 0.0);
                place.kind = Some(ExtremumKind::Saddle);
                place.param_interval = Some(patch.u_range);
                let distance = math::dist(&place.point, q);
                out.stretches.push(SurfaceStretch { u: patch.u_range, v: patch.v_range, place, distance });
                continue;
            }
            Vanishing::F | Vanishing::G => {
                // D depends on one parameter only: the edge curve along it
                // has the stationary values; each is a line across the patch.
                let along_v = zeros.vanishing == Vanishing::F;
                let curve = Curve::from_bezier(if along_v { bez.iso_u(0.0) } else { bez.iso_v(0.0) });
                let e = extrema_curve_point(&curve, q, opts, stats)?;
                for p in e.extrema {
                    let t = p.param[0];
                    let (s, tt) = if along_v { (0.0, t) } else { (t, 0.0) };
                    let mut place = place_on_patch(patch, s, tt);
                    place.kind = p.kind;
                    let [su, sv] = patch.to_surface_params(s, tt);
                    let (u, v) = if along_v { (patch.u_range, [sv, sv]) } else { ([su, su], patch.v_range) };
                    place.param_interval = Some(if along_v { patch.u_range } else { patch.v_range });
                    let distance = math::dist(&place.point, q);
                    out.stretches.push(SurfaceStretch { u, v, place, distance });
                }
                continue;
            }
        }
        for z in &zeros.zeros {
            if !geometrically_stationary(bez, q, z.u, z.v, tol) {
                continue;
            }
            let mut place = place_on_patch(patch, z.u, z.v);
            place.kind = Some(classify(bez, q, z, tol));
            let distance = math::dist(&place.point, q);
            // A zero on a joint between patches is found in both.
            if out.points.iter().any(|c| math::dist(&c.place.point, &place.point) <= POINT_CELL_TOLS * tol) {
                continue;
            }
            out.points.push(SurfaceCandidate { place, distance });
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
