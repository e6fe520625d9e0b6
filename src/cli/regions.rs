//! `foresight regions DIR [--json]`: the activity regions of a scenario.

use super::common::ScenarioArgs;
use foresight::core::scenario::Scenario;
use serde_json::json;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Print the docs/interfaces.md JSON shape instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// The `regions --json` document (docs/interfaces.md); `level`: the building level the
/// scenario is (`DIR@LEVEL`), named in every region.
pub fn regions_json(s: &Scenario, level: Option<&str>) -> serde_json::Value {
    let regions: Vec<_> = s
        .regions
        .iter()
        .map(|r| {
            let mut region = json!({
                "id": r.id.0,
                "center": [r.center.x, r.center.y],
                "bbox": [r.bbox.min.x, r.bbox.min.y, r.bbox.max.x, r.bbox.max.y],
                "objects": r.objects.iter().map(|&i| s.objects[i].id.as_str()).collect::<Vec<_>>(),
                "classes": r.classes,
            });
            if let Some(level) = level {
                region["level"] = json!(level);
            }
            region
        })
        .collect();
    json!({ "regions": regions })
}

pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(file) = super::building::whole_building(&args.scenario.dir) {
        return super::building::regions(&file, &args.scenario.options(), args.json);
    }
    let loaded = args.scenario.load()?;
    let s = &loaded.scenario;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&regions_json(s, loaded.level.as_deref()))?);
        return Ok(());
    }
    println!("{} objects in {} activity regions ({})", s.objects.len(), s.regions.len(), args.scenario.dir.display());
    println!("{:>3}  {:>16}  {:>5}  classes / objects", "id", "centre [m]", "goal");
    for r in &s.regions {
        let reachable = if s.goal_cell(r.id).is_some() { "yes" } else { "NONE" };
        println!(
            "{:>3}  ({:>6.2}, {:>6.2})  {:>5}  {} / {}",
            r.id.0,
            r.center.x,
            r.center.y,
            reachable,
            r.classes.join(","),
            r.objects.iter().map(|&i| s.objects[i].id.as_str()).collect::<Vec<_>>().join(",")
        );
    }
    Ok(())
}
