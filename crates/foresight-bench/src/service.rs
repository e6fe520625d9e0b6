//! Parts 3–5: the node over Zenoh on loopback, against Zenoh itself.
//!
//! Every session is in this process, peer mode, on `tcp/127.0.0.1`, multicast scouting
//! off. The probe session has one direct TCP link to the node's session and one to an
//! "echo" session that plays the node's part with plain Zenoh (no decoding, no
//! tracking, no belief): the two round trips cross the same kind of link with the same
//! payload sizes, so their ratio is what foresight adds on top of Zenoh.

use super::load::{LoadReport, ScaleLoad};
use super::{median, BenchError, Probes};
use foresight_core::scenario::Scenario;
use foresight_node::config::{Mode, NodeParams, Rounds, ZenohSettings};
use foresight_node::{codec, Keys, NodeSettings, Predictor, StatsHandle};
use foresight_wire::proto;
use foresight_wire::stamp_to_proto;
use hdrhistogram::Histogram;
use serde::Serialize;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};
use zenoh::Wait;

const SITE: &str = "bench";

/// Part 3.
#[derive(Debug, Clone, Serialize)]
pub struct LatencyReport {
    pub map: String,
    pub rounds: usize,
    pub detection_bytes: usize,
    pub belief_bytes: usize,
    /// PersonDetection published → its GoalBelief received, µs.
    pub ours_p50_us: f64,
    pub ours_p99_us: f64,
    pub ours_max_us: f64,
    /// The same payloads, probe → echo session → probe, plain Zenoh, µs.
    pub zenoh_p50_us: f64,
    pub zenoh_p99_us: f64,
    pub zenoh_max_us: f64,
    pub ratio_p50: f64,
    pub ratio_p99: f64,
    /// Detections that produced no belief within the timeout.
    pub lost: usize,
}

/// Part 4, one line.
#[derive(Debug, Clone, Serialize)]
pub struct IngestReport {
    pub people: usize,
    /// Detections per second the node took in (decoded, validated, fused, tracked): the
    /// median of the flood rounds.
    pub per_second: f64,
    /// Detections the node's queue refused (it was saturated).
    pub dropped: u64,
    /// Detections the tracker skipped as older than the person's last fix, over the
    /// whole part at this people count: 0 when every detection took the full path.
    pub stale: u64,
    /// The reference: the same publisher flooding a plain Zenoh subscriber with the same
    /// payloads, its key's route cached as the node's are (the subscriber's session
    /// declares the key, [`foresight_node::input_keys`]); median of the rounds.
    pub zenoh_raw_per_second: f64,
    /// The same without the declared key: what a Zenoh subscriber gets by default, whose
    /// session recomputes every sample's route (median of the rounds, for the record).
    pub zenoh_uncached_per_second: f64,
    /// Each flood round's rates, in order (a round: uncached, raw, node).
    pub flood_rounds_node: Vec<f64>,
    pub flood_rounds_zenoh_raw: Vec<f64>,
    pub flood_rounds_zenoh_uncached: Vec<f64>,
    /// `per_second / zenoh_raw_per_second`.
    pub ratio: f64,
    /// `per_second / zenoh_uncached_per_second`.
    pub ratio_uncached: f64,
    pub seconds: f64,
    /// The highest rate the publisher achieved in a paced phase of the sweep that the node
    /// took without loss (≥ [`LOSSLESS`] delivered), and the reference's; 0 when every
    /// phase lost samples. A lossy phase below a lossless one does not end the sweep (one
    /// dip of a shared machine is not the limit; the sweep ends where both sides lose).
    /// When the last phase was lossless the figure is a lower bound.
    pub sustained_per_second: f64,
    pub zenoh_raw_sustained_per_second: f64,
    pub sustained_ratio: f64,
    pub sweep: Vec<PacedPoint>,
}

/// One paced rate of part 4, per side: the rate the publisher achieved (below the offered
/// rate when it cannot go that fast) and the share of the sent detections that arrived.
#[derive(Debug, Clone, Serialize)]
pub struct PacedPoint {
    pub offered_per_second: f64,
    pub zenoh_raw_sent_per_second: f64,
    pub zenoh_raw_delivered: f64,
    pub node_sent_per_second: f64,
    pub node_delivered: f64,
}

/// Part 5.
#[derive(Debug, Clone, Serialize)]
pub struct ScaleReport {
    pub map: String,
    pub people: usize,
    pub robots: usize,
    pub regions: usize,
    pub seconds: f64,
    /// CPU seconds per wall second of the node's process (the node and its session; the
    /// load generator runs in a process of its own, [`super::load`]).
    pub cpu_share: Option<f64>,
    /// The load generator's own report over its window (its CPU share, and the beliefs
    /// and placements its subscribers received).
    pub load: LoadReport,
    pub rss_mb: Option<f64>,
    pub beliefs_per_second: f64,
    pub placements_per_second: f64,
    pub detections_per_second: f64,
    pub detections_dropped: u64,
    /// The core's share of one 1 Hz round without Zenoh, measured in the same run before
    /// the node starts: `people` beliefs (ms, median of 3 rounds) ...
    pub core_beliefs_ms: f64,
    /// ... and one coordinated placement of `robots` for those people (ms, median of 3).
    pub core_placement_ms: f64,
}

/// The core's work of one round at this scale, timed without the node: `people` beliefs
/// from random poses, then one placement of `robots` robots at spread candidates.
fn core_round_ms(scenario: &Scenario, people: usize, robots: usize) -> (f64, f64) {
    let poses = super::belief::random_poses(scenario, people, 5);
    let candidates = scenario.placement_candidates();
    let at: Vec<nalgebra::Point2<f64>> =
        (0..robots).map(|r| candidates[(r * 7919) % candidates.len().max(1)]).collect();
    let (mut belief_ms, mut place_ms) = (Vec::new(), Vec::new());
    for _ in 0..3 {
        let t = Instant::now();
        let beliefs: Vec<_> = poses.iter().map(|p| scenario.belief(p, None)).collect();
        belief_ms.push(t.elapsed().as_secs_f64() * 1e3);
        let inputs: Vec<_> = poses.iter().map(|p| p.position()).zip(&beliefs).collect();
        let t = Instant::now();
        std::hint::black_box(scenario.place(&inputs, &at));
        place_ms.push(t.elapsed().as_secs_f64() * 1e3);
    }
    (super::median(&mut belief_ms), super::median(&mut place_ms))
}

pub(super) fn ze(what: &'static str) -> impl FnOnce(zenoh::Error) -> BenchError {
    move |e| BenchError::Zenoh(format!("{what}: {e}"))
}

fn free_endpoint() -> Result<String, BenchError> {
    let l = std::net::TcpListener::bind("127.0.0.1:0").map_err(|e| BenchError::Zenoh(format!("free port: {e}")))?;
    let port = l.local_addr().map_err(|e| BenchError::Zenoh(format!("free port: {e}")))?.port();
    Ok(format!("tcp/127.0.0.1:{port}"))
}

fn config(listen: Vec<String>, connect: Vec<String>) -> Result<zenoh::Config, BenchError> {
    ZenohSettings::loopback(Mode::Peer, listen, connect).to_zenoh().map_err(|e| BenchError::Zenoh(e.to_string()))
}

/// A peer session on loopback, multicast scouting off.
pub(super) async fn open(listen: Vec<String>, connect: Vec<String>) -> Result<zenoh::Session, BenchError> {
    zenoh::open(config(listen, connect)?).await.map_err(ze("opening a session"))
}

/// Batches in the probe's transmit queue for data (Zenoh's maximum; its default is 2).
/// The probe stands for a camera host streaming hundreds of thousands of detections a
/// second, which would size its queue for that: with Zenoh's default, the probe dropped
/// samples (its congestion control gives up after 1 ms) whenever its own transmit thread
/// waited that long for one of the two shared cores, so the paced figures of part 4
/// measured the scheduler. The same probe serves every side, so every side gets it.
const PROBE_DATA_QUEUE: usize = 16;

/// A running node, its stop switch, and the probe and echo sessions linked to it.
struct Rig {
    keys: Keys,
    /// Where the node listens: other processes connect here.
    node_endpoint: String,
    probe: zenoh::Session,
    echo: zenoh::Session,
    stats: StatsHandle,
    stop: tokio::sync::watch::Sender<bool>,
    node: tokio::task::JoinHandle<Result<foresight_node::NodeStats, foresight_node::NodeError>>,
}

impl Rig {
    async fn start(scenario: Arc<Scenario>, params: NodeParams) -> Result<Rig, BenchError> {
        let (node_ep, echo_ep) = (free_endpoint()?, free_endpoint()?);
        let settings =
            NodeSettings { site: SITE.into(), scenario, zenoh: config(vec![node_ep.clone()], vec![])?, params };
        let predictor = Predictor::start(settings).await.map_err(|e| BenchError::Zenoh(e.to_string()))?;
        let stats = predictor.stats();
        let (stop, mut rx) = tokio::sync::watch::channel(false);
        let node = tokio::spawn(predictor.run(async move {
            let _ = rx.wait_for(|s| *s).await;
        }));
        let echo = open(vec![echo_ep.clone()], vec![]).await?;
        let mut probe_config = config(vec![], vec![node_ep.clone(), echo_ep])?;
        probe_config
            .insert_json5("transport/link/tx/queue/size/data", &PROBE_DATA_QUEUE.to_string())
            .map_err(|e| BenchError::Zenoh(format!("probe queue size: {e}")))?;
        let probe = zenoh::open(probe_config).await.map_err(ze("opening a session"))?;
        tokio::time::sleep(Duration::from_millis(500)).await; // links and declarations settle
        Ok(Rig { keys: Keys::new(SITE).expect("valid site"), node_endpoint: node_ep, probe, echo, stats, stop, node })
    }

    async fn stop(self) -> Result<(), BenchError> {
        let _ = self.stop.send(true);
        let _ = self.node.await;
        self.probe.close().await.map_err(ze("closing"))?;
        self.echo.close().await.map_err(ze("closing"))?;
        Ok(())
    }
}

/// A detection of `person` walking a 1 m circle around `centre` at 1 m/s, step `k`
/// being 0.1 m on from step `k − 1`, stamped `stamp`. On a circle the displacement over
/// the tracker's 2 s motion window never drops below its threshold (a back-and-forth
/// walk would stand still for the tracker at every turn), so every detection is of a
/// moving person and yields a belief.
pub(super) fn detection(person: &str, k: u64, stamp: f64, centre: (f64, f64)) -> proto::PersonDetection {
    let phi = k as f64 * 0.1;
    let (x, y) = (centre.0 + phi.cos(), centre.1 + phi.sin());
    proto::PersonDetection {
        stamp: Some(stamp_to_proto(stamp)),
        sensor_id: "bench".into(),
        sensor_pose: Some(proto::Pose2D { x, y: y - 1.0, theta: 0.0 }),
        person_id: person.into(),
        bearing: std::f64::consts::FRAC_PI_2,
        range: Some(1.0),
        body_yaw: Some(phi + std::f64::consts::FRAC_PI_2),
        confidence: 1.0,
    }
}

/// The `skip`-th free cell (in steps of 97 cells) with every cell within 1.1 m free and
/// some region reachable from it: the centre of a synthetic walk.
fn walkway(scenario: &Scenario, skip: usize) -> (f64, f64) {
    let g = &scenario.grid;
    let r = (1.1 / g.resolution()).ceil() as i64;
    let clear = |c: usize| {
        let (col, row) = g.col_row(c);
        (-r..=r).all(|dy| {
            (-r..=r).all(|dx| {
                let (x, y) = (col as i64 + dx, row as i64 + dy);
                x >= 0
                    && y >= 0
                    && (x as usize) < g.width()
                    && (y as usize) < g.height()
                    && g.is_free(g.cell(x as usize, y as usize))
            })
        })
    };
    let mut found = 0;
    let mut first = None;
    for c in g.free_cells().step_by(97) {
        let p = g.center(c);
        if !clear(c) || !scenario.belief(&foresight_core::geometry::Pose::new(p.x, p.y, 0.0), None).reachable {
            continue;
        }
        first.get_or_insert((p.x, p.y));
        if found == skip {
            return (p.x, p.y);
        }
        found += 1;
    }
    first.unwrap_or_else(|| {
        let p = g.center(g.free_cells().next().expect("free space"));
        (p.x, p.y)
    })
}

/// Stamps that advance 0.1 s per step but never fall behind the wall clock (a belief
/// is only published for a person seen within `visible_s`).
pub(super) struct Clock(pub(super) f64);

impl Clock {
    pub(super) fn next(&mut self) -> f64 {
        self.0 = (self.0 + 0.1).max(foresight_node::now());
        self.0
    }
}

fn us(h: &Histogram<u64>, q: f64) -> f64 {
    h.value_at_quantile(q) as f64 / 1e3
}

/// Part 3: `rounds` round trips each way, interleaved in blocks, after a warm-up.
pub async fn bench_latency(map: &str, scenario: Arc<Scenario>, rounds: usize) -> Result<LatencyReport, BenchError> {
    let params = NodeParams { rounds: Rounds::Immediate, ..NodeParams::default() };
    let walk = walkway(&scenario, 0);
    let rig = Rig::start(scenario, params).await?;
    let beliefs = rig.probe.declare_subscriber(rig.keys.belief("*")).await.map_err(ze("subscribing"))?;
    let pongs = rig.probe.declare_subscriber("bench/pong").await.map_err(ze("subscribing"))?;
    let pong_payload = Arc::new(std::sync::Mutex::new(Vec::<u8>::new()));
    let (echo, pp) = (rig.echo.clone(), pong_payload.clone());
    let _echo_sub = rig
        .echo
        .declare_subscriber("bench/ping")
        .callback(move |_| {
            let payload = pp.lock().expect("not poisoned").clone();
            let _ = echo.put("bench/pong", payload).wait();
        })
        .await
        .map_err(ze("echo"))?;
    let mut clock = Clock(foresight_node::now());
    let key = rig.keys.detections("bench");
    let (mut ours, mut zenoh) = (Histogram::<u64>::new(3).expect("3 digits"), Histogram::<u64>::new(3).expect("3"));
    let (mut k, mut lost, mut det_bytes, mut belief_bytes) = (0u64, 0usize, 0usize, 0usize);
    let warmup = if rounds < 200 { 5 } else { 50 };
    let block = 100;
    let mut done = 0;
    while done < rounds + warmup {
        let n = block.min(rounds + warmup - done);
        for i in 0..n {
            let bytes = codec::encode(&detection("walker", k, clock.next(), walk));
            det_bytes = bytes.len();
            k += 1;
            let t = Instant::now();
            rig.probe
                .put(&key, bytes)
                .encoding(codec::encoding::<proto::PersonDetection>())
                .await
                .map_err(ze("put"))?;
            match tokio::time::timeout(Duration::from_millis(250), beliefs.recv_async()).await {
                Ok(Ok(s)) => {
                    let dt = t.elapsed().as_nanos() as u64;
                    belief_bytes = s.payload().len();
                    if done + i >= warmup {
                        ours.record(dt.max(1)).expect("in range");
                    }
                }
                _ => lost += usize::from(done + i >= warmup),
            }
        }
        *pong_payload.lock().expect("not poisoned") = vec![0u8; belief_bytes];
        for i in 0..n {
            let ping = vec![0u8; det_bytes.max(1)];
            let t = Instant::now();
            rig.probe.put("bench/ping", ping).await.map_err(ze("put"))?;
            if let Ok(Ok(_)) = tokio::time::timeout(Duration::from_secs(1), pongs.recv_async()).await {
                if done + i >= warmup {
                    zenoh.record((t.elapsed().as_nanos() as u64).max(1)).expect("in range");
                }
            }
        }
        done += n;
    }
    drop(_echo_sub);
    rig.stop().await?;
    Ok(LatencyReport {
        map: map.into(),
        rounds,
        detection_bytes: det_bytes,
        belief_bytes,
        ours_p50_us: us(&ours, 0.5),
        ours_p99_us: us(&ours, 0.99),
        ours_max_us: ours.max() as f64 / 1e3,
        zenoh_p50_us: us(&zenoh, 0.5),
        zenoh_p99_us: us(&zenoh, 0.99),
        zenoh_max_us: zenoh.max() as f64 / 1e3,
        ratio_p50: us(&ours, 0.5) / us(&zenoh, 0.5),
        ratio_p99: us(&ours, 0.99) / us(&zenoh, 0.99),
        lost,
    })
}

/// A declared publisher of detections on `key`, as a camera host would use: Zenoh resolves
/// the key once, where `Session::put` parses it again on every call (on this machine that
/// halved the flood rate of the publisher).
async fn publisher<'a>(session: &'a zenoh::Session, key: &str) -> Result<zenoh::pubsub::Publisher<'a>, BenchError> {
    session
        .declare_publisher(key.to_owned())
        .encoding(codec::encoding::<proto::PersonDetection>())
        .await
        .map_err(ze("declaring the publisher"))
}

/// Where the walks of part 4 stand: the step of the next round and its stamp. One is
/// carried through every phase of the part, so that no phase sends stamps older than the
/// last phase's: the tracker would count those as stale and skip the work the part
/// measures (placing, motion history, heading).
struct Walks {
    step: u64,
    /// The stamp of the current round is `clock.0`.
    clock: Clock,
}

impl Walks {
    fn new() -> Walks {
        let mut clock = Clock(foresight_node::now());
        clock.next();
        Walks { step: 0, clock }
    }
    /// The next round: every person one step on, a stamp 0.1 s on.
    fn advance(&mut self) {
        self.step += 1;
        self.clock.next();
    }
}

/// Publishes detections of `people` round-robin on `key` for `seconds`: as fast as the
/// publisher goes (`rate` `None`: a flood, one round of everyone at a time), or paced at
/// `rate` detections per second, a batch every millisecond (the timer's resolution).
/// Returns the detections sent: fewer than `rate × seconds` only when the publisher
/// cannot go that fast.
async fn publish(
    session: &zenoh::Session,
    key: &str,
    people: &[(String, (f64, f64))],
    rate: Option<f64>,
    seconds: f64,
    walks: &mut Walks,
) -> Result<u64, BenchError> {
    let publisher = publisher(session, key).await?;
    let mut tick = tokio::time::interval(Duration::from_millis(1));
    tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
    let start = Instant::now();
    let (mut sent, mut person) = (0u64, 0usize);
    while start.elapsed().as_secs_f64() < seconds {
        let due = match rate {
            Some(rate) => {
                tick.tick().await;
                (rate * start.elapsed().as_secs_f64().min(seconds)) as u64
            }
            None => sent + people.len() as u64,
        };
        while sent < due {
            let (id, walk) = &people[person];
            publisher.put(codec::encode(&detection(id, walks.step, walks.clock.0, *walk))).await.map_err(ze("put"))?;
            sent += 1;
            person += 1;
            if person == people.len() {
                person = 0;
                walks.advance();
            }
        }
    }
    Ok(sent)
}

/// A subscriber on `key` that only counts what it receives (plain Zenoh's side).
async fn counter(
    session: &zenoh::Session,
    key: &str,
) -> Result<(zenoh::pubsub::Subscriber<()>, Arc<AtomicU64>), BenchError> {
    let count = Arc::new(AtomicU64::new(0));
    Ok((count_into(session, key, &count).await?, count))
}

/// A subscriber on `key` that adds one to `count` per sample (several may share a count).
pub(super) async fn count_into(
    session: &zenoh::Session,
    key: &str,
    count: &Arc<AtomicU64>,
) -> Result<zenoh::pubsub::Subscriber<()>, BenchError> {
    let c = count.clone();
    session
        .declare_subscriber(key.to_owned())
        .callback(move |_| {
            c.fetch_add(1, Ordering::Relaxed);
        })
        .await
        .map_err(ze("subscribing"))
}

fn people(scenario: &Scenario, n: usize) -> Vec<(String, (f64, f64))> {
    let starts: Vec<(f64, f64)> = (0..n.min(20)).map(|i| walkway(scenario, i * 3)).collect();
    (0..n).map(|i| (format!("person_{i}"), starts[i % starts.len()])).collect()
}

/// Flood rounds of part 4 per people count, each a phase per side.
pub const FLOOD_ROUNDS: usize = 3;

/// Offered rates of the paced sweep of part 4, detections per second.
pub const INGEST_RATES: [f64; 13] =
    [50e3, 100e3, 200e3, 300e3, 400e3, 600e3, 800e3, 1.0e6, 1.2e6, 1.4e6, 1.6e6, 2.0e6, 2.4e6];

/// One receiving side of part 4: where the probe publishes, and what counts arrivals.
enum Side<'a> {
    /// A counting subscriber in the echo session.
    Zenoh { key: &'a str, count: &'a AtomicU64 },
    /// The node: its count of received detections.
    Node { key: &'a str, stats: &'a StatsHandle },
}

impl Side<'_> {
    fn key(&self) -> &str {
        match self {
            Side::Zenoh { key, .. } | Side::Node { key, .. } => key,
        }
    }
    fn arrived(&self) -> u64 {
        match self {
            Side::Zenoh { count, .. } => count.load(Ordering::Relaxed),
            Side::Node { stats, .. } => stats.snapshot().detections.received,
        }
    }

    /// Publishes to this side for `seconds` (`rate` as in [`publish`]) and returns what
    /// was sent, what arrived (counted after a settling pause) and the seconds spent
    /// publishing.
    async fn offer(
        &self,
        probe: &zenoh::Session,
        people: &[(String, (f64, f64))],
        rate: Option<f64>,
        seconds: f64,
        walks: &mut Walks,
    ) -> Result<(u64, u64, f64), BenchError> {
        let before = self.arrived();
        let t = Instant::now();
        let sent = publish(probe, self.key(), people, rate, seconds, walks).await?;
        let elapsed = t.elapsed().as_secs_f64();
        tokio::time::sleep(Duration::from_millis(200)).await;
        Ok((sent, self.arrived() - before, elapsed))
    }
}

/// Part 4: for each people count, the node's intake rate and plain Zenoh's, same run:
/// first flooding (the publisher as fast as it can, [`FLOOD_ROUNDS`] rounds of `seconds`
/// per side, medians), then paced at each of `rates` for `paced_seconds`, which gives
/// the highest rate each side takes without loss.
///
/// The Zenoh subscribers have a wildcard chunk like the node's (`…/raw/*`), so that both
/// sides pay the same key matching, and the reference's session declares the key it
/// receives, as the node does (`node::input_keys`), so that both route from Zenoh's cache.
pub async fn bench_ingest(
    scenario: Arc<Scenario>,
    people_counts: &[usize],
    seconds: f64,
    rates: &[f64],
    paced_seconds: f64,
) -> Result<Vec<IngestReport>, BenchError> {
    let mut params = NodeParams::default();
    params.tracker.max_people = people_counts.iter().copied().max().unwrap_or(1).max(1);
    let rig = Rig::start(scenario.clone(), params).await?;
    let (raw_sub, raw_count) = counter(&rig.echo, "bench/raw/*").await?;
    let (uncached_sub, uncached_count) = counter(&rig.echo, "bench/uncached/*").await?;
    let raw_key = "bench/raw/bench";
    let declared = rig.echo.declare_keyexpr(raw_key).await.map_err(ze("declaring the reference's key"))?;
    let node_key = rig.keys.detections("bench");
    let raw = Side::Zenoh { key: raw_key, count: &raw_count };
    let uncached = Side::Zenoh { key: "bench/uncached/bench", count: &uncached_count };
    let node = Side::Node { key: &node_key, stats: &rig.stats };
    let mut out = Vec::new();
    let mut walks = Walks::new();
    for &n in people_counts {
        let who = people(&scenario, n);
        let before = rig.stats.snapshot();
        // The three sides with the same publisher and payloads, alternated FLOOD_ROUNDS
        // times (`seconds` each): the medians.
        let mut rounds: [Vec<f64>; 3] = Default::default();
        for _ in 0..FLOOD_ROUNDS {
            for (side, rates) in [&uncached, &raw, &node].into_iter().zip(rounds.iter_mut()) {
                let (_, arrived, elapsed) = side.offer(&rig.probe, &who, None, seconds, &mut walks).await?;
                rates.push(arrived as f64 / elapsed);
            }
        }
        let [flood_uncached, flood_raw, flood_node] = rounds;
        let dropped = rig.stats.snapshot().detections.queue_full - before.detections.queue_full;
        let mut sweep = Vec::new();
        for &rate in rates {
            let (raw_sent, raw_arrived, raw_elapsed) =
                raw.offer(&rig.probe, &who, Some(rate), paced_seconds, &mut walks).await?;
            let (node_sent, node_arrived, node_elapsed) =
                node.offer(&rig.probe, &who, Some(rate), paced_seconds, &mut walks).await?;
            let point = PacedPoint {
                offered_per_second: rate,
                zenoh_raw_sent_per_second: raw_sent as f64 / raw_elapsed,
                zenoh_raw_delivered: raw_arrived as f64 / raw_sent.max(1) as f64,
                node_sent_per_second: node_sent as f64 / node_elapsed,
                node_delivered: node_arrived as f64 / node_sent.max(1) as f64,
            };
            let both_lossy = point.zenoh_raw_delivered < LOSSLESS && point.node_delivered < LOSSLESS;
            sweep.push(point);
            if both_lossy {
                break;
            }
        }
        let sustained = |side: fn(&PacedPoint) -> (f64, f64)| {
            sweep
                .iter()
                .map(side)
                .filter(|&(_, delivered)| delivered >= LOSSLESS)
                .map(|(sent, _)| sent)
                .fold(0.0, f64::max)
        };
        let node_sustained = sustained(|p| (p.node_sent_per_second, p.node_delivered));
        let raw_sustained = sustained(|p| (p.zenoh_raw_sent_per_second, p.zenoh_raw_delivered));
        let (per_second, raw, uncached) =
            (median(&mut flood_node.clone()), median(&mut flood_raw.clone()), median(&mut flood_uncached.clone()));
        out.push(IngestReport {
            people: n,
            per_second,
            dropped,
            stale: rig.stats.snapshot().tracker.stale - before.tracker.stale,
            zenoh_raw_per_second: raw,
            zenoh_uncached_per_second: uncached,
            flood_rounds_node: flood_node,
            flood_rounds_zenoh_raw: flood_raw,
            flood_rounds_zenoh_uncached: flood_uncached,
            ratio: per_second / raw,
            ratio_uncached: per_second / uncached,
            seconds,
            sustained_per_second: node_sustained,
            zenoh_raw_sustained_per_second: raw_sustained,
            sustained_ratio: if raw_sustained > 0.0 { node_sustained / raw_sustained } else { f64::NAN },
            sweep,
        });
    }
    rig.echo.undeclare(declared).await.map_err(ze("undeclaring"))?;
    drop((raw_sub, uncached_sub));
    rig.stop().await?;
    Ok(out)
}

/// A paced rate counts as taken when at least this share of what was sent arrived.
pub const LOSSLESS: f64 = 0.99;

/// Starts part 5's load generator outside this process (the CLI: a child process of the
/// same binary) once it has declared everything, and returns what waits for its report.
pub type StartLoad<'a> =
    dyn Fn(&ScaleLoad) -> Result<Box<dyn FnOnce() -> Result<LoadReport, String> + Send>, String> + 'a;

/// Part 5: `people` people detected once a second each, `robots` robots alive, reporting
/// once a second and subscribed to their placements, 1 Hz beliefs and placements; 3 s of
/// warm-up, then `seconds` measured. The people and robots are [`super::load`]'s
/// generator, started by `start_load` in a process of its own. Runs on a multi-thread
/// runtime (it waits for the child's `ready` with `block_in_place`).
pub async fn bench_scale(
    map: &str,
    scenario: Arc<Scenario>,
    n_people: usize,
    n_robots: usize,
    seconds: f64,
    probes: &Probes,
    start_load: &StartLoad<'_>,
) -> Result<ScaleReport, BenchError> {
    let (core_beliefs_ms, core_placement_ms) = if n_robots == 0 || scenario.placement_candidates().is_empty() {
        (f64::NAN, f64::NAN)
    } else {
        core_round_ms(&scenario, n_people, n_robots)
    };
    let mut params = NodeParams { rounds: Rounds::Every(1.0), max_robots: n_robots.max(1), ..NodeParams::default() };
    params.tracker.max_people = n_people.max(1);
    let rig = Rig::start(scenario.clone(), params).await?;
    let candidates = scenario.placement_candidates();
    let robots = (0..n_robots)
        .map(|r| {
            let p = candidates[(r * 7919) % candidates.len().max(1)];
            (format!("robot_{r}"), (p.x, p.y))
        })
        .collect();
    let warmup = 3.0;
    let plan = ScaleLoad {
        connect: rig.node_endpoint.clone(),
        site: SITE.into(),
        people: people(&scenario, n_people),
        robots,
        warmup_s: warmup,
        measure_s: seconds,
    };
    let failed = |e: String| BenchError::Zenoh(format!("load generator: {e}"));
    let wait_load = tokio::task::block_in_place(|| start_load(&plan)).map_err(failed)?;
    tokio::time::sleep(Duration::from_secs_f64(warmup)).await;
    let (t, cpu0, s0) = (Instant::now(), (probes.cpu_seconds)(), rig.stats.snapshot());
    tokio::time::sleep(Duration::from_secs_f64(seconds)).await;
    let wall = t.elapsed().as_secs_f64();
    let cpu1 = (probes.cpu_seconds)();
    let s1 = rig.stats.snapshot();
    let rss = (probes.rss_bytes)().map(|b| b as f64 / 1e6);
    let load = tokio::task::spawn_blocking(wait_load).await.map_err(|e| failed(e.to_string()))?.map_err(failed)?;
    rig.stop().await?;
    Ok(ScaleReport {
        map: map.into(),
        people: n_people,
        robots: n_robots,
        regions: scenario.regions.len(),
        seconds: wall,
        cpu_share: cpu0.zip(cpu1).map(|(a, b)| (b - a) / wall),
        load,
        rss_mb: rss,
        beliefs_per_second: (s1.beliefs_published - s0.beliefs_published) as f64 / wall,
        placements_per_second: (s1.placements_published - s0.placements_published) as f64 / wall,
        detections_per_second: (s1.detections.received - s0.detections.received) as f64 / wall,
        detections_dropped: s1.detections.queue_full - s0.detections.queue_full,
        core_beliefs_ms,
        core_placement_ms,
    })
}
