//! Arguments shared by the commands that read a scenario, and their parsing.

use anyhow::{bail, Context};
use foresight::core::filter::FilterParams;
use foresight::core::geometry::Pose;
use foresight::core::regions::MergeMetric;
use foresight::core::regions::RegionId;
use foresight::core::scenario::{FieldBuild, PlacementMetric, Scenario};
use foresight::files::{load_scenario, LoadOptions, Loaded};
use std::path::PathBuf;

#[derive(clap::Args, Debug, Clone)]
pub struct ScenarioArgs {
    /// Scenario directory: map.yaml (+ image), objects.yaml, optionally interaction_model.csv;
    /// `demo` is the built-in demo building; an Open-RMF `.building.yaml` (or a directory
    /// holding one) with `@LEVEL` for one of its levels (`regions` also takes the whole).
    pub dir: PathBuf,
    /// Interaction model counts (from,to,count); default: the scenario's own, else the built-in one.
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Add-α smoothing of the model counts.
    #[arg(long, default_value_t = 1.0)]
    pub alpha: f64,
    /// Measure the 2.0 m region-merge distance through free space, so that objects on two
    /// sides of a wall never form one region (off by default, as in the paper).
    #[arg(long)]
    pub geodesic_regions: bool,
    /// Measure placement distances through free space instead of in a straight line.
    #[arg(long)]
    pub geodesic_placement: bool,
}

impl ScenarioArgs {
    /// Loads the scenario; its distance fields are built when a command first needs them
    /// (`regions` never does; a belief builds them all, on all cores).
    pub fn load(&self) -> anyhow::Result<Loaded> {
        Ok(load_scenario(&self.dir, &self.options())?)
    }

    /// How [`Self::load`] loads (also a whole building's levels).
    pub fn options(&self) -> LoadOptions {
        let mut options = LoadOptions { model: self.model.clone(), alpha: self.alpha, ..LoadOptions::default() };
        options.settings.fields = FieldBuild::OnFirstUse;
        if self.geodesic_regions {
            options.settings.regions.metric = MergeMetric::Geodesic;
        }
        if self.geodesic_placement {
            options.settings.placement_metric = PlacementMetric::Geodesic;
        }
        options
    }
}

/// Parses `X,Y,THETA` and checks that the position is on the map.
pub fn parse_pose(text: &str, scenario: &Scenario) -> anyhow::Result<Pose> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        bail!("--pose `{text}`: expected three numbers X,Y,THETA");
    }
    let nums: Vec<f64> = parts
        .iter()
        .map(|p| p.parse::<f64>().with_context(|| format!("--pose `{text}`: `{p}` is not a number")))
        .collect::<Result<_, _>>()?;
    let pose = Pose::new(nums[0], nums[1], nums[2]);
    if !pose.is_finite() {
        bail!("--pose `{text}`: numbers must be finite");
    }
    if !scenario.grid.contains(pose.position()) {
        let (lo, hi) = scenario.grid.bounds();
        bail!(
            "--pose `{text}`: ({}, {}) is outside the map [{:.2}, {:.2}]×[{:.2}, {:.2}]",
            pose.x,
            pose.y,
            lo.x,
            hi.x,
            lo.y,
            hi.y
        );
    }
    Ok(pose)
}

/// Resolves `--last-object ID` to its region.
pub fn last_region(object: Option<&str>, scenario: &Scenario) -> anyhow::Result<Option<RegionId>> {
    match object {
        None => Ok(None),
        Some(id) => match scenario.region_of_object(id) {
            Some(r) => Ok(Some(r)),
            None => bail!("--last-object `{id}`: no such object in objects.yaml"),
        },
    }
}

/// The goal filter's parameters from `--filter KEY=VALUE` options, read as the `[filter]`
/// table of the configuration is.
pub fn filter_params(pairs: &[String]) -> anyhow::Result<FilterParams> {
    let mut table = toml::Table::new();
    for pair in pairs {
        let Some((key, value)) = pair.split_once('=') else {
            anyhow::bail!("--filter {pair}: expected KEY=VALUE, e.g. outlier_weight=0.01");
        };
        // Each pair on its own, so that a malformed one is the one the message names.
        let one: toml::Table = toml::from_str(&format!("{} = {}", key.trim(), value.trim()))
            .map_err(|e| anyhow::anyhow!("--filter {pair}: {}", e.message()))?;
        table.extend(one);
    }
    let params: FilterParams = toml::Value::Table(table)
        .try_into()
        .map_err(|e: toml::de::Error| anyhow::anyhow!("--filter: {}", e.message()))?;
    params.validate().map_err(|e| anyhow::anyhow!("--filter {e}"))?;
    Ok(params)
}

/// The file of a site's own training walks, in the format of `trajectories.csv`.
pub const TRAIN_TRAJECTORIES: &str = "train_trajectories.csv";

/// A site's own training walks (`DIR/train_trajectories.csv`), when it has them, with the
/// scenario's interaction model replaced by the one learned from them (the configured counts
/// at weight [`foresight::eval::learn::DEFAULT_WEIGHT`] as its prior), and a line saying what
/// trained on them. `None` without the file.
pub fn site_training(
    dir: &std::path::Path,
    loaded: &mut Loaded,
    alpha: f64,
) -> anyhow::Result<Option<(Vec<foresight::core::trajectory::Trajectory>, String)>> {
    use foresight::eval::learn::{site_model, DEFAULT_WEIGHT};
    let path = dir.join(TRAIN_TRAJECTORIES);
    if !path.exists() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(&path).with_context(|| format!("cannot read {}", path.display()))?;
    let walks = foresight::files::trajectories::parse_trajectories(&path, &text, &loaded.scenario)?;
    let model = site_model(&loaded.scenario, loaded.counts.clone(), DEFAULT_WEIGHT, alpha, &walks)?;
    loaded.scenario.set_model(model);
    let note = format!(
        "{} walks of {TRAIN_TRAJECTORIES} train the interaction model of every row (the configured counts at weight \
         {DEFAULT_WEIGHT} as its Dirichlet prior), trajectory-hmm and the -fitted rows",
        walks.len()
    );
    Ok(Some((walks, note)))
}
