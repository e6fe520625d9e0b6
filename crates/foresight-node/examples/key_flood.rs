//! The input-key flood (RELIABILITY.md, "Input-key bookkeeping"): a node on loopback
//! takes detections on many distinct sensor keys (`foresight/flood/detections/camN`, one
//! sample per key) while one tracked person walks in front of a steady key
//! (`detections/walker_cam`, 20 Hz). It prints the samples per second the node took on
//! the first 4,096 flood keys and on those after, the node's peak memory, and the
//! tracked person's beliefs per second during the flood.
//!
//! ```text
//! cargo run -p foresight-node --example key_flood -- [KEYS (100000)] [SECONDS (60)]
//! cargo run --release -p foresight-node --example key_flood -- --load [DETECTIONS (1000000)] [IDS (100000)] [SECONDS (300)]
//! ```
//!
//! `--load` is the load test: DETECTIONS detections as fast as the node takes them, of
//! IDS distinct people seen by IDS distinct sensors (detection `i` is person `p{i % IDS}`
//! on `detections/cam{i % IDS}`), then a state from each of IDS distinct robots without a
//! liveliness token; afterwards the tracked person's beliefs for 5 s more.
//!
//! The node runs in this process; the flood comes from a child process (this binary with
//! `publish ENDPOINT KEYS`), so that the peak memory (`VmHWM`) is the node's. The flood is
//! put with congestion control `Block`: the publisher waits for the node instead of
//! dropping, so the rates are what the node takes. The walker's camera is another host
//! (its own session and link). The flood stops after SECONDS.

use foresight_adapter::InputTap;
use foresight_core::building::Building;
use foresight_core::tracking::Stamp;
use foresight_node::Rounds;
use foresight_node::{codec, Keys, Mode, NodeParams, NodeSettings, Predictor, ZenohSettings};
use foresight_wire::{proto, stamp_to_proto};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use zenoh::qos::CongestionControl;

const SITE: &str = "flood";
/// Flood keys counted in the first part (the default `max_input_keys`).
const FIRST: u64 = 4096;
const WALKER_KEY: &str = "walker_cam";

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let rt = tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build().unwrap();
    if args.get(1).map(String::as_str) == Some("publish") {
        let flood =
            Flood { detections: args[3].parse().unwrap(), ids: args[4].parse().unwrap(), load: args[5] == "load" };
        rt.block_on(publish(&args[2], flood));
        return;
    }
    let load = args.get(1).map(String::as_str) == Some("--load");
    let args = &args[1 + usize::from(load)..];
    let arg = |i: usize, default: f64| args.get(i).map_or(default, |s| s.parse().expect("a number"));
    let flood = if load {
        Flood { detections: arg(0, 1e6) as u64, ids: arg(1, 1e5) as u64, load }
    } else {
        let keys = arg(0, 1e5) as u64;
        Flood { detections: keys, ids: keys, load }
    };
    rt.block_on(node(flood, arg(if load { 2 } else { 1 }, if load { 300.0 } else { 60.0 })));
}

/// When the node's loop took the flood's samples.
#[derive(Default)]
struct Taken {
    flood: u64,
    walker: u64,
    start: Option<Instant>,
    first_done: Option<Instant>,
    last: Option<Instant>,
}

struct Tap(Arc<Mutex<Taken>>);

impl InputTap for Tap {
    fn input(&mut self, key: &str, _schema: &'static str, _payload: &[u8], _received: Stamp) {
        let mut t = self.0.lock().unwrap();
        if key.ends_with(WALKER_KEY) {
            t.walker += 1;
            return;
        }
        let now = Instant::now();
        t.flood += 1;
        t.start.get_or_insert(now);
        if t.flood == FIRST {
            t.first_done = Some(now);
        }
        t.last = Some(now);
    }
    fn robot_alive(&mut self, _: &str, _: bool, _: Stamp) {}
    fn robot_lease(&mut self, _: &str, _: f64, _: Stamp) {}
}

/// `VmHWM` and `VmRSS` of this process, MiB.
fn memory_mib() -> (f64, f64) {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let field = |name: &str| {
        status
            .lines()
            .find_map(|l| l.strip_prefix(name))
            .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
            .map_or(0.0, |kb| kb / 1024.0)
    };
    (field("VmHWM:"), field("VmRSS:"))
}

/// What the flood sends: `detections` of `ids` distinct sensor keys (and, with `load`,
/// people; then `ids` robot states).
#[derive(Debug, Clone, Copy)]
struct Flood {
    detections: u64,
    ids: u64,
    load: bool,
}

impl Flood {
    fn samples(&self) -> u64 {
        self.detections + if self.load { self.ids } else { 0 }
    }
}

async fn node(flood: Flood, seconds: f64) {
    let keys = flood.samples();
    let ep = format!("tcp/127.0.0.1:{}", foresight_testkit::free_port());
    let mut params = NodeParams { rounds: Rounds::Every(0.1), stats_interval_s: 3600.0, ..NodeParams::default() };
    params.tracker.person_ttl_s = 30.0;
    let zenoh = ZenohSettings::loopback(Mode::Peer, vec![ep.clone()], vec![]).to_zenoh().unwrap();
    let scenario = Arc::new(foresight_testkit::room());
    let settings = NodeSettings { site: SITE.into(), building: Arc::new(Building::single(scenario)), zenoh, params };
    let mut predictor = Predictor::start(settings).await.unwrap();
    let taken = Arc::new(Mutex::new(Taken::default()));
    predictor.add_input_tap(Box::new(Tap(taken.clone())));
    let beliefs = Arc::new(AtomicU64::new(0));
    let b = beliefs.clone();
    // The predictor's own puts reach its session's subscribers.
    let _sub = predictor
        .session()
        .declare_subscriber(Keys::new(SITE).unwrap().belief("walker"))
        .callback(move |_| {
            b.fetch_add(1, Ordering::Relaxed);
        })
        .await
        .unwrap();
    let stats = predictor.stats();
    let (stop_tx, stop_rx) = tokio::sync::oneshot::channel::<()>();
    let task = tokio::spawn(predictor.run(async move { stop_rx.await.ok() }));
    let (hwm_idle, _) = memory_mib();
    let mut child = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "publish",
            &ep,
            &flood.detections.to_string(),
            &flood.ids.to_string(),
            if flood.load { "load" } else { "keys" },
        ])
        .spawn()
        .unwrap();
    // Beliefs of the tracked person before the flood (it starts 3 s after the walker).
    tokio::time::sleep(Duration::from_secs(3)).await;
    let beliefs_before = beliefs.load(Ordering::Relaxed);
    let flood_start = Instant::now();
    let beliefs_at_flood = beliefs_before;
    let deadline = Instant::now() + Duration::from_secs_f64(seconds);
    loop {
        tokio::time::sleep(Duration::from_secs(1)).await;
        let t = taken.lock().unwrap();
        let s = stats.snapshot();
        eprintln!(
            "{:5.1} s: flood {} taken, walker {}, beliefs {}, declared {}, queue_full {}, rss {:.0} MiB",
            flood_start.elapsed().as_secs_f64(),
            t.flood,
            t.walker,
            beliefs.load(Ordering::Relaxed),
            s.input_keys_declared,
            s.detections.queue_full,
            memory_mib().1
        );
        if t.flood >= keys || Instant::now() >= deadline {
            break;
        }
    }
    let flood_secs = flood_start.elapsed().as_secs_f64();
    let beliefs_during = beliefs.load(Ordering::Relaxed) - beliefs_at_flood;
    // And after it: the tracked person's beliefs go on.
    tokio::time::sleep(Duration::from_secs(5)).await;
    let beliefs_after = beliefs.load(Ordering::Relaxed) - beliefs_at_flood - beliefs_during;
    let _ = child.kill();
    let _ = child.wait();
    let _ = stop_tx.send(());
    let end = task.await.unwrap().unwrap();
    let t = taken.lock().unwrap();
    let rate = |n: u64, a: Option<Instant>, b: Option<Instant>| match (a, b) {
        (Some(a), Some(b)) if b > a => n as f64 / (b - a).as_secs_f64(),
        _ => f64::NAN,
    };
    let first = rate(FIRST.min(t.flood), t.start, t.first_done.or(t.last));
    let after = rate(t.flood.saturating_sub(FIRST), t.first_done, t.last);
    let (hwm, rss) = memory_mib();
    println!("flood {flood:?}: {keys} samples sent; taken {} in {flood_secs:.1} s", t.flood);
    println!("tracked person after the flood: {:.2} beliefs/s over 5 s", beliefs_after as f64 / 5.0);
    println!("samples/s on the first {FIRST} keys: {first:.0}; on the keys after: {after:.0}");
    println!(
        "tracked person: {:.2} beliefs/s during the flood ({beliefs_during} in {flood_secs:.1} s; {:.2}/s before), \
         {} of its samples taken",
        beliefs_during as f64 / flood_secs,
        beliefs_before as f64 / 3.0,
        t.walker
    );
    println!("node memory: VmHWM {hwm:.0} MiB (before the flood {hwm_idle:.0} MiB), VmRSS at the end {rss:.0} MiB");
    println!(
        "node stats: detections received {}, queue_full {}, robot states received {} (queue_full {}), \
         robots refused {}, people {}, input keys numbered {} / declared {}, samples unnumbered {}; tracker {:?}",
        end.detections.received,
        end.detections.queue_full,
        end.robot_states.received,
        end.robot_states.queue_full,
        end.robots_refused,
        end.people,
        end.input_keys_numbered,
        end.input_keys_declared,
        end.input_samples_unnumbered,
        end.tracker
    );
}

fn detection(sensor: &str, person: &str, x: f64, y: f64) -> proto::PersonDetection {
    proto::PersonDetection {
        stamp: Some(stamp_to_proto(foresight_node::now())),
        sensor_id: sensor.into(),
        sensor_pose: Some(proto::Pose2D { x: 0.0, y: 0.0, theta: 0.0 }),
        person_id: person.into(),
        bearing: y.atan2(x),
        range: Some(x.hypot(y)),
        body_yaw: Some(0.0),
        confidence: 1.0,
        level: String::new(),
    }
}

async fn publish(ep: &str, flood: Flood) {
    let config = ZenohSettings::loopback(Mode::Peer, vec![], vec![ep.to_owned()]).to_zenoh().unwrap();
    let session = zenoh::open(config.clone()).await.unwrap();
    // The walker's camera is another host: its own session and link to the node.
    let s = zenoh::open(config).await.unwrap();
    let k = Keys::new(SITE).unwrap();
    let walker_key = k.detections(WALKER_KEY);
    tokio::spawn(async move {
        for step in 0u64.. {
            // Back and forth between x = 2 and x = 10 at 1.6 m/s.
            let phase = (step % 200) as f64 / 100.0;
            let x = 2.0 + 8.0 * if phase < 1.0 { phase } else { 2.0 - phase };
            let d = detection(WALKER_KEY, "walker", x, 4.0);
            let _ = s.put(&walker_key, codec::encode(&d)).encoding(codec::encoding::<proto::PersonDetection>()).await;
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
    });
    tokio::time::sleep(Duration::from_secs(3)).await;
    for i in 0..flood.detections {
        let sensor = format!("cam{}", i % flood.ids);
        let person = if flood.load { format!("p{}", i % flood.ids) } else { "crowd".to_owned() };
        // Spread over the room, away from the walker's line.
        let (x, y) = (1.0 + (i % 97) as f64 * 0.1, 1.0 + (i % 23) as f64 * 0.1);
        let d = detection(&sensor, &person, x, y);
        session
            .put(k.detections(&sensor), codec::encode(&d))
            .encoding(codec::encoding::<proto::PersonDetection>())
            .congestion_control(CongestionControl::Block)
            .await
            .unwrap();
    }
    for j in 0..if flood.load { flood.ids } else { 0 } {
        let id = format!("r{j}");
        let state = proto::RobotState {
            stamp: Some(stamp_to_proto(foresight_node::now())),
            robot_id: id.clone(),
            pose: Some(proto::Pose2D { x: 6.0, y: 4.0, theta: 0.0 }),
            available: true,
            level: String::new(),
        };
        session
            .put(k.robot_state(&id), codec::encode(&state))
            .encoding(codec::encoding::<proto::RobotState>())
            .congestion_control(CongestionControl::Block)
            .await
            .unwrap();
    }
    // Keeps the walker going until the node stops this process.
    std::future::pending::<()>().await;
}
