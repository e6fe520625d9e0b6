//! LC02/LC03 against the LCM project's C library (the `lcm` wheel), both ways, in a
//! network namespace of the test's own: the test re-runs itself under `unshare -n` with a
//! multicast route on its loopback. foresight fragments a 500-region belief (about 6 kB,
//! more than macOS's LCM datagram) that the library reassembles; the library fragments a
//! 70 kB detection that foresight's reassembly puts together.

use foresight_lcm::types::{Detection, GoalBelief, LcmMessage, Pose2d, RegionProbability};
use foresight_lcm::udpm::{self, Reassembly, UdpmUrl};
use foresight_testkit::{netns_available, python, workspace_root};
use std::io::{BufRead, BufReader};
use std::net::{SocketAddr, SocketAddrV4};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const INSIDE: &str = "FORESIGHT_LCM_NETNS_DIR";
const URL: &str = "udpm://239.255.76.67:7667?ttl=0";

fn hex(b: &[u8]) -> String {
    b.iter().map(|b| format!("{b:02x}")).collect()
}

#[test]
fn lc03_both_ways_with_the_lcm_library() {
    let Some(dir) = std::env::var_os(INSIDE) else {
        let Some(python) = python() else { return };
        if !netns_available() {
            return;
        }
        let work = tempfile::tempdir().unwrap();
        let out = Command::new(python.with_file_name("lcm-gen"))
            .arg("--python")
            .arg("--ppath")
            .arg(work.path())
            .arg(workspace_root().join("lcm/foresight.lcm"))
            .output()
            .unwrap();
        assert!(out.status.success(), "lcm-gen: {}", String::from_utf8_lossy(&out.stderr));
        let script = "ip link set lo up && ip route add 239.0.0.0/8 dev lo && exec \"$@\"";
        let out = Command::new("timeout")
            .args(["60", "unshare", "-n", "sh", "-c", script, "sh"])
            .arg(std::env::current_exe().unwrap())
            .args(["--exact", "lc03_both_ways_with_the_lcm_library", "--nocapture", "--test-threads=1"])
            .env(INSIDE, work.path())
            .env("FORESIGHT_PYTHON", &python)
            .output()
            .unwrap();
        let text = format!("{}\n{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
        assert!(out.status.success() && text.contains("1 passed"), "inside the namespace:\n{text}");
        return;
    };
    let python = std::env::var_os("FORESIGHT_PYTHON").unwrap();
    let url: UdpmUrl = URL.parse().unwrap();
    let socket = udpm::std_socket(&url).unwrap();
    socket.set_read_timeout(Some(Duration::from_millis(200))).unwrap();
    let mut peer = Command::new(python)
        .arg(workspace_root().join("tests/python/lcm_lc03_peer.py"))
        .arg(&dir)
        .arg(URL)
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(peer.stdout.take().unwrap()).lines();
    assert_eq!(lines.next().unwrap().unwrap(), "ready");

    let belief = GoalBelief {
        utime: 1_700_000_000_000_000,
        person_id: "alice".into(),
        person_pose: Pose2d { x: 1.0, y: 2.0, theta: 0.5 },
        last_region_id: None,
        regions: (0..500).map(|i| RegionProbability { region_id: i, probability: 1.0 / 500.0 }).collect(),
        level: String::new(),
    };
    let payload = belief.encode();
    let datagrams = udpm::datagrams(1, "FORESIGHT_T_BELIEFS", &payload);
    assert!(datagrams.len() > 1, "a 500-region belief is fragmented");
    let group = SocketAddr::V4(SocketAddrV4::new(url.group, url.port));
    for d in &datagrams {
        socket.send_to(d, group).unwrap();
    }
    let got: serde_json::Value = serde_json::from_str(&lines.next().unwrap().unwrap()).unwrap();
    assert_eq!(got["payload"], hex(&payload), "the library reassembled other bytes");
    assert_eq!(got["reencoded"], hex(&payload));
    assert_eq!(got["num_regions"], 500);

    // The other way: the library's fragments of a 70 kB detection.
    let sent: serde_json::Value = serde_json::from_str(&lines.next().unwrap().unwrap()).unwrap();
    let mut reassembly = Reassembly::default();
    let mut buf = vec![0u8; 65_536];
    let deadline = Instant::now() + Duration::from_secs(10);
    let message = loop {
        assert!(Instant::now() < deadline, "no reassembled detection; counters {:?}", reassembly.counters);
        let Ok((n, from)) = socket.recv_from(&mut buf) else { continue };
        if let Some(m) = reassembly.push(from, &buf[..n], Instant::now()) {
            if m.channel == "FORESIGHT_T_DETECTIONS" {
                break m;
            }
        }
    };
    assert_eq!(serde_json::Value::String(hex(&message.payload)), sent["sent"]);
    let d = Detection::decode(&message.payload).unwrap();
    assert_eq!((d.sensor_id.len(), d.person_id.as_str(), d.range), (70_000, "p", Some(2.0)));
    assert_eq!(reassembly.counters.malformed + reassembly.counters.bad_magic, 0);
    assert!(peer.wait().unwrap().success());
}
