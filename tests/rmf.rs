//! One `foresight run` serving an Open-RMF fleet: `tests/python/rmf_fleet.py` plays the
//! building's router (rmw_zenohd) and a fleet adapter (fleet states out, the task API
//! answered), with rosbags for CDR and type hashes and jsonschema for every JSON foresight
//! sends, against the upstream schemas in `tests/fixtures/rmf`. A camera walks a person down
//! the demo building's corridor; the fleet's idle robots must be placed through RMF tasks,
//! the busy one, the one on another level and the other fleet's must not be tasked, a robot
//! still on a foresight task must have it cancelled before it gets another, and no robot is
//! re-tasked more often than `min_redispatch_interval_s` (by the node's own request times).
//! The fleet's tasks never end by themselves, so "still on the task" does not depend on how
//! fast the machine is, and the test waits for the events, not for a time.
//!
//! Bounded in time: every wait has a deadline; loopback only, multicast scouting off.

use crate::node::harness::{detection, free_port, within};
use foresight::core::geometry::Pose;
use foresight::node::{codec, Keys, Mode, ZenohSettings};
use foresight_testkit::{python, workspace_root};
use serde_json::Value;
use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc as std_mpsc;
use std::time::{Duration, Instant};

const SITE: &str = "rmf";
const MIN_INTERVAL_S: f64 = 2.0;

/// A child process killed when dropped.
struct Killed(Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// The service's `foresight.toml` in `dir`, beside a copy of the waypoints fixture `waypoints`:
/// the site's `[scenario]` tables (`scenario`), more tables (`tables`), and `[rmf]` with the
/// lines `rmf` beside the common ones.
fn write_config(
    dir: &std::path::Path,
    endpoint: &str,
    waypoints: &str,
    scenario: &str,
    tables: &str,
    rmf: &str,
) -> std::path::PathBuf {
    let root = workspace_root();
    std::fs::copy(root.join("tests/fixtures/rmf").join(waypoints), dir.join("waypoints.csv")).unwrap();
    let path = dir.join("foresight.toml");
    std::fs::write(
        &path,
        format!(
            r#"site = "{SITE}"
{scenario}
[model]
file = "{root}/config/interaction_model.csv"
[zenoh]
mode = "client"
connect = ["{endpoint}"]
listen = []
multicast_scouting = false
[node]
belief_interval_s = 0.5
stats_interval_s = 1
{tables}
[rmf]
fleets = ["tinyRobot"]
waypoints = "waypoints.csv"
min_redispatch_interval_s = {MIN_INTERVAL_S}
robot_timeout_s = 30
{rmf}
"#,
            root = root.display()
        ),
    )
    .unwrap();
    path
}

/// [`write_config`] for the demo building, foresight's map being RMF's level L1.
fn demo_config(dir: &std::path::Path, endpoint: &str) -> std::path::PathBuf {
    let scenario = format!("[scenario]\ndir = \"{}/config/demo\"", workspace_root().display());
    write_config(dir, endpoint, "demo_waypoints.csv", &scenario, "", "level = \"L1\"")
}

/// The Python fleet (`tests/python/rmf_fleet.py` with `mode`'s arguments) as the building's
/// router on `endpoint`, ready; its stdout lines come through the receiver.
fn start_fleet(python: &std::path::Path, endpoint: &str, mode: &[&str]) -> (Killed, std_mpsc::Receiver<String>) {
    let mut fleet = Killed(
        Command::new(python)
            .arg(workspace_root().join("tests/python/rmf_fleet.py"))
            .arg(workspace_root())
            .arg(endpoint)
            .args(mode)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("python runs"),
    );
    let (tx, lines) = std_mpsc::channel::<String>();
    let stdout = fleet.0.stdout.take().unwrap();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines().map_while(Result::ok) {
            if tx.send(line).is_err() {
                return;
            }
        }
    });
    let ready = lines
        .recv_timeout(Duration::from_secs(120))
        .unwrap_or_else(|_| panic!("{}", fleet_failed(&mut fleet, "no ready line")));
    assert!(ready.contains("\"ready\": true"), "{ready}");
    (fleet, lines)
}

/// Why the fleet failed, with its stderr (it is killed first).
fn fleet_failed(fleet: &mut Killed, why: &str) -> String {
    let _ = fleet.0.kill();
    let mut err = String::new();
    if let Some(mut e) = fleet.0.stderr.take() {
        let _ = std::io::Read::read_to_string(&mut e, &mut err);
    }
    format!("{why}; the fleet's stderr:\n{err}")
}

/// `foresight run --config config`, logging into `dir/foresight.log`.
fn start_service(dir: &std::path::Path, config: &std::path::Path) -> Killed {
    let log = std::fs::File::create(dir.join("foresight.log")).unwrap();
    Killed(
        Command::new(env!("CARGO_BIN_EXE_foresight"))
            .args(["run", "--config", config.to_str().unwrap()])
            .env("RUST_LOG", "foresight=info,foresight_node=info,foresight_ros2=debug")
            .stdout(log.try_clone().unwrap())
            .stderr(log)
            .spawn()
            .unwrap(),
    )
}

/// The last 30 lines of `dir/foresight.log`.
fn log_tail(dir: &std::path::Path) -> String {
    let log = std::fs::read_to_string(dir.join("foresight.log")).unwrap_or_default();
    let lines: Vec<&str> = log.lines().collect();
    lines[lines.len().saturating_sub(30)..].join("\n")
}

/// The fleet's summary line, once its stdin is closed.
fn fleet_summary(fleet: &mut Killed, lines: &std_mpsc::Receiver<String>) -> Value {
    drop(fleet.0.stdin.take());
    loop {
        let line = lines
            .recv_timeout(Duration::from_secs(20))
            .unwrap_or_else(|_| panic!("{}", fleet_failed(fleet, "no summary")));
        let v: Value = serde_json::from_str(&line).unwrap();
        if v["summary"] == true {
            return v;
        }
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_rmf_fleets_idle_robots_are_placed_through_rmf_tasks() {
    let Some(python) = python() else { return };
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let (mut fleet, lines) = start_fleet(&python, &endpoint, &[]);
    let dir = tempfile::tempdir().unwrap();
    let config = demo_config(dir.path(), &endpoint);
    let _service = start_service(dir.path(), &config);
    let log_tail = || log_tail(dir.path());

    // The camera: a person walking the corridor east at 0.8 m/s, then back west, 10 Hz.
    let camera_config = ZenohSettings::loopback(Mode::Client, vec![], vec![endpoint.clone()]).to_zenoh().unwrap();
    let camera = within(10.0, "camera session", zenoh::open(camera_config)).await.unwrap();
    let keys = Keys::new(SITE).unwrap();
    let start = Instant::now();
    let mut events: Vec<Value> = Vec::new();
    loop {
        let t = start.elapsed().as_secs_f64();
        let leg = t % 24.0;
        let (x, theta) =
            if leg < 12.0 { (3.0 + 0.8 * leg, 0.0) } else { (12.6 - 0.8 * (leg - 12.0), std::f64::consts::PI) };
        // A camera at the origin facing +x: the person at (x, 5), facing along the walk.
        let d = detection("alice", foresight::node::now(), Pose::new(x, 5.0, theta));
        within(5.0, "put", codec::put(&camera, &keys.detections("cam"), &d)).await.unwrap();
        while let Ok(line) = lines.try_recv() {
            events.push(serde_json::from_str(&line).unwrap_or_else(|e| panic!("{line:?}: {e}")));
        }
        let tasked = |robot: &str| events.iter().any(|e| e["type"] == "robot_task_request" && e["robot"] == robot);
        // Until both are tasked and a task was replaced (its cancel seen): the fleet's tasks
        // never end by themselves, so every replacement cancels.
        if tasked("r1") && tasked("r2") && events.iter().any(|e| e["type"] == "cancel_task_request") {
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(150),
            "within 150 s, r1 and r2 were not both tasked or no task was replaced; requests {events:?}\n--- foresight.log ---\n{}",
            log_tail()
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    // The node's own counters, as its stats queryable answers them.
    let replies = camera.get(keys.stats("*")).timeout(Duration::from_secs(3)).await.unwrap();
    let mut stats = Value::Null;
    while let Ok(reply) = replies.recv_async().await {
        if let Ok(sample) = reply.result() {
            stats = serde_json::from_slice(&sample.payload().to_bytes()).unwrap_or(Value::Null);
        }
    }
    let summary = fleet_summary(&mut fleet, &lines);
    camera.close().await.unwrap();
    let log = log_tail();
    assert_eq!(summary["invalid"], Value::Array(vec![]), "requests RMF would refuse:\n{summary}\n{log}");
    assert_eq!(summary["violations"], Value::Array(vec![]), "RMF's rules broken:\n{summary}\n{log}");
    let requests = summary["requests"].as_array().unwrap();
    let tasks: Vec<&Value> = requests.iter().filter(|e| e["type"] == "robot_task_request").collect();
    let robots: std::collections::BTreeSet<&str> = tasks.iter().filter_map(|e| e["robot"].as_str()).collect();
    assert_eq!(robots, ["r1", "r2"].into(), "only the idle robots of fleet tinyRobot on L1: {requests:?}");
    // A task was replaced while it ran, and the fleet saw its cancel first (else a violation above).
    assert!(requests.iter().any(|e| e["type"] == "cancel_task_request"), "{requests:?}");
    for robot in ["r1", "r2"] {
        // The node's own time of each request (`unix_millis_request_time`, whole ms), not
        // when it arrived: the interval is a rule on the node's clock.
        let times: Vec<i64> =
            tasks.iter().filter(|e| e["robot"] == robot).filter_map(|e| e["request_ms"].as_i64()).collect();
        assert_eq!(times.len(), tasks.iter().filter(|e| e["robot"] == robot).count(), "{tasks:?}");
        for pair in times.windows(2) {
            let min_ms = (MIN_INTERVAL_S * 1000.0) as i64 - 1;
            assert!(pair[1] - pair[0] >= min_ms, "{robot} re-tasked after {} ms: {times:?}", pair[1] - pair[0]);
        }
    }
    let rmf = &stats["adapters"]["rmf"];
    eprintln!("rmf fleet: {} requests, adapter stats {rmf}", requests.len());
    if !rmf.is_null() {
        assert!(rmf["tasks_accepted"].as_u64().unwrap() >= 2, "{rmf}");
        // At most one request per robot awaits its answer when the counters are read.
        let (sent, accepted) = (rmf["tasks_sent"].as_u64().unwrap(), rmf["tasks_accepted"].as_u64().unwrap());
        assert!(accepted <= sent && sent - accepted <= 2 && rmf["tasks_refused"] == 0, "{rmf}");
        assert!(rmf["other_fleet"].as_u64().unwrap() > 0 && rmf["other_level"].as_u64().unwrap() > 0, "{rmf}");
        assert_eq!(rmf["answers_malformed"], 0, "{rmf}");
    }
}

#[test]
fn a_bad_rmf_table_stops_the_service_before_it_loads_naming_file_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let config = demo_config(dir.path(), "tcp/127.0.0.1:9");
    std::fs::write(dir.path().join("waypoints.csv"), "name,x,y,level\nlobby,1.0,oops,L1\n").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_foresight"))
        .args(["run", "--config", config.to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("foresight.toml") && err.contains("[rmf] waypoints") && err.contains("waypoints.csv:2"),
        "{err}"
    );
    assert!(!err.contains("scenario loaded"), "the table is checked before the scenario loads: {err}");
}

/// A whole building's RMF fleet (the two-floor demo): `tinyRobot.r1` may ride the lift,
/// `tinyRobot.r2` may not; both are idle on G, and a person walks F1's corridor. The latency
/// objective sends r1 up: its RMF tasks go to waypoints of F1 (RMF rides the lift), while r2,
/// which can serve nobody on G, is never tasked off G (the fleet counts such a request as a
/// violation). The test waits for r1's second task upstairs (its first replaced), not a time.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_whole_buildings_rmf_robot_that_may_ride_is_tasked_to_a_waypoint_upstairs() {
    let Some(python) = python() else { return };
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let (mut fleet, lines) = start_fleet(&python, &endpoint, &["two_floors"]);
    let dir = tempfile::tempdir().unwrap();
    let scenario = format!(
        "[scenario]\ndir = \"{}/config/demo_two_floors\"\nlevels = \"all\"\n[scenario.sender_levels]\ncam = \"F1\"",
        workspace_root().display()
    );
    let riders = "[placement]\nlift_robots = [\"tinyRobot.r1\"]";
    let config = write_config(dir.path(), &endpoint, "two_floors_waypoints.csv", &scenario, riders, "");
    let _service = start_service(dir.path(), &config);
    let camera_config = ZenohSettings::loopback(Mode::Client, vec![], vec![endpoint.clone()]).to_zenoh().unwrap();
    let camera = within(10.0, "camera session", zenoh::open(camera_config)).await.unwrap();
    let keys = Keys::new(SITE).unwrap();
    let start = Instant::now();
    let mut events: Vec<Value> = Vec::new();
    let upstairs = |e: &Value| e["waypoint"].as_str().is_some_and(|w| w.starts_with("f1_"));
    loop {
        // The person on F1 (the camera's level), walking the corridor east at 0.8 m/s, 10 Hz.
        let x = 3.0 + 0.8 * (start.elapsed().as_secs_f64() % 12.0);
        let d = detection("alice", foresight::node::now(), Pose::new(x, 5.0, 0.0));
        within(5.0, "put", codec::put(&camera, &keys.detections("cam"), &d)).await.unwrap();
        while let Ok(line) = lines.try_recv() {
            events.push(serde_json::from_str(&line).unwrap_or_else(|e| panic!("{line:?}: {e}")));
        }
        let r1_upstairs =
            events.iter().filter(|e| e["type"] == "robot_task_request" && e["robot"] == "r1" && upstairs(e)).count();
        if r1_upstairs >= 2 {
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(150),
            "within 150 s, r1 was not tasked upstairs twice; requests {events:?}\n--- foresight.log ---\n{}",
            log_tail(dir.path())
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    let summary = fleet_summary(&mut fleet, &lines);
    camera.close().await.unwrap();
    let log = log_tail(dir.path());
    assert_eq!(summary["invalid"], Value::Array(vec![]), "requests RMF would refuse:\n{summary}\n{log}");
    // r2 never sent off its level (the fleet's rule), r1 upstairs.
    assert_eq!(summary["violations"], Value::Array(vec![]), "RMF's rules broken:\n{summary}\n{log}");
    let requests = summary["requests"].as_array().unwrap();
    let tasks =
        |robot: &'static str| requests.iter().filter(move |e| e["type"] == "robot_task_request" && e["robot"] == robot);
    assert!(tasks("r1").filter(|e| upstairs(e)).count() >= 2, "{requests:?}");
    assert!(tasks("r2").all(|e| e["waypoint"].as_str().is_some_and(|w| w.starts_with("g_"))), "{requests:?}");
}
