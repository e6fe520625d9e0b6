//! foresight's LCM types against lcm-gen's own code: lcm-gen (from the `lcm` wheel)
//! generates Python classes from `lcm/foresight.lcm`; they must decode foresight's bytes
//! to the same fields, compute the same fingerprints and re-encode byte for byte.

use foresight_lcm::types::*;
use foresight_testkit::{python, workspace_root};
use serde_json::{json, Value};
use std::io::Write;
use std::process::{Command, Stdio};

fn pose(x: f64, y: f64, theta: f64) -> Pose2d {
    Pose2d { x, y, theta }
}
fn p(v: Pose2d) -> Value {
    json!({"x": v.x, "y": v.y, "theta": v.theta})
}

#[test]
fn lcm_gen_decodes_and_re_encodes_every_type_identically() {
    let Some(python) = python() else { return };
    let root = workspace_root();
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(python.with_file_name("lcm-gen"))
        .arg("--python")
        .arg("--ppath")
        .arg(dir.path())
        .arg(root.join("lcm/foresight.lcm"))
        .output()
        .unwrap();
    assert!(out.status.success(), "lcm-gen: {}", String::from_utf8_lossy(&out.stderr));

    // Each with a level (the detection's empty, as a sender's that names none).
    let robot = RobotState {
        utime: 1_700_000_000_000_001,
        robot_id: "r1".into(),
        pose: pose(1.0, -2.5, 0.5),
        available: true,
        level: "L1".into(),
    };
    let placement = Placement {
        utime: 42,
        robot_id: "robot_b".into(),
        target: pose(3.25, 4.0, -1.0),
        expected_distance_m: 2.75,
        person_ids: vec!["alice".into(), "bob".into()],
        level: "L2".into(),
    };
    let detection = Detection {
        utime: 7,
        sensor_id: "cam1".into(),
        sensor_pose: pose(0.5, 0.25, 3.0),
        person_id: "p".into(),
        bearing: -0.125,
        range: Some(2.5),
        body_yaw: None,
        confidence: 0.75,
        level: String::new(),
    };
    let range = RangeReading {
        utime: -3,
        sensor_id: "laser".into(),
        sensor_pose: pose(1.0, 1.0, 1.0),
        person_id: "p".into(),
        bearing: 0.5,
        range: 1.5,
        level: "B1".into(),
    };
    let interaction = Interaction {
        utime: 9,
        sensor_id: "cam".into(),
        person_id: "p".into(),
        object_id: String::new(),
        object_class: "cup".into(),
        position: pose(2.0, 3.0, 0.0),
        level: "L1".into(),
    };
    let belief = GoalBelief {
        utime: 11,
        person_id: "p".into(),
        person_pose: pose(1.0, 2.0, 3.0),
        last_region_id: Some(4),
        regions: (0..500)
            .map(|i| RegionProbability { region_id: i, probability: f64::from(500 - i) / 1024.0 })
            .collect(),
        level: "level_3".into(),
    };
    let pose_only = pose(1.5, 2.5, 3.5);
    struct Case {
        name: &'static str,
        fingerprint: u64,
        bytes: Vec<u8>,
        fields: Value,
    }
    let cases = vec![
        Case {
            name: "robot_state_t",
            fingerprint: RobotState::FINGERPRINT,
            bytes: robot.encode(),
            fields: json!({"utime": robot.utime, "robot_id": "r1", "pose": p(robot.pose), "available": true, "level": "L1"}),
        },
        Case {
            name: "placement_t",
            fingerprint: Placement::FINGERPRINT,
            bytes: placement.encode(),
            fields: json!({"utime": 42, "robot_id": "robot_b", "target": p(placement.target), "expected_distance_m": 2.75, "num_people": 2, "person_ids": ["alice", "bob"], "level": "L2"}),
        },
        Case {
            name: "detection_t",
            fingerprint: Detection::FINGERPRINT,
            bytes: detection.encode(),
            fields: json!({"utime": 7, "sensor_id": "cam1", "sensor_pose": p(detection.sensor_pose), "person_id": "p", "bearing": -0.125, "has_range": true, "range": 2.5, "has_body_yaw": false, "body_yaw": 0.0, "confidence": 0.75, "level": ""}),
        },
        Case {
            name: "range_reading_t",
            fingerprint: RangeReading::FINGERPRINT,
            bytes: range.encode(),
            fields: json!({"utime": -3, "sensor_id": "laser", "sensor_pose": p(range.sensor_pose), "person_id": "p", "bearing": 0.5, "range": 1.5, "level": "B1"}),
        },
        Case {
            name: "interaction_t",
            fingerprint: Interaction::FINGERPRINT,
            bytes: interaction.encode(),
            fields: json!({"utime": 9, "sensor_id": "cam", "person_id": "p", "object_id": "", "object_class": "cup", "position": p(interaction.position), "level": "L1"}),
        },
        Case {
            name: "goal_belief_t",
            fingerprint: GoalBelief::FINGERPRINT,
            bytes: belief.encode(),
            fields: json!({"utime": 11, "person_id": "p", "person_pose": p(belief.person_pose), "has_last_region": true, "last_region_id": 4, "num_regions": 500,
                "regions": belief.regions.iter().map(|r| json!({"region_id": r.region_id, "probability": r.probability})).collect::<Vec<_>>(),
                "level": "level_3"}),
        },
        Case {
            name: "pose2d_t",
            fingerprint: Pose2d::FINGERPRINT,
            bytes: {
                let mut b = Pose2d::FINGERPRINT.to_be_bytes().to_vec();
                b.extend([1.5f64, 2.5, 3.5].iter().flat_map(|v| v.to_be_bytes()));
                b
            },
            fields: p(pose_only),
        },
    ];
    let mut child = Command::new(&python)
        .arg(root.join("tests/python/lcm_gen_check.py"))
        .arg(dir.path())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    {
        let mut stdin = child.stdin.take().unwrap();
        for c in &cases {
            let hex: String = c.bytes.iter().map(|b| format!("{b:02x}")).collect();
            writeln!(stdin, "{} {hex}", c.name).unwrap();
        }
    }
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let lines: Vec<Value> = out
        .stdout
        .split(|&b| b == b'\n')
        .filter(|l| !l.is_empty())
        .map(|l| serde_json::from_slice(l).unwrap())
        .collect();
    assert_eq!(lines.len(), cases.len());
    for (c, got) in cases.iter().zip(&lines) {
        assert_eq!(got["type"], c.name);
        assert_eq!(got["fingerprint"], format!("{:016x}", c.fingerprint), "{}", c.name);
        // Values exactly representable in binary, so that JSON carries them exactly.
        assert!(got["fields"] == c.fields, "{}: lcm-gen decoded {} , expected {}", c.name, got["fields"], c.fields);
        let hex: String = c.bytes.iter().map(|b| format!("{b:02x}")).collect();
        assert_eq!(got["reencoded"], hex, "{}", c.name);
    }
    // And foresight decodes what lcm-gen encodes (the same bytes, checked above).
    assert_eq!(GoalBelief::decode(&belief.encode()).unwrap(), belief);
    assert_eq!(ALL.len(), 8);
    assert!(cases.iter().all(|c| ALL.contains(&(c.name, c.fingerprint))));
}
