//! `foresight day` without the node's dependencies, for quick benchmark builds:
//! `cargo run --release -p foresight-day --example day_benchmark -- HOURS SPEED_MPS OUT.json [DIR...]`
//! (no DIR: the 10 built-in floors); N and M from `DAY_PEOPLE` and `DAY_ROBOTS` (comma
//! lists, default the 1,5,20 and 1,3,10).

use foresight_day::report::{evaluate, table, targets};
use foresight_day::{DaySettings, Policy};
use foresight_eval::behaviour::default_behaviour;
use foresight_files::scenario::load_generated;
use foresight_files::{load_scenario, LoadOptions};
use foresight_sim::{builtin_floors, generate_floor};
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [hours, speed, out, dirs @ ..] = args.as_slice() else {
        return Err("usage: day_benchmark HOURS SPEED_MPS OUT.json [DIR...]".into());
    };
    let (hours, speed): (f64, f64) = (hours.parse()?, speed.parse()?);
    let options = LoadOptions::default();
    let scenarios: Vec<(String, Result<_, String>)> = if dirs.is_empty() {
        builtin_floors()
            .into_iter()
            .map(|(name, kind, seed)| {
                let s = load_generated(&name, &generate_floor(kind, seed), &options).map(|l| l.scenario);
                (name, s.map_err(|e| e.to_string()))
            })
            .collect()
    } else {
        dirs.iter()
            .map(|d| {
                let name = PathBuf::from(d).file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
                (name, load_scenario(std::path::Path::new(d), &options).map(|l| l.scenario).map_err(|e| e.to_string()))
            })
            .collect()
    };
    let base = DaySettings { duration_s: hours * 3600.0, robot_speed_mps: speed, ..DaySettings::default() };
    let list = |var: &str, default: &str| -> Result<Vec<usize>, std::num::ParseIntError> {
        std::env::var(var).unwrap_or_else(|_| default.into()).split(',').map(str::parse).collect()
    };
    let (people, robots) = (list("DAY_PEOPLE", "1,5,20")?, list("DAY_ROBOTS", "1,3,10")?);
    let configs: Vec<DaySettings> = people
        .iter()
        .flat_map(|&n| robots.iter().map(move |&m| (n, m)))
        .map(|(people, robots)| DaySettings { people, robots, ..base.clone() })
        .collect();
    let started = std::time::Instant::now();
    let report = evaluate(scenarios, &default_behaviour(), &configs, &Policy::ALL, &|name| eprint!("\r{name:<24}"))?;
    eprintln!();
    print!("{}", table(&report.runs));
    println!("\npooled:");
    print!("{}", table(&report.pooled));
    for r in &report.pooled {
        for (what, holds) in targets(r) {
            println!("  N={:<3} M={:<3} {} {what}", r.people, r.robots, if holds { "holds " } else { "misses" });
        }
    }
    println!("run time: {:.1} s", started.elapsed().as_secs_f64());
    std::fs::write(out, serde_json::to_string_pretty(&report)? + "\n")?;
    Ok(())
}
