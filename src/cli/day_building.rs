//! `foresight day` on whole buildings (an Open-RMF `.building.yaml` or foresight's own
//! `building.yaml`, without `@LEVEL`): the building day ([`foresight_day::building`]), each
//! robot on its level or riding the lifts, every policy on the same days.

use anyhow::Context;
use foresight::eval::behaviour::Behaviour;
use foresight::files::building::{load_building, PortalCosts};
use foresight::files::LoadOptions;
use foresight_day::report::PolicySummary;
use foresight_day::{run_building, BuildingDay, BuildingPolicy, DaySettings};
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::json;
use std::path::PathBuf;
use std::sync::Arc;

/// Every building's days: per (people, robots), each policy's summary; printed as a table,
/// returned as JSON.
pub fn run(
    files: &[PathBuf],
    behaviour: &Behaviour,
    configs: &[DaySettings],
    policies: &[BuildingPolicy],
) -> anyhow::Result<serde_json::Value> {
    let bar = ProgressBar::new((files.len() * configs.len() * policies.len()) as u64).with_style(
        ProgressStyle::with_template("{spinner} simulating [{bar:30}] {pos}/{len} building days ({elapsed}, {msg})")
            .expect("valid template")
            .progress_chars("=> "),
    );
    let mut out = Vec::new();
    for file in files {
        let loaded = load_building(file, &LoadOptions::default(), PortalCosts::default())?;
        let building = Arc::new(loaded.building);
        let mut runs = Vec::new();
        let mut rows = Vec::new();
        for settings in configs {
            let day = BuildingDay::new(building.clone(), behaviour, settings.clone())
                .with_context(|| format!("{}: the day of {} people", file.display(), settings.people))?;
            let mut summaries = serde_json::Map::new();
            for &policy in policies {
                bar.set_message(format!("{}, {}", file.display(), policy.name()));
                let summary = PolicySummary::of(&run_building(&day, policy), settings.seed);
                rows.push((settings.people, settings.robots, policy, summary.clone()));
                summaries.insert(policy.name().to_owned(), serde_json::to_value(&summary)?);
                bar.inc(1);
            }
            runs.push(json!({"people": settings.people, "robots": settings.robots, "policies": summaries}));
        }
        bar.suspend(|| print_table(&file.display().to_string(), &building, &rows));
        out.push(json!({"building": file.display().to_string(), "runs": runs}));
    }
    bar.finish_and_clear();
    Ok(json!({ "buildings": out }))
}

fn print_table(
    name: &str,
    building: &foresight::core::building::Building,
    rows: &[(usize, usize, BuildingPolicy, PolicySummary)],
) {
    let levels: Vec<&str> = building.levels().iter().map(|l| l.name.as_str()).collect();
    println!("{name}: {} levels ({}), {} portals", levels.len(), levels.join(", "), building.portals().len());
    println!(
        "{:>3} {:>3}  {:<15} {:>8} {:>9} {:>9} {:>9} {:>8} {:>8} {:>12}",
        "N", "M", "policy", "arrivals", "mean [s]", "median", "p90", "at once", "unserved", "robot m/p-h"
    );
    for (n, m, policy, s) in rows {
        println!(
            "{n:>3} {m:>3}  {:<15} {:>8} {:>9.1} {:>9.1} {:>9.1} {:>8.3} {:>8} {:>12.0}",
            policy.name(),
            s.arrivals,
            s.mean_latency_s,
            s.median_latency_s,
            s.p90_latency_s,
            s.served_at_once,
            s.unserved,
            s.robot_m_per_person_hour
        );
    }
}
