//! Many questions against one model, on every core: the batch calls behind
//! the Python package.
//!
//! A [`Model`] is a list of *faces* (surfaces, or curves, of one dimension)
//! asked about as one shape: the closest point of a point to the model is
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
//! No kernel lives here: distances come from
//! [`crate::query::distance`], contact tests from [`crate::query::touches`].

use crate::curve::Curve;
use crate::math::{self, Vec3};
use crate::query::distance::{distance_curve_point, distance_curve_sphere, distance_surface_point, distance_surface_sphere};
use crate::query::touches::{touches_curve_sphere, touches_surface_sphere};
use crate::query::{QueryError, QueryOptions, QueryStats};
use crate::shape::{Shape, Sphere};
use crate::surface::Surface;

/// The faces of a model: all surfaces or all curves.
#[derive(Clone, Debug, PartialEq)]
enum Faces {
    /// Surfaces merged into one; `face_of[k]` is the face of patch k.
    Surfaces { merged: Surface, face_of: Vec<usize> },
    /// Curves, one per face.
    Curves(Vec<Curve>),
}

/// Surfaces or curves of one dimension, asked about as one shape.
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
    /// A face is not a surface or curve. How to fix: use `bezier_surface`,
    /// `nurbs_surface`, `bezier_curve` or `nurbs_curve` shapes.
    #[error("face {index} is a {found}; a model is made of surfaces or curves")]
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
    /// A model of these faces (all surfaces, or all curves of one
    /// dimension).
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
            if !matches!(f, Shape::Surface(_) | Shape::Curve(_)) {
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
            Ok(Model { faces: Faces::Surfaces { merged, face_of }, count, dim: 3 })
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

    /// 3 for surfaces; 2 or 3 for curves.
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
        }
    }

    /// The face of the merged patch whose evaluation at the surface
    /// parameters `param` lies nearest `point`.
    fn face_at(merged: &Surface, face_of: &[usize], param: [f64; 2], point: &Vec3, tol: f64) -> usize {
        let mut best = (f64::INFINITY, 0usize);
        for (k, p) in merged.patches.iter().enumerate() {
            let (lo, hi) = p.bezier.control_box();
            if math::box_distance(&lo, &hi, point) > 4.0 * tol + best.0 {
                continue;
            }
            let local = |x: f64, r: [f64; 2]| if r[1] > r[0] { ((x - r[0]) / (r[1] - r[0])).clamp(0.0, 1.0) } else { 0.0 };
            let (s, t) = (local(param[0], p.u_range), local(param[1], p.v_range));
            let d = math::dist(&p.bezier.eval(s, t), point);
            if d < best.0 {
                best = (d, k);
            }
        }
        face_of[best.1]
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
        }
    }

    /// May the model meet the solid ball at all (false proves no contact).
    pub fn sphere_touches(&self, sphere: &Sphere, opts: &QueryOptions) -> bool {
        match &self.faces {
            Faces::Surfaces { merged, .. } => touches_surface_sphere::touches_surface_sphere(merged, sphere, opts).maybe,
            Faces::Curves(cs) => cs.iter().any(|c| touches_curve_sphere::touches_curve_sphere(c, sphere, opts).maybe),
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
        }
    }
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
    fn mixed_and_empty_models_are_refused() {
        assert_eq!(Model::new(vec![]), Err(ModelError::Empty));
        let ball = Shape::Sphere(Sphere { center: [0.0; 3], radius: 1.0 });
        assert!(matches!(Model::new(vec![square(0.0, 0.0), ball]), Err(ModelError::NotAFace { index: 1, .. })));
    }
}
