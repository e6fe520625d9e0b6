//! ROS 2 (rmw_zenoh) and LCM robots on one `foresight run`, next to a Zenoh robot, checked
//! against the third-party implementations (eclipse-zenoh, rosbags, lcm and lcm-gen) by
//! `tests/python/mixed_fleet.py`, inside a network namespace of the test's own (LCM
//! multicast needs a route; nothing leaves the namespace's loopback).

use foresight_testkit::{netns_available, python, workspace_root};
use std::process::Command;

#[test]
fn a_zenoh_a_ros2_and_an_lcm_robot_share_one_service() {
    let Some(python) = python() else { return };
    if !netns_available() {
        return;
    }
    let root = workspace_root();
    let work = tempfile::tempdir().unwrap();
    let lcm_gen = python.with_file_name("lcm-gen");
    let out = Command::new(&lcm_gen)
        .arg("--python")
        .arg("--ppath")
        .arg(work.path())
        .arg(root.join("lcm/foresight.lcm"))
        .output()
        .expect("lcm-gen runs");
    assert!(out.status.success(), "lcm-gen: {}", String::from_utf8_lossy(&out.stderr));
    let script = "ip link set lo up && ip route add 239.0.0.0/8 dev lo && exec \"$@\"";
    let out = Command::new("timeout")
        .args(["120", "unshare", "-n", "sh", "-c", script, "sh"])
        .arg(&python)
        .arg(root.join("tests/python/mixed_fleet.py"))
        .arg(env!("CARGO_BIN_EXE_foresight"))
        .arg(&root)
        .arg(work.path())
        .output()
        .expect("the mixed-fleet script runs");
    let log = std::fs::read_to_string(work.path().join("foresight.log")).unwrap_or_default();
    let tail: String = log.lines().rev().take(40).collect::<Vec<_>>().into_iter().rev().collect::<Vec<_>>().join("\n");
    assert!(
        out.status.success(),
        "mixed fleet failed: {}\n{}\n--- foresight.log (tail) ---\n{tail}",
        String::from_utf8_lossy(&out.stderr),
        String::from_utf8_lossy(&out.stdout)
    );
    let measured: serde_json::Value = serde_json::from_slice(
        out.stdout.split(|&b| b == b'\n').rfind(|l| l.starts_with(b"{")).expect("a JSON line of measurements"),
    )
    .unwrap();
    eprintln!("mixed fleet: {measured}");
    assert!(measured["rounds_with_all_three"].as_u64().unwrap() >= 1);
}
