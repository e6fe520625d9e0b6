//! The engine on a building of two levels (the tests' room twice, joined by a lift in its
//! middle): one track per person across levels, beliefs over both levels' regions, robots
//! placed on their own level, and robots that may ride the lift sent to the other.

use foresight_core::building::{Building, PortalKind};
use foresight_core::geometry::Pose;
use foresight_core::regions::RegionId;
use foresight_core::tracking::{Detection, InteractionObs, InteractionTarget, Observation, Outcome, RobotObs, Stamp};
use foresight_engine::{Engine, EngineSettings};
use foresight_testkit::room_building;
use nalgebra::Point2;
use std::sync::Arc;

const LIFT: (f64, f64) = (6.0, 4.0);
/// The lift's costs, metres of walking: a ride of one level is 10 + 5.
const BOARD_M: f64 = 10.0;
const PER_LEVEL_M: f64 = 5.0;

fn building() -> Arc<Building> {
    let (levels, portals, model) =
        room_building(&[("L1", 0.0), ("L2", 4.0)], Point2::new(LIFT.0, LIFT.1), (BOARD_M, PER_LEVEL_M));
    Arc::new(Building::new(levels, portals, &model).unwrap())
}

/// A detection of `person` at (x, y), facing `heading`, by a camera at the origin facing +x.
fn seen(person: &str, t: Stamp, x: f64, y: f64, heading: f64) -> Observation {
    Observation::Detection(Detection {
        stamp: t,
        sensor_id: "cam".into(),
        sensor_pose: Pose::new(0.0, 0.0, 0.0),
        person_id: person.into(),
        bearing: y.atan2(x),
        range: Some(x.hypot(y)),
        body_yaw: Some(heading),
        confidence: 1.0,
    })
}

fn used(person: &str, t: Stamp, object: &str) -> Observation {
    Observation::Interaction(InteractionObs {
        stamp: t,
        sensor_id: "cam".into(),
        person_id: person.into(),
        target: InteractionTarget::Object(object.into()),
    })
}

fn robot(id: &str, t: Stamp, x: f64, y: f64) -> Observation {
    Observation::Robot(RobotObs { stamp: t, robot_id: id.into(), pose: Pose::new(x, y, 0.0), available: true })
}

#[test]
fn a_person_who_rides_the_lift_keeps_one_track_and_a_belief_over_both_levels() {
    let b = building();
    let mut engine = Engine::on_building(b.clone(), EngineSettings::default());
    let fridge = b.region_of_object(0, "fridge_1").unwrap();
    let sofa_up = b.region_of_object(1, "sofa_1").unwrap();
    assert_eq!(b.level_regions(1), 4..8);
    assert_eq!(engine.observe_on(0, used("p", 0.0, "fridge_1")), Some(Outcome::Updated));
    // On L1, from the fridge towards the lift.
    let toward_lift = (LIFT.1 - 2.0).atan2(LIFT.0 - 2.5);
    for (i, t) in (1..=4).enumerate() {
        let s = i as f64 / 3.0;
        let (x, y) = (2.5 + s * (LIFT.0 - 0.5 - 2.5), 2.0 + s * (LIFT.1 - 2.0));
        engine.observe_on(0, seen("p", f64::from(t), x, y, toward_lift));
    }
    let round = engine.round(4.0);
    let out = &round.beliefs[0];
    assert_eq!((out.person_id, out.level, out.last_region), ("p", 0, Some(fridge)));
    assert_eq!(out.belief.regions.len(), 8, "both levels' regions");
    let upstairs: f64 = out.belief.regions[4..].iter().map(|r| r.probability).sum();
    assert!(upstairs > 0.0 && upstairs < 1.0, "{upstairs}");
    // L2's sofa is reached through the lift: the walk to it, a ride, the walk on L2.
    let here = Point2::new(LIFT.0 - 0.5, LIFT.1);
    let sofa = &b.levels()[1].scenario;
    let sofa_local = sofa.region_of_object("sofa_1").unwrap();
    let goal = sofa.grid.center(sofa.goal_cell(sofa_local).unwrap());
    let lower_bound = nalgebra::distance(&here, &Point2::new(LIFT.0, LIFT.1))
        + BOARD_M
        + PER_LEVEL_M
        + nalgebra::distance(&Point2::new(LIFT.0, LIFT.1), &goal);
    let via_lift = out.belief.regions[sofa_up.index()].path_length_m.unwrap();
    assert!(via_lift >= lower_bound - 0.2 && via_lift <= lower_bound + 3.0, "{via_lift} vs ≥ {lower_bound}");

    // Seen next on L2 at the lift's door: the same track, now on L2; its motion starts
    // there (the jump from L1's last fix is no walk).
    engine.observe_on(1, seen("p", 6.0, LIFT.0 + 0.3, LIFT.1, 0.0));
    assert_eq!(engine.tracker().len(), 1);
    let track = engine.tracker().get("p").unwrap();
    assert_eq!((track.state.level(), track.last_region), (1, Some(fridge)));
    assert!(!track.fix.unwrap().moving, "no motion across levels");
    // Standing at the lift's door upstairs: a belief from there, on L2, at once.
    let round = engine.round(6.0);
    let out = &round.beliefs[0];
    assert_eq!((out.level, out.stamp), (1, 6.0));
    assert_eq!(
        out.belief.regions[sofa_up.index()].path_length_m,
        b.levels()[1].scenario.observe(&out.pose)[sofa_up.index() - 4].map(|o| o.length_m)
    );
    let toward_sofa = (6.5 - LIFT.1).atan2(10.5 - LIFT.0);
    for t in 7..=9 {
        let s = f64::from(t - 6) / 4.0;
        let (x, y) = (LIFT.0 + 0.3 + s * 3.0, LIFT.1 + s * 1.6);
        engine.observe_on(1, seen("p", f64::from(t), x, y, toward_sofa));
    }
    let round = engine.round(9.0);
    let out = &round.beliefs[0];
    assert_eq!(out.level, 1);
    let best = out.belief.regions.iter().max_by(|a, b| a.probability.total_cmp(&b.probability)).unwrap();
    assert_eq!(best.region, sofa_up, "walking to L2's sofa on L2");
    // An interaction on L2 resolves L2's object.
    engine.observe_on(1, used("p", 10.0, "sofa_1"));
    assert_eq!(engine.tracker().get("p").unwrap().last_region, Some(sofa_up));
}

#[test]
fn robots_are_placed_on_their_own_level_for_that_levels_share_of_the_belief() {
    let b = building();
    let mut engine = Engine::on_building(b.clone(), EngineSettings::default());
    for (id, level, x) in [("r1", 0, 3.0), ("r2", 1, 9.0)] {
        assert!(engine.robot_alive(id, true));
        engine.observe_on(level, robot(id, 0.0, x, 4.0));
    }
    engine.observe_on(0, used("p", 0.0, "fridge_1"));
    let heading = (LIFT.1 - 2.0).atan2(LIFT.0 - 3.0);
    engine.observe_on(0, seen("p", 1.0, 3.0, 2.0, heading));
    engine.observe_on(0, seen("p", 2.0, 4.0, 2.7, heading));
    let round = engine.round(2.0);
    let q: Vec<f64> = round.beliefs[0].belief.probabilities();
    let levels: Vec<(&str, usize)> = round.placements.iter().map(|p| (p.robot_id, p.level)).collect();
    assert_eq!(levels, [("r1", 0), ("r2", 1)], "each robot on its level, in id order");
    // r2, alone on L2, goes where Eq. 9 puts one robot for L2's share of the belief: the
    // candidate of L2 minimising Σ q_i · |c − centre_i| over L2's regions (the default,
    // Euclidean metric), found here by trying every candidate.
    let up = &b.levels()[1].scenario;
    let cost = |c: &Point2<f64>| -> f64 {
        (0..4).map(|i| q[4 + i] * nalgebra::distance(c, &up.region(RegionId(i as u32)).center)).sum()
    };
    let best = up.placement_candidates().iter().min_by(|a, b| cost(a).total_cmp(&cost(b))).unwrap();
    let r2 = &round.placements[1];
    assert!((cost(&r2.target) - cost(best)).abs() < 1e-9, "{:?} vs {best:?}", r2.target);
    assert!((r2.expected_distance_m - cost(best)).abs() < 1e-9);
    // The robot on L1 may stand by the person; the one on L2 serves them from another level.
    assert!(r2.people.iter().all(|(id, _)| *id == "p"));

    // A robot whose state is next on L1 is placed on L1.
    engine.observe_on(0, robot("r2", 3.0, 9.0, 4.0));
    engine.observe_on(0, seen("p", 3.0, 4.5, 3.0, heading));
    let round = engine.round(3.0);
    assert!(round.placements.iter().all(|p| p.level == 0), "{:?}", round.placements);
    assert_eq!(round.placements.len(), 2);
}

#[test]
fn an_observation_on_a_level_the_site_lacks_is_counted_not_taken() {
    let mut engine = Engine::on_building(building(), EngineSettings::default());
    assert_eq!(engine.observe_on(2, seen("p", 1.0, 3.0, 3.0, 0.0)), None);
    assert_eq!((engine.tracker().len(), engine.counters().unknown_level), (0, 1));
}

#[test]
fn a_new_id_at_the_lift_upstairs_takes_the_track_of_who_left_it_downstairs() {
    let b = building();
    let mut engine = Engine::on_building(b.clone(), EngineSettings::default());
    let fridge = b.region_of_object(0, "fridge_1").unwrap();
    // `a` uses the fridge on L1 and is last seen at the lift at t = 4; `x` stays on L1,
    // last seen at the lift at t = 2 (an earlier leaver); `y` is at the lift but seen
    // again after the new id appears upstairs.
    engine.observe_on(0, used("a", 0.0, "fridge_1"));
    engine.observe_on(0, seen("a", 3.0, 4.0, 3.0, 0.0));
    engine.observe_on(0, seen("a", 4.0, LIFT.0 - 0.5, LIFT.1, 0.0));
    engine.observe_on(0, seen("x", 2.0, LIFT.0 + 0.5, LIFT.1, 0.0));
    engine.observe_on(0, seen("y", 4.5, LIFT.0, LIFT.1 - 0.5, 0.0));
    engine.observe_on(0, seen("y", 40.0, LIFT.0, LIFT.1 - 0.5, 0.0));
    // Upstairs at the lift 1 s after `a` left it, 3 s after `x`: quicker than the ride
    // (5 m per level at 1.2 m/s, 4.2 s), so someone else.
    engine.observe_on(1, seen("soon", 5.0, LIFT.0 + 0.2, LIFT.1 - 0.3, 0.0));
    assert!(engine.round(5.0).handed_over.is_empty());
    // Upstairs, far from the lift: a new person, no hand-over.
    engine.observe_on(1, seen("far", 30.0, 10.0, 6.0, 0.0));
    // Upstairs at the lift 26 s after `a` left it: `a`, under L2's id.
    engine.observe_on(1, seen("L2-7", 30.0, LIFT.0 + 0.4, LIFT.1 + 0.3, 0.0));
    let round = engine.round(30.5);
    assert_eq!(round.handed_over, [("a".to_owned(), "L2-7".to_owned())]);
    let ids: Vec<&str> = engine.tracker().tracks().map(|t| t.person_id.as_str()).collect();
    assert_eq!(ids, ["L2-7", "far", "soon", "x", "y"], "`a` is `L2-7` now");
    let t = engine.tracker().get("L2-7").unwrap();
    assert_eq!((t.last_region, t.state.level()), (Some(fridge), 1));
    assert_eq!(engine.tracker().get("far").unwrap().last_region, None);
    assert_eq!(engine.counters().tracker.handed_over, 1);
    // Past the window, nobody is waited for: `x` left the lift at t = 2.
    engine.observe_on(1, seen("late", 200.0, LIFT.0, LIFT.1 + 0.5, 0.0));
    assert!(engine.round(200.5).handed_over.is_empty());
    assert!(engine.tracker().get("late").unwrap().last_region.is_none());
}

#[test]
fn without_handover_a_new_id_upstairs_is_a_new_person() {
    let settings = EngineSettings { handover: None, ..EngineSettings::default() };
    let mut engine = Engine::on_building(building(), settings);
    engine.observe_on(0, used("a", 0.0, "fridge_1"));
    engine.observe_on(0, seen("a", 4.0, LIFT.0 - 0.5, LIFT.1, 0.0));
    engine.observe_on(1, seen("b", 10.0, LIFT.0 + 0.4, LIFT.1, 0.0));
    assert!(engine.round(10.5).handed_over.is_empty());
    assert_eq!(engine.tracker().len(), 2);
}

#[test]
fn with_the_latency_objective_a_robot_upstairs_waits_for_who_comes_up_by_the_lift() {
    use foresight_engine::PlacementObjective;
    let b = building();
    let settings = EngineSettings { objective: PlacementObjective::site_default(), ..EngineSettings::default() };
    let mut engine = Engine::on_building(b.clone(), settings);
    assert!(engine.robot_alive("up", true));
    engine.observe_on(1, robot("up", 0.0, 1.5, 1.0));
    // `p` on L1 walks from the fridge to the lift: part of their belief is on L2.
    engine.observe_on(0, used("p", 0.0, "fridge_1"));
    let heading = (LIFT.1 - 2.0).atan2(LIFT.0 - 3.0);
    engine.observe_on(0, seen("p", 1.0, 3.0, 2.0, heading));
    engine.observe_on(0, seen("p", 2.0, 4.0, 2.7, heading));
    let round = engine.round(2.0);
    let q = round.beliefs[0].belief.probabilities();
    let upstairs: f64 = q[4..].iter().sum();
    assert!(upstairs > 0.05, "{upstairs}");
    // The robot on L2 is placed, for `p`, at a goal of L2's (nobody is on L2 to follow):
    // one of L2's regions' goals, the way the latency objective waits.
    let up = &b.levels()[1].scenario;
    let [placed] = &round.placements[..] else { panic!("{:?}", round.placements) };
    assert_eq!((placed.robot_id, placed.level), ("up", 1));
    assert_eq!(placed.people.iter().map(|(id, _)| *id).collect::<Vec<_>>(), ["p"]);
    let latency = placed.expected_latency_s.unwrap();
    assert!(latency.is_finite() && latency >= 0.0, "{latency}");
    let cell = up.grid.cell_at(placed.target).unwrap();
    assert!(up.grid.is_free(cell), "{:?}", placed.target);
    let goals: Vec<Point2<f64>> = (0..4).map(|r| up.grid.center(up.goal_cell(RegionId(r)).unwrap())).collect();
    let at_goal = goals.iter().any(|g| nalgebra::distance(g, &placed.target) < 1e-9);
    assert!(at_goal, "{:?} is none of L2's goals {goals:?}", placed.target);
}

/// A round's placement of one robot, owned: robot, level, target, latency, people served.
type Placed = (String, usize, Point2<f64>, Option<f64>, Vec<String>);

/// `p` has just used the fridge on L1 and waits for a robot there (serving arrivals); the
/// only robot, `up`, is on L2 at the far end, and the building's portal between them is a
/// `kind`. Returns the round's one placement.
fn the_robot_upstairs_for_an_arrival_downstairs(
    kind: PortalKind,
    lift_robots: foresight_engine::LiftRobots,
) -> (Placed, Arc<Building>) {
    use foresight_engine::PlacementObjective;
    let (levels, mut portals, model) =
        room_building(&[("L1", 0.0), ("L2", 4.0)], Point2::new(LIFT.0, LIFT.1), (BOARD_M, PER_LEVEL_M));
    portals[0].kind = kind;
    let b = Arc::new(Building::new(levels, portals, &model).unwrap());
    let settings =
        EngineSettings { objective: PlacementObjective::site_default(), lift_robots, ..EngineSettings::default() };
    let mut engine = Engine::on_building(b.clone(), settings);
    assert!(engine.robot_alive("up", true));
    engine.observe_on(1, robot("up", 0.0, 10.5, 4.0));
    engine.observe_on(0, seen("p", 1.0, 2.2, 1.5, 0.0));
    engine.observe_on(0, used("p", 1.0, "fridge_1"));
    let round = engine.round(1.0);
    let [p] = &round.placements[..] else { panic!("{:?}", round.placements) };
    let people = p.people.iter().map(|(id, _)| id.to_string()).collect();
    ((p.robot_id.to_owned(), p.level, p.target, p.expected_latency_s, people), b)
}

#[test]
fn with_the_latency_objective_a_robot_that_may_ride_the_lift_comes_down_to_serve_an_arrival() {
    use foresight_core::astar::astar;
    use foresight_engine::LiftRobots;
    let rider = LiftRobots::Named(["up".to_owned()].into());
    let ((robot_id, level, target, latency, people), b) =
        the_robot_upstairs_for_an_arrival_downstairs(PortalKind::Lift, rider);
    let down = &b.levels()[0].scenario;
    let fridge = down.region_of_object("fridge_1").unwrap();
    let goal = down.goal_cell(fridge).unwrap();
    assert_eq!((robot_id.as_str(), level), ("up", 0), "sent down to L1");
    assert_eq!(target, down.grid.center(goal), "to the fridge's region, where `p` waits");
    assert_eq!(people, ["p"]);
    // Its latency is its drive there at 1 m/s: to the lift on L2, the ride (10 + 5 m of
    // walking at 1.2 m/s: 12.5 s), and from the lift to the goal on L1. The drives by A*.
    let lift = down.start_cell(Point2::new(LIFT.0, LIFT.1)).unwrap();
    let start = down.start_cell(Point2::new(10.5, 4.0)).unwrap();
    let drive_m = astar(&down.grid, start, lift).unwrap().0 + astar(&down.grid, lift, goal).unwrap().0;
    let want_s = drive_m + (BOARD_M + PER_LEVEL_M) / foresight_core::building::WALKING_SPEED_MPS;
    let got_s = latency.unwrap();
    assert!((got_s - want_s).abs() < 0.01, "{got_s} s, by hand {want_s} s");
}

#[test]
fn a_robot_that_may_not_ride_or_has_only_stairs_stays_on_its_level() {
    use foresight_engine::LiftRobots;
    for (kind, riders) in [
        (PortalKind::Lift, LiftRobots::Nobody),
        (PortalKind::Lift, LiftRobots::Named(["other".to_owned()].into())),
        (PortalKind::Stairs, LiftRobots::Everyone),
    ] {
        let ((_, level, target, latency, people), _) =
            the_robot_upstairs_for_an_arrival_downstairs(kind, riders.clone());
        // Nothing it can serve: it keeps its place on L2, serving nobody.
        assert_eq!((level, target), (1, Point2::new(10.5, 4.0)), "{kind:?}, {riders:?}");
        assert!(people.is_empty() && latency == Some(0.0), "{people:?} {latency:?}");
    }
}

/// The latency objective with every robot allowed to ride the lift.
fn everyone_rides() -> EngineSettings {
    use foresight_engine::{LiftRobots, PlacementObjective};
    EngineSettings {
        objective: PlacementObjective::site_default(),
        lift_robots: LiftRobots::Everyone,
        ..EngineSettings::default()
    }
}

#[test]
fn a_level_with_people_keeps_one_robot_the_others_may_ride_away() {
    // `p` waits at L1's fridge; `q` stands on L2. Every robot may ride.
    let settings = everyone_rides();
    let placed = |robots: &[&str]| {
        let mut engine = Engine::on_building(building(), settings.clone());
        for &id in robots {
            assert!(engine.robot_alive(id, true));
            engine.observe_on(1, robot(id, 0.0, 10.5, 4.0));
        }
        engine.observe_on(0, seen("p", 1.0, 2.2, 1.5, 0.0));
        engine.observe_on(0, used("p", 1.0, "fridge_1"));
        engine.observe_on(1, seen("q", 1.0, 9.0, 6.0, 0.0));
        let round = engine.round(1.0);
        round.placements.iter().map(|p| (p.robot_id.to_owned(), p.level)).collect::<Vec<_>>()
    };
    // Alone on L2, where `q` is, the robot stays on L2.
    assert_eq!(placed(&["a"]), [("a".to_owned(), 1)]);
    // With a second robot there, the first (lowest id) keeps L2 and the second goes down.
    assert_eq!(placed(&["a", "b"]), [("a".to_owned(), 1), ("b".to_owned(), 0)]);
}

#[test]
fn a_person_known_only_by_an_interaction_keeps_no_robot_on_a_level() {
    // `p` waits at L2's fridge; `r` used L1's sofa and has not been seen (no fix: no
    // forecast, and no level yet). The one robot, on L1, may ride: nobody on L1 needs it
    // kept, so it goes up to `p`.
    let settings = everyone_rides();
    let mut engine = Engine::on_building(building(), settings);
    assert!(engine.robot_alive("a", true));
    engine.observe_on(0, robot("a", 0.0, 10.5, 4.0));
    engine.observe_on(1, seen("p", 1.0, 2.2, 1.5, 0.0));
    engine.observe_on(1, used("p", 1.0, "fridge_1"));
    engine.observe_on(0, used("r", 1.0, "sofa_1"));
    let round = engine.round(1.0);
    let placed: Vec<(&str, usize)> = round.placements.iter().map(|p| (p.robot_id, p.level)).collect();
    assert_eq!(placed, [("a", 1)]);
}
