//! `bezclip bounce [--pretty] FILE`: simulates a ball bouncing on the
//! obstacles of a scene (a FORMAT.md document with a `bounce` object, see
//! `bezclip::document::bounce`) and prints its flights, contacts and a
//! plottable trajectory as JSON.

use std::io::{self, Write};
use std::process::ExitCode;

use bezclip::document::bounce::{bounces_json, parse_bounce, simulate_scene};

pub(crate) const BOUNCE_HELP: &str = "\
bezclip bounce: a ball launched in a scene, bouncing on its obstacles.

Usage:
  bezclip bounce [--pretty] FILE    read the scene from FILE (- for stdin)

The scene is a FORMAT.md document whose shapes are the obstacles, with:
  \"bounce\": { \"radius\": 0.1, \"from\": [0, 0, 2],
              \"velocity\": [2, 0, 3]   (or \"speed\", \"elevation\", \"azimuth\" in degrees),
              \"gravity\": 9.81, \"restitution\": 0.8, \"bounces\": 10,
              \"duration\": 5, \"samples\": 16, \"obstacles\": [\"floor\"] }

Output: { \"flights\": [{ \"t0\", \"t1\", \"control_points\" (the exact
quadratic Bezier), \"samples\": [[t, x, y, z], ...] }], \"contacts\": [{ \"time\",
\"obstacle\", \"center\", \"at\", \"normal\", \"velocity_in\", \"velocity_out\" }],
\"trajectory\": [[t, x, y, z], ...], \"stop\": why it ended }.

Exit status: 0 simulated; 2 bad input or usage (one line per problem on
stderr); 1 a contact could not be computed or the output not written.
";

pub(crate) fn bounce(args: &[String]) -> ExitCode {
    let mut pretty = false;
    let mut file: Option<&str> = None;
    for a in args {
        match a.as_str() {
            "--pretty" => pretty = true,
            "-h" | "--help" => return crate::print_text(BOUNCE_HELP),
            s if s == "-" || !s.starts_with('-') => {
                if let Some(f) = file {
                    return crate::usage_error(&format!("bounce takes one FILE (got '{f}' and '{s}')"));
                }
                file = Some(s);
            }
            s => return crate::usage_error(&format!("unknown option '{s}' for bounce")),
        }
    }
    let Some(file) = file else {
        return crate::usage_error("bounce needs a FILE (or - to read standard input)");
    };
    let (text, source) = match crate::read_input(file) {
        Ok(read) => read,
        Err(code) => return code,
    };
    let scene = match parse_bounce(&text) {
        Ok(s) => s,
        Err(errors) => {
            let mut err = io::stderr().lock();
            for line in errors.lines_for(source) {
                let _ = writeln!(err, "{line}");
            }
            return ExitCode::from(2);
        }
    };
    let result = match simulate_scene(&scene) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("bezclip: bounce failed: {e}");
            return ExitCode::from(1);
        }
    };
    let value = bounces_json(&scene, &result);
    let text = if pretty { serde_json::to_string_pretty(&value) } else { serde_json::to_string(&value) };
    let Ok(text) = text else {
        eprintln!("bezclip: internal error: the result could not be written as JSON");
        return ExitCode::from(1);
    };
    let mut out = io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.write_all(b"\n")).and_then(|_| out.flush()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("bezclip: cannot write the result: {e}");
            ExitCode::from(1)
        }
    }
}
