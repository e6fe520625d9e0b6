//! The commands on a whole building (an Open-RMF `.building.yaml` or foresight's own
//! `building.yaml`, or a directory holding one, without `@LEVEL`): `regions` lists every
//! level's regions, `predict` gives the building-wide belief, `render` draws the levels
//! side by side, `eval` runs the benchmark across levels ([`foresight::eval::building`]).

use foresight::core::building::{Building, PortalKind};
use foresight::core::regions::RegionId;
use foresight::core::scenario::Scenario;
use foresight::eval::behaviour::Behaviour;
use foresight::eval::building::{BuildingBench, BuildingReport, METHODS};
use foresight::eval::metrics::top_k;
use foresight::files::building::{load_building, PortalCosts};
use foresight::files::scenario::building_source;
use foresight::files::LoadOptions;
use foresight::render::{shortest_path, PersonMark, Rasterizer, Scene};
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
                json!({"name": p.name, "kind": kind_name(p.kind), "levels": levels, "board_cost_m": p.board_cost_m, "per_level_cost_m": p.per_level_cost_m})
            })
            .collect();
        println!("{}", serde_json::to_string_pretty(&json!({"regions": regions, "portals": portals}))?);
        return Ok(());
    }
    println!(
        "{}: {} levels, {} regions, {} lifts and stairs",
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
            "{} {}: {} (a ride: {:.0} m + {:.0} m per level, as walking)",
            kind_name(p.kind),
            p.name,
            levels.join(", "),
            p.board_cost_m,
            p.per_level_cost_m
        );
    }
    Ok(())
}

/// A person of the building as the command line names them: their level (`--level`,
/// default the first), pose, and last region (building-wide; `--last-object ID` on their
/// level, `ID@LEVEL` on another).
struct Person {
    level: usize,
    pose: foresight::core::geometry::Pose,
    last: Option<RegionId>,
}

/// The index of the level named `name`, or an error listing the levels.
fn level_index(b: &Building, file: &Path, name: &str) -> anyhow::Result<usize> {
    b.levels().iter().position(|l| l.name == name).ok_or_else(|| {
        let names: Vec<&str> = b.levels().iter().map(|l| l.name.as_str()).collect();
        anyhow::anyhow!("no level `{name}` in {} (levels: {})", file.display(), names.join(", "))
    })
}

fn person(
    b: &Building,
    file: &Path,
    level: Option<&str>,
    pose: &str,
    last_object: Option<&str>,
) -> anyhow::Result<Person> {
    let level = level.map(|name| level_index(b, file, name)).transpose()?.unwrap_or(0);
    let pose = super::common::parse_pose(pose, &b.levels()[level].scenario)?;
    let last = match last_object {
        None => None,
        Some(object) => {
            let (id, on) = match object.rsplit_once('@') {
                Some((id, name)) => (id, level_index(b, file, name)?),
                None => (object, level),
            };
            let local = super::common::last_region(Some(id), &b.levels()[on].scenario)?;
            local.map(|r| b.global_region(on, r))
        }
    };
    Ok(Person { level, pose, last })
}

/// `predict` on a building: the building-wide belief (Eq. 7/8 over every level's regions,
/// paths through the portals) of a person on `--level`, as `predict --json` with each
/// region's `level` and `level_region`.
pub fn predict(file: &Path, args: &super::predict::Args) -> anyhow::Result<()> {
    let loaded = load_building(file, &args.scenario.options(), PortalCosts::default())?;
    let b = &loaded.building;
    let Person { level, pose, last } = person(b, file, args.level.as_deref(), &args.pose, args.last_object.as_deref())?;
    let scenario = &b.levels()[level].scenario;
    let belief = b.belief(&scenario.settings.likelihood, level, &pose, last);
    let mut doc = super::predict::predict_json(&pose, last, &belief);
    doc["level"] = json!(b.levels()[level].name);
    for region in doc["regions"].as_array_mut().expect("predict_json lists regions") {
        let id = RegionId(region["id"].as_u64().expect("a region id") as u32);
        let (on, local) = b.region_level(id);
        region["level"] = json!(b.levels()[on].name);
        region["level_region"] = json!(local.0);
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&doc)?);
        return Ok(());
    }
    println!("on level {} of {}; L: the path through the lifts and stairs", b.levels()[level].name, file.display());
    println!("{:>3}  {:>5}  {:>11}  {:>8}  {:>9}  classes", "id", "level", "probability", "L [m]", "Δa [rad]");
    let fmt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.2}"));
    for r in belief.ranked() {
        let (on, _) = b.region_level(r.region);
        println!(
            "{:>3}  {:>5}  {:>11.4}  {:>8}  {:>9}  {}",
            r.region.0,
            b.levels()[on].name,
            r.probability,
            fmt(r.path_length_m),
            fmt(r.heading_error_rad),
            b.regions()[r.region.index()].classes.join(",")
        );
    }
    Ok(())
}

/// `render` on a building: every level side by side, left to right in the file's order;
/// with `--pose`, the building-wide belief of a person on `--level` shaded on every level
/// on one scale, the person and their path to the most likely region when it is on their
/// level.
pub fn render(file: &Path, args: &super::render::Args, options: &LoadOptions) -> anyhow::Result<Vec<u8>> {
    let loaded = load_building(file, options, PortalCosts::default())?;
    let b = &loaded.building;
    let mut scenes: Vec<Scene> =
        b.levels().iter().map(|l| Scene { title: Some(format!("level {}", l.name)), ..Scene::default() }).collect();
    if let Some(pose) = &args.pose {
        let Person { level, pose, last } = person(b, file, args.level.as_deref(), pose, args.last_object.as_deref())?;
        let belief = b.belief(&b.levels()[level].scenario.settings.likelihood, level, &pose, last);
        let scale = belief.regions.iter().map(|r| r.probability).fold(0.0, f64::max);
        for (l, scene) in scenes.iter_mut().enumerate() {
            let regions = b.levels()[l].scenario.regions.len();
            scene.region_mass = (0..regions)
                .map(|r| belief.regions[b.global_region(l, RegionId(r as u32)).index()].probability)
                .collect();
            scene.mass_scale = Some(scale);
            let mass: f64 = scene.region_mass.iter().sum();
            scene.title = Some(format!("level {}: {mass:.2} of the belief", b.levels()[l].name));
        }
        let here = &mut scenes[level];
        here.people.push(PersonMark { pose, goal: None });
        let best = belief.most_likely().map(|r| b.region_level(r)).filter(|&(l, _)| l == level);
        let path = best.and_then(|(_, r)| shortest_path(&b.levels()[level].scenario, &pose, r));
        here.paths.extend(path);
        here.title = here.title.take().map(|t| format!("{t} (the person)"));
    } else {
        anyhow::ensure!(args.level.is_none() && args.last_object.is_none(), "--level and --last-object need --pose");
    }
    let levels: Vec<(&Scenario, &Scene)> = b.levels().iter().map(|l| l.scenario.as_ref()).zip(&scenes).collect();
    Ok(if super::render::is_png(&args.out) {
        Rasterizer::new().levels_png(&levels)?
    } else {
        foresight::render::levels_svg(&levels).into_bytes()
    })
}

/// A portal's kind as `regions` names it: `lift` or `stairs`.
fn kind_name(kind: PortalKind) -> &'static str {
    match kind {
        PortalKind::Lift => "lift",
        PortalKind::Stairs => "stairs",
    }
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
    let report = BuildingBench::new(b).run(behaviour, walks, &mut rng);
    print_report(file, &report, b.levels().iter().map(|l| l.name.as_str()));
    Ok(json!({"building": file.display().to_string(), "seed": seed, "lift_wait_s": costs.lift_wait_s,
               "lift_s_per_level": costs.lift_s_per_level, "report": report}))
}

fn print_report<'a>(file: &Path, report: &BuildingReport, levels: impl Iterator<Item = &'a str>) {
    println!(
        "{}: {} walks ({} across levels, through a lift), {} skipped (more than one ride or no path); \
         trajectory-hmm trained on {} more",
        file.display(),
        report.walks,
        report.cross_level_walks,
        report.skipped,
        report.training_walks
    );
    let commonest: Vec<String> = report.commonest_goals.iter().map(|(classes, n)| format!("{classes} {n}")).collect();
    println!("the walks end in {} regions; the most walked to: {}", report.goal_regions, commonest.join(", "));
    let mut slices = vec!["building".to_owned()];
    slices.extend(levels.map(|l| format!("level {l}")));
    slices.extend(["same-level walks", "cross-level walks", "cross-level walks, before the ride"].map(String::from));
    print!("{:<28}", "method");
    for s in &slices {
        print!(" | {s}");
    }
    println!();
    println!(
        "accuracy / top 5 % ({} of {} regions; objects- rows: {} of {} objects) / distance [m] of the predicted \
         goal to the true one; predictions",
        top_k(report.regions),
        report.regions,
        top_k(report.objects),
        report.objects
    );
    for method in METHODS {
        print!("{method:<28}");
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
        print!("{method:<28}");
        for s in &slices {
            match report.level_accuracy.get(method).and_then(|m| m.get(s)) {
                Some(a) => print!(" | {a:.3}"),
                None => print!(" | -"),
            }
        }
        println!();
    }
}
