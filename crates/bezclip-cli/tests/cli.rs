//! The `bezclip` binary: exit statuses, what goes to stdout and stderr.

use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Output, Stdio};

const GOOD: &str = r#"{
  "version": 1,
  "shapes": {
    "c": { "type": "bezier_curve", "points": [[0, 0], [1, 2], [2, 0]] },
    "p": { "type": "point", "at": [1, 3] }
  },
  "queries": [ { "id": "q1", "op": "distance", "a": "c", "b": "p" } ]
}"#;

const BAD: &str = r#"{
  "version": 1,
  "shapes": {
    "c1": { "type": "bezier_curve", "points": [[0, 0], [1, 1], [2, 0]], "weights": [1, 1, -1] }
  },
  "queries": [ { "id": "q1", "op": "distance", "a": "c1", "b": "s9" } ]
}"#;

fn bezclip() -> Command {
    Command::new(env!("CARGO_BIN_EXE_bezclip"))
}

/// Writes `text` to a file of the test's own and returns its path.
fn file(name: &str, text: &str) -> PathBuf {
    let p = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("cli-{}-{name}", std::process::id()));
    std::fs::write(&p, text).unwrap();
    p
}

fn run_with_stdin(args: &[&str], stdin: &str) -> Output {
    let mut child = bezclip().args(args).stdin(Stdio::piped()).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    // The command may exit before it reads (a usage error): a closed pipe is not the test's failure.
    if let Err(e) = child.stdin.take().unwrap().write_all(stdin.as_bytes()) {
        assert_eq!(e.kind(), std::io::ErrorKind::BrokenPipe, "{e}");
    }
    child.wait_with_output().unwrap()
}

fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).unwrap()
}

fn check_good_output(o: &Output) -> serde_json::Value {
    assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(o));
    let v: serde_json::Value = serde_json::from_str(&stdout(o)).expect("stdout is JSON");
    assert_eq!(v["version"], 1);
    let r = &v["results"][0];
    assert_eq!(r["id"], "q1");
    assert_eq!(r["op"], "distance");
    assert!((r["distance"].as_f64().unwrap() - 2.0).abs() < 1e-8, "{r}");
    assert_eq!(r["closest"]["a"]["point"].as_array().unwrap().len(), 2, "2D points have 2 numbers");
    v
}

#[test]
fn a_good_document_answers_on_stdout() {
    let o = bezclip().arg("query").arg(file("good.json", GOOD)).output().unwrap();
    check_good_output(&o);
    assert_eq!(stdout(&o).lines().count(), 1, "compact output is one line");
}

#[test]
fn pretty_output_is_indented() {
    let path = file("good-pretty.json", GOOD);
    for args in [
        vec!["query".into(), "--pretty".into(), path.clone().into_os_string()],
        vec!["query".into(), path.clone().into_os_string(), "--pretty".into()],
    ] {
        let o = bezclip().args(args).output().unwrap();
        check_good_output(&o);
        assert!(stdout(&o).lines().count() > 5);
    }
}

#[test]
fn stdin_is_read_with_dash() {
    let o = run_with_stdin(&["query", "-"], GOOD);
    check_good_output(&o);
}

#[test]
fn a_bad_document_exits_2_with_one_line_per_problem_and_no_stdout() {
    let o = bezclip().arg("query").arg(file("bad.json", BAD)).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(o.stdout.is_empty(), "stdout: {}", stdout(&o));
    let err = stderr(&o);
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines, ["shapes.c1.weights[2]: weight must be finite and > 0 (got -1)", "queries[0].b: no shape named \"s9\""]);
    // The same from stdin.
    let o = run_with_stdin(&["query", "-"], BAD);
    assert_eq!(o.status.code(), Some(2));
    assert!(o.stdout.is_empty());
    assert_eq!(stderr(&o).lines().count(), 2);
}

#[test]
fn bad_json_names_the_file_line_and_column() {
    let path = file("syntax.json", "{\n  \"version\": 1,\n  \"shapes\": {,\n}");
    let o = bezclip().arg("query").arg(&path).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(o.stdout.is_empty());
    let err = stderr(&o);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with(&format!("{}:3:", path.display())), "{err}");
    let o = run_with_stdin(&["query", "-"], "[1, 2");
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).starts_with("<stdin>:1:"), "{}", stderr(&o));
}

#[test]
fn unreadable_and_non_utf8_files_exit_2() {
    let missing = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("no-such-file.json");
    let o = bezclip().arg("query").arg(&missing).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(o.stdout.is_empty());
    assert!(stderr(&o).contains("no-such-file.json"), "{}", stderr(&o));

    let p = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("cli-{}-latin1.json", std::process::id()));
    std::fs::write(&p, b"{\n \"version\": 1, \"x\": \"\xe9\" }").unwrap();
    let o = bezclip().arg("query").arg(&p).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(o.stdout.is_empty());
    assert!(stderr(&o).starts_with(&format!("{}:2:", p.display())), "{}", stderr(&o));
}

#[test]
fn help_texts() {
    for args in [&["--help"][..], &["-h"], &["help"]] {
        let o = bezclip().args(args).output().unwrap();
        assert_eq!(o.status.code(), Some(0));
        let out = stdout(&o);
        assert!(out.contains("bezclip query"), "{out}");
        assert!(out.contains("Exit status"), "{out}");
    }
    let o = bezclip().args(["query", "--help"]).output().unwrap();
    assert_eq!(o.status.code(), Some(0));
    let out = stdout(&o);
    for word in [
        "\"version\": 1",
        "distance",
        "intersect",
        "extrema",
        "touches",
        "first_contact",
        "raycast",
        "bezier_curve",
        "Exit status",
        "--pretty",
    ] {
        assert!(out.contains(word), "query --help lacks {word}");
    }
}

#[test]
fn the_example_of_query_help_is_a_valid_document() {
    let o = bezclip().args(["query", "--help"]).output().unwrap();
    let out = stdout(&o);
    let start = out.find("\n  {\n").expect("an example document") + 1;
    let end = start + out[start..].find("\n  }\n").unwrap() + 4;
    let example = &out[start..end];
    let parsed = bezclip::document::parse(example);
    match parsed {
        Ok(_) => {}
        Err(e) => {
            // The document itself must be right; only an operation the
            // kernels do not answer yet may be refused.
            for l in e.lines() {
                assert!(l.contains("is not supported"), "{l}\n{example}");
            }
        }
    }
}

#[test]
fn version_flag() {
    let o = bezclip().arg("--version").output().unwrap();
    assert_eq!(o.status.code(), Some(0));
    assert!(stdout(&o).starts_with("bezclip "));
}

#[test]
fn usage_errors_exit_2_with_a_hint() {
    for args in [&[][..], &["frobnicate"], &["--frob"], &["query"], &["query", "--frob", "x.json"], &["query", "a.json", "b.json"]] {
        let o = bezclip().args(args).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(o.stdout.is_empty(), "{args:?}");
        assert!(stderr(&o).contains("bezclip query"), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn numbers_are_read_and_written_exactly() {
    // Shortest round-trip decimals that a naive reader gets one ulp wrong.
    let xs = ["0.30000000000000004", "1.2894941522206749", "0.37263491528816683", "0.9525577567989253"];
    for x in xs {
        let doc = GOOD.replace("[1, 3]", &format!("[{x}, 3]"));
        let o = run_with_stdin(&["query", "-"], &doc);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let out = stdout(&o);
        let b = out.find("\"b\":{\"point\":[").expect("closest.b.point") + 14;
        assert!(out[b..].starts_with(&format!("{x},")), "{x} came back as {}", &out[b..b + 30]);
    }
}

/// Exit status 0 and a FORMAT.md output document on stdout.
fn output_document(o: &Output) -> serde_json::Value {
    assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(o));
    let v: serde_json::Value = serde_json::from_str(&stdout(o)).expect("stdout is JSON");
    assert_eq!(v["version"], 1);
    v
}

fn repo_file(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel)
}

#[test]
fn the_readme_example_is_the_bundled_document_and_answers_in_closed_form() {
    let doc = std::fs::read_to_string(repo_file("examples/readme.json")).unwrap();
    let readme = std::fs::read_to_string(repo_file("README.md")).unwrap();
    assert!(readme.contains(doc.trim()), "README.md must show examples/readme.json verbatim");
    let o = bezclip().args(["query", repo_file("examples/readme.json").to_str().unwrap()]).output().unwrap();
    let v = output_document(&o);
    let gap = &v["results"][0];
    // Point (2, 2) to the unit quarter circle: 2√2 - 1 at t = 1/2.
    assert!((gap["distance"].as_f64().unwrap() - (2.0 * 2f64.sqrt() - 1.0)).abs() < 1e-12);
    assert!((gap["closest"]["a"]["param"][0].as_f64().unwrap() - 0.5).abs() < 1e-9);
    // The disk of radius 1/2 at (1, 1) crosses the unit circle where x + y = 11/8.
    let cut = &v["results"][1];
    let points = cut["points"].as_array().unwrap();
    assert_eq!(points.len(), 2);
    for p in points {
        let (x, y) = (p["point"][0].as_f64().unwrap(), p["point"][1].as_f64().unwrap());
        assert!((x + y - 1.375).abs() < 1e-12 && (x.hypot(y) - 1.0).abs() < 1e-12);
    }
}

#[test]
fn every_bundled_example_runs_without_errors() {
    for entry in std::fs::read_dir(repo_file("examples")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "json") {
            let o = bezclip().args(["query", path.to_str().unwrap()]).output().unwrap();
            let v = output_document(&o);
            for r in v["results"].as_array().unwrap() {
                assert!(r.get("error").is_none(), "{}: {r}", path.display());
            }
        }
    }
}

#[test]
fn repeat_times_each_query_without_changing_the_answers() {
    let path = repo_file("examples/readme.json");
    let once = output_document(&bezclip().args(["query", path.to_str().unwrap()]).output().unwrap());
    let nine = output_document(&bezclip().args(["query", "--repeat", "9", path.to_str().unwrap()]).output().unwrap());
    for (a, b) in once["results"].as_array().unwrap().iter().zip(nine["results"].as_array().unwrap()) {
        let strip = |v: &serde_json::Value| {
            let mut v = v.clone();
            v.as_object_mut().unwrap().remove("stats");
            v
        };
        assert_eq!(strip(a), strip(b));
    }
    for bad in ["0", "x", "100001"] {
        let o = bezclip().args(["query", "--repeat", bad, path.to_str().unwrap()]).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "--repeat {bad}");
        assert!(o.stdout.is_empty());
    }
}

/// A scene for `bezclip check`: a unit quarter circle, a ball at (2, 2)
/// of radius 0.5 (gap sqrt(8) - 1.5 = 1.328...), and a point.
const SCENE: &str = r#"{
  "version": 1,
  "clearance": 1.0,
  "shapes": {
    "arc": { "type": "bezier_curve", "points": [[1, 0], [1, 1], [0, 1]], "weights": [1, 0.7071067811865476, 1] },
    "ball": { "type": "sphere", "center": [2, 2], "radius": 0.5 },
    "p": { "type": "point", "at": [0, 0] }
  }
}"#;

#[test]
fn check_reports_every_pair_and_passes() {
    let o = run_with_stdin(&["check", "--json", "-"], SCENE);
    assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["pass"], true);
    assert_eq!(v["counts"]["pairs"], 3);
    let arc_ball = &v["pairs"][0];
    assert_eq!((arc_ball["a"].as_str(), arc_ball["b"].as_str()), (Some("arc"), Some("ball")));
    assert!((arc_ball["distance"].as_f64().unwrap() - (8f64.sqrt() - 1.5)).abs() < 1e-8);
    let h = 0.5f64.sqrt();
    let ca: Vec<f64> = arc_ball["closest"]["a"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    assert!((ca[0] - h).abs() < 1e-7 && (ca[1] - h).abs() < 1e-7 && ca.len() == 2);
    // Every point of the unit arc is at distance 1 from the origin.
    assert!((v["pairs"][1]["distance"].as_f64().unwrap() - 1.0).abs() < 1e-8);
    assert_eq!(v["pairs"][2]["status"], "not_measured");
}

#[test]
fn check_exits_1_when_a_pair_is_too_close() {
    let o = run_with_stdin(&["check", "--clearance", "1.5", "-"], SCENE);
    assert_eq!(o.status.code(), Some(1));
    let table = stdout(&o);
    assert!(table.lines().nth(1).unwrap().contains("FAIL"), "{table}");
    assert!(table.trim_end().ends_with("FAIL"), "{table}");
    assert!(stderr(&o).is_empty(), "no progress bar when stderr is not a terminal");
}

#[test]
fn check_bad_scene_exits_2_naming_the_place() {
    let o = run_with_stdin(&["check", "-"], &SCENE.replace("\"clearance\": 1.0", "\"clearance\": -2"));
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(stderr(&o).trim(), "clearance: must be a finite number >= 0 (got -2)");
    assert!(stdout(&o).is_empty());
    let o = run_with_stdin(&["check", "--clearance", "x", "-"], SCENE);
    assert_eq!(o.status.code(), Some(2));
}
