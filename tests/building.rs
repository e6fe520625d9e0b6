//! The commands on Open-RMF buildings (`../shared/maps/rmf_hotel`, `rmf_clinic`; skipped
//! with a message where they are absent): one level as `DIR@LEVEL` wherever a scenario
//! directory goes, the whole building for `regions` and `eval`.

use crate::util::{foresight, path_str, shared_building, stderr, stdout};
use serde_json::Value;

#[test]
fn a_whole_buildings_regions_are_every_levels_with_their_level_and_the_lifts() {
    let Some(dir) = shared_building("rmf_hotel") else { return };
    let out = foresight(&["regions", &path_str(&dir), "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: Value = serde_json::from_str(&stdout(&out)).unwrap();
    let regions = v["regions"].as_array().unwrap();
    let mut total = 0;
    for level in ["L1", "L2", "L3"] {
        // The level alone, as its own scenario: the same regions, in the same order.
        let one = foresight(&["regions", &format!("{}@{level}", path_str(&dir)), "--json"]);
        assert!(one.status.success(), "{}", stderr(&one));
        let one: Value = serde_json::from_str(&stdout(&one)).unwrap();
        let here: Vec<&Value> = regions.iter().filter(|r| r["level"] == level).collect();
        let alone = one["regions"].as_array().unwrap();
        assert_eq!(here.len(), alone.len(), "{level}");
        for (a, b) in here.iter().zip(alone) {
            assert_eq!(b["level"], level, "a level's regions name it");
            assert_eq!(a["objects"], b["objects"]);
            assert_eq!(a["level_region"], b["id"]);
            assert_eq!(a["id"].as_u64().unwrap(), total + b["id"].as_u64().unwrap());
        }
        total += alone.len() as u64;
    }
    assert_eq!(regions.len() as u64, total);
    let lifts: Vec<(&str, Vec<&str>)> = v["portals"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            (p["name"].as_str().unwrap(), p["levels"].as_array().unwrap().iter().map(|l| l.as_str().unwrap()).collect())
        })
        .collect();
    assert_eq!(lifts, vec![("Lift1", vec!["L1", "L2", "L3"]), ("Lift2", vec!["L1", "L2", "L3"])]);
    let bad = foresight(&["regions", &format!("{}@L9", path_str(&dir))]);
    assert!(!bad.status.success() && stderr(&bad).contains("no level `L9` (levels: L1, L2, L3)"), "{}", stderr(&bad));
}

#[test]
fn a_level_renders_and_predicts_like_a_scenario_directory() {
    let Some(dir) = shared_building("rmf_clinic") else { return };
    let out_dir = tempfile::tempdir().unwrap();
    let png = out_dir.path().join("l2.png");
    let level = format!("{}@L2", path_str(&dir));
    let out = foresight(&["render", &level, "--out", &path_str(&png)]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
    // At the nurses' station of L2, facing east.
    let out = foresight(&["predict", &level, "--pose", "30.0,-25.0,0.0", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: Value = serde_json::from_str(&stdout(&out)).unwrap();
    let total: f64 = v["regions"].as_array().unwrap().iter().map(|r| r["probability"].as_f64().unwrap()).sum();
    assert!((total - 1.0).abs() < 1e-9, "{v}");
}

#[test]
fn eval_across_the_hotels_levels_scores_the_building_belief_above_a_per_level_one() {
    let Some(dir) = shared_building("rmf_hotel") else { return };
    let json = tempfile::NamedTempFile::new().unwrap();
    let out = foresight(&["eval", &path_str(&dir), "--walks", "120", "--json", &path_str(json.path())]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: Value = serde_json::from_str(&std::fs::read_to_string(json.path()).unwrap()).unwrap();
    let report = &v["buildings"][0]["report"];
    assert_eq!(report["walks"], 120);
    assert!(report["cross_level_walks"].as_u64().unwrap() > 0, "{report}");
    let score = |method: &str, slice: &str, metric: &str| report["scores"][method][slice][metric].as_f64().unwrap();
    for slice in ["building", "level L1", "level L2", "level L3", "same-level walks", "cross-level walks"] {
        let n = report["scores"]["regions-building"][slice]["predictions"].as_u64().unwrap();
        assert!(n > 0, "{slice}");
    }
    // A per-level deployment never predicts another level's goal before the ride.
    assert_eq!(score("regions-level", "cross-level walks, before the ride", "accuracy"), 0.0);
    assert!(
        score("regions-building", "cross-level walks", "accuracy")
            > score("regions-level", "cross-level walks", "accuracy")
    );
    assert!(score("regions-building", "building", "accuracy") >= score("regions-level", "building", "accuracy"));
    assert!(score("regions-building", "building", "accuracy") > score("nearest-goal", "building", "accuracy"));
    assert!(score("regions-building", "building", "accuracy") > score("prior-only", "building", "accuracy"));
}

#[test]
fn a_level_is_recorded_with_its_building_and_replays_to_identical_rounds() {
    let Some(dir) = shared_building("rmf_hotel") else { return };
    let out_dir = tempfile::tempdir().unwrap();
    let file = out_dir.path().join("hotel.mcap");
    let level = format!("{}@L1", path_str(&dir));
    let out = foresight(&[
        "demo",
        "--scenario",
        &level,
        "--seconds",
        "4",
        "--people",
        "2",
        "--no-foxglove",
        "--record",
        &path_str(&file),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    // The recording carries the level's map and objects: replay needs nothing else.
    let out = foresight(&["replay", &path_str(&file)]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out) + &stderr(&out);
    let line =
        text.lines().find(|l| l.starts_with("rounds with outputs identical")).unwrap_or_else(|| panic!("{text}"));
    let counts: Vec<&str> = line.split(": ").nth(1).unwrap().split(';').next().unwrap().split(" of ").collect();
    assert_eq!(counts[0].trim(), counts[1].trim(), "{line}");
}
