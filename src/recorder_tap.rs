//! The recorder seen from the node: a [`RecorderHandle`] as the node's input tap (every
//! input and robot event, with the time the node received it) and as an adapter (every
//! round). `foresight run --record` and `demo --record` plug in one of each
//! ([`recorder_hooks`]), and so do tests that record a node in process. And the way
//! back: the building a recording carries ([`recorded_building`], and a whole building's
//! levels and portals: [`recorded_whole_building`]).

use crate::adapter::{Adapter, InputTap, PublishedRound};
use crate::core::building::Building;
use crate::files::building::{assemble_building, BuildingSources, LevelSource};
use crate::files::scenario::{build_scenario, ScenarioFiles, DEFAULT_MODEL_CSV};
use crate::files::{LoadError, LoadOptions, Loaded};
use crate::record::{names, Recorder, RecorderHandle, RecordingHeader};
use std::path::{Path, PathBuf};

/// One side of a recorder plugged into the node.
pub struct RecorderTap(pub RecorderHandle);

impl InputTap for RecorderTap {
    fn input(&mut self, key: &str, schema: &'static str, payload: &[u8], received: f64) {
        self.0.input(key, schema, payload, received);
    }
    fn robot_alive(&mut self, robot_id: &str, alive: bool, at: f64) {
        self.0.robot_alive(robot_id, alive, at);
    }
    fn robot_lease(&mut self, robot_id: &str, lease_s: f64, at: f64) {
        self.0.robot_lease(robot_id, lease_s, at);
    }
}

impl Adapter for RecorderTap {
    fn name(&self) -> &str {
        "recorder"
    }
    fn publish(&mut self, round: &PublishedRound<'_>) {
        self.0.round(round.now, round.epoch, round.beliefs, round.placements);
    }
}

/// The input tap and the adapter that record the node into `recorder`.
pub fn recorder_hooks(recorder: &Recorder) -> (Box<dyn InputTap>, Box<dyn Adapter>) {
    (Box::new(RecorderTap(recorder.handle())), Box::new(RecorderTap(recorder.handle())))
}

/// The building `header` carries (map, objects and model as recorded), built with
/// `options`; its files are named under `<recording>/` in errors.
pub fn recorded_building(header: &RecordingHeader, options: &LoadOptions) -> Result<Loaded, LoadError> {
    let files = files_of(&header.scenario, &header.scenario.model_csv, &PathBuf::from("<recording>"));
    build_scenario(files, options)
}

/// The whole building a recording of a site of `[scenario] levels = "all"` carries, built
/// as the node built it (every level with the recorded model, the recorded portals);
/// `None` for a recording of one level. Its files are named under `<recording>/` in errors.
pub fn recorded_whole_building(header: &RecordingHeader, options: &LoadOptions) -> Option<Result<Building, LoadError>> {
    let recorded = header.building.as_ref()?;
    let origin = PathBuf::from("<recording>");
    let layout_path = origin.join(names::BUILDING_LAYOUT);
    let built = (|| {
        let portals =
            recorded.layout.portals().ok_or_else(|| LoadError::invalid(&layout_path, "a portal of an unknown kind"))?;
        if recorded.layout.levels.len() != 1 + recorded.levels.len() {
            return Err(LoadError::invalid(&layout_path, "its levels are not the recorded levels"));
        }
        let files = std::iter::once(&header.scenario).chain(&recorded.levels);
        let levels = (recorded.layout.levels.iter().zip(files).enumerate())
            .map(|(i, (level, files))| LevelSource {
                name: level.name.clone(),
                elevation: level.elevation,
                files: files_of(
                    files,
                    &header.scenario.model_csv,
                    &origin.join(format!("{}{i}", names::LEVELS_PREFIX)),
                ),
            })
            .collect();
        Ok(assemble_building(BuildingSources { levels, portals }, options, &layout_path)?.building)
    })();
    Some(built)
}

/// The recorded form of a scenario's files, with the model that is used.
pub fn recorded_files(files: ScenarioFiles, model_csv: String) -> crate::record::ScenarioFiles {
    let image_name = files.image.0.file_name().map_or_else(|| "map.pgm".into(), |n| n.to_string_lossy().into_owned());
    crate::record::ScenarioFiles {
        map_yaml: files.map_yaml.1,
        image_name,
        image: files.image.1,
        objects_yaml: files.objects.1,
        model_csv,
        level: files.level,
    }
}

/// What a recording of a whole building carries (`[scenario] levels = "all"`, the building
/// file `file`): every level's files as the node loads them, the model it uses (`model`,
/// the configured file when one is used, else the building's, else the built-in one), and
/// the levels' names, elevations and portals at the default lift costs, as the node has
/// them. The header's `source` says `foresight run`.
pub fn whole_building_header(
    site: &str,
    config_toml: String,
    file: &Path,
    model: Option<&Path>,
) -> Result<RecordingHeader, LoadError> {
    use crate::files::building::{building_sources, PortalCosts};
    use crate::record::{BuildingLayout, BuildingRecord};
    let sources = building_sources(file, PortalCosts::default())?;
    let layout = BuildingLayout::new(sources.levels.iter().map(|l| (l.name.clone(), l.elevation)), &sources.portals);
    let mut levels = sources.levels.into_iter().map(|l| l.files);
    let first = levels.next().ok_or_else(|| LoadError::invalid(file, "a building needs at least one level"))?;
    let model = match model {
        Some(path) => std::fs::read_to_string(path).map_err(|e| LoadError::read(path, e))?,
        None => first.model.as_ref().map_or_else(|| DEFAULT_MODEL_CSV.to_string(), |(_, t)| t.clone()),
    };
    let others = levels.map(|files| recorded_files(files, String::new())).collect();
    Ok(RecordingHeader {
        site: site.to_owned(),
        source: "foresight run".into(),
        config_toml,
        scenario: recorded_files(first, model),
        building: Some(BuildingRecord { levels: others, layout }),
    })
}

/// A recorded level's files with the recorded model, named under `dir`.
fn files_of(s: &crate::record::ScenarioFiles, model_csv: &str, dir: &Path) -> ScenarioFiles {
    ScenarioFiles {
        map_yaml: (dir.join("map.yaml"), s.map_yaml.clone()),
        image: (dir.join(&s.image_name), s.image.clone()),
        objects: (dir.join("objects.yaml"), s.objects_yaml.clone()),
        model: Some((dir.join("interaction_model.csv"), model_csv.to_owned())),
        level: s.level.clone(),
    }
}
