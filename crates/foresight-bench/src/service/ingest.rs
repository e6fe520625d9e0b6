//! Part 4: inputs per second the node takes (flooded and paced), against Zenoh alone.

use super::super::{median, BenchError};
use super::*;
use foresight_core::scenario::Scenario;
use foresight_node::NodeParams;
use foresight_node::{codec, StatsHandle};
use foresight_wire::proto;
use serde::Serialize;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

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
    /// declares the key, the node's `input_keys`); median of the rounds.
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
    /// took without loss (≥ `LOSSLESS` delivered), and the reference's; 0 when every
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
pub(crate) async fn count_into(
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

pub(super) fn people(scenario: &Scenario, n: usize) -> Vec<(String, (f64, f64))> {
    let starts: Vec<(f64, f64)> = (0..n.min(20)).map(|i| walkway(scenario, i * 3)).collect();
    (0..n).map(|i| (format!("person_{i}"), starts[i % starts.len()])).collect()
}

/// Flood rounds of part 4 per people count, each a phase per side.
pub(crate) const FLOOD_ROUNDS: usize = 3;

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
/// first flooding (the publisher as fast as it can, `FLOOD_ROUNDS` rounds of `seconds`
/// per side, medians), then paced at each of `rates` for `paced_seconds`, which gives
/// the highest rate each side takes without loss.
///
/// The Zenoh subscribers have a wildcard chunk like the node's (`…/raw/*`), so that both
/// sides pay the same key matching, and the reference's session declares the key it
/// receives, as the node does (its private `input_keys`), so that both route from Zenoh's cache.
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
pub(crate) const LOSSLESS: f64 = 0.99;
