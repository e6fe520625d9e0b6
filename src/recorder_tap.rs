//! The recorder seen from the node: a [`RecorderHandle`] as the node's input tap (every
//! input and robot event, with the time the node received it) and as an adapter (every
//! round). `foresight run --record` and `demo --record` plug in one of each
//! ([`recorder_hooks`]), and so do tests that record a node in process. And the way
//! back: the building a recording carries ([`recorded_building`]).

use crate::adapter::{Adapter, InputTap, PublishedRound};
use crate::files::scenario::{build_scenario, ScenarioFiles};
use crate::files::{LoadError, LoadOptions, Loaded};
use crate::record::{Recorder, RecorderHandle, RecordingHeader};
use std::path::PathBuf;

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
    let s = &header.scenario;
    let dir = PathBuf::from("<recording>");
    let files = ScenarioFiles {
        map_yaml: (dir.join("map.yaml"), s.map_yaml.clone()),
        image: (dir.join(&s.image_name), s.image.clone()),
        objects: (dir.join("objects.yaml"), s.objects_yaml.clone()),
        model: Some((dir.join("interaction_model.csv"), s.model_csv.clone())),
        level: s.level.clone(),
    };
    build_scenario(files, options)
}
