//! foresight's ROS 2 messages against rosbags (an independent pure-Python implementation
//! of ROS 2 CDR and of REP 2011 type hashes): the same hashes, the same fields, and
//! rosbags re-serialises foresight's bytes byte for byte. Open-RMF's messages are
//! registered with rosbags from the upstream `.msg` files (`tests/fixtures/rmf`).

use foresight_ros2::msgs::*;
use foresight_ros2::rmf::msgs as rmf;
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
        level: "L2".into(),
    };
    let mut covariance = [0.0; 36];
    covariance[0] = 0.25;
    covariance[35] = 0.0625;
    let amcl = PoseWithCovarianceStamped {
        header: header.clone(),
        pose: PoseWithCovariance { pose, covariance: Covariance(covariance) },
    };
    let stamped = PoseStamped { header: header.clone(), pose };
    let location = |x: f32, level: &str| rmf::Location {
        t: Time { sec: 5, nanosec: 6 },
        x,
        y: -1.5,
        yaw: 0.25,
        obey_approach_speed_limit: true,
        approach_speed_limit: 0.5,
        level_name: level.into(),
        index: 9,
    };
    let fleet = rmf::FleetState {
        name: "tinyRobot".into(),
        robots: vec![rmf::RobotState {
            name: "tinyRobot1".into(),
            model: "TinyRobot".into(),
            task_id: "task-7".into(),
            seq: 3,
            mode: rmf::RobotMode { mode: rmf::RobotMode::MOVING, mode_request_id: 11, performing_action: "".into() },
            battery_percent: 87.5,
            location: location(2.5, "L1"),
            path: vec![location(3.0, "L1"), location(4.0, "L2")],
        }],
    };
    let location_json = |x: f64, level: &str| {
        json!({"t": {"sec": 5, "nanosec": 6}, "x": x, "y": -1.5, "yaw": 0.25, "obey_approach_speed_limit": true,
               "approach_speed_limit": 0.5, "level_name": level, "index": 9})
    };
    let fleet_json = json!({"name": "tinyRobot", "robots": [{
        "name": "tinyRobot1", "model": "TinyRobot", "task_id": "task-7", "seq": 3,
        "mode": {"mode": 2, "mode_request_id": 11, "performing_action": ""}, "battery_percent": 87.5,
        "location": location_json(2.5, "L1"), "path": [location_json(3.0, "L1"), location_json(4.0, "L2")]}]});
    let header_json = json!({"stamp": {"sec": 1_700_000_000, "nanosec": 250_000_000}, "frame_id": "map"});
    let q = pose.orientation;
    let pose_json =
        json!({"position": {"x": 1.5, "y": -2.25, "z": 0.0}, "orientation": {"x": q.x, "y": q.y, "z": q.z, "w": q.w}});
    let cases: Vec<(&str, Vec<u8>, Value)> = vec![
        (
            "foresight_msgs/msg/GoalBelief",
            encode(&belief),
            json!({"header": header_json, "person_id": "alice", "person_pose": {"x": 1.0, "y": 2.0, "theta": -0.5},
                   "has_last_region": true, "last_region_id": 3, "region_ids": [4, 0, 7], "probabilities": [0.5, 0.375, 0.125],
                   "level": "L2"}),
        ),
        ("geometry_msgs/msg/PoseStamped", encode(&stamped), json!({"header": header_json, "pose": pose_json})),
        (
            "geometry_msgs/msg/PoseWithCovarianceStamped",
            encode(&amcl),
            json!({"header": header_json, "pose": {"pose": pose_json, "covariance": covariance.to_vec()}}),
        ),
        ("std_msgs/msg/Bool", encode(&Bool { data: true }), json!({"data": true})),
        ("rmf_fleet_msgs/msg/FleetState", encode(&fleet), fleet_json),
        (
            "rmf_task_msgs/msg/ApiRequest",
            encode(&rmf::ApiRequest { json_msg: "{\"type\": \"x\"}".into(), request_id: "fs-task-1".into() }),
            json!({"json_msg": "{\"type\": \"x\"}", "request_id": "fs-task-1"}),
        ),
        (
            "rmf_task_msgs/msg/ApiResponse",
            encode(&rmf::ApiResponse { kind: 2, json_msg: "{}".into(), request_id: "r".into() }),
            json!({"type": 2, "json_msg": "{}", "request_id": "r"}),
        ),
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
    for t in [
        &typehash::RMF_LOCATION,
        &typehash::RMF_ROBOT_MODE,
        &typehash::RMF_ROBOT_STATE,
        &typehash::RMF_FLEET_STATE,
        &typehash::RMF_API_REQUEST,
        &typehash::RMF_API_RESPONSE,
    ] {
        assert_eq!(hashes[t.name], t.type_hash(), "{}", t.name);
    }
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
    assert_eq!(decode::<rmf::FleetState>(&encode(&fleet)).unwrap(), fleet);
}
