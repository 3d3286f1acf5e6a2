//! The browser's door to bezclip: FORMAT.md documents in (JSON text), FORMAT.md
//! output or typed arrays out. No algorithm lives here; every number comes
//! from the `bezclip` core ([`bezclip::document`] for queries, the shapes'
//! own `eval` / `field` for drawing, [`bezclip::clip::trace`] for figure 1,
//! [`bezclip::document::bounce`] for figure 9, [`bezclip::render`] for the
//! ray-traced pictures of figure 8).
//!
//! Bad input is refused with one line per problem (FORMAT.md, Bad input),
//! joined by newlines, as the error (a JS `Error` in the browser).

use bezclip::clip::trace::{trace_curve_sphere, TraceAction};
use bezclip::document::bounce::{bounces_json, parse_bounce, simulate_scene};
use bezclip::document::{self, Document};
use bezclip::shape::Shape;
use serde_json::{json, Value};
use wasm_bindgen::prelude::*;

/// Most points one sampling call returns (per direction for surfaces).
pub const MAX_SAMPLES: usize = 4096;

/// Most cells per side of a 3D field grid (129³ samples).
pub const MAX_GRID: usize = 128;

/// Most steps a figure-1 replay records per piece.
pub const MAX_TRACE_STEPS: usize = 2000;

/// An error for JS: the problem lines, one per line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Refused(pub String);

impl From<Refused> for JsValue {
    fn from(r: Refused) -> JsValue {
        JsError::new(&r.0).into()
    }
}

fn parse(doc: &str) -> Result<Document, Refused> {
    document::parse(doc).map_err(|e| Refused(e.lines().join("\n")))
}

fn shape<'a>(doc: &'a Document, name: &str) -> Result<&'a Shape, Refused> {
    doc.shapes.get(name).ok_or_else(|| Refused(format!("no shape named {name:?}")))
}

/// The version of the core.
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

/// Checks a document: the problem lines (empty when it is good).
#[wasm_bindgen]
pub fn check(doc: &str) -> Vec<String> {
    match document::parse(doc) {
        Ok(_) => Vec::new(),
        Err(e) => e.lines(),
    }
}

/// Runs every query: FORMAT.md's output `{ "version": 1, "results": [...] }`
/// as JSON text, exactly what `bezclip query` prints (compact).
#[wasm_bindgen]
pub fn run(doc: &str) -> Result<String, Refused> {
    run_repeat(doc, 1)
}

/// [`run`] with each query run `repeat` times, `stats.micros` the median
/// (as `bezclip query --repeat`).
#[wasm_bindgen]
pub fn run_repeat(doc: &str, repeat: usize) -> Result<String, Refused> {
    let d = parse(doc)?;
    Ok(document::run_timed(&d, repeat).to_string())
}

/// Points of curve `name` at n + 1 evenly spaced parameters over its domain,
/// flat `[x0, y0, z0, x1, ...]` (z = 0 in 2D).
#[wasm_bindgen]
pub fn sample_curve(doc: &str, name: &str, n: usize) -> Result<Vec<f64>, Refused> {
    let d = parse(doc)?;
    let Shape::Curve(c) = shape(&d, name)? else {
        return Err(Refused(format!("shape {name:?} is not a curve")));
    };
    let n = n.clamp(1, MAX_SAMPLES);
    let (t0, t1) = c.domain();
    Ok((0..=n).flat_map(|i| c.eval(t0 + (t1 - t0) * i as f64 / n as f64)).collect())
}

/// Points of curve `name` at n + 1 evenly spaced parameters over \[t0, t1\]
/// (clamped to its domain): for drawing an inside interval.
#[wasm_bindgen]
pub fn sample_curve_between(doc: &str, name: &str, t0: f64, t1: f64, n: usize) -> Result<Vec<f64>, Refused> {
    let d = parse(doc)?;
    let Shape::Curve(c) = shape(&d, name)? else {
        return Err(Refused(format!("shape {name:?} is not a curve")));
    };
    if !(t0.is_finite() && t1.is_finite()) {
        return Err(Refused(format!("interval [{t0}, {t1}] is not finite")));
    }
    let n = n.clamp(1, MAX_SAMPLES);
    let (d0, d1) = c.domain();
    let (a, b) = (t0.clamp(d0, d1), t1.clamp(d0, d1));
    Ok((0..=n).flat_map(|i| c.eval(a + (b - a) * i as f64 / n as f64)).collect())
}

/// Points of surface `name`: for each patch in order, an (n + 1) × (n + 1)
/// grid in (u, v) (u outer), flat xyz. The patch count is len / (3 (n+1)²).
#[wasm_bindgen]
pub fn sample_surface(doc: &str, name: &str, n: usize) -> Result<Vec<f64>, Refused> {
    let d = parse(doc)?;
    let Shape::Surface(s) = shape(&d, name)? else {
        return Err(Refused(format!("shape {name:?} is not a surface")));
    };
    let n = n.clamp(1, 256);
    let mut out = Vec::with_capacity(s.patches.len() * 3 * (n + 1) * (n + 1));
    for p in &s.patches {
        for i in 0..=n {
            for j in 0..=n {
                out.extend(p.bezier.eval(i as f64 / n as f64, j as f64 / n as f64));
            }
        }
    }
    Ok(out)
}

/// The metaball field F of shape `name` on an nx × ny grid of the rectangle
/// \[x0, x1\] × \[y0, y1\] (z = 0), row by row from y0: for drawing the solid
/// F >= threshold.
#[wasm_bindgen]
#[allow(clippy::too_many_arguments)]
pub fn sample_field(doc: &str, name: &str, x0: f64, y0: f64, x1: f64, y1: f64, nx: usize, ny: usize) -> Result<Vec<f64>, Refused> {
    let d = parse(doc)?;
    let Shape::Metaballs(m) = shape(&d, name)? else {
        return Err(Refused(format!("shape {name:?} is not metaballs")));
    };
    let (nx, ny) = (nx.clamp(1, MAX_SAMPLES), ny.clamp(1, MAX_SAMPLES));
    let mut out = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        let y = y0 + (y1 - y0) * (j as f64 + 0.5) / ny as f64;
        for i in 0..nx {
            let x = x0 + (x1 - x0) * (i as f64 + 0.5) / nx as f64;
            out.push(m.field(&[x, y, 0.0]));
        }
    }
    Ok(out)
}

/// The metaball field F of shape `name` at the nodes of an (n + 1)³ grid
/// spanning the box \[lo, hi\] (3D), x fastest, then y, then z: for a
/// marching-cubes picture of the solid F >= threshold.
#[wasm_bindgen]
pub fn sample_field_grid(doc: &str, name: &str, lo: Vec<f64>, hi: Vec<f64>, n: usize) -> Result<Vec<f64>, Refused> {
    let d = parse(doc)?;
    let Shape::Metaballs(m) = shape(&d, name)? else {
        return Err(Refused(format!("shape {name:?} is not metaballs")));
    };
    if lo.len() != 3 || hi.len() != 3 || lo.iter().chain(&hi).any(|x| !x.is_finite()) {
        return Err(Refused("the grid box must be two finite 3D points".into()));
    }
    let n = n.clamp(1, MAX_GRID);
    let at = |k: usize, i: usize| lo[k] + (hi[k] - lo[k]) * i as f64 / n as f64;
    let mut out = Vec::with_capacity((n + 1).pow(3));
    for kz in 0..=n {
        for ky in 0..=n {
            for kx in 0..=n {
                out.push(m.field(&[at(0, kx), at(1, ky), at(2, kz)]));
            }
        }
    }
    Ok(out)
}

/// Figure 9: a bounce scene (a FORMAT.md document with a `bounce` object)
/// simulated, as JSON text: exactly what `bezclip bounce` prints (compact).
#[wasm_bindgen]
pub fn bounce(doc: &str) -> Result<String, Refused> {
    let scene = parse_bounce(doc).map_err(|e| Refused(e.lines().join("\n")))?;
    let b = simulate_scene(&scene).map_err(|e| Refused(format!("bounce failed: {e}")))?;
    Ok(bounces_json(&scene, &b).to_string())
}

/// A scene (a FORMAT.md document with a `camera`) ray traced by the core on
/// one thread, as `bezclip render` draws it: RGB bytes, row by row from the
/// top (width · height · 3, the camera's size).
#[wasm_bindgen]
pub fn render(doc: &str) -> Result<Vec<u8>, Refused> {
    let scene = bezclip::render::parse_scene(doc).map_err(|e| Refused(e.lines().join("\n")))?;
    Ok(bezclip::render::render(&scene, 1).0.rgb)
}

thread_local! {
    /// The module's renderer: each shape's hits kept between pictures.
    static RENDERER: std::cell::RefCell<bezclip::render::Renderer> = std::cell::RefCell::new(bezclip::render::Renderer::new());
}

/// The rows `part` of `parts` of [`render`]'s picture (bands of
/// [`render_band_rows`] rows, `part` modulo `parts`; the other rows black),
/// for several workers sharing one picture. The module keeps each shape's
/// hits ([`bezclip::render::Renderer`]): the next call casts rays only
/// against the shapes that changed (all of them after a change of camera,
/// size, tolerance or share).
#[wasm_bindgen]
pub fn render_share(doc: &str, part: usize, parts: usize) -> Result<Vec<u8>, Refused> {
    if parts == 0 || part >= parts {
        return Err(Refused(format!("render_share: part must be below parts, and parts at least 1 (got part {part} of {parts})")));
    }
    let scene = bezclip::render::parse_scene(doc).map_err(|e| Refused(e.lines().join("\n")))?;
    let share = bezclip::render::RowShare { part, parts };
    Ok(RENDERER.with(|r| r.borrow_mut().render_share(&scene, share).0.rgb))
}

/// How many rows make one band of [`render_share`].
#[wasm_bindgen]
pub fn render_band_rows() -> usize {
    bezclip::render::BAND
}

/// Figure 1: the replay of Bézier clipping of e(t) = |P(t) - c|² - R² for
/// curve `curve` and sphere `sphere`, at the document's tolerance.
///
/// JSON `{ "tolerance", "pieces": [ { "t0", "t1", "samples": [[s, N_e(s)], ...],
/// "steps": [ { "t0", "t1", "coeffs", "action": "clip" | "split" | "discard" |
/// "root", "to": [a, b] | "at": s | "t": s, "root": index into roots } ], "roots": [s...], "truncated" } ] }`
/// with s the piece's own parameter and N_e = W²·e the numerator that is clipped.
#[wasm_bindgen]
pub fn clip_trace(doc: &str, curve: &str, sphere: &str, samples: usize) -> Result<String, Refused> {
    let d = parse(doc)?;
    let Shape::Curve(c) = shape(&d, curve)? else {
        return Err(Refused(format!("shape {curve:?} is not a curve")));
    };
    let Shape::Sphere(s) = shape(&d, sphere)? else {
        return Err(Refused(format!("shape {sphere:?} is not a sphere")));
    };
    let samples = samples.clamp(2, MAX_SAMPLES);
    let traces = trace_curve_sphere(c, s, d.tolerance, MAX_TRACE_STEPS);
    let pieces: Vec<Value> = traces
        .iter()
        .zip(&c.pieces)
        .map(|(tr, piece)| {
            let ne = bezclip::query::touches::touches_curve_sphere::sphere_test_numerator(&piece.bezier, s);
            let pts: Vec<Value> = (0..=samples)
                .map(|i| {
                    let x = i as f64 / samples as f64;
                    json!([x, ne.eval(x)])
                })
                .collect();
            let steps: Vec<Value> = tr
                .steps
                .iter()
                .map(|st| {
                    let mut m = json!({ "t0": st.t0, "t1": st.t1, "coeffs": st.coeffs });
                    let (k, v) = match st.action {
                        TraceAction::Discard => ("discard", Value::Null),
                        TraceAction::Clip { t0, t1 } => ("clip", json!([t0, t1])),
                        TraceAction::Split { at } => ("split", json!(at)),
                        TraceAction::Root { t } => ("root", json!(t)),
                    };
                    m["action"] = json!(k);
                    match k {
                        "clip" => m["to"] = v,
                        "split" => m["at"] = v,
                        "root" => {
                            m["t"] = v;
                            m["root"] = json!(st.root_index);
                        }
                        _ => {}
                    }
                    m
                })
                .collect();
            json!({ "t0": piece.t0, "t1": piece.t1, "samples": pts, "steps": steps, "roots": tr.roots, "truncated": tr.truncated })
        })
        .collect();
    Ok(json!({ "tolerance": d.tolerance, "pieces": pieces }).to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOC: &str = r#"{ "version": 1,
      "shapes": { "c": { "type": "bezier_curve", "points": [[-2, 0], [0, 3], [2, 0]], "weights": [1, 2, 1] },
                  "s": { "type": "sphere", "center": [0, 1], "radius": 1.5 } },
      "queries": [ { "id": "q", "op": "intersect", "a": "c", "b": "s" } ] }"#;

    #[test]
    fn run_is_the_document_runner() {
        let mine: Value = serde_json::from_str(&run(DOC).unwrap()).unwrap();
        let core: Value = serde_json::from_str(&document::run_text(DOC).unwrap()).unwrap();
        // Everything but the wall time agrees.
        let strip = |mut v: Value| {
            v["results"][0]["stats"]["micros"] = json!(0);
            v
        };
        assert_eq!(strip(mine), strip(core));
    }

    #[test]
    fn bad_input_names_the_place() {
        let bad = DOC.replace("\"radius\": 1.5", "\"radius\": -1");
        let lines = check(&bad);
        assert_eq!(lines.len(), 1);
        assert!(lines[0].starts_with("shapes.s.radius"), "{lines:?}");
        assert!(matches!(run(&bad), Err(Refused(m)) if m.starts_with("shapes.s.radius")));
    }

    #[test]
    fn samples_lie_on_the_curve() {
        // The conic with weights 1, 2, 1: P(1/2) = (0, 2·2·3/4 / (1/4 + 1 + 1/4)) = (0, 2).
        let pts = sample_curve(DOC, "c", 2).unwrap();
        assert_eq!(pts.len(), 9);
        assert!((pts[3]).abs() < 1e-15 && (pts[4] - 2.0).abs() < 1e-12, "{pts:?}");
        assert!(sample_curve(DOC, "s", 4).is_err());
    }

    #[test]
    fn field_samples_are_the_format_field() {
        let doc = r#"{ "version": 1, "shapes": {
            "m": { "type": "metaballs", "balls": [ { "center": [0, 0], "radius": 2, "strength": 1.5 } ] },
            "p": { "type": "point", "at": [0, 0] } }, "queries": [] }"#;
        // FORMAT.md: q · Σ d_k B_k³(s), s = r²/R², d = (1, 5/27, 0, 0): q·((1-s)³ + 3·(5/27)·s·(1-s)²).
        let f = |x: f64, y: f64| {
            let s: f64 = (x * x + y * y) / 4.0;
            if s > 1.0 {
                0.0
            } else {
                1.5 * ((1.0 - s).powi(3) + 3.0 * (5.0 / 27.0) * s * (1.0 - s).powi(2))
            }
        };
        let v = sample_field(doc, "m", -3.0, -1.0, 3.0, 1.0, 6, 2).unwrap();
        assert_eq!(v.len(), 12);
        for j in 0..2 {
            for i in 0..6 {
                let (x, y) = (-3.0 + (i as f64 + 0.5), -1.0 + (j as f64 + 0.5));
                assert!((v[j * 6 + i] - f(x, y)).abs() < 1e-14, "({x}, {y}): {} vs {}", v[j * 6 + i], f(x, y));
            }
        }
        assert!(sample_field(doc, "p", 0.0, 0.0, 1.0, 1.0, 2, 2).is_err());
    }

    #[test]
    fn surface_samples_start_at_the_corners() {
        let doc = r#"{ "version": 1, "shapes": { "s": { "type": "bezier_surface",
            "points": [ [[0, 0, 0], [0, 1, 1]], [[1, 0, 2], [1, 1, 3]] ], "weights": [[1, 2], [3, 1]] } }, "queries": [] }"#;
        let v = sample_surface(doc, "s", 4).unwrap();
        assert_eq!(v.len(), 3 * 25);
        // Corners (u, v) = (0, 0), (0, 1), (1, 0), (1, 1) are control points, whatever the weights.
        let at = |k: usize| [v[3 * k], v[3 * k + 1], v[3 * k + 2]];
        assert_eq!(at(0), [0.0, 0.0, 0.0]);
        assert_eq!(at(4), [0.0, 1.0, 1.0]);
        assert_eq!(at(20), [1.0, 0.0, 2.0]);
        assert_eq!(at(24), [1.0, 1.0, 3.0]);
    }

    #[test]
    fn trace_roots_are_the_crossings() {
        let t: Value = serde_json::from_str(&clip_trace(DOC, "c", "s", 8).unwrap()).unwrap();
        let roots = t["pieces"][0]["roots"].as_array().unwrap();
        assert_eq!(roots.len(), 2, "{roots:?} {}", t["tolerance"]);
        // Independent: the curve meets the circle where |P(t) - (0, 1)| = 1.5, found by bisection on samples.
        let d = parse(DOC).unwrap();
        let Shape::Curve(c) = &d.shapes["c"] else { panic!() };
        let f = |t: f64| bezclip::math::dist(&c.eval(t), &[0.0, 1.0, 0.0]) - 1.5;
        let mut expect = Vec::new();
        let n = 1000;
        for i in 0..n {
            let (mut a, mut b) = (i as f64 / n as f64, (i + 1) as f64 / n as f64);
            if f(a) * f(b) < 0.0 {
                for _ in 0..60 {
                    let m = 0.5 * (a + b);
                    if f(a) * f(m) <= 0.0 {
                        b = m
                    } else {
                        a = m
                    }
                }
                expect.push(0.5 * (a + b));
            }
        }
        assert_eq!(expect.len(), 2);
        for (r, e) in roots.iter().zip(&expect) {
            assert!((r.as_f64().unwrap() - e).abs() < 1e-6, "{r} vs {e}");
        }
        let steps = t["pieces"][0]["steps"].as_array().unwrap();
        assert!(steps.iter().any(|s| s["action"] == "clip"));
    }

    #[test]
    fn field_grid_is_the_field_at_the_nodes() {
        let doc = r#"{ "version": 1, "shapes": {
            "m": { "type": "metaballs", "balls": [ { "center": [0, 0, 0], "radius": 2 } ] } }, "queries": [] }"#;
        let v = sample_field_grid(doc, "m", vec![-1.0, -1.0, -1.0], vec![1.0, 1.0, 1.0], 2).unwrap();
        assert_eq!(v.len(), 27);
        // Node (1, 1, 1) is the center: F = q · d_0 = 1; node (2, 1, 1) is (1, 0, 0), s = 1/4.
        assert!((v[13] - 1.0).abs() < 1e-15);
        let s: f64 = 0.25;
        let f = (1.0 - s).powi(3) + 3.0 * (5.0 / 27.0) * s * (1.0 - s).powi(2);
        assert!((v[14] - f).abs() < 1e-15, "{} vs {f}", v[14]);
        assert!(sample_field_grid(doc, "m", vec![0.0], vec![1.0, 1.0, 1.0], 2).is_err());
    }

    #[test]
    fn bounce_is_the_scene_runner() {
        let doc = r#"{ "version": 1, "shapes": { "floor": { "type": "plane", "origin": [0, 0, 0], "normal": [0, 0, 1] } },
          "bounce": { "radius": 0.1, "from": [0, 0, 1], "velocity": [1, 0, 0], "bounces": 2, "obstacles": ["floor"] } }"#;
        let mine: Value = serde_json::from_str(&bounce(doc).unwrap()).unwrap();
        let scene = parse_bounce(doc).unwrap();
        assert_eq!(mine, bounces_json(&scene, &simulate_scene(&scene).unwrap()));
        // Dropped from height 1 to a ball of radius 0.1: first contact at sqrt(2 · 0.9 / g).
        let t = mine["contacts"][0]["time"].as_f64().unwrap();
        assert!((t - (2.0 * 0.9 / 9.81f64).sqrt()).abs() < 1e-9, "{t}");
        assert!(bounce(&doc.replace("\"radius\": 0.1", "\"radius\": -1")).unwrap_err().0.starts_with("bounce.radius"));
    }

    #[test]
    fn render_is_the_core_picture() {
        let doc = r#"{ "version": 1, "shapes": { "b": { "type": "sphere", "center": [0, 0, 0], "radius": 1 } }, "queries": [],
          "camera": { "eye": [0, -5, 0], "look_at": [0, 0, 0], "width": 9, "height": 7 } }"#;
        let rgb = render(doc).unwrap();
        assert_eq!(rgb.len(), 9 * 7 * 3);
        let scene = bezclip::render::parse_scene(doc).unwrap();
        assert_eq!(rgb, bezclip::render::render(&scene, 2).0.rgb);
        // The ball is in the middle, the corner is background.
        assert_ne!(rgb[3 * (3 * 9 + 4)..3 * (3 * 9 + 4) + 3], bezclip::render::BACKGROUND);
        assert_eq!(rgb[..3], bezclip::render::BACKGROUND);
        // Two shares put together by bands are the picture.
        let band = render_band_rows();
        let (a, b) = (render_share(doc, 0, 2).unwrap(), render_share(doc, 1, 2).unwrap());
        let joined: Vec<u8> =
            (0..7).flat_map(|j| if (j / band) % 2 == 0 { &a[27 * j..27 * (j + 1)] } else { &b[27 * j..27 * (j + 1)] }.to_vec()).collect();
        assert_eq!(joined, rgb);
        assert!(render_share(doc, 2, 2).unwrap_err().0.contains("part must be below parts"));
    }
}
