//! Part 5's load generator: the people and robots of a building, in a process of their
//! own, so that the node's CPU share is the node's alone.
//!
//! In one process the load generator's sessions, its publishing and Zenoh's routing of
//! its traffic would be counted as the node's. Here the harness starts this generator as
//! a child process (the CLI runs it as `foresight bench-load`, the plan as JSON on stdin),
//! and the generator does what the site's other hosts would: camera hosts publishing a
//! detection per person per second, robots holding liveliness tokens, reporting their
//! state once a second and subscribed to their placement, and one belief subscriber (a
//! robot or dashboard that follows every person). Its own CPU share is reported too.

use super::service::{count_into, detection, open, ze, Clock};
use super::BenchError;
use foresight_node::{codec, Keys};
use foresight_wire::proto;
use foresight_wire::stamp_to_proto;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// What the generator does, from the harness.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ScaleLoad {
    /// The node's listening endpoint (`tcp/127.0.0.1:PORT`).
    pub connect: String,
    pub site: String,
    /// Each person's id and the centre of the 1 m circle they walk at 1 m/s.
    pub people: Vec<(String, (f64, f64))>,
    /// Each robot's id and its (fixed) position.
    pub robots: Vec<(String, (f64, f64))>,
    /// Seconds of warm-up, then of measurement; the generator goes on for one more
    /// second so that the harness's window lies inside its own.
    pub warmup_s: f64,
    pub measure_s: f64,
}

/// What the generator measured over its measurement window.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct LoadReport {
    /// CPU seconds per wall second of the generator's process.
    pub cpu_share: Option<f64>,
    pub detections_sent_per_second: f64,
    /// Beliefs the belief subscriber received, per second.
    pub beliefs_received_per_second: f64,
    /// Placements all robots received, per second.
    pub placements_received_per_second: f64,
}

/// Runs the generator of `load`: connects, declares, calls `ready` once every token and
/// subscriber is declared (the harness starts its clock then), publishes for the warm-up,
/// the measurement and one more second, and reports. `cpu_seconds` reads this process's
/// CPU time.
pub async fn run_load(
    load: &ScaleLoad,
    cpu_seconds: &dyn Fn() -> Option<f64>,
    ready: impl FnOnce(),
) -> Result<LoadReport, BenchError> {
    let session = open(vec![], vec![load.connect.clone()]).await?;
    let keys = Keys::new(&load.site).map_err(|e| BenchError::Zenoh(e.to_string()))?;
    let (beliefs, placements) = (Arc::new(AtomicU64::new(0)), Arc::new(AtomicU64::new(0)));
    let _belief_sub = count_into(&session, &keys.belief("*"), &beliefs).await?;
    let mut robots = Vec::new();
    for (id, _) in &load.robots {
        let token = session.liveliness().declare_token(keys.robot_alive(id)).await.map_err(ze("token"))?;
        let sub = count_into(&session, &keys.placement(id), &placements).await?;
        robots.push((token, sub));
    }
    let detections = session.declare_publisher(keys.detections("bench")).await.map_err(ze("publisher"))?;
    tokio::time::sleep(Duration::from_millis(300)).await; // declarations reach the node
    ready();

    let mut clock = Clock(foresight_node::now());
    let (mut step, mut sent) = (0u64, 0u64);
    let mut tick = tokio::time::interval(Duration::from_secs(1));
    let start = Instant::now();
    let mut window: Option<(Instant, Option<f64>, u64, u64, u64)> = None;
    let mut report = None;
    while start.elapsed().as_secs_f64() < load.warmup_s + load.measure_s + 1.0 {
        tick.tick().await;
        let t = start.elapsed().as_secs_f64();
        let counts = || (sent, beliefs.load(Ordering::Relaxed), placements.load(Ordering::Relaxed));
        if window.is_none() && t >= load.warmup_s {
            let (s, b, p) = counts();
            window = Some((Instant::now(), cpu_seconds(), s, b, p));
        }
        if let Some((t0, cpu0, s0, b0, p0)) = window.filter(|_| report.is_none() && t >= load.warmup_s + load.measure_s)
        {
            let wall = t0.elapsed().as_secs_f64();
            let (s, b, p) = counts();
            report = Some(LoadReport {
                cpu_share: cpu0.zip(cpu_seconds()).map(|(a, b)| (b - a) / wall),
                detections_sent_per_second: (s - s0) as f64 / wall,
                beliefs_received_per_second: (b - b0) as f64 / wall,
                placements_received_per_second: (p - p0) as f64 / wall,
            });
        }
        for (id, (x, y)) in &load.robots {
            let state = proto::RobotState {
                stamp: Some(stamp_to_proto(foresight_node::now())),
                robot_id: id.clone(),
                pose: Some(proto::Pose2D { x: *x, y: *y, theta: 0.0 }),
                available: true,
                level: String::new(),
            };
            codec::put(&session, &keys.robot_state(id), &state).await.map_err(ze("put"))?;
        }
        let stamp = clock.next();
        for (id, centre) in &load.people {
            // 1 m/s at 1 Hz: one metre (ten 0.1 m steps) per detection.
            let d = detection(id, step * 10, stamp, *centre);
            detections
                .put(codec::encode(&d))
                .encoding(codec::encoding::<proto::PersonDetection>())
                .await
                .map_err(ze("put"))?;
            sent += 1;
        }
        step += 1;
    }
    drop(robots);
    session.close().await.map_err(ze("closing"))?;
    report.ok_or_else(|| BenchError::Zenoh("the load generator ended before its window".into()))
}
