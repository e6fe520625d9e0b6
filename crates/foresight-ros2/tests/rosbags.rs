//! foresight's ROS 2 messages against rosbags (an independent pure-Python implementation
//! of ROS 2 CDR and of REP 2011 type hashes): the same hashes, the same fields, and
//! rosbags re-serialises foresight's bytes byte for byte.

use foresight_ros2::msgs::*;
use foresight_ros2::typehash;
use foresight_testkit::{python, workspace_root};
use serde_json::{json, Value};
use std::io::Write;
use std::process::{Command, Stdio};

fn hex(b: &[u8]) -> String {
    b.iter().map(|b| format!("{b:02x}")).collect()
}

#[test]
fn rosbags_agrees_on_hashes_and_bytes() {
    let Some(python) = python() else { return };
    let header = Header { stamp: Time { sec: 1_700_000_000, nanosec: 250_000_000 }, frame_id: "map".into() };
    let pose = Pose {
        position: Point { x: 1.5, y: -2.25, z: 0.0 },
        orientation: Quaternion { x: 0.5, y: 0.5, z: 0.5, w: 0.5 },
    };
    let belief = GoalBelief {
        header: header.clone(),
        person_id: "alice".into(),
        person_pose: Pose2D { x: 1.0, y: 2.0, theta: -0.5 },
        has_last_region: true,
        last_region_id: 3,
        region_ids: vec![4, 0, 7],
        probabilities: vec![0.5, 0.375, 0.125],
    };
    let mut covariance = [0.0; 36];
    covariance[0] = 0.25;
    covariance[35] = 0.0625;
    let amcl = PoseWithCovarianceStamped {
        header: header.clone(),
        pose: PoseWithCovariance { pose, covariance: Covariance(covariance) },
    };
    let stamped = PoseStamped { header: header.clone(), pose };
    let header_json = json!({"stamp": {"sec": 1_700_000_000, "nanosec": 250_000_000}, "frame_id": "map"});
    let q = pose.orientation;
    let pose_json =
        json!({"position": {"x": 1.5, "y": -2.25, "z": 0.0}, "orientation": {"x": q.x, "y": q.y, "z": q.z, "w": q.w}});
    let cases: Vec<(&str, Vec<u8>, Value)> = vec![
        (
            "foresight_msgs/msg/GoalBelief",
            encode(&belief),
            json!({"header": header_json, "person_id": "alice", "person_pose": {"x": 1.0, "y": 2.0, "theta": -0.5},
                   "has_last_region": true, "last_region_id": 3, "region_ids": [4, 0, 7], "probabilities": [0.5, 0.375, 0.125]}),
        ),
        ("geometry_msgs/msg/PoseStamped", encode(&stamped), json!({"header": header_json, "pose": pose_json})),
        (
            "geometry_msgs/msg/PoseWithCovarianceStamped",
            encode(&amcl),
            json!({"header": header_json, "pose": {"pose": pose_json, "covariance": covariance.to_vec()}}),
        ),
        ("std_msgs/msg/Bool", encode(&Bool { data: true }), json!({"data": true})),
    ];
    let mut child = Command::new(&python)
        .arg(workspace_root().join("tests/python/rosbags_check.py"))
        .arg(workspace_root())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    {
        let mut stdin = child.stdin.take().unwrap();
        for (name, bytes, _) in &cases {
            writeln!(stdin, "{name} {}", hex(bytes)).unwrap();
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
    let hashes = &lines[0]["hashes"];
    assert_eq!(hashes["foresight_msgs/msg/GoalBelief"], typehash::GOAL_BELIEF.type_hash());
    assert_eq!(hashes["geometry_msgs/msg/PoseStamped"], typehash::POSE_STAMPED.type_hash());
    assert_eq!(
        hashes["geometry_msgs/msg/PoseWithCovarianceStamped"],
        typehash::POSE_WITH_COVARIANCE_STAMPED.type_hash()
    );
    assert_eq!(hashes["std_msgs/msg/Bool"], typehash::BOOL.type_hash());
    assert_eq!(lines.len(), 1 + cases.len());
    for ((name, bytes, expected), got) in cases.iter().zip(&lines[1..]) {
        assert_eq!(got["type"], *name);
        // Every value is exactly representable in binary with few digits, so that JSON
        // carries it exactly; the bytes themselves are compared below.
        assert!(got["fields"] == *expected, "{name}: rosbags decoded {}, expected {expected}", got["fields"]);
        assert_eq!(got["reserialized"], hex(bytes), "{name}");
    }
    assert_eq!(decode::<GoalBelief>(&encode(&belief)).unwrap(), belief);
    assert_eq!(decode::<PoseWithCovarianceStamped>(&encode(&amcl)).unwrap(), amcl);
}
