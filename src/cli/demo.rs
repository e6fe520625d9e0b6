//! `foresight demo [--seconds N] [--record FILE.mcap] [--foxglove HOST:PORT | --no-foxglove]
//! [--listen ENDPOINT]`: the predictor, synthetic people and two robots in one process over
//! real Zenoh sessions on loopback (the node on `--listen`, for other processes to join);
//! prints a live view, and serves one to Foxglove; exits after N s or Ctrl-C.

use anyhow::Context;
use foresight::demo::demo::{demo_scenario, run_demo_with, DemoHooks, DemoOptions};
use foresight::demo::synthetic::SyntheticSettings;
use foresight::files::scenario::ScenarioFiles;
use foresight::files::{load_scenario, LoadOptions};
use foresight::node::DEFAULT_FOXGLOVE_LISTEN;
use foresight::wire::SiteLevels;
use std::io::Write;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Stop after this many seconds.
    #[arg(long, default_value_t = 30.0)]
    pub seconds: f64,
    /// Number of synthetic people.
    #[arg(long, default_value_t = 2)]
    pub people: usize,
    /// Seed of the synthetic people's choices.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Use this scenario directory instead of the built-in demo building.
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Record every input and output of the predictor to this MCAP file (`foresight replay` reads it).
    #[arg(long)]
    pub record: Option<PathBuf>,
    /// Serve the live view to Foxglove on HOST:PORT (default 127.0.0.1:8765; when that
    /// default is taken, the demo runs without it).
    #[arg(long, value_name = "HOST:PORT", conflicts_with = "no_foxglove")]
    pub foxglove: Option<String>,
    /// No Foxglove live view.
    #[arg(long)]
    pub no_foxglove: bool,
    /// The Zenoh endpoint the demo's node listens on, for other processes to connect to
    /// (loopback only, e.g. tcp/127.0.0.1:7447; default: a free loopback port).
    #[arg(long, value_name = "ENDPOINT")]
    pub listen: Option<String>,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    if !(args.seconds.is_finite() && args.seconds > 0.0) {
        anyhow::bail!("--seconds {}: must be a positive number", args.seconds);
    }
    let (scenario, level) = match &args.scenario {
        Some(dir) => {
            let loaded = load_scenario(dir, &LoadOptions::default())?;
            (loaded.scenario, SiteLevels::of(loaded.level.as_deref()))
        }
        None => (demo_scenario().context("the built-in demo building")?, SiteLevels::unnamed()),
    };
    let recorder = match &args.record {
        Some(file) => {
            let files = match &args.scenario {
                Some(dir) => ScenarioFiles::read_dir_or_builtin(dir)?,
                None => ScenarioFiles::builtin_demo(),
            };
            Some(super::recording::start(file, None, super::recording::header_for_demo(files))?)
        }
        None => None,
    };
    let scenario = Arc::new(scenario);
    let view = match (&args.foxglove, args.no_foxglove) {
        (_, true) => None,
        (Some(listen), false) => Some(super::live::start(listen, scenario.clone())?),
        (None, false) => match super::live::start(DEFAULT_FOXGLOVE_LISTEN, scenario.clone()) {
            Ok(view) => Some(view),
            Err(e) => {
                tracing::warn!("no foxglove live view: {e:#}");
                None
            }
        },
    };
    let mut hooks = DemoHooks::default();
    if let Some(recorder) = &recorder {
        let (tap, adapter) = super::recording::hooks(recorder);
        hooks.input_taps.push(tap);
        hooks.adapters.push(adapter);
    }
    if let Some(view) = &view {
        let (tap, adapter) = super::live::hooks(view, None);
        hooks.input_taps.push(tap);
        hooks.adapters.push(adapter);
    }
    let counters = view.as_ref().map(|v| v.handle());
    println!(
        "foresight demo: {} objects in {} activity regions, {} people, 2 robots, {} s (Ctrl-C to stop)",
        scenario.objects.len(),
        scenario.regions.len(),
        args.people,
        args.seconds
    );
    let options = DemoOptions {
        people: SyntheticSettings { people: args.people, seed: args.seed, ..SyntheticSettings::default() },
        listen: args.listen.clone(),
        level,
        ..DemoOptions::default()
    };
    let runtime = tokio::runtime::Builder::new_multi_thread().enable_all().build()?;
    let seconds = Duration::from_secs_f64(args.seconds);
    let stats = runtime.block_on(async move {
        let shutdown = async move {
            tokio::select! {
                _ = tokio::time::sleep(seconds) => {}
                _ = super::run::shutdown_signal() => {}
            }
        };
        run_demo_with(scenario, options, hooks, shutdown, |view| {
            if let (Some(c), Ok(json)) = (&counters, serde_json::to_string(&view.stats)) {
                c.counters(json, foresight::node::now());
            }
            let mut out = std::io::stdout().lock();
            let _ = write!(out, "{view}");
            let _ = out.flush();
        })
        .await
    })?;
    println!(
        "done: {} beliefs, {} placements; dropped: {} unplaceable, {} stale, {} undecodable",
        stats.beliefs_published,
        stats.placements_published,
        stats.tracker.unplaceable,
        stats.tracker.stale,
        stats.detections.rejected()
            + stats.ranges.rejected()
            + stats.interactions.rejected()
            + stats.robot_states.rejected()
    );
    if let Some(recorder) = recorder {
        super::recording::finish(recorder)?;
    }
    if let Some(view) = view {
        super::live::finish(view);
    }
    Ok(())
}
