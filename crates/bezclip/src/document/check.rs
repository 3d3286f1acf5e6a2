//! The low-level checks of the document reader: every JSON value is looked
//! at through one of these, which either give back the checked value or
//! record one problem line naming the value's place, and never panic.

use serde_json::{Map, Value};

use super::Problem;
use crate::math::Vec3;

/// Largest magnitude accepted for a coordinate, knot, radius, weight or
/// strength. Squares and products of two such numbers stay finite (1e300), so
/// the kernels never see an overflow born of the input alone.
pub(crate) const MAX_MAGNITUDE: f64 = 1e150;

/// Smallest radius, weight or tolerance accepted (its square stays a normal
/// number).
pub(crate) const MIN_POSITIVE: f64 = 1e-150;

/// Highest polynomial degree accepted for curves and surfaces in either
/// direction. The query polynomials reach about three times this degree;
/// beyond it their Bernstein coefficients (binomials of 3n) lose the accuracy
/// the tolerance promises, and the work per clipping step grows as n².
pub const MAX_DEGREE: usize = 64;

/// Tolerance on |a_i| = 1 and a_i·a_j = 0 for ellipsoid axes.
pub(crate) const AXES_TOLERANCE: f64 = 1e-9;

/// Collects problem lines.
#[derive(Default)]
pub(crate) struct Checker {
    pub(crate) problems: Vec<Problem>,
}

/// True for the characters that would break a problem line in some reader
/// (control characters, and the Unicode line and paragraph separators).
fn breaks_lines(c: char) -> bool {
    c.is_control() || c == '\u{2028}' || c == '\u{2029}'
}

/// `s` with every line-breaking character written as a JSON `\uXXXX`
/// escape.
fn escape_line_breaks(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        if breaks_lines(c) {
            out.push_str(&format!("\\u{:04x}", c as u32));
        } else {
            out.push(c);
        }
    }
    out
}

/// A shape name as a place segment: as is when plain, else quoted
/// (`shapes["a\nb"]`), so that every problem stays on one line.
pub(crate) fn name_place(parent: &str, name: &str) -> String {
    if !name.is_empty() && !name.chars().any(|c| breaks_lines(c) || c == '"' || c == '\\') {
        join(parent, name)
    } else {
        let quoted = escape_line_breaks(&Value::from(name).to_string());
        format!("{parent}[{quoted}]")
    }
}

/// A JSON value written compactly for a message, shortened when long
/// (never holding a line break).
pub(crate) fn got(v: &Value) -> String {
    const MAX_CHARS: usize = 60;
    let s = escape_line_breaks(&v.to_string());
    if s.chars().count() <= MAX_CHARS {
        s
    } else {
        let head: String = s.chars().take(MAX_CHARS - 3).collect();
        format!("{head}...")
    }
}

/// `place.key`.
pub(crate) fn join(place: &str, key: &str) -> String {
    if place.is_empty() {
        key.to_string()
    } else {
        format!("{place}.{key}")
    }
}

/// `place[i]`.
pub(crate) fn index(place: &str, i: usize) -> String {
    format!("{place}[{i}]")
}

impl Checker {
    /// Records a problem.
    pub(crate) fn report(&mut self, place: impl Into<String>, message: impl Into<String>) {
        self.problems.push(Problem { place: place.into(), message: message.into() });
    }

    /// The object `v`, or a problem.
    pub(crate) fn object<'a>(&mut self, v: &'a Value, place: &str, what: &str) -> Option<&'a Map<String, Value>> {
        match v.as_object() {
            Some(o) => Some(o),
            None => {
                self.report(place, format!("must be {what} (got {})", got(v)));
                None
            }
        }
    }

    /// The array `v`, or a problem.
    pub(crate) fn array<'a>(&mut self, v: &'a Value, place: &str, what: &str) -> Option<&'a Vec<Value>> {
        match v.as_array() {
            Some(a) => Some(a),
            None => {
                self.report(place, format!("must be {what} (got {})", got(v)));
                None
            }
        }
    }

    /// A required field (a JSON null counts as missing).
    pub(crate) fn required<'a>(&mut self, obj: &'a Map<String, Value>, place: &str, key: &str, expected: &str) -> Option<&'a Value> {
        match obj.get(key) {
            Some(v) if !v.is_null() => Some(v),
            _ => {
                self.report(join(place, key), format!("missing (expected {expected})"));
                None
            }
        }
    }

    /// A string.
    pub(crate) fn string<'a>(&mut self, v: &'a Value, place: &str) -> Option<&'a str> {
        match v.as_str() {
            Some(s) => Some(s),
            None => {
                self.report(place, format!("must be a string (got {})", got(v)));
                None
            }
        }
    }

    /// A finite number of magnitude at most [`MAX_MAGNITUDE`].
    pub(crate) fn number(&mut self, v: &Value, place: &str) -> Option<f64> {
        match v.as_f64() {
            Some(x) if x.is_finite() && x.abs() <= MAX_MAGNITUDE => Some(x),
            Some(x) if x.is_finite() => {
                self.report(place, format!("must be a number of magnitude at most 1e150 (got {})", got(v)));
                None
            }
            _ => {
                self.report(place, format!("must be a finite number (got {})", got(v)));
                None
            }
        }
    }

    /// A finite number > 0 (within [`MIN_POSITIVE`], [`MAX_MAGNITUDE`]);
    /// `what` names it in the message: "weight must be finite and > 0 (got -1)".
    pub(crate) fn positive(&mut self, v: &Value, place: &str, what: &str) -> Option<f64> {
        match v.as_f64() {
            Some(x) if x.is_finite() && x > 0.0 => {
                if x > MAX_MAGNITUDE {
                    self.report(place, format!("{what} must be at most 1e150 (got {})", got(v)));
                    None
                } else if x < MIN_POSITIVE {
                    self.report(place, format!("{what} must be at least 1e-150 (got {})", got(v)));
                    None
                } else {
                    Some(x)
                }
            }
            _ => {
                self.report(place, format!("{what} must be finite and > 0 (got {})", got(v)));
                None
            }
        }
    }

    /// A non-negative integer (1 and 1.0 both count) no larger than `max`.
    pub(crate) fn integer(&mut self, v: &Value, place: &str, what: &str, min: usize, max: usize) -> Option<usize> {
        let n = match v {
            Value::Number(num) => match num.as_u64() {
                Some(u) => Some(u),
                None => num.as_f64().filter(|x| x.fract() == 0.0 && *x >= 0.0 && *x <= 9.0e15).map(|x| x as u64),
            },
            _ => None,
        };
        match n {
            Some(u) if (min as u64..=max as u64).contains(&u) => Some(u as usize),
            Some(_) => {
                self.report(place, format!("{what} must be an integer from {min} to {max} (got {})", got(v)));
                None
            }
            None => {
                self.report(place, format!("{what} must be a non-negative integer (got {})", got(v)));
                None
            }
        }
    }

    /// A point: an array of 2 or 3 finite numbers; 2D points get z = 0.
    /// Returns the point and its dimension.
    pub(crate) fn point(&mut self, v: &Value, place: &str) -> Option<(Vec3, usize)> {
        let Some(a) = v.as_array() else {
            self.report(place, format!("must be a point: an array of 2 or 3 numbers (got {})", got(v)));
            return None;
        };
        if a.len() != 2 && a.len() != 3 {
            self.report(place, format!("a point has 2 or 3 coordinates (got {})", a.len()));
            return None;
        }
        let mut p = [0.0; 3];
        let mut ok = true;
        for (i, x) in a.iter().enumerate() {
            match self.number(x, &index(place, i)) {
                Some(x) => p[i] = x,
                None => ok = false,
            }
        }
        ok.then_some((p, a.len()))
    }

    /// A point of a given dimension; `reference` names the place that fixed
    /// the dimension ("origin", "points[0]").
    pub(crate) fn point_of_dim(&mut self, v: &Value, place: &str, dim: usize, reference: &str) -> Option<Vec3> {
        let (p, d) = self.point(v, place)?;
        if d != dim {
            self.report(place, format!("has {d} coordinates, but {reference} has {dim}"));
            return None;
        }
        Some(p)
    }

    /// A vector that can be normalized: non-zero, its length finite and
    /// invertible.
    pub(crate) fn nonzero(&mut self, p: &Vec3, v: &Value, place: &str, what: &str) -> bool {
        let n = crate::math::norm(p);
        if n == 0.0 || !(1.0 / n).is_finite() {
            self.report(place, format!("{what} must be non-zero (got {})", got(v)));
            false
        } else if !n.is_finite() {
            self.report(place, format!("{what} is too long: its length overflows (got {})", got(v)));
            false
        } else {
            true
        }
    }

    /// A list of at least `min_len` points of one dimension (2 or 3).
    pub(crate) fn points(&mut self, v: &Value, place: &str, min_len: usize) -> Option<(Vec<Vec3>, usize)> {
        let a = self.array(v, place, "an array of points (each an array of 2 or 3 numbers)")?;
        if a.len() < min_len {
            self.report(place, format!("needs at least {min_len} points (got {})", a.len()));
            return None;
        }
        let mut out = Vec::with_capacity(a.len());
        let mut dim: Option<(usize, usize)> = None; // (dim, index that fixed it)
        let mut ok = true;
        for (i, x) in a.iter().enumerate() {
            let pl = index(place, i);
            match dim {
                None => match self.point(x, &pl) {
                    Some((p, d)) => {
                        dim = Some((d, i));
                        out.push(p);
                    }
                    None => ok = false,
                },
                Some((d, first)) => match self.point_of_dim(x, &pl, d, &format!("{}[{first}]", last_segment(place))) {
                    Some(p) => out.push(p),
                    None => ok = false,
                },
            }
        }
        match (ok, dim) {
            (true, Some((d, _))) => Some((out, d)),
            _ => None,
        }
    }

    /// A rectangular grid [rows][cols] of 3D points, rows and cols >= 2.
    pub(crate) fn grid(&mut self, v: &Value, place: &str) -> Option<Vec<Vec<Vec3>>> {
        let rows = self.array(v, place, "an array of rows of points ([m+1][n+1][3])")?;
        if rows.len() < 2 {
            self.report(place, format!("a surface needs at least 2 rows of control points (got {})", rows.len()));
            return None;
        }
        let mut out = Vec::with_capacity(rows.len());
        let mut ok = true;
        let mut width: Option<usize> = None;
        for (i, r) in rows.iter().enumerate() {
            let pl = index(place, i);
            let Some(row) = self.array(r, &pl, "a row: an array of points, each of 3 numbers") else {
                ok = false;
                continue;
            };
            match width {
                None => {
                    if row.len() < 2 {
                        self.report(&pl, format!("a surface needs at least 2 control points per row (got {})", row.len()));
                        ok = false;
                        continue;
                    }
                    width = Some(row.len());
                }
                Some(w) if w != row.len() => {
                    self.report(
                        &pl,
                        format!("row has {} points, but {}[0] has {w} (the grid must be rectangular)", row.len(), last_segment(place)),
                    );
                    ok = false;
                    continue;
                }
                Some(_) => {}
            }
            let mut pts = Vec::with_capacity(row.len());
            for (j, x) in row.iter().enumerate() {
                let plj = index(&pl, j);
                match self.point(x, &plj) {
                    Some((p, 3)) => pts.push(p),
                    Some((_, d)) => {
                        self.report(&plj, format!("surface control points have 3 coordinates (got {d})"));
                        ok = false;
                    }
                    None => ok = false,
                }
            }
            out.push(pts);
        }
        ok.then_some(out)
    }

    /// `n` weights, each finite and > 0.
    pub(crate) fn weights(&mut self, v: &Value, place: &str, n: usize) -> Option<Vec<f64>> {
        let a = self.array(v, place, "an array of weights, one per control point")?;
        if a.len() != n {
            self.report(place, format!("needs {n} weights, one per control point (got {})", a.len()));
            return None;
        }
        let mut out = Vec::with_capacity(n);
        let mut ok = true;
        for (i, x) in a.iter().enumerate() {
            match self.positive(x, &index(place, i), "weight") {
                Some(w) => out.push(w),
                None => ok = false,
            }
        }
        ok.then_some(out)
    }

    /// A [rows][cols] grid of weights.
    pub(crate) fn weight_grid(&mut self, v: &Value, place: &str, rows: usize, cols: usize) -> Option<Vec<Vec<f64>>> {
        let a = self.array(v, place, "an array of rows of weights, one per control point")?;
        if a.len() != rows {
            self.report(place, format!("needs {rows} rows of weights, one per row of control points (got {})", a.len()));
            return None;
        }
        let mut out = Vec::with_capacity(rows);
        let mut ok = true;
        for (i, r) in a.iter().enumerate() {
            match self.weights(r, &index(place, i), cols) {
                Some(w) => out.push(w),
                None => ok = false,
            }
        }
        ok.then_some(out)
    }

    /// A knot vector: an array of finite numbers.
    pub(crate) fn knots(&mut self, v: &Value, place: &str) -> Option<Vec<f64>> {
        let a = self.array(v, place, "an array of knots (numbers)")?;
        let mut out = Vec::with_capacity(a.len());
        let mut ok = true;
        for (i, x) in a.iter().enumerate() {
            match self.number(x, &index(place, i)) {
                Some(k) => out.push(k),
                None => ok = false,
            }
        }
        ok.then_some(out)
    }
}

/// The last `.`-separated segment of a place ("shapes.c1.points" → "points"),
/// for messages that refer to a sibling.
fn last_segment(place: &str) -> &str {
    place.rsplit('.').next().unwrap_or(place)
}
