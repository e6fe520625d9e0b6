//! A load test against a running predictor: N people walking, each detected R times a
//! second, for S seconds. Prints how old beliefs are when they arrive (stamp → receipt,
//! so it includes the wait for the belief tick) and the predictor's own counters.
//!
//! `cargo run --release --example load -- --people 50 --rate 20 --seconds 10`

mod common;

use clap::Parser;
use foresight::demo::synthetic::{walk_path, Walk};
use foresight::node::codec;
use foresight::node::now;
use foresight::proto;
use foresight::wire::stamp_to_proto;
use hdrhistogram::Histogram;
use rand::{Rng, SeedableRng};
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

#[derive(Parser, Debug)]
struct Args {
    #[command(flatten)]
    common: common::CommonArgs,
    /// Scenario directory [default: the demo building].
    #[arg(long)]
    scenario: Option<PathBuf>,
    #[arg(long, default_value_t = 20)]
    people: usize,
    /// Detections per person per second.
    #[arg(long, default_value_t = 10.0)]
    rate: f64,
    #[arg(long, default_value_t = 10.0)]
    seconds: f64,
}

#[tokio::main]
async fn main() -> anyhow::Result<()> {
    common::init_logging();
    let args = Args::parse();
    anyhow::ensure!(args.rate > 0.0 && args.seconds > 0.0, "--rate and --seconds must be positive");
    let scenario = common::scenario(args.scenario.as_ref())?;
    let candidates = scenario.placement_candidates();
    anyhow::ensure!(!candidates.is_empty(), "the scenario has no free space");
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let walks: Vec<Walk> = (0..args.people)
        .map(|_| loop {
            let a = candidates[rng.random_range(0..candidates.len())];
            let b = candidates[rng.random_range(0..candidates.len())];
            if let Some(path) = walk_path(&scenario, a, b).filter(|p| p.len() > 20) {
                break Walk::new(path);
            }
        })
        .collect();

    let session = args.common.open().await?;
    let keys = args.common.keys()?;
    let ages = Arc::new(Mutex::new(Histogram::<u64>::new(3)?));
    let h = ages.clone();
    let _beliefs = session
        .declare_subscriber(keys.belief("*"))
        .callback(move |s| {
            if let Ok(b) = codec::decode_bytes::<proto::GoalBelief>(&s.payload().to_bytes()) {
                let stamp = b.stamp.unwrap_or_default();
                let age = now() - (stamp.seconds as f64 + f64::from(stamp.nanos) * 1e-9);
                let _ = h.lock().unwrap().record((age.max(0.0) * 1e6) as u64);
            }
        })
        .await
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    tokio::time::sleep(Duration::from_millis(500)).await;

    let period = Duration::from_secs_f64(1.0 / args.rate);
    let mut timer = tokio::time::interval(period);
    let (started, mut sent, mut walked) = (Instant::now(), 0u64, 0.0);
    let key = keys.detections("load");
    while started.elapsed().as_secs_f64() < args.seconds {
        timer.tick().await;
        walked += period.as_secs_f64();
        for (i, w) in walks.iter().enumerate() {
            // Back and forth at 1 m/s.
            let s = walked % (2.0 * w.length());
            let mut pose = w.pose_at(if s > w.length() { 2.0 * w.length() - s } else { s });
            if s > w.length() {
                pose.theta += std::f64::consts::PI;
            }
            let d = proto::PersonDetection {
                stamp: Some(stamp_to_proto(now())),
                sensor_id: "load".into(),
                sensor_pose: Some(proto::Pose2D { x: pose.x, y: pose.y - 1.0, theta: 0.0 }),
                person_id: format!("load_{i}"),
                bearing: std::f64::consts::FRAC_PI_2,
                range: Some(1.0),
                body_yaw: Some(pose.theta),
                confidence: 1.0,
                level: String::new(),
            };
            codec::put(&session, &key, &d).await.map_err(|e| anyhow::anyhow!("{e}"))?;
            sent += 1;
        }
    }
    let elapsed = started.elapsed().as_secs_f64();
    tokio::time::sleep(Duration::from_millis(1500)).await;

    let h = ages.lock().unwrap().clone();
    println!("sent {sent} detections in {elapsed:.1} s ({:.0}/s) for {} people", sent as f64 / elapsed, args.people);
    println!(
        "received {} beliefs; age at arrival: p50 {:.1} ms, p90 {:.1} ms, p99 {:.1} ms, max {:.1} ms",
        h.len(),
        h.value_at_quantile(0.5) as f64 / 1e3,
        h.value_at_quantile(0.9) as f64 / 1e3,
        h.value_at_quantile(0.99) as f64 / 1e3,
        h.max() as f64 / 1e3
    );
    let replies =
        session.get(keys.stats("*")).timeout(Duration::from_secs(2)).await.map_err(|e| anyhow::anyhow!("{e}"))?;
    while let Ok(reply) = replies.recv_async().await {
        if let Ok(sample) = reply.result() {
            let v: serde_json::Value = serde_json::from_slice(&sample.payload().to_bytes())?;
            println!("predictor {}: detections {}", sample.key_expr(), v["detections"]);
            println!("  tracker {}", v["tracker"]);
            println!(
                "  beliefs {} (unreachable {}), placements {}",
                v["beliefs_published"], v["beliefs_unreachable"], v["placements_published"]
            );
        }
    }
    session.close().await.map_err(|e| anyhow::anyhow!("{e}"))?;
    Ok(())
}
