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

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use serde_json::Value;

use bezclip::batch::{map_items, Model, ModelClosest, ModelSphereGap};
use bezclip::document::{self, clearance};
use bezclip::math::Vec3;
use bezclip::query::QueryOptions;
use bezclip::shape::Sphere;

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

/// Surfaces or curves asked about as one shape, with batch calls.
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

fn point_at(s: &[f64], i: usize, dim: usize) -> Vec3 {
    let mut p = [0.0; 3];
    p[..dim].copy_from_slice(&s[i * dim..i * dim + dim]);
    p
}

fn batch_error(e: bezclip::batch::BatchError) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

type ClosestArrays<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<i64>>, Bound<'py, PyAny>, Bound<'py, PyAny>);
type GapArrays<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<i64>>, Bound<'py, PyAny>);

/// Flat (n·k) values as an (n, k) array (the buffer is moved, not copied).
fn matrix<'py>(py: Python<'py>, v: Vec<f64>, n: usize, k: usize) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_vec(py, v).reshape([n, k])?.into_any())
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
        let dim = self.model.dim();
        let c = points_slice(&centers, "centers", dim)?;
        let n = c.len() / dim;
        let r = radii_slice(&radii, n)?;
        let opts = QueryOptions::with_tolerance(self.tolerance);
        let model = &self.model;
        let res = py
            .allow_threads(|| {
                map_items(n, threads, |i| Ok(model.sphere_touches(&Sphere { center: point_at(c, i, dim), radius: r[i] }, &opts)))
            })
            .map_err(batch_error)?;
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
        let c = points_slice(&centers, "centers", dim)?;
        let n = c.len() / dim;
        let r = radii_slice(&radii, n)?;
        let opts = QueryOptions::with_tolerance(self.tolerance);
        let model = &self.model;
        let res: Vec<ModelSphereGap> = py
            .allow_threads(|| map_items(n, threads, |i| model.sphere_gap(&Sphere { center: point_at(c, i, dim), radius: r[i] }, &opts)))
            .map_err(batch_error)?;
        let dist: Vec<f64> = res.iter().map(|g| g.distance).collect();
        let signed: Vec<f64> = res.iter().map(|g| g.signed_distance).collect();
        let face: Vec<i64> = res.iter().map(|g| g.face as i64).collect();
        let xyz: Vec<f64> = res.iter().flat_map(|g| g.point[..dim].to_vec()).collect();
        Ok((PyArray1::from_vec(py, dist), PyArray1::from_vec(py, signed), PyArray1::from_vec(py, face), matrix(py, xyz, n, dim)?))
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
