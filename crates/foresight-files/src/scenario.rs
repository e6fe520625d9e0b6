//! Loading a scenario directory (`map.yaml` + image, `objects.yaml`, optional
//! `interaction_model.csv`) or the built-in demo building, into a [`Scenario`].

use super::csv_tables::parse_counts;
use super::error::{read_bytes, read_text, LoadError};
use super::map::{grid_within, parse_map_yaml, FileLimits};
use super::objects::parse_objects_within;
use foresight_core::grid::DEFAULT_INFLATION_RADIUS;
use foresight_core::model::InteractionModel;
use foresight_core::scenario::{Scenario, Settings};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The default interaction model, embedded so every command works from any directory.
pub const DEFAULT_MODEL_CSV: &str = include_str!("../../../config/interaction_model.csv");
/// How errors and logs name the built-in model.
pub(crate) const DEFAULT_MODEL_NAME: &str = "<built-in config/interaction_model.csv>";

/// The built-in model's counts, parsed once (a test checks that the embedded file parses,
/// so this cannot fail at run time).
pub fn default_model_counts() -> &'static foresight_core::model::TransitionCounts {
    static COUNTS: std::sync::OnceLock<foresight_core::model::TransitionCounts> = std::sync::OnceLock::new();
    COUNTS.get_or_init(|| {
        crate::csv_tables::parse_counts(Path::new(DEFAULT_MODEL_NAME), DEFAULT_MODEL_CSV)
            .expect("the built-in interaction model parses (tested)")
    })
}

/// How to turn files into a scenario.
#[derive(Debug, Clone)]
pub struct LoadOptions {
    /// `--model FILE`: overrides the scenario's own model and the default.
    pub model: Option<PathBuf>,
    /// Add-α smoothing of the model counts.
    pub alpha: f64,
    pub inflation_radius: f64,
    /// Class renames applied to `objects.yaml` (`dining_table: table`).
    pub aliases: BTreeMap<String, String>,
    pub settings: Settings,
    /// Bounds on map cells, objects, nesting and resolution.
    pub limits: FileLimits,
}

impl Default for LoadOptions {
    fn default() -> Self {
        Self {
            model: None,
            alpha: 1.0,
            inflation_radius: DEFAULT_INFLATION_RADIUS,
            aliases: BTreeMap::new(),
            settings: Settings::default(),
            limits: FileLimits::default(),
        }
    }
}

/// Which interaction model a scenario ended up with.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ModelSource {
    /// Given with `--model` (or the config).
    File(PathBuf),
    /// The scenario directory's own `interaction_model.csv`.
    Scenario(PathBuf),
    /// The built-in default.
    Default,
}

/// A loaded scenario and where its model came from.
#[derive(Debug)]
pub struct Loaded {
    pub scenario: Scenario,
    pub model_source: ModelSource,
    /// The interaction model's counts as read (before smoothing): what a site that learns
    /// from its own walks takes as the Dirichlet prior.
    pub counts: foresight_core::model::TransitionCounts,
    /// The building level the scenario is, by name ([`ScenarioFiles::level`]): what the
    /// site's messages name as their `level`.
    pub level: Option<String>,
}

/// The raw contents of a scenario, from disk or embedded.
pub struct ScenarioFiles {
    pub map_yaml: (PathBuf, String),
    pub image: (PathBuf, Vec<u8>),
    pub objects: (PathBuf, String),
    /// The scenario's own model, if it has one.
    pub model: Option<(PathBuf, String)>,
    /// The building level the files are, by name as in the building file: the level's
    /// name when they are one level of an Open-RMF building (`DIR@LEVEL`, or the first
    /// level without `@LEVEL`), or the level a recording names for its scenario; `None` for
    /// a plain map, which names no level.
    pub level: Option<String>,
}

impl ScenarioFiles {
    /// Reads a scenario directory.
    pub fn read_dir(dir: &Path) -> Result<Self, LoadError> {
        if !dir.is_dir() {
            return Err(LoadError::invalid(dir, "not a scenario directory (expected map.yaml and objects.yaml in it)"));
        }
        let yaml_path = dir.join("map.yaml");
        let yaml = read_text(&yaml_path)?;
        let meta = parse_map_yaml(&yaml_path, &yaml)?;
        let image = read_bytes(&meta.image)?;
        let objects_path = dir.join("objects.yaml");
        let objects = read_text(&objects_path)?;
        let model_path = dir.join("interaction_model.csv");
        let model = if model_path.exists() { Some((model_path.clone(), read_text(&model_path)?)) } else { None };
        Ok(Self {
            map_yaml: (yaml_path, yaml),
            image: (meta.image, image),
            objects: (objects_path, objects),
            model,
            level: None,
        })
    }
}

impl ScenarioFiles {
    /// The built-in demo building (`config/demo`), embedded in the binary.
    pub fn builtin_demo() -> Self {
        Self {
            map_yaml: ("<built-in>/config/demo/map.yaml".into(), include_str!("../../../config/demo/map.yaml").into()),
            image: ("<built-in>/config/demo/map.pgm".into(), include_bytes!("../../../config/demo/map.pgm").to_vec()),
            objects: (
                "<built-in>/config/demo/objects.yaml".into(),
                include_str!("../../../config/demo/objects.yaml").into(),
            ),
            model: None,
            level: None,
        }
    }

    /// A scenario directory; the built-in demo building when `dir` is `demo` and no such
    /// directory exists (so `foresight regions demo` works from anywhere); or one level of an
    /// Open-RMF building ([`building_source`]).
    pub fn read_dir_or_builtin(dir: &Path) -> Result<Self, LoadError> {
        if dir == Path::new(BUILTIN_DEMO) && !dir.exists() {
            Ok(Self::builtin_demo())
        } else if let Some((file, level)) = building_source(dir) {
            Self::from_building(&file, level.as_deref())
        } else {
            Self::read_dir(dir)
        }
    }

    /// Level `level` (default: the building's first) of an Open-RMF `.building.yaml`, as the
    /// files of a scenario directory (`map.yaml`, `map.pgm`, `objects.yaml`), made in memory:
    /// every command, recording and replay reads a level as it reads a directory. Models
    /// are mapped through `rmf_models.csv` beside the building file, else the built-in
    /// mapping; the scenario's model is `interaction_model.csv` beside it, if any.
    /// Foresight's own `building.yaml` ([`super::building_yaml`]) gives its level's directory,
    /// read as any scenario directory, with the building's model.
    pub(crate) fn from_building(file: &Path, level: Option<&str>) -> Result<Self, LoadError> {
        if super::building::is_own_format(file) {
            let building = super::building_yaml::BuildingYaml::load(file)?;
            return Self::from_building_yaml_level(&building, level.unwrap_or(&building.levels[0].name));
        }
        let building = super::rmf_building::RmfBuilding::load(file)?;
        Self::from_building_level(&building, level.unwrap_or(&building.levels[0].name))
    }

    /// Level `level` of foresight's own building file already read: its scenario directory,
    /// named as the level, with the building's model (`interaction_model.csv` beside the
    /// building file) in place of a level's own, which the building file refuses.
    pub(crate) fn from_building_yaml_level(
        building: &super::building_yaml::BuildingYaml,
        level: &str,
    ) -> Result<Self, LoadError> {
        let entry = building.level(level).ok_or_else(|| {
            let names: Vec<&str> = building.levels.iter().map(|l| l.name.as_str()).collect();
            LoadError::invalid(&building.path, format!("no level `{level}` (levels: {})", names.join(", ")))
        })?;
        let mut files = Self::read_dir(&entry.dir)?;
        files.model = match &building.model {
            Some(p) => Some((p.clone(), read_text(p)?)),
            None => None,
        };
        files.level = Some(level.to_owned());
        Ok(files)
    }

    /// [`Self::from_building`] of a building already read (every level of one building is
    /// made from one reading of its file).
    pub(crate) fn from_building_level(
        building: &super::rmf_building::RmfBuilding,
        level: &str,
    ) -> Result<Self, LoadError> {
        use super::rmf_building::ModelClasses;
        use super::writer::{map_pgm, map_yaml, objects_yaml, MAP_IMAGE, MAP_YAML, OBJECTS_YAML};
        let file = &building.path;
        let beside = |name: &str| file.parent().map(|d| d.join(name)).filter(|p| p.exists());
        let classes = match beside("rmf_models.csv") {
            Some(p) => ModelClasses::load(&p)?,
            None => ModelClasses::builtin(),
        };
        let floor = building.level_floor(level, &classes)?;
        if !floor.unmapped.is_empty() {
            let left: Vec<String> = floor.unmapped.iter().map(|(m, n)| format!("{m} ×{n}")).collect();
            tracing::info!(building = %file.display(), level, "models without a class, left out: {}", left.join(", "));
        }
        let dir = PathBuf::from(format!("{}@{level}", file.display()));
        let image = map_pgm(&floor.floor)
            .ok_or_else(|| LoadError::invalid(dir.join(MAP_IMAGE), "pixel buffer does not match the size"))?;
        let model = match beside("interaction_model.csv") {
            Some(p) => Some((p.clone(), read_text(&p)?)),
            None => None,
        };
        Ok(Self {
            map_yaml: (dir.join(MAP_YAML), map_yaml(&floor.floor)),
            image: (dir.join(MAP_IMAGE), image),
            objects: (dir.join(OBJECTS_YAML), objects_yaml(&floor.floor)),
            model,
            level: Some(level.to_owned()),
        })
    }
}

/// Where `path` names a building: an Open-RMF `.building.yaml` or foresight's own
/// `building.yaml` itself, or a directory holding exactly one (and no `map.yaml`)
/// ([`super::building::building_file`]), optionally followed by `@LEVEL`
/// (`../shared/maps/rmf_hotel@L2`). Returns the file and the level asked for.
pub fn building_source(path: &Path) -> Option<(PathBuf, Option<String>)> {
    use super::building::building_file;
    if path.exists() {
        return building_file(path).map(|f| (f, None));
    }
    let text = path.to_str()?;
    let (base, level) = text.rsplit_once('@')?;
    building_file(Path::new(base)).map(|f| (f, Some(level.to_owned())))
}

/// The name that stands for the built-in demo building.
pub const BUILTIN_DEMO: &str = "demo";

/// Loads a scenario directory (or `demo`, see [`ScenarioFiles::read_dir_or_builtin`]).
pub fn load_scenario(dir: &Path, options: &LoadOptions) -> Result<Loaded, LoadError> {
    build_scenario(ScenarioFiles::read_dir_or_builtin(dir)?, options)
}

/// A generated floor, loaded through exactly the text and image a scenario directory
/// would hold (the writer's `map.yaml`, `map.pgm`, `objects.yaml`), without touching
/// the disk: built-in floors and `foresight sim` output are the same scenario.
pub fn load_generated(
    name: &str,
    floor: &foresight_sim::GeneratedFloor,
    options: &LoadOptions,
) -> Result<Loaded, LoadError> {
    use super::writer::{map_pgm, map_yaml, objects_yaml, MAP_IMAGE, MAP_YAML, OBJECTS_YAML};
    let dir = PathBuf::from(format!("<built-in {name}>"));
    let image = map_pgm(floor)
        .ok_or_else(|| LoadError::invalid(dir.join(MAP_IMAGE), "pixel buffer does not match the size"))?;
    let files = ScenarioFiles {
        map_yaml: (dir.join(MAP_YAML), map_yaml(floor)),
        image: (dir.join(MAP_IMAGE), image),
        objects: (dir.join(OBJECTS_YAML), objects_yaml(floor)),
        model: None,
        level: None,
    };
    build_scenario(files, options)
}

/// Validates and builds a scenario from its files. The model is, in this order: the
/// `--model` file, the scenario's own, the built-in default.
pub fn build_scenario(files: ScenarioFiles, options: &LoadOptions) -> Result<Loaded, LoadError> {
    let level = files.level.clone();
    let (yaml_path, yaml) = &files.map_yaml;
    let mut meta = parse_map_yaml(yaml_path, yaml)?;
    meta.image = files.image.0.clone();
    let grid = grid_within(&meta, &files.image.1, options.inflation_radius, &options.limits)?;
    let (objects_path, objects_text) = &files.objects;
    let objects = parse_objects_within(objects_path, objects_text, &options.aliases, &options.limits)?;
    let (model_source, model_path, model_text) = match (&options.model, files.model) {
        (Some(p), _) => (ModelSource::File(p.clone()), p.clone(), read_text(p)?),
        (None, Some((p, t))) => (ModelSource::Scenario(p.clone()), p, t),
        (None, None) => (ModelSource::Default, PathBuf::from(DEFAULT_MODEL_NAME), String::new()),
    };
    let counts = match model_source {
        ModelSource::Default => default_model_counts().clone(),
        _ => parse_counts(&model_path, &model_text)?,
    };
    let model = InteractionModel::new(&counts, options.alpha, objects.iter().map(|o| o.class.as_str()))
        .map_err(|e| LoadError::invalid(&model_path, e.to_string()))?;
    for class in model.unseen_classes() {
        tracing::warn!(class, model = %model_path.display(), "class missing from the interaction model: it gets only the smoothing mass");
    }
    let scenario = Scenario::build(grid, objects, model, options.settings)
        .map_err(|e| LoadError::invalid(objects_path, e.to_string()))?;
    Ok(Loaded { scenario, model_source, counts, level })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The embedded model parses (so [`default_model_counts`] never panics) and holds the
    /// paper's 161 transitions.
    #[test]
    fn the_built_in_model_parses_once_into_161_transitions() {
        let counts = default_model_counts();
        assert_eq!(counts.total(), 161);
        assert!(std::ptr::eq(counts, default_model_counts()), "parsed once");
    }

    /// A building of two 6 m × 4 m levels, `ground` and `upper`, each with a table and a
    /// chair (classes from the built-in mapping).
    const TWO_LEVELS: &str = "coordinate_system: cartesian_meters
levels:
  ground:
    elevation: 0
    vertices: [[0, 0, 0, ''], [6, 0, 0, ''], [6, 4, 0, ''], [0, 4, 0, '']]
    floors: [{vertices: [0, 1, 2, 3]}]
    models: [{model_name: OpenRobotics/Desk, x: 1.5, y: 2.0}, {model_name: OpenRobotics/Chair, x: 4.5, y: 2.0}]
  upper:
    elevation: 3
    vertices: [[0, 0, 0, ''], [6, 0, 0, ''], [6, 4, 0, ''], [0, 4, 0, '']]
    floors: [{vertices: [0, 1, 2, 3]}]
    models: [{model_name: OpenRobotics/Desk, x: 1.5, y: 2.0}, {model_name: OpenRobotics/Chair, x: 4.5, y: 2.0}]
";

    #[test]
    fn a_building_level_keeps_its_name_and_a_directory_names_none() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("two.building.yaml");
        std::fs::write(&file, TWO_LEVELS).unwrap();
        let at = |suffix: &str| PathBuf::from(format!("{}{suffix}", file.display()));
        let options = LoadOptions::default();
        assert_eq!(load_scenario(&at("@upper"), &options).unwrap().level.as_deref(), Some("upper"));
        // Without `@LEVEL`, the first level of the file, by its name.
        assert_eq!(load_scenario(&file, &options).unwrap().level.as_deref(), Some("ground"));
        assert_eq!(ScenarioFiles::read_dir_or_builtin(&at("@ground")).unwrap().level.as_deref(), Some("ground"));
        assert_eq!(ScenarioFiles::builtin_demo().level, None);
        assert_eq!(load_scenario(Path::new(BUILTIN_DEMO), &options).unwrap().level, None, "a plain map");
    }
}
