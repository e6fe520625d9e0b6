//! A simulated robot: declares `alive/robot/ID`, publishes its state at 10 Hz, drives to
//! its placements at 2 m/s and prints each one it receives.
//!
//! `cargo run --example robot -- --id robot_a --x 1 --y 1`

mod common;

use clap::Parser;
use foresight::core::geometry::Pose;
use foresight::demo::robot_sim::{run_robot, SimRobot};
use std::time::Duration;

#[derive(Parser, Debug)]
struct Args {
    #[command(flatten)]
    common: common::CommonArgs,
    /// The robot's id.
    #[arg(long, default_value = "robot_a")]
    id: String,
    /// Start position, metres in the map frame.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    x: f64,
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    y: f64,
    /// Speed, m/s.
    #[arg(long, default_value_t = 2.0)]
    speed: f64,
}

#[tokio::main]
async fn main() -> anyhow::Result<()> {
    common::init_logging();
    let args = Args::parse();
    let session = args.common.open().await?;
    let keys = args.common.keys()?;
    let mut robot = SimRobot::new(args.id.clone(), Pose::new(args.x, args.y, 0.0));
    robot.speed_mps = args.speed;
    println!("{} at ({:.2}, {:.2}) waiting for placements on {}", args.id, args.x, args.y, keys.placement(&args.id));
    let shutdown = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    let last = run_robot(&session, &keys, robot, Duration::from_millis(100), shutdown, |r, p| {
        let t = p.target.unwrap_or_default();
        println!(
            "placement: target ({:.2}, {:.2}) expected distance {:.2} m for [{}]; at ({:.2}, {:.2}), {:.2} m to go",
            t.x,
            t.y,
            p.expected_distance_m,
            p.person_ids.join(", "),
            r.pose.x,
            r.pose.y,
            r.distance_to_target().unwrap_or(0.0)
        );
    })
    .await
    .map_err(|e| anyhow::anyhow!("{e}"))?;
    println!("stopped at ({:.2}, {:.2})", last.pose.x, last.pose.y);
    session.close().await.map_err(|e| anyhow::anyhow!("{e}"))?;
    Ok(())
}
