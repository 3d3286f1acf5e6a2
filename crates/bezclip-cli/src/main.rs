//! `bezclip`: answers the queries of a FORMAT.md document.
//!
//! ```text
//! bezclip query [--pretty] FILE      (FILE may be - for standard input)
//! bezclip check [--clearance D] [--json] SCENE   (clearance report; exit 1 when a pair is too close)
//! bezclip bounce [--pretty] FILE     (a bouncing ball: flights and contacts)
//! bezclip render SCENE -o OUT.png     (a document with a camera, ray traced)
//! ```
//!
//! Exit status 0 with the results on standard output; 2 on bad input or
//! usage, with one line per problem on standard error and nothing on
//! standard output; 1 when the output cannot be written.

use std::io::{self, Read, Write};
use std::process::ExitCode;

use bezclip::document;

mod bounce;

const USAGE: &str = "\
bezclip: exact contact queries between rational Bezier / NURBS curves and
surfaces and spheres, ellipsoids, metaballs, planes, lines and points, by
Bezier clipping.

Usage:
  bezclip query [--pretty] FILE    answer the queries of a JSON document
  bezclip query [--pretty] -       the same, reading the document from stdin
  bezclip check [--clearance D] [--json] SCENE
                                   clearance report of every pair of shapes
  bezclip bounce [--pretty] FILE   simulate a ball bouncing in a scene (--help)
  bezclip render SCENE -o OUT.png  ray trace a document with a camera to PNG
  bezclip --help                   this text
  bezclip query --help             the document format, with an example
  bezclip --version                the version

Exit status: 0 answered (results on stdout); 2 bad input or usage (one
line per problem on stderr, nothing on stdout); 1 the output could not be
written.
";

const QUERY_HELP: &str = "\
bezclip query: answer the queries of a JSON document (FORMAT.md, version 1).

Usage:
  bezclip query [--pretty] FILE    read the document from FILE
  bezclip query [--pretty] -       read it from standard input

Options:
  --pretty    indent the output
  --repeat N  run each query N times and report the median wall time as
              stats.micros (for benchmarks; the answers do not change)
  -h, --help  this text

The document names shapes and asks questions about pairs of them:

  {
    \"version\": 1,
    \"shapes\": {
      \"arc\":  { \"type\": \"bezier_curve\",
                \"points\": [[1, 0], [1, 1], [0, 1]],
                \"weights\": [1, 0.7071067811865476, 1] },
      \"ball\": { \"type\": \"sphere\", \"center\": [2, 2], \"radius\": 0.5 }
    },
    \"queries\": [
      { \"id\": \"q1\", \"op\": \"distance\",  \"a\": \"arc\", \"b\": \"ball\" },
      { \"id\": \"q2\", \"op\": \"intersect\", \"a\": \"arc\", \"b\": \"ball\" }
    ]
  }

Points have 2 numbers (the plane) or 3 (space); the two shapes of a query
must share a dimension. \"tolerance\" (optional) is the absolute accuracy of
every reported number; by default 1e-9 times the diagonal of the bounding
box of the control points.

Shape types (fields):
  point (at)                 line (origin, direction)   segment (from, to)
  ray (origin, direction)    plane (origin, normal; 3D only)
  bezier_curve (points, weights?)
  bezier_surface (points [m+1][n+1][3], weights?)
  nurbs_curve (degree, knots, points, weights?)
  nurbs_surface (degree_u, degree_v, knots_u, knots_v, points, weights?)
  sphere (center, radius)    ellipsoid (center, radii, axes?)
  metaballs (balls: [{center, radius, strength?}], threshold?)
  triangle_mesh (vertices, triangles)
  swept_sphere (radius, path: an inline bezier_curve or nurbs_curve)

Operations (a is the curve or surface, b the other shape):
  distance       minimum distance; closest points; signed_distance to a sphere
  intersect      where a meets b: points (sorted by parameter), inside intervals
  extrema        every stationary point of the distance from a to b (point,
                 line, plane), with the global min and max
  touches        quick test: false proves there is no contact
  first_contact  a is a swept_sphere: when does it first touch b
  raycast        a is a ray: first hit on b

Output, on stdout, in the order of the queries:
  { \"version\": 1, \"results\": [ { \"id\": \"q1\", \"op\": \"distance\",
    \"distance\": ..., \"intersects\": false, \"closest\": {...},
    \"stats\": { \"subdivisions\": ..., \"clips\": ..., \"micros\": ... } }, ... ] }
A query the kernel could not answer gets \"error\": MESSAGE instead.

The whole document is checked before anything is computed. On bad input
the exit status is 2 and every problem is one line on stderr, naming its
place, e.g.
  shapes.c1.weights[2]: weight must be finite and > 0 (got -1)
  queries[3].b: no shape named \"s9\"
and nothing is printed on stdout.

Exit status: 0 answered; 2 bad input or usage; 1 the output could not be
written.
";

/// Exit status for bad input or usage.
const BAD_INPUT: u8 = 2;
/// Exit status when the output cannot be written.
const OUTPUT_FAILED: u8 = 1;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        None => usage_error("no command given"),
        Some("-h" | "--help" | "help") => print_text(USAGE),
        Some("-V" | "--version" | "version") => print_text(&format!("bezclip {}\n", env!("CARGO_PKG_VERSION"))),
        Some("query") => query(&args[1..]),
        Some("check") => check(&args[1..]),
        Some("bounce") => bounce::bounce(&args[1..]),
        Some("render") => render(&args[1..]),
        Some(other) if other.starts_with('-') => usage_error(&format!("unknown option '{other}'")),
        Some(other) => usage_error(&format!("unknown command '{other}' (the command is 'query': bezclip query FILE)")),
    }
}

fn usage_error(msg: &str) -> ExitCode {
    eprintln!("bezclip: {msg}");
    eprintln!("usage: bezclip query [--pretty] FILE   (FILE or - for stdin; bezclip --help for more)");
    ExitCode::from(BAD_INPUT)
}

fn print_text(text: &str) -> ExitCode {
    let mut out = io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(_) => ExitCode::from(OUTPUT_FAILED),
    }
}

fn query(args: &[String]) -> ExitCode {
    let mut pretty = false;
    let mut repeat = 1usize;
    let mut file: Option<&str> = None;
    let mut only_files = false;
    let mut args = args.iter();
    while let Some(a) = args.next() {
        match a.as_str() {
            s if only_files || s == "-" || !s.starts_with('-') => {
                if let Some(f) = file {
                    return usage_error(&format!("query takes one FILE (got '{f}' and '{s}')"));
                }
                file = Some(s);
            }
            "--" => only_files = true,
            "--pretty" => pretty = true,
            "--repeat" => match args.next().and_then(|n| n.parse::<usize>().ok()).filter(|&n| (1..=10_000).contains(&n)) {
                Some(n) => repeat = n,
                None => return usage_error("--repeat needs a count from 1 to 10000"),
            },
            "-h" | "--help" => return print_text(QUERY_HELP),
            s => return usage_error(&format!("unknown option '{s}' for query")),
        }
    }
    let Some(file) = file else {
        return usage_error("query needs a FILE (or - to read standard input)");
    };
    let (text, source) = match read_input(file) {
        Ok(read) => read,
        Err(code) => return code,
    };
    let text = text.as_str();

    let doc = match document::parse(text) {
        Ok(d) => d,
        Err(errors) => {
            let mut err = io::stderr().lock();
            for line in errors.lines_for(source) {
                let _ = writeln!(err, "{line}");
            }
            return ExitCode::from(BAD_INPUT);
        }
    };
    let value = document::run_timed(&doc, repeat);
    let text = if pretty { serde_json::to_string_pretty(&value) } else { serde_json::to_string(&value) };
    let Ok(text) = text else {
        eprintln!("bezclip: internal error: the results could not be written as JSON");
        return ExitCode::from(OUTPUT_FAILED);
    };
    let mut out = io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.write_all(b"\n")).and_then(|_| out.flush()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("bezclip: cannot write the results: {e}");
            ExitCode::from(OUTPUT_FAILED)
        }
    }
}

const RENDER_HELP: &str = "\
bezclip render: ray trace the patches, spheres, metaballs, meshes and planes
of a document, with its queries' answers drawn over them, to a PNG file.

Usage:
  bezclip render SCENE -o OUT.png [--threads N]

SCENE is a document (bezclip query --help) with one more field:
  \"camera\": { \"eye\": [x, y, z], \"look_at\": [x, y, z], \"up\": [0, 0, 1],
              \"fov_deg\": 40, \"width\": 640, \"height\": 480 }
(up, fov_deg, width and height optional, as shown). --threads N uses N
threads (default: all cores).

Exit status: 0 written; 2 bad input or usage (one line per problem on
stderr); 1 the image could not be written.
";

/// `bezclip render SCENE -o OUT.png [--threads N]`.
fn render(args: &[String]) -> ExitCode {
    let (mut scene, mut out, mut threads) = (None::<&str>, None::<&str>, 0usize);
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "-h" | "--help" => return print_text(RENDER_HELP),
            "-o" | "--output" => match it.next() {
                Some(f) => out = Some(f),
                None => return usage_error("-o needs a file name"),
            },
            "--threads" => match it.next().and_then(|n| n.parse::<usize>().ok()).filter(|&n| (1..=1024).contains(&n)) {
                Some(n) => threads = n,
                None => return usage_error("--threads needs a count from 1 to 1024"),
            },
            s if !s.starts_with('-') || s == "-" => {
                if let Some(f) = scene {
                    return usage_error(&format!("render takes one SCENE (got '{f}' and '{s}')"));
                }
                scene = Some(s);
            }
            s => return usage_error(&format!("unknown option '{s}' for render")),
        }
    }
    let (Some(file), Some(out)) = (scene, out) else {
        return usage_error("render needs a SCENE and -o OUT.png");
    };
    let (text, source) = match read_input(file) {
        Ok(read) => read,
        Err(code) => return code,
    };
    let scene = match bezclip::render::parse_scene(&text) {
        Ok(s) => s,
        Err(errors) => {
            let mut err = io::stderr().lock();
            for line in errors.lines_for(source) {
                let _ = writeln!(err, "{line}");
            }
            return ExitCode::from(BAD_INPUT);
        }
    };
    let (image, stats) = bezclip::render::render(&scene, threads);
    if let Err(e) = write_png(out, &image) {
        eprintln!("{out}: cannot write the image: {e}");
        return ExitCode::from(OUTPUT_FAILED);
    }
    if stats.failed > 0 {
        eprintln!("bezclip: {} of {} rays gave up (drawn as background)", stats.failed, stats.rays);
    }
    ExitCode::SUCCESS
}

/// Encodes the image as an 8-bit RGB PNG.
fn write_png(path: &str, image: &bezclip::render::Image) -> Result<(), Box<dyn std::error::Error>> {
    let file = io::BufWriter::new(std::fs::File::create(path)?);
    let mut enc = png::Encoder::new(file, image.width as u32, image.height as u32);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut w = enc.write_header()?;
    w.write_image_data(&image.rgb)?;
    w.finish()?;
    Ok(())
}

/// The text of FILE (standard input for `-`) and its name for messages; on
/// failure the problem line is printed (a file that cannot be read, or is
/// not UTF-8: with the line and column of the first bad byte) and the exit
/// status for bad input returned.
pub(crate) fn read_input(file: &str) -> Result<(String, &str), ExitCode> {
    let source = if file == "-" { "<stdin>" } else { file };
    let bytes = if file == "-" {
        let mut buf = Vec::new();
        io::stdin().lock().read_to_end(&mut buf).map(|_| buf)
    } else {
        std::fs::read(file)
    };
    let bytes = bytes.map_err(|e| {
        eprintln!("{source}: cannot read: {e}");
        ExitCode::from(BAD_INPUT)
    })?;
    String::from_utf8(bytes).map(|text| (text, source)).map_err(|e| {
        let (line, column) = line_column(&e.as_bytes()[..e.utf8_error().valid_up_to()]);
        eprintln!("{source}:{line}:{column}: not UTF-8 text");
        ExitCode::from(BAD_INPUT)
    })
}

/// 1-based line and column (in characters) just after `prefix`.
fn line_column(prefix: &[u8]) -> (usize, usize) {
    let text = String::from_utf8_lossy(prefix);
    let line = text.matches('\n').count() + 1;
    let column = text.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

const CHECK_HELP: &str = "\
bezclip check: the clearance report of a scene, every pair of shapes.

Usage:
  bezclip check [--clearance D] [--json] SCENE    (SCENE may be - for stdin)

SCENE is a FORMAT.md document (\"queries\" may be left out) with an optional
field \"clearance\": the required gap in model units (default 0). For every
pair of shapes the minimum distance and the closest points are measured
(exact to the document's tolerance); a pair fails when the shapes meet or
are closer than the clearance. Pairs without a distance kernel (surface
against surface, say) are listed as not measured.

Options:
  --clearance D  the required clearance (overrides the document's field)
  --json         the report as JSON instead of a table
  -h, --help     this text

A progress bar is drawn on standard error when it is a terminal.

Exit status: 0 every measured pair is clear; 1 a pair is too close (or its
distance could not be computed); 2 bad input or usage.
";

/// Exit status of `check` when a pair is too close.
const TOO_CLOSE: u8 = 1;

fn check(args: &[String]) -> ExitCode {
    let mut json = false;
    let mut clearance: Option<f64> = None;
    let mut file: Option<&str> = None;
    let mut args = args.iter();
    while let Some(a) = args.next() {
        match a.as_str() {
            "--json" => json = true,
            "--clearance" => match args.next().and_then(|n| n.parse::<f64>().ok()) {
                Some(c) => clearance = Some(c),
                None => return usage_error("--clearance needs a number (model units)"),
            },
            "-h" | "--help" => return print_text(CHECK_HELP),
            s if s == "-" || !s.starts_with('-') => {
                if let Some(f) = file {
                    return usage_error(&format!("check takes one SCENE (got '{f}' and '{s}')"));
                }
                file = Some(s);
            }
            s => return usage_error(&format!("unknown option '{s}' for check")),
        }
    }
    let Some(file) = file else {
        return usage_error("check needs a SCENE file (or - to read standard input)");
    };
    let (text, source) = match read_input(file) {
        Ok(read) => read,
        Err(code) => return code,
    };
    let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
    let parsed = match serde_json::from_str::<serde_json::Value>(text) {
        Ok(v) => document::clearance::parse(&v, clearance),
        Err(_) => document::parse(text).map(|d| (d, 0.0)),
    };
    let (doc, required) = match parsed {
        Ok(p) => p,
        Err(errors) => {
            let mut err = io::stderr().lock();
            for line in errors.lines_for(source) {
                let _ = writeln!(err, "{line}");
            }
            return ExitCode::from(BAD_INPUT);
        }
    };
    let mut bar = Progress::new(document::clearance::pair_count(&doc));
    let report = document::clearance::report(&doc, required, &mut |done, total| bar.update(done, total));
    bar.finish();
    let text = if json { format!("{}\n", report.to_json()) } else { report.to_table() };
    let mut out = io::stdout().lock();
    if let Err(e) = out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        eprintln!("bezclip: cannot write the report: {e}");
        return ExitCode::from(OUTPUT_FAILED);
    }
    if report.passes() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(TOO_CLOSE)
    }
}

/// A progress bar on standard error, drawn only when it is a terminal and
/// the run has lasted half a second, redrawn at most every 0.1 s.
struct Progress {
    on: bool,
    start: std::time::Instant,
    last: f64,
    drawn: bool,
}

impl Progress {
    fn new(total: usize) -> Self {
        use std::io::IsTerminal;
        Progress { on: total > 1 && io::stderr().is_terminal(), start: std::time::Instant::now(), last: 0.0, drawn: false }
    }

    fn update(&mut self, done: usize, total: usize) {
        let now = self.start.elapsed().as_secs_f64();
        if !self.on || now < 0.5 || (now - self.last < 0.1 && done < total) {
            return;
        }
        self.last = now;
        const WIDTH: usize = 30;
        let filled = WIDTH * done / total.max(1);
        eprint!("\rchecking pairs [{}{}] {done}/{total}", "#".repeat(filled), " ".repeat(WIDTH - filled));
        self.drawn = true;
    }

    fn finish(&self) {
        if self.drawn {
            eprint!("\r{}\r", " ".repeat(60));
        }
    }
}
