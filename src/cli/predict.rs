//! `foresight predict DIR --pose X,Y,THETA [--last-object ID] [--json]`: one belief; on a
//! whole building (`--level NAME`), the belief over every level's regions.

use super::common::{last_region, parse_pose, ScenarioArgs};
use foresight::core::belief::Belief;
use foresight::core::geometry::Pose;
use foresight::core::regions::RegionId;
use serde_json::json;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// The person's pose in the map frame: X,Y,THETA (metres, radians).
    #[arg(long, allow_hyphen_values = true)]
    pub pose: String,
    /// Id of the object the person last interacted with (Eq. 7); absent: Eq. 8. On a whole
    /// building, an object of the person's level, or `ID@LEVEL` for another level's.
    #[arg(long)]
    pub last_object: Option<String>,
    /// On a whole building: the level the person is on (default: the building's first).
    #[arg(long)]
    pub level: Option<String>,
    #[arg(long)]
    pub json: bool,
}

/// The `predict --json` document (docs/interfaces.md), regions by probability, descending.
pub fn predict_json(pose: &Pose, last: Option<RegionId>, belief: &Belief) -> serde_json::Value {
    let regions: Vec<_> = belief
        .ranked()
        .iter()
        .map(|r| {
            json!({
                "id": r.region.0,
                "probability": r.probability,
                "prior": r.prior,
                "likelihood": r.likelihood,
                "path_length_m": r.path_length_m,
                "heading_error_rad": r.heading_error_rad,
            })
        })
        .collect();
    json!({
        "pose": [pose.x, pose.y, pose.theta],
        "last_region": last.map(|r| r.0),
        "reachable": belief.reachable,
        "regions": regions,
    })
}

pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(file) = super::building::whole_building(&args.scenario.dir) {
        return super::building::predict(&file, &args);
    }
    anyhow::ensure!(
        args.level.is_none(),
        "--level is for a whole building; {} is one map (DIR@LEVEL names a building's level alone)",
        args.scenario.dir.display()
    );
    let loaded = args.scenario.load()?;
    let s = &loaded.scenario;
    let pose = parse_pose(&args.pose, s)?;
    let last = last_region(args.last_object.as_deref(), s)?;
    let belief = s.belief(&pose, last);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&predict_json(&pose, last, &belief))?);
        return Ok(());
    }
    match last {
        Some(r) => println!("last interaction in region {r}: prior I_R(R | R_L), Eq. 7"),
        None => println!("last interaction not observed: prior I_R(R), Eq. 8"),
    }
    if !belief.reachable {
        println!("no candidate region is reachable from ({:.2}, {:.2})", pose.x, pose.y);
    }
    println!(
        "{:>3}  {:>11}  {:>8}  {:>10}  {:>8}  {:>9}  classes",
        "id", "probability", "prior", "likelihood", "L [m]", "Δa [rad]"
    );
    let fmt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.2}"));
    for r in belief.ranked() {
        println!(
            "{:>3}  {:>11.4}  {:>8.4}  {:>10.4}  {:>8}  {:>9}  {}",
            r.region.0,
            r.probability,
            r.prior,
            r.likelihood,
            fmt(r.path_length_m),
            fmt(r.heading_error_rad),
            s.region(r.region).classes.join(",")
        );
    }
    Ok(())
}
