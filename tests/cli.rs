//! The command line as a user meets it: outputs on a small scenario, and every kind of
//! bad input exiting with code 2 and a message that names the file and what is wrong.

use crate::util::*;
use std::path::Path;

#[test]
fn regions_json_has_the_interfaces_shape() {
    let d = scenario_dir();
    let o = foresight(&["regions", &path_str(d.path()), "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let regions = v["regions"].as_array().unwrap();
    // Cup on table → one region; the bed 3 m away → another. Ids sorted by smallest object id.
    assert_eq!(regions.len(), 2);
    assert_eq!(regions[0]["id"], 0);
    assert_eq!(regions[0]["objects"], serde_json::json!(["bed_1"]));
    assert_eq!(regions[1]["objects"], serde_json::json!(["cup_1", "table_1"]));
    assert_eq!(regions[1]["classes"], serde_json::json!(["cup", "table"]));
    let bed_center = regions[0]["center"].as_array().unwrap();
    assert!((bed_center[0].as_f64().unwrap() - 4.0).abs() < 1e-6);
    assert_eq!(regions[0]["bbox"].as_array().unwrap().len(), 4);
}

#[test]
fn predict_json_ranks_regions_and_reports_paths() {
    let d = scenario_dir();
    // Standing left of the wall, facing up towards the door, after using the table.
    let o =
        foresight(&["predict", &path_str(d.path()), "--pose", "1.5,2.0,1.57", "--last-object", "table_1", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["last_region"], 1);
    let regions = v["regions"].as_array().unwrap();
    // The table's region is excluded (prior 0); the bed is the only candidate left.
    assert_eq!(regions[0]["id"], 0);
    assert!((regions[0]["probability"].as_f64().unwrap() - 1.0).abs() < 1e-9);
    // Through the door: longer than the straight line (2.5 m) by a detour over the top.
    let l = regions[0]["path_length_m"].as_f64().unwrap();
    assert!(l > 3.0 && l < 8.0, "{l}");
    for key in ["prior", "likelihood", "heading_error_rad"] {
        assert!(regions[0][key].is_number(), "{key}");
    }
    let probs: Vec<f64> = regions.iter().map(|r| r["probability"].as_f64().unwrap()).collect();
    assert!(probs.windows(2).all(|w| w[0] >= w[1]));
}

#[test]
fn render_writes_an_svg() {
    let d = scenario_dir();
    let out = d.path().join("belief.svg");
    let o = foresight(&["render", &path_str(d.path()), "--pose", "1.5,2.0,0", "--out", &path_str(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let svg = std::fs::read_to_string(&out).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("<polyline") && svg.contains("table_1"));
}

/// Runs `args` (with `{}` replaced by the scenario dir) and expects exit code 2 with
/// every one of `needles` in the message.
fn expect_error(dir: &Path, args: &[&str], needles: &[&str]) {
    let dir_s = path_str(dir);
    let args: Vec<String> = args.iter().map(|a| a.replace("{}", &dir_s)).collect();
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = foresight(&refs);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: message `{err}` should contain `{n}`");
    }
}

fn with_yaml(edit: impl Fn(&str) -> String, needles: &[&str]) {
    let d = scenario_dir();
    let p = d.path().join("map.yaml");
    let text = std::fs::read_to_string(&p).unwrap();
    std::fs::write(&p, edit(&text)).unwrap();
    expect_error(d.path(), &["regions", "{}"], needles);
}

#[test]
fn bad_map_yaml() {
    let d = tempfile::tempdir().unwrap();
    expect_error(d.path(), &["regions", "{}"], &["map.yaml", "cannot read"]);
    with_yaml(|t| t.replace("resolution: 0.1\n", ""), &["map.yaml", "missing key `resolution`"]);
    with_yaml(|t| t.replace("image: map.pgm\n", ""), &["map.yaml", "missing key `image`"]);
    with_yaml(|t| t.replace("resolution: 0.1", "resolution: 0"), &["map.yaml", "`resolution`"]);
    with_yaml(|t| t.replace("resolution: 0.1", "resolution: fine"), &["map.yaml", "`resolution`"]);
    with_yaml(|t| t.replace("occupied_thresh: 0.65", "occupied_thresh: 1.65"), &["map.yaml", "`occupied_thresh`"]);
    with_yaml(|t| t.replace("free_thresh: 0.196", "free_thresh: 0.9"), &["map.yaml", "`free_thresh`"]);
    with_yaml(|t| t.replace("origin: [0.0, 0.0, 0.0]", "origin: [0.0, 0.0, 0.0"), &["map.yaml", "malformed"]);
}

#[test]
fn bad_map_image() {
    let d = scenario_dir();
    std::fs::remove_file(d.path().join("map.pgm")).unwrap();
    expect_error(d.path(), &["regions", "{}"], &["map.pgm", "cannot read"]);
    let d = scenario_dir();
    let p = d.path().join("map.pgm");
    let bytes = std::fs::read(&p).unwrap();
    std::fs::write(&p, &bytes[..bytes.len() / 2]).unwrap();
    expect_error(d.path(), &["regions", "{}"], &["map.pgm", "image"]);
    std::fs::write(&p, b"this is not an image at all").unwrap();
    expect_error(d.path(), &["regions", "{}"], &["map.pgm", "image"]);
}

fn with_objects(text: &str, needles: &[&str]) {
    let d = scenario_dir();
    std::fs::write(d.path().join("objects.yaml"), text).unwrap();
    expect_error(d.path(), &["regions", "{}"], needles);
}

#[test]
fn bad_objects() {
    with_objects("objects:\n  - id: a\n    class: [unclosed\n", &["objects.yaml", "line"]);
    with_objects(&OBJECTS.replace("id: cup_1", "id: table_1"), &["objects.yaml", "`table_1`", "duplicate"]);
    with_objects(&OBJECTS.replace("x: 1.2", "x: .nan"), &["objects.yaml", "`cup_1`", "finite"]);
    with_objects(&OBJECTS.replace("x: 1.2", "x: .inf"), &["objects.yaml", "`cup_1`", "finite"]);
    with_objects(&OBJECTS.replace("width: 0.1", "width: -0.1"), &["objects.yaml", "`cup_1`", "negative"]);
    with_objects(&OBJECTS.replace("x: 4.0", "x: 40.0"), &["objects.yaml", "`bed_1`", "outside the map"]);
}

#[test]
fn bad_pose_and_last_object() {
    let d = scenario_dir();
    expect_error(d.path(), &["predict", "{}", "--pose", "100,1,0"], &["--pose", "outside the map"]);
    expect_error(d.path(), &["predict", "{}", "--pose", "1,1"], &["--pose", "three numbers"]);
    expect_error(d.path(), &["predict", "{}", "--pose", "1,x,0"], &["--pose", "`x` is not a number"]);
    expect_error(d.path(), &["predict", "{}", "--pose", "1,1,0", "--last-object", "sofa_9"], &["`sofa_9`"]);
    let o = foresight(&["predict", &path_str(d.path())]);
    assert_eq!(o.status.code(), Some(2), "a missing --pose is a usage error");
}

#[test]
fn bad_model_file_names_the_line() {
    let d = scenario_dir();
    std::fs::write(d.path().join("interaction_model.csv"), "from,to,count\ncup,table,three\n").unwrap();
    expect_error(d.path(), &["regions", "{}"], &["interaction_model.csv", "line 2", "three"]);
}

#[test]
fn shared_maps_load_and_predict() {
    for name in ["tb3_house", "aws_small_house", "aws_hospital", "servicesim_office"] {
        let Some(dir) = shared_map(name) else { return };
        let o = foresight(&["regions", &path_str(&dir), "--json"]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
        assert!(!v["regions"].as_array().unwrap().is_empty(), "{name}");
    }
}

#[test]
fn builtin_demo_works_from_any_directory() {
    let elsewhere = tempfile::tempdir().unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_foresight"))
        .current_dir(elsewhere.path())
        .args(["regions", "demo", "--json"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let n = v["regions"].as_array().unwrap().len();
    assert!((10..=30).contains(&n), "{n} regions in the demo building");
}

#[test]
fn the_log_is_plain_text_when_not_on_a_terminal() {
    // stderr is a pipe here: the log lines must carry no ANSI colour codes.
    let o = foresight(&["demo", "--seconds", "1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let log = stderr(&o);
    assert!(log.contains(" INFO "), "the demo logs at info level: {log}");
    assert!(!log.contains('\u{1b}'), "escape codes in a piped log: {log:?}");
}
