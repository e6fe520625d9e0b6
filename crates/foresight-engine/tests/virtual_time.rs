//! The engine driven without a socket, in virtual time: a building-scale minute (1,000
//! people, 100 robots) on the demo building, checked against invariants that hold whatever
//! the people do, and two identical runs compared bit for bit.

use foresight_core::geometry::Pose;
use foresight_core::scenario::Scenario;
use foresight_core::tracking::{Detection, Observation, Outcome, RobotObs};
use foresight_engine::{Engine, EngineSettings};
use foresight_files::scenario::{build_scenario, ScenarioFiles};
use foresight_files::LoadOptions;
use nalgebra::Point2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeSet;
use std::sync::Arc;

fn demo() -> Arc<Scenario> {
    Arc::new(build_scenario(ScenarioFiles::builtin_demo(), &LoadOptions::default()).unwrap().scenario)
}

/// A person walking at constant velocity between random free cells of the map.
struct Walker {
    id: String,
    at: Point2<f64>,
    to: Point2<f64>,
}

/// One placement as compared: robot, target x and y as bits, people served.
type PlacedRobot = (String, [u64; 2], Vec<String>);

/// The observations of one simulated stretch, and what the engine gave out.
#[derive(Default, PartialEq, Debug)]
struct Transcript {
    /// Per round: (person, belief probabilities as bits).
    beliefs: Vec<Vec<(String, Vec<u64>)>>,
    /// Per round: (robot, target x and y as bits, people served).
    placements: Vec<Vec<PlacedRobot>>,
}

const CAMERA: Pose = Pose { x: 0.0, y: 0.0, theta: 0.0 };
const START: f64 = 1_800_000_000.0;

/// Simulates `people` walkers seen at 2 Hz for `seconds`, with a belief round every
/// second, and `robots` robots, of which every tenth is busy and every twentieth has no
/// liveliness token. Checks the per-round invariants and returns the transcript.
fn simulate(scenario: &Arc<Scenario>, people: usize, robots: usize, seconds: usize, seed: u64) -> (Engine, Transcript) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let free: Vec<Point2<f64>> = scenario.grid.free_cells().map(|c| scenario.grid.center(c)).collect();
    let pick = |rng: &mut ChaCha8Rng| free[rng.random_range(0..free.len())];
    let mut walkers: Vec<Walker> =
        (0..people).map(|i| Walker { id: format!("p{i:04}"), at: pick(&mut rng), to: pick(&mut rng) }).collect();
    let mut settings = EngineSettings { max_robots: robots, ..EngineSettings::default() };
    settings.tracker.max_people = people;
    let mut engine = Engine::new(scenario.clone(), settings);
    let eligible: BTreeSet<String> =
        (0..robots).filter(|r| r % 10 != 3 && r % 20 != 7).map(|r| format!("r{r:03}")).collect();
    for r in 0..robots {
        let id = format!("r{r:03}");
        if r % 20 != 7 {
            assert!(engine.robot_alive(&id, true));
        }
        let pose = pick(&mut rng);
        let state =
            RobotObs { stamp: START, robot_id: id, pose: Pose::new(pose.x, pose.y, 0.0), available: r % 10 != 3 };
        assert_eq!(engine.observe(Observation::Robot(state)), None);
    }
    let mut transcript = Transcript::default();
    let mut detections = 0u64;
    let mut updated = 0u64;
    for tick in 1..=seconds * 2 {
        let t = START + tick as f64 * 0.5;
        for w in &mut walkers {
            // Always on the move (1.2 m/s): a new goal as soon as one is reached.
            while (w.to - w.at).norm() < 0.7 {
                w.to = pick(&mut rng);
            }
            w.at += (w.to - w.at).normalize() * 0.6;
            let rel = w.at - Point2::new(CAMERA.x, CAMERA.y);
            let heading = (w.to.y - w.at.y).atan2(w.to.x - w.at.x);
            let bearing = rel.y.atan2(rel.x);
            let d = Detection {
                stamp: t,
                sensor_id: "cam".into(),
                sensor_pose: CAMERA,
                person_id: w.id.clone(),
                bearing,
                range: Some(rel.norm()),
                body_yaw: Some(heading),
                confidence: 1.0,
            };
            detections += 1;
            let outcome = engine.observe(Observation::Detection(d)).expect("a detection has an outcome");
            updated += u64::from(outcome == Outcome::Updated);
        }
        if tick % 2 == 0 {
            let round = engine.round(t);
            assert!(round.expired.is_empty(), "people seen every 0.5 s never expire");

            let unreachable = round.unreachable;
            let mut ids = Vec::new();
            for b in &round.beliefs {
                let p = b.belief.probabilities();
                assert_eq!(p.len(), scenario.regions.len());
                let sum: f64 = p.iter().sum();
                assert!((sum - 1.0).abs() < 1e-9, "{} sums to {sum}", b.person_id);
                assert!(p.iter().all(|&x| (0.0..=1.0).contains(&x)));
                assert_eq!(b.stamp, t, "a belief carries its fix's stamp");
                ids.push((b.person_id.to_string(), p.iter().map(|x| x.to_bits()).collect()));
            }
            assert!(ids.windows(2).all(|w| w[0].0 < w[1].0), "beliefs in person-id order");
            // Every eligible robot is placed (or counted as unassigned); no other robot is.
            let placed: BTreeSet<String> = round.placements.iter().map(|p| p.robot_id.to_string()).collect();
            assert!(placed.is_subset(&eligible), "{:?}", placed.difference(&eligible).collect::<Vec<_>>());
            assert_eq!(placed.len() as u64 + round.unassigned, eligible.len() as u64);
            // Coordinated: no two robots share a target.
            let targets: BTreeSet<[u64; 2]> =
                round.placements.iter().map(|p| [p.target.x.to_bits(), p.target.y.to_bits()]).collect();
            assert_eq!(targets.len(), round.placements.len(), "two robots sent to one place");
            let mut placements = Vec::new();
            for p in &round.placements {
                assert!(p.expected_distance_m.is_finite() && p.expected_distance_m >= 0.0);
                assert_eq!(p.stamp, t);
                assert!(
                    scenario.grid.cell_at(p.target).is_some_and(|c| scenario.grid.is_free(c)),
                    "target on a free cell"
                );
                placements.push((
                    p.robot_id.to_string(),
                    [p.target.x.to_bits(), p.target.y.to_bits()],
                    p.people.iter().map(|(id, _)| id.to_string()).collect(),
                ));
            }
            // Everyone was seen since the last round: a belief is due for each person who
            // is moving (the tracker's judgement), and for everyone at the first round;
            // each is given or counted as having no reachable region.
            let due: Vec<String> = engine
                .tracker()
                .tracks()
                .filter(|t| tick == 2 || t.fix.is_some_and(|f| f.moving))
                .map(|t| t.person_id.clone())
                .collect();
            assert_eq!(ids.len() as u64 + unreachable, due.len() as u64, "round at {t}");
            assert!(ids.iter().all(|(id, _)| due.binary_search(id).is_ok()), "a belief for someone not due");
            assert!(due.len() * 10 >= people * 9, "walkers at 1.2 m/s are mostly moving: {}", due.len());
            transcript.beliefs.push(ids);
            transcript.placements.push(placements);
        }
    }
    // Every detection is accounted for: used, or counted by the tracker.
    let c = engine.counters();
    assert_eq!(c.tracker.placed_depth, updated, "each placed detection updated its track");
    assert_eq!(updated + c.tracker.stale + c.tracker.refused + c.tracker.unplaceable, detections);
    assert_eq!(c.people, people);
    (engine, transcript)
}

#[test]
fn a_building_minute_of_1000_people_and_100_robots() {
    let scenario = demo();
    let (mut engine, transcript) = simulate(&scenario, 1000, 100, 60, 7);
    assert_eq!(transcript.beliefs.len(), 60);
    // Robots serve people: over the minute, the placements served someone.
    assert!(transcript.placements.iter().flatten().any(|(_, _, people)| !people.is_empty()));
    // Nobody is seen any more: after the TTL everyone expires, by the engine's explicit time.
    let ttl = engine.settings().tracker.person_ttl_s;
    let end = START + 60.0 + ttl + 1.0;
    let round = engine.round(end);
    assert_eq!(round.expired.len(), 1000);
    assert!(round.beliefs.is_empty() && round.placements.is_empty(), "no beliefs from people gone");
    let c = engine.counters();
    assert_eq!((c.people, c.tracker.expired), (0, 1000));
    // A robot whose token goes is placed no more (its last state is kept for its return).
    let live = c.robots_live;
    assert!(engine.robot_alive("r000", false));
    assert!(engine.robots().get("r000").is_some_and(|r| r.eligible().is_none()));
    assert_eq!(engine.counters().robots_live, live - 1);
}

#[test]
fn the_same_inputs_give_the_same_outputs_bit_for_bit() {
    let scenario = demo();
    let (_, a) = simulate(&scenario, 60, 8, 10, 3);
    let (_, b) = simulate(&scenario, 60, 8, 10, 3);
    assert_eq!(a, b);
    let (_, c) = simulate(&scenario, 60, 8, 10, 4);
    assert_ne!(a, c, "another seed, other walks");
}

#[test]
fn robots_beyond_the_limit_and_stale_states_are_counted_not_taken() {
    let scenario = demo();
    let mut engine = Engine::new(scenario, EngineSettings { max_robots: 2, ..EngineSettings::default() });
    let state = |id: &str, stamp| {
        Observation::Robot(RobotObs { stamp, robot_id: id.into(), pose: Pose::new(1.0, 1.0, 0.0), available: true })
    };
    assert!(engine.robot_alive("a", true));
    assert!(engine.robot_alive("b", true));
    assert!(!engine.robot_alive("c", true), "a third robot is refused");
    engine.observe(state("a", 10.0));
    engine.observe(state("a", 9.0));
    engine.observe(state("c", 10.0));
    let c = engine.counters();
    assert_eq!((c.robots_refused, c.robot_states_stale, c.robots_live, c.robots_available), (2, 1, 2, 1));
}

#[test]
fn a_leased_robot_is_placed_while_its_states_come_and_timed_out_in_the_first_round_after_its_lease() {
    // A ROS 2, LCM or Open-RMF robot: no token, presence by its states' receive times.
    let scenario = demo();
    let mut engine = Engine::new(scenario, EngineSettings::default());
    let state = |stamp| {
        Observation::Robot(RobotObs { stamp, robot_id: "amr".into(), pose: Pose::new(1.0, 1.0, 0.0), available: true })
    };
    assert!(engine.robot_lease("amr", 2.0));
    assert_eq!(engine.counters().robots_live, 0, "declared, not heard");
    // Its own clock is 5 s behind (within the stamp window): the lease runs on receive times.
    engine.observe_received(state(START - 5.0), START);
    engine.observe_received(state(START - 4.0), START + 1.0);
    assert_eq!(engine.counters().robots_available, 1);
    let round = engine.round(START + 3.0);
    assert!(round.robots_timed_out.is_empty(), "heard at +1 s, lease 2 s: present at +3 s");
    let round = engine.round(START + 3.5);
    assert_eq!(round.robots_timed_out, vec!["amr".to_string()]);
    let c = engine.counters();
    assert_eq!((c.robots_timed_out, c.robots_live, c.robots_available), (1, 0, 0));
    // Its next state brings it back.
    engine.observe_received(state(START + 5.0), START + 10.0);
    assert_eq!(engine.counters().robots_available, 1);
}
