//! Serving arrivals on the demo building: a person who arrived at a region with no robot
//! near it draws a robot there first; once a robot has come (or the person has left),
//! placement is the paper's again, on the predicted next goals.

mod common;

use common::demo;
use foresight_core::geometry::Pose;
use foresight_core::regions::RegionId;
use foresight_core::scenario::Scenario;
use foresight_core::tracking::{InteractionObs, InteractionTarget, Observation, RobotObs, Stamp};
use foresight_engine::{Engine, EngineSettings};
use nalgebra::Point2;
use std::sync::Arc;

const START: Stamp = 1_800_000_000.0;
const ZONE_M: f64 = EngineSettings::SERVE_ARRIVALS_M;

/// A detection placing `person` at `at`, standing still.
fn seen(person: &str, stamp: Stamp, at: Point2<f64>) -> Observation {
    common::seen(person, stamp, at, 0.0)
}

fn robot(stamp: Stamp, at: Point2<f64>) -> Observation {
    Observation::Robot(RobotObs { stamp, robot_id: "r1".into(), pose: Pose::new(at.x, at.y, 0.0), available: true })
}

/// The engine with one live robot at `robot_at` and one person at an object of the first
/// region, having interacted with it; returns the region and the person's position.
fn arrived(scenario: &Arc<Scenario>, serve: Option<f64>, robot_at: Point2<f64>) -> (Engine, RegionId, Point2<f64>) {
    let mut engine = Engine::new(scenario.clone(), EngineSettings { serve_arrivals_m: serve, ..Default::default() });
    assert!(engine.robot_alive("r1", true));
    engine.observe(robot(START, robot_at));
    let region = &scenario.regions[0];
    let object = &scenario.objects[region.objects[0]];
    let at =
        scenario.grid.center(scenario.grid.nearest_free(object.footprint.center, 2.0).expect("free near the object"));
    engine.observe(seen("p1", START, at));
    engine.observe(Observation::Interaction(InteractionObs {
        stamp: START,
        sensor_id: "cam".into(),
        person_id: "p1".into(),
        target: InteractionTarget::Object(object.id.clone()),
    }));
    (engine, region.id, at)
}

fn target(engine: &mut Engine, now: Stamp) -> Point2<f64> {
    engine.round(now).placements.first().expect("the robot is placed").target
}

fn awaiting(engine: &Engine) -> Option<RegionId> {
    engine.tracker().tracks().next().and_then(|t| t.state.awaiting())
}

/// The free cell farthest (Euclidean) from `region`'s box: where the robot starts.
fn far_from(scenario: &Scenario, region: RegionId) -> Point2<f64> {
    let bbox = scenario.region(region).bbox;
    scenario
        .grid
        .free_cells()
        .map(|c| scenario.grid.center(c))
        .max_by(|a, b| bbox.distance_to(*a).total_cmp(&bbox.distance_to(*b)))
        .unwrap()
}

#[test]
fn an_unserved_arrival_draws_the_robot_then_the_prediction_takes_over() {
    let scenario = demo();
    let region = scenario.regions[0].id;
    let start = far_from(&scenario, region);
    let bbox = scenario.region(region).bbox;
    assert!(bbox.distance_to(start) > 5.0, "the robot starts far from the arrival");

    // The paper's placement: the predicted next goals, not where the person is.
    let (mut paper, _, _) = arrived(&scenario, None, start);
    let predicted = target(&mut paper, START + 1.0);
    assert!(bbox.distance_to(predicted) > ZONE_M, "the prediction looks past the arrival");
    assert_eq!(awaiting(&paper), None);

    // Serving arrivals: the robot goes to the region the person waits in.
    let (mut engine, _, person) = arrived(&scenario, Some(ZONE_M), start);
    let serving = target(&mut engine, START + 1.0);
    assert_eq!(awaiting(&engine), Some(region));
    assert!(bbox.distance_to(serving) <= ZONE_M, "target {serving} is {} m from the region", bbox.distance_to(serving));
    assert!(nalgebra::distance(&serving, &person) >= scenario.settings.placement.exclusion_radius_m);

    // Still on its way (its state far off): still awaiting.
    engine.observe(seen("p1", START + 1.5, person));
    engine.observe(robot(START + 1.5, start));
    target(&mut engine, START + 2.0);
    assert_eq!(awaiting(&engine), Some(region));

    // The robot has come: the arrival is served, and one robot's target no longer depends
    // on where it is, so it is exactly the paper's.
    engine.observe(seen("p1", START + 2.5, person));
    engine.observe(robot(START + 2.5, serving));
    let after = target(&mut engine, START + 3.0);
    assert_eq!(awaiting(&engine), None);
    assert_eq!(after, predicted);
}

#[test]
fn a_person_who_walks_on_unserved_no_longer_draws_the_robot() {
    let scenario = demo();
    let region = scenario.regions[0].id;
    let start = far_from(&scenario, region);
    let (mut engine, _, _) = arrived(&scenario, Some(ZONE_M), start);
    target(&mut engine, START + 1.0);
    assert_eq!(awaiting(&engine), Some(region));
    // Seen next far from the region (beyond the zone): walked on.
    let bbox = scenario.region(region).bbox;
    let away = scenario
        .grid
        .free_cells()
        .map(|c| scenario.grid.center(c))
        .find(|p| (ZONE_M + 0.5..ZONE_M + 1.5).contains(&bbox.distance_to(*p)))
        .expect("a free cell just outside the zone");
    engine.observe(seen("p1", START + 1.5, away));
    target(&mut engine, START + 2.0);
    assert_eq!(awaiting(&engine), None);
}

#[test]
fn a_robot_already_there_serves_the_arrival_at_once() {
    let scenario = demo();
    let region = scenario.regions[0].id;
    let bbox = scenario.region(region).bbox;
    let (_, _, person) = arrived(&scenario, Some(ZONE_M), far_from(&scenario, region));
    let near = scenario
        .grid
        .free_cells()
        .map(|c| scenario.grid.center(c))
        .find(|p| bbox.distance_to(*p) <= ZONE_M && nalgebra::distance(p, &person) > 2.0)
        .expect("a free cell in the zone, away from the person");
    let (mut engine, _, _) = arrived(&scenario, Some(ZONE_M), near);
    target(&mut engine, START + 1.0);
    assert_eq!(awaiting(&engine), None);
}
