//! `raycast`: where a ray (a half line, parameter = distance along its unit
//! direction) first meets a shape, or every place it meets it, sorted.
//!
//! One file per target:
//! - [`raycast_surface`]: rational Bézier patches and many-patch models, by
//!   the Bézier clipping of Nishita, Sederberg and Kakimoto 1990 (the ray
//!   as two planes; clip in u, then v), patches found through a private
//!   bounding-volume hierarchy (`bvh`, private);
//! - [`raycast_mesh`]: triangle meshes (Möller–Trumbore);
//! - [`raycast_metaballs`]: metaballs (Nishita and Nakamae 1994: the field
//!   along the ray is a degree-6 Bernstein polynomial per span);
//! - [`raycast_sphere`] and [`raycast_plane`]: closed forms;
//! - [`raycast_curve`]: curves in the plane (the curve–line kernel);
//! - [`march`]: ray marching (sphere tracing) with a safe lower bound of
//!   the distance to a surface, the slower alternative the benchmarks
//!   compare against clipping.
//!
//! Every kernel returns all hits with distance >= 0 (to the tolerance),
//! sorted by distance, each once; a touching (a grazing ray) is one hit with
//! `tangent: true`. [`RaycastResult`] keeps the first, and all of them when
//! [`QueryOptions::all_hits`] is set.

pub(crate) mod bvh;
pub mod march;
pub mod raycast_curve;
pub mod raycast_mesh;
pub mod raycast_metaballs;
pub mod raycast_plane;
pub mod raycast_sphere;
pub mod raycast_surface;

use crate::math::{self, Vec3};
use crate::query::{Place, QueryError, QueryOptions, QueryStats};
use crate::shape::{Ray, Shape};

/// Two hits closer than this many tolerances along the ray (at points this
/// close) are one hit: the same point found on two patches that share an
/// edge, or a root found from both sides of a cut.
pub const MERGE_TOLERANCES: f64 = 2.0;

/// A ray with a unit direction, ready for the kernels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnitRay {
    /// Start.
    pub origin: Vec3,
    /// Unit direction.
    pub direction: Vec3,
}

impl UnitRay {
    /// The ray with its direction normalized (the direction must be non-zero).
    pub fn new(ray: &Ray) -> Self {
        Self { origin: ray.origin, direction: math::normalize(&ray.direction) }
    }

    /// origin + t·direction.
    pub fn at(&self, t: f64) -> Vec3 {
        math::add_scaled(&self.origin, &self.direction, t)
    }

    /// The distance along the ray of the foot of x: (x - origin)·direction.
    pub fn param_of(&self, x: &Vec3) -> f64 {
        math::dot(&math::sub(x, &self.origin), &self.direction)
    }
}

/// One place where a ray meets a shape.
#[derive(Clone, Debug, PartialEq)]
pub struct RayHit {
    /// Distance along the ray (>= 0).
    pub distance: f64,
    /// The place on the shape: `param` \[u, v\] on a surface, \[t\] on a curve,
    /// none elsewhere; `tangent` true where the ray touches without crossing.
    pub at: Place,
    /// Unit normal of the shape there (the side it faces is the shape's:
    /// S_u × S_v for a patch, outward for solids, the plane's normal, the
    /// triangle's winding); zero where the shape has none (a 2D curve's is
    /// in the plane). For shading.
    pub normal: Vec3,
}

/// Answer of `raycast`.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct RaycastResult {
    /// The first hit, if any.
    pub first: Option<RayHit>,
    /// Every hit sorted by distance, when all hits were asked for
    /// ([`QueryOptions::all_hits`]); `None` otherwise.
    pub all: Option<Vec<RayHit>>,
}

impl RaycastResult {
    /// From every hit (sorted by distance), keeping them all when `all`.
    pub fn from_hits(hits: Vec<RayHit>, all: bool) -> Self {
        let first = hits.first().cloned();
        Self { first, all: all.then_some(hits) }
    }
}

/// Sorts hits by distance, drops those behind the origin (distance < -tol),
/// clamps the rest to >= 0, and merges hits closer than
/// [`MERGE_TOLERANCES`]·tol (a crossing wins over a touching).
pub fn finish_hits(mut hits: Vec<RayHit>, tol: f64) -> Vec<RayHit> {
    hits.retain(|h| h.distance >= -tol);
    for h in &mut hits {
        h.distance = h.distance.max(0.0);
    }
    hits.sort_by(|a, b| a.distance.total_cmp(&b.distance));
    let mut out: Vec<RayHit> = Vec::with_capacity(hits.len());
    for h in hits {
        match out.last_mut() {
            Some(last)
                if h.distance - last.distance <= MERGE_TOLERANCES * tol
                    && math::dist(&h.at.point, &last.at.point) <= 2.0 * MERGE_TOLERANCES * tol =>
            {
                if last.at.tangent == Some(true) && h.at.tangent == Some(false) {
                    *last = h;
                }
            }
            _ => out.push(h),
        }
    }
    out
}

/// `raycast` of a ray against any supported shape: a surface or many-patch
/// model, a triangle mesh, metaballs, a sphere, a plane, or a curve in the
/// plane.
///
/// # Errors
/// [`QueryError::Unsupported`] for other shapes, and the solver's errors.
pub fn raycast(ray: &Ray, shape: &Shape, opts: &QueryOptions, stats: &mut QueryStats) -> Result<RaycastResult, QueryError> {
    let r = UnitRay::new(ray);
    let hits = match shape {
        Shape::Surface(s) => raycast_surface::PreparedSurface::new(s).hits(&r, opts.all_hits, opts, stats)?,
        Shape::TriangleMesh(m) => raycast_mesh::PreparedMesh::new(m).hits(&r, opts.all_hits, opts),
        Shape::Metaballs(m) => raycast_metaballs::raycast_metaballs_hits(&r, m, opts, stats)?,
        Shape::Sphere(s) => raycast_sphere::raycast_sphere_hits(&r, s, opts),
        Shape::Plane(p) => raycast_plane::raycast_plane_hits(&r, p, opts),
        Shape::Curve(c) if c.dim() == 2 => raycast_curve::raycast_curve_hits(&r, c, opts, stats)?,
        _ => return Err(QueryError::Unsupported { op: "raycast".into(), a: "ray".into(), b: shape.type_name().into() }),
    };
    Ok(RaycastResult::from_hits(hits, opts.all_hits))
}

/// True when [`raycast`] takes this target.
pub fn supports_target(shape: &Shape) -> bool {
    matches!(shape, Shape::Surface(_) | Shape::TriangleMesh(_) | Shape::Metaballs(_) | Shape::Sphere(_) | Shape::Plane(_))
        || matches!(shape, Shape::Curve(c) if c.dim() == 2)
}

/// Entry and exit distances of the ray through the box \[lo, hi\] (slab
/// test), or `None` when it misses it or the box lies behind the origin.
/// `inv` is 1/direction componentwise (±inf for a zero component). NaN from
/// 0·inf (origin on a slab plane) is treated as inside the slab.
#[inline]
pub fn ray_box(origin: &Vec3, inv: &Vec3, lo: &Vec3, hi: &Vec3, pad: f64) -> Option<(f64, f64)> {
    let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
    for c in 0..3 {
        let a = (lo[c] - pad - origin[c]) * inv[c];
        let b = (hi[c] + pad - origin[c]) * inv[c];
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        if !a.is_nan() {
            t0 = t0.max(a);
        }
        if !b.is_nan() {
            t1 = t1.min(b);
        }
    }
    (t0 <= t1 && t1 >= 0.0).then_some((t0.max(0.0), t1))
}

/// 1/direction componentwise.
pub fn inverse_direction(d: &Vec3) -> Vec3 {
    [1.0 / d[0], 1.0 / d[1], 1.0 / d[2]]
}
