//! The service under hostile input and operator mistakes: every case is a regression test
//! of a probe that once crashed, froze or flooded the node.

use crate::node::harness::*;
use crate::util::{foresight, stderr, write_scenario};
use foresight::core::geometry::Pose;
use foresight::node::now;
use std::path::{Path, PathBuf};
use std::time::Duration;

const MODEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/config/interaction_model.csv");

fn write_config(dir: &Path, scenario: &Path, zenoh: &str) -> PathBuf {
    let text = format!(
        "site = \"{SITE}\"\n[scenario]\ndir = \"{}\"\n[model]\nfile = \"{MODEL}\"\n[zenoh]\n{zenoh}\n",
        scenario.display()
    );
    let path = dir.join("foresight.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn run_refuses_an_open_listener_without_tls_before_loading_or_binding() {
    let dir = tempfile::tempdir().unwrap();
    // The scenario does not exist: the refusal must come first.
    let port = free_port();
    for (zenoh, expected) in [
        (format!("listen = [\"tcp/0.0.0.0:{port}\"]"), "without TLS"),
        ("mode = \"router\"".to_owned(), "without TLS"),
        (format!("listen = [\"quic/127.0.0.1:{port}\"]"), "not built with"),
    ] {
        let config = write_config(dir.path(), &dir.path().join("missing"), &zenoh);
        let out = foresight(&["run", "--config", config.to_str().unwrap()]);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{zenoh}: {err}");
        assert!(err.contains(expected) && !err.contains("missing"), "{zenoh}: {err}");
        if expected == "without TLS" {
            assert!(err.contains("allow_insecure") && err.contains("TLS"), "{err}");
        }
    }
    // Nothing was bound: the port is still free.
    std::net::TcpListener::bind(("0.0.0.0", port)).expect("the refused port is free");
}

#[test]
fn certs_writes_every_identity_and_the_predictors_config() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("pki");
    let o = foresight(&[
        "certs",
        "--out",
        out.to_str().unwrap(),
        "--site",
        "lab",
        "--camera",
        "cam1",
        "cam2",
        "--camera",
        "cam3",
        "--robot",
        "r1",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for name in ["ca.pem", "predictor.pem", "predictor.key", "foresight.toml", "predictor.json5"] {
        assert!(out.join(name).is_file(), "{name}");
    }
    for name in ["cam1", "cam2", "cam3", "r1", "reader"] {
        for ext in ["pem", "key", "json5"] {
            assert!(out.join(format!("{name}.{ext}")).is_file(), "{name}.{ext}");
        }
    }
    let config = foresight::node::Config::from_file(&out.join("foresight.toml")).unwrap();
    assert_eq!(config.site, "lab");
    let zenoh = config.zenoh.to_zenoh().unwrap();
    foresight::node::security::check_zenoh(&zenoh, false).unwrap();
    // The keys are readable by their owner only.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(out.join("cam1.key")).unwrap().permissions().mode();
        assert_eq!(mode & 0o077, 0, "{mode:o}");
    }
    let bad = foresight(&["certs", "--out", out.to_str().unwrap(), "--camera", "a/b"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(stderr(&bad).contains("`a/b` is not usable as a camera"), "{}", stderr(&bad));
}

/// A scenario whose map image is a named pipe: the service's loader blocks reading it
/// until the test writes it (or never), so the service is, for certain, still loading
/// when the test acts. Opening the pipe's write end without blocking succeeds exactly
/// when the loader has opened its read end: the phase is observed, not guessed.
fn write_blocking_scenario(dir: &Path) -> PathBuf {
    let image = dir.join("map.pgm");
    let made = std::process::Command::new("mkfifo").arg(&image).status().expect("mkfifo runs");
    assert!(made.success(), "mkfifo {}", image.display());
    std::fs::write(
        dir.join("map.yaml"),
        "image: map.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("objects.yaml"),
        "objects:\n  - {id: o0, class: bed, x: 1, y: 1, size: {width: 1, depth: 1}}\n",
    )
    .unwrap();
    image
}

/// Waits until `child` has the pipe's read end open and returns the write end; panics if
/// the child exits first or `limit` passes.
fn open_when_read(pipe: &Path, child: &mut std::process::Child, limit: Duration) -> std::fs::File {
    use std::os::unix::fs::OpenOptionsExt;
    let deadline = std::time::Instant::now() + limit;
    loop {
        match std::fs::OpenOptions::new().write(true).custom_flags(libc::O_NONBLOCK).open(pipe) {
            Ok(f) => return f,
            Err(e) if e.raw_os_error() == Some(libc::ENXIO) => {}
            Err(e) => panic!("opening {}: {e}", pipe.display()),
        }
        if let Some(status) = child.try_wait().unwrap() {
            panic!("exited before reading the map: {status:?}");
        }
        assert!(std::time::Instant::now() < deadline, "the map was not opened within {limit:?}");
        std::thread::sleep(Duration::from_millis(10));
    }
}

#[test]
fn a_signal_while_the_scenario_loads_exits_cleanly_with_a_log_line() {
    let dir = tempfile::tempdir().unwrap();
    let pipe = write_blocking_scenario(dir.path());
    let config = write_config(dir.path(), dir.path(), &format!("listen = [\"{}\"]", endpoint(free_port())));
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_foresight"))
        .args(["run", "--config", config.to_str().unwrap()])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Held open, never written: the loader stays blocked in the read for the whole test.
    let _writer = open_when_read(&pipe, &mut child, Duration::from_secs(120));
    let kill = std::process::Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap();
    assert!(kill.success());
    let deadline = std::time::Instant::now() + Duration::from_secs(60);
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        assert!(std::time::Instant::now() < deadline, "still running 60 s after SIGTERM");
        std::thread::sleep(Duration::from_millis(20));
    };
    let mut err = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
    assert!(status.success(), "{status:?}: {err}");
    assert!(err.contains("SIGTERM") && err.contains("stopped during start-up"), "{err}");
    assert!(!err.contains("scenario loaded"), "{err}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn hostile_ids_are_rejected_and_counted_and_beliefs_keep_flowing() {
    let (node, client) = peer_node_and_client(room(), fast_params()).await;
    let beliefs = client.declare_subscriber(keys().belief("**")).await.unwrap();
    settle().await;
    let k = keys();
    let at = Pose::new(3.0, 3.0, 0.0);
    // Blocking puts: the default congestion control drops a sample when the link's queue is
    // full (a starved machine, the 66 kB one in fragments), and the node must see all five.
    // 66,000 bytes: once aborted the node while writing the belief's key.
    let long = "x".repeat(66_000);
    put_blocking(&client, k.detections("cam"), &detection(&long, now(), at)).await;
    // 2,000 bytes: over the hard bound of every id.
    put_blocking(&client, k.detections("cam"), &detection(&"z".repeat(2000), now(), at)).await;
    // 129 bytes: over the configured default of 128.
    put_blocking(&client, k.detections("cam"), &detection(&"y".repeat(129), now(), at)).await;
    // `@` begins a reserved chunk: invisible to `beliefs/**`.
    put_blocking(&client, k.detections("cam"), &detection("@hidden", now(), at)).await;
    put_blocking(&client, k.detections("cam"), &detection("real", now(), at)).await;
    let s = node.wait_for(5.0, "all five taken", |s| s.detections.received == 5 && s.beliefs_published >= 1).await;
    assert_eq!(s.detections.decode_failed, 1, "66,000 bytes: a payload over the input size limit");
    assert_eq!(s.detections.invalid, 2, "2,000 bytes and @hidden: invalid at validation");
    assert_eq!(s.tracker.ids_too_long, 1, "129 bytes: over max_id_bytes");
    assert_eq!(s.people, 1);
    let got = within(5.0, "the real belief", beliefs.recv_async()).await.unwrap();
    assert_eq!(got.key_expr().as_str(), k.belief("real"));
    node.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn stamps_far_from_the_receive_time_cannot_freeze_or_fill_the_node() {
    let mut params = fast_params();
    params.tracker.max_people = 3;
    let (node, client) = peer_node_and_client(room(), params).await;
    let k = keys();
    let ten_years = 10.0 * 365.25 * 86_400.0;
    for i in 0..300 {
        put(
            &client,
            k.detections("cam"),
            &detection(&format!("ghost{i}"), now() + ten_years, Pose::new(3.0, 3.0, 0.0)),
        )
        .await;
    }
    // A real person's stamp from the future freezes nothing either.
    put(&client, k.detections("cam"), &detection("real", now() + ten_years, Pose::new(3.0, 3.0, 0.0))).await;
    for step in 0..5 {
        put(&client, k.detections("cam"), &detection("real", now(), Pose::new(3.0 + 0.1 * step as f64, 3.0, 0.0)))
            .await;
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let s = node.wait_for(5.0, "the real person tracked", |s| s.detections.received == 306 && s.people == 1).await;
    assert_eq!(s.tracker.stamps_out_of_window, 301);
    assert_eq!(s.tracker.refused, 0);
    assert_eq!(s.tracker.stale, 0, "later real observations are not stale");
    node.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn adapter_inputs_get_the_same_stamp_window_as_zenohs() {
    use foresight::adapter::{AdapterInput, InputMessage};
    use foresight::node::{NodeSettings, Predictor};
    // What the ROS 2 and LCM adapters send: observations through `adapter_inputs()`.
    let zenoh =
        foresight::node::ZenohSettings::loopback(foresight::node::Mode::Peer, vec![endpoint(free_port())], vec![]);
    let settings = NodeSettings {
        site: SITE.into(),
        building: std::sync::Arc::new(foresight::core::building::Building::single(room())),
        zenoh: zenoh.to_zenoh().unwrap(),
        params: fast_params(),
    };
    let node = within(10.0, "predictor start", Predictor::start(settings)).await.unwrap();
    let (inputs, stats) = (node.adapter_inputs(), node.stats());
    let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
    let task = tokio::spawn(async move { node.run(async move { stopped.await.ok() }).await.unwrap() });
    let ten_years = 10.0 * 365.25 * 86_400.0;
    let detection = |person: &str, stamp: f64| {
        AdapterInput::Message(InputMessage::Detection(detection(person, stamp, Pose::new(3.0, 3.0, 0.0))))
    };
    for i in 0..50 {
        inputs.send(detection(&format!("ghost{i}"), now() + ten_years)).await.unwrap();
    }
    inputs.send(detection("real", now())).await.unwrap();
    let deadline = std::time::Instant::now() + Duration::from_secs(5);
    let s = loop {
        let s = stats.snapshot();
        if s.people == 1 && s.tracker.stamps_out_of_window == 50 {
            break s;
        }
        assert!(std::time::Instant::now() < deadline, "{s:?}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    };
    assert_eq!(s.tracker.refused, 0);
    let _ = stop.send(());
    within(10.0, "predictor stop", task).await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_oversized_payload_is_refused_before_decoding() {
    let (node, client) = peer_node_and_client(room(), fast_params()).await;
    let k = keys();
    // A detection whose sensor id is 1 MB: refused by size, counted as not decodable.
    let mut d = detection("p", now(), Pose::new(3.0, 3.0, 0.0));
    d.sensor_id = "s".repeat(1 << 20);
    // Blocking puts: a megabyte in fragments must not be dropped by the sender's congestion
    // control on a loaded machine, or the node would have nothing to refuse.
    put_blocking(&client, k.detections("cam"), &d).await;
    put_blocking(&client, k.detections("cam"), &detection("p", now(), Pose::new(3.0, 3.0, 0.0))).await;
    let s = node.wait_for(15.0, "both taken", |s| s.detections.received == 2 && s.people == 1).await;
    assert_eq!(s.detections.decode_failed, 1);
    node.stop().await;
}

/// Puts `m`, waiting for the link instead of dropping it under congestion (so that every
/// sample sent reaches the node, which must account for each).
async fn put_blocking<M: foresight::node::codec::Schema>(s: &zenoh::Session, key: String, m: &M) {
    let put = s
        .put(key, foresight::node::codec::encode(m))
        .encoding(foresight::node::codec::encoding::<M>())
        .congestion_control(zenoh::qos::CongestionControl::Block);
    within(5.0, "put", put).await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn distinct_keys_beyond_the_caps_are_all_counted_and_the_tracked_person_keeps_its_beliefs() {
    // 10,000 sensor keys beyond the numbered cap, one sample each (a flood of distinct keys
    // once took the node to 1 GB and starved the tracked person's beliefs), with a tracked
    // person on a steady key throughout.
    const NUMBERED: usize = 64;
    const BEYOND: usize = 10_000;
    let mut params = fast_params();
    params.max_input_keys = NUMBERED;
    params.max_declared_keys = 8;
    let (node, client) = peer_node_and_client(room(), params).await;
    let beliefs = client.declare_subscriber(keys().belief("walker")).await.unwrap();
    settle().await;
    let k = keys();
    let walker = |x: f64| detection("walker", now(), Pose::new(x, 4.0, 0.0));
    // The walker's key is seen first: it is numbered, and declared from its second sample.
    put_blocking(&client, k.detections("walker_cam"), &walker(2.0)).await;
    node.wait_for(5.0, "the walker's key numbered", |s| s.input_keys_numbered == 1).await;
    let mut walker_sent = 1;
    // 63 keys up to the cap, then 10,000 beyond it; the walker every 100 of them.
    let flood = NUMBERED - 1 + BEYOND;
    for i in 0..flood {
        let d = detection("crowd", now(), Pose::new(3.0, 3.0, 0.0));
        put_blocking(&client, k.detections(&format!("cam{i}")), &d).await;
        if i % 100 == 0 {
            put_blocking(&client, k.detections("walker_cam"), &walker(2.0 + 0.05 * (i / 100) as f64)).await;
            walker_sent += 1;
        }
    }
    let sent = (flood + walker_sent) as u64;
    let s = node
        .wait_for(50.0, "every detection taken or counted", |s| s.detections.received + s.detections.queue_full >= sent)
        .await;
    // The input queue (65,536) holds all of them: none is dropped, each is taken once.
    assert_eq!((s.detections.received, s.detections.queue_full, s.other_keys), (sent, 0, 0));
    assert_eq!(s.input_keys_numbered, NUMBERED);
    assert_eq!(s.input_samples_unnumbered, BEYOND as u64, "the samples on keys beyond the cap, exactly");
    // One sample per flood key: none of them is steady, only the walker's key is declared.
    assert_eq!((s.input_keys_declared, s.input_keys_undeclared), (1, 0));
    assert_eq!(s.detections.rejected(), 0);
    assert_eq!(s.people, 2, "the walker and the crowd");
    // The walker's beliefs still follow it: one comes for its position after the flood.
    let last = walker(9.0);
    put_blocking(&client, k.detections("walker_cam"), &last).await;
    let got = within(10.0, "the walker's belief after the flood", async {
        loop {
            let sample = beliefs.recv_async().await.unwrap();
            let b: foresight::proto::GoalBelief =
                foresight::node::codec::decode_bytes(&sample.payload().to_bytes()).unwrap();
            if b.person_pose.as_ref().is_some_and(|p| (p.x - 9.0).abs() < 0.5) {
                break b;
            }
        }
    })
    .await;
    assert_eq!(got.person_id, "walker");
    let s = node.stop().await;
    assert_eq!(s.detections.received, sent + 1);
}

#[test]
fn scenario_bombs_are_refused_with_the_file_named() {
    let dir = tempfile::tempdir().unwrap();
    write_scenario(dir.path());
    // A PGM header claiming 100,000 × 100,000 pixels.
    let mut pgm = b"P5\n100000 100000\n255\n".to_vec();
    pgm.extend([254u8; 64]);
    std::fs::write(dir.path().join("map.pgm"), pgm).unwrap();
    let out = foresight(&["regions", dir.path().to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert!(err.contains("map.pgm") && err.contains("10000000000 cells"), "{err}");
}

/// Hostile input on stable: the same properties as the cargo-fuzz targets in `fuzz/`
/// (decode + validate, decode-then-apply, the file loaders), with proptest's generators,
/// bounded in cases so that the suite stays well under two minutes in CI.
mod hostile {
    use super::*;
    use foresight::core::scenario::Scenario;
    use foresight::core::tracking::{Detection, InteractionObs, Observation, RangeObs, RobotObs, MAX_ID_BYTES};
    use foresight::engine::{Engine, EngineSettings};
    use foresight::files::csv_tables::{parse_counts, parse_sequences};
    use foresight::files::map::{decode_image_within, parse_map_yaml, FileLimits};
    use foresight::files::objects::parse_objects_within;
    use foresight::proto;
    use foresight::wire::{decode_validated, stamp_to_proto};
    use proptest::prelude::*;
    use prost::Message;
    use std::collections::BTreeMap;
    use std::sync::{Arc, OnceLock};

    fn scenario() -> Arc<Scenario> {
        static ROOM: OnceLock<Arc<Scenario>> = OnceLock::new();
        ROOM.get_or_init(room).clone()
    }

    fn id_ok(s: &str) -> bool {
        !s.is_empty() && s.len() <= MAX_ID_BYTES && !s.starts_with('@') && !s.contains(['/', '*', '$', '?', '#'])
    }

    /// Any number, the awkward ones often.
    fn number() -> impl Strategy<Value = f64> {
        prop_oneof![
            Just(f64::NAN),
            Just(f64::INFINITY),
            Just(-f64::INFINITY),
            Just(1e300),
            Just(-0.0),
            -20.0..20.0f64,
            any::<f64>(),
        ]
    }

    /// Any id, the awkward ones often.
    fn id() -> impl Strategy<Value = String> {
        prop_oneof![
            Just(String::new()),
            Just("@x".to_owned()),
            Just("a/b".to_owned()),
            Just("*".to_owned()),
            Just("x".repeat(MAX_ID_BYTES + 1)),
            "[a-z0-9_]{1,12}",
            any::<String>(),
        ]
    }

    fn detection_msg() -> impl Strategy<Value = proto::PersonDetection> {
        (id(), id(), number(), number(), proptest::option::of(number()), proptest::option::of(number()), -1e10..4e9f64)
            .prop_map(|(sensor, person, bearing, x, range, yaw, stamp)| proto::PersonDetection {
                stamp: Some(stamp_to_proto(stamp)),
                sensor_id: sensor,
                sensor_pose: Some(proto::Pose2D { x, y: 1.0, theta: 0.0 }),
                person_id: person,
                bearing,
                range,
                body_yaw: yaw,
                confidence: 1.0,
                level: String::new(),
            })
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2000, failure_persistence: None, ..ProptestConfig::default() })]

        #[test]
        fn any_bytes_decode_to_a_valid_observation_or_a_typed_error(kind in 0u8..4, bytes in proptest::collection::vec(any::<u8>(), 0..256)) {
            match kind {
                0 => if let Ok(d) = decode_validated::<proto::PersonDetection, Detection>(&bytes) {
                    prop_assert!(d.stamp.is_finite() && d.bearing.is_finite() && id_ok(&d.person_id) && id_ok(&d.sensor_id));
                },
                1 => if let Ok(r) = decode_validated::<proto::RangeReading, RangeObs>(&bytes) {
                    prop_assert!(r.range.is_finite() && r.range >= 0.0 && id_ok(&r.person_id));
                },
                2 => if let Ok(i) = decode_validated::<proto::Interaction, InteractionObs>(&bytes) {
                    prop_assert!(id_ok(&i.person_id) && id_ok(&i.sensor_id));
                },
                _ => if let Ok(r) = decode_validated::<proto::RobotState, RobotObs>(&bytes) {
                    prop_assert!(r.pose.x.is_finite() && id_ok(&r.robot_id));
                },
            }
        }

        #[test]
        fn structured_detections_validate_exactly_when_their_fields_are_sane(m in detection_msg()) {
            let sane = id_ok(&m.person_id)
                && id_ok(&m.sensor_id)
                && m.bearing.is_finite()
                && m.sensor_pose.is_some_and(|p| p.x.is_finite())
                && m.range.is_none_or(|r| r.is_finite() && r >= 0.0)
                && m.body_yaw.is_none_or(f64::is_finite)
                && m.encoded_len() <= foresight::wire::MAX_INPUT_BYTES;
            let got = decode_validated::<proto::PersonDetection, Detection>(&m.encode_to_vec());
            prop_assert_eq!(got.is_ok(), sane, "{:?}", got);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 200, failure_persistence: None, ..ProptestConfig::default() })]

        #[test]
        fn decode_then_apply_keeps_the_engine_within_its_bounds(
            steps in proptest::collection::vec((0u8..7, detection_msg(), proptest::collection::vec(any::<u8>(), 0..64)), 1..40)
        ) {
            let mut settings = EngineSettings { max_robots: 2, ..EngineSettings::default() };
            settings.tracker.max_people = 4;
            let mut engine = Engine::new(scenario(), settings);
            let mut now = 1.0e9;
            for (kind, mut det, bytes) in steps {
                let observation = match kind {
                    0 => {
                        // Around the receive time, some outside the stamp window.
                        det.stamp = Some(stamp_to_proto(now + bytes.len() as f64 * 0.5 - 12.0));
                        decode_validated::<proto::PersonDetection, Detection>(&det.encode_to_vec()).map(Observation::Detection).ok()
                    }
                    1 => decode_validated::<proto::RangeReading, RangeObs>(&bytes).map(Observation::Range).ok(),
                    2 => decode_validated::<proto::Interaction, InteractionObs>(&bytes).map(Observation::Interaction).ok(),
                    3 => decode_validated::<proto::RobotState, RobotObs>(&bytes).map(Observation::Robot).ok(),
                    4 => { engine.robot_alive(&String::from_utf8_lossy(&bytes), bytes.len() % 2 == 0); None }
                    5 => { now += f64::from(bytes.len() as u8) * 0.5; None }
                    _ => {
                        let round = engine.round(now);
                        prop_assert!(round.beliefs.len() <= 4 && round.placements.len() <= 2);
                        for b in &round.beliefs {
                            let total: f64 = b.belief.probabilities().iter().sum();
                            prop_assert!((total - 1.0).abs() < 1e-6, "{}", total);
                        }
                        None
                    }
                };
                if let Some(o) = observation {
                    engine.observe_received(o, now);
                }
                let c = engine.counters();
                prop_assert!(c.people <= 4 && c.robots_live <= 2);
            }
        }

        #[test]
        fn the_file_loaders_give_a_value_or_an_error_naming_the_file(kind in 0u8..5, text in ".{0,400}", bytes in proptest::collection::vec(any::<u8>(), 0..200)) {
            let limits = FileLimits { max_cells: 1 << 16, ..FileLimits::default() };
            let named = |e: foresight::files::LoadError, file: &str| e.to_string().contains(file);
            match kind {
                0 => if let Err(e) = parse_map_yaml(Path::new("map.yaml"), &text) { prop_assert!(named(e, "map.yaml")) },
                1 => {
                    let meta = parse_map_yaml(Path::new("m.yaml"), "image: m.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\noccupied_thresh: 0.65\nfree_thresh: 0.196\n").unwrap();
                    let mut image = b"P5\n".to_vec();
                    image.extend(&bytes);
                    match decode_image_within(&meta, &image, &limits) {
                        Ok((w, h, cells)) => prop_assert!(w * h == cells.len() && cells.len() as u64 <= limits.max_cells),
                        Err(e) => prop_assert!(named(e, "m.pgm")),
                    }
                }
                2 => if let Err(e) = parse_objects_within(Path::new("objects.yaml"), &text, &BTreeMap::new(), &limits) { prop_assert!(named(e, "objects.yaml")) },
                3 => if let Err(e) = parse_counts(Path::new("model.csv"), &text) { prop_assert!(named(e, "model.csv")) },
                _ => if let Err(e) = parse_sequences(Path::new("seq.csv"), &text) { prop_assert!(named(e, "seq.csv")) },
            }
        }
    }
}
