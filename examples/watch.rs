//! Prints every belief of a site as a table row: person, pose, last region, top regions.
//! First the latest belief of everyone tracked (a `get` on the predictor's queryable),
//! then every new one; beliefs of a superseded predictor (a lower epoch) are left out.
//!
//! `cargo run --example watch -- --site demo`

mod common;

use clap::Parser;
use foresight::node::codec;
use foresight::proto;
use foresight::wire::EpochGate;
use std::collections::BTreeMap;
use std::time::Duration;

#[derive(Parser, Debug)]
struct Args {
    #[command(flatten)]
    common: common::CommonArgs,
    /// How many regions per belief.
    #[arg(long, default_value_t = 3)]
    top: usize,
}

#[tokio::main]
async fn main() -> anyhow::Result<()> {
    common::init_logging();
    let args = Args::parse();
    let session = args.common.open().await?;
    let keys = args.common.keys()?;
    let z = |e: zenoh::Error| anyhow::anyhow!("{e}");

    // Region labels from the predictor's queryable, when it answers.
    let mut labels = BTreeMap::new();
    let replies = session.get(keys.regions()).timeout(Duration::from_secs(2)).await.map_err(z)?;
    while let Ok(reply) = replies.recv_async().await {
        if let Ok(sample) = reply.result() {
            let map: proto::RegionMap = codec::decode_bytes(&sample.payload().to_bytes())?;
            for r in map.regions {
                labels.insert(r.id, r.classes.join("+"));
            }
        }
    }
    println!("{} regions known; watching {}", labels.len(), keys.belief("*"));
    println!("{:<12} {:>8} {:>8} {:>7}  {:<6} top regions", "person", "x", "y", "θ", "last");
    let beliefs = session.declare_subscriber(keys.belief("*")).await.map_err(z)?;
    let mut epoch = EpochGate::default();
    let mut show = |key: &str, payload: &[u8]| {
        let b: proto::GoalBelief = match codec::decode_bytes(payload) {
            Ok(b) => b,
            Err(e) => return eprintln!("{key}: {e}"),
        };
        if !epoch.admit(b.epoch) {
            return;
        }
        let p = b.person_pose.unwrap_or_default();
        let last = b.last_region_id.map_or("-".to_string(), |r| format!("R{r}"));
        let top: Vec<String> = b
            .regions
            .iter()
            .take(args.top)
            .map(|r| {
                let label = labels.get(&r.region_id).map_or(String::new(), |l| format!(" {l}"));
                format!("R{} {:.0}%{label}", r.region_id, r.probability * 100.0)
            })
            .collect();
        println!("{:<12} {:>8.2} {:>8.2} {:>7.2}  {:<6} {}", b.person_id, p.x, p.y, p.theta, last, top.join(" · "));
    };
    let latest = session.get(keys.belief("**")).timeout(Duration::from_secs(2)).await.map_err(z)?;
    while let Ok(reply) = latest.recv_async().await {
        if let Ok(sample) = reply.result() {
            show(sample.key_expr().as_str(), &sample.payload().to_bytes());
        }
    }
    loop {
        tokio::select! {
            _ = tokio::signal::ctrl_c() => break,
            sample = beliefs.recv_async() => {
                let Ok(sample) = sample else { break };
                show(sample.key_expr().as_str(), &sample.payload().to_bytes());
            }
        }
    }
    session.close().await.map_err(z)?;
    Ok(())
}
