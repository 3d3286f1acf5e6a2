//! Where a surface meets a plane: the intersection curves (polylines in
//! (u, v) and in space, `closed` where they close) and the isolated
//! touchings (FORMAT.md `intersect` for a surface `a`).
//!
//! On a patch S = X / W the signed distance to the plane (unit normal n,
//! origin o) is f = d / W with the numerator
//! d = Σ_c n_c X_c - (n·o)·W, a [`Bernstein2`] of the patch's degrees
//! ([`signed_numerator2`]). W > 0, so the curves are the zero set of d; its
//! envelope is tol·W (|f| <= tol) plus the roundoff of forming d
//! (K·ε·(deg_u + deg_v + 2)·Σ|terms|, coefficientwise). Along an
//! iso-parameter line the curve kernel's plane numerator
//! ([`Flat::meeting_numerator`]) is solved. The zero set is traced by
//! [`crate::query::surface_tracing`]: vertices within the tolerance of both
//! shapes, chords within the tolerance of the true curve.
//!
//! The plane is not a solid: a patch wholly on one side beyond the
//! tolerance (its control box, or the coefficients of d against E) does
//! not meet it; a patch lying in the plane within the tolerance meets it
//! everywhere (`intersects`, no curve). Touchings within
//! 4·√(2·ρ·tol) of each other are one, ρ the diagonal of the patch's control
//! box (a bound of the extent of the contact region of a patch curving
//! away from the plane).

use crate::bernstein::bivariate::Bernstein2;
use crate::curve::{Curve, RationalBezierCurve};
use crate::math::{self, Vec3};
use crate::query::curve_roots::{zeros_on_curve, FORMATION_ULPS};
use crate::query::extrema::extrema_surface_plane::signed_numerator2;
use crate::query::linear::Flat;
use crate::query::surface_tracing::{merge_radius_for, trace_surface, CellFunction, Prefilter, TracedField};
use crate::query::{QueryError, QueryOptions, QueryStats, SurfaceIntersectResult};
use crate::shape::Plane;
use crate::surface::{RationalBezierSurface, Surface};

/// The signed-distance numerator of one patch as a traced field.
pub(crate) struct PlaneField {
    normal: Vec3,
    origin: Vec3,
    tol: f64,
    d: Bernstein2,
    env: Bernstein2,
    roundoff: f64,
    extent: f64,
}

impl PlaneField {
    /// d, its envelope and roundoff bound for `patch` against the plane
    /// (unit `normal`, `origin`), geometric tolerance `tol`.
    pub fn new(patch: &RationalBezierSurface, normal: &Vec3, origin: &Vec3, tol: f64) -> Self {
        let (d, db) = signed_numerator2(patch, normal, origin);
        let k = FORMATION_ULPS * f64::EPSILON * (d.degree_u() + d.degree_v() + 2) as f64;
        let w = patch.weight().elevate_to(d.degree_u(), d.degree_v());
        let env = db.scale(k).add_scaled(&w, tol);
        let roundoff = k * db.max_abs();
        let (lo, hi) = patch.control_box();
        Self { normal: *normal, origin: *origin, tol, d, env, roundoff, extent: math::dist(&lo, &hi) }
    }
}

impl TracedField for PlaneField {
    fn on_cell(&self, u0: f64, u1: f64, v0: f64, v1: f64) -> CellFunction {
        CellFunction { n: self.d.restrict(u0, u1, v0, v1), env: self.env.restrict(u0, u1, v0, v1), exact: true }
    }

    fn roundoff(&self) -> f64 {
        self.roundoff
    }

    fn line_zeros(&self, line: &RationalBezierCurve, stats: &mut QueryStats) -> Result<Vec<(f64, bool)>, QueryError> {
        let curve = Curve::from_bezier(line.clone());
        let flat = Flat::Hyperplane { normal: self.normal, origin: self.origin };
        let tol = self.tol;
        let (zeros, _stretches) = zeros_on_curve(&curve, tol, false, stats, |piece| {
            let (p, e) = flat.meeting_numerator(piece, tol);
            (p, Some(e))
        })?;
        Ok(zeros.iter().map(|z| (z.t, z.tangent)).collect())
    }

    fn gradient(&self, _x: &Vec3) -> Vec3 {
        self.normal
    }

    fn gap(&self, x: &Vec3) -> f64 {
        math::dot(&self.normal, &math::sub(x, &self.origin)).abs()
    }

    fn grad_uv(&self, _patch: &RationalBezierSurface, u: f64, v: f64) -> (f64, f64) {
        (self.d.derivative_u().eval(u, v), self.d.derivative_v().eval(u, v))
    }

    fn merge_radius(&self, tol: f64) -> f64 {
        merge_radius_for(self.extent, tol)
    }

    fn solid(&self) -> bool {
        false
    }
}

/// `intersect` of a surface with a plane: the intersection curves (chords
/// within the tolerance of the true curves) and the touching points.
///
/// # Errors
/// The tracer's cap on cells; the curve kernel's errors.
pub fn intersection_surface_plane(
    surface: &Surface,
    plane: &Plane,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<SurfaceIntersectResult, QueryError> {
    let tol = opts.tolerance;
    let normal = plane.unit_normal();
    let origin = plane.origin;
    let make = |patch: &RationalBezierSurface| {
        // The control points' signed distances: all beyond tol on one side
        // is no meeting (the patch is in their convex hull).
        let pts = patch.control_points();
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for p in pts.iter().flatten() {
            let s = math::dot(&normal, &math::sub(p, &origin));
            lo = lo.min(s);
            hi = hi.max(s);
        }
        if lo > tol || hi < -tol {
            return Prefilter::Skip;
        }
        Prefilter::Trace(PlaneField::new(patch, &normal, &origin, tol))
    };
    trace_surface(surface, make, tol, tol, stats)
}
