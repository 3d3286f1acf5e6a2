//! The checks the fuzz targets run, kept apart so that they can also be run
//! on a corpus from a plain test or a debugger.

use bezclip::document;
use serde_json::Value;

/// Feeds `data` (as UTF-8 text; invalid bytes are replaced) to
/// [`document::parse`] and, when it parses, to [`document::run`].
///
/// # Panics
/// On any defect: a panic inside, a problem line that names no place or
/// spans lines, an output that is not FORMAT.md-shaped, a null or
/// non-finite number in the output, or a result whose error says the kernel
/// produced an invalid number or panicked.
pub fn check_document_bytes(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    match document::parse(&text) {
        Err(e) => {
            let lines = e.lines();
            assert!(!lines.is_empty(), "a refusal gives at least one line");
            for l in &lines {
                assert!(!l.chars().any(|c| c.is_control() || c == '\u{2028}' || c == '\u{2029}'), "one line per problem: {l:?}");
                let (place, message) = l.split_once(": ").unwrap_or_else(|| panic!("no place in {l:?}"));
                assert!(!place.is_empty() && !message.is_empty(), "{l:?}");
            }
        }
        Ok(doc) => {
            assert!(doc.tolerance.is_finite() && doc.tolerance > 0.0, "tolerance {}", doc.tolerance);
            let out = document::run(&doc);
            check_output(&out, doc.queries.len());
            // The text form parses back to the same value (serde_json's
            // default float reader may be one ulp off: compare numbers
            // relatively).
            let back: Value = serde_json::from_str(&out.to_string()).expect("output text is JSON");
            assert!(same(&back, &out), "output text does not read back: {out}");
        }
    }
}

/// The output is `{version: 1, results: [...]}` with one result per query,
/// each with id, op, stats, and no null or non-finite number anywhere.
pub fn check_output(out: &Value, n_queries: usize) {
    assert_eq!(out["version"], 1);
    let results = out["results"].as_array().expect("results is an array");
    assert_eq!(results.len(), n_queries);
    for r in results {
        assert!(r["id"].is_string(), "{r}");
        assert!(r["op"].is_string(), "{r}");
        assert!(r["stats"]["subdivisions"].is_u64() && r["stats"]["clips"].is_u64() && r["stats"]["micros"].is_number(), "{r}");
        if let Some(e) = r.get("error") {
            let e = e.as_str().expect("error is a string");
            assert!(!e.starts_with("internal error"), "kernel defect: {e} in {r}");
        }
    }
    all_finite(out);
}

/// Equal values, numbers within a few ulps.
fn same(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap_or(f64::NAN), y.as_f64().unwrap_or(f64::NAN));
            x == y || (x - y).abs() <= 4.0 * f64::EPSILON * x.abs().max(y.abs())
        }
        (Value::Array(x), Value::Array(y)) => x.len() == y.len() && x.iter().zip(y).all(|(x, y)| same(x, y)),
        (Value::Object(x), Value::Object(y)) => x.len() == y.len() && x.iter().all(|(k, v)| y.get(k).is_some_and(|w| same(v, w))),
        _ => a == b,
    }
}

fn all_finite(v: &Value) {
    match v {
        Value::Null => panic!("null in the output"),
        Value::Number(n) => assert!(n.as_f64().is_some_and(f64::is_finite), "non-finite number {n}"),
        Value::Array(a) => a.iter().for_each(all_finite),
        Value::Object(o) => o.values().for_each(all_finite),
        Value::Bool(_) | Value::String(_) => {}
    }
}
