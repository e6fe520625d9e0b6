//! Prints every belief of a site as a table row: person, pose, last region, top regions.
//!
//! `cargo run --example watch -- --site demo`

mod common;

use clap::Parser;
use foresight::node::codec;
use foresight::proto;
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
    loop {
        tokio::select! {
            _ = tokio::signal::ctrl_c() => break,
            sample = beliefs.recv_async() => {
                let Ok(sample) = sample else { break };
                let b: proto::GoalBelief = match codec::decode_bytes(&sample.payload().to_bytes()) {
                    Ok(b) => b,
                    Err(e) => { eprintln!("{}: {e}", sample.key_expr()); continue; }
                };
                let p = b.person_pose.unwrap_or_default();
                let last = b.last_region_id.map_or("-".to_string(), |r| format!("R{r}"));
                let top: Vec<String> = b.regions.iter().take(args.top).map(|r| {
                    let label = labels.get(&r.region_id).map_or(String::new(), |l| format!(" {l}"));
                    format!("R{} {:.0}%{label}", r.region_id, r.probability * 100.0)
                }).collect();
                println!("{:<12} {:>8.2} {:>8.2} {:>7.2}  {:<6} {}", b.person_id, p.x, p.y, p.theta, last, top.join(" · "));
            }
        }
    }
    session.close().await.map_err(z)?;
    Ok(())
}
