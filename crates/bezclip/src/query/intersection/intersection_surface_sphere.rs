//! Where a surface meets the boundary of a ball: the intersection curves
//! (polylines in (u, v) and in space) and the isolated touchings
//! (FORMAT.md `intersect` for a surface `a`).
//!
//! # The function
//!
//! On a patch S = X / W, the sphere test of equation 11,
//! N(u, v) = Σ_c (X_c - c_c W)² - R² W² = W²·(|S - c|² - R²), a
//! [`Bernstein2`] of degrees (2m, 2n)
//! ([`sphere_test_surface`]), is negative inside the ball and positive
//! outside; the intersection curves are its zero set. Its envelope E
//! (|N| <= E is "|S - c| - R within the tolerance", plus the roundoff of
//! forming N) travels with it. Along an iso-parameter line the curve
//! kernel's [`sphere_test`] is solved.
//!
//! The zero set is traced by [`crate::query::surface_tracing`] (crossings
//! along iso-parameter curves, certified cells, chords refined under the
//! tolerance, polylines joined across seams). A patch whose control box is
//! farther than R + tol from the center is skipped; one whose box lies
//! inside the ball by more than tol meets the solid. Touchings within
//! 4·√(2·R·tol) of each other are one.

use crate::bernstein::bivariate::Bernstein2;
use crate::curve::{Curve, RationalBezierCurve};
use crate::math::{self, Vec3};
use crate::query::curve_roots::zeros_on_curve;
use crate::query::surface_tracing::{merge_radius_for, trace_surface, CellFunction, Prefilter, TracedField};
use crate::query::touches::touches_curve_sphere::sphere_test;
use crate::query::touches::touches_surface_sphere::{sphere_test_roundoff_bound, sphere_test_surface};
use crate::query::{QueryError, QueryOptions, QueryStats, SurfaceIntersectResult};
use crate::shape::Sphere;
use crate::surface::{RationalBezierSurface, Surface};

/// `intersect` of a surface with a ball: curves whose chords are within
/// the tolerance of the true intersection.
pub fn intersection_surface_sphere(
    surface: &Surface,
    sphere: &Sphere,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<SurfaceIntersectResult, QueryError> {
    intersection_surface_sphere_with_chord_tolerance(surface, sphere, opts, opts.tolerance, stats)
}

/// [`intersection_surface_sphere`] with polylines refined only until every
/// chord is within `chord_tol` (>= the tolerance) of the true curve: the
/// vertices stay within the tolerance of both shapes, but there are about
/// √(chord_tol / tol) times fewer of them (a curve of length L and radius
/// of curvature ρ needs about L / √(8·ρ·chord_tol) chords).
pub fn intersection_surface_sphere_with_chord_tolerance(
    surface: &Surface,
    sphere: &Sphere,
    opts: &QueryOptions,
    chord_tol: f64,
    stats: &mut QueryStats,
) -> Result<SurfaceIntersectResult, QueryError> {
    let tol = opts.tolerance;
    let make = |patch: &RationalBezierSurface| {
        let (lo, hi) = patch.control_box();
        if math::box_distance(&lo, &hi, &sphere.center) > sphere.radius + tol {
            return Prefilter::Skip;
        }
        if box_inside(&lo, &hi, sphere, tol) {
            return Prefilter::Inside;
        }
        Prefilter::Trace(SphereField::new(patch, sphere, tol))
    };
    trace_surface(surface, make, tol, chord_tol, stats)
}

/// True when the whole control box lies inside the ball by more than the
/// tolerance (its farthest corner is).
pub(crate) fn box_inside(lo: &Vec3, hi: &Vec3, sphere: &Sphere, tol: f64) -> bool {
    let far: Vec3 = std::array::from_fn(|c| (lo[c] - sphere.center[c]).abs().max((hi[c] - sphere.center[c]).abs()));
    math::norm(&far) < sphere.radius - tol
}

/// The sphere test of one patch as a traced field.
pub(crate) struct SphereField {
    sphere: Sphere,
    tol: f64,
    n: Bernstein2,
    env: Bernstein2,
    roundoff: f64,
}

impl SphereField {
    /// N, E and the roundoff bound of `patch` against `sphere`.
    pub fn new(patch: &RationalBezierSurface, sphere: &Sphere, tol: f64) -> Self {
        let (n, env) = sphere_test_surface(patch, sphere, tol);
        let roundoff = sphere_test_roundoff_bound(patch, sphere);
        Self { sphere: *sphere, tol, n, env, roundoff }
    }
}

impl TracedField for SphereField {
    fn on_cell(&self, u0: f64, u1: f64, v0: f64, v1: f64) -> CellFunction {
        CellFunction { n: self.n.restrict(u0, u1, v0, v1), env: self.env.restrict(u0, u1, v0, v1), exact: true }
    }

    fn roundoff(&self) -> f64 {
        self.roundoff
    }

    fn line_zeros(&self, line: &RationalBezierCurve, stats: &mut QueryStats) -> Result<Vec<(f64, bool)>, QueryError> {
        let curve = Curve::from_bezier(line.clone());
        let (sphere, tol) = (self.sphere, self.tol);
        let (zeros, _stretches) = zeros_on_curve(&curve, tol, false, stats, |piece| {
            let (n, e) = sphere_test(piece, &sphere, tol);
            (n, Some(e))
        })?;
        Ok(zeros.iter().map(|z| (z.t, z.tangent)).collect())
    }

    fn gradient(&self, x: &Vec3) -> Vec3 {
        math::sub(x, &self.sphere.center)
    }

    fn gap(&self, x: &Vec3) -> f64 {
        (math::dist(x, &self.sphere.center) - self.sphere.radius).abs()
    }

    fn grad_uv(&self, _patch: &RationalBezierSurface, u: f64, v: f64) -> (f64, f64) {
        (self.n.derivative_u().eval(u, v), self.n.derivative_v().eval(u, v))
    }

    fn merge_radius(&self, tol: f64) -> f64 {
        merge_radius_for(self.sphere.radius, tol)
    }

    fn solid(&self) -> bool {
        true
    }
}
