//! A camera host with a laser: N synthetic people walking between the objects of a
//! scenario, published as PersonDetection, RangeReading and Interaction messages.
//!
//! `cargo run --example synthetic_humans -- --people 3 --bearing-noise 0.02 --drop-interactions 0.3`

mod common;

use clap::Parser;
use foresight::demo::synthetic::{run_camera_host, SyntheticPeople, SyntheticSettings};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

#[derive(Parser, Debug)]
struct Args {
    #[command(flatten)]
    common: common::CommonArgs,
    /// Scenario directory [default: the demo building].
    #[arg(long)]
    scenario: Option<PathBuf>,
    #[arg(long, default_value_t = 2)]
    people: usize,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Sensing rate, Hz.
    #[arg(long, default_value_t = 10.0)]
    rate: f64,
    /// Standard deviation of the bearing noise, radians.
    #[arg(long, default_value_t = 0.0)]
    bearing_noise: f64,
    /// Standard deviation of the range noise, metres.
    #[arg(long, default_value_t = 0.0)]
    range_noise: f64,
    /// Standard deviation of the body-orientation noise, radians.
    #[arg(long, default_value_t = 0.0)]
    yaw_noise: f64,
    /// Probability of not reporting an interaction.
    #[arg(long, default_value_t = 0.0)]
    drop_interactions: f64,
    /// Report interactions by class and position instead of object id.
    #[arg(long)]
    by_class: bool,
    /// Report the camera's depth instead of laser ranges.
    #[arg(long)]
    no_laser: bool,
    /// Do not report body orientation (the predictor then uses the heading of motion).
    #[arg(long)]
    no_body_yaw: bool,
}

#[tokio::main]
async fn main() -> anyhow::Result<()> {
    common::init_logging();
    let args = Args::parse();
    anyhow::ensure!(args.rate.is_finite() && args.rate > 0.0, "--rate must be positive");
    let scenario = Arc::new(common::scenario(args.scenario.as_ref())?);
    let settings = SyntheticSettings {
        people: args.people,
        seed: args.seed,
        bearing_noise_rad: args.bearing_noise,
        range_noise_m: args.range_noise,
        body_yaw_noise_rad: args.yaw_noise,
        laser: !args.no_laser,
        body_yaw: !args.no_body_yaw,
        drop_interactions: args.drop_interactions,
        interactions_by_class: args.by_class,
        ..SyntheticSettings::default()
    };
    let session = args.common.open().await?;
    let keys = args.common.keys()?;
    println!(
        "publishing {} people on foresight/{}/... at {} Hz; Ctrl-C to stop",
        args.people, args.common.site, args.rate
    );
    let people = SyntheticPeople::new(scenario, settings);
    let failed = run_camera_host(&session, &keys, people, Duration::from_secs_f64(1.0 / args.rate), async {
        let _ = tokio::signal::ctrl_c().await;
    })
    .await;
    println!("stopped ({failed} puts failed)");
    session.close().await.map_err(|e| anyhow::anyhow!("{e}"))?;
    Ok(())
}
