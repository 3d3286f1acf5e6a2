//! The FORMAT.md reader and writer: every validation rule names its place,
//! the default tolerance, the shape of the output, and no panics on junk.

use bezclip::document::{self, default_tolerance, parse, parse_value, run, run_text, Document, QuerySpec, MAX_DEGREE};
use bezclip::query::dispatch::Op;
use bezclip::shape::Shape;
use serde_json::{json, Value};

/// The problem lines of a document that must be refused.
fn problems(doc: &Value) -> Vec<String> {
    match parse_value(doc) {
        Ok(_) => panic!("expected the document to be refused: {doc}"),
        Err(e) => {
            assert!(e.syntax.is_none());
            e.lines()
        }
    }
}

/// Asserts exactly one problem, at exactly `place` (the line is
/// `place: message`).
#[track_caller]
fn assert_one(doc: &Value, place: &str) -> String {
    let lines = problems(doc);
    assert_eq!(lines.len(), 1, "expected one problem at {place}, got {lines:#?}");
    let prefix = format!("{place}: ");
    assert!(lines[0].starts_with(&prefix), "expected a problem at {place}, got {:?}", lines[0]);
    lines[0].clone()
}

/// A document of one shape named "s" and no queries.
fn with_shape(shape: Value) -> Value {
    json!({ "version": 1, "shapes": { "s": shape }, "queries": [] })
}

/// Asserts that the lone shape "s" is refused at `shapes.s<suffix>`.
#[track_caller]
fn bad_shape(shape: Value, suffix: &str) -> String {
    assert_one(&with_shape(shape), &format!("shapes.s{suffix}"))
}

/// Parses a document that must be accepted.
#[track_caller]
fn good(doc: &Value) -> Document {
    match parse_value(doc) {
        Ok(d) => d,
        Err(e) => panic!("expected the document to be accepted, got {:#?}", e.lines()),
    }
}

fn quad2d() -> Value {
    json!({ "type": "bezier_curve", "points": [[0, 0], [1, 2], [2, 0]] })
}

fn quad3d() -> Value {
    json!({ "type": "bezier_curve", "points": [[0, 0, 0], [1, 2, 0], [2, 0, 1]] })
}

// ---------------------------------------------------------------- document

#[test]
fn format_md_examples_word_for_word() {
    let doc = json!({
        "version": 1,
        "shapes": {
            "c1": { "type": "bezier_curve", "points": [[0, 0], [1, 1], [2, 0]], "weights": [1, 1, -1] },
            "p": { "type": "point", "at": [0, 0] }
        },
        "queries": [
            { "id": "q0", "op": "distance", "a": "c1", "b": "p" },
            { "id": "q1", "op": "distance", "a": "c1", "b": "p" },
            { "id": "q2", "op": "distance", "a": "c1", "b": "p" },
            { "id": "q3", "op": "distance", "a": "c1", "b": "s9" }
        ]
    });
    assert_eq!(problems(&doc), ["shapes.c1.weights[2]: weight must be finite and > 0 (got -1)", "queries[3].b: no shape named \"s9\""]);
}

#[test]
fn the_document_must_be_an_object() {
    assert_one(&json!([1, 2]), "document");
    assert_one(&json!("x"), "document");
}

#[test]
fn version_must_be_1() {
    assert_one(&json!({ "shapes": {}, "queries": [] }), "version");
    assert_one(&json!({ "version": 2, "shapes": {}, "queries": [] }), "version");
    assert_one(&json!({ "version": "1", "shapes": {}, "queries": [] }), "version");
    good(&json!({ "version": 1.0, "shapes": {}, "queries": [] }));
}

#[test]
fn shapes_and_queries_are_required_with_their_types() {
    assert_one(&json!({ "version": 1, "queries": [] }), "shapes");
    assert_one(&json!({ "version": 1, "shapes": {} }), "queries");
    assert_one(&json!({ "version": 1, "shapes": [], "queries": [] }), "shapes");
    assert_one(&json!({ "version": 1, "shapes": {}, "queries": {} }), "queries");
}

#[test]
fn tolerance_must_be_finite_and_positive() {
    for bad in [json!(0), json!(-1e-9), json!("1e-9"), json!([1]), json!(1e200)] {
        assert_one(&json!({ "version": 1, "tolerance": bad, "shapes": {}, "queries": [] }), "tolerance");
    }
    let d = good(&json!({ "version": 1, "tolerance": 1e-6, "shapes": { "s": quad2d() }, "queries": [] }));
    assert_eq!(d.tolerance, 1e-6);
}

#[test]
fn unknown_fields_are_ignored() {
    let d = good(&json!({
        "version": 1, "comment": "hello",
        "shapes": { "s": { "type": "point", "at": [1, 2], "color": "red" } },
        "queries": []
    }));
    assert_eq!(d.shapes.len(), 1);
}

#[test]
fn every_problem_is_collected_in_one_pass() {
    let doc = json!({
        "version": 3,
        "tolerance": -1,
        "shapes": {
            "a": { "type": "sphere", "center": [0, 0, 0], "radius": 0 },
            "b": { "type": "blob" },
            "c": { "type": "line", "origin": [0, 0], "direction": [0, 0] }
        },
        "queries": [ { "id": 7, "op": "nearest", "a": "zz", "b": "a" } ]
    });
    let lines = problems(&doc);
    let places: Vec<&str> = lines.iter().map(|l| l.split(": ").next().unwrap()).collect();
    assert_eq!(
        places,
        [
            "version",
            "tolerance",
            "shapes.a.radius",
            "shapes.b.type",
            "shapes.c.direction",
            "queries[0].id",
            "queries[0].op",
            "queries[0].a"
        ],
        "{lines:#?}"
    );
}

#[test]
fn syntax_errors_name_line_and_column() {
    let e = parse("{\n  \"version\": 1,\n  oops\n}").unwrap_err();
    let s = e.syntax.as_ref().expect("a syntax error");
    assert_eq!(s.line, 3);
    assert!(e.problems.is_empty());
    let lines = e.lines_for("doc.json");
    assert_eq!(lines.len(), 1);
    assert!(lines[0].starts_with("doc.json:3:"), "{lines:?}");
    assert!(lines[0].contains("invalid JSON"), "{lines:?}");
    assert!(run_text("").unwrap_err()[0].starts_with("<input>:1:"));
}

#[test]
fn odd_shape_names_stay_on_one_line() {
    let doc =
        json!({ "version": 1, "shapes": { "a\nb": { "type": "cube" }, "c\u{2028}": 1, "": 2, "x\"y": 3, "my curve": 4 }, "queries": [] });
    let lines = problems(&doc);
    let places: Vec<&str> = lines.iter().map(|l| l.split(": ").next().unwrap()).collect();
    assert_eq!(
        places,
        ["shapes[\"\"]", "shapes[\"a\\nb\"].type", "shapes[\"c\\u2028\"]", "shapes.my curve", "shapes[\"x\\\"y\"]"],
        "{lines:#?}"
    );
    for l in &lines {
        assert!(!l.chars().any(|c| c.is_control() || c == '\u{2028}'), "{l:?}");
    }
    let line = assert_one(
        &json!({ "version": 1, "shapes": { "x\u{2029}": { "type": "point", "at": [0, 0] } }, "queries": [{ "id": "q", "op": "distance", "a": "x\u{2029}", "b": "x\u{2029}" }] }),
        "queries[0].op",
    );
    assert!(!line.contains('\u{2029}'), "{line:?}");
}

#[test]
fn a_byte_order_mark_is_skipped() {
    assert!(parse("\u{feff}{\"version\": 1, \"shapes\": {}, \"queries\": []}").is_ok());
}

// ---------------------------------------------------------------- shapes

#[test]
fn shape_type_is_checked() {
    bad_shape(json!([1, 2]), "");
    bad_shape(json!({ "at": [0, 0] }), ".type");
    bad_shape(json!({ "type": 3 }), ".type");
    let line = bad_shape(json!({ "type": "cube" }), ".type");
    assert!(line.contains("\"cube\""), "{line}");
}

#[test]
fn point_fields() {
    bad_shape(json!({ "type": "point" }), ".at");
    bad_shape(json!({ "type": "point", "at": null }), ".at");
    bad_shape(json!({ "type": "point", "at": [1] }), ".at");
    bad_shape(json!({ "type": "point", "at": [1, 2, 3, 4] }), ".at");
    bad_shape(json!({ "type": "point", "at": "origin" }), ".at");
    bad_shape(json!({ "type": "point", "at": [1, "2"] }), ".at[1]");
    bad_shape(json!({ "type": "point", "at": [1, 1e200] }), ".at[1]");
    bad_shape(json!({ "type": "point", "at": [[1], 2] }), ".at[0]");
}

#[test]
fn lines_and_rays_need_a_nonzero_direction_of_their_dimension() {
    for ty in ["line", "ray"] {
        bad_shape(json!({ "type": ty, "origin": [0, 0], "direction": [0, 0] }), ".direction");
        bad_shape(json!({ "type": ty, "origin": [0, 0], "direction": [1e-320, 0] }), ".direction");
        bad_shape(json!({ "type": ty, "origin": [0, 0], "direction": [1, 0, 0] }), ".direction");
        bad_shape(json!({ "type": ty, "origin": [0, 0] }), ".direction");
        bad_shape(json!({ "type": ty, "direction": [0, 1] }), ".origin");
        good(&with_shape(json!({ "type": ty, "origin": [0, 0], "direction": [0, 3] })));
    }
}

#[test]
fn segments_need_two_different_ends() {
    bad_shape(json!({ "type": "segment", "from": [1, 2], "to": [1, 2] }), ".to");
    bad_shape(json!({ "type": "segment", "from": [1, 2], "to": [1, 2, 3] }), ".to");
    bad_shape(json!({ "type": "segment", "from": [1, 2] }), ".to");
    good(&with_shape(json!({ "type": "segment", "from": [1, 2], "to": [3, 4] })));
}

#[test]
fn planes_are_3d_with_a_nonzero_normal() {
    bad_shape(json!({ "type": "plane", "origin": [0, 0], "normal": [0, 1] }), ".origin");
    bad_shape(json!({ "type": "plane", "origin": [0, 0, 0], "normal": [0, 0, 0] }), ".normal");
    bad_shape(json!({ "type": "plane", "origin": [0, 0, 0] }), ".normal");
    good(&with_shape(json!({ "type": "plane", "origin": [0, 0, 0], "normal": [0, 0, 2] })));
}

#[test]
fn bezier_curve_points() {
    bad_shape(json!({ "type": "bezier_curve" }), ".points");
    bad_shape(json!({ "type": "bezier_curve", "points": {} }), ".points");
    bad_shape(json!({ "type": "bezier_curve", "points": [] }), ".points");
    bad_shape(json!({ "type": "bezier_curve", "points": [[0, 0]] }), ".points");
    bad_shape(json!({ "type": "bezier_curve", "points": [[0, 0], [1, 1, 1]] }), ".points[1]");
    bad_shape(json!({ "type": "bezier_curve", "points": [[0, 0], [1, true]] }), ".points[1][1]");
    bad_shape(json!({ "type": "bezier_curve", "points": [[0, 0], [1]] }), ".points[1]");
    bad_shape(json!({ "type": "bezier_curve", "points": [[0, 0, 0, 0], [1, 1, 1]] }), ".points[0]");
    let too_many: Vec<Value> = (0..MAX_DEGREE + 2).map(|i| json!([i, 0])).collect();
    bad_shape(json!({ "type": "bezier_curve", "points": too_many }), ".points");
    let most: Vec<Value> = (0..MAX_DEGREE + 1).map(|i| json!([i, 0])).collect();
    good(&with_shape(json!({ "type": "bezier_curve", "points": most })));
}

#[test]
fn bezier_curve_weights() {
    let line = bad_shape(json!({ "type": "bezier_curve", "points": [[0, 0], [1, 1], [2, 0]], "weights": [1, 1, -1] }), ".weights[2]");
    assert_eq!(line, "shapes.s.weights[2]: weight must be finite and > 0 (got -1)");
    bad_shape(json!({ "type": "bezier_curve", "points": [[0, 0], [1, 1], [2, 0]], "weights": [1, 0, 1] }), ".weights[1]");
    bad_shape(json!({ "type": "bezier_curve", "points": [[0, 0], [1, 1], [2, 0]], "weights": [1, "2", 1] }), ".weights[1]");
    bad_shape(json!({ "type": "bezier_curve", "points": [[0, 0], [1, 1], [2, 0]], "weights": [1, 1] }), ".weights");
    bad_shape(json!({ "type": "bezier_curve", "points": [[0, 0], [1, 1], [2, 0]], "weights": 1 }), ".weights");
    good(&with_shape(json!({ "type": "bezier_curve", "points": [[0, 0], [1, 1], [2, 0]], "weights": null })));
    // Bad points and bad weight numbers are both reported.
    let lines = problems(&with_shape(json!({ "type": "bezier_curve", "points": [[0, 0], [1]], "weights": [1, -2] })));
    assert_eq!(lines.len(), 2, "{lines:#?}");
    assert!(lines[0].starts_with("shapes.s.points[1]: "));
    assert!(lines[1].starts_with("shapes.s.weights[1]: "));
}

#[test]
fn nurbs_curve_fields() {
    let base = || json!({ "type": "nurbs_curve", "degree": 2, "knots": [0, 0, 0, 1, 1, 1], "points": [[0, 0], [1, 1], [2, 0]] });
    good(&with_shape(base()));
    let with = |key: &str, v: Value| {
        let mut s = base();
        s[key] = v;
        s
    };
    bad_shape(with("degree", json!(0)), ".degree");
    bad_shape(with("degree", json!(1.5)), ".degree");
    bad_shape(with("degree", json!(-1)), ".degree");
    bad_shape(with("degree", json!("2")), ".degree");
    bad_shape(with("degree", json!(MAX_DEGREE + 1)), ".degree");
    bad_shape(with("knots", json!([0, 0, 0, 1, 1])), ".knots");
    bad_shape(with("knots", json!([0, 0, 0, 1, 1, "1"])), ".knots[5]");
    bad_shape(with("knots", json!("uniform")), ".knots");
    bad_shape(with("weights", json!([1, -1, 1])), ".weights[1]");
    bad_shape(with("weights", json!([1, 1])), ".weights");
    bad_shape(with("points", json!([[0, 0], [1, 1, 0], [2, 0]])), ".points[1]");
    let mut s = base();
    s.as_object_mut().unwrap().remove("knots");
    bad_shape(s, ".knots");
    // Decreasing knots: at `knots` or one of its entries, by whichever check finds it.
    let lines = problems(&with_shape(with("knots", json!([0, 0, 0, 1, 0.5, 1]))));
    assert_eq!(lines.len(), 1, "{lines:#?}");
    assert!(lines[0].starts_with("shapes.s.knots"), "{lines:?}");
    // Degree 1.0 is an integer.
    good(&with_shape(json!({ "type": "nurbs_curve", "degree": 1.0, "knots": [0, 0, 1, 1], "points": [[0, 0], [1, 1]] })));
}

#[test]
fn bezier_surface_fields() {
    let grid = json!([[[0, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 1, 1]], [[2, 0, 0], [2, 1, 0]]]);
    let surf = |points: Value, weights: Option<Value>| {
        let mut s = json!({ "type": "bezier_surface", "points": points });
        if let Some(w) = weights {
            s["weights"] = w;
        }
        s
    };
    let d = good(&with_shape(surf(grid.clone(), Some(json!([[1, 1], [1, 2], [1, 1]])))));
    assert_eq!(d.dim_of["s"], 3);
    assert!(matches!(d.shapes["s"], Shape::Surface(_)));
    bad_shape(surf(json!([[[0, 0, 0], [0, 1, 0]]]), None), ".points");
    bad_shape(surf(json!([[[0, 0, 0]], [[1, 0, 0], [1, 1, 0]]]), None), ".points[0]");
    bad_shape(surf(json!([[[0, 0, 0], [0, 1, 0]], [[1, 0, 0]]]), None), ".points[1]");
    bad_shape(surf(json!([[[0, 0, 0], [0, 1]], [[1, 0, 0], [1, 1, 0]]]), None), ".points[0][1]");
    bad_shape(surf(json!([[[0, 0, 0], [0, 1, 0]], 5]), None), ".points[1]");
    bad_shape(surf(json!([[[0, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 1, "z"]]]), None), ".points[1][1][2]");
    bad_shape(surf(grid.clone(), Some(json!([[1, 1], [1, 1]]))), ".weights");
    bad_shape(surf(grid.clone(), Some(json!([[1, 1], [1], [1, 1]]))), ".weights[1]");
    bad_shape(surf(grid.clone(), Some(json!([[1, 1], [1, 0], [1, 1]]))), ".weights[1][1]");
    bad_shape(surf(grid, Some(json!([[1, 1], 1, [1, 1]]))), ".weights[1]");
}

#[test]
fn nurbs_surface_fields() {
    let base = || {
        json!({
            "type": "nurbs_surface", "degree_u": 1, "degree_v": 2,
            "knots_u": [0, 0, 1, 1], "knots_v": [0, 0, 0, 1, 1, 1],
            "points": [[[0, 0, 0], [0, 1, 0], [0, 2, 0]], [[1, 0, 0], [1, 1, 1], [1, 2, 0]]]
        })
    };
    good(&with_shape(base()));
    let with = |key: &str, v: Value| {
        let mut s = base();
        s[key] = v;
        s
    };
    bad_shape(with("knots_u", json!([0, 0, 0, 1, 1, 1])), ".knots_u");
    bad_shape(with("knots_v", json!([0, 0, 1, 1])), ".knots_v");
    bad_shape(with("degree_u", json!(0)), ".degree_u");
    bad_shape(with("degree_v", json!(null)), ".degree_v");
    bad_shape(with("weights", json!([[1, 1, 1], [1, -1, 1]])), ".weights[1][1]");
    bad_shape(with("points", json!([[[0, 0, 0], [0, 1, 0], [0, 2, 0]], [[1, 0, 0], [1, 1, 1]]])), ".points[1]");
}

#[test]
fn spheres() {
    bad_shape(json!({ "type": "sphere", "center": [0, 0, 0], "radius": 0 }), ".radius");
    let line = bad_shape(json!({ "type": "sphere", "center": [0, 0, 0], "radius": -2.5 }), ".radius");
    assert_eq!(line, "shapes.s.radius: radius must be finite and > 0 (got -2.5)");
    bad_shape(json!({ "type": "sphere", "center": [0, 0, 0] }), ".radius");
    bad_shape(json!({ "type": "sphere", "radius": 1 }), ".center");
    bad_shape(json!({ "type": "sphere", "center": [0], "radius": 1 }), ".center");
    let d = good(&with_shape(json!({ "type": "sphere", "center": [1, 2], "radius": 1 })));
    assert_eq!(d.dim_of["s"], 2);
    let Shape::Sphere(s) = &d.shapes["s"] else { panic!() };
    assert_eq!(s.center, [1.0, 2.0, 0.0]);
}

#[test]
fn ellipsoids() {
    let e = |v: Value| {
        let mut s = json!({ "type": "ellipsoid", "center": [0, 0, 0], "radii": [1, 2, 3] });
        for (k, x) in v.as_object().unwrap() {
            s[k] = x.clone();
        }
        s
    };
    good(&with_shape(e(json!({}))));
    bad_shape(e(json!({ "radii": [1, 2] })), ".radii");
    bad_shape(e(json!({ "radii": [1, 0, 3] })), ".radii[1]");
    bad_shape(e(json!({ "radii": 1 })), ".radii");
    bad_shape(e(json!({ "axes": [[1, 0, 0], [0, 1, 0]] })), ".axes");
    bad_shape(e(json!({ "axes": [[1, 0, 0], [0, 1, 0], [0, 0]] })), ".axes[2]");
    bad_shape(e(json!({ "axes": [[1, 0, 0], [0, 2, 0], [0, 0, 1]] })), ".axes[1]");
    bad_shape(e(json!({ "axes": [[1, 0, 0], [0.6, 0.8, 0], [0, 0, 1]] })), ".axes[1]");
    let s = std::f64::consts::FRAC_1_SQRT_2;
    good(&with_shape(e(json!({ "axes": [[s, s, 0], [-s, s, 0], [0, 0, 1]] }))));
    // 2D: radii [2], axes [2][2], the third axis is z.
    let d = good(&with_shape(json!({ "type": "ellipsoid", "center": [0, 0], "radii": [1, 2], "axes": [[0, 1], [1, 0]] })));
    let Shape::Ellipsoid(el) = &d.shapes["s"] else { panic!() };
    assert_eq!(el.dim, 2);
    assert_eq!(el.axes, [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]);
    bad_shape(json!({ "type": "ellipsoid", "center": [0, 0], "radii": [1, 2], "axes": [[0, 1, 0], [1, 0]] }), ".axes[0]");
}

#[test]
fn metaballs() {
    let d = good(&with_shape(
        json!({ "type": "metaballs", "balls": [{ "center": [0, 0, 0], "radius": 1 }, { "center": [1, 0, 0], "radius": 2, "strength": 3 }] }),
    ));
    let Shape::Metaballs(m) = &d.shapes["s"] else { panic!() };
    assert_eq!(m.threshold, 0.5);
    assert_eq!(m.balls[0].strength, 1.0);
    assert_eq!(m.balls[1].strength, 3.0);
    bad_shape(json!({ "type": "metaballs", "balls": [] }), ".balls");
    bad_shape(json!({ "type": "metaballs" }), ".balls");
    bad_shape(json!({ "type": "metaballs", "balls": [5] }), ".balls[0]");
    bad_shape(json!({ "type": "metaballs", "balls": [{ "center": [0, 0, 0], "radius": 0 }] }), ".balls[0].radius");
    bad_shape(json!({ "type": "metaballs", "balls": [{ "center": [0, 0, 0] }] }), ".balls[0].radius");
    bad_shape(json!({ "type": "metaballs", "balls": [{ "center": [0, 0, 0], "radius": 1, "strength": "big" }] }), ".balls[0].strength");
    bad_shape(
        json!({ "type": "metaballs", "balls": [{ "center": [0, 0, 0], "radius": 1 }, { "center": [0, 0], "radius": 1 }] }),
        ".balls[1].center",
    );
    bad_shape(json!({ "type": "metaballs", "balls": [{ "center": [0, 0, 0], "radius": 1 }], "threshold": 0 }), ".threshold");
    bad_shape(json!({ "type": "metaballs", "balls": [{ "center": [0, 0, 0], "radius": 1 }], "threshold": -1 }), ".threshold");
}

#[test]
fn triangle_meshes() {
    let v = json!([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]);
    good(&with_shape(json!({ "type": "triangle_mesh", "vertices": v, "triangles": [[0, 1, 2], [0, 2, 3]] })));
    bad_shape(json!({ "type": "triangle_mesh", "vertices": v, "triangles": [[0, 1, 4]] }), ".triangles[0][2]");
    bad_shape(json!({ "type": "triangle_mesh", "vertices": v, "triangles": [[0, -1, 2]] }), ".triangles[0][1]");
    bad_shape(json!({ "type": "triangle_mesh", "vertices": v, "triangles": [[0, 1.5, 2]] }), ".triangles[0][1]");
    bad_shape(json!({ "type": "triangle_mesh", "vertices": v, "triangles": [[0, 1]] }), ".triangles[0]");
    bad_shape(json!({ "type": "triangle_mesh", "vertices": v, "triangles": [[0, 1, 1]] }), ".triangles[0]");
    bad_shape(json!({ "type": "triangle_mesh", "vertices": v, "triangles": [] }), ".triangles");
    bad_shape(json!({ "type": "triangle_mesh", "vertices": [[0, 0], [1, 0], [0, 1]], "triangles": [[0, 1, 2]] }), ".vertices");
    bad_shape(json!({ "type": "triangle_mesh", "vertices": v }), ".triangles");
}

#[test]
fn swept_spheres() {
    let path = json!({ "type": "bezier_curve", "points": [[0, 0, 0], [1, 1, 0], [2, 0, 0]] });
    let d = good(&with_shape(json!({ "type": "swept_sphere", "radius": 0.1, "path": path })));
    assert_eq!(d.dim_of["s"], 3);
    assert!(matches!(d.shapes["s"], Shape::SweptSphere(_)));
    bad_shape(json!({ "type": "swept_sphere", "radius": 0, "path": path }), ".radius");
    bad_shape(json!({ "type": "swept_sphere", "radius": 1 }), ".path");
    bad_shape(json!({ "type": "swept_sphere", "radius": 1, "path": { "type": "sphere", "center": [0, 0, 0], "radius": 1 } }), ".path.type");
    bad_shape(
        json!({ "type": "swept_sphere", "radius": 1, "path": { "type": "bezier_curve", "points": [[0, 0], [1, 1]], "weights": [0, 1] } }),
        ".path.weights[0]",
    );
    bad_shape(
        json!({ "type": "swept_sphere", "radius": 1, "path": { "type": "nurbs_curve", "degree": 1, "knots": [0, 1], "points": [[0, 0], [1, 1]] } }),
        ".path.knots",
    );
}

#[test]
fn two_d_shapes_are_stored_with_z_zero() {
    let d = good(&with_shape(quad2d()));
    assert_eq!(d.dim_of["s"], 2);
    let Shape::Curve(c) = &d.shapes["s"] else { panic!() };
    assert_eq!(c.dim(), 2);
    assert_eq!(c.control_points()[1], [1.0, 2.0, 0.0]);
}

// ---------------------------------------------------------------- queries

fn two_shapes(q: Value) -> Value {
    json!({
        "version": 1,
        "shapes": { "c": quad2d(), "c3": quad3d(), "p": { "type": "point", "at": [0, 1] },
                    "s1": { "type": "sphere", "center": [0, 0, 0], "radius": 1 },
                    "s2": { "type": "sphere", "center": [0, 0, 0], "radius": 2 } },
        "queries": [q]
    })
}

#[test]
fn query_fields() {
    assert_one(&two_shapes(json!(3)), "queries[0]");
    assert_one(&two_shapes(json!({ "op": "distance", "a": "c", "b": "p" })), "queries[0].id");
    assert_one(&two_shapes(json!({ "id": 1, "op": "distance", "a": "c", "b": "p" })), "queries[0].id");
    assert_one(&two_shapes(json!({ "id": "q", "a": "c", "b": "p" })), "queries[0].op");
    let line = assert_one(&two_shapes(json!({ "id": "q", "op": "closest", "a": "c", "b": "p" })), "queries[0].op");
    assert!(line.contains("distance"), "the known operations are listed: {line}");
    assert_one(&two_shapes(json!({ "id": "q", "op": "distance", "b": "p" })), "queries[0].a");
    assert_one(&two_shapes(json!({ "id": "q", "op": "distance", "a": ["c"], "b": "p" })), "queries[0].a");
    let line = assert_one(&two_shapes(json!({ "id": "q", "op": "distance", "a": "c", "b": "s9" })), "queries[0].b");
    assert_eq!(line, "queries[0].b: no shape named \"s9\"");
}

#[test]
fn the_shapes_of_a_query_share_a_dimension() {
    assert_one(&two_shapes(json!({ "id": "q", "op": "distance", "a": "c3", "b": "p" })), "queries[0].b");
}

#[test]
fn unsupported_pairs_are_refused_before_computing() {
    // a must be the curve or surface: never a sphere.
    let line = assert_one(&two_shapes(json!({ "id": "q", "op": "extrema", "a": "s1", "b": "s2" })), "queries[0].op");
    assert!(line.contains("not supported"), "{line}");
}

#[test]
fn a_swapped_pair_gets_a_hint() {
    let line = assert_one(&two_shapes(json!({ "id": "q", "op": "distance", "a": "p", "b": "c" })), "queries[0].op");
    assert!(line.contains("swap a and b"), "{line}");
}

#[test]
fn surfaces_without_patches_never_reach_a_kernel() {
    let grid = json!([[[0, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 1, 1]]]);
    let mut d = good(&json!({
        "version": 1,
        "shapes": { "b": { "type": "bezier_surface", "points": grid }, "p": { "type": "point", "at": [0, 0, 1] } },
        "queries": []
    }));
    d.shapes.insert("empty".into(), bezclip::shape::Shape::Surface(bezclip::surface::Surface::new(Vec::new())));
    d.queries.push(QuerySpec { id: "x".into(), op: Op::Distance, a: "empty".into(), b: "p".into(), all: false });
    d.queries.push(QuerySpec { id: "y".into(), op: Op::Distance, a: "b".into(), b: "p".into(), all: false });
    let out = run(&d);
    assert!(out["results"][0]["error"].is_string(), "{out}");
    // The bilinear patch z = u·v (x = u, y = v) is 1 from (0, 0, 1) at its corner (0, 0).
    let r = &out["results"][1];
    assert!(r.get("error").is_none(), "{out}");
    assert!((r["distance"].as_f64().unwrap() - 1.0).abs() < 1e-12, "{r}");
}

#[test]
fn a_query_on_a_bad_shape_reports_the_shape_only() {
    let doc = json!({
        "version": 1,
        "shapes": { "c": { "type": "bezier_curve", "points": [[0, 0], [1, 1]], "weights": [1, -1] } },
        "queries": [{ "id": "q", "op": "distance", "a": "c", "b": "c" }]
    });
    assert_one(&doc, "shapes.c.weights[1]");
}

// ---------------------------------------------------------------- tolerance

#[test]
fn default_tolerance_is_1e9_of_the_control_point_diagonal() {
    // Control points span [0, 3] x [0, 4]: diagonal 5. Points and spheres
    // far away do not count (they have no control points).
    let d = good(&json!({
        "version": 1,
        "shapes": {
            "c": { "type": "bezier_curve", "points": [[0, 0], [3, 1], [1, 4]] },
            "p": { "type": "point", "at": [100, 100] },
            "s": { "type": "sphere", "center": [-50, 0], "radius": 10 }
        },
        "queries": []
    }));
    assert!((d.tolerance - 5e-9).abs() < 1e-22, "{}", d.tolerance);
}

#[test]
fn default_tolerance_counts_every_curve_surface_and_mesh() {
    let d = good(&json!({
        "version": 1,
        "shapes": {
            "c": { "type": "bezier_curve", "points": [[0, 0, 0], [1, 0, 0]] },
            "m": { "type": "triangle_mesh", "vertices": [[0, 2, 0], [0, 0, 0], [0, 0, 2]], "triangles": [[0, 1, 2]] },
            "w": { "type": "swept_sphere", "radius": 5, "path": { "type": "bezier_curve", "points": [[0, 0, 0], [0, 0, -2]] } }
        },
        "queries": []
    }));
    // Box [0, 1] x [0, 2] x [-2, 2]: diagonal sqrt(1 + 4 + 16).
    assert!((d.tolerance - 1e-9 * 21f64.sqrt()).abs() < 1e-22, "{}", d.tolerance);
}

#[test]
fn default_tolerance_without_control_points_uses_the_defining_points() {
    let d = good(&json!({
        "version": 1,
        "shapes": { "p": { "type": "point", "at": [0, 0, 0] }, "s": { "type": "sphere", "center": [2, 3, 6], "radius": 1 } },
        "queries": []
    }));
    assert!((d.tolerance - 7e-9).abs() < 1e-22, "{}", d.tolerance);
}

#[test]
fn default_tolerance_of_a_zero_diagonal_is_sane() {
    let d = good(&json!({ "version": 1, "shapes": { "p": { "type": "point", "at": [1, 1] } }, "queries": [] }));
    assert_eq!(d.tolerance, document::FALLBACK_TOLERANCE);
    let d = good(&json!({ "version": 1, "shapes": {}, "queries": [] }));
    assert_eq!(d.tolerance, document::FALLBACK_TOLERANCE);
    assert_eq!(default_tolerance(&[]), document::FALLBACK_TOLERANCE);
    assert!(default_tolerance(&[[-1e150, -1e150, -1e150], [1e150, 1e150, 1e150]]).is_finite());
}

// ---------------------------------------------------------------- output

fn output_of(doc: &Value) -> Value {
    let d = good(doc);
    let out = run(&d);
    assert_all_finite(&out);
    out
}

fn assert_all_finite(v: &Value) {
    match v {
        Value::Number(n) => assert!(n.as_f64().is_some_and(f64::is_finite), "{n}"),
        Value::Array(a) => a.iter().for_each(assert_all_finite),
        Value::Object(o) => o.values().for_each(assert_all_finite),
        Value::Null => panic!("null in the output"),
        _ => {}
    }
}

fn assert_stats(r: &Value) {
    let s = &r["stats"];
    assert!(s["subdivisions"].is_u64(), "{r}");
    assert!(s["clips"].is_u64(), "{r}");
    assert!(s["micros"].as_f64().is_some_and(|m| m >= 0.0), "{r}");
}

fn assert_point_dim(place: &Value, dim: usize) {
    let p = place["point"].as_array().unwrap_or_else(|| panic!("no point in {place}"));
    assert_eq!(p.len(), dim, "{place}");
}

#[test]
fn output_has_version_and_results_in_query_order() {
    let doc = json!({
        "version": 1,
        "shapes": { "c": quad2d(), "p": { "type": "point", "at": [1, 3] }, "q": { "type": "point", "at": [5, 0] } },
        "queries": [
            { "id": "z", "op": "distance", "a": "c", "b": "p" },
            { "id": "a", "op": "distance", "a": "c", "b": "q" },
            { "id": "m", "op": "extrema", "a": "c", "b": "p" }
        ]
    });
    let out = output_of(&doc);
    assert_eq!(out["version"], 1);
    let r = out["results"].as_array().unwrap();
    let ids: Vec<&str> = r.iter().map(|r| r["id"].as_str().unwrap()).collect();
    assert_eq!(ids, ["z", "a", "m"]);
    assert_eq!(r[0]["op"], "distance");
    assert_eq!(r[2]["op"], "extrema");
    for x in r {
        assert_stats(x);
        assert!(x.get("error").is_none(), "{x}");
    }
}

#[test]
fn distance_result_fields_in_2d() {
    let doc = json!({
        "version": 1,
        "shapes": { "c": quad2d(), "p": { "type": "point", "at": [1, 3] } },
        "queries": [{ "id": "d", "op": "distance", "a": "c", "b": "p" }]
    });
    let out = output_of(&doc);
    let r = &out["results"][0];
    // The curve's top is (1, 1) at t = 1/2: distance 2.
    assert!((r["distance"].as_f64().unwrap() - 2.0).abs() < 1e-8, "{r}");
    assert_eq!(r["intersects"], false);
    let a = &r["closest"]["a"];
    let b = &r["closest"]["b"];
    assert_point_dim(a, 2);
    assert_point_dim(b, 2);
    assert_eq!(a["param"].as_array().unwrap().len(), 1);
    assert!(b.get("param").is_none(), "a point has no parameter: {b}");
    assert!(r.get("signed_distance").is_none(), "b is not a sphere: {r}");
}

#[test]
fn sphere_results_in_3d() {
    let doc = json!({
        "version": 1,
        "shapes": { "c": quad3d(), "s": { "type": "sphere", "center": [1, 1, 0.5], "radius": 0.25 } },
        "queries": [
            { "id": "d", "op": "distance", "a": "c", "b": "s" },
            { "id": "i", "op": "intersect", "a": "c", "b": "s" },
            { "id": "t", "op": "touches", "a": "c", "b": "s" }
        ]
    });
    let out = output_of(&doc);
    let r = out["results"].as_array().unwrap();
    assert!(r[0]["signed_distance"].is_f64(), "{}", r[0]);
    if let Some(c) = r[0].get("closest") {
        assert_point_dim(&c["a"], 3);
        assert_point_dim(&c["b"], 3);
    }
    assert!(r[1]["intersects"].is_boolean(), "{}", r[1]);
    assert!(r[1]["points"].is_array(), "{}", r[1]);
    assert!(r[1]["inside"].is_array(), "a curve's intersection has inside: {}", r[1]);
    for p in r[1]["points"].as_array().unwrap() {
        assert_point_dim(p, 3);
    }
    assert!(r[2]["maybe"].is_boolean(), "{}", r[2]);
}

#[test]
fn extrema_result_fields() {
    let doc = json!({
        "version": 1,
        "shapes": { "c": quad2d(), "p": { "type": "point", "at": [1, -1] } },
        "queries": [{ "id": "e", "op": "extrema", "a": "c", "b": "p" }]
    });
    let out = output_of(&doc);
    let r = &out["results"][0];
    let ex = r["extrema"].as_array().unwrap();
    assert!(!ex.is_empty(), "{r}");
    for e in ex {
        assert!(["min", "max", "saddle"].contains(&e["kind"].as_str().unwrap()), "{e}");
        assert_point_dim(e, 2);
    }
    assert_point_dim(&r["min"], 2);
    assert_point_dim(&r["max"], 2);
}

#[test]
fn a_missing_shape_in_a_hand_made_document_is_an_error_result() {
    let mut d = good(&json!({ "version": 1, "shapes": { "c": quad2d() }, "queries": [] }));
    d.queries.push(QuerySpec { id: "x".into(), op: Op::Distance, a: "c".into(), b: "nope".into(), all: false });
    let out = run(&d);
    let r = &out["results"][0];
    assert_eq!(r["id"], "x");
    assert_eq!(r["op"], "distance");
    assert!(r["error"].as_str().unwrap().contains("nope"), "{r}");
    assert_stats(r);
}

#[test]
fn run_text_gives_compact_json_and_the_pretty_variant_indents() {
    let text = r#"{"version": 1, "shapes": {"c": {"type": "bezier_curve", "points": [[0,0],[1,2],[2,0]]},
                   "p": {"type": "point", "at": [1, 3]}},
                   "queries": [{"id": "q", "op": "distance", "a": "c", "b": "p"}]}"#;
    let compact = run_text(text).unwrap();
    assert!(!compact.contains('\n'));
    let pretty = document::run_text_pretty(text).unwrap();
    assert!(pretty.contains('\n'));
    let a: Value = serde_json::from_str(&compact).unwrap();
    let b: Value = serde_json::from_str(&pretty).unwrap();
    assert_eq!(a["results"][0]["distance"], b["results"][0]["distance"]);
}

// ---------------------------------------------------------------- robustness

#[test]
fn junk_never_panics_and_every_line_names_a_place() {
    let junk = [
        "", " ", "null", "1", "[]", "{}", "\"x\"", "{\"version\":1}", "{\"version\":1,\"shapes\":null,\"queries\":null}",
        "{\"version\":1,\"shapes\":{\"a\":null},\"queries\":[null]}",
        "{\"version\":1,\"shapes\":{\"a\":{\"type\":\"bezier_curve\",\"points\":[[]]}},\"queries\":[]}",
        "{\"version\":1,\"shapes\":{\"a\":{\"type\":\"bezier_surface\",\"points\":[[],[]]}},\"queries\":[]}",
        "{\"version\":1,\"shapes\":{\"a\":{\"type\":\"bezier_surface\",\"points\":[[[0,0,0],[1,0,0]],[[0,1,0],[1,1,0]]],\"weights\":[[],[]]}},\"queries\":[]}",
        "{\"version\":1,\"shapes\":{\"a\":{\"type\":\"nurbs_curve\",\"degree\":3,\"knots\":[],\"points\":[[0,0],[1,1]]}},\"queries\":[]}",
        "{\"version\":1,\"shapes\":{\"a\":{\"type\":\"nurbs_curve\",\"degree\":1e300,\"knots\":[0,1],\"points\":[[0,0],[1,1]]}},\"queries\":[]}",
        "{\"version\":1,\"shapes\":{\"a\":{\"type\":\"nurbs_curve\",\"degree\":1,\"knots\":[0,0,0,0],\"points\":[[0,0],[1,1]]}},\"queries\":[]}",
        "{\"version\":1,\"shapes\":{\"a\":{\"type\":\"ellipsoid\",\"center\":[0,0],\"radii\":[1,1],\"axes\":[[0,0],[0,0]]}},\"queries\":[]}",
        "{\"version\":1,\"shapes\":{\"a\":{\"type\":\"triangle_mesh\",\"vertices\":[],\"triangles\":[[0,1,2]]}},\"queries\":[]}",
        "{\"version\":1,\"shapes\":{\"a\":{\"type\":\"swept_sphere\",\"radius\":1,\"path\":{\"type\":\"swept_sphere\"}}},\"queries\":[]}",
        "{\"version\":1,\"shapes\":{},\"queries\":[{\"id\":\"q\",\"op\":\"distance\",\"a\":1,\"b\":null}]}",
        "{\"version\":1e999}",
        "{\"version\":1,\"shapes\":{\"a\":{\"type\":\"point\",\"at\":[1e308,-1e308]}},\"queries\":[]}",
    ];
    for text in junk {
        match parse(text) {
            Ok(d) => {
                let _ = run(&d);
            }
            Err(e) => {
                let lines = e.lines();
                assert!(!lines.is_empty(), "{text}");
                for l in lines {
                    assert!(!l.chars().any(|c| c.is_control() || c == '\u{2028}'), "one line per problem: {l:?}");
                    let (place, message) = l.split_once(": ").unwrap_or_else(|| panic!("no place in {l:?}"));
                    assert!(!place.is_empty() && !message.is_empty(), "{l:?}");
                }
            }
        }
    }
}

#[test]
fn the_workload_documents_parse_when_present() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/workloads");
    let Ok(entries) = std::fs::read_dir(&dir) else { return };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().to_string();
        if !name.ends_with(".json") || name.ends_with(".expected.json") {
            continue;
        }
        let text = std::fs::read_to_string(e.path()).unwrap();
        let v: Value = serde_json::from_str(&text).unwrap();
        // Surface queries may still be unsupported; shapes must all pass.
        let mut shapes_only = v.clone();
        shapes_only["queries"] = json!([]);
        let d = good(&shapes_only);
        assert_eq!(d.tolerance, v["tolerance"].as_f64().unwrap(), "{name}");
        // And the default tolerance matches the document's own.
        shapes_only.as_object_mut().unwrap().remove("tolerance");
        let d = good(&shapes_only);
        let t = v["tolerance"].as_f64().unwrap();
        assert!((d.tolerance - t).abs() <= 1e-15 * t, "{name}: default {} vs {}", d.tolerance, t);
    }
}

// ---------------------------------------------------------------- stress

/// Random edits of valid documents (a number made 0, negative, huge; a node
/// replaced by another type; a key removed; an array shortened or grown):
/// parse never panics, a refusal names places, and a run gives finite,
/// FORMAT.md-shaped results. A quick stable-toolchain companion of the
/// cargo-fuzz target `fuzz/fuzz_targets/document.rs`.
#[test]
fn random_edits_of_valid_documents_never_panic() {
    use rand::{Rng, SeedableRng};
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let base = json!({
        "version": 1,
        "shapes": {
            "c": { "type": "bezier_curve", "points": [[1, 0], [1, 1], [0, 1]], "weights": [1, s, 1] },
            "c3": { "type": "bezier_curve", "points": [[0, 0, 0], [1, 2, 0], [2, 0, 1], [3, 1, 1]] },
            "n": { "type": "nurbs_curve", "degree": 2, "knots": [0, 0, 0, 0.5, 1, 1, 1], "points": [[0, 0], [1, 1], [2, 0], [3, 1]] },
            "p": { "type": "point", "at": [0.2, 0.3] },
            "p3": { "type": "point", "at": [1, 1, 1] },
            "s": { "type": "sphere", "center": [1, 1], "radius": 0.5 },
            "s3": { "type": "sphere", "center": [1, 1, 0], "radius": 0.5 },
            "l": { "type": "line", "origin": [0, 0.5], "direction": [1, 0] },
            "g": { "type": "segment", "from": [0, 0.5], "to": [2, 0.5] },
            "pl": { "type": "plane", "origin": [0, 0, 0.5], "normal": [0, 0, 1] },
            "e": { "type": "ellipsoid", "center": [1, 1, 0.5], "radii": [1, 0.5, 0.25] },
            "m": { "type": "metaballs", "balls": [{ "center": [1, 1, 0], "radius": 1 }, { "center": [2, 0, 1], "radius": 0.5, "strength": 2 }] },
            "t": { "type": "triangle_mesh", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "triangles": [[0, 1, 2]] },
            "w": { "type": "swept_sphere", "radius": 0.1, "path": { "type": "bezier_curve", "points": [[0, 0, 0], [1, 1, 1]] } },
            "b": { "type": "bezier_surface", "points": [[[0, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 1, 1]]] }
        },
        "queries": [
            { "id": "1", "op": "distance", "a": "c", "b": "p" },
            { "id": "2", "op": "extrema", "a": "c", "b": "p" },
            { "id": "3", "op": "distance", "a": "c", "b": "s" },
            { "id": "4", "op": "intersect", "a": "c", "b": "s" },
            { "id": "5", "op": "touches", "a": "c", "b": "s" },
            { "id": "6", "op": "intersect", "a": "n", "b": "l" },
            { "id": "7", "op": "distance", "a": "n", "b": "g" },
            { "id": "8", "op": "extrema", "a": "c3", "b": "pl" },
            { "id": "9", "op": "distance", "a": "c3", "b": "p3" },
            { "id": "10", "op": "intersect", "a": "c3", "b": "s3" }
        ]
    });
    // Drop the queries today's dispatcher does not answer, so that the
    // untouched document runs.
    let mut base = base;
    let doc0 = {
        let mut v = base.clone();
        v["queries"] = json!([]);
        good(&v)
    };
    let supported: Vec<Value> = base["queries"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|q| {
            let (a, b) = (&doc0.shapes[q["a"].as_str().unwrap()], &doc0.shapes[q["b"].as_str().unwrap()]);
            bezclip::query::dispatch::supports(Op::parse(q["op"].as_str().unwrap()).unwrap(), a, b)
        })
        .cloned()
        .collect();
    base["queries"] = Value::Array(supported);
    let out = output_of(&base);
    for r in out["results"].as_array().unwrap() {
        assert!(r.get("error").is_none(), "{r}");
    }

    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x00be_2c11);
    let specials = [0.0, -1.0, 1.0, 0.5, 1e-300, 1e-150, 1e150, 1e200, -1e150, 1e-12, 2.0, 64.0, 65.0, 1e6];
    for _ in 0..1500 {
        let mut doc = base.clone();
        for _ in 0..rng.gen_range(1..4) {
            mutate(&mut doc, &mut rng, &specials);
        }
        match parse_value(&doc) {
            Ok(d) => {
                let out = run(&d);
                assert_all_finite(&out);
                let results = out["results"].as_array().unwrap();
                assert_eq!(results.len(), d.queries.len());
                for r in results {
                    assert_stats(r);
                    if let Some(e) = r.get("error") {
                        assert!(!e.as_str().unwrap().starts_with("internal error"), "{r}\nfrom {doc}");
                    }
                }
            }
            Err(e) => {
                for l in e.lines() {
                    assert!(l.split_once(": ").is_some_and(|(p, m)| !p.is_empty() && !m.is_empty()), "{l:?}");
                }
            }
        }
    }

    fn mutate(v: &mut Value, rng: &mut impl rand::Rng, specials: &[f64]) {
        // Walk to a random node.
        let mut node = v;
        loop {
            let children = match node {
                Value::Array(a) => a.len(),
                Value::Object(o) => o.len(),
                _ => 0,
            };
            if children == 0 || rng.gen_bool(0.25) {
                break;
            }
            let i = rng.gen_range(0..children);
            node = match node {
                Value::Array(a) => &mut a[i],
                Value::Object(o) => o.values_mut().nth(i).unwrap(),
                _ => unreachable!(),
            };
        }
        match rng.gen_range(0..6) {
            0 => *node = json!(specials[rng.gen_range(0..specials.len())]),
            1 => {
                if let Some(x) = node.as_f64() {
                    *node = json!(x * rng.gen_range(-3.0..3.0) + rng.gen_range(-1.0..1.0));
                }
            }
            2 => {
                *node = [json!(null), json!("x"), json!([]), json!({}), json!(true), json!([0, 0]), json!([1, 2, 3])][rng.gen_range(0..7)]
                    .clone()
            }
            3 => {
                if let Value::Object(o) = node {
                    if !o.is_empty() {
                        let k = o.keys().nth(rng.gen_range(0..o.len())).unwrap().clone();
                        o.remove(&k);
                    }
                }
            }
            4 => {
                if let Value::Array(a) = node {
                    if !a.is_empty() {
                        if rng.gen_bool(0.5) {
                            a.pop();
                        } else {
                            let x = a[rng.gen_range(0..a.len())].clone();
                            a.push(x);
                        }
                    }
                }
            }
            _ => {
                if let Value::Array(a) = node {
                    if a.len() >= 2 {
                        let (i, j) = (rng.gen_range(0..a.len()), rng.gen_range(0..a.len()));
                        a.swap(i, j);
                    }
                }
            }
        }
    }
}

#[test]
fn a_document_with_a_bump_through_a_big_triangle_and_a_ray_in_its_plane() {
    // The bicubic bump z = 2·q(u)·q(v) - 1 (q(t) = 4t(1 - t)) over
    // [-1.2, 0.8] × [-1.4, 0.6] pierces the interior of the first triangle
    // in a closed loop; a ray along y = 0 in z = 0 enters that triangle on
    // its edge from (-5, -5) to (0, 6), at x = -30/11: 36/11 from x = -6,
    // and stays on the mesh (both triangles lie in z = 0) to x = 70/11.
    let q3 = [0.0, 4.0 / 3.0, 4.0 / 3.0, 0.0];
    let pts: Vec<Vec<[f64; 3]>> = (0..4)
        .map(|i| (0..4).map(|j| [-1.2 + 2.0 * i as f64 / 3.0, -1.4 + 2.0 * j as f64 / 3.0, 2.0 * q3[i] * q3[j] - 1.0]).collect())
        .collect();
    let doc = json!({
        "version": 1,
        "tolerance": 1e-9,
        "shapes": {
            "bump": { "type": "bezier_surface", "points": pts },
            "mesh": { "type": "triangle_mesh", "vertices": [[-5, -5, 0], [5, -5, 0], [0, 6, 0], [8, 6, 0]], "triangles": [[0, 1, 2], [1, 3, 2]] },
            "ray": { "type": "ray", "origin": [-6, 0, 0], "direction": [1, 0, 0] }
        },
        "queries": [
            { "id": "cut", "op": "intersect", "a": "bump", "b": "mesh" },
            { "id": "first", "op": "raycast", "a": "ray", "b": "mesh" },
            { "id": "every", "op": "raycast", "a": "ray", "b": "mesh", "all": true }
        ]
    });
    let out = output_of(&doc);
    let r = &out["results"];
    assert_eq!(r[0]["intersects"], true, "{}", r[0]);
    let curves = r[0]["curves"].as_array().unwrap();
    assert_eq!(curves.len(), 1, "{}", r[0]);
    assert_eq!(curves[0]["closed"], true);
    let (uv, xyz) = (curves[0]["uv"].as_array().unwrap(), curves[0]["xyz"].as_array().unwrap());
    assert!(uv.len() == xyz.len() && xyz.len() >= 8);
    for x in xyz {
        assert!(x[2].as_f64().unwrap().abs() <= 1e-9, "{x}");
    }
    assert!(r[0]["points"].as_array().is_none_or(|p| p.is_empty()), "{}", r[0]);
    for k in [1, 2] {
        assert_eq!(r[k]["hit"], true, "{}", r[k]);
        assert!((r[k]["distance"].as_f64().unwrap() - 36.0 / 11.0).abs() <= 1e-9, "{}", r[k]);
        assert_eq!(r[k]["at"]["tangent"], true, "{}", r[k]);
    }
    assert!(r[1].get("hits").is_none());
    assert_eq!(r[2]["hits"].as_array().unwrap().len(), 1, "{}", r[2]);
}
