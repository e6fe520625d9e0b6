//! A building of three levels (the tests' room three times, a lift in its middle) served
//! by one engine, and split over two (L1; L2 and L3) that exchange what each round gives
//! the other (`Round::peers`): the same inputs give the same beliefs, bit for bit, and the
//! same placements once the other's round has come, with Eq. 9 and the latency objective;
//! a person who rides the lift is handed over by id and by the lift's exit.

mod common;

use common::{seen, used};
use foresight_core::building::{Building, BuildingLevel, Portal};
use foresight_core::geometry::Pose;
use foresight_core::model::InteractionModel;
use foresight_core::tracking::{Observation, RobotObs, Stamp};
use foresight_engine::{Engine, EngineSettings, LatencyObjective, PeerRound, PlacementObjective, Round};
use foresight_testkit::room_building;
use nalgebra::Point2;
use std::collections::BTreeMap;
use std::sync::Arc;

const LIFT: Point2<f64> = Point2::new(6.0, 4.0);

fn parts() -> (Vec<BuildingLevel>, Vec<Portal>, InteractionModel) {
    room_building(&[("L1", 0.0), ("L2", 4.0), ("L3", 8.0)], LIFT, (10.0, 5.0))
}

fn whole() -> Arc<Building> {
    let (levels, portals, model) = parts();
    Arc::new(Building::new(levels, portals, &model).unwrap())
}

/// The two partitions, each with the other's tables.
fn split() -> [Arc<Building>; 2] {
    let make = |owned: &[usize]| {
        let (levels, portals, model) = parts();
        Building::partition(levels, portals, &model, owned).unwrap()
    };
    let (mut a, mut b) = (make(&[0]), make(&[1, 2]));
    a.add_tables(&b.level_tables(1).unwrap()).unwrap();
    a.add_tables(&b.level_tables(2).unwrap()).unwrap();
    b.add_tables(&a.level_tables(0).unwrap()).unwrap();
    [Arc::new(a), Arc::new(b)]
}

fn robot(id: &str, t: Stamp, x: f64, y: f64) -> Observation {
    Observation::Robot(RobotObs { stamp: t, robot_id: id.into(), pose: Pose::new(x, y, 0.0), available: true })
}

/// What is seen at `t`, each with its level: `p` walks from the fridge on L1 to the lift
/// and leaves L2 from it by the same id; `u2` walks from the sofa on L2 to the lift and
/// comes out on L1 as `u1`; `q` walks about L3; three robots, one per level.
fn inputs(t: u32) -> Vec<(usize, Observation)> {
    let s = f64::from(t);
    let mut out = vec![(0, robot("r1", s, 2.0, 6.0)), (1, robot("r2", s, 10.0, 2.0)), (2, robot("r3", s, 3.0, 3.0))];
    let toward = |from: Point2<f64>, to: Point2<f64>, k: f64| from + (to - from) * k;
    let yaw = |from: Point2<f64>, to: Point2<f64>| (to.y - from.y).atan2(to.x - from.x);
    let (fridge, sofa, near_lift) = (Point2::new(2.0, 2.0), Point2::new(10.0, 6.0), Point2::new(5.5, 3.8));
    match t {
        0 => {
            out.push((0, used("p", s, "fridge_1")));
            out.push((1, used("u2", s, "sofa_1")));
            out.push((2, used("q", s, "table_1")));
        }
        1..=5 => {
            let k = f64::from(t) / 5.0;
            out.push((0, seen("p", s, toward(fridge, near_lift, k), yaw(fridge, near_lift))));
            out.push((1, seen("u2", s, toward(sofa, LIFT, k), yaw(sofa, LIFT))));
        }
        20..=24 => {
            let k = f64::from(t - 20) / 4.0;
            let to = Point2::new(2.0, 6.0);
            out.push((1, seen("p", s, toward(LIFT, to, k * 0.8 + 0.1), yaw(LIFT, to))));
        }
        30..=33 => {
            let k = f64::from(t - 30) / 3.0;
            let to = Point2::new(10.0, 1.8);
            out.push((0, seen("u1", s, toward(Point2::new(6.3, 4.2), to, k * 0.7), yaw(LIFT, to))));
        }
        _ => {}
    }
    if (1..=33).contains(&t) {
        let to = Point2::new(10.0, 6.0);
        out.push((2, seen("q", s, toward(Point2::new(9.0, 2.0), to, f64::from(t) / 40.0), 1.2)));
    }
    out
}

type Beliefs = BTreeMap<String, (u64, usize, Vec<u64>)>;
type Placements = BTreeMap<String, (usize, [u64; 3])>;

fn beliefs(round: &Round<'_>, into: &mut Beliefs) {
    for b in &round.beliefs {
        let bits = b.belief.probabilities().iter().map(|p| p.to_bits()).collect();
        into.insert(b.person_id.to_owned(), (b.stamp.to_bits(), b.level, bits));
    }
}

fn placements(round: &Round<'_>, into: &mut Placements) {
    for p in &round.placements {
        let latency = p.expected_latency_s.unwrap_or(-1.0);
        into.insert(p.robot_id.to_owned(), (p.level, [p.target.x.to_bits(), p.target.y.to_bits(), latency.to_bits()]));
    }
}

/// Gives `engine` what the other's round told.
fn deliver(engine: &mut Engine, from: &str, peers: PeerRound, now: Stamp) {
    for c in &peers.claims {
        engine.release(c);
    }
    for h in peers.handoffs {
        engine.take_handoff(h);
    }
    engine.set_peer_people(from, peers.people, now);
}

/// Runs the inputs through one engine and through the two partitions; asserts at every
/// second that the beliefs are the same and the placements too (the partitions' second
/// round of the second, once each has the other's first). Returns the hand-overs seen.
fn one_and_two(settings: EngineSettings) -> (Vec<(String, String)>, u64, u64) {
    let mut one = Engine::on_building(whole(), settings.clone());
    let [a, b] = split();
    let mut two = [Engine::on_building(a, settings.clone()), Engine::on_building(b, settings)];
    for e in std::iter::once(&mut one).chain(two.iter_mut()) {
        for r in ["r1", "r2", "r3"] {
            assert!(e.robot_lease(r, 5.0));
        }
    }
    let (mut handed_over, mut claims, mut compared) = (Vec::new(), 0, 0);
    for t in 0..=40 {
        let now = f64::from(t);
        for (level, o) in inputs(t) {
            one.observe_on(level, o.clone());
            two[usize::from(level > 0)].observe_on(level, o);
        }
        let (mut want_b, mut want_p) = (Beliefs::new(), Placements::new());
        let round = one.round(now);
        beliefs(&round, &mut want_b);
        placements(&round, &mut want_p);
        handed_over.extend(round.handed_over.clone());
        let (mut got_b, mut got_p) = (Beliefs::new(), Placements::new());
        let mut told = Vec::new();
        for e in &mut two {
            let round = e.round(now);
            beliefs(&round, &mut got_b);
            handed_over.extend(round.handed_over.clone());
            claims += round.peers.claims.len() as u64;
            told.push(round.peers.clone());
        }
        assert_eq!(got_b, want_b, "beliefs at {t}");
        let [to_b, to_a]: [PeerRound; 2] = told.try_into().unwrap();
        deliver(&mut two[0], "B", to_a, now);
        deliver(&mut two[1], "A", to_b, now);
        for e in &mut two {
            placements(&e.round(now), &mut got_p);
        }
        assert_eq!(got_p, want_p, "placements at {t}");
        compared += want_p.len() as u64;
    }
    let taken = two.iter().map(|e| e.counters().handoffs_taken).sum::<u64>();
    assert!(compared > 60, "robots were placed at most seconds ({compared})");
    assert_eq!(claims, 2, "p claimed by B, u2 by A");
    (handed_over, taken, two[0].counters().released + two[1].counters().released)
}

#[test]
fn two_predictors_believe_and_place_as_one_with_eq9() {
    let (handed_over, taken, released) = one_and_two(EngineSettings::default());
    // u2 → u1 once in the one engine, once in A.
    assert_eq!(handed_over, vec![("u2".to_owned(), "u1".to_owned()); 2]);
    assert!(taken >= 2, "p and u2 handed off ({taken})");
    assert_eq!(released, 2);
}

#[test]
fn two_predictors_believe_and_place_as_one_with_the_latency_objective() {
    let latency = PlacementObjective::Latency(LatencyObjective::default());
    let (handed_over, _, released) = one_and_two(EngineSettings { objective: latency, ..EngineSettings::default() });
    assert_eq!(handed_over.len(), 2);
    assert_eq!(released, 2);
}

#[test]
fn a_partition_takes_no_input_and_no_handoff_of_a_level_it_does_not_own() {
    let [a, _] = split();
    let mut engine = Engine::on_building(a, EngineSettings::default());
    assert_eq!(engine.observe_on(1, seen("p", 0.0, Point2::new(3.0, 3.0), 0.0)), None);
    assert_eq!(engine.counters().not_owned_level, 1);
    assert!(engine.tracker().is_empty());
    // Its own person by the lift is handed off; another predictor's hand-off of a person on
    // its own level is refused.
    engine.observe_on(0, seen("p", 1.0, Point2::new(5.5, 4.0), 0.0));
    let round = engine.round(1.0);
    let h = round.peers.handoffs[0].clone();
    assert_eq!((h.person_id.as_str(), h.level), ("p", 0));
    assert!(engine.round(1.5).peers.handoffs.is_empty(), "sent again only when the track changes");
    assert!(!engine.take_handoff(h));
    assert_eq!(engine.counters().handoffs_refused, 1);
}
