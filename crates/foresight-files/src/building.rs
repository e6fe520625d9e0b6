//! A building file as a foresight [`Building`]: an Open-RMF `.building.yaml` (each level
//! rasterised into a scenario, each lift a portal that stops at its cabin on every level it
//! serves) or foresight's own `building.yaml` ([`super::building_yaml`]: levels that are
//! scenario directories, lifts and stairs). Lift costs the file does not give come from
//! [`PortalCosts`].

use super::building_yaml::{BuildingYaml, BUILDING_YAML};
use super::error::LoadError;
use super::rmf_building::{is_rmf_file_name, RmfBuilding};
use super::scenario::{build_scenario, LoadOptions, ScenarioFiles};
use foresight_core::building::{Building, BuildingLevel, Portal, PortalKind, PortalStop, WALKING_SPEED_MPS};
use foresight_core::model::{InteractionModel, TransitionCounts};
use foresight_core::scenario::{FieldBuild, Settings};
use nalgebra::Point2;
use std::path::{Path, PathBuf};

/// The building file of `path`, of either format: the file itself (`*.building.yaml` or
/// `building.yaml`), or the only one in the directory `path` when that holds no `map.yaml`.
pub fn building_file(path: &Path) -> Option<PathBuf> {
    file_named(path, |name| name == BUILDING_YAML || is_rmf_file_name(name))
}

/// `path` itself when it is a file whose name `accept`s, or else the only such file in
/// the directory `path` when that holds no `map.yaml` (a scenario directory's map wins).
pub(crate) fn file_named(path: &Path, accept: impl Fn(&str) -> bool) -> Option<PathBuf> {
    let accepted = |p: &Path| p.file_name().and_then(|n| n.to_str()).is_some_and(&accept);
    if path.is_file() {
        return accepted(path).then(|| path.to_owned());
    }
    let entries = std::fs::read_dir(path).ok()?;
    let found: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| accepted(p)).collect();
    (found.len() == 1 && !path.join("map.yaml").exists()).then(|| found[0].clone())
}

/// Whether `file` (a [`building_file`]) is foresight's own format rather than Open-RMF's.
pub(crate) fn is_own_format(file: &Path) -> bool {
    file.file_name().is_some_and(|n| n == BUILDING_YAML)
}

/// What a lift ride costs, as metres of walking: (wait + seconds per level × levels) ×
/// walking speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PortalCosts {
    /// Mean wait for a lift, seconds.
    pub lift_wait_s: f64,
    /// Ride time per level, seconds (doors included).
    pub lift_s_per_level: f64,
    pub walking_speed_mps: f64,
}

impl Default for PortalCosts {
    /// A 20 s wait, 5 s per level, 1.2 m/s: a ride of one level weighs as 30 m of walking.
    fn default() -> Self {
        PortalCosts { lift_wait_s: 20.0, lift_s_per_level: 5.0, walking_speed_mps: WALKING_SPEED_MPS }
    }
}

/// A building loaded: the predictor's building and the model's counts.
#[derive(Debug)]
pub struct LoadedBuilding {
    pub building: Building,
    pub counts: TransitionCounts,
}

/// A building's parts before they are built: each level's name, elevation and files, and
/// the portals. What a recording of a whole building keeps, and rebuilds with
/// [`assemble_building`] to the same building.
pub struct BuildingSources {
    pub levels: Vec<LevelSource>,
    pub portals: Vec<Portal>,
}

/// One level's name, elevation and scenario files.
pub struct LevelSource {
    pub name: String,
    pub elevation: f64,
    pub files: ScenarioFiles,
}

/// Loads every level of the building file `file` ([`building_file`]) as a scenario (with
/// `options`, as `load_scenario` loads a directory) and joins them by its portals.
pub fn load_building(file: &Path, options: &LoadOptions, costs: PortalCosts) -> Result<LoadedBuilding, LoadError> {
    assemble_building(building_sources(file, costs)?, options, file)
}

/// The parts of the building file `file`: every level's files read (an Open-RMF level
/// rasterised), and the portals with `costs` where the file gives none.
pub fn building_sources(file: &Path, costs: PortalCosts) -> Result<BuildingSources, LoadError> {
    if is_own_format(file) {
        own_sources(file, costs)
    } else {
        rmf_sources(file, costs)
    }
}

/// The building of `sources`, every level built with `options` and one interaction model
/// (the first level's counts: a building has one) over every level's classes; errors
/// name `origin`.
pub fn assemble_building(
    sources: BuildingSources,
    options: &LoadOptions,
    origin: &Path,
) -> Result<LoadedBuilding, LoadError> {
    assemble(sources, options, origin, None)
}

/// [`load_building`] for the predictor of the levels named `owned`, the others served by
/// other predictors ([`Building::partition`]): their scenarios are read (their regions
/// are part of every belief) but build no distance field. An error names `origin` and a
/// level the building lacks.
pub fn load_partition(
    file: &Path,
    options: &LoadOptions,
    costs: PortalCosts,
    owned: &[String],
) -> Result<LoadedBuilding, LoadError> {
    let sources = building_sources(file, costs)?;
    let names: Vec<&str> = sources.levels.iter().map(|l| l.name.as_str()).collect();
    let mut indices = Vec::with_capacity(owned.len());
    for name in owned {
        let i = names.iter().position(|n| n == name).ok_or_else(|| {
            LoadError::invalid(file, format!("no level `{name}` in the building (its levels: {})", names.join(", ")))
        })?;
        indices.push(i);
    }
    assemble(sources, options, file, Some(&indices))
}

fn assemble(
    sources: BuildingSources,
    options: &LoadOptions,
    origin: &Path,
    owned: Option<&[usize]>,
) -> Result<LoadedBuilding, LoadError> {
    let mut levels = Vec::with_capacity(sources.levels.len());
    let mut counts = None;
    for (i, level) in sources.levels.into_iter().enumerate() {
        let lazy;
        let options = match owned {
            Some(owned) if !owned.contains(&i) => {
                let settings = Settings { fields: FieldBuild::OnFirstUse, ..options.settings };
                lazy = LoadOptions { settings, ..options.clone() };
                &lazy
            }
            _ => options,
        };
        let loaded = build_scenario(level.files, options)?;
        counts.get_or_insert(loaded.counts);
        let scenario = std::sync::Arc::new(loaded.scenario);
        levels.push(BuildingLevel { name: level.name, elevation: level.elevation, scenario });
    }
    let counts = counts.ok_or_else(|| LoadError::invalid(origin, "a building needs at least one level"))?;
    let classes: Vec<String> = levels.iter().flat_map(|l| l.scenario.objects.iter().map(|o| o.class.clone())).collect();
    let model = InteractionModel::new(&counts, options.alpha, classes.iter().map(String::as_str))
        .map_err(|e| LoadError::invalid(origin, e.to_string()))?;
    let building = match owned {
        None => Building::new(levels, sources.portals, &model),
        Some(owned) => Building::partition(levels, sources.portals, &model, owned),
    }
    .map_err(|e| LoadError::invalid(origin, e.to_string()))?;
    Ok(LoadedBuilding { building, counts })
}

fn rmf_sources(file: &Path, costs: PortalCosts) -> Result<BuildingSources, LoadError> {
    let rmf = RmfBuilding::load(file)?;
    let levels = rmf
        .levels
        .iter()
        .map(|l| {
            let files = ScenarioFiles::from_building_level(&rmf, &l.name)?;
            Ok(LevelSource { name: l.name.clone(), elevation: l.elevation, files })
        })
        .collect::<Result<_, LoadError>>()?;
    let portals = rmf
        .lifts
        .iter()
        .map(|lift| Portal {
            name: lift.name.clone(),
            kind: PortalKind::Lift,
            stops: lift
                .levels
                .iter()
                .filter_map(|name| rmf.levels.iter().position(|l| l.name == *name))
                .map(|level| PortalStop { level, position: Point2::new(lift.center[0], lift.center[1]) })
                .collect(),
            board_cost_m: costs.lift_wait_s * costs.walking_speed_mps,
            per_level_cost_m: costs.lift_s_per_level * costs.walking_speed_mps,
        })
        .collect();
    Ok(BuildingSources { levels, portals })
}

fn own_sources(file: &Path, costs: PortalCosts) -> Result<BuildingSources, LoadError> {
    let yaml = BuildingYaml::load(file)?;
    let levels = yaml
        .levels
        .iter()
        .map(|l| {
            let files = ScenarioFiles::from_building_yaml_level(&yaml, &l.name)?;
            Ok(LevelSource { name: l.name.clone(), elevation: l.elevation, files })
        })
        .collect::<Result<_, LoadError>>()?;
    let portals = yaml.portals.iter().map(|p| p.portal(&costs)).collect();
    Ok(BuildingSources { levels, portals })
}
