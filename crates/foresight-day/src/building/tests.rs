//! The building day on the tests' room twice, joined by a lift: routes and timing by hand,
//! and robots confined to a level without people against robots that may ride.

use super::sim::{self, run_building, BuildingPolicy};
use super::*;
use foresight_core::building::{BuildingLevel, Portal, PortalStop};
use foresight_core::model::InteractionModel;
use foresight_core::scenario::Scenario;
use foresight_testkit::{every_pair_twice, room};

const LIFT: Point2<f64> = Point2::new(6.0, 4.0);
/// The lift's costs, metres of walking: a ride of one level is 10 + 5 m, 12.5 s.
const RIDE_S: f64 = 15.0 / WALKING_SPEED_MPS;

/// The room's grid with these of its objects (ids; `plant_1`, a plant at (6, 7) of a class
/// nobody walks to or from), on a model of every class.
fn level_of(ids: &[&str]) -> Arc<Scenario> {
    let base = room();
    let mut objects = foresight_testkit::room_objects();
    let mut plant = objects[0].clone();
    (plant.id, plant.class, plant.footprint.center) = ("plant_1".into(), "plant".into(), Point2::new(6.0, 7.0));
    objects.push(plant);
    objects.retain(|o| ids.contains(&o.id.as_str()));
    Arc::new(Scenario::build(base.grid.clone(), objects, model(), base.settings).unwrap())
}

fn model() -> InteractionModel {
    InteractionModel::new(&every_pair_twice(), 1.0, ["bed", "refrigerator", "sofa", "table", "plant"]).unwrap()
}

/// Two levels of the room joined by a lift at (6, 4), with these objects each.
fn building(below: &[&str], above: &[&str]) -> Arc<Building> {
    let level = |name: &str, elevation, ids| BuildingLevel { name: name.into(), elevation, scenario: level_of(ids) };
    let lift = Portal {
        name: "lift".into(),
        kind: PortalKind::Lift,
        stops: vec![PortalStop { level: 0, position: LIFT }, PortalStop { level: 1, position: LIFT }],
        board_cost_m: 10.0,
        per_level_cost_m: 5.0,
    };
    let levels = vec![level("L1", 0.0, below), level("L2", 4.0, above)];
    Arc::new(Building::new(levels, vec![lift], &model()).unwrap())
}

fn settings(people: usize, robots: usize, hours: f64) -> DaySettings {
    DaySettings { people, robots, duration_s: hours * 3600.0, seed: 7, ..DaySettings::default() }
}

#[test]
fn a_walk_to_another_level_goes_through_the_lift_and_is_unseen_while_riding() {
    // The bed and the fridge below, the sofa and the table above.
    let b = building(&["bed_1", "fridge_1"], &["sofa_1", "table_1"]);
    let behaviour = Behaviour::new(&every_pair_twice());
    let day = BuildingDay::new(b.clone(), &behaviour, settings(8, 0, 1.0)).unwrap();
    let lift_cell = |l: usize| b.levels()[l].scenario.grid.center(b.levels()[l].scenario.start_cell(LIFT).unwrap());
    let mut crossed = 0;
    for person in &day.people {
        // The stretches follow one another, each walk as long as its route at the person's speed.
        for w in person.stretches.windows(2) {
            let end = match &w[0] {
                Stretch::Dwell { end_s, .. } => *end_s,
                Stretch::Walk { start_s, route, .. } => start_s + route.duration_s(person.walking_speed_mps),
            };
            assert!((end - w[1].start_s()).abs() < 1e-9, "{end} then {}", w[1].start_s());
        }
        for s in &person.stretches {
            let Stretch::Walk { start_s, route, goal } = s else { continue };
            let (goal_level, local) = b.region_level(*goal);
            let last = route.legs.last().unwrap();
            let goal_cell = b.levels()[goal_level].scenario.goal_cell(local).unwrap();
            assert_eq!(*last.points.last().unwrap(), b.levels()[goal_level].scenario.grid.center(goal_cell));
            if route.legs.len() == 1 {
                assert_eq!((route.ride_s, last.level), (0.0, goal_level));
                continue;
            }
            crossed += 1;
            let (first, second) = (&route.legs[0], &route.legs[1]);
            assert_eq!(route.ride_s, RIDE_S);
            assert_eq!(
                (*first.points.last().unwrap(), second.points[0]),
                (lift_cell(first.level), lift_cell(second.level))
            );
            assert_ne!(first.level, second.level);
            // Seen on the first level up to the lift, nowhere during the ride, then on the goal's.
            let at_lift = start_s + first.length_m() / person.walking_speed_mps;
            let at = |t: f64| person.at(&b, t).seen.map(|(l, _)| l);
            assert_eq!(at(at_lift - 0.1), Some(first.level));
            assert_eq!(at(at_lift + RIDE_S / 2.0), None);
            assert_eq!(at(at_lift + RIDE_S + 0.1), Some(second.level));
        }
    }
    assert!(crossed > 0, "some walks cross levels");
}

#[test]
fn a_robot_rides_the_lift_in_the_time_of_its_drives_and_the_ride() {
    let b = building(&["bed_1", "fridge_1"], &["sofa_1", "table_1"]);
    let s = &b.levels()[0].scenario;
    let mut rover = sim::Rover::at(1, Point2::new(10.5, 4.0));
    let target = Point2::new(1.5, 2.2);
    rover.retarget(&b, (0, target), 1.0, true);
    // By hand: to the lift on L2, 12.5 s in it, from the lift on L1, at 1 m/s (the cells'
    // paths, by A*).
    let cell = |p: Point2<f64>| s.start_cell(p).unwrap();
    let astar = |a, z| foresight_core::astar::astar(&s.grid, a, z).unwrap().0;
    let want_s = astar(cell(Point2::new(10.5, 4.0)), cell(LIFT)) + RIDE_S + astar(cell(LIFT), cell(target));
    let (mut t, dt) = (0.0, 0.25);
    while (rover.level, rover.position) != (0, s.grid.center(cell(target))) {
        rover.step(dt, 1.0);
        t += dt;
        assert!(t < 2.0 * want_s, "not there after {t} s");
    }
    assert!((t - want_s).abs() <= dt + 0.01, "there after {t} s, by hand {want_s} s");
    // A robot that may not ride keeps to its level.
    let mut stays = sim::Rover::at(1, Point2::new(10.5, 4.0));
    stays.retarget(&b, (0, target), 1.0, false);
    stays.step(100.0, 1.0);
    assert_eq!((stays.level, stays.position), (1, Point2::new(10.5, 4.0)));
}

#[test]
fn robots_upstairs_serve_the_people_downstairs_only_by_riding_the_lift() {
    // Everyone lives on L1; both robots start on L2, where only a plant is.
    let b = building(&["bed_1", "fridge_1", "sofa_1", "table_1"], &["plant_1"]);
    let behaviour = Behaviour::new(&every_pair_twice());
    let mut day = BuildingDay::new(b.clone(), &behaviour, settings(3, 2, 0.5)).unwrap();
    day.robot_starts = vec![(1, Point2::new(2.0, 6.0)), (1, Point2::new(10.0, 2.0))];
    let outcome = |policy| run_building(&day, policy);
    let (latency, lifts) = (outcome(BuildingPolicy::Latency), outcome(BuildingPolicy::LatencyLifts));
    let (reactive, reactive_lifts) = (outcome(BuildingPolicy::Reactive), outcome(BuildingPolicy::ReactiveLifts));
    let served = |o: &crate::sim::Outcome| o.arrivals.iter().filter(|a| a.served).count();
    assert!(latency.arrivals.len() > 5, "{}", latency.arrivals.len());
    // Robots that may not ride never reach anyone (the followers do not even move: nobody
    // moves on L2).
    assert_eq!((served(&latency), served(&reactive)), (0, 0));
    assert_eq!(reactive.robot_m, 0.0);
    // Riders come down: most arrivals are served, and the latency is lower.
    for (name, o) in [("latency-lifts", &lifts), ("reactive-lifts", &reactive_lifts)] {
        assert!(served(o) * 2 > o.arrivals.len(), "{name}: {} of {} served", served(o), o.arrivals.len());
        let mean =
            |o: &crate::sim::Outcome| o.arrivals.iter().map(|a| a.latency_s).sum::<f64>() / o.arrivals.len() as f64;
        assert!(mean(o) < mean(&latency), "{name}: {} s against {} s", mean(o), mean(&latency));
    }
    // The same day twice is the same day.
    let again = outcome(BuildingPolicy::LatencyLifts);
    assert_eq!(again.arrivals, lifts.arrivals);
}
