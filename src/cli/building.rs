//! The commands on a whole Open-RMF building (a `.building.yaml`, or a directory holding
//! one, without `@LEVEL`): `regions` lists every level's regions, `eval` runs the benchmark
//! across levels ([`foresight::eval::building`]).

use foresight::eval::behaviour::Behaviour;
use foresight::eval::building::{evaluate, sample_walks, BuildingReport, METHODS};
use foresight::eval::metrics::top_k;
use foresight::files::building::{load_building, PortalCosts};
use foresight::files::scenario::building_source;
use foresight::files::LoadOptions;
use rand::SeedableRng;
use serde_json::json;
use std::path::{Path, PathBuf};

/// The building file when `path` names a whole building (no `@LEVEL`).
pub fn whole_building(path: &Path) -> Option<PathBuf> {
    match building_source(path) {
        Some((file, None)) => Some(file),
        _ => None,
    }
}

/// `regions` on a building: every level's regions with building-wide ids.
pub fn regions(file: &Path, options: &LoadOptions, as_json: bool) -> anyhow::Result<()> {
    let loaded = load_building(file, options, PortalCosts::default())?;
    let b = &loaded.building;
    if as_json {
        let regions: Vec<_> = b
            .regions()
            .iter()
            .map(|r| {
                let (level, local) = b.region_level(r.id);
                let s = &b.levels()[level].scenario;
                json!({
                    "id": r.id.0,
                    "level": b.levels()[level].name,
                    "level_region": local.0,
                    "center": [r.center.x, r.center.y],
                    "bbox": [r.bbox.min.x, r.bbox.min.y, r.bbox.max.x, r.bbox.max.y],
                    "objects": s.regions[local.index()].objects.iter().map(|&i| s.objects[i].id.as_str()).collect::<Vec<_>>(),
                    "classes": r.classes,
                })
            })
            .collect();
        let portals: Vec<_> = b
            .portals()
            .iter()
            .map(|p| {
                let levels: Vec<&str> = p.stops.iter().map(|s| b.levels()[s.level].name.as_str()).collect();
                json!({"name": p.name, "levels": levels, "board_cost_m": p.board_cost_m, "per_level_cost_m": p.per_level_cost_m})
            })
            .collect();
        println!("{}", serde_json::to_string_pretty(&json!({"regions": regions, "portals": portals}))?);
        return Ok(());
    }
    println!(
        "{}: {} levels, {} regions, {} lifts",
        file.display(),
        b.levels().len(),
        b.regions().len(),
        b.portals().len()
    );
    println!("{:>3}  {:>5}  {:>16}  classes", "id", "level", "centre [m]");
    for r in b.regions() {
        let (level, _) = b.region_level(r.id);
        println!(
            "{:>3}  {:>5}  ({:>6.2}, {:>6.2})  {}",
            r.id.0,
            b.levels()[level].name,
            r.center.x,
            r.center.y,
            r.classes.join(",")
        );
    }
    for p in b.portals() {
        let levels: Vec<&str> = p.stops.iter().map(|s| b.levels()[s.level].name.as_str()).collect();
        println!(
            "lift {}: {} (a ride: {:.0} m + {:.0} m per level, as walking)",
            p.name,
            levels.join(", "),
            p.board_cost_m,
            p.per_level_cost_m
        );
    }
    Ok(())
}

/// `eval` on a building: the cross-level benchmark's table, and its JSON.
pub fn eval(
    file: &Path,
    options: &LoadOptions,
    costs: PortalCosts,
    behaviour: &Behaviour,
    walks: usize,
    seed: u64,
) -> anyhow::Result<serde_json::Value> {
    let loaded = load_building(file, options, costs)?;
    let b = &loaded.building;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let (sampled, skipped) = sample_walks(b, behaviour, walks, &mut rng);
    let report = evaluate(b, &sampled, skipped);
    print_report(file, &report, b.levels().iter().map(|l| l.name.as_str()));
    Ok(json!({"building": file.display().to_string(), "seed": seed, "lift_wait_s": costs.lift_wait_s,
               "lift_s_per_level": costs.lift_s_per_level, "report": report}))
}

fn print_report<'a>(file: &Path, report: &BuildingReport, levels: impl Iterator<Item = &'a str>) {
    println!(
        "{}: {} walks ({} across levels, through a lift), {} skipped (more than one ride or no path)",
        file.display(),
        report.walks,
        report.cross_level_walks,
        report.skipped
    );
    let mut slices = vec!["building".to_owned()];
    slices.extend(levels.map(|l| format!("level {l}")));
    slices.extend(["same-level walks", "cross-level walks", "cross-level walks, before the ride"].map(String::from));
    print!("{:<18}", "method");
    for s in &slices {
        print!(" | {s}");
    }
    println!();
    println!(
        "accuracy / top 5 % ({} of {} regions) / distance [m] of the predicted region to the true one; predictions",
        top_k(report.regions),
        report.regions
    );
    for method in METHODS {
        print!("{method:<18}");
        for s in &slices {
            match report.scores.get(method).and_then(|m| m.get(s)) {
                Some(t) => print!(" | {:.3} / {:.3} / {:.1}; {}", t.accuracy, t.top5, t.distance_m, t.predictions),
                None => print!(" | -"),
            }
        }
        println!();
    }
    println!("the level with the most probability is the goal's level:");
    for method in METHODS {
        print!("{method:<18}");
        for s in &slices {
            match report.level_accuracy.get(method).and_then(|m| m.get(s)) {
                Some(a) => print!(" | {a:.3}"),
                None => print!(" | -"),
            }
        }
        println!();
    }
}
