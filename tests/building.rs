//! The commands on buildings: Open-RMF's (`../shared/maps/rmf_hotel`, `rmf_clinic`; skipped
//! with a message where they are absent) and foresight's own `building.yaml` (made here):
//! one level as `DIR@LEVEL` wherever a scenario directory goes, the whole building for
//! `regions`, `predict` and `eval`.

use crate::util::{foresight, path_str, shared_building, stderr, stdout, write_scenario};
use serde_json::Value;
use std::path::Path;

/// Foresight's own building in `dir`: level L1 the little two-room scenario
/// (`write_scenario`: table, cup, bed), level L2 four metres up the tests' room (bed,
/// refrigerator, sofa, table), a lift at (1.5, 3.0) on both (10 s wait, 5 s a level:
/// 12 m + 6 m of walking at 1.2 m/s), stairs in a corner (30 m a level). The room's model
/// is the building's, beside `building.yaml`.
fn write_own_building(dir: &Path) {
    std::fs::create_dir_all(dir.join("small")).unwrap();
    std::fs::create_dir_all(dir.join("room")).unwrap();
    write_scenario(&dir.join("small"));
    foresight_testkit::write_room(&dir.join("room"));
    std::fs::rename(dir.join("room/interaction_model.csv"), dir.join("interaction_model.csv")).unwrap();
    std::fs::write(
        dir.join("building.yaml"),
        "levels:
  - {name: L1, elevation: 0.0, dir: small}
  - {name: L2, elevation: 4.0, dir: room}
portals:
  - name: lift
    kind: lift
    stops: [{level: L1, x: 1.5, y: 3.0}, {level: L2, x: 1.5, y: 3.0}]
    wait_s: 10
    s_per_level: 5
  - name: stairs
    kind: stairs
    stops: [{level: L1, x: 0.6, y: 0.6}, {level: L2, x: 0.6, y: 0.6}]
    m_per_level: 30
",
    )
    .unwrap();
}

#[test]
fn foresights_own_building_yaml_is_a_building_its_paths_through_the_lift() {
    let site = tempfile::tempdir().unwrap();
    write_own_building(site.path());
    let dir = path_str(site.path());
    let json = |args: &[&str]| -> Value {
        let out = foresight(args);
        assert!(out.status.success(), "{args:?}: {}", stderr(&out));
        serde_json::from_str(&stdout(&out)).unwrap()
    };
    // regions: each level's regions in turn, named by level; each level alone (DIR@LEVEL)
    // is its directory read as a scenario.
    let whole = json(&["regions", &dir, "--json"]);
    let regions = whole["regions"].as_array().unwrap();
    for (level, alone) in [("L1", "small"), ("L2", "room")] {
        let here: Vec<&Value> = regions.iter().filter(|r| r["level"] == level).collect();
        let as_level = json(&["regions", &format!("{dir}@{level}"), "--json"]);
        let as_dir = json(&["regions", &path_str(&site.path().join(alone)), "--json"]);
        let objects = |v: &Value| -> Vec<Value> {
            v["regions"].as_array().unwrap().iter().map(|r| r["objects"].clone()).collect()
        };
        assert_eq!(objects(&as_level), objects(&as_dir), "{level}");
        assert_eq!(here.iter().map(|r| r["objects"].clone()).collect::<Vec<_>>(), objects(&as_dir), "{level}");
        assert!(as_level["regions"].as_array().unwrap().iter().all(|r| r["level"] == level));
    }
    let portals: Vec<(&str, &str, f64, f64)> = whole["portals"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            (
                p["name"].as_str().unwrap(),
                p["kind"].as_str().unwrap(),
                p["board_cost_m"].as_f64().unwrap(),
                p["per_level_cost_m"].as_f64().unwrap(),
            )
        })
        .collect();
    assert_eq!(portals, vec![("lift", "lift", 12.0, 6.0), ("stairs", "stairs", 0.0, 30.0)]);

    // predict at the lift on L1: a region of L2 is the ride (12 m + 6 m) plus the walk from
    // the lift on L2, which the room alone gives (the stairs are longer from here).
    let building = json(&["predict", &dir, "--level", "L1", "--pose", "1.5,3.0,0.0", "--json"]);
    let room = json(&["predict", &path_str(&site.path().join("room")), "--pose", "1.5,3.0,0.0", "--json"]);
    let length = |v: &Value, id: u64| {
        v["regions"].as_array().unwrap().iter().find(|r| r["id"] == id).unwrap()["path_length_m"].as_f64().unwrap()
    };
    let upstairs: Vec<&Value> = building["regions"].as_array().unwrap().iter().filter(|r| r["level"] == "L2").collect();
    assert_eq!(upstairs.len(), room["regions"].as_array().unwrap().len());
    for r in upstairs {
        let local = r["level_region"].as_u64().unwrap();
        let expected = 18.0 + length(&room, local);
        assert!((r["path_length_m"].as_f64().unwrap() - expected).abs() < 1e-9, "{r} against {expected}");
    }
    let total: f64 = building["regions"].as_array().unwrap().iter().map(|r| r["probability"].as_f64().unwrap()).sum();
    assert!((total - 1.0).abs() < 1e-9, "{building}");
    // The last object may be on another level.
    let after =
        json(&["predict", &dir, "--level", "L1", "--pose", "1.5,3.0,0.0", "--last-object", "sofa_1@L2", "--json"]);
    let sofa = regions.iter().find(|r| r["level"] == "L2" && r["objects"][0] == "sofa_1").unwrap();
    assert_eq!(after["last_region"], sofa["id"]);

    // render: both levels side by side, each as it is drawn alone, 20 px apart; the
    // levels' shares of the belief add up to one.
    let png_size = |args: &[&str]| {
        let out = foresight(args);
        assert!(out.status.success(), "{args:?}: {}", stderr(&out));
        let bytes = std::fs::read(args[args.len() - 1]).unwrap();
        assert!(bytes.starts_with(b"\x89PNG"));
        (u32::from_be_bytes(bytes[16..20].try_into().unwrap()), u32::from_be_bytes(bytes[20..24].try_into().unwrap()))
    };
    let picture = |name: &str| path_str(&site.path().join(name));
    let both = png_size(&["render", &dir, "--level", "L1", "--pose", "1.5,3.0,0.0", "--out", &picture("both.png")]);
    let l1 = png_size(&["render", &format!("{dir}@L1"), "--out", &picture("l1.png")]);
    let l2 = png_size(&["render", &format!("{dir}@L2"), "--out", &picture("l2.png")]);
    assert_eq!(both, (l1.0 + 20 + l2.0, l1.1.max(l2.1)));
    let out = foresight(&["render", &dir, "--level", "L1", "--pose", "1.5,3.0,0.0", "--out", &picture("both.svg")]);
    assert!(out.status.success(), "{}", stderr(&out));
    let svg = std::fs::read_to_string(site.path().join("both.svg")).unwrap();
    let share = |level: &str| -> f64 {
        let title = format!("level {level}: ");
        let at = svg.find(&title).unwrap_or_else(|| panic!("no title of {level}")) + title.len();
        svg[at..].split(' ').next().unwrap().parse().unwrap()
    };
    assert!((share("L1") + share("L2") - 1.0).abs() <= 0.011, "{} + {}", share("L1"), share("L2"));

    // eval: walks to the classes only L2 has ride the lift.
    let out_json = site.path().join("eval.json");
    let out = foresight(&["eval", &dir, "--walks", "40", "--json", &path_str(&out_json)]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&out_json).unwrap()).unwrap();
    assert!(v["buildings"][0]["report"]["cross_level_walks"].as_u64().unwrap() > 0, "{v}");
}

#[test]
fn a_mistake_in_a_building_yaml_is_named_by_every_command_that_reads_it() {
    let site = tempfile::tempdir().unwrap();
    write_own_building(site.path());
    let file = site.path().join("building.yaml");
    let text = std::fs::read_to_string(&file).unwrap().replace("{level: L2, x: 0.6", "{level: L3, x: 0.6");
    std::fs::write(&file, text).unwrap();
    let dir = path_str(site.path());
    for args in [
        vec!["regions", dir.as_str()],
        vec!["predict", dir.as_str(), "--pose", "1,1,0"],
        vec!["render", dir.as_str(), "--out", "x.svg"],
    ] {
        let out = foresight(&args);
        let err = stderr(&out);
        assert!(!out.status.success(), "{args:?}");
        assert!(err.contains("building.yaml: portals[1].stops[1].level: no level `L3` in levels"), "{args:?}: {err}");
    }
    // A level's own model is refused, not ignored.
    std::fs::write(site.path().join("building.yaml"), "levels:\n  - {name: L1, dir: room}\n").unwrap();
    std::fs::copy(site.path().join("interaction_model.csv"), site.path().join("room/interaction_model.csv")).unwrap();
    let out = foresight(&["regions", &dir]);
    assert!(!out.status.success() && stderr(&out).contains("has a model of its own"), "{}", stderr(&out));
}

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
fn eval_across_the_hotels_levels_scores_table_1_and_the_building_belief_above_a_per_level_one() {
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
    // Table 1's rows across levels: every method predicts at every pose of every walk.
    let predictions = score("regions-building", "building", "predictions");
    for method in ["objects-building", "objects-building-unobserved", "trajectory-hmm", "regions-building-last-object"]
    {
        assert_eq!(score(method, "building", "predictions"), predictions, "{method}");
    }
    assert_eq!(report["training_walks"], 90, "30 per level");
    // The hotel's regions mix classes (a toilet and its basin): the prior given the last
    // object's class names the goal more often than Eq. (1) given its whole region.
    assert!(
        score("regions-building-last-object", "building", "accuracy")
            > score("regions-building", "building", "accuracy")
    );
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

#[test]
fn the_shipped_two_floor_demo_is_the_demo_building_twice_joined_by_a_lift_and_stairs() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/config/demo_two_floors");
    let out = foresight(&["regions", dir, "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let whole: Value = serde_json::from_str(&stdout(&out)).unwrap();
    let out = foresight(&["regions", "demo", "--json"]);
    let demo: Value = serde_json::from_str(&stdout(&out)).unwrap();
    let objects = |regions: Vec<&Value>| -> Vec<Value> { regions.iter().map(|r| r["objects"].clone()).collect() };
    let demo_objects = objects(demo["regions"].as_array().unwrap().iter().collect());
    for level in ["G", "F1"] {
        let here = whole["regions"].as_array().unwrap().iter().filter(|r| r["level"] == level).collect();
        assert_eq!(objects(here), demo_objects, "{level}");
    }
    let kinds: Vec<&str> = whole["portals"].as_array().unwrap().iter().map(|p| p["kind"].as_str().unwrap()).collect();
    assert_eq!(kinds, ["lift", "stairs"]);
}

#[test]
fn day_on_a_whole_building_runs_each_policy_with_and_without_lift_riders() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/config/demo_two_floors");
    let json = tempfile::NamedTempFile::new().unwrap();
    let args = ["day", dir, "--people", "3", "--robots", "2", "--hours", "0.2", "--json", &path_str(json.path())];
    let out = foresight(&args);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: Value = serde_json::from_str(&std::fs::read_to_string(json.path()).unwrap()).unwrap();
    let run = &v["buildings"][0]["runs"][0];
    assert_eq!((run["people"].as_u64(), run["robots"].as_u64()), (Some(3), Some(2)));
    let policies = run["policies"].as_object().unwrap();
    let names: Vec<&str> = policies.keys().map(String::as_str).collect();
    assert_eq!(names, ["latency", "latency-lifts", "reactive", "reactive-lifts"]);
    for (name, summary) in policies {
        // Every policy sees the same day: the same people's arrivals, give or take the ones
        // still open at its end.
        let closed = summary["arrivals"].as_u64().unwrap() + summary["open_at_end"].as_u64().unwrap();
        assert!(closed > 5, "{name}: {summary}");
        assert!(summary["unserved"].as_u64().unwrap() <= summary["arrivals"].as_u64().unwrap(), "{name}");
    }
    assert!(stdout(&out).contains("latency-lifts"), "the table names the policies");
    // The one-level policies that have no building form are refused by name.
    let out = foresight(&["day", dir, "--policy", "oracle", "--hours", "0.01"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("--policy oracle") && stderr(&out).contains("reactive"), "{}", stderr(&out));
    // So are the one-level days' flags.
    let out = foresight(&["day", dir, "--false-rate", "0.1", "--hours", "0.01"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("--false-rate"), "{}", stderr(&out));
}

#[test]
fn a_predictor_of_part_of_a_building_refuses_to_record_saying_why() {
    let dir = tempfile::tempdir().unwrap();
    let building = foresight_testkit::workspace_root().join("config/demo_two_floors");
    let config = dir.path().join("foresight.toml");
    let text = format!(
        "[scenario]\ndir = \"{}\"\nlevels = [\"F1\"]\n[zenoh]\nlisten = [\"tcp/127.0.0.1:0\"]\n",
        building.display()
    );
    std::fs::write(&config, text).unwrap();
    let record = dir.path().join("f1.mcap");
    let out = foresight(&["run", "--config", &path_str(&config), "--record", &path_str(&record)]);
    assert!(!out.status.success());
    let e = stderr(&out);
    assert!(e.contains("serves part of a building") && e.contains("foresight.toml"), "{e}");
    assert!(!record.exists());
}
