//! `foresight bench --quick`: a smoke run. It checks the JSON shape of BENCHMARKS.md and that
//! distance fields and per-update A* agree on every path length; it never checks a time.

use crate::util::*;

/// `foresight bench --quick` with `args` (a part, or none), its JSON report.
fn quick_bench(args: &[&str]) -> serde_json::Value {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("bench.json");
    let mut all = vec!["bench", "--quick"];
    all.extend_from_slice(args);
    let out_path = path_str(&out);
    all.extend(["--json", &out_path]);
    let o = foresight(&all);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap()
}

#[test]
fn bench_quick_has_the_issue_shape_and_fields_agree_with_astar() {
    let v = quick_bench(&[]);
    assert!(v["machine"]["cores"].as_u64().unwrap() >= 1);
    assert!(v["machine"]["cpu_model"].is_string());

    let rows = v["belief_update"].as_array().unwrap();
    assert!(!rows.is_empty());
    for r in rows {
        for key in ["map", "regions", "field_ns", "astar_ns", "ratio"] {
            assert!(!r[key].is_null(), "belief_update.{key} missing: {r}");
        }
        assert_eq!(r["lengths_agree"], true, "fields and A* disagree: {r}");
        assert!(r["paths_compared"].as_u64().unwrap() > 0);
    }

    let fb = &v["field_build"];
    for key in ["cells", "regions", "seconds", "bytes_per_free_cell_per_region"] {
        assert!(fb[key].is_number(), "field_build.{key} missing: {fb}");
    }
    assert!(fb["bytes_per_free_cell_per_region"].as_f64().unwrap() <= 2.0 + 1e-9, "{fb}");

    let z = &v["zenoh_latency"];
    for key in ["ours_p50_us", "ours_p99_us", "zenoh_p50_us", "zenoh_p99_us", "ratio_p50"] {
        assert!(z[key].is_number(), "zenoh_latency.{key} missing: {z}");
    }
    // Part 7: the viewers subscribed to all eight channels the view advertises, and the
    // reading one received messages; with the view off there is no viewer.
    let view = &v["view_latency"];
    for mode in ["off", "reading", "slow"] {
        assert!(view[mode]["p50_us"].is_number() && view[mode]["p99_us"].is_number(), "{view}");
    }
    assert_eq!(view["off"]["channels_subscribed"], 0, "{view}");
    assert_eq!(view["reading"]["channels_subscribed"], 8, "{view}");
    assert_eq!(view["slow"]["channels_subscribed"], 8, "{view}");
    assert!(view["reading"]["viewer_messages_per_detection"].as_f64().unwrap() > 0.0, "{view}");
    let ingest = v["ingest"].as_array().unwrap();
    assert_eq!(ingest.iter().map(|r| r["people"].as_u64().unwrap()).collect::<Vec<_>>(), [1, 100, 1000]);
    for r in ingest {
        assert!(r["per_second"].is_number() && r["zenoh_raw_per_second"].is_number(), "{r}");
        // Every detection took the tracker's full path: none was older than the last.
        assert_eq!(r["stale"], 0, "stale detections in the ingest part: {r}");
    }
    assert!(v["scale"]["cpu_share"].is_number() || v["scale"]["cpu_share"].is_null());
    assert!(v["scale"]["rss_mb"].is_number() || v["scale"]["rss_mb"].is_null());
    // The load generator ran as a separate process, and the node's beliefs and
    // placements reached its subscribers there.
    let load = &v["scale"]["load"];
    assert!(load["detections_sent_per_second"].as_f64().unwrap() > 0.0, "{load}");
    assert!(load["beliefs_received_per_second"].as_f64().unwrap() > 0.0, "{load}");
    assert!(load["placements_received_per_second"].as_f64().unwrap() > 0.0, "{load}");

    // Eq. 9 for the part's people, then the latency objective for them and ten times as many.
    let placement = v["placement"].as_array().unwrap();
    let rows: Vec<(&str, u64, u64)> = placement
        .iter()
        .map(|r| (r["objective"].as_str().unwrap(), r["people"].as_u64().unwrap(), r["robots"].as_u64().unwrap()))
        .collect();
    let people = rows[0].1;
    let want: Vec<(&str, u64, u64)> = [("eq9", people), ("latency", people), ("latency", 10 * people)]
        .into_iter()
        .flat_map(|(o, n)| [1, 10, 100].map(|m| (o, n, m)))
        .collect();
    assert_eq!(rows, want);
    assert!(placement.iter().all(|r| r["ms"].is_number()));
}

#[test]
fn bench_storage_quick_gives_the_same_beliefs_in_about_half_the_memory() {
    let v = quick_bench(&["--part", "storage"]);
    let s = &v["storage"];
    assert_eq!(s["same_beliefs"], true, "{s}");
    assert_eq!(s["byte_fields"], s["regions"], "every field of the 220 m floor in bytes: {s}");
    let (narrow, bytes) = (
        s["narrow_bytes_per_free_cell_per_region"].as_f64().unwrap(),
        s["byte_bytes_per_free_cell_per_region"].as_f64().unwrap(),
    );
    assert_eq!(narrow, 2.0, "{s}");
    // A byte a free cell, and 2 bytes per 8 × 8 block of cells (some blocks part walls).
    assert!((1.0..1.1).contains(&bytes), "{s}");
    for key in ["narrow_ms", "byte_ms", "narrow_build_s", "byte_build_s"] {
        assert!(s[key].is_number(), "storage.{key} missing: {s}");
    }
}

#[test]
fn bench_levels_quick_reports_the_building_and_its_small_overhead() {
    let v = quick_bench(&["--part", "levels"]);
    let l = &v["levels"];
    assert_eq!(l["levels"], 3, "{l}");
    assert_eq!(l["portals"], 2, "{l}");
    for key in ["first_belief_s", "building_belief_us", "level_belief_us"] {
        assert!(l[key].is_number(), "levels.{key} missing: {l}");
    }
    // Memory: one field per lift stop (2 lifts × 3 levels) beside the levels' region fields,
    // each no larger than a region's: the building adds at most 6 region fields' worth.
    let (levels, stops) = (l["level_field_bytes"].as_f64().unwrap(), l["stop_field_bytes"].as_f64().unwrap());
    let regions = l["regions"].as_f64().unwrap();
    assert!(stops <= 6.0 * levels / regions * 1.5 + 1.0, "{l}");
}
