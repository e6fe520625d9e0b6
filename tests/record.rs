//! Recording and replay end to end: `foresight demo --record`, `foresight run --record`
//! and `foresight replay`, with the recordings read by the reference MCAP implementation
//! (Python `mcap`, `mcap-protobuf-support`, CRC validation on).

use crate::util::{foresight, path_str, stderr, stdout, write_scenario};
use foresight::demo::synthetic::{publish_frame, SyntheticPeople, SyntheticSettings};
use foresight::node::codec;
use foresight::node::{now, Keys, Mode, ZenohSettings};
use foresight::proto;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Arc;
use std::time::{Duration, Instant};

const CHECK: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/python/mcap_check.py");

/// `mcap_check.py ARGS` in the reference environment: its JSON output (`check`), or `None`
/// (skipped, with a message) without the environment.
fn python(args: &[&str]) -> Option<Value> {
    let python = foresight_testkit::python()?;
    let out = Command::new(python).arg(CHECK).args(args).output().unwrap();
    assert!(out.status.success(), "mcap_check.py {args:?}: {}", String::from_utf8_lossy(&out.stderr));
    Some(if out.stdout.is_empty() { Value::Null } else { serde_json::from_slice(&out.stdout).unwrap() })
}

/// The (topic, payload) of every belief and placement, in file order.
fn outputs(report: &Value) -> Vec<(String, String)> {
    report["outputs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| (o[0].as_str().unwrap().to_owned(), o[1].as_str().unwrap().to_owned()))
        .collect()
}

/// `foresight demo` for `seconds`, recorded to `dir/demo.mcap`.
fn record_demo(dir: &Path, seconds: &str) -> PathBuf {
    let file = dir.join("demo.mcap");
    let out = foresight(&["demo", "--seconds", seconds, "--people", "3", "--record", &path_str(&file)]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stdout(&out).contains("recorded "), "{}", stdout(&out));
    file
}

/// "identical to the recording: A of B" → (A, B).
fn identical(stdout: &str) -> (u64, u64) {
    let line = stdout.lines().find(|l| l.starts_with("rounds with outputs identical")).expect(stdout);
    let nums: Vec<u64> =
        line.split(|c: char| !c.is_ascii_digit()).filter(|s| !s.is_empty()).map(|s| s.parse().unwrap()).collect();
    (nums[0], nums[1])
}

#[test]
fn a_demo_recording_is_standard_mcap_and_replays_to_identical_outputs_with_or_without_them() {
    let dir = tempfile::tempdir().unwrap();
    let file = record_demo(dir.path(), "5");

    // Replay with nothing but the file: every round's outputs byte-identical.
    let replayed = dir.path().join("replayed.mcap");
    let out = foresight(&["replay", &path_str(&file), "--out", &path_str(&replayed)]);
    assert!(out.status.success(), "{}", stderr(&out));
    let (same, rounds) = identical(&stdout(&out));
    assert!(rounds >= 3, "{}", stdout(&out));
    assert_eq!(same, rounds, "{}", stdout(&out));

    let Some(recorded) = python(&["check", &path_str(&file)]) else { return };
    // Every channel protobuf with its schema, on a foresight key expression; chunked, zstd.
    let channels = recorded["channels"].as_array().unwrap();
    for c in channels {
        assert_eq!(c["encoding"], "protobuf", "{c}");
        assert_eq!(c["schema_encoding"], "protobuf", "{c}");
        assert!(c["schema"].as_str().is_some_and(|s| s.starts_with("foresight.")), "{c}");
        assert!(c["topic"].as_str().unwrap().starts_with("foresight/demo/"), "{c}");
    }
    let schemas: Vec<&str> = channels.iter().map(|c| c["schema"].as_str().unwrap()).collect();
    for s in [
        "foresight.v1.PersonDetection",
        "foresight.v1.RangeReading",
        "foresight.v1.RobotState",
        "foresight.v1.GoalBelief",
        "foresight.v1.Placement",
        "foresight.record.v1.Round",
        "foresight.record.v1.RobotPresence",
    ] {
        assert!(schemas.contains(&s), "no {s} channel in {schemas:?}");
    }
    assert!(channels.iter().any(|c| c["topic"] == "foresight/demo/rounds"));
    // Every message decoded with the embedded schema.
    assert_eq!(recorded["decoded"], recorded["message_count"]);
    assert!(recorded["chunks"].as_u64().unwrap() >= 1);
    assert_eq!(recorded["compression"], serde_json::json!(["zstd"]));
    let attachments = recorded["attachments"].as_array().unwrap();
    for a in ["scenario/map.yaml", "scenario/objects.yaml", "model/interaction_model.csv"] {
        assert!(attachments.iter().any(|x| x == a), "{a} missing from {attachments:?}");
    }
    assert_eq!(recorded["metadata"]["foresight.recording.end"]["dropped"], "0");
    for b in recorded["beliefs"].as_array().unwrap() {
        assert!((b["sum"].as_f64().unwrap() - 1.0).abs() < 1e-9, "{b}");
    }
    let expected = outputs(&recorded);
    assert!(
        expected.iter().any(|(t, _)| t.contains("/beliefs/")) && expected.iter().any(|(t, _)| t.contains("/placement"))
    );

    // The replay's file, read by the reference reader: the same messages, bit for bit.
    let again = python(&["check", &path_str(&replayed)]).unwrap();
    assert_eq!(outputs(&again), expected);

    // Stripped of its outputs (by the reference writer), the recording replays to them.
    let stripped = dir.path().join("stripped.mcap");
    python(&["strip", &path_str(&file), &path_str(&stripped)]).unwrap();
    assert!(outputs(&python(&["check", &path_str(&stripped)]).unwrap()).is_empty());
    let recomputed = dir.path().join("recomputed.mcap");
    let out = foresight(&["replay", &path_str(&stripped), "--out", &path_str(&recomputed)]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stdout(&out).contains("no outputs to compare"), "{}", stdout(&out));
    assert_eq!(outputs(&python(&["check", &path_str(&recomputed)]).unwrap()), expected);

    // Another method on the same recording: the filter's beliefs, valid and not the paper's.
    let config = dir.path().join("filter.toml");
    let model = concat!(env!("CARGO_MANIFEST_DIR"), "/config/interaction_model.csv");
    std::fs::write(&config, format!("site = \"demo\"\npredictor = \"filter\"\n[model]\nfile = \"{model}\"\n")).unwrap();
    let other = dir.path().join("filter.mcap");
    let out = foresight(&["replay", &path_str(&file), "--config", &path_str(&config), "--out", &path_str(&other)]);
    assert!(out.status.success(), "{}", stderr(&out));
    let (same, n) = identical(&stdout(&out));
    assert_eq!(n, rounds);
    assert!(same < n, "the filter gave the paper's outputs in every round: {}", stdout(&out));
    let filtered = python(&["check", &path_str(&other)]).unwrap();
    let beliefs = filtered["beliefs"].as_array().unwrap();
    assert!(!beliefs.is_empty());
    for b in beliefs {
        assert!((b["sum"].as_f64().unwrap() - 1.0).abs() < 1e-9, "{b}");
    }
    assert_ne!(outputs(&filtered), expected);
}

#[test]
fn a_damaged_recording_is_an_error_naming_the_file_and_what_is_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let file = record_demo(dir.path(), "2");
    let bytes = std::fs::read(&file).unwrap();

    let truncated = dir.path().join("truncated.mcap");
    std::fs::write(&truncated, &bytes[..bytes.len() * 2 / 3]).unwrap();
    let out = foresight(&["replay", &path_str(&truncated)]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(err.contains("truncated.mcap") && err.contains("ended in the middle of a record"), "{err}");

    // One byte changed in the middle of the data: the reader says the file is damaged.
    let mut bad = bytes.clone();
    let at = bytes.len() / 2;
    bad[at] ^= 0x55;
    let corrupt = dir.path().join("corrupt.mcap");
    std::fs::write(&corrupt, &bad).unwrap();
    let out = foresight(&["replay", &path_str(&corrupt)]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let err = stderr(&out);
    // What says so depends on where the byte falls (the demo records by the wall clock,
    // so its layout differs from run to run): a chunk's CRC or its compressed stream, a
    // record's length, the data section's CRC. The file is damaged, whatever its records
    // seemed to say before the check that failed.
    assert!(err.contains("corrupt.mcap") && err.contains("not a readable MCAP file"), "{err}");

    let not_mcap = dir.path().join("text.mcap");
    std::fs::write(&not_mcap, "hello").unwrap();
    let out = foresight(&["replay", &path_str(&not_mcap)]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("text.mcap"), "{}", stderr(&out));
}

fn write_config(dir: &Path, listen: &str, record: &Path) -> PathBuf {
    let model = concat!(env!("CARGO_MANIFEST_DIR"), "/config/interaction_model.csv");
    let text = format!(
        "site = \"rec\"\n[scenario]\ndir = \".\"\n[model]\nfile = \"{model}\"\n[zenoh]\nlisten = [\"{listen}\"]\n\
         [node]\nbelief_interval_s = 0.2\n[record]\nfile = \"{}\"\n",
        record.display()
    );
    let path = dir.join("foresight.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_beliefs_in_a_service_recording_are_those_a_zenoh_subscriber_received() {
    let dir = tempfile::tempdir().unwrap();
    write_scenario(dir.path());
    let ep = format!("tcp/127.0.0.1:{}", foresight_testkit::free_port());
    let file = dir.path().join("service.mcap");
    let config = write_config(dir.path(), &ep, &file);
    let child = Command::new(env!("CARGO_BIN_EXE_foresight"))
        .args(["run", "--config", &path_str(&config)])
        .stderr(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let keys = Keys::new("rec").unwrap();
    let deadline = Instant::now() + Duration::from_secs(30);
    // Connect, then wait for the node's regions queryable (it is up).
    let session = loop {
        assert!(Instant::now() < deadline, "the service never answered");
        let z = ZenohSettings::loopback(Mode::Peer, vec![], vec![ep.clone()]).to_zenoh().unwrap();
        if let Ok(s) = zenoh::open(z).await {
            let replies = s.get(keys.regions()).timeout(Duration::from_secs(1)).await.unwrap();
            if let Ok(reply) = replies.recv_async().await {
                if reply.result().is_ok() {
                    break s;
                }
            }
            s.close().await.unwrap();
        }
        tokio::time::sleep(Duration::from_millis(200)).await;
    };
    let beliefs = session.declare_subscriber(keys.belief("*")).await.unwrap();
    let scenario = foresight::files::load_scenario(dir.path(), &Default::default()).unwrap().scenario;
    let mut people =
        SyntheticPeople::new(Arc::new(scenario), SyntheticSettings { people: 2, seed: 3, ..Default::default() });
    for _ in 0..30 {
        let frame = people.step(now(), 0.1);
        publish_frame(&session, &keys, &frame).await;
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    // Let the last round go out, then stop the service.
    tokio::time::sleep(Duration::from_millis(600)).await;
    let status = Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap();
    assert!(status.success());
    let exit = tokio::task::spawn_blocking(move || child.wait_with_output()).await.unwrap().unwrap();
    assert!(exit.status.success(), "{}", String::from_utf8_lossy(&exit.stderr));
    let mut received = Vec::new();
    while let Ok(Some(s)) = beliefs.try_recv() {
        let payload = s.payload().to_bytes().to_vec();
        codec::decode_bytes::<proto::GoalBelief>(&payload).unwrap();
        received.push((s.key_expr().as_str().to_owned(), hex(&payload)));
    }
    session.close().await.unwrap();
    assert!(received.len() >= 5, "only {} beliefs received", received.len());
    let Some(report) = python(&["check", &path_str(&file)]) else { return };
    let recorded: Vec<(String, String)> = report["beliefs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| (b["topic"].as_str().unwrap().to_owned(), b["data"].as_str().unwrap().to_owned()))
        .collect();
    assert_eq!(recorded, received);
    assert!(report["channels"].as_array().unwrap().iter().any(|c| c["topic"] == "foresight/rec/rounds"));
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}
