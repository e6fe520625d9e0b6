//! The Foxglove live view end to end: `foresight demo --foxglove` read by a third-party
//! client (Python `websockets`, subprotocol `foxglove.sdk.v1`, messages decoded with the
//! schemas the server advertised, by `google.protobuf`), compared with the demo building
//! and with what the node put out (the placements it sent over Zenoh, heard by a session of
//! this process, and the demo's MCAP recording, read by the Python `mcap`);
//! then the same for `foresight replay --foxglove` of that recording, and its counters.

use crate::util::path_str;
use foresight::demo::demo::demo_scenario;
use foresight::node::Keys;
use foresight::node::{Mode, ZenohSettings};
use foresight::wire::proto;
use prost::Message as _;
use serde_json::Value;
use std::net::TcpStream;
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use zenoh::Wait as _;

const CHECK: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/python/foxglove_check.py");

fn run_check(python: &std::path::Path, args: &[&str]) -> Value {
    let out = Command::new(python).arg(CHECK).args(args).output().unwrap();
    assert!(out.status.success(), "foxglove_check.py {args:?}: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

/// (robot, stamp, target x, target y) of each placement heard on Zenoh.
type Heard = Arc<Mutex<Vec<(String, f64, f64, f64)>>>;

/// A peer session of this process connected to the demo's node on `endpoint` (multicast
/// scouting off), subscribed to the demo's placements.
fn zenoh_placements(endpoint: &str) -> (zenoh::Session, zenoh::pubsub::Subscriber<()>, Heard) {
    let config = ZenohSettings::loopback(Mode::Peer, vec![], vec![endpoint.to_owned()]).to_zenoh().unwrap();
    let session = zenoh::open(config).wait().unwrap();
    let heard: Heard = Arc::default();
    let into = heard.clone();
    let sub = session
        .declare_subscriber(Keys::new("demo").unwrap().placement("*"))
        .callback(move |s| {
            let p = proto::Placement::decode(&s.payload().to_bytes()[..]).expect("a Placement");
            let stamp = p.stamp.map_or(f64::NAN, |t| t.seconds as f64 + f64::from(t.nanos) * 1e-9);
            let target = p.target.expect("a target");
            into.lock().unwrap().push((p.robot_id, stamp, target.x, target.y));
        })
        .wait()
        .unwrap();
    (session, sub, heard)
}

fn heard_robots(heard: &Heard) -> usize {
    heard.lock().unwrap().iter().map(|(r, ..)| r.clone()).collect::<std::collections::BTreeSet<_>>().len()
}

/// Waits (bounded) for the child to exit; kills it past the deadline.
fn wait_bounded(child: &mut Child, limit: Duration) -> std::process::ExitStatus {
    let deadline = Instant::now() + limit;
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("foresight demo did not stop within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// Waits (bounded) until the child accepts connections on `port` (its view, its node).
fn wait_listening(port: u16, child: &mut Child) {
    let deadline = Instant::now() + Duration::from_secs(20);
    while TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(Instant::now() < deadline, "nothing listened on port {port}");
        assert!(child.try_wait().unwrap().is_none(), "the process exited before its view listened");
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn a_foxglove_client_sees_the_building_the_beliefs_and_the_placements_the_node_put_out() {
    let Some(python) = foresight_testkit::python() else { return };
    let dir = tempfile::tempdir().unwrap();
    let recording = dir.path().join("demo.mcap");
    let port = foresight_testkit::free_port();
    let listen = format!("127.0.0.1:{port}");
    let zenoh_port = foresight_testkit::free_port();
    let endpoint = format!("tcp/127.0.0.1:{zenoh_port}");
    let mut demo = Command::new(env!("CARGO_BIN_EXE_foresight"))
        .args(["demo", "--seconds", "12", "--people", "3", "--foxglove", &listen, "--listen", &endpoint])
        .args(["--record", &path_str(&recording)])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    wait_listening(port, &mut demo);
    // The placements the demo's node puts on Zenoh, heard by a session of this process,
    // from before the Foxglove client connects until the demo ends.
    wait_listening(zenoh_port, &mut demo);
    let (session, _placements_sub, heard) = zenoh_placements(&endpoint);
    let deadline = Instant::now() + Duration::from_secs(10);
    while heard_robots(&heard) < 2 {
        assert!(Instant::now() < deadline, "no placements of both robots on Zenoh within 10 s");
        std::thread::sleep(Duration::from_millis(50));
    }
    let live = run_check(&python, &[&port.to_string(), "6"]);
    let status = wait_bounded(&mut demo, Duration::from_secs(30));
    assert!(status.success(), "foresight demo failed");
    let heard = heard.lock().unwrap().clone();
    session.close().wait().unwrap();
    let recorded = run_check(&python, &["recorded", &path_str(&recording)]);

    // Channels and their schemas, as advertised.
    let channels: Vec<(String, String, String)> = live["channels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            let s = |k: &str| c[k].as_str().unwrap_or_default().to_owned();
            (s("topic"), s("schemaName"), s("encoding"))
        })
        .collect();
    for (topic, schema, encoding) in [
        ("/map", "foxglove.Grid", "protobuf"),
        ("/scene/building", "foxglove.SceneUpdate", "protobuf"),
        ("/scene/regions", "foxglove.SceneUpdate", "protobuf"),
        ("/scene/people", "foxglove.SceneUpdate", "protobuf"),
        ("/scene/robots", "foxglove.SceneUpdate", "protobuf"),
        ("/foresight/beliefs", "foresight.v1.GoalBelief", "protobuf"),
        ("/foresight/placements", "foresight.v1.Placement", "protobuf"),
        ("/foresight/stats", "foresight.Stats", "json"),
    ] {
        let want = (topic.to_owned(), schema.to_owned(), encoding.to_owned());
        assert!(channels.contains(&want), "{want:?} not advertised: {channels:?}");
    }

    // The map is the demo building's inflated grid.
    let s = demo_scenario().unwrap();
    let g = &s.grid;
    let grid = &live["grid"];
    assert_eq!(grid["columns"].as_u64(), Some(g.width() as u64), "{grid}");
    assert_eq!(grid["rows"].as_u64(), Some(g.height() as u64), "{grid}");
    assert_eq!(grid["cell_size"][0].as_f64(), Some(g.resolution()));
    assert_eq!((grid["origin"][0].as_f64(), grid["origin"][1].as_f64()), (Some(g.origin().x), Some(g.origin().y)));
    assert_eq!(grid["free"].as_u64(), Some(g.free_count() as u64), "free cells");
    assert_eq!(grid["frame_id"], "map");

    // Every belief is a distribution.
    let sums = live["belief_sums"].as_array().unwrap();
    assert!(sums.len() >= 3, "beliefs seen: {}", sums.len());
    for sum in sums {
        assert!((sum.as_f64().unwrap() - 1.0).abs() <= 1e-6, "a belief sums to {sum}");
    }
    // The regions' colours are the summed probability over the people shown: one per
    // person, so an integer no larger than the number of people.
    let regions = live["regions"].as_object().unwrap();
    assert_eq!(regions.len(), s.regions.len());
    let total: f64 = regions.values().map(|m| m.as_f64().unwrap()).sum();
    assert!((total - total.round()).abs() <= 1e-6 && (1.0..=3.0).contains(&total.round()), "total mass {total}");
    // Every person has a position, heading, a line to the most likely region and a label,
    // and disappears unless renewed.
    let people = live["people_entities"].as_array().unwrap();
    assert!(!people.is_empty());
    for p in people {
        assert_eq!(
            (p["spheres"].as_u64(), p["arrows"].as_u64(), p["lines"].as_u64()),
            (Some(1), Some(1), Some(1)),
            "{p}"
        );
        assert!(p["lifetime_s"].as_f64().unwrap() > 0.0, "{p}");
        let label = p["texts"][0].as_str().unwrap();
        assert!(label.contains('R') && label.contains('%'), "{label}");
    }

    // Each robot target shown is the placement the node put out (in its recording) with
    // the same robot and stamp, and the placement channel carries exactly those.
    let placed: Vec<(String, f64, f64, f64)> = recorded["placements"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            (
                p["robot_id"].as_str().unwrap().to_owned(),
                p["stamp"].as_f64().unwrap(),
                p["x"].as_f64().unwrap(),
                p["y"].as_f64().unwrap(),
            )
        })
        .collect();
    assert!(!placed.is_empty(), "the recording holds placements");
    // Every placement of `robot` at `stamp`: rounds with no newer input share a stamp, and
    // the latency objective's targets move with the robots between them.
    let find = |robot: &str, stamp: f64| -> Vec<(f64, f64)> {
        placed
            .iter()
            .filter(|(r, t, _, _)| r == robot && (t - stamp).abs() < 1e-6)
            .map(|(_, _, x, y)| (*x, *y))
            .collect()
    };
    let targets = live["robot_targets"].as_array().unwrap();
    assert!(!targets.is_empty(), "robot targets shown");
    for t in targets {
        let robot = t["robot_id"].as_str().unwrap();
        let (x, y) = (t["x"].as_f64().unwrap(), t["y"].as_f64().unwrap());
        assert_eq!((t["meta_x"].as_f64().unwrap(), t["meta_y"].as_f64().unwrap()), (x, y));
        let stamp = t["stamp"].as_f64().unwrap();
        let put = find(robot, stamp);
        assert!(put.contains(&(x, y)), "{robot}'s target shown {t} is none of the recorded {put:?}");
        // ... and a Placement the node sent over Zenoh with that robot and stamp.
        let sent: Vec<(f64, f64)> = heard
            .iter()
            .filter(|(r, s, _, _)| r == robot && (s - stamp).abs() < 1e-6)
            .map(|(_, _, zx, zy)| (*zx, *zy))
            .collect();
        // To within a nanometre: the latency objective's targets are continuous (computed
        // from the people's and robots' poses), not grid points, and the view's and the
        // Zenoh placement's last bits are not compared.
        let near = |&(zx, zy): &(f64, f64)| (zx - x).abs() < 1e-9 && (zy - y).abs() < 1e-9;
        assert!(sent.iter().any(near), "{robot}'s target shown {t} is none sent over Zenoh: {sent:?}");
    }
    let placements = live["placements"].as_array().unwrap();
    assert!(!placements.is_empty());
    for p in placements {
        let put = find(p["robot_id"].as_str().unwrap(), p["stamp"].as_f64().unwrap());
        assert!(put.contains(&(p["x"].as_f64().unwrap(), p["y"].as_f64().unwrap())), "{p} recorded: {put:?}");
    }

    // A replay of the recording shows the same: its recomputed placements are the
    // recorded ones, and its beliefs distributions.
    let port = foresight_testkit::free_port();
    let mut replay = Command::new(env!("CARGO_BIN_EXE_foresight"))
        .args(["replay", &path_str(&recording), "--speed", "2", "--foxglove", &format!("127.0.0.1:{port}")])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    wait_listening(port, &mut replay);
    let replayed = run_check(&python, &[&port.to_string(), "4"]);
    assert!(wait_bounded(&mut replay, Duration::from_secs(30)).success(), "foresight replay failed");
    let sums = replayed["belief_sums"].as_array().unwrap();
    assert!(!sums.is_empty(), "the replay's view shows beliefs");
    assert!(sums.iter().all(|s| (s.as_f64().unwrap() - 1.0).abs() <= 1e-6), "{sums:?}");
    let targets = replayed["robot_targets"].as_array().unwrap();
    assert!(!targets.is_empty(), "the replay's view shows robot targets");
    for t in targets {
        let put = find(t["robot_id"].as_str().unwrap(), t["stamp"].as_f64().unwrap());
        assert!(put.contains(&(t["x"].as_f64().unwrap(), t["y"].as_f64().unwrap())), "{t} recorded: {put:?}");
    }
    // The replay's counters after a round: the beliefs it published so far are the
    // recording's beliefs up to that round (logged at their round's time), and its rounds
    // the recorded rounds up to then.
    let stats = &replayed["stats"];
    assert!(replayed["stats_messages"].as_u64().unwrap() >= 2, "{replayed}");
    let at = replayed["stats_log_time"].as_u64().expect("a stats message from the replay");
    let up_to = |key: &str| {
        let times = recorded[key].as_array().unwrap();
        times.iter().filter(|t| t.as_u64().unwrap() <= at + 1_000_000).count() as u64
    };
    assert!(up_to("belief_log_times") > 0, "{stats}");
    assert_eq!(stats["beliefs_published"].as_u64(), Some(up_to("belief_log_times")), "{stats}");
    assert_eq!(stats["replay"]["rounds"].as_u64(), Some(up_to("round_log_times")), "{stats}");
    assert_eq!(stats["view"]["dropped"].as_u64(), Some(0), "{stats}");

    // The counters: the node's and the view's own.
    let stats = &live["stats"];
    assert!(stats["detections"]["received"].as_u64().unwrap() > 0, "{stats}");
    assert_eq!(stats["view"]["dropped"].as_u64(), Some(0), "{stats}");
}

#[test]
fn a_taken_or_bad_address_is_an_error_naming_it() {
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let taken = format!("127.0.0.1:{}", listener.local_addr().unwrap().port());
    for (listen, says) in [(taken.as_str(), taken.as_str()), ("no-port", "HOST:PORT")] {
        let out = crate::util::foresight(&["demo", "--seconds", "1", "--foxglove", listen]);
        assert!(!out.status.success(), "demo with --foxglove {listen} succeeded");
        let e = crate::util::stderr(&out);
        assert!(e.contains(says), "{e}");
    }
}

/// The view of one level of a whole building (`config/demo_two_floors`, level F1), read by
/// the Python client: the scene holds F1's regions and the people and robots on F1 only,
/// while `/foresight/beliefs` carries every belief. The same frames are sent every 100 ms
/// for as long as the client reads, so what it sees does not depend on when it connected.
#[test]
fn the_live_view_of_a_whole_building_shows_its_level_only() {
    use foresight::core::building::Building;
    use foresight::files::building::{building_file, load_building, PortalCosts};
    use foresight::foxglove::{Listen, LiveView, LiveViewOptions, ViewedLevel};
    let Some(python) = foresight_testkit::python() else { return };
    let file = building_file(&foresight_testkit::workspace_root().join("config/demo_two_floors")).unwrap();
    let options = foresight::files::LoadOptions::default();
    let building: Building = load_building(&file, &options, PortalCosts::default()).unwrap().building;
    let f1 = building.level_named("F1").unwrap();
    let range = building.level_regions(f1);
    let (start, end) = (range.start as u32, range.end as u32);
    let port = foresight_testkit::free_port();
    let listen: Listen = format!("127.0.0.1:{port}").parse().unwrap();
    let viewed = ViewedLevel { name: "F1".into(), first: false, regions: start..end };
    let options = LiveViewOptions { level: Some(viewed), ..LiveViewOptions::new(listen) };
    let view = LiveView::start(options, building.levels()[f1].scenario.clone()).unwrap();
    let handle = view.handle();
    let belief = |person: &str, level: &str, regions: &[(u32, f64)], t: f64| proto::GoalBelief {
        stamp: Some(foresight::wire::stamp_to_proto(t)),
        person_id: person.into(),
        person_pose: Some(proto::Pose2D { x: 5.0, y: 5.0, theta: 0.0 }),
        regions: regions
            .iter()
            .map(|&(region_id, probability)| proto::RegionProbability { region_id, probability })
            .collect(),
        level: level.into(),
        ..Default::default()
    };
    let placement = |robot: &str, level: &str, t: f64| proto::Placement {
        stamp: Some(foresight::wire::stamp_to_proto(t)),
        robot_id: robot.into(),
        target: Some(proto::Pose2D { x: 4.0, y: 5.0, theta: 0.0 }),
        level: level.into(),
        ..Default::default()
    };
    let mut check = Command::new(&python)
        .arg(CHECK)
        .args([&port.to_string(), "2"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = 1.8e9;
    let mut k = 0.0;
    let deadline = Instant::now() + Duration::from_secs(60);
    while check.try_wait().unwrap().is_none() {
        assert!(Instant::now() < deadline, "the client did not finish within 60 s");
        let t = t0 + k;
        let beliefs = [
            belief("upstairs", "F1", &[(start + 2, 0.7), (1, 0.3)], t),
            belief("downstairs", "G", &[(1, 0.9), (start, 0.1)], t),
        ];
        handle.round(t, &beliefs, &[placement("r_up", "F1", t), placement("r_down", "G", t)]);
        k += 0.1;
        std::thread::sleep(Duration::from_millis(100));
    }
    let out = check.wait_with_output().unwrap();
    assert!(out.status.success(), "foxglove_check.py: {}", String::from_utf8_lossy(&out.stderr));
    let report: Value = serde_json::from_slice(&out.stdout).unwrap();
    view.finish();
    let people: std::collections::BTreeSet<&str> =
        report["people_entities"].as_array().unwrap().iter().map(|e| e["id"].as_str().unwrap()).collect();
    assert_eq!(people.into_iter().collect::<Vec<_>>(), ["person/upstairs"], "{report}");
    let robots: std::collections::BTreeSet<&str> =
        report["robot_targets"].as_array().unwrap().iter().map(|r| r["robot_id"].as_str().unwrap()).collect();
    assert_eq!(robots.into_iter().collect::<Vec<_>>(), ["r_up"], "{report}");
    // F1's regions, numbered as F1's own: the upstairs person's 0.7 on its region 2.
    let regions = report["regions"].as_object().unwrap();
    assert_eq!(regions.len(), (end - start) as usize, "{report}");
    assert!((regions["region/2"].as_f64().unwrap() - 0.7).abs() < 1e-9, "{report}");
    let raw: std::collections::BTreeSet<&str> =
        report["belief_persons"].as_array().unwrap().iter().map(|p| p.as_str().unwrap()).collect();
    assert_eq!(raw.into_iter().collect::<Vec<_>>(), ["downstairs", "upstairs"], "the raw channel carries every belief");
}

#[test]
fn with_every_level_a_foxglove_client_sees_each_levels_scene_side_by_side() {
    let Some(python) = foresight_testkit::python() else { return };
    let dir = tempfile::tempdir().unwrap();
    let (port, zenoh_port) = (foresight_testkit::free_port(), foresight_testkit::free_port());
    let building = concat!(env!("CARGO_MANIFEST_DIR"), "/config/demo_two_floors");
    let config = dir.path().join("foresight.toml");
    std::fs::write(
        &config,
        format!(
            "site = \"two_floors_view\"\n[scenario]\ndir = \"{building}\"\nlevels = \"all\"\n[zenoh]\nmode = \"peer\"\n\
             listen = [\"tcp/127.0.0.1:{zenoh_port}\"]\nmulticast_scouting = false\n\
             [foxglove]\nlisten = \"127.0.0.1:{port}\"\nlevel = \"all\"\n"
        ),
    )
    .unwrap();
    let mut run = Command::new(env!("CARGO_BIN_EXE_foresight"))
        .args(["run", "--config", &path_str(&config)])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    wait_listening(port, &mut run);
    // The maps are sent every 5 s: six seconds see each at least once.
    let live = run_check(&python, &[&port.to_string(), "6"]);
    let _ = run.kill();
    let _ = run.wait();
    let topics: Vec<&str> = live["channels"].as_array().unwrap().iter().map(|c| c["topic"].as_str().unwrap()).collect();
    for level in ["G", "F1"] {
        for topic in ["/map", "/scene/building", "/scene/regions", "/scene/people", "/scene/robots"] {
            assert!(topics.contains(&format!("/{level}{topic}").as_str()), "/{level}{topic} not in {topics:?}");
        }
        // Each level's map and objects in the level's own frame.
        assert_eq!(live["grids"][format!("/{level}/map")]["frame_id"], level, "{}", live["grids"]);
        assert_eq!(live["object_frames"][format!("/{level}/scene/building")], serde_json::json!([level]));
    }
    for shared in ["/tf", "/foresight/beliefs", "/foresight/placements", "/foresight/stats"] {
        assert!(topics.contains(&shared), "{shared} not in {topics:?}");
    }
    assert!(!topics.contains(&"/map"), "no plain /map with every level: {topics:?}");
    // Both floors are the demo building: F1 lies its width plus the gap right of G.
    let s = demo_scenario().unwrap();
    let (lo, hi) = s.grid.bounds();
    let tf = live["transforms"].as_array().expect("/tf heard");
    let x = |child: &str| tf.iter().find(|t| t["child"] == child).unwrap()["x"].as_f64().unwrap();
    assert!(tf.iter().all(|t| t["parent"] == "map" && t["y"] == 0.0), "{tf:?}");
    assert_eq!(x("G"), 0.0);
    let want = hi.x - lo.x + foresight::foxglove::SIDE_BY_SIDE_GAP_M;
    assert!((x("F1") - want).abs() < 1e-9, "F1 at {} m, by hand {want} m", x("F1"));
}
