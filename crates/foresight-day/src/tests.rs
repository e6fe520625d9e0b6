//! Hand-built corridors with scripted days: latencies computed by hand, invariants
//! between policies, determinism.

use crate::plan::{days, robot_id, Day, DaySettings, PersonDay, Segment};
use crate::report::{bootstrap, quantile, PolicySummary};
use crate::route::advance;
use crate::sim::{run, run_service, Policy, Service, DAY_START};
use foresight_core::filter::FilterParams;
use foresight_core::geometry::{Footprint, Pose};
use foresight_core::grid::OccupancyGrid;
use foresight_core::model::{InteractionModel, TransitionCounts};
use foresight_core::objects::SemanticObject;
use foresight_core::scenario::{Scenario, Settings};
use foresight_core::tracking::{Observation, Stamp};
use foresight_core::trajectory::{TimedPose, Trajectory};
use foresight_eval::behaviour::Behaviour;
use nalgebra::Point2;

/// A 20 m × 2 m corridor (0.1 m cells, walls around, robots 0.3 m in radius), object `a`
/// at x = 1.5 and `b` at x = 18.5, both on y = 1.05.
fn corridor() -> Scenario {
    corridor_of(&[("a_1", "a", 1.5), ("b_1", "b", 18.5)], ab_counts())
}

/// The corridor with these objects (id, class, x) and a model of these counts.
fn corridor_of(objects: &[(&str, &str, f64)], counts: TransitionCounts) -> Scenario {
    let (w, h) = (200usize, 21usize);
    let grid = OccupancyGrid::walled(w, h, 0.1, 0.3).unwrap();
    let object = |id: &str, class: &str, x: f64| SemanticObject {
        id: id.into(),
        class: class.into(),
        footprint: Footprint { center: Point2::new(x, 1.05), yaw: 0.0, width: 0.4, depth: 0.4 },
        z_range: None,
    };
    let classes: Vec<&str> = objects.iter().map(|o| o.1).collect();
    let model = InteractionModel::new(&counts, 1.0, classes).unwrap();
    let objects = objects.iter().map(|&(id, class, x)| object(id, class, x)).collect();
    Scenario::build(grid, objects, model, Settings::default()).unwrap()
}

fn ab_counts() -> TransitionCounts {
    let mut c = TransitionCounts::new();
    c.add("a", "b", 1);
    c.add("b", "a", 1);
    c
}

/// A straight walk along y = 1.05 from `x0` to `x1` at 1 m/s, a pose per second.
fn straight(x0: f64, x1: f64, goal_object: usize) -> Trajectory {
    let n = (x1 - x0).abs().round() as usize;
    let dir = (x1 - x0).signum();
    let poses = (0..=n)
        .map(|i| TimedPose {
            t: i as f64,
            pose: Pose::new(x0 + dir * i as f64, 1.05, if dir > 0.0 { 0.0 } else { std::f64::consts::PI }),
        })
        .collect();
    Trajectory { id: "p".into(), start_object: Some(0), goal_object, poses }
}

/// One person: at `a` until 10 s, walks to `b` (x 2.05 → 18.05 in 16 s), stays there.
/// One robot starting at `robot_x`.
fn scripted(robot_x: f64, robot_speed_mps: f64) -> Day {
    let scenario = std::sync::Arc::new(corridor());
    let settings = DaySettings { people: 1, robots: 1, duration_s: 100.0, robot_speed_mps, ..DaySettings::default() };
    let people = vec![PersonDay {
        id: "person_000".into(),
        walking_speed_mps: 1.0,
        segments: vec![
            Segment::Dwell { start_s: 0.0, end_s: 10.0, object: 0 },
            Segment::Walk { start_s: 10.0, trajectory: straight(2.05, 18.05, 1), goal_object: 1 },
            Segment::Dwell { start_s: 26.0, end_s: 100.0, object: 1 },
        ],
    }];
    let free = scenario.grid.free_cells().map(|c| scenario.grid.center(c)).collect();
    Day { scenario, settings, people, robot_starts: vec![Point2::new(robot_x, 1.05)], free }
}

/// Sends robot 0 to `target` from `depart_s` on (no target before).
struct Scripted {
    target: Point2<f64>,
    depart_s: f64,
}

impl Service for Scripted {
    fn observe(&mut self, _: Observation) {}
    fn robot_alive(&mut self, _: &str) {}
    fn round(&mut self, now: Stamp) -> Vec<(String, Point2<f64>)> {
        if now - DAY_START >= self.depart_s {
            vec![(robot_id(0), self.target)]
        } else {
            Vec::new()
        }
    }
}

/// The zone's near edge on the corridor's axis: the goal region's box less `zone_m`.
fn zone_edge(day: &Day) -> f64 {
    day.scenario.region(day.goal_region(1)).bbox.min.x - day.settings.zone_m
}

/// The first step (0.25 s) at or after `t`.
fn step_up(t: f64) -> f64 {
    (t / 0.25 - 1e-9).ceil() * 0.25
}

#[test]
fn a_robot_that_comes_late_is_timed_from_the_persons_zone_entry() {
    // Robot at x = 1.05 leaves for b at t = 20 s at 2 m/s; the person reaches the zone
    // at 10 + (edge - 2.05) s, the robot at 20 + (edge - 1.05) / 2 s.
    let day = scripted(1.05, 2.0);
    let edge = zone_edge(&day);
    let person = step_up(10.0 + (edge - 2.05));
    let robot = step_up(20.0 + (edge - 1.05) / 2.0);
    assert!(robot > person, "the script must make the robot late ({robot} vs {person})");
    let out = run_service(&day, &mut Scripted { target: Point2::new(18.05, 1.05), depart_s: 20.0 });
    assert_eq!(out.arrivals.len(), 1, "{out:?}");
    let a = out.arrivals[0];
    assert!(a.served);
    assert!((a.entry_s - person).abs() <= 0.25 + 1e-9, "entry {} vs {person}", a.entry_s);
    assert!((a.latency_s - (robot - person)).abs() <= 0.5 + 1e-9, "latency {} vs {}", a.latency_s, robot - person);
    assert_eq!(a.lead_s, -a.latency_s);
    // It drove from x = 1.05 to 18.05 (the target cell's centre), 17 m.
    assert!((out.robot_m - 17.0).abs() < 0.15, "{}", out.robot_m);
}

#[test]
fn a_robot_already_waiting_serves_at_once_with_its_lead() {
    // Robot at x = 12.05 leaves at once at 1 m/s: in the zone at edge - 12.05 s, long
    // before the person (10 + edge - 2.05 s).
    let day = scripted(12.05, 1.0);
    let edge = zone_edge(&day);
    let person = step_up(10.0 + (edge - 2.05));
    let robot = step_up(edge - 12.05);
    let out = run_service(&day, &mut Scripted { target: Point2::new(18.05, 1.05), depart_s: 0.0 });
    assert_eq!(out.arrivals.len(), 1);
    let a = out.arrivals[0];
    assert_eq!(a.latency_s, 0.0);
    assert!((a.lead_s - (person - robot)).abs() <= 0.5 + 1e-9, "lead {} vs {}", a.lead_s, person - robot);
    let s = PolicySummary::of(&out, 1);
    assert_eq!((s.arrivals, s.served_at_once, s.mean_latency_s, s.unserved), (1, 1.0, 0.0, 0));
}

#[test]
fn an_arrival_nobody_serves_is_counted_until_the_person_walks_on() {
    // No robot ever moves (parked at x = 10.05, 6 m from either zone): the person enters
    // b's zone, stays until 60 s, then walks back to a.
    let mut day = scripted(10.05, 1.0);
    day.people[0].segments[2] = Segment::Dwell { start_s: 26.0, end_s: 60.0, object: 1 };
    day.people[0].segments.push(Segment::Walk { start_s: 60.0, trajectory: straight(18.05, 2.05, 0), goal_object: 0 });
    day.people[0].segments.push(Segment::Dwell { start_s: 76.0, end_s: 100.0, object: 0 });
    let edge = zone_edge(&day);
    let person = step_up(10.0 + (edge - 2.05));
    let out = run_service(&day, &mut Scripted { target: Point2::new(10.05, 1.05), depart_s: 1e9 });
    assert_eq!(out.arrivals.len(), 1, "{out:?}");
    let a = out.arrivals[0];
    assert!(!a.served);
    assert!((a.latency_s - (60.0 - person)).abs() <= 0.25 + 1e-9, "{} vs {}", a.latency_s, 60.0 - person);
    assert_eq!(out.open_at_end, 1, "the walk back to a is still waiting when the day ends");
}

/// Days on the corridor drawn from the a ⇄ b behaviour.
fn corridor_days(people: usize, robots: usize, seed: u64) -> Day {
    let settings = DaySettings {
        people,
        robots,
        duration_s: 900.0,
        robot_speed_mps: 2.0,
        dwell_s: (20.0, 60.0),
        seed,
        ..DaySettings::default()
    };
    days(corridor(), &Behaviour::new(&ab_counts()), &[settings]).unwrap().pop().unwrap()
}

#[test]
fn the_oracle_is_never_slower_than_parking_on_the_prior() {
    // Parked on the prior, one robot sits between the ends or at one of them: half the
    // arrivals or more wait; the oracle drives to each walker's true goal at twice the
    // walking speed.
    let day = corridor_days(1, 1, 3);
    let walks = day.people[0].segments.iter().filter(|s| matches!(s, Segment::Walk { .. })).count();
    assert!(walks >= 5, "{walks} walks");
    let (oracle, fixed) = (run(&day, Policy::Oracle), run(&day, Policy::Static));
    let (o, s) = (PolicySummary::of(&oracle, 1), PolicySummary::of(&fixed, 1));
    assert_eq!(o.arrivals + o.open_at_end, walks);
    assert_eq!(s.arrivals + s.open_at_end, walks);
    assert!(o.mean_latency_s <= s.mean_latency_s, "oracle {} vs static {}", o.mean_latency_s, s.mean_latency_s);
    assert!(o.served_at_once >= 0.5, "{o:?}");
    assert!(s.served_at_once <= 0.5 + 1e-9, "{s:?}");
}

#[test]
fn a_day_is_the_same_for_the_same_seed_and_another_for_another() {
    let a = run(&corridor_days(2, 2, 5), Policy::Filter);
    let b = run(&corridor_days(2, 2, 5), Policy::Filter);
    assert_eq!(a, b);
    let c = run(&corridor_days(2, 2, 6), Policy::Filter);
    assert_ne!(a.arrivals, c.arrivals);
}

#[test]
fn more_people_keep_the_first_peoples_days() {
    let two = corridor_days(2, 1, 7);
    let three = corridor_days(3, 3, 7);
    assert_eq!(two.people[..], three.people[..2]);
    assert_eq!(two.robot_starts[..], three.robot_starts[..1]);
}

#[test]
fn quantiles_are_nearest_rank_and_bootstrap_of_a_constant_is_that_constant() {
    let v = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0];
    assert_eq!((quantile(&v, 0.5), quantile(&v, 0.9), quantile(&v, 1.0)), (5.0, 9.0, 10.0));
    assert!(quantile(&[], 0.5).is_nan());
    let ci = bootstrap(&[3.0; 20], 1);
    assert_eq!(ci.mean_latency_s, [3.0, 3.0]);
    let ci = bootstrap(&v, 1);
    assert!(ci.mean_latency_s[0] < 5.5 && 5.5 < ci.mean_latency_s[1], "{ci:?}");
}

#[test]
fn robots_drive_their_route_and_count_the_metres() {
    let mut p = Point2::new(0.0, 0.0);
    let mut route = vec![Point2::new(1.0, 0.0), Point2::new(1.0, 1.0)];
    assert_eq!(advance(&mut p, &mut route, 0.5), 0.5);
    assert_eq!((p, route.len()), (Point2::new(0.5, 0.0), 2));
    assert!((advance(&mut p, &mut route, 1.0) - 1.0).abs() < 1e-12);
    assert!((p - Point2::new(1.0, 0.5)).norm() < 1e-12 && route.len() == 1);
    assert!((advance(&mut p, &mut route, 5.0) - 0.5).abs() < 1e-12);
    assert!(route.is_empty());
}

#[test]
fn bad_settings_are_named() {
    let bad = DaySettings { round_s: 0.3, ..DaySettings::default() };
    let e = bad.validate().unwrap_err().to_string();
    assert!(e.contains("round_s"), "{e}");
    let bad = DaySettings { false_rate: 1.5, ..DaySettings::default() };
    assert!(bad.validate().unwrap_err().to_string().contains("false_rate"));
    let bad = DaySettings { walking_speed_mps: (1.4, 0.8), ..DaySettings::default() };
    assert!(bad.validate().unwrap_err().to_string().contains("walking_speed_mps"));
    let filter = FilterParams { outlier_weight: 2.0, ..FilterParams::default() };
    let bad = DaySettings { filter, ..DaySettings::default() };
    assert!(bad.validate().unwrap_err().to_string().starts_with("filter.outlier_weight"));
}

/// The day's `filter` settings are what the filter policy's engine runs: the defaults
/// spelled out give the same day, a filter that ignores every observation (w = 1: its
/// belief is the prior) another one; the paper's policy does not read them.
#[test]
fn the_filter_policy_runs_the_days_filter_parameters() {
    // Three rooms on one corridor, so that the belief decides where a robot waits.
    let mut counts = TransitionCounts::new();
    for (from, to) in [("a", "b"), ("a", "c"), ("b", "a"), ("b", "c"), ("c", "a"), ("c", "b")] {
        counts.add(from, to, 1);
    }
    let objects = [("a_1", "a", 1.5), ("b_1", "b", 10.0), ("c_1", "c", 18.5)];
    let with = |filter: FilterParams| {
        let settings = DaySettings {
            people: 2,
            robots: 1,
            duration_s: 900.0,
            dwell_s: (20.0, 60.0),
            filter,
            seed: 5,
            ..DaySettings::default()
        };
        days(corridor_of(&objects, counts.clone()), &Behaviour::new(&counts), &[settings]).unwrap().pop().unwrap()
    };
    let default = run(&with(FilterParams::default()), Policy::Filter);
    let spelled = FilterParams { heading_exponent: 3.0, ..FilterParams::default() };
    assert_eq!(default, run(&with(spelled), Policy::Filter));
    let blind = FilterParams { outlier_weight: 1.0, ..FilterParams::default() };
    assert_ne!(default, run(&with(blind), Policy::Filter));
    assert_eq!(run(&with(blind), Policy::Paper), run(&with(FilterParams::default()), Policy::Paper));
}

#[test]
fn the_clairvoyant_robot_waits_at_the_walkers_goal_before_they_arrive() {
    // The scripted walk a → b (zone entered about 25 s in); the robot at x = 12.05 drives
    // at 1 m/s to b's goal point when it knows the schedule, and is there first.
    let day = scripted(12.05, 1.0);
    let out = run(&day, Policy::Clairvoyant);
    assert_eq!(out.arrivals.len(), 1, "{out:?}");
    let a = out.arrivals[0];
    assert!(a.served && a.latency_s == 0.0 && a.lead_s > 0.0, "{a:?}");
}

#[test]
fn latency_placement_is_no_slower_than_following_on_the_corridor() {
    // One robot for two people walking a ⇄ b: the latency objective (on the filter's
    // belief) against the reactive robot, and the clairvoyant reference below both.
    for seed in [3, 4] {
        let day = corridor_days(2, 1, seed);
        let m = |p: Policy| PolicySummary::of(&run(&day, p), 1).mean_latency_s;
        let (latency, reactive, clairvoyant) = (m(Policy::Latency), m(Policy::Reactive), m(Policy::Clairvoyant));
        assert!(latency <= reactive, "seed {seed}: latency {latency} vs reactive {reactive}");
        assert!(clairvoyant <= latency + 1e-9, "seed {seed}: clairvoyant {clairvoyant} vs latency {latency}");
    }
}

/// Each person walks at their own mean speed, drawn in the settings' range: a walk's
/// length over its moving time is that speed (the per-second factor's mean is 1: normal
/// around 1, clamped symmetrically), and the people of one day differ.
#[test]
fn people_walk_at_their_own_drawn_speeds() {
    let settings = DaySettings {
        people: 6,
        robots: 1,
        duration_s: 900.0,
        dwell_s: (20.0, 30.0),
        walking_speed_mps: (0.8, 1.4),
        ..DaySettings::default()
    };
    let day = days(corridor(), &Behaviour::new(&ab_counts()), &[settings]).unwrap().pop().unwrap();
    let speeds: Vec<f64> = day.people.iter().map(|p| p.walking_speed_mps).collect();
    assert!(speeds.iter().all(|v| (0.8..=1.4).contains(v)), "{speeds:?}");
    let spread =
        speeds.iter().copied().fold(f64::NEG_INFINITY, f64::max) - speeds.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(spread > 0.1, "six people, one speed? {speeds:?}");
    for person in &day.people {
        let (mut metres, mut seconds) = (0.0, 0.0);
        for segment in &person.segments {
            let Segment::Walk { trajectory, .. } = segment else { continue };
            for w in trajectory.poses.windows(2) {
                let d = (w[1].pose.position() - w[0].pose.position()).norm();
                if d > 1e-9 {
                    metres += d;
                    seconds += w[1].t - w[0].t;
                }
            }
        }
        assert!(metres > 50.0, "{} walked {metres} m", person.id);
        let measured = metres / seconds;
        assert!(
            (measured / person.walking_speed_mps - 1.0).abs() < 0.05,
            "{}: drawn {} m/s, walked {measured} m/s",
            person.id,
            person.walking_speed_mps
        );
    }
}
