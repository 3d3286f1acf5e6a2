//! `bezclip bounce`: the bundled scene runs and its contacts lie where a
//! ball of the given radius touches the obstacles; bad scenes exit 2 with
//! one line per problem.

use std::path::PathBuf;
use std::process::Command;

fn bezclip() -> Command {
    Command::new(env!("CARGO_BIN_EXE_bezclip"))
}

fn repo_file(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..").join(name)
}

#[test]
fn the_bundled_scene_bounces_on_the_bump_and_the_floor() {
    let o = bezclip().args(["bounce", repo_file("examples/bounce_bump.json").to_str().unwrap()]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let contacts = v["contacts"].as_array().unwrap();
    assert!(contacts.len() >= 2);
    let names: Vec<&str> = contacts.iter().map(|c| c["obstacle"].as_str().unwrap()).collect();
    assert!(names.contains(&"bump") && names.contains(&"floor"), "{names:?}");
    for c in contacts {
        let p = |k: &str| -> Vec<f64> { c[k].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect() };
        let (center, at) = (p("center"), p("at"));
        let d = center.iter().zip(&at).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt();
        assert!((d - 0.1).abs() <= 2e-9, "contact at distance {d} from the center");
        if c["obstacle"] == "floor" {
            assert!((at[2] + 0.5).abs() <= 1e-9);
        }
    }
    // The trajectory is time-ordered samples [t, x, y, z].
    let traj = v["trajectory"].as_array().unwrap();
    assert!(traj.len() > 10);
    let times: Vec<f64> = traj.iter().map(|s| s[0].as_f64().unwrap()).collect();
    assert!(times.windows(2).all(|w| w[0] < w[1]));
}

#[test]
fn a_bad_scene_exits_2_naming_each_place() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let path = dir.join(format!("bounce-bad-{}.json", std::process::id()));
    std::fs::write(
        &path,
        r#"{ "version": 1, "shapes": {}, "bounce": { "radius": 0, "from": [0, 0, 1], "velocity": [1, 0, 0], "obstacles": [] } }"#,
    )
    .unwrap();
    let o = bezclip().args(["bounce", path.to_str().unwrap()]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(o.stdout.is_empty());
    let err = String::from_utf8(o.stderr).unwrap();
    assert!(err.lines().next().unwrap().starts_with("bounce.radius: "), "{err}");
}
