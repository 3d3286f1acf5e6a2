//! Stationary points of a scalar function on a surface: the shared skeleton
//! of the surface `extrema` kernels (against a point, against a plane),
//! as [`curve_roots`](crate::query::curve_roots) is for curves.
//!
//! A kernel supplies, per patch, the pair (f, g) of Bernstein2 numerators of
//! the partial derivatives of its function φ (their common zeros in
//! \[0, 1\]² are the interior stationary points, found by
//! [`crate::clip::bivariate`]), the curve kernel for the patch edges, φ
//! itself (for classification by probing) and the test at a singular point
//! of the parametrization. [`surface_stationary`] then does what both
//! kernels share:
//!
//! 1. the edges u = 0, 1 and v = 0, 1 by the curve kernel (their global min
//!    and max, corners included);
//! 2. the interior by the bivariate solver, with cells whose image is one
//!    point to [`POINT_CELL_TOLS`] tolerances (a collapsed edge) accepted
//!    as one zero;
//! 3. f ≡ g ≡ 0 (φ constant on the patch): one stretch for the patch;
//!    f ≡ 0 (φ depends on v only) or g ≡ 0: the stationary points of the
//!    edge curve u = 0 (v = 0), each a line across the patch, flagged when
//!    the line's image is one point;
//! 4. each common zero kept when it is geometrically stationary (see
//!    [`StationaryKernel::normal_ok`]), classified by the Jacobian (the
//!    Hessian of φ up to a positive factor) or, where that is singular, by
//!    probing φ on a small circle, and merged with another within
//!    [`POINT_CELL_TOLS`] tolerances in space (a zero on a joint is found by
//!    both patches).

use crate::clip::bivariate::{is_degenerate, CommonZero, CommonZeros, ParamBox, Vanishing, Verdict};
use crate::curve::Curve;
use crate::math::{self, Vec3};
use crate::query::{ExtremaResult, ExtremumKind, Place, QueryError, QueryOptions, QueryStats};
use crate::surface::{RationalBezierSurface, Surface, SurfacePatch};

/// A cell whose image (the control box of the restricted patch) is within
/// this many tolerances is one point (a collapsed edge: the pole of a
/// sphere patch).
pub const POINT_CELL_TOLS: f64 = 4.0;

/// Largest parameter tolerance (a patch that hardly moves still gets its
/// stationary points placed to 1e-3 of its parameters).
pub const MAX_PARAM_TOL: f64 = 1e-3;

/// The parameter tolerance uses this multiple of the net's speed estimate
/// ([`net_speeds`](crate::surface::net_speeds)).
pub const SPEED_SAFETY: f64 = 4.0;

/// Probing step (share of the unit square) for classifying a degenerate
/// stationary point by the function around it.
const PROBE_STEP: f64 = 1e-4;

/// A singular point of the parametrization: |S_u × S_v| below this share
/// of |S_u|·|S_v|.
const SINGULAR_SINE: f64 = 1e-8;

/// Step (share of the unit square) towards the patch center at which the
/// normal of a singular point is taken.
const NORMAL_PROBE: f64 = 1e-6;

/// An edge of a patch as a curve, with the map from its curve parameter t
/// to the patch's local (s, t).
pub(crate) type PatchEdge = (Curve, fn(f64) -> (f64, f64));

/// The four edges of a patch: u = 0, u = 1 (curves in v), v = 0, v = 1.
pub(crate) fn patch_edges(patch: &RationalBezierSurface) -> [PatchEdge; 4] {
    std::array::from_fn(|e| patch_edge(patch, e))
}

/// Edge `e` of [`patch_edges`] alone (0: u = 0, 1: u = 1, 2: v = 0, 3: v = 1).
pub(crate) fn patch_edge(patch: &RationalBezierSurface, e: usize) -> PatchEdge {
    (Curve::from_bezier(patch.edge(e)), edge_map(e))
}

/// The map from edge `e`'s curve parameter to the patch's local (s, t), in
/// the order of [`patch_edges`] (and of [`crate::surface::Surface::edge_curves`]).
pub(crate) fn edge_map(e: usize) -> fn(f64) -> (f64, f64) {
    match e {
        0 => |t| (0.0, t),
        1 => |t| (1.0, t),
        2 => |t| (t, 0.0),
        _ => |t| (t, 1.0),
    }
}

/// A place on a patch at local (s, t).
pub(crate) fn place_on_patch(patch: &SurfacePatch, s: f64, t: f64) -> Place {
    Place { param: crate::query::Params::from_slice(&patch.to_surface_params(s, t)), point: patch.bezier.eval(s, t), ..Default::default() }
}

/// True when the image of `cell` (its restricted control box) is within
/// [`POINT_CELL_TOLS`] tolerances.
pub fn cell_is_point(patch: &RationalBezierSurface, cell: &ParamBox, tol: f64) -> bool {
    let (lo, hi) = patch.restrict(cell.u[0], cell.u[1], cell.v[0], cell.v[1]).control_box();
    math::dist(&lo, &hi) <= POINT_CELL_TOLS * tol
}

/// True when one side of the cell is converged and the other is not (the
/// cells along a collapsed edge), for parameter tolerances `param_tol`.
pub fn is_thin(param_tol: [f64; 2], cell: &ParamBox) -> bool {
    let [pu, pv] = param_tol;
    (cell.width_u() <= pu) != (cell.width_v() <= pv)
}

/// What a surface `extrema` kernel supplies to [`surface_stationary`].
pub trait StationaryKernel {
    /// The common zeros of (f, g) on one patch, a thin cell whose image is
    /// one point accepted as one zero ([`point_cell_judge`]).
    fn solve(&self, patch: &RationalBezierSurface, tol: f64, stats: &mut QueryStats) -> Result<CommonZeros, QueryError>;

    /// The curve kernel's extrema on an edge (or iso-) curve of a patch.
    fn curve_extrema(&self, curve: &Curve, opts: &QueryOptions, stats: &mut QueryStats) -> Result<ExtremaResult, QueryError>;

    /// φ at a point of the patch (for probing a degenerate stationary
    /// point).
    fn value(&self, point: &Vec3) -> f64;

    /// At a singular point of the parametrization (a collapsed edge), with
    /// the unit normal taken at a nearby regular point: is the point
    /// stationary on the surface?
    fn normal_ok(&self, point: &Vec3, normal: &Vec3, tol: f64) -> bool;
}

/// What [`surface_stationary`] finds on one patch, in local parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Found {
    /// The global min or max of φ on an edge of the patch.
    Edge {
        /// Patch index.
        patch: usize,
        /// Local (s, t).
        local: (f64, f64),
    },
    /// φ is constant on the whole patch.
    Whole {
        /// Patch index.
        patch: usize,
    },
    /// A line of stationary points across the patch through `local`
    /// (`along_v`: the line v = t, running in u; else u = s, running in v).
    Line {
        /// Patch index.
        patch: usize,
        /// Local (s, t) of its point on the edge.
        local: (f64, f64),
        /// The line runs in u (f ≡ 0).
        along_v: bool,
        /// Its kind on the edge curve.
        kind: Option<ExtremumKind>,
        /// The line's image is one point (a collapsed edge).
        collapsed: bool,
    },
    /// An isolated interior stationary point (merged across patches).
    Point {
        /// Patch index.
        patch: usize,
        /// Local (s, t).
        local: (f64, f64),
        /// min / max / saddle.
        kind: ExtremumKind,
        /// Its point.
        point: Vec3,
    },
}

/// Every stationary point, line and edge extreme of a kernel's function on
/// every patch (see the module doc), in order of discovery.
///
/// # Errors
/// The solver's caps and the curve kernel's errors.
pub fn surface_stationary<K: StationaryKernel>(
    surface: &Surface,
    kernel: &K,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<Vec<Found>, QueryError> {
    let tol = opts.tolerance;
    let mut out = Vec::new();
    let mut points: Vec<Vec3> = Vec::new();
    for (k, patch) in surface.patches.iter().enumerate() {
        let bez = &patch.bezier;
        for (curve, map) in patch_edges(bez) {
            let e = kernel.curve_extrema(&curve, opts, stats)?;
            for p in [e.min, e.max] {
                out.push(Found::Edge { patch: k, local: map(p.param[0]) });
            }
        }
        let zeros = kernel.solve(bez, tol, stats)?;
        match zeros.vanishing {
            Vanishing::Neither => {}
            Vanishing::Both => {
                out.push(Found::Whole { patch: k });
                continue;
            }
            Vanishing::F | Vanishing::G => {
                // φ depends on one parameter only: the edge curve along it
                // has the stationary values; each is a line across the patch.
                let along_v = zeros.vanishing == Vanishing::F;
                let curve = Curve::from_bezier(if along_v { bez.iso_u(0.0) } else { bez.iso_v(0.0) });
                let e = kernel.curve_extrema(&curve, opts, stats)?;
                for p in e.extrema {
                    let t = p.param[0];
                    let (s, tt) = if along_v { (0.0, t) } else { (t, 0.0) };
                    let line = if along_v { bez.iso_v(tt) } else { bez.iso_u(s) };
                    let (lo, hi) = line.control_box();
                    let collapsed = math::dist(&lo, &hi) <= POINT_CELL_TOLS * tol;
                    out.push(Found::Line { patch: k, local: (s, tt), along_v, kind: p.kind, collapsed });
                }
                continue;
            }
        }
        for z in &zeros.zeros {
            if !geometrically_stationary(kernel, bez, z.u, z.v, tol) {
                continue;
            }
            let point = bez.eval(z.u, z.v);
            // A zero on a joint between patches is found in both.
            if points.iter().any(|p| math::dist(p, &point) <= POINT_CELL_TOLS * tol) {
                continue;
            }
            let kind = classify(bez, z, tol, |x| kernel.value(x));
            points.push(point);
            out.push(Found::Point { patch: k, local: (z.u, z.v), kind, point });
        }
    }
    Ok(out)
}

/// The judge every surface `extrema` kernel hands the solver: a thin cell
/// whose image is one point is one zero.
pub fn point_cell_judge<'a>(patch: &'a RationalBezierSurface, param_tol: [f64; 2], tol: f64) -> impl FnMut(&ParamBox) -> Verdict + 'a {
    move |cell| if is_thin(param_tol, cell) && cell_is_point(patch, cell, tol) { Verdict::Accept } else { Verdict::Continue }
}

/// min / max / saddle of a common zero of (f, g): by the Jacobian (a
/// positive multiple of the Hessian of φ at a stationary point) where it is
/// regular, else by probing φ (`value` at a surface point) on a small
/// circle around the point.
pub(crate) fn classify(patch: &RationalBezierSurface, z: &CommonZero, tol: f64, value: impl Fn(&Vec3) -> f64) -> ExtremumKind {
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
    let f0 = value(&patch.eval(z.u, z.v));
    let eps = tol * 1e-3;
    let (mut up, mut down) = (true, true);
    for k in 0..8 {
        let a = k as f64 * std::f64::consts::FRAC_PI_4;
        let (u, v) = (z.u + PROBE_STEP * a.cos(), z.v + PROBE_STEP * a.sin());
        if !(0.0..=1.0).contains(&u) || !(0.0..=1.0).contains(&v) {
            continue;
        }
        let d = value(&patch.eval(u, v)) - f0;
        up &= d > eps;
        down &= d < -eps;
    }
    match (up, down) {
        (true, false) => ExtremumKind::Min,
        (false, true) => ExtremumKind::Max,
        _ => ExtremumKind::Saddle,
    }
}

/// True unless (u, v) is a singular point of the parametrization (a
/// collapsed edge: the pole of a sphere patch) at which the kernel's
/// [`StationaryKernel::normal_ok`] says no. There (f, g) vanish for a
/// reason of the parametrization only; the normal is taken at a nearby
/// regular point (a step [`NORMAL_PROBE`] towards the patch center).
fn geometrically_stationary<K: StationaryKernel>(kernel: &K, patch: &RationalBezierSurface, u: f64, v: f64, tol: f64) -> bool {
    let (su, sv) = patch.partials(u, v);
    let (nu, nv) = (math::norm(&su), math::norm(&sv));
    if nu > 0.0 && nv > 0.0 && math::norm(&math::cross(&su, &sv)) > SINGULAR_SINE * nu * nv {
        return true;
    }
    let (pu, pv) = (u + NORMAL_PROBE * (0.5 - u).signum(), v + NORMAL_PROBE * (0.5 - v).signum());
    let (a, b) = patch.partials(pu, pv);
    let nn = math::cross(&a, &b);
    let len = math::norm(&nn);
    if len == 0.0 {
        return true;
    }
    kernel.normal_ok(&patch.eval(u, v), &math::scale(&nn, 1.0 / len), tol)
}
