//! Clearance reports: the minimum distance between every pair of shapes of
//! a document, checked against a required clearance (`bezclip check`, and
//! `bezclip.check` in Python).
//!
//! A scene is a FORMAT.md document whose `queries` may be left out, with
//! one field of this project's own: `"clearance"` (>= 0, model units, the
//! required gap; default 0). For each unordered pair of shapes {a, b}
//! (names in order) the `distance` kernel is run on (a, b), or on (b, a)
//! where only that order has one ([`dispatch::supports`]); a pair passes
//! when the shapes do not meet and their distance is at least the
//! clearance. Distances are exact to the document's tolerance, as in
//! `bezclip query`. Pairs without a distance kernel (surface against
//! surface, say) or of different dimensions are listed as not measured and
//! neither pass nor fail.

use serde_json::{Map, Value};

use super::{got, parse_value, Document, InputErrors, Problem};
use crate::math::Vec3;
use crate::query::dispatch::{self, Answer, Op};
use crate::query::{QueryOptions, QueryStats};

/// The measured gap of one pair.
#[derive(Clone, Debug, PartialEq)]
pub struct Gap {
    /// Minimum distance (0 when they meet).
    pub distance: f64,
    /// True when the shapes share a point.
    pub intersects: bool,
    /// The closest points on a and on b (as the pair is named).
    pub closest: Option<(Vec3, Vec3)>,
}

/// What the report says about one pair.
#[derive(Clone, Debug, PartialEq)]
pub enum PairStatus {
    /// Measured.
    Measured(Gap),
    /// Not measured: no distance kernel for the pair, or different
    /// dimensions; the reason.
    NotMeasured(String),
    /// The kernel failed (an iteration cap); its message.
    Failed(String),
}

/// One pair of the report.
#[derive(Clone, Debug, PartialEq)]
pub struct PairClearance {
    /// Name of the first shape (names in order).
    pub a: String,
    /// Name of the second.
    pub b: String,
    /// The measurement.
    pub status: PairStatus,
}

impl PairClearance {
    /// Some(true) when measured and clear by `clearance`, Some(false) when
    /// too close (or the kernel failed), None when not measured.
    pub fn passes(&self, clearance: f64) -> Option<bool> {
        match &self.status {
            PairStatus::Measured(g) => Some(!g.intersects && g.distance >= clearance),
            PairStatus::NotMeasured(_) => None,
            PairStatus::Failed(_) => Some(false),
        }
    }
}

/// The report of a whole scene.
#[derive(Clone, Debug, PartialEq)]
pub struct ClearanceReport {
    /// The required clearance.
    pub clearance: f64,
    /// The document's tolerance.
    pub tolerance: f64,
    /// Every unordered pair, names in order.
    pub pairs: Vec<PairClearance>,
    /// The dimension of each shape's coordinates, by pair (a, b).
    dims: Vec<usize>,
}

/// Reads a scene: a FORMAT.md document whose `queries` may be absent, and
/// its required clearance (`override_clearance`, else the document's
/// `"clearance"`, else 0).
///
/// # Errors
/// Every problem of the document, and a bad clearance
/// (`clearance: must be a finite number >= 0`).
pub fn parse(value: &Value, override_clearance: Option<f64>) -> Result<(Document, f64), InputErrors> {
    let mut value = value.clone();
    let mut problems = Vec::new();
    let mut clearance = 0.0;
    if let Some(root) = value.as_object_mut() {
        root.entry("queries").or_insert_with(|| Value::Array(Vec::new()));
        match root.get("clearance") {
            None | Some(Value::Null) => {}
            Some(v) => match v.as_f64() {
                Some(c) if c.is_finite() && c >= 0.0 => clearance = c,
                _ => {
                    problems.push(Problem { place: "clearance".into(), message: format!("must be a finite number >= 0 (got {})", got(v)) })
                }
            },
        }
    }
    if let Some(c) = override_clearance {
        if c.is_finite() && c >= 0.0 {
            clearance = c;
        } else {
            problems.push(Problem { place: "--clearance".into(), message: format!("must be a finite number >= 0 (got {c})") });
        }
    }
    match parse_value(&value) {
        Ok(doc) if problems.is_empty() => Ok((doc, clearance)),
        Ok(_) => Err(InputErrors { syntax: None, problems }),
        Err(mut e) => {
            e.problems.extend(problems);
            Err(e)
        }
    }
}

/// The number of pairs of `doc` a report measures.
pub fn pair_count(doc: &Document) -> usize {
    let n = doc.shapes.len();
    n * n.saturating_sub(1) / 2
}

/// Measures every pair of `doc`; `progress(done, total)` is called after
/// each pair.
pub fn report(doc: &Document, clearance: f64, progress: &mut dyn FnMut(usize, usize)) -> ClearanceReport {
    let opts = QueryOptions::with_tolerance(doc.tolerance);
    let names: Vec<&String> = doc.shapes.keys().collect();
    let total = pair_count(doc);
    let mut pairs = Vec::with_capacity(total);
    let mut dims = Vec::with_capacity(total);
    for i in 0..names.len() {
        for j in i + 1..names.len() {
            let (a, b) = (names[i], names[j]);
            let (da, db) = (doc.dim_of[a], doc.dim_of[b]);
            let status = if da != db {
                PairStatus::NotMeasured(format!("{a} is {da}D and {b} is {db}D"))
            } else {
                measure(&doc.shapes[a], &doc.shapes[b], &opts)
            };
            pairs.push(PairClearance { a: a.clone(), b: b.clone(), status });
            dims.push(da);
            progress(pairs.len(), total);
        }
    }
    ClearanceReport { clearance, tolerance: doc.tolerance, pairs, dims }
}

/// The distance of one pair, in whichever order has a kernel.
fn measure(a: &crate::shape::Shape, b: &crate::shape::Shape, opts: &QueryOptions) -> PairStatus {
    let supports = |x, y| std::panic::catch_unwind(|| dispatch::supports(Op::Distance, x, y)).unwrap_or(false);
    let swapped = if supports(a, b) {
        false
    } else if supports(b, a) {
        true
    } else {
        return PairStatus::NotMeasured(format!("no distance between a {} and a {}", a.type_name(), b.type_name()));
    };
    let (x, y) = if swapped { (b, a) } else { (a, b) };
    let mut stats = QueryStats::default();
    let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| dispatch::run(Op::Distance, x, y, opts, &mut stats)));
    match run {
        Ok(Ok(Answer::Distance(r))) if r.distance.is_finite() => {
            let closest = r.closest.map(|(pa, pb)| if swapped { (pb.point, pa.point) } else { (pa.point, pb.point) });
            PairStatus::Measured(Gap { distance: r.distance, intersects: r.intersects, closest })
        }
        Ok(Ok(_)) => PairStatus::Failed("internal error: the distance kernel gave no finite distance".into()),
        Ok(Err(e)) => PairStatus::Failed(e.to_string()),
        Err(_) => PairStatus::Failed("internal error: the distance kernel panicked".into()),
    }
}

impl ClearanceReport {
    /// Pairs too close (or failed).
    pub fn failures(&self) -> usize {
        self.pairs.iter().filter(|p| p.passes(self.clearance) == Some(false)).count()
    }

    /// Pairs not measured.
    pub fn not_measured(&self) -> usize {
        self.pairs.iter().filter(|p| p.passes(self.clearance).is_none()).count()
    }

    /// True when no measured pair is too close.
    pub fn passes(&self) -> bool {
        self.failures() == 0
    }

    /// The report as JSON: `{ "clearance", "tolerance", "pass", "counts":
    /// {"pairs", "measured", "failed", "not_measured"}, "pairs": [{ "a",
    /// "b", "status": "pass" | "fail" | "not_measured" | "error",
    /// "distance", "intersects", "closest": {"a": [..], "b": [..]}, "reason"
    /// }] }`, points with as many numbers as the shapes' dimension.
    pub fn to_json(&self) -> Value {
        let pairs: Vec<Value> = self
            .pairs
            .iter()
            .zip(&self.dims)
            .map(|(p, &dim)| {
                let mut m = Map::new();
                m.insert("a".into(), Value::from(p.a.as_str()));
                m.insert("b".into(), Value::from(p.b.as_str()));
                let status = match p.passes(self.clearance) {
                    Some(true) => "pass",
                    Some(false) if matches!(p.status, PairStatus::Failed(_)) => "error",
                    Some(false) => "fail",
                    None => "not_measured",
                };
                m.insert("status".into(), Value::from(status));
                match &p.status {
                    PairStatus::Measured(g) => {
                        m.insert("distance".into(), Value::from(g.distance));
                        m.insert("intersects".into(), Value::from(g.intersects));
                        if let Some((ca, cb)) = &g.closest {
                            let mut c = Map::new();
                            c.insert("a".into(), Value::from(ca[..dim].to_vec()));
                            c.insert("b".into(), Value::from(cb[..dim].to_vec()));
                            m.insert("closest".into(), Value::Object(c));
                        }
                    }
                    PairStatus::NotMeasured(r) | PairStatus::Failed(r) => {
                        m.insert("reason".into(), Value::from(r.as_str()));
                    }
                }
                Value::Object(m)
            })
            .collect();
        let mut counts = Map::new();
        counts.insert("pairs".into(), Value::from(self.pairs.len()));
        counts.insert("measured".into(), Value::from(self.pairs.len() - self.not_measured()));
        counts.insert("failed".into(), Value::from(self.failures()));
        counts.insert("not_measured".into(), Value::from(self.not_measured()));
        let mut out = Map::new();
        out.insert("version".into(), Value::from(1));
        out.insert("clearance".into(), Value::from(self.clearance));
        out.insert("tolerance".into(), Value::from(self.tolerance));
        out.insert("pass".into(), Value::from(self.passes()));
        out.insert("counts".into(), Value::Object(counts));
        out.insert("pairs".into(), Value::Array(pairs));
        Value::Object(out)
    }

    /// The report as a table for people: one line per pair, closest pairs
    /// first, then a summary line.
    pub fn to_table(&self) -> String {
        let mut order: Vec<usize> = (0..self.pairs.len()).collect();
        let key = |p: &PairClearance| match &p.status {
            PairStatus::Failed(_) => (0, 0.0),
            PairStatus::Measured(g) => (1, g.distance),
            PairStatus::NotMeasured(_) => (2, 0.0),
        };
        order.sort_by(|&i, &j| {
            let (ki, kj) = (key(&self.pairs[i]), key(&self.pairs[j]));
            ki.0.cmp(&kj.0).then(ki.1.total_cmp(&kj.1)).then(i.cmp(&j))
        });
        let wa = self.pairs.iter().map(|p| p.a.chars().count()).max().unwrap_or(1).max(1);
        let wb = self.pairs.iter().map(|p| p.b.chars().count()).max().unwrap_or(1).max(1);
        let fmt_point = |p: &Vec3, dim: usize| p[..dim].iter().map(|x| format!("{x:.6}")).collect::<Vec<_>>().join(", ");
        let mut out = format!("{:<wa$}  {:<wb$}  {:<6}  {:>14}  closest points (a; b)\n", "a", "b", "status", "distance");
        for &i in &order {
            let (p, dim) = (&self.pairs[i], self.dims[i]);
            let line = match (&p.status, p.passes(self.clearance)) {
                (PairStatus::Measured(g), Some(ok)) => {
                    let at = g.closest.as_ref().map_or(String::new(), |(a, b)| format!("({}); ({})", fmt_point(a, dim), fmt_point(b, dim)));
                    let st = if ok { "pass" } else { "FAIL" };
                    format!("{:<wa$}  {:<wb$}  {st:<6}  {:>14.9}  {at}", p.a, p.b, g.distance)
                }
                (PairStatus::Failed(r), _) => format!("{:<wa$}  {:<wb$}  {:<6}  {:>14}  {r}", p.a, p.b, "ERROR", "-"),
                (PairStatus::NotMeasured(r), _) => format!("{:<wa$}  {:<wb$}  {:<6}  {:>14}  {r}", p.a, p.b, "-", "-"),
                (PairStatus::Measured(_), None) => unreachable!("a measured pair passes or fails"),
            };
            out.push_str(line.trim_end());
            out.push('\n');
        }
        out.push_str(&format!(
            "{} pairs, {} measured, {} too close (clearance {}), {} not measured: {}\n",
            self.pairs.len(),
            self.pairs.len() - self.not_measured(),
            self.failures(),
            self.clearance,
            self.not_measured(),
            if self.passes() { "PASS" } else { "FAIL" }
        ));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene(clearance: Option<f64>) -> Value {
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let mut v = serde_json::json!({
            "version": 1,
            "shapes": {
                "arc": { "type": "bezier_curve", "points": [[1, 0, 0], [1, 1, 0], [0, 1, 0]], "weights": [1, h, 1] },
                "ball": { "type": "sphere", "center": [2, 2, 0], "radius": 0.5 },
                "p": { "type": "point", "at": [0, 0, 3] }
            }
        });
        if let Some(c) = clearance {
            v["clearance"] = Value::from(c);
        }
        v
    }

    #[test]
    fn every_pair_against_closed_forms() {
        let (doc, c) = parse(&scene(Some(0.5)), None).unwrap();
        assert_eq!(c, 0.5);
        let r = report(&doc, c, &mut |_, _| {});
        assert_eq!(r.pairs.len(), 3);
        // arc (unit quarter circle) to the ball: |(2, 2)| - 1 - 0.5.
        let arc_ball = &r.pairs[0];
        assert_eq!((arc_ball.a.as_str(), arc_ball.b.as_str()), ("arc", "ball"));
        let PairStatus::Measured(g) = &arc_ball.status else { panic!("measured") };
        assert!((g.distance - (8f64.sqrt() - 1.5)).abs() < 1e-8);
        let (ca, _) = g.closest.unwrap();
        let h = 0.5f64.sqrt();
        assert!((ca[0] - h).abs() < 1e-7 && (ca[1] - h).abs() < 1e-7);
        // arc to the point (0, 0, 3): every point of the arc is at sqrt(10).
        let PairStatus::Measured(g) = &r.pairs[1].status else { panic!("measured") };
        assert!((g.distance - 10f64.sqrt()).abs() < 1e-8);
        // ball and point: no distance kernel.
        assert_eq!(r.pairs[2].passes(c), None);
        assert!(r.passes(), "{}", r.to_table());
        // A clearance larger than the arc-ball gap fails that pair.
        let r = report(&doc, 2.0, &mut |_, _| {});
        assert_eq!(r.failures(), 1);
        assert_eq!(r.to_json()["pairs"][0]["status"], "fail");
        assert!(r.to_table().contains("FAIL"));
    }

    #[test]
    fn bad_clearance_is_named() {
        let e = parse(&scene(Some(-1.0)), None).unwrap_err();
        assert_eq!(e.lines(), ["clearance: must be a finite number >= 0 (got -1.0)"]);
    }
}
