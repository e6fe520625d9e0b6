//! The adapter against a ROS 2 robot made by a third-party Zenoh, eclipse-zenoh's Python
//! binding (`tests/python/ros2_robot.py`), in the releases ROS 2 robots run inside
//! rmw_zenoh as well as foresight's own: the robot's Zenoh as the building's router
//! (foresight a client of it through `[ros2] connect`) and as a client of foresight's own
//! listener. The robot's amcl publishes its pose before foresight's subscriber exists; where
//! the binding has an AdvancedPublisher (1.5 and later) it publishes one pose, transient
//! local as rmw_zenoh does, and is silent afterwards, so the robot is seen from that
//! publisher's cache alone. Then foresight's placement must reach the robot as a
//! `wait_pose`, with rmw_zenoh's attachment, decoded by the robot by hand.
//!
//! Bounded in time: every wait has a deadline; loopback only, multicast scouting off.

use foresight_adapter::{Adapter, AdapterInput, PublishedRound};
use foresight_core::tracking::Observation;
use foresight_node::{Mode, ZenohSettings};
use foresight_ros2::graph::{self, gid_of};
use foresight_ros2::{typehash, Ros2Adapter, Ros2Config};
use foresight_testkit::{free_port, python, python_zenoh, workspace_root, OLD_ZENOH_VERSIONS};
use foresight_wire::proto;
use serde_json::Value;
use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc as std_mpsc;
use std::time::{Duration, Instant};
use tokio::sync::mpsc;
use tokio::time::timeout;

/// The pose the robot's amcl reports (`ros2_robot.py`'s `POSE`).
const POSE: (f64, f64, f64) = (7.0, 5.0, 0.75);

/// The robot process, its stdout lines on a channel; killed when dropped.
struct Robot {
    child: Child,
    lines: std_mpsc::Receiver<String>,
}

impl Robot {
    fn start(python: &Path, mode: &str, endpoint: &str) -> Robot {
        let mut child = Command::new(python)
            .arg(workspace_root().join("tests/python/ros2_robot.py"))
            .args([mode, endpoint])
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("python runs");
        let (tx, lines) = std_mpsc::channel();
        let stdout = child.stdout.take().unwrap();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                if tx.send(line).is_err() {
                    return;
                }
            }
        });
        Robot { child, lines }
    }

    /// The next JSON line, within `within`; on failure, what the robot said on stderr.
    fn next(&mut self, within: Duration) -> Result<Value, String> {
        match self.lines.recv_timeout(within) {
            Ok(line) => serde_json::from_str(&line).map_err(|e| format!("robot printed {line:?}: {e}")),
            Err(_) => {
                let _ = self.child.kill();
                let _ = self.child.wait();
                let mut err = String::new();
                if let Some(mut e) = self.child.stderr.take() {
                    let _ = std::io::Read::read_to_string(&mut e, &mut err);
                }
                Err(format!("no line from the robot within {within:?}; its stderr:\n{err}"))
            }
        }
    }
}

impl Drop for Robot {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// What one exchange showed.
#[derive(Debug)]
struct Outcome {
    /// `"cached"`: the robot's one pose came from its AdvancedPublisher's cache;
    /// `"live"`: poses were put until the placement came.
    pose: String,
}

fn placement(now: f64) -> proto::Placement {
    proto::Placement {
        stamp: Some(foresight_wire::stamp_to_proto(now)),
        robot_id: "rosbot".into(),
        target: Some(proto::Pose2D { x: 4.5, y: 2.25, theta: -1.0 }),
        expected_distance_m: 3.0,
        ..Default::default()
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}

async fn input(rx: &mut mpsc::Receiver<AdapterInput>) -> Option<AdapterInput> {
    timeout(Duration::from_secs(10), rx.recv()).await.ok().flatten()
}

/// One robot (`mode`: its Zenoh is the `"router"`, or a `"client"` of foresight's
/// listener), foresight's adapter started after the robot's pose is out.
async fn exchange(python: &Path, mode: &str) -> Result<Outcome, String> {
    let port = free_port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let (node_listen, connect) = match mode {
        "router" => (format!("tcp/127.0.0.1:{}", free_port()), vec![endpoint.clone()]),
        _ => (endpoint.clone(), vec![]),
    };
    let settings = ZenohSettings::loopback(Mode::Peer, vec![node_listen], vec![]);
    let node = zenoh::open(settings.to_zenoh().unwrap()).await.map_err(|e| format!("node session: {e}"))?;
    let mut robot = Robot::start(python, mode, &endpoint);
    let ready = robot.next(Duration::from_secs(60))?;
    if ready["ready"] != true {
        return Err(format!("robot: {ready}"));
    }
    let mut table = toml::Table::new();
    table.insert("robots".into(), toml::Value::Array(vec!["rosbot".into()]));
    table.insert("connect".into(), toml::Value::Array(connect.into_iter().map(toml::Value::from).collect()));
    let config = Ros2Config::from_table(table).unwrap();
    let (tx, mut rx) = mpsc::channel(64);
    let mut adapter = Ros2Adapter::start(&config, &node, tx, None).await.map_err(|e| format!("adapter: {e}"))?;

    // The robot is declared with its lease, and its state comes at amcl's pose (its
    // publisher's liveliness token may come before or after it).
    match input(&mut rx).await {
        Some(AdapterInput::RobotLease { robot_id, .. }) if robot_id == "rosbot" => {}
        other => return Err(format!("expected rosbot's lease, got {other:?}")),
    }
    let state = loop {
        match input(&mut rx).await {
            Some(AdapterInput::RobotAlive { robot_id, alive: true }) if robot_id == "rosbot" => continue,
            Some(AdapterInput::Message(m)) => match m.validate() {
                Ok(Observation::Robot(state)) => break state,
                other => return Err(format!("expected rosbot's state, got {other:?}")),
            },
            other => return Err(format!("expected rosbot's state, got {other:?}")),
        }
    };
    let p = state.pose;
    if !(close(p.x, POSE.0) && close(p.y, POSE.1) && close(p.theta, POSE.2) && state.available) {
        return Err(format!("robot state {state:?}, amcl said {POSE:?}"));
    }

    // foresight's placement, until the robot has one (its subscriber is routed by then).
    let deadline = Instant::now() + Duration::from_secs(20);
    let mut sent = Vec::new();
    let received = loop {
        if Instant::now() > deadline {
            return Err("the robot got no wait_pose within 20 s".into());
        }
        let now = foresight_node::now();
        let p = placement(now);
        adapter.publish(&PublishedRound { now, epoch: 1, beliefs: &[], placements: std::slice::from_ref(&p) });
        sent.push(p);
        match robot.lines.recv_timeout(Duration::from_millis(100)) {
            Ok(line) => break serde_json::from_str::<Value>(&line).map_err(|e| format!("{line:?}: {e}"))?,
            Err(std_mpsc::RecvTimeoutError::Timeout) => continue,
            Err(std_mpsc::RecvTimeoutError::Disconnected) => return Err(robot.next(Duration::ZERO).unwrap_err()),
        }
    };
    let key = graph::data_key(0, "/rosbot/foresight/wait_pose", &typehash::POSE_STAMPED);
    if received["key"] != key.as_str() || received["frame_id"] != "map" {
        return Err(format!("wait_pose {received}"));
    }
    let stamp = (received["stamp"][0].as_i64().unwrap_or(-1), received["stamp"][1].as_i64().unwrap_or(-1));
    let Some(p) = sent.iter().find(|p| p.stamp.is_some_and(|s| (s.seconds, i64::from(s.nanos)) == stamp)) else {
        return Err(format!("wait_pose stamp {stamp:?} is none of the placements sent"));
    };
    let target = p.target.unwrap();
    let f = |v: &Value, i: usize| v[i].as_f64().unwrap_or(f64::NAN);
    let (pos, q) = (&received["position"], &received["orientation"]);
    let (s, c) = (target.theta / 2.0).sin_cos();
    let pose_ok = close(f(pos, 0), target.x) && close(f(pos, 1), target.y) && f(pos, 2) == 0.0;
    let yaw_ok = f(q, 0) == 0.0 && f(q, 1) == 0.0 && close(f(q, 2), s) && close(f(q, 3), c);
    if !(pose_ok && yaw_ok) {
        return Err(format!("wait_pose {received} for target {target:?}"));
    }
    let attachment = &received["attachment"];
    let token = adapter
        .tokens()
        .iter()
        .find(|t| t.contains("/MP/") && t.contains("%rosbot%foresight%wait_pose/"))
        .expect("the wait_pose publisher's token");
    let gid: String = gid_of(token).iter().map(|b| format!("{b:02x}")).collect();
    let seq = attachment["sequence_number"].as_i64().unwrap_or(0);
    let age_s = foresight_node::now() - attachment["source_timestamp"].as_i64().unwrap_or(0) as f64 * 1e-9;
    if attachment["source_gid"] != gid.as_str()
        || !(1..=sent.len() as i64).contains(&seq)
        || !(0.0..10.0).contains(&age_s)
    {
        return Err(format!("attachment {attachment}: GID {gid}, {} sent", sent.len()));
    }
    Ok(Outcome { pose: ready["pose"].as_str().unwrap_or("?").to_owned() })
}

/// Both topologies with one Python environment; `cached`: whether that binding has an
/// AdvancedPublisher, so the pose must have come from its cache.
async fn both_ways(label: &str, python: &Path, cached: bool) {
    let mut failures = Vec::new();
    for mode in ["router", "client"] {
        match exchange(python, mode).await {
            Ok(o) => {
                eprintln!("{label}, robot's Zenoh as {mode}: pass (pose {})", o.pose);
                assert_eq!(o.pose == "cached", cached, "{label} as {mode}: pose {}", o.pose);
            }
            Err(why) => failures.push(format!("{label}, robot's Zenoh as {mode}: {why}")),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// A robot parked when foresight starts: amcl's one transient-local pose, from the cache of
/// an AdvancedPublisher of the reference environment's eclipse-zenoh.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_parked_robot_is_seen_from_amcls_cache() {
    let Some(python) = python() else { return };
    both_ways("eclipse-zenoh (reference environment)", &python, true).await;
}

async fn old_zenoh(version: &str) {
    let Some(python) = python_zenoh(version) else { return };
    // Python's zenoh.ext has an AdvancedPublisher from 1.5.
    let cached = !matches!(version, "1.0.0" | "1.4.0");
    both_ways(&format!("eclipse-zenoh {version}"), &python, cached).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_robot_on_zenoh_1_0_0() {
    assert_eq!(OLD_ZENOH_VERSIONS[0], "1.0.0");
    old_zenoh("1.0.0").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_robot_on_zenoh_1_4_0() {
    assert_eq!(OLD_ZENOH_VERSIONS[1], "1.4.0");
    old_zenoh("1.4.0").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_parked_robot_on_zenoh_1_5_1() {
    assert_eq!(OLD_ZENOH_VERSIONS[2], "1.5.1");
    old_zenoh("1.5.1").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_parked_robot_on_zenoh_1_6_2() {
    assert_eq!(OLD_ZENOH_VERSIONS[3], "1.6.2");
    old_zenoh("1.6.2").await;
}
