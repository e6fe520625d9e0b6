//! Part 9 (`--part handover`, not part of "all"): the cost of handing a person from one
//! predictor of a building to another. The demo floor twice, joined by a lift (the
//! building of `config/demo_two_floors` without its stair, built here), served by two predictors (`G`; `F1`)
//! behind a router, all in this process on loopback, rounds after every input. Per
//! person: a detection by the lift on G (its predictor hands them off), then, once F1's
//! predictor has taken the hand-off, a detection by the lift on F1: the time from its put
//! to F1's first belief of them is the hand-over's cost. Beside it, the same person's next
//! detection on F1 (an ordinary trip through the same predictor), and the time from the
//! put on G to F1's predictor holding the hand-off (the exchange, which happens while the
//! person rides).

use super::latency::us;
use super::{free_endpoint, immediate_params, ze, Clock, SITE};
use crate::BenchError;
use foresight_core::building::{Building, BuildingLevel, Portal, PortalKind, PortalStop};
use foresight_core::scenario::Scenario;
use foresight_node::{codec, Keys, Mode, NodeSettings, Predictor, StatsHandle, ZenohSettings};
use foresight_wire::{proto, stamp_to_proto};
use hdrhistogram::Histogram;
use nalgebra::Point2;
use serde::Serialize;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Part 9.
#[derive(Debug, Clone, Serialize)]
pub struct HandoverReport {
    pub handovers: usize,
    /// Detection on the new level put → the new level's predictor's first belief, µs.
    pub handover_p50_us: f64,
    pub handover_p99_us: f64,
    pub handover_max_us: f64,
    /// The next detection on the new level → its belief (an ordinary trip), µs.
    pub same_level_p50_us: f64,
    pub same_level_p99_us: f64,
    /// Detection by the lift on the old level put → the new level's predictor holds the
    /// hand-off, µs (polled every 0.2 ms).
    pub exchange_p50_us: f64,
    pub exchange_p99_us: f64,
    /// Hand-overs whose belief did not come within a second.
    pub lost: usize,
}

/// Where the lift stops on both levels (as in `config/demo_two_floors`).
const LIFT: (f64, f64) = (5.0, 5.0);

/// The demo floor as levels G and F1 joined by a lift at [`LIFT`], owned by `owned`.
fn two_floors(scenario: &Arc<Scenario>, owned: usize) -> Result<Building, BenchError> {
    let level = |name: &str, elevation| BuildingLevel { name: name.into(), elevation, scenario: scenario.clone() };
    let stop = |level| PortalStop { level, position: Point2::new(LIFT.0, LIFT.1) };
    let lift = Portal {
        name: "lift".into(),
        kind: PortalKind::Lift,
        stops: vec![stop(0), stop(1)],
        board_cost_m: 24.0,
        per_level_cost_m: 6.0,
    };
    Building::partition(vec![level("G", 0.0), level("F1", 4.0)], vec![lift], &scenario.model, &[owned])
        .map_err(|e| BenchError::Zenoh(format!("the two floors: {e}")))
}

fn client(router: &str) -> Result<zenoh::Config, BenchError> {
    ZenohSettings::loopback(Mode::Client, vec![], vec![router.to_owned()])
        .to_zenoh()
        .map_err(|e| BenchError::Zenoh(e.to_string()))
}

/// A detection of `person` at `at` on `level`, facing +x, by a camera one metre south.
fn seen(person: &str, stamp: f64, level: &str, at: (f64, f64)) -> proto::PersonDetection {
    proto::PersonDetection {
        stamp: Some(stamp_to_proto(stamp)),
        sensor_id: "bench".into(),
        sensor_pose: Some(proto::Pose2D { x: at.0, y: at.1 - 1.0, theta: 0.0 }),
        person_id: person.into(),
        bearing: std::f64::consts::FRAC_PI_2,
        range: Some(1.0),
        body_yaw: Some(0.0),
        confidence: 1.0,
        level: level.into(),
    }
}

/// Puts `d` and waits (1 s at most) for a belief of its person on its level; µs.
async fn trip(
    probe: &zenoh::Session,
    key: &str,
    beliefs: &zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>,
    d: &proto::PersonDetection,
) -> Result<Option<u64>, BenchError> {
    let t = Instant::now();
    codec::put(probe, key, d).await.map_err(ze("put"))?;
    let wait = async {
        while let Ok(s) = beliefs.recv_async().await {
            let Ok(b) = codec::decode_bytes::<proto::GoalBelief>(&s.payload().to_bytes()) else { continue };
            if b.person_id == d.person_id && b.level == d.level && b.stamp == d.stamp {
                return Some(t.elapsed().as_nanos() as u64);
            }
        }
        None
    };
    Ok(tokio::time::timeout(Duration::from_secs(1), wait).await.ok().flatten())
}

/// Part 9: `handovers` people handed from G's predictor to F1's, after a warm-up.
pub async fn bench_handover(scenario: Arc<Scenario>, handovers: usize) -> Result<HandoverReport, BenchError> {
    let ep = free_endpoint()?;
    let router_config = ZenohSettings::loopback(Mode::Router, vec![ep.clone()], vec![])
        .to_zenoh()
        .map_err(|e| BenchError::Zenoh(e.to_string()))?;
    let router = zenoh::open(router_config).await.map_err(ze("opening the router"))?;
    let params = immediate_params();
    let settings = |owned| -> Result<NodeSettings, BenchError> {
        Ok(NodeSettings {
            site: SITE.into(),
            building: Arc::new(two_floors(&scenario, owned)?),
            zenoh: client(&ep)?,
            params: params.clone(),
        })
    };
    // Each predictor waits at start-up for the other's tables.
    let (g, f1) = tokio::join!(Predictor::start(settings(0)?), Predictor::start(settings(1)?));
    let start_error = |e: foresight_node::NodeError| BenchError::Zenoh(e.to_string());
    let (g, f1) = (g.map_err(start_error)?, f1.map_err(start_error)?);
    let f1_stats: StatsHandle = f1.stats();
    let (stop, rx) = tokio::sync::watch::channel(false);
    let run = |p: Predictor, mut rx: tokio::sync::watch::Receiver<bool>| {
        tokio::spawn(p.run(async move {
            let _ = rx.wait_for(|s| *s).await;
        }))
    };
    let tasks = [run(g, rx.clone()), run(f1, rx)];
    let probe = zenoh::open(client(&ep)?).await.map_err(ze("opening the probe"))?;
    let keys = Keys::new(SITE).expect("valid site");
    let beliefs = probe.declare_subscriber(keys.belief("*")).await.map_err(ze("subscribing"))?;
    tokio::time::sleep(Duration::from_millis(500)).await; // links and declarations settle
    let key = keys.detections("bench");
    let mut clock = Clock(foresight_node::now());
    let histogram = || Histogram::<u64>::new(3).expect("3 digits");
    let (mut handover, mut same, mut exchange) = (histogram(), histogram(), histogram());
    let (warmup, mut lost) = (10, 0);
    for k in 0..handovers + warmup {
        let person = format!("h{k}");
        let measured = k >= warmup;
        let taken = f1_stats.snapshot().handoffs_taken;
        let t = Instant::now();
        if trip(&probe, &key, &beliefs, &seen(&person, clock.next(), "G", LIFT)).await?.is_none() {
            lost += usize::from(measured);
            continue;
        }
        while f1_stats.snapshot().handoffs_taken == taken {
            if t.elapsed() > Duration::from_secs(1) {
                return Err(BenchError::Zenoh("F1's predictor took no hand-off within a second".into()));
            }
            tokio::time::sleep(Duration::from_micros(200)).await;
        }
        let exchanged = t.elapsed().as_nanos() as u64;
        let first = trip(&probe, &key, &beliefs, &seen(&person, clock.next(), "F1", LIFT)).await?;
        let next = trip(&probe, &key, &beliefs, &seen(&person, clock.next(), "F1", (LIFT.0 + 0.5, LIFT.1))).await?;
        if !measured {
            continue;
        }
        match (first, next) {
            (Some(a), Some(b)) => {
                handover.record(a.max(1)).expect("in range");
                same.record(b.max(1)).expect("in range");
                exchange.record(exchanged.max(1)).expect("in range");
            }
            _ => lost += 1,
        }
    }
    let _ = stop.send(true);
    for t in tasks {
        let _ = t.await;
    }
    probe.close().await.map_err(ze("closing"))?;
    router.close().await.map_err(ze("closing"))?;
    Ok(HandoverReport {
        handovers,
        handover_p50_us: us(&handover, 0.5),
        handover_p99_us: us(&handover, 0.99),
        handover_max_us: handover.max() as f64 / 1e3,
        same_level_p50_us: us(&same, 0.5),
        same_level_p99_us: us(&same, 0.99),
        exchange_p50_us: us(&exchange, 0.5),
        exchange_p99_us: us(&exchange, 0.99),
        lost,
    })
}
