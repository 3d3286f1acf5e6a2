//! `bezclip render`: the PNG it writes is decoded here and checked pixel by
//! pixel against the scene's closed form (which pixels' rays meet the
//! ball), and bad scenes exit 2 naming the place.

use std::path::PathBuf;
use std::process::Command;

fn bezclip() -> Command {
    Command::new(env!("CARGO_BIN_EXE_bezclip"))
}

fn path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("render-{}-{name}", std::process::id()))
}

const SCENE: &str = r#"{ "version": 1,
  "shapes": { "ball": { "type": "sphere", "center": [0.5, 0, 0], "radius": 1 },
              "floor": { "type": "bezier_surface", "points": [[[-3, -3, -1.5], [-3, 3, -1.5]], [[3, -3, -1.5], [3, 3, -1.5]]] } },
  "queries": [],
  "camera": { "eye": [0, 0, 6], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov_deg": 40, "width": 80, "height": 60 } }"#;

/// Decodes an 8-bit RGB PNG.
fn decode(p: &PathBuf) -> (usize, usize, Vec<u8>) {
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(p).unwrap()));
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (info.width as usize, info.height as usize, buf)
}

#[test]
fn the_picture_shows_the_ball_where_its_rays_meet_it_and_background_elsewhere() {
    let scene = path("scene.json");
    std::fs::write(&scene, SCENE).unwrap();
    let out = path("out.png");
    let o = bezclip().args(["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap()]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (w, h, rgb) = decode(&out);
    assert_eq!((w, h), (80, 60));
    let px = |i: usize, j: usize| [rgb[3 * (j * w + i)], rgb[3 * (j * w + i) + 1], rgb[3 * (j * w + i) + 2]];
    let background = px(0, 0);
    // The pinhole model: pixel (i, j) looks along (x, y, -1) with
    // x = (2(i + 1/2)/w - 1)·tan(20°)·w/h, y = (1 - 2(j + 1/2)/h)·tan(20°).
    let t = 20f64.to_radians().tan();
    let (mut ball, mut floor, mut sky) = (0, 0, 0);
    for j in 0..h {
        for i in 0..w {
            let x = (2.0 * (i as f64 + 0.5) / w as f64 - 1.0) * t * w as f64 / h as f64;
            let y = (1.0 - 2.0 * (j as f64 + 0.5) / h as f64) * t;
            let n = (x * x + y * y + 1.0).sqrt();
            let d = [x / n, y / n, -1.0 / n];
            // Distance from the center (0.5, 0, 0) to the line eye + s·d, eye = (0, 0, 6).
            let w0 = [-0.5, 0.0, 6.0];
            let s = -(w0[0] * d[0] + w0[1] * d[1] + w0[2] * d[2]);
            let foot = [w0[0] + s * d[0], w0[1] + s * d[1], w0[2] + s * d[2]];
            let gap = (foot[0] * foot[0] + foot[1] * foot[1] + foot[2] * foot[2]).sqrt() - 1.0;
            // Where the ray meets the floor z = -1.5: at 7.5 / |d_z| along it.
            let fx = 7.5 * x;
            let fy = 7.5 * y;
            let on_floor = fx.abs() < 3.0 - 0.1 && fy.abs() < 3.0 - 0.1;
            let off_floor = fx.abs() > 3.0 + 0.1 || fy.abs() > 3.0 + 0.1;
            let p = px(i, j);
            if gap < -0.02 {
                assert_ne!(p, background, "pixel ({i}, {j}) should show the ball");
                ball += 1;
            } else if gap > 0.02 && on_floor {
                assert_ne!(p, background, "pixel ({i}, {j}) should show the floor");
                floor += 1;
            } else if gap > 0.02 && off_floor {
                assert_eq!(p, background, "pixel ({i}, {j}) should be background");
                sky += 1;
            }
        }
    }
    assert!(ball > 300 && floor > 300 && sky > 300, "{ball} {floor} {sky}");
    // The ball and the floor get different colours.
    assert_ne!(px(40, 30), px(2, 30));
}

#[test]
fn intersection_curves_are_drawn_over_the_picture() {
    // The floor raised to z = 0 cuts the ball in the circle of radius 1 about (0.5, 0, 0).
    let scene = SCENE
        .replace("-1.5", "0")
        .replace(r#""queries": []"#, r#""queries": [{ "id": "c", "op": "intersect", "a": "floor", "b": "ball" }]"#);
    let (sp, out) = (path("curve.json"), path("curve.png"));
    std::fs::write(&sp, scene).unwrap();
    let o = bezclip().args(["render", sp.to_str().unwrap(), "-o", out.to_str().unwrap()]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (w, _, rgb) = decode(&out);
    // The circle's point (1.5, 0, 0) as seen from (0, 0, 6): x = 1.5/6 → column (x/(t·4/3) + 1)·40.
    let t = 20f64.to_radians().tan();
    let col = ((0.25 / (t * 4.0 / 3.0) + 1.0) * 40.0) as usize;
    let red = (col.saturating_sub(2)..=col + 2).any(|i| {
        (28..=31).any(|j| {
            let k = 3 * (j * w + i);
            rgb[k] > 150 && rgb[k + 1] < 80 && rgb[k + 2] < 80
        })
    });
    assert!(red, "no red curve pixel near column {col}");
}

#[test]
fn a_bad_camera_exits_2_naming_the_place() {
    let scene = SCENE.replace(r#""fov_deg": 40"#, r#""fov_deg": 200"#).replace(r#""width": 80"#, r#""width": 0"#);
    let sp = path("bad.json");
    std::fs::write(&sp, scene).unwrap();
    let out = path("bad.png");
    let o = bezclip().args(["render", sp.to_str().unwrap(), "-o", out.to_str().unwrap()]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.lines().any(|l| l.starts_with("camera.fov_deg: ")), "{err}");
    assert!(err.lines().any(|l| l.starts_with("camera.width: ")), "{err}");
    assert!(!out.exists());
    let o = bezclip().args(["render", sp.to_str().unwrap()]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
}
