//! What the engine's test files share: the demo building, a camera at the origin and a
//! person's interaction with an object. Each test file uses some of them.
#![allow(dead_code)]

use foresight_core::geometry::Pose;
use foresight_core::scenario::Scenario;
use foresight_core::tracking::{Detection, InteractionObs, InteractionTarget, Observation, Stamp};
use foresight_files::scenario::{build_scenario, ScenarioFiles};
use foresight_files::LoadOptions;
use nalgebra::Point2;
use std::sync::Arc;

/// The built-in demo building.
pub fn demo() -> Arc<Scenario> {
    Arc::new(build_scenario(ScenarioFiles::builtin_demo(), &LoadOptions::default()).unwrap().scenario)
}

/// A detection by a camera at the origin placing `person` at `at`, facing `yaw`.
pub fn seen(person: &str, stamp: Stamp, at: Point2<f64>, yaw: f64) -> Observation {
    Observation::Detection(Detection {
        stamp,
        sensor_id: "cam".into(),
        sensor_pose: Pose::new(0.0, 0.0, 0.0),
        person_id: person.into(),
        bearing: at.y.atan2(at.x),
        range: Some(at.x.hypot(at.y)),
        body_yaw: Some(yaw),
        confidence: 1.0,
    })
}

/// `person` used `object` (by id), seen by the camera `cam`.
pub fn used(person: &str, stamp: Stamp, object: &str) -> Observation {
    Observation::Interaction(InteractionObs {
        stamp,
        sensor_id: "cam".into(),
        person_id: person.into(),
        target: InteractionTarget::Object(object.into()),
    })
}
