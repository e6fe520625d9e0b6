//! `foresight day [DIR...] [--people N]... [--robots M]... [--behaviour FILE] [--hours H]
//! [--robot-speed V] [--seed S] [--json FILE] [--plots DIR]`: a day in the building, every
//! policy on the same days, assistance latency per arrival. On whole buildings (several
//! levels), the building day (`day_building`).

use anyhow::Context;
use foresight::core::scenario::{PlacementMetric, Scenario};
use foresight::eval::behaviour::{default_behaviour, Behaviour};
use foresight::files::csv_tables::parse_counts;
use foresight::files::scenario::load_generated;
use foresight::files::{load_scenario, LoadOptions};
use foresight::sim::{builtin_floors, generate_floor};
use foresight_day::report::{evaluate, latency_plot, table, targets};
use foresight_day::{BuildingPolicy, DaySettings, Policy};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Scenario directories (e.g. the real maps); default: the 10 built-in floors.
    pub dirs: Vec<PathBuf>,
    /// Numbers of people (repeatable).
    #[arg(long = "people", default_values_t = [1usize, 5, 20])]
    pub people: Vec<usize>,
    /// Numbers of robots (repeatable).
    #[arg(long = "robots", default_values_t = [1usize, 3, 10])]
    pub robots: Vec<usize>,
    /// The people's behaviour (`from,to,count`); default: the built-in `config/behaviour.csv`.
    #[arg(long)]
    pub behaviour: Option<PathBuf>,
    /// Length of each day, hours.
    #[arg(long, default_value_t = 1.0)]
    pub hours: f64,
    /// Robot speed, m/s.
    #[arg(long, default_value_t = 1.0)]
    pub robot_speed: f64,
    /// Each person's mean walking speed is drawn uniformly from `MIN,MAX` m/s (one value:
    /// everyone walks at it).
    #[arg(long, value_name = "MIN,MAX", default_value = "0.8,1.4", value_parser = speed_range)]
    pub walking_speed: (f64, f64),
    /// Seconds between belief and placement rounds (the service's `belief_interval_s`).
    #[arg(long, default_value_t = 1.0)]
    pub round_s: f64,
    /// Probability that a detection is false (the person reported on a random free cell).
    #[arg(long, default_value_t = 0.0)]
    pub false_rate: f64,
    /// Serving arrivals: a person who arrived with no robot within this many metres of the
    /// region is served first (the service's `serve_arrivals_m`); 0: the paper's placement
    /// on predicted next goals alone.
    #[arg(long, default_value_t = foresight::engine::EngineSettings::SERVE_ARRIVALS_M)]
    pub serve_arrivals_m: f64,
    /// Distance from a placement candidate to a goal region: `euclidean` (the paper's
    /// Eq. 9, default) or `geodesic` (along free space, the distance a robot drives).
    #[arg(long, value_enum, default_value_t = MetricArg::Euclidean)]
    pub placement_metric: MetricArg,
    /// Add the demo building to the built-in floors.
    #[arg(long)]
    pub demo_building: bool,
    /// The engine's prior: `region` (Eq. 1 given the last interaction's region, the
    /// service's default) or `object` (given the class of the object used; `prior` in
    /// foresight.toml).
    #[arg(long, value_enum, default_value_t = PriorArg::Region)]
    pub prior: PriorArg,
    /// Only these policies (repeatable; default: all eight).
    #[arg(long = "policy", value_enum)]
    pub policies: Vec<PolicyArg>,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// A goal filter parameter of the `filter` policy, as in `[filter]` of `foresight.toml`
    /// (e.g. what `eval DIR --sweep-filter` chose for the building); repeatable.
    #[arg(long = "filter", value_name = "KEY=VALUE")]
    pub filter: Vec<String>,
    /// Write the results as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write `day_latency.svg` (mean latency against robots, per policy) into this directory.
    #[arg(long)]
    pub plots: Option<PathBuf>,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum PriorArg {
    Region,
    Object,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum MetricArg {
    Euclidean,
    Geodesic,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum PolicyArg {
    Static,
    Reactive,
    Independent,
    Paper,
    Filter,
    Oracle,
    Latency,
    Clairvoyant,
}

impl From<PolicyArg> for Policy {
    fn from(p: PolicyArg) -> Policy {
        match p {
            PolicyArg::Static => Policy::Static,
            PolicyArg::Reactive => Policy::Reactive,
            PolicyArg::Independent => Policy::Independent,
            PolicyArg::Paper => Policy::Paper,
            PolicyArg::Filter => Policy::Filter,
            PolicyArg::Oracle => Policy::Oracle,
            PolicyArg::Latency => Policy::Latency,
            PolicyArg::Clairvoyant => Policy::Clairvoyant,
        }
    }
}

/// The building day's policies for `--policy` (default: all four): `reactive` and
/// `latency`, each with and without robots riding the lifts.
fn building_policies(asked: &[PolicyArg]) -> anyhow::Result<Vec<BuildingPolicy>> {
    if asked.is_empty() {
        return Ok(BuildingPolicy::ALL.to_vec());
    }
    let mut out = Vec::new();
    for p in asked {
        match p {
            PolicyArg::Reactive => out.extend([BuildingPolicy::Reactive, BuildingPolicy::ReactiveLifts]),
            PolicyArg::Latency => out.extend([BuildingPolicy::Latency, BuildingPolicy::LatencyLifts]),
            other => anyhow::bail!(
                "--policy {}: on a whole building, `day` runs `reactive` and `latency` (each with and without lift riders)",
                Policy::from(*other).name()
            ),
        }
    }
    Ok(out)
}

fn behaviour(file: Option<&PathBuf>) -> anyhow::Result<Behaviour> {
    let Some(path) = file else { return Ok(default_behaviour()) };
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    Ok(Behaviour::new(&parse_counts(path, &text)?))
}

/// The scenarios, loaded one at a time as the run needs them.
/// A scenario's name and how to load it (loaded one at a time, as the run reaches it).
type ScenarioLoader = (String, Box<dyn Fn() -> anyhow::Result<Scenario>>);

fn scenarios(args: &Args) -> Vec<ScenarioLoader> {
    let mut options = LoadOptions::default();
    options.settings.placement_metric = match args.placement_metric {
        MetricArg::Euclidean => PlacementMetric::Euclidean,
        MetricArg::Geodesic => PlacementMetric::Geodesic,
    };
    if !args.dirs.is_empty() {
        return args
            .dirs
            .iter()
            .map(|dir| {
                let name =
                    dir.file_name().map_or_else(|| dir.display().to_string(), |n| n.to_string_lossy().into_owned());
                let (dir, options) = (dir.clone(), options.clone());
                let load: Box<dyn Fn() -> anyhow::Result<Scenario>> =
                    Box::new(move || Ok(load_scenario(&dir, &options)?.scenario));
                (name, load)
            })
            .collect();
    }
    let mut out: Vec<ScenarioLoader> = builtin_floors()
        .into_iter()
        .map(|(name, kind, seed)| {
            let (n, options) = (name.clone(), options.clone());
            let load: Box<dyn Fn() -> anyhow::Result<Scenario>> =
                Box::new(move || Ok(load_generated(&n, &generate_floor(kind, seed), &options)?.scenario));
            (name, load)
        })
        .collect();
    if args.demo_building {
        out.push((
            "demo_building".into(),
            Box::new(|| foresight::demo::demo::demo_scenario().context("the built-in demo building")),
        ));
    }
    out
}

/// `MIN,MAX` or one speed, m/s (the range itself is checked with the other settings).
fn speed_range(s: &str) -> Result<(f64, f64), String> {
    let number = |v: &str| v.trim().parse::<f64>().map_err(|e| format!("{v:?}: {e}"));
    match s.split_once(',') {
        Some((lo, hi)) => Ok((number(lo)?, number(hi)?)),
        None => number(s).map(|v| (v, v)),
    }
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let started = Instant::now();
    let behaviour = behaviour(args.behaviour.as_ref())?;
    let policies: Vec<Policy> =
        if args.policies.is_empty() { Policy::ALL.to_vec() } else { args.policies.iter().map(|&p| p.into()).collect() };
    let base = DaySettings {
        duration_s: args.hours * 3600.0,
        robot_speed_mps: args.robot_speed,
        walking_speed_mps: args.walking_speed,
        round_s: args.round_s,
        false_rate: args.false_rate,
        serve_arrivals_m: (args.serve_arrivals_m > 0.0).then_some(args.serve_arrivals_m),
        filter: super::common::filter_params(&args.filter)?,
        prior_given_object: args.prior == PriorArg::Object,
        seed: args.seed,
        ..DaySettings::default()
    };
    let configs: Vec<DaySettings> = args
        .people
        .iter()
        .flat_map(|&n| args.robots.iter().map(move |&m| (n, m)))
        .map(|(people, robots)| DaySettings { people, robots, ..base.clone() })
        .collect();
    base.validate().context("day settings")?;
    // Whole buildings: the building day, robots on their levels or riding the lifts.
    let buildings: Vec<PathBuf> = args.dirs.iter().filter_map(|d| super::building::whole_building(d)).collect();
    if !buildings.is_empty() {
        anyhow::ensure!(
            buildings.len() == args.dirs.len(),
            "give either whole buildings or scenario directories (DIR@LEVEL for one level)"
        );
        let one_level_only = [
            ("--false-rate", args.false_rate != 0.0),
            ("--plots", args.plots.is_some()),
            ("--placement-metric", !matches!(args.placement_metric, MetricArg::Euclidean)),
            ("--demo-building", args.demo_building),
        ];
        if let Some((flag, _)) = one_level_only.iter().find(|(_, given)| *given) {
            anyhow::bail!("{flag}: the day on a whole building does not take it (one-level days only)");
        }
        let json = super::day_building::run(&buildings, &behaviour, &configs, &building_policies(&args.policies)?)?;
        println!("run time: {:.1} s", started.elapsed().as_secs_f64());
        if let Some(file) = &args.json {
            let text = serde_json::to_string_pretty(&json)?;
            std::fs::write(file, text + "\n").with_context(|| format!("cannot write {}", file.display()))?;
        }
        return Ok(());
    }
    let scenarios = scenarios(&args);
    let count = scenarios.len();
    let bar = ProgressBar::new((count * configs.len() * policies.len()) as u64).with_style(
        ProgressStyle::with_template("{spinner} simulating [{bar:30}] {pos}/{len} days ({elapsed}, {msg})")
            .expect("valid template")
            .progress_chars("=> "),
    );
    let loaded = scenarios.into_iter().map(|(name, load)| {
        let scenario = load();
        (name, scenario)
    });
    let report = evaluate(loaded, &behaviour, &configs, &policies, &|name| {
        bar.set_message(name.to_owned());
        bar.inc(1);
    })
    .map_err(|e| anyhow::anyhow!("{e:#}"))?;
    bar.finish_and_clear();
    let (runs, pooled) = (&report.runs, &report.pooled);
    print!("{}", table(runs));
    println!("\nall scenarios pooled ({count} at {} m/s, {} h per day):", args.robot_speed, args.hours);
    print!("{}", table(pooled));
    if policies.len() == Policy::ALL.len() {
        println!("\ntargets:");
        for r in pooled {
            for (what, holds) in targets(r) {
                println!("  N={:<3} M={:<3} {} {what}", r.people, r.robots, if holds { "holds " } else { "misses" });
            }
        }
    }
    println!("run time: {:.1} s", started.elapsed().as_secs_f64());
    if let Some(file) = &args.json {
        let text = serde_json::to_string_pretty(&report)?;
        std::fs::write(file, text + "\n").with_context(|| format!("cannot write {}", file.display()))?;
    }
    if let Some(dir) = &args.plots {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        let path = dir.join("day_latency.svg");
        std::fs::write(&path, latency_plot(&report.pooled))
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(())
}
