//! Tests that cross the evaluation and the file formats.
use crate::behaviour::{default_behaviour, training_counts, TRAINING_TRANSITIONS};
use foresight_files::csv_tables;
use foresight_files::scenario::DEFAULT_MODEL_CSV;
use foresight_files::trajectories::{format_trajectories, parse_trajectories, HEADER};
use std::path::Path;

/// `config/interaction_model.csv` is exactly what the deterministic generator makes
/// from `config/behaviour.csv` (regenerate: `foresight eval --write-training-model FILE`).
#[test]
fn default_model_is_the_generated_one() {
    let generated = csv_tables::format_counts(&training_counts(&default_behaviour()));
    assert_eq!(DEFAULT_MODEL_CSV, generated);
    let total: u64 = csv_tables::parse_counts(Path::new("m"), &generated).unwrap().total();
    assert_eq!(total, TRAINING_TRANSITIONS as u64);
}

#[test]
fn round_trip_and_errors_name_the_line() {
    let floor = crate::testutil::corridor(&[("bed", 1.0), ("cup", 12.0)]);
    let s = &floor.scenario;
    let t = crate::walk::shortest_trajectory(&floor, "a".into(), 1, 0).unwrap();
    let text = format_trajectories(s, std::slice::from_ref(&t));
    let back = parse_trajectories(Path::new("t.csv"), &text, s).unwrap();
    assert_eq!(back.len(), 1);
    assert_eq!((back[0].start_object, back[0].goal_object, back[0].poses.len()), (Some(1), 0, t.poses.len()));
    assert!((back[0].poses[1].pose.x - t.poses[1].pose.x).abs() < 1e-3);
    let p = Path::new("t.csv");
    let head = HEADER.join(",");
    let err = |body: &str| parse_trajectories(p, &format!("{head}\n{body}"), s).unwrap_err().to_string();
    // Unobserved start is fine.
    assert!(parse_trajectories(p, &format!("{head}\nx,0,5,1,0,,o0\n"), s).unwrap()[0].start_object.is_none());
    let e = err("x,0,5,1,0,,o0\nx,1,6,1,0,,nope\n");
    assert!(e.contains("t.csv: line 3") && e.contains("nope"), "{e}");
    let e = err("x,0,5,1,NaN,,o0\n");
    assert!(e.contains("line 2") && e.contains("theta"), "{e}");
    let e = err("x,0,5,1,0,,o0\nx,0,6,1,0,,o0\n");
    assert!(e.contains("line 3") && e.contains("repeats"), "{e}");
    let e = err("x,0,500,1,0,,o0\n");
    assert!(e.contains("outside the map"), "{e}");
    let e = err("x,0,5,1,0,o1,o0\nx,1,6,1,0,,o0\n");
    assert!(e.contains("line 3") && e.contains("line 2"), "{e}");
    let e = parse_trajectories(p, "a,b\n", s).unwrap_err().to_string();
    assert!(e.contains("line 1") && e.contains("header"), "{e}");
}
