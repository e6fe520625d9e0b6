//! Recording from the node (`foresight run --record`, `foresight demo --record`): the
//! recorder as the node's input tap and adapter, and the header a recording carries so
//! that `foresight replay` needs nothing else; and the walks of a recording, for
//! `eval --from` and `model fit --from`.

use anyhow::Context;
use foresight::files::scenario::ScenarioFiles as Files;
use foresight::files::scenario::DEFAULT_MODEL_CSV;
use foresight::files::{LoadOptions, Loaded};
use foresight::node::Config;
use foresight::record::{reconstruct, Walks};
use foresight::record::{Recorder, RecorderOptions, Recording, RecordingHeader};
use foresight::recorder_tap::recorded_files;
use std::path::{Path, PathBuf};

pub use foresight::recorder_tap::recorder_hooks as hooks;

/// What a recording of `foresight run` with `config` carries.
pub fn header_for_config(config: &Config) -> anyhow::Result<RecordingHeader> {
    let text = std::fs::read_to_string(&config.path).with_context(|| format!("{}", config.path.display()))?;
    if config.whole_building {
        return header_for_building(config, text);
    }
    let mut files = Files::read_dir_or_builtin(&config.scenario_dir)?;
    let model = std::fs::read_to_string(&config.model_file)
        .with_context(|| format!("{} (the configured model)", config.model_file.display()))?;
    // The site's level (the building level's, else `[scenario] level`), which replay
    // admits the recorded inputs on.
    files.level = config.site_level(files.level.as_deref())?.name().map(str::to_owned);
    Ok(RecordingHeader {
        site: config.site.clone(),
        source: "foresight run".into(),
        config_toml: text,
        scenario: recorded_files(files, model),
        building: None,
    })
}

/// [`header_for_config`] of a whole building (`[scenario] levels = "all"`): every level's
/// files as the node loads them, the model it uses (the configured file, else the
/// building's, else the built-in one), and the levels' layout and portals.
fn header_for_building(config: &Config, config_toml: String) -> anyhow::Result<RecordingHeader> {
    let source = config.scenario_source();
    let file = foresight::files::building::building_file(&source)
        .with_context(|| format!("{}: no building to record", source.display()))?;
    let model = config.load_options().model;
    Ok(foresight::recorder_tap::whole_building_header(&config.site, config_toml, &file, model.as_deref())?)
}

/// What a recording of `foresight demo` carries: the demo's scenario with its own model
/// or the built-in one, and the default configuration (which is what the demo runs).
pub fn header_for_demo(files: Files) -> RecordingHeader {
    let model = files.model.as_ref().map_or_else(|| DEFAULT_MODEL_CSV.to_string(), |(_, t)| t.clone());
    RecordingHeader {
        site: "demo".into(),
        source: "foresight demo".into(),
        config_toml: "# foresight demo: the default configuration\nsite = \"demo\"\n".into(),
        scenario: recorded_files(files, model),
        building: None,
    }
}

/// The recorded scenario, built with `options` (its model is the recorded one unless
/// `options.model` names another).
pub fn scenario_of(
    header: &RecordingHeader,
    options: &LoadOptions,
) -> anyhow::Result<foresight::core::scenario::Scenario> {
    Ok(loaded_of(header, options)?.scenario)
}

/// [`scenario_of`] with the model's counts as read (what a fit learns the site's model from).
pub fn loaded_of(header: &RecordingHeader, options: &LoadOptions) -> anyhow::Result<Loaded> {
    if header.building.is_some() {
        // `foresight replay` takes the whole building (recorded_whole_building).
        anyhow::bail!(
            "a recording of a whole building (`[scenario] levels = \"all\"`): the walks and the pictures of a \
             recording are of one level (record a level, DIR@LEVEL, for them); `foresight replay` replays it"
        );
    }
    foresight::recorder_tap::recorded_building(header, options).context("the recorded scenario")
}

/// The walks of the recordings `files` (one recording's rotated files in order, or several
/// of one site) on their recorded building and model (built with `options`, whose `model`
/// is ignored), placed with the recorded configuration's `[tracker]`; and the lines that
/// say how many walks there are and what was left out, and why (nothing is left out silently).
pub fn walks_from(files: &[PathBuf], options: &LoadOptions) -> anyhow::Result<(Loaded, Walks, Vec<String>)> {
    let recordings = files.iter().map(|f| Recording::open(f)).collect::<Result<Vec<_>, _>>()?;
    let first = &recordings[0];
    for r in &recordings[1..] {
        if r.header.site != first.header.site {
            anyhow::bail!(
                "{}: site `{}`, but {} is of site `{}`",
                r.path.display(),
                r.header.site,
                first.path.display(),
                first.header.site
            );
        }
    }
    let mut lines: Vec<String> = recordings
        .iter()
        .filter_map(|r| {
            let d = r.dropped.filter(|&d| d > 0)?;
            Some(format!("warning: {}: the recorder dropped {d} events; walks may miss poses", r.path.display()))
        })
        .collect();
    let config = Config::from_toml_without_transports(
        &first.header.config_toml,
        &first.path.with_file_name("<recorded foresight.toml>"),
    )?;
    let options = LoadOptions { model: None, ..options.clone() };
    let loaded = loaded_of(&first.header, &options)?;
    let level = config.site_level(loaded.level.as_deref())?.with_senders(&config.node.sender_levels);
    let walks = reconstruct(&recordings, &loaded.scenario, &level, config.node.tracker.clone())?;
    let names: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
    lines.push(format!(
        "walks from {}: {} walks ({} poses) of {} people, from {} detections and {} interactions; left out: {}",
        names.join(", "),
        walks.walks.len(),
        walks.poses(),
        walks.people,
        walks.detections,
        walks.interactions,
        walks.skipped
    ));
    Ok((loaded, walks, lines))
}

/// Starts recording to `path` (rotating after `rotate_bytes`).
pub fn start(path: &Path, rotate_bytes: Option<u64>, header: RecordingHeader) -> anyhow::Result<Recorder> {
    let options = RecorderOptions { rotate_bytes, ..RecorderOptions::new(path) };
    Ok(Recorder::start(options, header)?)
}

/// Closes the recording and says what it holds.
pub fn finish(recorder: Recorder) -> anyhow::Result<()> {
    let summary = recorder.finish()?;
    let files: Vec<String> = summary.files.iter().map(|f| f.display().to_string()).collect();
    println!("recorded {} messages to {} ({} dropped)", summary.messages, files.join(", "), summary.dropped);
    Ok(())
}

/// `eval --from TEST --train-from TRAIN`: the walks of the recordings `train`, which must
/// be of the building `loaded` was recorded in (`test` names it in the error), train the
/// interaction model of `loaded` as a directory's `train_trajectories.csv` does
/// ([`super::common::site_training`]); returns them and the line that says so.
pub fn training_from(
    train: &[PathBuf],
    test: &Path,
    loaded: &mut Loaded,
    options: &LoadOptions,
) -> anyhow::Result<(Vec<foresight::core::trajectory::Trajectory>, String)> {
    use foresight::eval::learn::{site_model, DEFAULT_WEIGHT};
    let (trained_on, walks, summary) = walks_from(train, options)?;
    for line in summary {
        println!("{line}");
    }
    let same = |a: &foresight::core::scenario::Scenario, b: &foresight::core::scenario::Scenario| {
        a.objects == b.objects
            && (a.grid.width(), a.grid.height(), a.grid.resolution(), a.grid.origin())
                == (b.grid.width(), b.grid.height(), b.grid.resolution(), b.grid.origin())
    };
    if !same(&trained_on.scenario, &loaded.scenario) {
        anyhow::bail!(
            "{}: recorded in another building (map or objects) than {}: walks train only the building they were walked in",
            train[0].display(),
            test.display()
        );
    }
    let walks = walks.trajectories();
    let model = site_model(&loaded.scenario, loaded.counts.clone(), DEFAULT_WEIGHT, options.alpha, &walks)?;
    loaded.scenario.set_model(model);
    let note = format!(
        "{} walks of {} train the interaction model of every row (the recorded counts at weight {DEFAULT_WEIGHT} as its \
         Dirichlet prior), trajectory-hmm and the -fitted rows",
        walks.len(),
        train[0].display()
    );
    Ok((walks, note))
}
