//! `foresight replay FILE.mcap... [--config FILE] [--out OUT.mcap] [--speed N | --as-fast-as-possible]
//! [--foxglove HOST:PORT]`: a recording's inputs through the engine again, offline, in the
//! recording's time; the beliefs and placements it computes are compared with the recorded
//! ones and, with `--out`, written as a recording of their own; with `--foxglove`, shown
//! live (robot states and presence as recorded, the recomputed outputs, and after each
//! round the counters on `/foresight/stats`).
//!
//! The settings are the recording's own (its configuration, building and model);
//! `--config` replaces the configuration and the model (its `[model] file`) and keeps the
//! recorded building: "what would this other method have done".

use super::recording::loaded_of;
use anyhow::{bail, Context};
use foresight::core::building::Building;
use foresight::engine::Engine;
use foresight::files::LoadOptions;
use foresight::node::Config;
use foresight::record::{
    replay, Event, InputKind, McapSink, Pacing, Recording, RecordingHeader, ReplayRound, ReplayStats,
};
use foresight::wire::SiteLevels;
use std::path::{Path, PathBuf};
use std::sync::Arc;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The recording; the files of a rotated recording, in order.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Replay with this configuration (predictor, model, node settings) instead of the recorded one.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Write the inputs, rounds and recomputed outputs to this MCAP file.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Replay at N times the recorded pace (default: as fast as possible).
    #[arg(long, conflicts_with = "as_fast_as_possible")]
    pub speed: Option<f64>,
    /// Replay as fast as possible (the default).
    #[arg(long)]
    pub as_fast_as_possible: bool,
    /// Serve the replayed outputs to Foxglove on HOST:PORT (with `--speed 1`, at the recorded pace).
    #[arg(long, value_name = "HOST:PORT")]
    pub foxglove: Option<String>,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let pacing = match args.speed {
        Some(s) if !(s.is_finite() && s > 0.0) => bail!("--speed {s}: must be a positive number"),
        Some(s) => Pacing::Speed(s),
        None => Pacing::AsFastAsPossible,
    };
    let recordings = open_recordings(&args.files)?;
    let first = &recordings[0];
    let (config, config_text) = replay_config(args.config.as_deref(), first)?;
    let mut options = config.load_options();
    if args.config.is_none() {
        // The recorded model, not whatever the recorded configuration's path names today.
        options.model = None;
    }
    let site = recorded_site(&first.header, &config, &options)?;
    // The recorded site's levels, which the node admitted the inputs on.
    let level = SiteLevels::of_building(&site).with_senders(&config.node.sender_levels);
    let view = match &args.foxglove {
        Some(listen) => Some(super::live::start_on(listen, &site, config.foxglove_level.as_deref())?),
        None => None,
    };
    let mut engine = Engine::on_building(Arc::new(site), config.node.engine());
    let events: Vec<Event> = recordings.iter().flat_map(|r| r.events.iter().cloned()).collect();
    let compare = recordings.iter().all(|r| r.has_outputs);
    let mut rounds: Vec<ReplayRound> = Vec::new();
    let handle = view.as_ref().map(|v| v.handle());
    // The robots' states and presence go to the view in file order, up to each round.
    let mut shown = 0;
    let stats = replay(&events, &mut engine, &level, pacing, compare, |r, so_far, engine| {
        if let Some(view) = &handle {
            while let Some(e) = events.get(shown).filter(|e| !matches!(e, Event::Round { now, .. } if *now > r.now)) {
                match e {
                    Event::Input { kind: InputKind::RobotState, payload, received, .. } => {
                        view.robot_state(payload, *received)
                    }
                    Event::RobotAlive { robot_id, alive, at } => view.robot_alive(robot_id, *alive, *at),
                    _ => {}
                }
                shown += 1;
            }
            view.round(r.now, &r.beliefs, &r.placements);
            view.counters(counters(so_far, engine).to_string(), r.now);
        }
        rounds.push(r.clone());
    });
    if let Some(view) = view {
        super::live::finish(view);
    }
    print_summary(&stats, compare);
    if let Some(out) = &args.out {
        let header =
            RecordingHeader { source: "foresight replay".into(), config_toml: config_text, ..first.header.clone() };
        if args.config.is_some() {
            tracing::info!("the written recording carries the recorded building and model of {}", first.path.display());
        }
        write(out, &header, &events, &rounds)?;
        println!("wrote {}", out.display());
    }
    Ok(())
}

/// The site a recording was made on, as the node served it: a whole building (its levels
/// and portals as recorded), or its one level named as the node named it (the building
/// level's name, else `[scenario] level`).
fn recorded_site(header: &RecordingHeader, config: &Config, options: &LoadOptions) -> anyhow::Result<Building> {
    if let Some(building) = foresight::recorder_tap::recorded_whole_building(header, options) {
        return building.context("the recorded building");
    }
    let loaded = loaded_of(header, options)?;
    let level = config.site_level(loaded.level.as_deref())?;
    Ok(Building::single_named(Arc::new(loaded.scenario), level.name().unwrap_or("")))
}

/// Opens the recordings to replay in order; they must be of one site. A recording whose
/// recorder dropped events is replayed with a warning (its replay will differ).
fn open_recordings(files: &[PathBuf]) -> anyhow::Result<Vec<Recording>> {
    let mut recordings = Vec::new();
    for f in files {
        recordings.push(Recording::open(f)?);
    }
    let first = &recordings[0];
    for r in &recordings[1..] {
        if r.header.site != first.header.site {
            bail!(
                "{}: site `{}`, but {} is of site `{}`",
                r.path.display(),
                r.header.site,
                first.path.display(),
                first.header.site
            );
        }
    }
    for r in &recordings {
        if let Some(d) = r.dropped.filter(|&d| d > 0) {
            tracing::warn!(file = %r.path.display(), dropped = d, "the recorder dropped events: this replay will differ");
        }
    }
    Ok(recordings)
}

/// The configuration to replay with and its text: `--config`'s file, else the recorded one.
fn replay_config(path: Option<&Path>, first: &Recording) -> anyhow::Result<(Config, String)> {
    Ok(match path {
        Some(path) => {
            let text = std::fs::read_to_string(path).with_context(|| format!("{}", path.display()))?;
            (Config::from_toml_without_transports(&text, path)?, text)
        }
        None => {
            let text = first.header.config_toml.clone();
            (
                Config::from_toml_without_transports(&text, &first.path.with_file_name("<recorded foresight.toml>"))?,
                text,
            )
        }
    })
}

/// What the replay gave, and how many rounds equal the recording's.
fn print_summary(stats: &ReplayStats, compare: bool) {
    println!(
        "replayed {} inputs ({} rejected, {} on other levels), {} robot events, {} rounds: {} beliefs, {} placements",
        stats.inputs,
        stats.rejected,
        stats.other_level,
        stats.robot_events,
        stats.rounds,
        stats.beliefs,
        stats.placements
    );
    println!(
        "{:.1} s of recording in {:.3} s: {:.0}× real time",
        stats.recorded_span_s,
        stats.wall_s,
        stats.speed_up()
    );
    if compare {
        println!(
            "rounds with outputs identical to the recording: {} of {}; placements with the same target: {} of {}",
            stats.rounds_identical, stats.rounds_compared, stats.placements_same_target, stats.placements_compared
        );
    } else {
        println!("the recording holds no outputs to compare with");
    }
}

/// The counters a replay shows on `/foresight/stats` after each round: the replayed
/// engine's (named as the node names them), what the replay gave out so far under the
/// node's `beliefs_published` and `placements_published`, and the replay's own counts.
fn counters(so_far: &ReplayStats, engine: &Engine) -> serde_json::Value {
    let mut c = serde_json::to_value(engine.counters()).unwrap_or_else(|_| serde_json::json!({}));
    c["beliefs_published"] = so_far.beliefs.into();
    c["placements_published"] = so_far.placements.into();
    c["replay"] = serde_json::json!({
        "inputs": so_far.inputs,
        "rejected": so_far.rejected,
        "other_level": so_far.other_level,
        "robot_events": so_far.robot_events,
        "rounds": so_far.rounds,
        "rounds_identical": so_far.rounds_identical,
        "rounds_compared": so_far.rounds_compared,
    });
    c
}

/// The inputs and rounds of `events` with `rounds`' outputs in place of the recorded ones.
fn write(out: &Path, header: &RecordingHeader, events: &[Event], rounds: &[ReplayRound]) -> anyhow::Result<()> {
    let mut sink = McapSink::create(out, header, 256 * 1024)?;
    let mut computed = rounds.iter();
    for e in events {
        match e {
            Event::Input { key, kind, payload, received } => sink.input(key, kind.schema(), payload, *received)?,
            Event::RobotAlive { robot_id, alive, at } => sink.robot_alive(robot_id, *alive, *at)?,
            Event::RobotLease { robot_id, lease_s, at } => sink.robot_lease(robot_id, *lease_s, *at)?,
            Event::Round { now, epoch } => {
                let r = computed.next().context("fewer replayed rounds than recorded")?;
                sink.round(*now, *epoch, &r.beliefs, &r.placements)?;
            }
            Event::Belief { .. } | Event::Placement { .. } => {}
        }
    }
    sink.finish(0, None)?;
    Ok(())
}
