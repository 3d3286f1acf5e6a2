//! `bezclip._bezclip`: the compiled half of the Python package `bezclip`.
//!
//! Thin wrappers only: FORMAT.md documents go through
//! [`bezclip::document`] (one reader, one checker, one writer for the
//! command line and Python), batch calls through [`bezclip::batch`], the
//! clearance report through [`bezclip::document::clearance`]. Arrays come
//! in as read-only float64 numpy views (no copy) and go out as numpy arrays
//! that take over the Rust buffers (no copy). Every call that computes
//! releases the GIL.
//!
//! Errors: a bad document or shape is a `ValueError` whose message is the
//! problem lines (one per problem, each naming its place); a bad array is a
//! `ValueError` naming the argument and the index; a kernel failure is a
//! `RuntimeError` naming the item.

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use serde_json::Value;

use bezclip::batch::{self, map_items, Model, ModelClosest, ModelContact, ModelRayHit, ModelSphereGap};
use bezclip::curve::{Curve, RationalBezierCurve};
use bezclip::document::{self, clearance};
use bezclip::math::Vec3;
use bezclip::motion;
use bezclip::query::{QueryError, QueryOptions};
use bezclip::shape::{Ray, Sphere, SweptSphere};

/// The problem lines of a refused document as one `ValueError`.
fn input_error(lines: Vec<String>) -> PyErr {
    PyValueError::new_err(lines.join("\n"))
}

/// Parses FORMAT.md JSON text.
fn parse_json(text: &str) -> PyResult<Value> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    serde_json::from_str(text).map_err(|_| match document::parse(text) {
        Err(e) => input_error(e.lines()),
        Ok(_) => PyValueError::new_err("invalid JSON"),
    })
}

/// Checks and runs a FORMAT.md document given as JSON text; returns the
/// output document as JSON text (what `bezclip query` prints).
#[pyfunction]
#[pyo3(signature = (text, repeat = 1))]
fn run_document(py: Python<'_>, text: &str, repeat: usize) -> PyResult<String> {
    let doc = document::parse(text).map_err(|e| input_error(e.lines()))?;
    let out = py.allow_threads(|| document::run_timed(&doc, repeat));
    Ok(out.to_string())
}

/// Checks a FORMAT.md document given as JSON text; raises `ValueError`
/// with every problem line, returns None when it is valid.
#[pyfunction]
fn check_document(text: &str) -> PyResult<()> {
    document::parse(text).map(|_| ()).map_err(|e| input_error(e.lines()))
}

/// The clearance report of every pair of shapes of a document: JSON text
/// in, (JSON text, table text) out; `clearance` overrides the document's
/// field.
#[pyfunction]
#[pyo3(signature = (text, clearance = None))]
fn clearance_report(py: Python<'_>, text: &str, clearance: Option<f64>) -> PyResult<(String, String)> {
    let value = parse_json(text)?;
    let (doc, required) = clearance::parse(&value, clearance).map_err(|e| input_error(e.lines()))?;
    let report = py.allow_threads(|| clearance::report(&doc, required, &mut |_, _| {}));
    Ok((report.to_json().to_string(), report.to_table()))
}

/// The face name used inside the model's document: zero-padded so that the
/// document's name order is the face order.
fn face_name(i: usize) -> String {
    format!("f{i:09}")
}

/// `shapes.f000000003.points[1]` -> `faces[3].points[1]`.
fn face_place(line: &str) -> String {
    if let Some(rest) = line.strip_prefix("shapes.f") {
        let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
        if let Ok(i) = digits.parse::<usize>() {
            return format!("faces[{i}]{}", &rest[digits.len()..]);
        }
    }
    line.to_string()
}

/// Surfaces, curves, triangle meshes or metaballs asked about as one
/// shape, with batch calls.
#[pyclass(name = "Model", module = "bezclip._bezclip", frozen)]
struct PyModel {
    model: Model,
    tolerance: f64,
}

/// A float64 (N, D) array as a flat slice, checked: C-contiguous, D = dim,
/// N >= 1, every number finite.
fn points_slice<'a>(arr: &'a PyReadonlyArray2<'_, f64>, name: &str, dim: usize) -> PyResult<&'a [f64]> {
    let shape = arr.shape();
    if shape[1] != dim {
        return Err(PyValueError::new_err(format!("{name}: expected shape (N, {dim}), got ({}, {})", shape[0], shape[1])));
    }
    if shape[0] == 0 {
        return Err(PyValueError::new_err(format!("{name}: empty array (N = 0)")));
    }
    let s =
        arr.as_slice().map_err(|_| PyValueError::new_err(format!("{name}: array is not C-contiguous (use numpy.ascontiguousarray)")))?;
    if let Some(k) = s.iter().position(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!("{name}[{}, {}]: not a finite number ({})", k / dim, k % dim, s[k])));
    }
    Ok(s)
}

/// Two float64 (N, dim) arrays that go row by row together (origins and
/// directions, starts and velocities), each checked as `points_slice` does,
/// the second's N matched to the first's. Returns both slices and N.
fn paired_points<'a>(
    (a, a_name): (&'a PyReadonlyArray2<'_, f64>, &str),
    (b, b_name): (&'a PyReadonlyArray2<'_, f64>, &str),
    dim: usize,
) -> PyResult<(&'a [f64], &'a [f64], usize)> {
    let sa = points_slice(a, a_name, dim)?;
    let sb = points_slice(b, b_name, dim)?;
    let n = sa.len() / dim;
    if sb.len() != sa.len() {
        return Err(PyValueError::new_err(format!(
            "{b_name}: expected shape ({n}, {dim}) to match {a_name}, got ({}, {dim})",
            sb.len() / dim
        )));
    }
    Ok((sa, sb, n))
}

/// N solid balls: `centers` (N, dim) checked as `points_slice` does and
/// `radii` (N,) as `radii_slice` does. Returns both slices and N.
fn balls_slices<'a>(
    centers: &'a PyReadonlyArray2<'_, f64>,
    radii: &'a PyReadonlyArray1<'_, f64>,
    dim: usize,
) -> PyResult<(&'a [f64], &'a [f64], usize)> {
    let c = points_slice(centers, "centers", dim)?;
    let n = c.len() / dim;
    Ok((c, radii_slice(radii, n)?, n))
}

/// A float64 (N,) array of radii, checked: C-contiguous, length n, finite
/// and > 0.
fn radii_slice<'a>(arr: &'a PyReadonlyArray1<'_, f64>, n: usize) -> PyResult<&'a [f64]> {
    let s = arr.as_slice().map_err(|_| PyValueError::new_err("radii: array is not C-contiguous (use numpy.ascontiguousarray)"))?;
    if s.len() != n {
        return Err(PyValueError::new_err(format!("radii: expected shape ({n},) to match centers, got ({},)", s.len())));
    }
    if let Some(k) = s.iter().position(|r| !(r.is_finite() && *r > 0.0)) {
        return Err(PyValueError::new_err(format!("radii[{k}]: radius must be finite and > 0 (got {})", s[k])));
    }
    Ok(s)
}

/// A float64 (N, K, D) array of Bézier path control points, checked:
/// C-contiguous, D = dim, N >= 1, 2 <= K <= MAX_DEGREE + 1, every number
/// finite. Returns the flat slice and K.
fn paths_slice<'a>(arr: &'a PyReadonlyArray3<'_, f64>, dim: usize) -> PyResult<(&'a [f64], usize)> {
    let shape = arr.shape();
    let (n, k, d) = (shape[0], shape[1], shape[2]);
    if d != dim {
        return Err(PyValueError::new_err(format!("paths: expected shape (N, K, {dim}), got ({n}, {k}, {d})")));
    }
    if n == 0 {
        return Err(PyValueError::new_err("paths: empty array (N = 0)"));
    }
    if !(2..=document::MAX_DEGREE + 1).contains(&k) {
        return Err(PyValueError::new_err(format!(
            "paths: K = {k} control points per path; a Bézier path has 2 to {} (degree 1 to {})",
            document::MAX_DEGREE + 1,
            document::MAX_DEGREE
        )));
    }
    let s = arr.as_slice().map_err(|_| PyValueError::new_err("paths: array is not C-contiguous (use numpy.ascontiguousarray(paths))"))?;
    if let Some(j) = s.iter().position(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!("paths[{}, {}, {}]: not a finite number ({})", j / (k * d), (j / d) % k, j % d, s[j])));
    }
    Ok((s, k))
}

/// A float64 (N, K) array of path weights, checked: C-contiguous, the
/// shape of the paths, finite and > 0.
fn weights_slice<'a>(arr: &'a PyReadonlyArray2<'_, f64>, n: usize, k: usize) -> PyResult<&'a [f64]> {
    let shape = arr.shape();
    if shape[0] != n || shape[1] != k {
        return Err(PyValueError::new_err(format!("weights: expected shape ({n}, {k}) to match paths, got ({}, {})", shape[0], shape[1])));
    }
    let s =
        arr.as_slice().map_err(|_| PyValueError::new_err("weights: array is not C-contiguous (use numpy.ascontiguousarray(weights))"))?;
    if let Some(j) = s.iter().position(|w| !(w.is_finite() && *w > 0.0)) {
        return Err(PyValueError::new_err(format!("weights[{}, {}]: weight must be finite and > 0 (got {})", j / k, j % k, s[j])));
    }
    Ok(s)
}

/// Rejects zero rows (ray directions, which have no unit vector).
fn nonzero_rows(s: &[f64], name: &str, dim: usize) -> PyResult<()> {
    match s.chunks(dim).position(|r| r.iter().all(|x| *x == 0.0)) {
        Some(i) => Err(PyValueError::new_err(format!("{name}[{i}]: direction must be non-zero"))),
        None => Ok(()),
    }
}

/// A finite vector of `dim` numbers.
fn vector(v: &[f64], name: &str, dim: usize) -> PyResult<Vec3> {
    if v.len() != dim {
        return Err(PyValueError::new_err(format!("{name}: expected {dim} numbers, got {}", v.len())));
    }
    if let Some(k) = v.iter().position(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!("{name}[{k}]: not a finite number ({})", v[k])));
    }
    Ok(point_at(v, 0, dim))
}

fn point_at(s: &[f64], i: usize, dim: usize) -> Vec3 {
    let mut p = [0.0; 3];
    p[..dim].copy_from_slice(&s[i * dim..i * dim + dim]);
    p
}

fn batch_error(e: bezclip::batch::BatchError) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

type RayArrays<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Bound<'py, PyArray1<bool>>,
);
type RaysOut<'py> = (Bound<'py, PyArray1<bool>>, RayArrays<'py>, Option<(Bound<'py, PyArray1<i64>>, RayArrays<'py>)>);
type ContactArrays<'py> = (
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Bound<'py, PyArray1<f64>>,
);
type ClosestArrays<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<i64>>, Bound<'py, PyAny>, Bound<'py, PyAny>);
type GapArrays<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<i64>>, Bound<'py, PyAny>);

/// Flat (n·k) values as an (n, k) array (the buffer is moved, not copied).
fn matrix<'py>(py: Python<'py>, v: Vec<f64>, n: usize, k: usize) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_vec(py, v).reshape([n, k])?.into_any())
}

/// Per-hit arrays (distance, face, param, point, normal, tangent) of a
/// list of hits; `None` slots are misses (inf, -1, NaN, false).
fn hit_arrays<'py>(py: Python<'py>, hits: &[Option<&ModelRayHit>], dim: usize) -> PyResult<RayArrays<'py>> {
    let n = hits.len();
    let dist: Vec<f64> = hits.iter().map(|h| h.map_or(f64::INFINITY, |h| h.distance)).collect();
    let face: Vec<i64> = hits.iter().map(|h| h.map_or(-1, |h| h.face as i64)).collect();
    let param: Vec<f64> = hits.iter().flat_map(|h| h.map_or([f64::NAN; 2], |h| h.param)).collect();
    let xyz: Vec<f64> = hits.iter().flat_map(|h| h.map_or([f64::NAN; 3], |h| h.point)[..dim].to_vec()).collect();
    let normal: Vec<f64> = hits.iter().flat_map(|h| h.map_or([f64::NAN; 3], |h| h.normal)[..dim].to_vec()).collect();
    let tangent: Vec<bool> = hits.iter().map(|h| h.is_some_and(|h| h.tangent)).collect();
    Ok((
        PyArray1::from_vec(py, dist),
        PyArray1::from_vec(py, face),
        matrix(py, param, n, 2)?,
        matrix(py, xyz, n, dim)?,
        matrix(py, normal, n, dim)?,
        PyArray1::from_vec(py, tangent),
    ))
}

/// The arrays of N first contacts.
fn contact_arrays<'py>(py: Python<'py>, res: &[ModelContact], dim: usize) -> PyResult<ContactArrays<'py>> {
    let n = res.len();
    let hit: Vec<bool> = res.iter().map(|c| c.hit).collect();
    let time: Vec<f64> = res.iter().map(|c| c.time).collect();
    let face: Vec<i64> = res.iter().map(|c| c.face as i64).collect();
    let param: Vec<f64> = res.iter().flat_map(|c| c.param).collect();
    let xyz: Vec<f64> = res.iter().flat_map(|c| c.point[..dim].to_vec()).collect();
    let center: Vec<f64> = res.iter().flat_map(|c| c.center[..dim].to_vec()).collect();
    let normal: Vec<f64> = res.iter().flat_map(|c| c.normal[..dim].to_vec()).collect();
    let clearance: Vec<f64> = res.iter().map(|c| c.clearance).collect();
    Ok((
        PyArray1::from_vec(py, hit),
        PyArray1::from_vec(py, time),
        PyArray1::from_vec(py, face),
        matrix(py, param, n, 2)?,
        matrix(py, xyz, n, dim)?,
        matrix(py, center, n, dim)?,
        matrix(py, normal, n, dim)?,
        PyArray1::from_vec(py, clearance),
    ))
}

#[pymethods]
impl PyModel {
    /// A model of faces given as FORMAT.md shape JSON texts (surfaces, or
    /// curves of one dimension). `tolerance` None: FORMAT.md's default over
    /// all the faces' control points.
    #[new]
    #[pyo3(signature = (faces, tolerance = None))]
    fn new(faces: Vec<String>, tolerance: Option<f64>) -> PyResult<Self> {
        let mut shapes = serde_json::Map::new();
        for (i, f) in faces.iter().enumerate() {
            let v: Value = serde_json::from_str(f).map_err(|e| PyValueError::new_err(format!("faces[{i}]: invalid JSON: {e}")))?;
            shapes.insert(face_name(i), v);
        }
        let mut root = serde_json::Map::new();
        root.insert("version".into(), Value::from(1));
        if let Some(t) = tolerance {
            root.insert("tolerance".into(), Value::from(t));
        }
        root.insert("shapes".into(), Value::Object(shapes));
        root.insert("queries".into(), Value::Array(Vec::new()));
        let doc =
            document::parse_value(&Value::Object(root)).map_err(|e| input_error(e.lines().iter().map(|l| face_place(l)).collect()))?;
        let faces: Vec<_> = doc.shapes.into_values().collect();
        let model = Model::new(faces).map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(PyModel { model, tolerance: doc.tolerance })
    }

    /// The absolute tolerance of every answer.
    #[getter]
    fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// 3 for surfaces, 2 or 3 for curves.
    #[getter]
    fn dim(&self) -> usize {
        self.model.dim()
    }

    /// The number of faces.
    #[getter]
    fn face_count(&self) -> usize {
        self.model.face_count()
    }

    /// True for a model of surfaces.
    #[getter]
    fn is_surface(&self) -> bool {
        self.model.is_surface()
    }

    /// The FORMAT.md type of the faces: "surface", "curve",
    /// "triangle_mesh" or "metaballs".
    #[getter]
    fn kind(&self) -> &'static str {
        self.model.kind_name()
    }

    /// Hits of N rays: (hit (N,), first-hit arrays (distance, face, param,
    /// point, normal, tangent), and with `all_hits` (offsets (N + 1,),
    /// every-hit arrays) where the hits of ray i are offsets[i]..offsets[i
    /// + 1]). The GIL is released.
    #[pyo3(signature = (origins, directions, all_hits = false, threads = 0))]
    fn raycasts<'py>(
        &self,
        py: Python<'py>,
        origins: PyReadonlyArray2<'py, f64>,
        directions: PyReadonlyArray2<'py, f64>,
        all_hits: bool,
        threads: usize,
    ) -> PyResult<RaysOut<'py>> {
        let dim = self.model.dim();
        let (o, d, n) = paired_points((&origins, "origins"), (&directions, "directions"), dim)?;
        nonzero_rows(d, "directions", dim)?;
        let opts = QueryOptions::with_tolerance(self.tolerance);
        let model = &self.model;
        let res: Vec<Vec<ModelRayHit>> = py
            .allow_threads(|| {
                let rays: Vec<Ray> = (0..n).map(|i| Ray { origin: point_at(o, i, dim), direction: point_at(d, i, dim) }).collect();
                batch::raycasts(model, &rays, all_hits, threads, &opts)
            })
            .map_err(batch_error)?;
        let hit: Vec<bool> = res.iter().map(|h| !h.is_empty()).collect();
        let first: Vec<Option<&ModelRayHit>> = res.iter().map(|h| h.first()).collect();
        let first = hit_arrays(py, &first, dim)?;
        let all = if all_hits {
            let mut offsets = Vec::with_capacity(n + 1);
            offsets.push(0i64);
            let mut every: Vec<Option<&ModelRayHit>> = Vec::new();
            for h in &res {
                every.extend(h.iter().map(Some));
                offsets.push(every.len() as i64);
            }
            Some((PyArray1::from_vec(py, offsets), hit_arrays(py, &every, dim)?))
        } else {
            None
        };
        Ok((PyArray1::from_vec(py, hit), first, all))
    }

    /// First contacts of N balls on Bézier paths: `paths` (N, K, dim)
    /// control points (time is the curve parameter in [0, 1]), `radii`
    /// (N,), optional `weights` (N, K). Returns (hit, time, face, param,
    /// point, center, normal, clearance). The GIL is released.
    #[pyo3(signature = (paths, radii, weights = None, threads = 0))]
    fn first_contacts<'py>(
        &self,
        py: Python<'py>,
        paths: PyReadonlyArray3<'py, f64>,
        radii: PyReadonlyArray1<'py, f64>,
        weights: Option<PyReadonlyArray2<'py, f64>>,
        threads: usize,
    ) -> PyResult<ContactArrays<'py>> {
        let dim = self.model.dim();
        let (p, k) = paths_slice(&paths, dim)?;
        let n = p.len() / (k * dim);
        let w = match &weights {
            Some(w) => Some(weights_slice(w, n, k)?),
            None => None,
        };
        let r = radii_slice(&radii, n)?;
        let opts = QueryOptions::with_tolerance(self.tolerance);
        let model = &self.model;
        let res = py
            .allow_threads(|| {
                let swept: Vec<SweptSphere> = (0..n)
                    .map(|i| {
                        let cps: Vec<Vec3> = (0..k).map(|j| point_at(p, i * k + j, dim)).collect();
                        let bezier = RationalBezierCurve::new(&cps, w.map(|w| &w[i * k..(i + 1) * k]), dim);
                        SweptSphere { radius: r[i], path: Curve::from_bezier(bezier) }
                    })
                    .collect();
                batch::first_contacts(model, &swept, threads, &opts)
            })
            .map_err(batch_error)?;
        contact_arrays(py, &res, dim)
    }

    /// First contacts of N balls thrown from `starts` (N, dim) with
    /// `velocities` (N, dim) under constant `gravity` (dim numbers), over
    /// the times [0, duration] (exact parabolas, `bezclip.motion`): the
    /// arrays of `first_contacts`, with `time` the physical time. The GIL
    /// is released.
    #[pyo3(signature = (starts, velocities, gravity, duration, radii, threads = 0))]
    #[allow(clippy::too_many_arguments)]
    fn first_contacts_parabolas<'py>(
        &self,
        py: Python<'py>,
        starts: PyReadonlyArray2<'py, f64>,
        velocities: PyReadonlyArray2<'py, f64>,
        gravity: Vec<f64>,
        duration: f64,
        radii: PyReadonlyArray1<'py, f64>,
        threads: usize,
    ) -> PyResult<ContactArrays<'py>> {
        let dim = self.model.dim();
        let (s, v, n) = paired_points((&starts, "starts"), (&velocities, "velocities"), dim)?;
        let g = vector(&gravity, "gravity", dim)?;
        if !(duration.is_finite() && duration > 0.0) {
            return Err(PyValueError::new_err(format!("duration: must be finite and > 0 (got {duration})")));
        }
        let r = radii_slice(&radii, n)?;
        let opts = QueryOptions::with_tolerance(self.tolerance);
        let model = &self.model;
        let res = py
            .allow_threads(|| {
                let swept: Vec<SweptSphere> = (0..n)
                    .map(|i| SweptSphere {
                        radius: r[i],
                        path: motion::parabola(&point_at(s, i, dim), &point_at(v, i, dim), &g, 0.0, duration, dim),
                    })
                    .collect();
                batch::first_contacts(model, &swept, threads, &opts)
            })
            .map_err(batch_error)?;
        contact_arrays(py, &res, dim)
    }

    /// Closest points of N points: (distance (N,), face (N,), param (N, 2),
    /// point (N, dim)); `threads` 0 is every core. The GIL is released.
    #[pyo3(signature = (points, threads = 0))]
    fn closest_points<'py>(&self, py: Python<'py>, points: PyReadonlyArray2<'py, f64>, threads: usize) -> PyResult<ClosestArrays<'py>> {
        let dim = self.model.dim();
        let s = points_slice(&points, "points", dim)?;
        let n = s.len() / dim;
        let opts = QueryOptions::with_tolerance(self.tolerance);
        let model = &self.model;
        let res: Vec<ModelClosest> =
            py.allow_threads(|| map_items(n, threads, |i| model.closest_point(&point_at(s, i, dim), &opts))).map_err(batch_error)?;
        let dist: Vec<f64> = res.iter().map(|r| r.distance).collect();
        let face: Vec<i64> = res.iter().map(|r| r.face as i64).collect();
        let param: Vec<f64> = res.iter().flat_map(|r| r.param).collect();
        let xyz: Vec<f64> = res.iter().flat_map(|r| r.point[..dim].to_vec()).collect();
        Ok((PyArray1::from_vec(py, dist), PyArray1::from_vec(py, face), matrix(py, param, n, 2)?, matrix(py, xyz, n, dim)?))
    }

    /// Contact tests of N solid balls: bool (N,) (false proves no
    /// contact). The GIL is released.
    #[pyo3(signature = (centers, radii, threads = 0))]
    fn sphere_touches<'py>(
        &self,
        py: Python<'py>,
        centers: PyReadonlyArray2<'py, f64>,
        radii: PyReadonlyArray1<'py, f64>,
        threads: usize,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        let res = self.map_balls(py, &centers, &radii, threads, Model::sphere_touches)?;
        Ok(PyArray1::from_vec(py, res))
    }

    /// Gaps of N solid balls: (distance (N,), signed_distance (N,), face
    /// (N,), closest point on the model (N, dim)). The GIL is released.
    #[pyo3(signature = (centers, radii, threads = 0))]
    fn sphere_gaps<'py>(
        &self,
        py: Python<'py>,
        centers: PyReadonlyArray2<'py, f64>,
        radii: PyReadonlyArray1<'py, f64>,
        threads: usize,
    ) -> PyResult<GapArrays<'py>> {
        let dim = self.model.dim();
        let res: Vec<ModelSphereGap> = self.map_balls(py, &centers, &radii, threads, Model::sphere_gap)?;
        let n = res.len();
        let dist: Vec<f64> = res.iter().map(|g| g.distance).collect();
        let signed: Vec<f64> = res.iter().map(|g| g.signed_distance).collect();
        let face: Vec<i64> = res.iter().map(|g| g.face as i64).collect();
        let xyz: Vec<f64> = res.iter().flat_map(|g| g.point[..dim].to_vec()).collect();
        Ok((PyArray1::from_vec(py, dist), PyArray1::from_vec(py, signed), PyArray1::from_vec(py, face), matrix(py, xyz, n, dim)?))
    }
}

impl PyModel {
    /// `query` on each of N solid balls (`centers` (N, dim), `radii` (N,),
    /// checked as `balls_slices` does), with the GIL released.
    fn map_balls<T, F>(
        &self,
        py: Python<'_>,
        centers: &PyReadonlyArray2<'_, f64>,
        radii: &PyReadonlyArray1<'_, f64>,
        threads: usize,
        query: F,
    ) -> PyResult<Vec<T>>
    where
        T: Send + Clone + Default,
        F: Fn(&Model, &Sphere, &QueryOptions) -> Result<T, QueryError> + Sync,
    {
        let dim = self.model.dim();
        let (c, r, n) = balls_slices(centers, radii, dim)?;
        let opts = QueryOptions::with_tolerance(self.tolerance);
        let model = &self.model;
        py.allow_threads(|| map_items(n, threads, |i| query(model, &Sphere { center: point_at(c, i, dim), radius: r[i] }, &opts)))
            .map_err(batch_error)
    }
}

/// The compiled module.
#[pymodule]
fn _bezclip(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run_document, m)?)?;
    m.add_function(wrap_pyfunction!(check_document, m)?)?;
    m.add_function(wrap_pyfunction!(clearance_report, m)?)?;
    m.add_class::<PyModel>()?;
    m.add("MAX_DEGREE", document::MAX_DEGREE)?;
    Ok(())
}
