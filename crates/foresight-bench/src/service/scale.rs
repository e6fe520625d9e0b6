//! Part 5: the building-scale load (1000 people, 100 robots, 500 regions) from a child process.

use super::super::load::{LoadReport, ScaleLoad};
use super::super::{BenchError, Probes};
use super::ingest::people;
use super::*;
use foresight_core::scenario::Scenario;
use foresight_node::{NodeParams, Rounds};
use serde::Serialize;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Part 5.
#[derive(Debug, Clone, Serialize)]
pub struct ScaleReport {
    pub map: String,
    pub people: usize,
    pub robots: usize,
    pub regions: usize,
    pub seconds: f64,
    /// CPU seconds per wall second of the node's process (the node and its session; the
    /// load generator runs in a process of its own, `super::load`).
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
    let poses = crate::belief::random_poses(scenario, people, 5);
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

/// Starts part 5's load generator outside this process (the CLI: a child process of the
/// same binary) once it has declared everything, and returns what waits for its report.
pub(crate) type StartLoad<'a> =
    dyn Fn(&ScaleLoad) -> Result<Box<dyn FnOnce() -> Result<LoadReport, String> + Send>, String> + 'a;

/// Part 5: `people` people detected once a second each, `robots` robots alive, reporting
/// once a second and subscribed to their placements, 1 Hz beliefs and placements; 3 s of
/// warm-up, then `seconds` measured. The people and robots are `super::load`'s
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
