//! Many questions against one model, on every core: the batch calls behind
//! the Python package.
//!
//! A [`Model`] is a list of *faces* (surfaces, curves of one dimension,
//! triangle meshes or metaballs: one kind per model) asked about as one
//! shape: the closest point of a point to the model is
//! the closest over all faces, with the index of the face that holds it.
//! Surface faces are merged into one [`Surface`], so that the point kernel's
//! branch and bound over patches
//! ([`closest_points_surface_point`](crate::query::distance::distance_surface_point::closest_points_surface_point))
//! prunes across faces too; the face of the answer is the face of the patch
//! whose evaluation at the reported parameters lies nearest the reported
//! point.
//!
//! Every batch call answers item `i` exactly as the one-at-a-time call
//! does (the same kernel, the same options): the items are split into
//! contiguous chunks, one per thread ([`std::thread::scope`]), and each
//! answer is written to its own slot. The first item whose kernel fails
//! stops the batch with its index.
//!
//! Rays ([`ModelRays::raycast`], [`raycasts`]) and swept balls
//! ([`Model::first_contact`], [`first_contacts`]) are answered the same way:
//! a surface model by the kernel on the merged surface (one ray BVH over
//! every patch, built once per batch), the other kinds face by face (the
//! earliest hit wins, the lowest face on a tie). Closest points and ball
//! gaps are answered for surface and curve models only.
//!
//! No kernel lives here: distances come from
//! [`crate::query::distance`], contact tests from [`crate::query::touches`],
//! rays from [`crate::query::raycast`], swept balls from
//! [`crate::query::first_contact`].

use crate::curve::Curve;
use crate::math::{self, Vec3};
use crate::query::distance::{distance_curve_point, distance_curve_sphere, distance_surface_point, distance_surface_sphere};
use crate::query::first_contact::{
    first_contact_curve, first_contact_mesh, first_contact_metaballs, first_contact_surface, FirstContactResult, SweptPlace,
};
use crate::query::raycast::raycast_curve::raycast_curve_hits;
use crate::query::raycast::raycast_mesh::PreparedMesh;
use crate::query::raycast::raycast_metaballs::raycast_metaballs_hits;
use crate::query::raycast::raycast_surface::PreparedSurface;
use crate::query::raycast::{RayHit, UnitRay};
use crate::query::touches::{touches_curve_sphere, touches_surface_sphere};
use crate::query::{Place, QueryError, QueryOptions, QueryStats};
use crate::shape::{Metaballs, Ray, Shape, Sphere, SweptSphere, TriangleMesh};
use crate::surface::Surface;

/// The faces of a model: all surfaces, all curves, all meshes or all
/// metaballs.
#[derive(Clone, Debug, PartialEq)]
enum Faces {
    /// Surfaces merged into one; `face_of[k]` is the face of patch k.
    Surfaces { merged: Surface, face_of: Vec<usize> },
    /// Curves, one per face.
    Curves(Vec<Curve>),
    /// Triangle meshes, one per face.
    Meshes(Vec<TriangleMesh>),
    /// Metaball solids (3D), one per face.
    Metaballs(Vec<Metaballs>),
}

/// Surfaces, curves of one dimension, triangle meshes or metaballs, asked
/// about as one shape.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    faces: Faces,
    count: usize,
    dim: usize,
}

/// The closest point of a model to a query point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelClosest {
    /// The distance (0 when within the tolerance, as `distance` reports it).
    pub distance: f64,
    /// Index of the face holding the closest point.
    pub face: usize,
    /// Its parameters on that face: (u, v) on a surface, (t, 0) on a curve.
    pub param: [f64; 2],
    /// The closest point on the model.
    pub point: Vec3,
}

/// The gap between a model and a solid ball.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelSphereGap {
    /// max(0, signed distance), 0 when within the tolerance.
    pub distance: f64,
    /// min over the model of |x - center| - radius (negative: depth of
    /// penetration).
    pub signed_distance: f64,
    /// Index of the face holding the closest point to the center.
    pub face: usize,
    /// The closest point of the model.
    pub point: Vec3,
}

/// Why a model cannot be built.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ModelError {
    /// No faces at all. How to fix: give at least one surface or curve.
    #[error("a model needs at least one face")]
    Empty,
    /// A face is not a surface, curve, mesh or metaballs. How to fix: use
    /// `bezier_surface`, `nurbs_surface`, `bezier_curve`, `nurbs_curve`,
    /// `triangle_mesh` or `metaballs` shapes.
    #[error("face {index} is a {found}; a model is made of surfaces, curves, triangle meshes or metaballs")]
    NotAFace {
        /// Index of the face.
        index: usize,
        /// Its type.
        found: &'static str,
    },
    /// Surfaces and curves mixed, or 2D and 3D mixed. How to fix: one
    /// model per kind.
    #[error("face {index} is a {found} but face 0 is a {first}; a model's faces must be of one kind and one dimension")]
    Mixed {
        /// Index of the face.
        index: usize,
        /// What it is.
        found: String,
        /// What face 0 is.
        first: String,
    },
    /// A surface without patches.
    #[error("face {index} is a surface without patches")]
    NoPatches {
        /// Index of the face.
        index: usize,
    },
}

/// Why one item of a batch failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("item {index}: {error}")]
pub struct BatchError {
    /// Index of the first failing item.
    pub index: usize,
    /// The kernel's error.
    pub error: QueryError,
}

impl Model {
    /// A model of these faces (all surfaces, all curves of one dimension,
    /// all triangle meshes or all metaballs; metaballs are taken as 3D).
    ///
    /// # Errors
    /// [`ModelError`] naming the first bad face.
    pub fn new(faces: Vec<Shape>) -> Result<Self, ModelError> {
        let count = faces.len();
        let Some(first) = faces.first() else { return Err(ModelError::Empty) };
        let kind_of = |s: &Shape| match s {
            Shape::Surface(_) => "surface".to_string(),
            Shape::Curve(c) => format!("{}D curve", c.dim()),
            other => other.type_name().to_string(),
        };
        let first_kind = kind_of(first);
        for (index, f) in faces.iter().enumerate() {
            if !matches!(f, Shape::Surface(_) | Shape::Curve(_) | Shape::TriangleMesh(_) | Shape::Metaballs(_)) {
                return Err(ModelError::NotAFace { index, found: f.type_name() });
            }
            if kind_of(f) != first_kind {
                return Err(ModelError::Mixed { index, found: kind_of(f), first: first_kind });
            }
            if matches!(f, Shape::Surface(s) if s.patches.is_empty()) {
                return Err(ModelError::NoPatches { index });
            }
        }
        if matches!(first, Shape::Surface(_)) {
            let mut patches = Vec::new();
            let mut face_of = Vec::new();
            for (i, f) in faces.into_iter().enumerate() {
                if let Shape::Surface(s) = f {
                    face_of.extend(std::iter::repeat_n(i, s.patches.len()));
                    patches.extend(s.patches);
                }
            }
            let merged = Surface::new(patches);
            // Formed once here, not on a batch's first query: the hierarchy
            // and each patch's squared-distance nets.
            merged.bvh();
            merged.prepare_distance_nets();
            Ok(Model { faces: Faces::Surfaces { merged, face_of }, count, dim: 3 })
        } else if matches!(first, Shape::TriangleMesh(_)) {
            let meshes = faces.into_iter().filter_map(|f| if let Shape::TriangleMesh(m) = f { Some(m) } else { None }).collect();
            Ok(Model { faces: Faces::Meshes(meshes), count, dim: 3 })
        } else if matches!(first, Shape::Metaballs(_)) {
            let balls = faces.into_iter().filter_map(|f| if let Shape::Metaballs(m) = f { Some(m) } else { None }).collect();
            Ok(Model { faces: Faces::Metaballs(balls), count, dim: 3 })
        } else {
            let curves: Vec<Curve> = faces.into_iter().filter_map(|f| if let Shape::Curve(c) = f { Some(c) } else { None }).collect();
            let dim = curves[0].dim();
            Ok(Model { faces: Faces::Curves(curves), count, dim })
        }
    }

    /// The number of faces.
    pub fn face_count(&self) -> usize {
        self.count
    }

    /// 3 for surfaces, meshes and metaballs; 2 or 3 for curves.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// True for a model of surfaces.
    pub fn is_surface(&self) -> bool {
        matches!(self.faces, Faces::Surfaces { .. })
    }

    /// All control points of all faces (for a default tolerance).
    pub fn control_points(&self) -> Vec<Vec3> {
        match &self.faces {
            Faces::Surfaces { merged, .. } => merged.control_points(),
            Faces::Curves(cs) => cs.iter().flat_map(Curve::control_points).collect(),
            Faces::Meshes(ms) => ms.iter().flat_map(|m| m.vertices.iter().copied()).collect(),
            Faces::Metaballs(ms) => ms
                .iter()
                .flat_map(|m| m.balls.iter())
                .flat_map(|b| [math::add_scaled(&b.center, &[1.0; 3], -b.radius), math::add_scaled(&b.center, &[1.0; 3], b.radius)])
                .collect(),
        }
    }

    /// True for a model of surfaces or curves (the kinds that
    /// [`closest_point`](Self::closest_point), [`sphere_touches`](Self::sphere_touches)
    /// and [`sphere_gap`](Self::sphere_gap) answer).
    pub fn has_point_queries(&self) -> bool {
        matches!(self.faces, Faces::Surfaces { .. } | Faces::Curves(_))
    }

    /// The FORMAT.md type of the faces, for messages.
    pub fn kind_name(&self) -> &'static str {
        match self.faces {
            Faces::Surfaces { .. } => "surface",
            Faces::Curves(_) => "curve",
            Faces::Meshes(_) => "triangle_mesh",
            Faces::Metaballs(_) => "metaballs",
        }
    }

    fn unsupported(&self, op: &str, b: &str) -> QueryError {
        QueryError::Unsupported { op: op.into(), a: self.kind_name().into(), b: b.into() }
    }

    /// The face of the merged patch whose evaluation at the surface
    /// parameters `param` lies nearest `point` ([`Surface::patch_at`]). A
    /// model of one face needs no search.
    fn face_at(merged: &Surface, face_of: &[usize], param: [f64; 2], point: &Vec3, tol: f64) -> usize {
        if face_of.first() == face_of.last() {
            return face_of[0];
        }
        // The point lies on the model (to the tolerance): its patch's box is
        // within a few tolerances.
        face_of[merged.patch_at(param, point, 4.0 * tol).unwrap_or(0)]
    }

    /// The closest point of the model to `q` (z = 0 for a 2D model).
    ///
    /// # Errors
    /// The kernel's errors (iteration caps).
    pub fn closest_point(&self, q: &Vec3, opts: &QueryOptions) -> Result<ModelClosest, QueryError> {
        let mut stats = QueryStats::default();
        match &self.faces {
            Faces::Surfaces { merged, face_of } => {
                let r = distance_surface_point::distance_surface_point(merged, q, opts, &mut stats)?;
                let (a, _) = r.closest.expect("the point kernel reports the closest pair");
                let param = [a.param[0], a.param[1]];
                let face = Self::face_at(merged, face_of, param, &a.point, opts.tolerance);
                Ok(ModelClosest { distance: r.distance, face, param, point: a.point })
            }
            Faces::Curves(curves) => {
                let mut best: Option<ModelClosest> = None;
                for (face, c) in curves.iter().enumerate() {
                    let r = distance_curve_point::distance_curve_point(c, q, opts, &mut stats)?;
                    let (a, _) = r.closest.expect("the point kernel reports the closest pair");
                    let gap = math::dist(&a.point, q);
                    if best.as_ref().is_none_or(|b| gap < math::dist(&b.point, q)) {
                        best = Some(ModelClosest { distance: r.distance, face, param: [a.param[0], 0.0], point: a.point });
                    }
                }
                Ok(best.expect("a model has a face"))
            }
            Faces::Meshes(_) | Faces::Metaballs(_) => Err(self.unsupported("distance", "point")),
        }
    }

    /// May the model meet the solid ball at all (false proves no contact).
    ///
    /// # Errors
    /// [`QueryError::Unsupported`] for a model of meshes or metaballs.
    pub fn sphere_touches(&self, sphere: &Sphere, opts: &QueryOptions) -> Result<bool, QueryError> {
        match &self.faces {
            Faces::Surfaces { merged, .. } => Ok(touches_surface_sphere::touches_surface_sphere(merged, sphere, opts).maybe),
            Faces::Curves(cs) => Ok(cs.iter().any(|c| touches_curve_sphere::touches_curve_sphere(c, sphere, opts).maybe)),
            Faces::Meshes(_) | Faces::Metaballs(_) => Err(self.unsupported("touches", "sphere")),
        }
    }

    /// The gap between the model and a solid ball.
    ///
    /// # Errors
    /// The kernel's errors (iteration caps).
    pub fn sphere_gap(&self, sphere: &Sphere, opts: &QueryOptions) -> Result<ModelSphereGap, QueryError> {
        let mut stats = QueryStats::default();
        match &self.faces {
            Faces::Surfaces { merged, face_of } => {
                let r = distance_surface_sphere::distance_surface_sphere(merged, sphere, opts, &mut stats)?;
                let (a, _) = r.closest.expect("the sphere kernel reports the closest pair");
                let face = Self::face_at(merged, face_of, [a.param[0], a.param[1]], &a.point, opts.tolerance);
                let signed_distance = r.signed_distance.expect("the sphere kernel reports the signed distance");
                Ok(ModelSphereGap { distance: r.distance, signed_distance, face, point: a.point })
            }
            Faces::Curves(curves) => {
                let mut best: Option<ModelSphereGap> = None;
                for (face, c) in curves.iter().enumerate() {
                    let r = distance_curve_sphere::distance_curve_sphere(c, sphere, opts, &mut stats)?;
                    let (a, _) = r.closest.expect("the sphere kernel reports the closest pair");
                    let signed_distance = r.signed_distance.expect("the sphere kernel reports the signed distance");
                    if best.as_ref().is_none_or(|b| signed_distance < b.signed_distance) {
                        best = Some(ModelSphereGap { distance: r.distance, signed_distance, face, point: a.point });
                    }
                }
                Ok(best.expect("a model has a face"))
            }
            Faces::Meshes(_) | Faces::Metaballs(_) => Err(self.unsupported("distance", "sphere")),
        }
    }

    /// The model ready for many rays (the ray BVH of a surface model, of
    /// each mesh of a mesh model): build it once per batch.
    pub fn prepare_rays(&self) -> ModelRays<'_> {
        let prepared = match &self.faces {
            // Whole patches, as the one-at-a-time `raycast`, so that a batch's
            // answers are those calls' to the last bit (ray pieces find the
            // same hits to the tolerance, not to the bit).
            Faces::Surfaces { merged, .. } => RayTargets::Surface(PreparedSurface::new(merged)),
            Faces::Meshes(ms) => RayTargets::Meshes(ms.iter().map(PreparedMesh::new).collect()),
            Faces::Curves(_) | Faces::Metaballs(_) => RayTargets::Direct,
        };
        ModelRays { model: self, prepared }
    }

    /// A hit of the kernel as a model hit on `face` (surface models: the
    /// face of the patch at the hit).
    fn model_hit(&self, h: &RayHit, face: usize, tol: f64) -> ModelRayHit {
        let param = place_param(&h.at);
        let face = match &self.faces {
            Faces::Surfaces { merged, face_of } => Self::face_at(merged, face_of, param, &h.at.point, tol),
            _ => face,
        };
        ModelRayHit { distance: h.distance, face, param, point: h.at.point, normal: h.normal, tangent: h.at.tangent == Some(true) }
    }

    /// A first-contact answer of the kernel on `face` as a model contact.
    fn model_contact(&self, r: &FirstContactResult, face: usize, tol: f64) -> ModelContact {
        let (hit, clearance, place) = match (&r.contact, &r.clearance) {
            (Some(c), _) => (true, 0.0, Some(c)),
            (None, Some((gap, c))) => (false, *gap, Some(c)),
            (None, None) => (false, f64::INFINITY, None),
        };
        let Some(p) = place else { return ModelContact { hit, clearance, ..ModelContact::default() } };
        let param = place_param(&p.at);
        let face = match &self.faces {
            Faces::Surfaces { merged, face_of } => Self::face_at(merged, face_of, param, &p.at.point, tol),
            _ => face,
        };
        ModelContact { hit, time: p.time, face, param, point: p.at.point, center: p.center, normal: normal_of(p), clearance }
    }

    /// When the ball of `swept` first touches the model (the earliest
    /// contact over all faces), or, when it never does, the smallest gap
    /// along its path and where.
    ///
    /// # Errors
    /// The kernel's errors (iteration caps).
    pub fn first_contact(&self, swept: &SweptSphere, opts: &QueryOptions) -> Result<ModelContact, QueryError> {
        let mut stats = QueryStats::default();
        let tol = opts.tolerance;
        let per_face = |answers: Vec<FirstContactResult>| -> ModelContact {
            let all: Vec<ModelContact> = answers.iter().enumerate().map(|(k, r)| self.model_contact(r, k, tol)).collect();
            earliest_contact(all)
        };
        Ok(match &self.faces {
            Faces::Surfaces { merged, .. } => self.model_contact(&first_contact_surface(swept, merged, opts, &mut stats)?, 0, tol),
            Faces::Curves(cs) => per_face(cs.iter().map(|c| first_contact_curve(swept, c, opts, &mut stats)).collect::<Result<_, _>>()?),
            Faces::Meshes(ms) => per_face(ms.iter().map(|m| first_contact_mesh(swept, m, opts, &mut stats)).collect::<Result<_, _>>()?),
            Faces::Metaballs(ms) => {
                per_face(ms.iter().map(|m| first_contact_metaballs(swept, m, opts, &mut stats)).collect::<Result<_, _>>()?)
            }
        })
    }
}

/// The earliest hit of per-face contacts (lowest face on a tie), else the
/// smallest clearance.
fn earliest_contact(all: Vec<ModelContact>) -> ModelContact {
    let mut best: Option<ModelContact> = None;
    for c in all {
        let better = match &best {
            None => true,
            Some(b) if c.hit && b.hit => c.time < b.time,
            Some(b) if c.hit != b.hit => c.hit,
            Some(b) => c.clearance < b.clearance,
        };
        if better {
            best = Some(c);
        }
    }
    best.expect("a model has a face")
}

/// A place's parameters as (u, v), (t, 0) or (NaN, NaN) where it has none.
fn place_param(p: &Place) -> [f64; 2] {
    match p.param.as_slice() {
        [u, v, ..] => [*u, *v],
        [t] => [*t, 0.0],
        [] => [f64::NAN; 2],
    }
}

/// The unit normal of the target toward the ball center (zero where the
/// center lies on the target).
fn normal_of(p: &SweptPlace) -> Vec3 {
    p.normal().unwrap_or([0.0; 3])
}

/// A ray hit on a model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelRayHit {
    /// Distance along the ray (>= 0).
    pub distance: f64,
    /// Index of the face hit.
    pub face: usize,
    /// (u, v) on a surface, (t, 0) on a curve, NaN on a mesh or metaballs.
    pub param: [f64; 2],
    /// The hit point.
    pub point: Vec3,
    /// The unit normal of the face there (as [`RayHit::normal`]; zero
    /// where the face has none).
    pub normal: Vec3,
    /// The ray touches the face there without crossing it.
    pub tangent: bool,
}

/// The first contact of a swept ball with a model, or its clearance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelContact {
    /// The ball touches the model somewhere along its path.
    pub hit: bool,
    /// The contact time (path parameter); for a miss, the time of the
    /// smallest gap.
    pub time: f64,
    /// Index of the face touched (for a miss, the face of the smallest gap).
    pub face: usize,
    /// The parameters of the place on the face, as in [`ModelRayHit::param`].
    pub param: [f64; 2],
    /// The place on the model (of the contact, or of the smallest gap).
    pub point: Vec3,
    /// The ball center at `time`.
    pub center: Vec3,
    /// Unit normal of the model toward the ball center (zero where the
    /// center lies on the model).
    pub normal: Vec3,
    /// 0 for a hit; for a miss the smallest gap along the path (infinite
    /// where the model has no solid at all: metaballs that never reach the
    /// threshold).
    pub clearance: f64,
}

/// What [`Model::prepare_rays`] builds.
#[derive(Clone, Debug)]
enum RayTargets {
    Surface(PreparedSurface),
    Meshes(Vec<PreparedMesh>),
    /// Curves and metaballs need nothing prepared.
    Direct,
}

/// A model ready for many rays ([`Model::prepare_rays`]).
#[derive(Clone, Debug)]
pub struct ModelRays<'a> {
    model: &'a Model,
    prepared: RayTargets,
}

impl ModelRays<'_> {
    /// The hits of `ray` on the model sorted by distance: every hit when
    /// `all`, else the first only (empty for a miss). A surface model's
    /// hits are those of `raycast` on the merged surface (hits on a shared
    /// edge are one); the other kinds' are every face's hits (the same hit
    /// on two faces is reported for each).
    ///
    /// # Errors
    /// [`QueryError::Unsupported`] for a model of 3D curves; the kernels'
    /// errors.
    pub fn raycast(&self, ray: &Ray, all: bool, opts: &QueryOptions) -> Result<Vec<ModelRayHit>, QueryError> {
        let opts = opts.with_all_hits(all);
        let tol = opts.tolerance;
        let r = UnitRay::new(ray);
        let mut stats = QueryStats::default();
        let m = self.model;
        let mut hits: Vec<ModelRayHit> = match (&self.prepared, &m.faces) {
            (RayTargets::Surface(p), _) => p.hits(&r, all, &opts, &mut stats)?.iter().map(|h| m.model_hit(h, 0, tol)).collect(),
            (RayTargets::Meshes(ps), _) => ps
                .iter()
                .enumerate()
                .flat_map(|(k, p)| p.hits(&r, all, &opts).into_iter().map(move |h| (k, h)))
                .map(|(k, h)| m.model_hit(&h, k, tol))
                .collect(),
            (RayTargets::Direct, Faces::Curves(cs)) if m.dim == 2 => {
                let mut out = Vec::new();
                for (k, c) in cs.iter().enumerate() {
                    out.extend(raycast_curve_hits(&r, c, &opts, &mut stats)?.iter().map(|h| m.model_hit(h, k, tol)));
                }
                out
            }
            (RayTargets::Direct, Faces::Metaballs(ms)) => {
                let mut out = Vec::new();
                for (k, b) in ms.iter().enumerate() {
                    out.extend(raycast_metaballs_hits(&r, b, &opts, &mut stats)?.iter().map(|h| m.model_hit(h, k, tol)));
                }
                out
            }
            _ => return Err(m.unsupported("raycast", "ray")),
        };
        // Stable: a tie goes to the lower face.
        hits.sort_by(|a, b| a.distance.total_cmp(&b.distance));
        if !all {
            hits.truncate(1);
        }
        Ok(hits)
    }
}

/// The hits of N rays on a model ([`ModelRays::raycast`] for each, every
/// hit when `all`), on `threads` threads (0: every core); the model is
/// prepared once.
///
/// # Errors
/// The first failing ray, with its error.
pub fn raycasts(model: &Model, rays: &[Ray], all: bool, threads: usize, opts: &QueryOptions) -> Result<Vec<Vec<ModelRayHit>>, BatchError> {
    let prepared = model.prepare_rays();
    map_items(rays.len(), threads, |i| prepared.raycast(&rays[i], all, opts))
}

/// The first contacts of N swept balls with a model
/// ([`Model::first_contact`] for each), on `threads` threads (0: every
/// core).
///
/// # Errors
/// The first failing ball, with its error.
pub fn first_contacts(model: &Model, swept: &[SweptSphere], threads: usize, opts: &QueryOptions) -> Result<Vec<ModelContact>, BatchError> {
    map_items(swept.len(), threads, |i| model.first_contact(&swept[i], opts))
}

/// The number of threads [`map_items`] uses for `n` items when asked for
/// `threads` (0: every core).
pub fn thread_count(threads: usize, n: usize) -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    let t = if threads == 0 { cores } else { threads };
    t.clamp(1, n.max(1))
}

/// `f(i)` for every i in 0..n, in order, on `threads` threads (0: every
/// core), each thread taking one contiguous chunk.
///
/// # Errors
/// The first failing item (lowest index), with its error.
pub fn map_items<T, F>(n: usize, threads: usize, f: F) -> Result<Vec<T>, BatchError>
where
    T: Send + Clone + Default,
    F: Fn(usize) -> Result<T, QueryError> + Sync,
{
    let threads = thread_count(threads, n);
    let mut out = vec![T::default(); n];
    let chunk = n.div_ceil(threads).max(1);
    let errors: Vec<Option<BatchError>> = std::thread::scope(|scope| {
        let handles: Vec<_> = out
            .chunks_mut(chunk)
            .enumerate()
            .map(|(c, slots)| {
                let f = &f;
                scope.spawn(move || {
                    for (j, slot) in slots.iter_mut().enumerate() {
                        let index = c * chunk + j;
                        match f(index) {
                            Ok(v) => *slot = v,
                            Err(error) => return Some(BatchError { index, error }),
                        }
                    }
                    None
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().expect("a batch thread panicked")).collect()
    });
    match errors.into_iter().flatten().min_by_key(|e| e.index) {
        Some(e) => Err(e),
        None => Ok(out),
    }
}

impl Default for ModelClosest {
    fn default() -> Self {
        ModelClosest { distance: f64::NAN, face: 0, param: [f64::NAN; 2], point: [f64::NAN; 3] }
    }
}

impl Default for ModelContact {
    fn default() -> Self {
        ModelContact {
            hit: false,
            time: f64::NAN,
            face: 0,
            param: [f64::NAN; 2],
            point: [f64::NAN; 3],
            center: [f64::NAN; 3],
            normal: [f64::NAN; 3],
            clearance: f64::NAN,
        }
    }
}

impl Default for ModelSphereGap {
    fn default() -> Self {
        ModelSphereGap { distance: f64::NAN, signed_distance: f64::NAN, face: 0, point: [f64::NAN; 3] }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::surface::RationalBezierSurface;

    /// A flat bilinear patch [x0, x0 + 1] × [0, 1] at height z.
    fn square(x0: f64, z: f64) -> Shape {
        let pts = vec![vec![[x0, 0.0, z], [x0, 1.0, z]], vec![[x0 + 1.0, 0.0, z], [x0 + 1.0, 1.0, z]]];
        Shape::Surface(Surface::from_bezier(RationalBezierSurface::new(&pts, None)))
    }

    #[test]
    fn closest_face_and_params_of_two_squares() {
        let m = Model::new(vec![square(0.0, 0.0), square(2.0, 1.0)]).unwrap();
        let opts = QueryOptions::with_tolerance(1e-10);
        // Above the second square: the foot is (2.25, 0.5, 1), u = 0.25, v = 0.5.
        let c = m.closest_point(&[2.25, 0.5, 3.0], &opts).unwrap();
        assert_eq!(c.face, 1);
        assert!((c.distance - 2.0).abs() < 1e-10);
        assert!((c.param[0] - 0.25).abs() < 1e-9 && (c.param[1] - 0.5).abs() < 1e-9);
        // Below the first: foot (0.5, 0.25, 0).
        let c = m.closest_point(&[0.5, 0.25, -1.0], &opts).unwrap();
        assert_eq!(c.face, 0);
        assert!((c.distance - 1.0).abs() < 1e-10);
    }

    #[test]
    fn batch_equals_one_at_a_time_on_every_thread_count() {
        let m = Model::new(vec![square(0.0, 0.0), square(2.0, 1.0)]).unwrap();
        let opts = QueryOptions::with_tolerance(1e-10);
        let pts: Vec<Vec3> = (0..37).map(|i| [0.1 * i as f64 - 0.5, 0.03 * i as f64, 0.5 + 0.01 * i as f64]).collect();
        let one: Vec<ModelClosest> = pts.iter().map(|p| m.closest_point(p, &opts).unwrap()).collect();
        for threads in [1, 2, 3, 8] {
            let many = map_items(pts.len(), threads, |i| m.closest_point(&pts[i], &opts)).unwrap();
            assert_eq!(many, one);
        }
    }

    #[test]
    fn rays_hit_the_nearer_square_with_its_face_and_params() {
        let m = Model::new(vec![square(0.0, 0.0), square(0.5, 1.0)]).unwrap();
        let opts = QueryOptions::with_tolerance(1e-10);
        let prepared = m.prepare_rays();
        // Straight down at (0.75, 0.5) from z = 3: face 1 (z = 1) at distance 2, then face 0 at 3.
        let down = Ray { origin: [0.75, 0.5, 3.0], direction: [0.0, 0.0, -2.0] };
        let hits = prepared.raycast(&down, true, &opts).unwrap();
        assert_eq!(hits.len(), 2);
        assert_eq!((hits[0].face, hits[1].face), (1, 0));
        assert!((hits[0].distance - 2.0).abs() < 1e-10 && (hits[1].distance - 3.0).abs() < 1e-10);
        // u on face 1 is x - 0.5.
        assert!((hits[0].param[0] - 0.25).abs() < 1e-9 && (hits[0].param[1] - 0.5).abs() < 1e-9);
        assert!((hits[0].normal[2].abs() - 1.0).abs() < 1e-12);
        let first = prepared.raycast(&down, false, &opts).unwrap();
        assert_eq!(first, vec![hits[0]]);
        // Upward from below the squares: a miss.
        let up = Ray { origin: [0.75, 0.5, 3.0], direction: [0.0, 0.0, 1.0] };
        assert!(prepared.raycast(&up, false, &opts).unwrap().is_empty());
    }

    #[test]
    fn a_falling_ball_touches_the_square_when_its_bottom_reaches_it() {
        let m = Model::new(vec![square(0.0, 0.0)]).unwrap();
        let opts = QueryOptions::with_tolerance(1e-10);
        // Center from (0.5, 0.5, 2) to (0.5, 0.5, 0), radius 0.5: contact at z = 0.5, time 0.75.
        let path = Curve::from_bezier(crate::curve::RationalBezierCurve::new(&[[0.5, 0.5, 2.0], [0.5, 0.5, 0.0]], None, 3));
        let c = m.first_contact(&SweptSphere { radius: 0.5, path }, &opts).unwrap();
        assert!(c.hit);
        assert!((c.time - 0.75).abs() < 1e-9, "{}", c.time);
        assert!((c.point[2]).abs() < 1e-10 && (c.center[2] - 0.5).abs() < 1e-9);
        assert!((c.normal[2] - 1.0).abs() < 1e-9);
        // Beside the square, passing at height 1: a miss with clearance 0.5.
        let path = Curve::from_bezier(crate::curve::RationalBezierCurve::new(&[[-1.0, 0.5, 1.0], [2.0, 0.5, 1.0]], None, 3));
        let c = m.first_contact(&SweptSphere { radius: 0.5, path }, &opts).unwrap();
        assert!(!c.hit);
        assert!((c.clearance - 0.5).abs() < 1e-9, "{}", c.clearance);
    }

    #[test]
    fn ray_and_contact_batches_equal_one_at_a_time() {
        let m = Model::new(vec![square(0.0, 0.0), square(2.0, 1.0)]).unwrap();
        let opts = QueryOptions::with_tolerance(1e-10);
        let rays: Vec<Ray> =
            (0..23).map(|i| Ray { origin: [0.13 * i as f64 - 0.2, 0.4, 3.0], direction: [0.01 * i as f64, 0.0, -1.0] }).collect();
        let prepared = m.prepare_rays();
        let one: Vec<Vec<ModelRayHit>> = rays.iter().map(|r| prepared.raycast(r, true, &opts).unwrap()).collect();
        let paths: Vec<SweptSphere> = (0..11)
            .map(|i| SweptSphere {
                radius: 0.25,
                path: crate::motion::parabola(&[0.3 * i as f64, 0.5, 2.0], &[0.5, 0.0, 0.0], &[0.0, 0.0, -9.81], 0.0, 1.0, 3),
            })
            .collect();
        let one_c: Vec<ModelContact> = paths.iter().map(|w| m.first_contact(w, &opts).unwrap()).collect();
        assert!(one_c.iter().any(|c| c.hit) && one.iter().any(|h| !h.is_empty()));
        for threads in [1, 2, 5] {
            assert_eq!(raycasts(&m, &rays, true, threads, &opts).unwrap(), one);
            assert_eq!(first_contacts(&m, &paths, threads, &opts).unwrap(), one_c);
        }
    }

    #[test]
    fn mixed_and_empty_models_are_refused() {
        assert_eq!(Model::new(vec![]), Err(ModelError::Empty));
        let ball = Shape::Sphere(Sphere { center: [0.0; 3], radius: 1.0 });
        assert!(matches!(Model::new(vec![square(0.0, 0.0), ball]), Err(ModelError::NotAFace { index: 1, .. })));
    }
}
