//! Tracing the zero set of an implicit function on a surface: the
//! intersection curves (polylines in (u, v) and in space) and the isolated
//! touchings of FORMAT.md `intersect` for a surface `a`, shared by the
//! sphere, plane, ellipsoid and metaball kernels.
//!
//! # The function
//!
//! A kernel supplies a [`TracedField`]: on each patch S = X / W a function
//! N(u, v) with the sign of the implicit function of the other shape at
//! S(u, v) (negative inside), as a [`Bernstein2`] on any cell of the
//! parameter square, with its envelope E (|N| <= E is "within the
//! tolerance of the zero set", plus the roundoff of forming N). For a ball
//! N = Σ_c (X_c - c_c W)² - R² W² (the sphere test of equation 11, degrees
//! (2m, 2n)); for a plane the signed-distance numerator n·X - (n·o)·W
//! (degrees (m, n)); for metaballs one composed polynomial per cell whose
//! set of active balls is fixed (degrees (6m, 6n)). A cell on which N is
//! not one polynomial (a metaball's support sphere crosses it) is *inexact*:
//! its envelope also bounds the difference to the polynomial used, and it
//! is never certified or flat, only split (or found empty, or tiny), unless
//! the field says that difference is a small share of the tolerance band.
//! The crossings along iso-parameter lines come from the field's curve
//! kernel on the line (the same function along a rational curve).
//!
//! # Tracing (section 4: crossings along iso-parameter curves)
//!
//! The parameter square is cut into cells by iso-parameter lines
//! (u = const, v = const); on each line the crossings with the zero set are
//! found by the curve kernel: the line is the rational curve
//! [`iso_u`](RationalBezierSurface::iso_u) / `iso_v`, and the field's
//! curve function on it is solved by the clipping solver
//! ([`TracedField::line_zeros`]: simple crossings, and touchings flagged
//! tangent). Each line is solved once over the whole patch; every cell edge
//! on it takes the crossings in its own half-open stretch, so neighbouring
//! cells of any sizes see the same crossings. A cell, with N restricted to
//! it, is
//!
//! - **empty** when every coefficient of N exceeds that of E (outside
//!   beyond the tolerance), or every one is below -E (inside; the patch
//!   then meets a solid: [`TracedField::solid`]);
//! - **certified** when ∂N/∂v (or ∂N/∂u) has coefficients of one sign
//!   beyond roundoff: N is strictly monotone along every u-line in the cell,
//!   so the zero set in the cell is a union of graphs v = g(u) over disjoint
//!   u-intervals whose ends are crossings on the cell's edges. Sorting the
//!   edge crossings by u and pairing them (1st with 2nd, 3rd with 4th, ...)
//!   joins them exactly as the curve does. A touching crossing (an
//!   iso-line tangent to the curve) counts twice: paired with itself it is
//!   a curve that only touches the edge from outside the cell; between two
//!   others, a curve that touches it from inside;
//! - **flat** when every |coefficient| is within E: the whole cell is within
//!   the tolerance of the zero set (a tangent contact);
//! - **tiny** when its size in space is under the tolerance (or the depth
//!   cap is reached: a singular point of N = 0);
//! - otherwise split in four, off the middle
//!   ([`SPLIT_U`], [`SPLIT_V`]: grid vertices then avoid the symmetric
//!   places where a constructed input tends to put a crossing).
//!
//! Flat and tiny cells join their simple crossings through the cell (in
//! angular order, opposite ones across the center when there are four or
//! more: the curves crossing at a saddle-type tangency); with none, the
//! cell is a candidate touching. Touchings (the zero set tangent to the patch)
//! are polished by Newton's method on the tangency condition, kept when within the
//! tolerance of the zero set, merged when closer than the width of the
//! tolerance region around a tangent contact ([`TracedField::merge_radius`]; 4·√(2·R·tol) for a ball), and dropped
//! when a traced curve passes there. Tangent crossings on the patch edges
//! that no curve uses are touchings on the patch boundary.
//!
//! # Refinement
//!
//! Each pair of crossings in a certified cell is one arc. Its chord is
//! refined by the paper's device, one more iso-parameter line: at the
//! middle of the monotone parameter (u for ∂N/∂v one-signed) the line
//! through the cell meets the arc exactly once, where N restricted to that
//! line (monotone, with a sign change) has its zero, found by
//! [`converge_monotone`]. The chord error is the distance in space from the
//! chord's midpoint to that curve point. Chords are halved (at least
//! [`MIN_ARC_DEPTH`] times per arc) until the error is under
//! [`CHORD_TARGET`] of the tolerance; once a chord is short (error under
//! [`PREDICT_TOLS`] tolerances) the error scales as the square of its
//! length, so it is divided at once into the k (even) equal steps that bring
//! the error to the target (err / k²). Every vertex is a point of the patch within the
//! tolerance of the zero set (a crossing to the curve kernel's accuracy, or
//! a root of the monotone line function to 10⁻³ of the tolerance), and
//! every chord is within the tolerance of the true curve.
//!
//! # Assembly
//!
//! Arcs meet at crossings; walking them gives polylines: open ones end on
//! the patch boundary, and one that returns to its start is `closed` (its
//! first vertex is not repeated). On a surface of several patches, open
//! polylines of different patches whose ends coincide (within
//! [`JOIN_TOLS`] tolerances) are joined across the seam, and a joined one
//! that comes back to its start is closed. `intersects` is true when there
//! is a curve, a touching point, a patch within the tolerance of the zero
//! set, or a part of the patch inside a solid.
//!
//! # Limits
//!
//! A tangent contact along a whole curve (a ball inscribed in a cylinder)
//! is a chain of flat cells; it is reported as touching points (merged
//! where they are close), not as a curve, and costs many cells
//! ([`MAX_CELLS`] per patch, beyond which the query fails with
//! [`SolveError::TooManyPieces`]). A crossing within the tolerance of a
//! grid vertex inside the patch can be seen by one line and not the other;
//! an arc may then be missing there.

use std::collections::HashMap;

use crate::bernstein::bivariate::Bernstein2;
use crate::bernstein::{eval_coeffs, restrict_in_place, Coeffs};
use crate::clip::{converge_monotone, SolveError};
use crate::curve::RationalBezierCurve;
use crate::math::{self, Vec3};
use crate::query::{IntersectionCurve, Place, QueryError, QueryStats, SurfaceIntersectResult};
use crate::surface::{RationalBezierSurface, Surface, SurfacePatch};

/// Where a cell is cut in u (a share of its width): off the middle, so
/// grid lines avoid the symmetric places of constructed inputs.
pub const SPLIT_U: f64 = 0.4873;

/// Where a cell is cut in v.
pub const SPLIT_V: f64 = 0.5129;

/// Deepest cell level (a cell is then about 2^-48 of the patch).
pub const MAX_DEPTH: u32 = 48;

/// Most cells examined on one patch.
pub const MAX_CELLS: usize = 1 << 16;

/// Every arc is halved at least this many times (8 chords), so that a
/// chord midpoint that happens to lie on a wiggly arc is not taken for a
/// straight one.
pub const MIN_ARC_DEPTH: u32 = 3;

/// A chord is accepted when its midpoint is within this share of the
/// tolerance of the curve.
pub const CHORD_TARGET: f64 = 0.7;

/// A chord whose midpoint error is under this many tolerances is divided
/// at once into k equal steps of the monotone parameter, k the least with
/// err / k² <= [`CHORD_TARGET`]·tol (the error of a short chord scales as
/// its length squared).
pub const PREDICT_TOLS: f64 = 32.0;

/// Open polylines of neighbouring patches are joined when their ends are
/// this many tolerances apart or closer; a patch corner crossing seen by
/// both edge lines is one crossing within this distance too.
pub const JOIN_TOLS: f64 = 64.0;

/// N on one cell of a patch, with its envelope.
#[derive(Clone, Debug)]
pub struct CellFunction {
    /// N restricted to the cell (local parameters).
    pub n: Bernstein2,
    /// Its envelope at the same degrees (coefficients >= 0).
    pub env: Bernstein2,
    /// N is one polynomial on the cell (certification and flatness allowed).
    pub exact: bool,
}

/// An implicit function on one patch, as the tracer needs it (see the
/// module doc).
pub trait TracedField {
    /// N and its envelope on the cell \[u0, u1\] × \[v0, v1\] of the patch.
    fn on_cell(&self, u0: f64, u1: f64, v0: f64, v1: f64) -> CellFunction;

    /// A bound of the roundoff in one coefficient of N (the margin of the
    /// monotonicity certificate).
    fn roundoff(&self) -> f64;

    /// The zeros in \[0, 1\] of the function along an iso-parameter curve
    /// of the patch: (parameter, tangent) for each, by the curve kernel.
    fn line_zeros(&self, line: &RationalBezierCurve, stats: &mut QueryStats) -> Result<Vec<(f64, bool)>, QueryError>;

    /// The gradient (in space) of the implicit function at x, or any
    /// positive multiple of it (Newton on ∇·S_u = ∇·S_v = 0 polishes a
    /// touching).
    fn gradient(&self, x: &Vec3) -> Vec3;

    /// The gap in space from x to the zero set (exact or first order).
    fn gap(&self, x: &Vec3) -> f64;

    /// (∂N/∂u, ∂N/∂v) at a patch corner where N ≈ 0, or any positive
    /// multiple (only the signs are used): by default ∇·S_u, ∇·S_v.
    fn grad_uv(&self, patch: &RationalBezierSurface, u: f64, v: f64) -> (f64, f64) {
        let g = self.gradient(&patch.eval(u, v));
        let (su, sv) = patch.partials(u, v);
        (math::dot(&g, &su), math::dot(&g, &sv))
    }

    /// Touchings closer than this are one (the width of the region around
    /// a tangent contact where the gap stays within the tolerance).
    fn merge_radius(&self, tol: f64) -> f64;

    /// The other shape is a solid: a part of the patch inside it counts as
    /// meeting it.
    fn solid(&self) -> bool;
}

/// What a kernel makes of one patch before tracing.
pub enum Prefilter<F> {
    /// The patch cannot meet the shape (beyond the tolerance).
    Skip,
    /// The patch lies inside the solid (beyond the tolerance).
    Inside,
    /// Trace it with this field.
    Trace(F),
}

/// Traces every patch of `surface` with the field `make` gives it, joins
/// open polylines across seams and merges the touchings: the `intersect`
/// answer, with chords within `chord_tol` (>= tol) of the zero set.
///
/// # Errors
/// [`MAX_CELLS`] cells on a patch; the curve kernels' errors.
pub fn trace_surface<F: TracedField>(
    surface: &Surface,
    mut make: impl FnMut(&RationalBezierSurface) -> Prefilter<F>,
    tol: f64,
    chord_tol: f64,
    stats: &mut QueryStats,
) -> Result<SurfaceIntersectResult, QueryError> {
    let chord_tol = chord_tol.max(tol);
    let mut out = SurfaceIntersectResult::default();
    let mut open: Vec<(usize, IntersectionCurve)> = Vec::new();
    let mut candidates: Vec<(Place, f64)> = Vec::new();
    let mut merge = 0.0f64;
    for (index, patch) in surface.patches.iter().enumerate() {
        let field = match make(&patch.bezier) {
            Prefilter::Skip => continue,
            Prefilter::Inside => {
                out.intersects = true;
                continue;
            }
            Prefilter::Trace(f) => f,
        };
        merge = merge.max(field.merge_radius(tol));
        let mut tracer = Tracer::new(&patch.bezier, field, tol, chord_tol);
        tracer.run(stats)?;
        out.intersects |= (tracer.inside && tracer.field.solid()) || tracer.flat_patch;
        let (curves, points) = tracer.finish();
        for c in curves {
            let c = to_surface_params(patch, c);
            if c.closed {
                out.curves.push(c);
            } else {
                open.push((index, c));
            }
        }
        for (uv, xyz, gap) in points {
            let mut p =
                Place { param: crate::query::Params::from_slice(&patch.to_surface_params(uv[0], uv[1])), point: xyz, ..Default::default() };
            p.tangent = Some(true);
            candidates.push((p, gap));
        }
    }
    out.curves.extend(join_across_seams(open, JOIN_TOLS * tol));
    candidates.sort_by(|a, b| a.1.total_cmp(&b.1));
    for (p, _) in candidates {
        if out.points.iter().all(|q| math::dist(&q.point, &p.point) > merge) {
            out.points.push(p);
        }
    }
    out.points.sort_by(|a, b| a.param[0].total_cmp(&b.param[0]).then(a.param[1].total_cmp(&b.param[1])));
    out.intersects |= !out.curves.is_empty() || !out.points.is_empty();
    Ok(out)
}

/// The merge radius of touchings against a zero set of radius of curvature
/// `radius`: 4·√(2·radius·tol) + [`JOIN_TOLS`]·tol.
pub fn merge_radius_for(radius: f64, tol: f64) -> f64 {
    4.0 * (2.0 * radius * tol).sqrt() + JOIN_TOLS * tol
}

pub(crate) fn to_surface_params(patch: &SurfacePatch, mut c: IntersectionCurve) -> IntersectionCurve {
    for uv in c.uv.iter_mut() {
        *uv = patch.to_surface_params(uv[0], uv[1]);
    }
    c
}

/// Joins open polylines of different patches whose ends meet; a joined
/// polyline whose ends meet is closed.
fn join_across_seams(mut open: Vec<(usize, IntersectionCurve)>, join: f64) -> Vec<IntersectionCurve> {
    // Each entry keeps the set of patches it was made from.
    let mut sets: Vec<Vec<usize>> = open.iter().map(|(p, _)| vec![*p]).collect();
    let mut curves: Vec<IntersectionCurve> = open.drain(..).map(|(_, c)| c).collect();
    'outer: loop {
        for i in 0..curves.len() {
            for j in 0..curves.len() {
                if i == j || sets[i].iter().any(|p| sets[j].contains(p)) {
                    continue;
                }
                let (a, b) = (&curves[i], &curves[j]);
                let (a_start, a_end) = (a.xyz[0], a.xyz[a.xyz.len() - 1]);
                let (b_start, b_end) = (b.xyz[0], b.xyz[b.xyz.len() - 1]);
                // (reverse a, reverse b) that puts a's end at b's start.
                let Some((flip_a, flip_b)) = [(false, false), (false, true), (true, false), (true, true)].into_iter().find(|&(fa, fb)| {
                    let end = if fa { a_start } else { a_end };
                    let start = if fb { b_end } else { b_start };
                    math::dist(&end, &start) <= join
                }) else {
                    continue;
                };
                let mut b = curves.swap_remove(j);
                let set_b = sets.swap_remove(j);
                let i = if i == curves.len() { j } else { i };
                if flip_b {
                    b.uv.reverse();
                    b.xyz.reverse();
                }
                let a = &mut curves[i];
                if flip_a {
                    a.uv.reverse();
                    a.xyz.reverse();
                }
                a.uv.extend(b.uv.into_iter().skip(1));
                a.xyz.extend(b.xyz.into_iter().skip(1));
                sets[i].extend(set_b);
                continue 'outer;
            }
        }
        break;
    }
    for c in curves.iter_mut() {
        let n = c.xyz.len();
        if n > 3 && math::dist(&c.xyz[0], &c.xyz[n - 1]) <= join {
            c.xyz.pop();
            c.uv.pop();
            c.closed = true;
        }
    }
    curves
}

/// A rectangle of the patch's parameter square.
#[derive(Clone, Copy, Debug)]
struct Cell {
    u0: f64,
    u1: f64,
    v0: f64,
    v1: f64,
    depth: u32,
}

/// The direction in which N is strictly monotone on a certified cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Monotone {
    /// ∂N/∂v one-signed: arcs are graphs over u.
    InV,
    /// ∂N/∂u one-signed: arcs are graphs over v.
    InU,
}

/// A crossing of an iso-parameter line with the zero set.
#[derive(Clone, Copy, Debug)]
struct Node {
    uv: [f64; 2],
    xyz: Vec3,
    /// A touching of the line (a double zero of N along it).
    tangent: bool,
    /// On the patch boundary.
    boundary: bool,
    /// Some arc ends here.
    used: bool,
}

/// A crossing on one line: its parameter along the line and its node.
#[derive(Clone, Copy, Debug)]
struct LineRoot {
    s: f64,
    node: usize,
}

/// A crossing on a cell's edge.
#[derive(Clone, Copy, Debug)]
struct Entry {
    node: usize,
    uv: [f64; 2],
    tangent: bool,
    /// 0 left (u = u0), 1 right, 2 bottom (v = v0), 3 top.
    edge: usize,
}

/// A vertex of a polyline.
#[derive(Clone, Copy, Debug)]
struct Vtx {
    uv: [f64; 2],
    xyz: Vec3,
}

/// An arc between two crossings, with the vertices inside it.
#[derive(Clone, Debug)]
struct Arc {
    a: usize,
    b: usize,
    inner: Vec<Vtx>,
}

/// A touching found on a patch: patch parameters, point, and the gap
/// | |S - c| - R |.
type Touching = ([f64; 2], Vec3, f64);

/// A touching candidate: a place where the patch comes within the
/// tolerance of the zero set without a crossing nearby.
#[derive(Clone, Copy, Debug)]
struct Candidate {
    uv: [f64; 2],
    /// On the patch boundary (no stationary point of the distance there).
    boundary: bool,
}

/// N restricted to a certified cell, with its coefficients also stored
/// column by column, so that both line restrictions read contiguous
/// coefficients.
struct CellPoly<'r> {
    r: &'r Bernstein2,
    cols: Vec<f64>,
}

impl<'r> CellPoly<'r> {
    fn new(r: &'r Bernstein2) -> Self {
        let (m, n) = (r.degree_u(), r.degree_v());
        let c = r.coeffs();
        let mut cols = Vec::with_capacity(c.len());
        for j in 0..=n {
            for i in 0..=m {
                cols.push(c[i * (n + 1) + j]);
            }
        }
        Self { r, cols }
    }

    /// The coefficients in v of N(s, ·) (local s).
    fn at_u(&self, s: f64) -> Coeffs {
        let m1 = self.r.degree_u() + 1;
        self.cols.chunks_exact(m1).map(|col| eval_coeffs(col, s)).collect()
    }

    /// The coefficients in u of N(·, t) (local t).
    fn at_v(&self, t: f64) -> Coeffs {
        let n1 = self.r.degree_v() + 1;
        self.r.coeffs().chunks_exact(n1).map(|row| eval_coeffs(row, t)).collect()
    }
}

/// The patch's homogeneous control net (X_0, X_1, X_2, W), row-major at
/// full degree, for evaluation without allocation.
struct HomogeneousNet {
    n1: usize,
    net: Vec<[f64; 4]>,
}

impl HomogeneousNet {
    fn new(patch: &RationalBezierSurface) -> Self {
        let (m, n) = (patch.degree_u(), patch.degree_v());
        let x = patch.numerators();
        let w = patch.weight();
        let mut net = Vec::with_capacity((m + 1) * (n + 1));
        for i in 0..=m {
            for j in 0..=n {
                let wij = if patch.is_polynomial() { w.coeff(0, 0) } else { w.coeff(i, j) };
                net.push([x[0].coeff(i, j), x[1].coeff(i, j), x[2].coeff(i, j), wij]);
            }
        }
        Self { n1: n + 1, net }
    }

    /// S(u, v) by de Casteljau on the homogeneous net.
    fn eval(&self, u: f64, v: f64) -> Vec3 {
        let m1 = self.net.len() / self.n1;
        let h = if m1 <= SMALL4 {
            let mut col = [[0.0; 4]; SMALL4];
            for (i, row) in self.net.chunks_exact(self.n1).enumerate() {
                col[i] = de_casteljau4(row, v);
            }
            de_casteljau4(&col[..m1], u)
        } else {
            let col: Vec<[f64; 4]> = self.net.chunks_exact(self.n1).map(|row| de_casteljau4(row, v)).collect();
            de_casteljau4(&col, u)
        };
        [h[0] / h[3], h[1] / h[3], h[2] / h[3]]
    }
}

/// Nets up to this many rows (and rows up to this many points) are
/// evaluated on stack buffers.
const SMALL4: usize = 16;

fn de_casteljau4(c: &[[f64; 4]], t: f64) -> [f64; 4] {
    let s = 1.0 - t;
    let step = |b: &mut [[f64; 4]]| {
        for m in (1..b.len()).rev() {
            for k in 0..m {
                let (x, y) = (b[k], b[k + 1]);
                b[k] = [s * x[0] + t * y[0], s * x[1] + t * y[1], s * x[2] + t * y[2], s * x[3] + t * y[3]];
            }
        }
        b[0]
    };
    if c.len() <= SMALL4 {
        let mut b = [[0.0; 4]; SMALL4];
        b[..c.len()].copy_from_slice(c);
        step(&mut b[..c.len()])
    } else {
        step(&mut c.to_vec())
    }
}

/// The tracing of one patch.
struct Tracer<'a, F: TracedField> {
    patch: &'a RationalBezierSurface,
    net: HomogeneousNet,
    field: F,
    tol: f64,
    /// The chord error allowed to the polylines.
    chord_tol: f64,
    /// Bounds of |∂S/∂u| and |∂S/∂v| on the patch.
    speed: [f64; 2],
    lines: HashMap<(u8, u64), Vec<LineRoot>>,
    nodes: Vec<Node>,
    arcs: Vec<Arc>,
    candidates: Vec<Candidate>,
    /// A part of the patch is inside the ball.
    inside: bool,
    /// The whole patch is within the tolerance of the zero set.
    flat_patch: bool,
}

impl<'a, F: TracedField> Tracer<'a, F> {
    fn new(patch: &'a RationalBezierSurface, field: F, tol: f64, chord_tol: f64) -> Self {
        Self {
            patch,
            net: HomogeneousNet::new(patch),
            field,
            tol,
            chord_tol,
            speed: speed_bounds(patch),
            lines: HashMap::new(),
            nodes: Vec::new(),
            arcs: Vec::new(),
            candidates: Vec::new(),
            inside: false,
            flat_patch: false,
        }
    }

    fn run(&mut self, stats: &mut QueryStats) -> Result<(), QueryError> {
        let mut work = vec![Cell { u0: 0.0, u1: 1.0, v0: 0.0, v1: 1.0, depth: 0 }];
        let mut examined = 0usize;
        while let Some(cell) = work.pop() {
            examined += 1;
            if examined > MAX_CELLS {
                return Err(SolveError::TooManyPieces { pieces: MAX_CELLS }.into());
            }
            let CellFunction { n: r, env: e, exact } = self.field.on_cell(cell.u0, cell.u1, cell.v0, cell.v1);
            let (rc, ec) = (r.coeffs(), e.coeffs());
            if rc.iter().zip(ec).all(|(c, e)| *c > *e) {
                continue;
            }
            if rc.iter().zip(ec).all(|(c, e)| *c < -*e) {
                self.inside = true;
                continue;
            }
            if let Some(mono) = if exact { self.certify(&r) } else { None } {
                self.certified(&cell, mono, &r, stats)?;
                continue;
            }
            let flat = exact && rc.iter().zip(ec).all(|(c, e)| c.abs() <= *e);
            if flat && cell.depth == 0 {
                // The whole patch lies on the zero set within the tolerance.
                self.flat_patch = true;
                continue;
            }
            let size = (cell.u1 - cell.u0) * self.speed[0] + (cell.v1 - cell.v0) * self.speed[1];
            if flat || size <= self.tol || cell.depth >= MAX_DEPTH {
                self.terminal(&cell, stats)?;
                continue;
            }
            stats.subdivisions += 2;
            let um = cell.u0 + SPLIT_U * (cell.u1 - cell.u0);
            let vm = cell.v0 + SPLIT_V * (cell.v1 - cell.v0);
            let d = cell.depth + 1;
            work.push(Cell { u0: cell.u0, u1: um, v0: cell.v0, v1: vm, depth: d });
            work.push(Cell { u0: um, u1: cell.u1, v0: cell.v0, v1: vm, depth: d });
            work.push(Cell { u0: cell.u0, u1: um, v0: vm, v1: cell.v1, depth: d });
            work.push(Cell { u0: um, u1: cell.u1, v0: vm, v1: cell.v1, depth: d });
        }
        Ok(())
    }

    /// The direction of strict monotonicity of N on the cell, if any: the
    /// coefficients of a partial derivative all beyond roundoff of one sign.
    fn certify(&self, r: &Bernstein2) -> Option<Monotone> {
        let one_signed = |d: &Bernstein2, degree: usize| {
            let margin = 2.0 * degree as f64 * self.field.roundoff();
            let (lo, hi) = d.bounds();
            lo > margin || hi < -margin
        };
        if r.degree_v() > 0 && one_signed(&r.derivative_v(), r.degree_v()) {
            return Some(Monotone::InV);
        }
        if r.degree_u() > 0 && one_signed(&r.derivative_u(), r.degree_u()) {
            return Some(Monotone::InU);
        }
        None
    }

    /// The crossings of line `axis` (0: u = coord, 1: v = coord), solved
    /// once per line by the curve kernel.
    fn line(&mut self, axis: u8, coord: f64, stats: &mut QueryStats) -> Result<&[LineRoot], QueryError> {
        let key = (axis, coord.to_bits());
        if !self.lines.contains_key(&key) {
            let iso = if axis == 0 { self.patch.iso_u(coord) } else { self.patch.iso_v(coord) };
            let zeros = self.field.line_zeros(&iso, stats)?;
            let on_edge = coord <= 0.0 || coord >= 1.0;
            let mut roots = Vec::with_capacity(zeros.len());
            for (t, tangent) in zeros {
                let uv = if axis == 0 { [coord, t] } else { [t, coord] };
                let node = self.nodes.len();
                let boundary = on_edge || t <= 0.0 || t >= 1.0;
                self.nodes.push(Node { uv, xyz: self.patch.eval(uv[0], uv[1]), tangent, boundary, used: false });
                roots.push(LineRoot { s: t, node });
            }
            self.lines.insert(key, roots);
        }
        Ok(&self.lines[&key])
    }

    /// The crossings on the cell's edges, each edge taking those in its
    /// half-open stretch \[lo, hi) (closed at the patch's far edge).
    fn gather(&mut self, c: &Cell, stats: &mut QueryStats) -> Result<Vec<Entry>, QueryError> {
        let edges = [(0u8, c.u0, c.v0, c.v1), (0, c.u1, c.v0, c.v1), (1, c.v0, c.u0, c.u1), (1, c.v1, c.u0, c.u1)];
        let mut found: Vec<(usize, usize)> = Vec::new();
        for (k, &(axis, coord, lo, hi)) in edges.iter().enumerate() {
            for r in self.line(axis, coord, stats)? {
                if r.s >= lo && (r.s < hi || (hi >= 1.0 && r.s <= 1.0)) {
                    found.push((r.node, k));
                }
            }
        }
        let mut entries: Vec<Entry> = found
            .into_iter()
            .map(|(node, edge)| Entry { node, uv: self.nodes[node].uv, tangent: self.nodes[node].tangent, edge })
            .collect();
        self.fix_patch_corners(c, &mut entries);
        Ok(entries)
    }

    /// A crossing at a patch corner is seen by both edge lines through it:
    /// it is one crossing, which counts for the corner cell only when the
    /// curve enters the patch there (its tangent, perpendicular to ∇N,
    /// points into the patch one way or the other).
    fn fix_patch_corners(&self, c: &Cell, entries: &mut Vec<Entry>) {
        let corners = [(0.0, 0.0, 0usize, 2usize), (1.0, 0.0, 1, 2), (0.0, 1.0, 0, 3), (1.0, 1.0, 1, 3)];
        for &(cu, cv, e_u, e_v) in &corners {
            let at_corner = (if cu == 0.0 { c.u0 == 0.0 } else { c.u1 == 1.0 }) && (if cv == 0.0 { c.v0 == 0.0 } else { c.v1 == 1.0 });
            if !at_corner {
                continue;
            }
            let p = self.patch.eval(cu, cv);
            let near = |e: &Entry| math::dist(&self.nodes[e.node].xyz, &p) <= JOIN_TOLS * self.tol;
            let on_u = entries.iter().position(|e| e.edge == e_u && near(e));
            let on_v = entries.iter().position(|e| e.edge == e_v && near(e));
            let (Some(i), Some(j)) = (on_u, on_v) else { continue };
            let keep = entries[i];
            let (hi, lo) = if i > j { (i, j) } else { (j, i) };
            entries.remove(hi);
            entries.remove(lo);
            let (nu, nv) = self.field.grad_uv(self.patch, cu, cv);
            let (su, sv) = (if cu == 0.0 { 1.0 } else { -1.0 }, if cv == 0.0 { 1.0 } else { -1.0 });
            let (tu, tv) = (-nv * su, nu * sv);
            if (tu > 0.0 && tv > 0.0) || (tu < 0.0 && tv < 0.0) {
                entries.push(Entry { tangent: false, ..keep });
            }
        }
    }

    /// Pairs the edge crossings of a certified cell and refines each arc.
    fn certified(&mut self, c: &Cell, mono: Monotone, r: &Bernstein2, stats: &mut QueryStats) -> Result<(), QueryError> {
        let entries = self.gather(c, stats)?;
        if entries.is_empty() {
            return Ok(());
        }
        let r = &CellPoly::new(r);
        let key = |e: &Entry| if mono == Monotone::InV { e.uv[0] } else { e.uv[1] };
        let mut list: Vec<Entry> = Vec::with_capacity(entries.len() + 2);
        for e in entries {
            list.push(e);
            if e.tangent {
                list.push(e);
            }
        }
        list.sort_by(|a, b| key(a).total_cmp(&key(b)).then(a.node.cmp(&b.node)));
        for pair in list.chunks_exact(2) {
            let (a, b) = (pair[0], pair[1]);
            if a.node == b.node {
                continue;
            }
            let va = Vtx { uv: self.nodes[a.node].uv, xyz: self.nodes[a.node].xyz };
            let vb = Vtx { uv: self.nodes[b.node].uv, xyz: self.nodes[b.node].xyz };
            let mut inner = Vec::new();
            self.refine(c, mono, r, &va, &vb, 0, &mut inner, stats)?;
            self.nodes[a.node].used = true;
            self.nodes[b.node].used = true;
            self.arcs.push(Arc { a: a.node, b: b.node, inner });
        }
        Ok(())
    }

    /// Halves the chord a-b of an arc in a certified cell until its midpoint
    /// is within the tolerance of the curve, appending the vertices between
    /// a and b in order.
    #[allow(clippy::too_many_arguments)]
    fn refine(
        &self,
        c: &Cell,
        mono: Monotone,
        r: &CellPoly,
        a: &Vtx,
        b: &Vtx,
        depth: u32,
        out: &mut Vec<Vtx>,
        stats: &mut QueryStats,
    ) -> Result<(), QueryError> {
        let k = if mono == Monotone::InV { 0 } else { 1 };
        let (ka, kb) = (a.uv[k], b.uv[k]);
        if (kb - ka).abs() <= 4.0 * f64::EPSILON || depth > 60 {
            return Ok(());
        }
        let other = 1 - k;
        let guess = 0.5 * (a.uv[other] + b.uv[other]);
        let reach = 0.25 * ((kb - ka).abs() + (b.uv[other] - a.uv[other]).abs());
        let q = self.on_arc(c, mono, r, 0.5 * (ka + kb), guess, reach, stats)?;
        let mid: Vec3 = std::array::from_fn(|i| 0.5 * (a.xyz[i] + b.xyz[i]));
        let err = math::dist(&q.xyz, &mid);
        if depth + 1 >= MIN_ARC_DEPTH {
            if err <= CHORD_TARGET * self.chord_tol {
                return Ok(());
            }
            if err <= PREDICT_TOLS * self.chord_tol {
                // Short enough for the error to scale as the square of the
                // chord: k equal steps in the monotone parameter err about
                // err / k² each.
                // k even, so that the midpoint already found is one of the steps.
                let k = 2 * ((err / (CHORD_TARGET * self.chord_tol)).sqrt() * 0.5).ceil() as usize;
                let sub_reach = reach / k as f64;
                for i in 1..k {
                    if 2 * i == k {
                        out.push(q);
                        continue;
                    }
                    let f = i as f64 / k as f64;
                    let g = a.uv[other] + f * (b.uv[other] - a.uv[other]);
                    out.push(self.on_arc(c, mono, r, ka + f * (kb - ka), g, sub_reach, stats)?);
                }
                return Ok(());
            }
        }
        self.refine(c, mono, r, a, &q, depth + 1, out, stats)?;
        out.push(q);
        self.refine(c, mono, r, &q, b, depth + 1, out, stats)
    }

    /// The point of the arc on the line through the cell at monotone
    /// parameter `key` (u for [`Monotone::InV`]): the zero of N along that
    /// line, which is monotone there. `guess` (the chord midpoint's other
    /// parameter) and `reach` (the chord's extent) bracket it first.
    #[allow(clippy::too_many_arguments)]
    fn on_arc(
        &self,
        c: &Cell,
        mono: Monotone,
        r: &CellPoly,
        key: f64,
        guess: f64,
        reach: f64,
        stats: &mut QueryStats,
    ) -> Result<Vtx, QueryError> {
        let uv = match mono {
            Monotone::InV => {
                let s = ((key - c.u0) / (c.u1 - c.u0)).clamp(0.0, 1.0);
                let h = c.v1 - c.v0;
                let t = self.monotone_zero(&r.at_u(s), (guess - c.v0) / h, reach / h, h, self.speed[1], stats)?;
                [key, c.v0 + t * h]
            }
            Monotone::InU => {
                let t = ((key - c.v0) / (c.v1 - c.v0)).clamp(0.0, 1.0);
                let h = c.u1 - c.u0;
                let s = self.monotone_zero(&r.at_v(t), (guess - c.u0) / h, reach / h, h, self.speed[0], stats)?;
                [c.u0 + s * h, key]
            }
        };
        Ok(Vtx { uv, xyz: self.net.eval(uv[0], uv[1]) })
    }

    /// The zero in \[0, 1\] of a monotone line function `c`, to 10⁻³ of the
    /// tolerance in space (`width` the line's share of the patch parameter,
    /// `speed` a bound of the patch's speed along it). The bracket
    /// `guess ± reach` (widened until the function changes sign across it)
    /// is handed to [`converge_monotone`]; an end of \[0, 1\] when the
    /// function does not change sign at all (an arc end within roundoff).
    fn monotone_zero(&self, c: &[f64], guess: f64, reach: f64, width: f64, speed: f64, stats: &mut QueryStats) -> Result<f64, QueryError> {
        let (c0, cn) = (c[0], c[c.len() - 1]);
        if c0 * cn > 0.0 {
            return Ok(if c0.abs() <= cn.abs() { 0.0 } else { 1.0 });
        }
        let guess = guess.clamp(0.0, 1.0);
        let mut reach = reach.max(1e-9);
        let (mut lo, mut hi) = (0.0, 1.0);
        while reach < 0.5 {
            let (a, b) = ((guess - reach).max(0.0), (guess + reach).min(1.0));
            let fa = if a == 0.0 { c0 } else { eval_coeffs(c, a) };
            let fb = if b == 1.0 { cn } else { eval_coeffs(c, b) };
            if fa * fb <= 0.0 {
                (lo, hi) = (a, b);
                break;
            }
            reach *= 4.0;
        }
        let mut local = Coeffs::from_slice(c);
        if lo > 0.0 || hi < 1.0 {
            restrict_in_place(&mut local, lo, hi);
        }
        let span = (speed * width * (hi - lo)).max(f64::MIN_POSITIVE);
        let param_tol = (1e-3 * self.tol / span).max(4.0 * f64::EPSILON);
        Ok(lo + (hi - lo) * converge_monotone(&local, param_tol, stats)?)
    }

    /// A flat or tiny cell: simple crossings are joined through it; with
    /// none, it is a touching candidate.
    fn terminal(&mut self, c: &Cell, stats: &mut QueryStats) -> Result<(), QueryError> {
        let entries = self.gather(c, stats)?;
        let center = [0.5 * (c.u0 + c.u1), 0.5 * (c.v0 + c.v1)];
        let mut simple: Vec<Entry> = entries.into_iter().filter(|e| !e.tangent).collect();
        if simple.is_empty() {
            self.candidates.push(Candidate { uv: center, boundary: false });
            return Ok(());
        }
        let (hu, hv) = (c.u1 - c.u0, c.v1 - c.v0);
        let angle = |e: &Entry| ((e.uv[1] - center[1]) / hv).atan2((e.uv[0] - center[0]) / hu);
        simple.sort_by(|a, b| angle(a).total_cmp(&angle(b)));
        simple.dedup_by_key(|e| e.node);
        let k = simple.len();
        if k == 2 {
            self.push_arc(simple[0].node, simple[1].node, Vec::new());
            return Ok(());
        }
        let mid = Vtx { uv: center, xyz: self.patch.eval(center[0], center[1]) };
        for i in 0..k / 2 {
            self.push_arc(simple[i].node, simple[i + k / 2].node, vec![mid]);
        }
        Ok(())
    }

    fn push_arc(&mut self, a: usize, b: usize, inner: Vec<Vtx>) {
        if a == b {
            return;
        }
        self.nodes[a].used = true;
        self.nodes[b].used = true;
        self.arcs.push(Arc { a, b, inner });
    }

    /// Polylines (patch parameters) and touchings (patch parameters, point,
    /// gap to the zero set) of the patch.
    fn finish(mut self) -> (Vec<IntersectionCurve>, Vec<Touching>) {
        let curves = self.chain();
        // Tangent crossings no arc uses: the patch touches the zero set there.
        for node in &self.nodes {
            if node.tangent && !node.used {
                self.candidates.push(Candidate { uv: node.uv, boundary: node.boundary });
            }
        }
        let merge = self.field.merge_radius(self.tol);
        let mut points: Vec<Touching> = Vec::new();
        let mut found: Vec<Touching> = Vec::new();
        for cand in &self.candidates {
            let polished = if cand.boundary { None } else { self.polish_touching(cand.uv) };
            let uv = polished.unwrap_or(cand.uv);
            let xyz = self.patch.eval(uv[0], uv[1]);
            let gap = self.field.gap(&xyz);
            if gap <= self.tol || (polished.is_none() && gap <= 2.0 * self.tol) {
                found.push((uv, xyz, gap));
            }
        }
        found.sort_by(|a, b| a.2.total_cmp(&b.2));
        for f in found {
            let near_curve = curves.iter().any(|c| c.xyz.iter().any(|p| math::dist(p, &f.1) <= merge));
            if !near_curve && points.iter().all(|p| math::dist(&p.1, &f.1) > merge) {
                points.push(f);
            }
        }
        (curves, points)
    }

    /// Walks the arcs into polylines: open ones from their ends first, then
    /// the closed ones.
    fn chain(&self) -> Vec<IntersectionCurve> {
        let mut at: HashMap<usize, Vec<usize>> = HashMap::new();
        for (i, arc) in self.arcs.iter().enumerate() {
            at.entry(arc.a).or_default().push(i);
            at.entry(arc.b).or_default().push(i);
        }
        let mut done = vec![false; self.arcs.len()];
        let mut curves = Vec::new();
        let mut ends: Vec<usize> = at.iter().filter(|(_, v)| v.len() % 2 == 1).map(|(n, _)| *n).collect();
        ends.sort_unstable();
        let starts: Vec<usize> = ends.into_iter().chain((0..self.arcs.len()).map(|i| self.arcs[i].a)).collect();
        for start in starts {
            while let Some(curve) = self.walk(start, &at, &mut done) {
                curves.push(curve);
            }
        }
        curves
    }

    /// One polyline from node `start` along unused arcs; None when no arc
    /// leaves it.
    fn walk(&self, start: usize, at: &HashMap<usize, Vec<usize>>, done: &mut [bool]) -> Option<IntersectionCurve> {
        let first = *at.get(&start)?.iter().find(|&&i| !done[i])?;
        let mut curve = IntersectionCurve::default();
        let push = |c: &mut IntersectionCurve, v: Vtx| {
            c.uv.push(v.uv);
            c.xyz.push(v.xyz);
        };
        let node_vtx = |n: usize| Vtx { uv: self.nodes[n].uv, xyz: self.nodes[n].xyz };
        push(&mut curve, node_vtx(start));
        let (mut node, mut arc) = (start, first);
        loop {
            done[arc] = true;
            let a = &self.arcs[arc];
            let next = if a.a == node { a.b } else { a.a };
            if a.a == node {
                a.inner.iter().for_each(|v| push(&mut curve, *v));
            } else {
                a.inner.iter().rev().for_each(|v| push(&mut curve, *v));
            }
            node = next;
            if node == start {
                curve.closed = true;
                break;
            }
            push(&mut curve, node_vtx(node));
            match at[&node].iter().find(|&&i| !done[i]) {
                Some(&i) => arc = i,
                None => break,
            }
        }
        Some(curve)
    }

    /// Newton's method on the tangency condition ∇·S_u = ∇·S_v = 0 (∇ the
    /// field's gradient at S; for a ball the stationary condition of
    /// |S - c|²), with a central-difference Jacobian of the analytic
    /// gradient. None when it leaves the patch or stalls.
    fn polish_touching(&self, start: [f64; 2]) -> Option<[f64; 2]> {
        let grad = |u: f64, v: f64| {
            let g = self.field.gradient(&self.patch.eval(u, v));
            let (su, sv) = self.patch.partials(u, v);
            [math::dot(&g, &su), math::dot(&g, &sv)]
        };
        let (mut u, mut v) = (start[0], start[1]);
        let h = 1e-6;
        for _ in 0..40 {
            let g = grad(u, v);
            let (ua, ub) = ((u - h).max(0.0), (u + h).min(1.0));
            let (va, vb) = ((v - h).max(0.0), (v + h).min(1.0));
            let (gu1, gu0) = (grad(ub, v), grad(ua, v));
            let (gv1, gv0) = (grad(u, vb), grad(u, va));
            let j = [
                [(gu1[0] - gu0[0]) / (ub - ua), (gv1[0] - gv0[0]) / (vb - va)],
                [(gu1[1] - gu0[1]) / (ub - ua), (gv1[1] - gv0[1]) / (vb - va)],
            ];
            let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
            if det == 0.0 || !det.is_finite() {
                return None;
            }
            let du = (g[0] * j[1][1] - g[1] * j[0][1]) / det;
            let dv = (g[1] * j[0][0] - g[0] * j[1][0]) / det;
            u -= du;
            v -= dv;
            if !(0.0..=1.0).contains(&u) || !(0.0..=1.0).contains(&v) {
                return None;
            }
            if du.abs().max(dv.abs()) <= 1e-13 {
                return Some([u, v]);
            }
        }
        None
    }
}

/// Bounds of |∂S/∂u| and |∂S/∂v| on the patch: the hodograph numerators
/// X_c,u·W - X_c·W_u (their largest coefficients) over min(W)².
pub(crate) fn speed_bounds(patch: &RationalBezierSurface) -> [f64; 2] {
    let x = patch.numerators();
    let w = patch.weight();
    let (wmin, _) = w.bounds();
    let bound = |du: bool| {
        let dw = if du { w.derivative_u() } else { w.derivative_v() };
        let s: f64 = x
            .iter()
            .map(|xc| {
                let dx = if du { xc.derivative_u() } else { xc.derivative_v() };
                let h = dx.mul(w).sub(&xc.mul(&dw));
                let (lo, hi) = h.bounds();
                let m = lo.abs().max(hi.abs());
                m * m
            })
            .sum();
        s.sqrt() / (wmin * wmin)
    };
    [bound(true), bound(false)]
}
