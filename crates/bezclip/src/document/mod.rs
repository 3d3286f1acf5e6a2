//! FORMAT.md documents in and out: the one reader and writer that the
//! command line, the Python package and the playground share.
//!
//! - [`parse`] (or [`parse_value`]) checks the *whole* document before
//!   anything is computed and either gives a [`Document`] of kernel-ready
//!   [`Shape`]s, or every problem found, one [`Problem`] per line, each
//!   naming its place the way FORMAT.md's examples do:
//!
//!   ```text
//!   shapes.c1.weights[2]: weight must be finite and > 0 (got -1)
//!   queries[3].b: no shape named "s9"
//!   ```
//! - [`run`] answers every query through [`crate::query::dispatch`], times
//!   it, and writes FORMAT.md's output `{ "version": 1, "results": [...] }`.
//!   A query whose kernel fails (an iteration cap, an answer holding a
//!   non-finite number, a panic) gets a result with `"error"` instead of
//!   its fields; nothing non-finite ever reaches the output.
//! - [`run_text`] and [`run_text_pretty`] do both on JSON text.
//!
//! No file I/O here: text or [`serde_json::Value`] in, `Value` out.
//!
//! Checks beyond FORMAT.md's letter (limits of what the kernels can answer
//! to the promised tolerance): numbers must have magnitude <= 1e150; radii,
//! weights and tolerances must lie in \[1e-150, 1e150\]; degrees are 1 to
//! [`MAX_DEGREE`]; a Bézier curve has at least 2 control points and a
//! surface at least 2 × 2; segments have non-zero length; triangles have 3
//! different vertices. Unknown fields are ignored; an optional field set to
//! `null` counts as absent.
//!
//! ```
//! let text = r#"{ "version": 1,
//!   "shapes": { "c1": { "type": "bezier_curve", "points": [[0, 0], [1, 2], [2, 0]],
//!                       "weights": [1, -1, 1] } },
//!   "queries": [ { "id": "q1", "op": "distance", "a": "c1", "b": "s9" } ] }"#;
//! let lines = bezclip::document::run_text(text).unwrap_err();
//! assert_eq!(lines, [
//!     "shapes.c1.weights[1]: weight must be finite and > 0 (got -1)",
//!     "queries[0].b: no shape named \"s9\"",
//! ]);
//! ```

pub mod bounce;
mod check;
pub mod clearance;
mod output;
mod shapes;

use std::collections::{BTreeMap, BTreeSet};
use std::fmt;
#[cfg(not(target_arch = "wasm32"))]
use std::time::Instant;
#[cfg(target_arch = "wasm32")]
use web_time::Instant;

use serde_json::{Map, Value};

pub use check::MAX_DEGREE;
pub use shapes::SHAPE_TYPES;

use crate::math::Vec3;
use crate::query::dispatch::{self, Op};
use crate::query::{QueryOptions, QueryStats};
use crate::shape::Shape;
use check::{got, index, join, name_place, Checker};

/// Every FORMAT.md operation name, in FORMAT.md's order.
pub const OPS: [&str; 6] = ["distance", "intersect", "extrema", "touches", "first_contact", "raycast"];

/// Tolerance used when the document gives none and its shapes span no
/// distance at all (every point the same).
pub const FALLBACK_TOLERANCE: f64 = 1e-9;

/// The default tolerance is this times the bounding-box diagonal
/// (FORMAT.md).
pub const DEFAULT_RELATIVE_TOLERANCE: f64 = 1e-9;

/// One problem of a bad document: where, and what is wrong there.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Problem {
    /// The place, as a path into the document: `shapes.c1.weights[2]`,
    /// `queries[3].b`, `version`; `document` for the whole.
    pub place: String,
    /// What is wrong, with the offending value where there is one.
    pub message: String,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.place, self.message)
    }
}

/// The text was not JSON at all.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SyntaxError {
    /// 1-based line of the error.
    pub line: usize,
    /// 1-based column of the error.
    pub column: usize,
    /// What the JSON reader expected.
    pub message: String,
}

/// Why a document was refused: its JSON syntax, or every problem found in
/// its content (never both).
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct InputErrors {
    /// Set when the text is not JSON; then `problems` is empty.
    pub syntax: Option<SyntaxError>,
    /// Every content problem, in document order (shapes by name).
    pub problems: Vec<Problem>,
}

impl InputErrors {
    /// One line per problem; a syntax error is named `<input>:LINE:COLUMN`.
    pub fn lines(&self) -> Vec<String> {
        self.lines_for("<input>")
    }

    /// One line per problem; a syntax error is named `SOURCE:LINE:COLUMN`
    /// (the command line passes the file name).
    pub fn lines_for(&self, source: &str) -> Vec<String> {
        let mut out = Vec::new();
        if let Some(s) = &self.syntax {
            out.push(format!("{source}:{}:{}: invalid JSON: {}", s.line, s.column, s.message));
        }
        out.extend(self.problems.iter().map(Problem::to_string));
        out
    }
}

impl fmt::Display for InputErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.lines().join("\n"))
    }
}

impl std::error::Error for InputErrors {}

/// One query of a document.
#[derive(Clone, Debug, PartialEq)]
pub struct QuerySpec {
    /// Its `id`, copied to the result.
    pub id: String,
    /// The operation.
    pub op: Op,
    /// Name of shape `a` (the curve or surface where the order matters).
    pub a: String,
    /// Name of shape `b`.
    pub b: String,
    /// `raycast` only: the query's `"all": true` asks for every hit, sorted
    /// by distance (result field `hits`), not only the first.
    pub all: bool,
}

/// A checked document: everything in it is valid and every query is on a
/// supported pair of shapes of one dimension.
#[derive(Clone, Debug, PartialEq)]
pub struct Document {
    /// Absolute tolerance in model units: the document's own, or the
    /// default (see [`default_tolerance`]).
    pub tolerance: f64,
    /// The dimension (2 or 3) of each shape, by name.
    pub dim_of: BTreeMap<String, usize>,
    /// The shapes, by name, ready for the kernels (2D points have z = 0).
    pub shapes: BTreeMap<String, Shape>,
    /// The queries, in document order.
    pub queries: Vec<QuerySpec>,
}

/// Parses and checks FORMAT.md text (a leading byte-order mark is
/// skipped). See [`parse_value`].
///
/// # Errors
/// [`InputErrors`] with the syntax error, or with every content problem.
pub fn parse(text: &str) -> Result<Document, InputErrors> {
    // A byte-order mark (some editors write one) is not JSON: skip it.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    match serde_json::from_str::<Value>(text) {
        Ok(v) => parse_value(&v),
        Err(e) => Err(InputErrors { syntax: Some(syntax_error(&e)), problems: Vec::new() }),
    }
}

/// The bare message of a serde_json error, with its position apart.
fn syntax_error(e: &serde_json::Error) -> SyntaxError {
    let full = e.to_string();
    let suffix = format!(" at line {} column {}", e.line(), e.column());
    let message = full.strip_suffix(&suffix).unwrap_or(&full).to_string();
    SyntaxError { line: e.line(), column: e.column().max(1), message }
}

/// Checks a FORMAT.md document given as a JSON value and builds its shapes.
///
/// Every rule is checked and every problem collected (not only the first):
/// the version, the tolerance, each shape's type and fields, each query's
/// id, op and shape names, that the two shapes of a query share a
/// dimension, and that the pair is supported
/// ([`dispatch::supports`]). Nothing is computed.
///
/// # Errors
/// [`InputErrors`] listing every problem, in document order.
pub fn parse_value(value: &Value) -> Result<Document, InputErrors> {
    let mut ck = Checker::default();
    let Some(root) = value.as_object() else {
        ck.report(
            "document",
            format!("must be a JSON object {{\"version\": 1, \"shapes\": {{...}}, \"queries\": [...]}} (got {})", got(value)),
        );
        return Err(InputErrors { syntax: None, problems: ck.problems });
    };

    match root.get("version") {
        None => ck.report("version", "missing (expected 1)"),
        Some(v) if v.as_f64() == Some(1.0) => {}
        Some(v) => ck.report("version", format!("unsupported version {} (expected 1)", got(v))),
    }

    let tolerance = match root.get("tolerance") {
        None | Some(Value::Null) => Some(None),
        Some(t) => ck.positive(t, "tolerance", "tolerance").map(Some),
    };

    // Shapes: names as given; `valid` holds those without problems.
    let mut names: BTreeSet<&str> = BTreeSet::new();
    let mut valid: BTreeMap<String, shapes::ParsedShape> = BTreeMap::new();
    match root.get("shapes") {
        None => ck.report("shapes", "missing (expected an object of named shapes)"),
        Some(v) => {
            if let Some(obj) = ck.object(v, "shapes", "an object of named shapes {\"NAME\": SHAPE, ...}") {
                for (name, sv) in obj {
                    names.insert(name);
                    if let Some(p) = ck.shape(sv, &name_place("shapes", name), shapes::Allowed::Any) {
                        valid.insert(name.clone(), p);
                    }
                }
            }
        }
    }

    let queries = match root.get("queries") {
        None => {
            ck.report("queries", "missing (expected an array of queries)");
            Vec::new()
        }
        Some(v) => match ck.array(v, "queries", "an array of queries") {
            Some(arr) => {
                arr.iter().enumerate().filter_map(|(i, q)| check_query(&mut ck, q, &index("queries", i), &names, &valid)).collect()
            }
            None => Vec::new(),
        },
    };

    if !ck.problems.is_empty() {
        return Err(InputErrors { syntax: None, problems: ck.problems });
    }
    let tolerance = match tolerance.flatten() {
        Some(t) => t,
        None => {
            let control: Vec<Vec3> = valid.values().flat_map(|p| p.control_points.iter().copied()).collect();
            let other: Vec<Vec3> = valid.values().flat_map(|p| p.other_points.iter().copied()).collect();
            default_tolerance(if control.is_empty() { &other } else { &control })
        }
    };
    let dim_of = valid.iter().map(|(n, p)| (n.clone(), p.dim)).collect();
    let shapes = valid.into_iter().map(|(n, p)| (n, p.shape)).collect();
    Ok(Document { tolerance, dim_of, shapes, queries })
}

/// FORMAT.md's default tolerance: [`DEFAULT_RELATIVE_TOLERANCE`] times the
/// diagonal of the bounding box of `points`, or [`FALLBACK_TOLERANCE`] where
/// that diagonal is 0 (or there are no points).
///
/// [`parse_value`] measures the control points of all curves and surfaces
/// (swept paths included) and the vertices of meshes; a document without
/// any measures the shapes' defining points instead (centers, origins, end
/// points).
pub fn default_tolerance(points: &[Vec3]) -> f64 {
    if points.is_empty() {
        return FALLBACK_TOLERANCE;
    }
    let (lo, hi) = crate::math::bounding_box(points);
    // Coordinates are at most 1e150 in magnitude: the sum of squares is finite.
    let diag = crate::math::norm(&crate::math::sub(&hi, &lo));
    let t = DEFAULT_RELATIVE_TOLERANCE * diag;
    if t > 0.0 && t.is_finite() {
        t.max(f64::MIN_POSITIVE)
    } else {
        FALLBACK_TOLERANCE
    }
}

/// Checks one query; `None` when it has a problem.
fn check_query(
    ck: &mut Checker,
    q: &Value,
    place: &str,
    names: &BTreeSet<&str>,
    valid: &BTreeMap<String, shapes::ParsedShape>,
) -> Option<QuerySpec> {
    let obj: &Map<String, Value> = ck.object(q, place, "a query: an object {\"id\", \"op\", \"a\", \"b\"}")?;
    let id = ck.required(obj, place, "id", "a string").and_then(|v| ck.string(v, &join(place, "id")));
    let op = ck.required(obj, place, "op", &format!("one of {}", OPS.join(", "))).and_then(|v| {
        let s = ck.string(v, &join(place, "op"))?;
        let op = Op::parse(s);
        if op.is_none() {
            ck.report(join(place, "op"), format!("unknown operation {} (expected one of {})", got(v), OPS.join(", ")));
        }
        op
    });
    let mut shape_ref = |key: &str| -> Option<String> {
        let v = ck.required(obj, place, key, "the name of a shape")?;
        let s = ck.string(v, &join(place, key))?;
        if !names.contains(s) {
            ck.report(join(place, key), format!("no shape named {}", got(v)));
            return None;
        }
        // A shape with problems of its own has been reported already.
        valid.contains_key(s).then(|| s.to_string())
    };
    let a = shape_ref("a");
    let b = shape_ref("b");
    let all = match obj.get("all") {
        None | Some(Value::Null) => Some(false),
        Some(Value::Bool(x)) => match op {
            Some(Op::Raycast) | None => Some(*x),
            Some(other) => {
                ck.report(join(place, "all"), format!("only raycast takes \"all\" (this query is {})", other.as_str()));
                None
            }
        },
        Some(v) => {
            ck.report(join(place, "all"), format!("must be true or false (got {})", got(v)));
            None
        }
    };
    let (id, op, a, b, all) = (id?, op?, a?, b?, all?);
    let (pa, pb) = (&valid[&a], &valid[&b]);
    if pa.dim != pb.dim {
        ck.report(
            join(place, "b"),
            format!(
                "shape {} is {}D but a = {} is {}D; the shapes of a query must share a dimension",
                got(&Value::from(b.as_str())),
                pb.dim,
                got(&Value::from(a.as_str())),
                pa.dim
            ),
        );
        return None;
    }
    if !supports(op, &pa.shape, &pb.shape) {
        let hint = if supports(op, &pb.shape, &pa.shape) { "; swap a and b (a is the curve or surface)" } else { "" };
        ck.report(
            join(place, "op"),
            format!(
                "{} is not supported between a = {} ({}) and b = {} ({}){hint}",
                op.as_str(),
                got(&Value::from(a.as_str())),
                pa.shape.type_name(),
                got(&Value::from(b.as_str())),
                pb.shape.type_name()
            ),
        );
        return None;
    }
    Some(QuerySpec { id: id.to_string(), op, a, b, all })
}

/// [`dispatch::supports`], a panic counting as "no".
fn supports(op: Op, a: &Shape, b: &Shape) -> bool {
    std::panic::catch_unwind(|| dispatch::supports(op, a, b)).unwrap_or(false)
}

/// Runs every query of `doc`, in order, and returns FORMAT.md's output
/// `{ "version": 1, "results": [...] }`.
///
/// Each result has `id`, `op`, `stats` {`subdivisions`, `clips`, `newton_steps`, `micros`}
/// and the answer's fields (FORMAT.md's table); 2D points get 2 numbers.
/// A query whose kernel returns an error, panics, or answers with a
/// non-finite number gets `"error": MESSAGE` instead of the answer's
/// fields. Never panics; the output holds only finite numbers.
pub fn run(doc: &Document) -> Value {
    run_timed(doc, 1)
}

/// [`run`], running each query `repeat` times (at least once) in a row and
/// reporting as `stats.micros` the median of those wall times: the warm
/// figure benchmarks compare (the answer and the other stats are those of
/// the last run; every run gives the same answer).
pub fn run_timed(doc: &Document, repeat: usize) -> Value {
    let opts = QueryOptions::with_tolerance(doc.tolerance);
    let results = doc.queries.iter().map(|q| run_one(doc, q, &opts, repeat.max(1))).collect();
    let mut out = Map::new();
    out.insert("version".into(), Value::from(1));
    out.insert("results".into(), Value::Array(results));
    Value::Object(out)
}

fn run_one(doc: &Document, q: &QuerySpec, opts: &QueryOptions, repeat: usize) -> Value {
    let mut m = Map::new();
    m.insert("id".into(), Value::from(q.id.as_str()));
    m.insert("op".into(), Value::from(q.op.as_str()));
    let mut stats = QueryStats::default();
    let (Some(a), Some(b)) = (doc.shapes.get(&q.a), doc.shapes.get(&q.b)) else {
        let missing = if doc.shapes.contains_key(&q.a) { &q.b } else { &q.a };
        m.insert("error".into(), Value::from(format!("no shape named {}", got(&Value::from(missing.as_str())))));
        m.insert("stats".into(), stats_json(&stats, 0.0));
        return Value::Object(m);
    };
    // Never let a kernel answer on a surface without patches.
    if [a, b].iter().any(|s| matches!(s, Shape::Surface(p) if p.patches.is_empty())) {
        m.insert("error".into(), Value::from("the surface has no patches"));
        m.insert("stats".into(), stats_json(&stats, 0.0));
        return Value::Object(m);
    }
    let opts = &opts.with_all_hits(q.all);
    let mut times = Vec::with_capacity(repeat);
    let mut outcome = None;
    for _ in 0..repeat {
        stats = QueryStats::default();
        let start = Instant::now();
        let once = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| dispatch::run(q.op, a, b, opts, &mut stats)));
        times.push(start.elapsed().as_secs_f64() * 1e6);
        let failed = !matches!(once, Ok(Ok(_)));
        outcome = Some(once);
        if failed {
            break;
        }
    }
    times.sort_by(|x, y| x.total_cmp(y));
    let micros = times[times.len() / 2];
    let outcome = outcome.expect("at least one run");
    let dim = doc.dim_of.get(&q.a).copied().unwrap_or(3).clamp(2, 3);
    match outcome {
        Ok(Ok(answer)) => {
            let mut w = output::Writer { dim, tolerance: opts.tolerance, bad: None };
            let mut fields = Map::new();
            w.answer(&answer, matches!(a, Shape::Curve(_)), &mut fields);
            match w.bad {
                None => m.extend(fields),
                Some(what) => {
                    m.insert("error".into(), Value::from(format!("internal error: the kernel's answer held an invalid number in {what}")));
                }
            }
        }
        Ok(Err(e)) => {
            m.insert("error".into(), Value::from(e.to_string()));
        }
        Err(panic) => {
            let msg = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "no message".into());
            m.insert("error".into(), Value::from(format!("internal error: the kernel panicked: {msg}")));
        }
    }
    m.insert("stats".into(), stats_json(&stats, micros));
    Value::Object(m)
}

fn stats_json(stats: &QueryStats, micros: f64) -> Value {
    let mut s = Map::new();
    s.insert("subdivisions".into(), Value::from(stats.subdivisions));
    s.insert("clips".into(), Value::from(stats.clips));
    s.insert("newton_steps".into(), Value::from(stats.newton_steps));
    s.insert("micros".into(), Value::from(if micros.is_finite() { micros } else { 0.0 }));
    Value::Object(s)
}

/// [`parse`] then [`run`], as compact JSON text.
///
/// # Errors
/// The problem lines ([`InputErrors::lines`]).
pub fn run_text(text: &str) -> Result<String, Vec<String>> {
    let doc = parse(text).map_err(|e| e.lines())?;
    Ok(run(&doc).to_string())
}

/// [`parse`] then [`run`], as indented JSON text.
///
/// # Errors
/// The problem lines ([`InputErrors::lines`]).
pub fn run_text_pretty(text: &str) -> Result<String, Vec<String>> {
    let doc = parse(text).map_err(|e| e.lines())?;
    let v = run(&doc);
    Ok(serde_json::to_string_pretty(&v).unwrap_or_else(|_| v.to_string()))
}
