//! Part 3: latency of one detection through the node, against the same round trip through plain Zenoh.

use super::super::BenchError;
use super::*;
use foresight_core::scenario::Scenario;
use foresight_node::codec;
use foresight_wire::proto;
use hdrhistogram::Histogram;
use serde::Serialize;
use std::sync::Arc;
use std::time::{Duration, Instant};
use zenoh::Wait;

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
    /// Beliefs that came after their detection's timeout (found waiting before the next
    /// detection): `late == lost` means every lost detection's belief came, only late.
    pub late: usize,
}

/// One detection's trip through the node ([`belief_round_trip`]).
pub(super) struct Trip {
    pub detection_bytes: usize,
    /// Nanoseconds from the put to the belief, and the belief's size; `None` when no
    /// belief came within 250 ms.
    pub belief: Option<(u64, usize)>,
    /// Beliefs found waiting before the put: late ones of earlier detections.
    pub late_before: usize,
}

/// Puts `detection` on `key` and waits (250 ms at most) for the next belief on `beliefs`
/// (beliefs already waiting, late ones of earlier detections, are dropped first).
pub(super) async fn belief_round_trip(
    probe: &zenoh::Session,
    key: &str,
    beliefs: &zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>,
    detection: &proto::PersonDetection,
) -> Result<Trip, BenchError> {
    let bytes = codec::encode(detection);
    let detection_bytes = bytes.len();
    // A belief that came after its detection's timeout is not this detection's.
    let mut late_before = 0;
    while let Ok(Some(_)) = beliefs.try_recv() {
        late_before += 1;
    }
    let t = Instant::now();
    probe.put(key, bytes).encoding(codec::encoding::<proto::PersonDetection>()).await.map_err(ze("put"))?;
    let belief = match tokio::time::timeout(Duration::from_millis(250), beliefs.recv_async()).await {
        Ok(Ok(s)) => Some((t.elapsed().as_nanos() as u64, s.payload().len())),
        _ => None,
    };
    Ok(Trip { detection_bytes, belief, late_before })
}

pub(super) fn us(h: &Histogram<u64>, q: f64) -> f64 {
    h.value_at_quantile(q) as f64 / 1e3
}

/// Part 3: `rounds` round trips each way, interleaved in blocks, after a warm-up.
pub async fn bench_latency(map: &str, scenario: Arc<Scenario>, rounds: usize) -> Result<LatencyReport, BenchError> {
    let params = immediate_params();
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
    let (mut k, mut lost, mut late, mut det_bytes, mut belief_bytes) = (0u64, 0usize, 0usize, 0usize, 0usize);
    let warmup = if rounds < 200 { 5 } else { 50 };
    let block = 100;
    let mut done = 0;
    while done < rounds + warmup {
        let n = block.min(rounds + warmup - done);
        for i in 0..n {
            let trip =
                belief_round_trip(&rig.probe, &key, &beliefs, &detection("walker", k, clock.next(), walk)).await?;
            det_bytes = trip.detection_bytes;
            late += usize::from(done + i > warmup) * trip.late_before;
            k += 1;
            match trip.belief {
                Some((dt, bytes)) => {
                    belief_bytes = bytes;
                    if done + i >= warmup {
                        ours.record(dt.max(1)).expect("in range");
                    }
                }
                None => lost += usize::from(done + i >= warmup),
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
        late,
    })
}
