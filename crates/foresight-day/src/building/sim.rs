//! One policy on one building day: people seen on their levels, rounds every `round_s`,
//! robots driven (and carried by lifts) to their targets, arrivals timed per level.

use super::{route, BuildingDay, Traveller, Whereabouts};
use crate::plan::robot_id;
use crate::sim::{detection, interaction, Arrival, Outcome, DAY_START};
use foresight_core::building::{Building, BuildingDrives};
use foresight_core::filter::BeliefMethod;
use foresight_core::geometry::{Aabb, Pose};
use foresight_core::grid::Cell;
use foresight_core::placement::{ArrivalForecast, PersonReach, RobotStart, SiteTravel};
use foresight_core::regions::RegionId;
use foresight_core::tracking::{Observation, RobotObs};
use foresight_engine::{Engine, EngineSettings, LatencyObjective, LiftRobots, PlacementObjective};
use nalgebra::Point2;
use serde::Serialize;
use std::collections::VecDeque;

/// How the robots of a building day are placed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub enum BuildingPolicy {
    /// Each robot heads for the nearest moving person on its own level.
    Reactive,
    /// Each robot heads for the nearest moving person on its level, or, when nobody moves
    /// there, for the nearest by the lifts on another level.
    ReactiveLifts,
    /// The engine's latency objective (goal filter belief), each robot on its own level.
    Latency,
    /// The latency objective with every robot allowed to ride the lifts (`lift_robots`).
    LatencyLifts,
}

impl BuildingPolicy {
    pub const ALL: [BuildingPolicy; 4] = [
        BuildingPolicy::Reactive,
        BuildingPolicy::ReactiveLifts,
        BuildingPolicy::Latency,
        BuildingPolicy::LatencyLifts,
    ];

    pub fn name(self) -> &'static str {
        match self {
            BuildingPolicy::Reactive => "reactive",
            BuildingPolicy::ReactiveLifts => "reactive-lifts",
            BuildingPolicy::Latency => "latency",
            BuildingPolicy::LatencyLifts => "latency-lifts",
        }
    }

    /// Whether its robots may ride lifts.
    pub fn rides_lifts(self) -> bool {
        matches!(self, BuildingPolicy::ReactiveLifts | BuildingPolicy::LatencyLifts)
    }
}

/// A robot keeps its route while its target moves less than this, metres: a follower's
/// target moves every round, and each route is a search of the level.
const REPLAN_M: f64 = 2.0;

/// One move of a robot's route: drive to a point, or ride a lift for some seconds to a
/// point of another level.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Move {
    Drive(Point2<f64>),
    Ride { seconds: f64, level: usize, to: Point2<f64> },
}

/// A robot as the building day moves it.
pub(super) struct Rover {
    pub(super) level: usize,
    pub(super) position: Point2<f64>,
    moves: VecDeque<Move>,
    /// The level and cell its route ends at.
    target: Option<(usize, Cell)>,
    driven_m: f64,
}

impl Rover {
    /// A robot standing at `position` on `level`.
    pub(super) fn at(level: usize, position: Point2<f64>) -> Self {
        Self { level, position, moves: VecDeque::new(), target: None, driven_m: 0.0 }
    }

    /// At a lift's stop or in the lift: it takes no new target until it is out.
    fn riding(&self) -> bool {
        matches!(self.moves.front(), Some(Move::Ride { .. }))
    }

    /// Where the lift it waits for or rides lets it out: level and point.
    fn landing(&self) -> Option<(usize, Point2<f64>)> {
        match self.moves.front() {
            Some(&Move::Ride { level, to, .. }) => Some((level, to)),
            _ => None,
        }
    }

    /// `dt` seconds at `speed_mps` along its moves.
    pub(super) fn step(&mut self, dt: f64, speed_mps: f64) {
        let mut left_m = dt * speed_mps;
        while let Some(next) = self.moves.front_mut() {
            match next {
                Move::Drive(q) => {
                    let d = (*q - self.position).norm();
                    if d > left_m {
                        self.position += (*q - self.position) * (left_m / d);
                        self.driven_m += left_m;
                        return;
                    }
                    self.position = *q;
                    self.driven_m += d;
                    left_m -= d;
                    self.moves.pop_front();
                }
                Move::Ride { seconds, level, to } => {
                    // The ride takes this step's remaining time, whatever it is.
                    *seconds -= left_m / speed_mps;
                    if *seconds > 0.0 {
                        return;
                    }
                    left_m = -*seconds * speed_mps;
                    (self.level, self.position) = (*level, *to);
                    self.moves.pop_front();
                }
            }
        }
    }

    /// Sends it to `target` on `level` by the quickest route it may take, unless it already
    /// goes within [`REPLAN_M`] of there or rides a lift now; a target it cannot reach leaves
    /// it where it was going.
    pub(super) fn retarget(
        &mut self,
        b: &Building,
        (level, target): (usize, Point2<f64>),
        speed_mps: f64,
        rides: bool,
    ) {
        if self.riding() || (level != self.level && !rides) {
            return;
        }
        let (there, here) = (&b.levels()[level].scenario, &b.levels()[self.level].scenario);
        let (Some(goal), Some(from)) = (there.start_cell(target), here.start_cell(self.position)) else { return };
        let near =
            |(l, c): (usize, Cell)| l == level && (there.grid.center(c) - there.grid.center(goal)).norm() < REPLAN_M;
        if self.target.is_some_and(near) {
            return;
        }
        let Some(r) = route(b, (self.level, from), (level, goal), speed_mps, Traveller::Robot) else { return };
        let mut moves: VecDeque<Move> = VecDeque::new();
        for (i, leg) in r.legs.iter().enumerate() {
            if i > 0 {
                moves.push_back(Move::Ride { seconds: r.ride_s, level: leg.level, to: leg.points[0] });
            }
            moves.extend(leg.points.iter().map(|&p| Move::Drive(p)));
        }
        self.moves = moves;
        self.target = Some((level, goal));
    }
}

/// An arrival not served yet.
struct Open {
    stretch: usize,
    region: RegionId,
    entry_s: Option<f64>,
}

/// Runs `policy` on `day`.
pub fn run_building(day: &BuildingDay, policy: BuildingPolicy) -> Outcome {
    let b = &*day.building;
    let set = &day.settings;
    let steps = (set.duration_s / set.step_s).round() as usize;
    let per_round = (set.round_s / set.step_s).round().max(1.0) as usize;
    let mut engine = engine_for(day, policy);
    let mut rovers: Vec<Rover> = day.robot_starts.iter().map(|&(level, position)| Rover::at(level, position)).collect();
    for r in 0..rovers.len() {
        engine.robot_alive(&robot_id(r), true);
    }
    let zones: Vec<(usize, Aabb)> = b.regions().iter().map(|r| (b.region_level(r.id).0, r.bbox)).collect();
    let in_zone =
        |level: usize, p: Point2<f64>, g: usize| zones[g].0 == level && zones[g].1.distance_to(p) <= set.zone_m;
    let mut since: Vec<Vec<Option<f64>>> = vec![vec![None; zones.len()]; rovers.len()];
    let mut open: Vec<Option<Open>> = (0..day.people.len()).map(|_| None).collect();
    let mut opened: Vec<Option<usize>> = vec![None; day.people.len()];
    let mut last_stretch: Vec<Option<usize>> = vec![None; day.people.len()];
    let mut arrivals = Vec::new();
    for k in 0..=steps {
        let t = k as f64 * set.step_s;
        let stamp = DAY_START + t;
        let ats: Vec<Whereabouts> = day.people.iter().map(|p| p.at(b, t)).collect();
        for (r, rover) in rovers.iter().enumerate() {
            for (g, entered) in since[r].iter_mut().enumerate() {
                if in_zone(rover.level, rover.position, g) {
                    entered.get_or_insert(t);
                } else {
                    *entered = None;
                }
            }
        }
        for (i, at) in ats.iter().enumerate() {
            let person = &day.people[i];
            if let super::Stretch::Walk { goal, .. } = &person.stretches[at.stretch] {
                if opened[i] != Some(at.stretch) {
                    opened[i] = Some(at.stretch);
                    if let Some(o) = open[i].take() {
                        arrivals.push(unserved(i, &o, t));
                    }
                    open[i] = Some(Open { stretch: at.stretch, region: *goal, entry_s: None });
                }
            }
            let Some(o) = open[i].as_mut() else { continue };
            let g = o.region.index();
            let there = at.seen.is_some_and(|(level, pose)| in_zone(level, pose.position(), g));
            if o.entry_s.is_none() && (there || at.stretch != o.stretch) {
                o.entry_s = Some(t);
            }
            let Some(entry) = o.entry_s else { continue };
            if let Some(robot_entry) = since.iter().filter_map(|r| r[g]).min_by(f64::total_cmp) {
                let (latency_s, lead_s) = ((robot_entry - entry).max(0.0), entry - robot_entry);
                arrivals.push(Arrival { person: i, region: o.region, entry_s: entry, latency_s, lead_s, served: true });
                open[i] = None;
            }
        }
        observe_people(day, &mut engine, &ats, &mut last_stretch, stamp);
        if k % per_round == 0 {
            for (r, rover) in rovers.iter().enumerate() {
                // A robot at a lift or in it is already where the lift lets it out, for the
                // service (its placement there is not taken until it is out).
                let (level, at) = rover.landing().unwrap_or((rover.level, rover.position));
                let pose = Pose::new(at.x, at.y, 0.0);
                let state = RobotObs { stamp, robot_id: robot_id(r), pose, available: true };
                engine.observe_on(level, Observation::Robot(state));
            }
            let targets = decide(day, &mut engine, policy, &rovers, stamp);
            for (rover, target) in rovers.iter_mut().zip(targets) {
                if let Some(target) = target {
                    rover.retarget(b, target, set.robot_speed_mps, policy.rides_lifts());
                }
            }
        }
        for rover in &mut rovers {
            rover.step(set.step_s, set.robot_speed_mps);
        }
    }
    Outcome {
        arrivals,
        open_at_end: open.iter().filter(|o| o.is_some()).count(),
        robot_m: rovers.iter().map(|r| r.driven_m).sum(),
        person_hours: day.person_hours(),
    }
}

/// The arrival of `o` closed unserved at `t`: the person walked on before any robot came.
fn unserved(person: usize, o: &Open, t: f64) -> Arrival {
    let entry = o.entry_s.unwrap_or(t);
    Arrival { person, region: o.region, entry_s: entry, latency_s: t - entry, lead_s: entry - t, served: false }
}

/// The engine a policy observes with: the latency objective on the goal filter (with every
/// robot a lift rider for `latency-lifts`), the paper's belief for the reactive rules (which
/// only read its tracks).
fn engine_for(day: &BuildingDay, policy: BuildingPolicy) -> Engine {
    let set = &day.settings;
    let mut objective = LatencyObjective::default();
    objective.placement.robot_speed_mps = set.robot_speed_mps;
    let latency = matches!(policy, BuildingPolicy::Latency | BuildingPolicy::LatencyLifts);
    let settings = EngineSettings {
        method: if latency { BeliefMethod::Filter(set.filter) } else { BeliefMethod::Paper },
        serve_arrivals_m: set.serve_arrivals_m,
        objective: if latency { PlacementObjective::Latency(objective) } else { PlacementObjective::Eq9 },
        lift_robots: if policy == BuildingPolicy::LatencyLifts { LiftRobots::Everyone } else { LiftRobots::Nobody },
        prior_given_object: set.prior_given_object,
        ..EngineSettings::default()
    };
    Engine::on_building(day.building.clone(), settings)
}

/// This step's observations: a detection of each person seen, on their level, and an
/// interaction when a dwell starts.
fn observe_people(
    day: &BuildingDay,
    engine: &mut Engine,
    ats: &[Whereabouts],
    last_stretch: &mut [Option<usize>],
    stamp: f64,
) {
    for (i, at) in ats.iter().enumerate() {
        let person = &day.people[i];
        let Some((level, pose)) = at.seen else { continue };
        engine.observe_on(level, Observation::Detection(detection(&person.id, stamp, pose.position(), pose.theta)));
        if last_stretch[i] != Some(at.stretch) {
            if let super::Stretch::Dwell { object, .. } = &person.stretches[at.stretch] {
                let s = &day.building.levels()[level].scenario;
                engine.observe_on(level, interaction(&person.id, stamp, &s.objects[*object].id));
            }
        }
        last_stretch[i] = Some(at.stretch);
    }
}

/// Each robot's target this round, with its level (`None`: keep going where it was going).
fn decide(
    day: &BuildingDay,
    engine: &mut Engine,
    policy: BuildingPolicy,
    rovers: &[Rover],
    stamp: f64,
) -> Vec<Option<(usize, Point2<f64>)>> {
    let round = engine.round(stamp);
    if matches!(policy, BuildingPolicy::Latency | BuildingPolicy::LatencyLifts) {
        return (0..rovers.len())
            .map(|r| {
                let id = robot_id(r);
                round.placements.iter().find(|p| p.robot_id == id).map(|p| (p.level, p.target))
            })
            .collect();
    }
    drop(round);
    let moving: Vec<(usize, Point2<f64>)> = engine
        .tracker()
        .tracks()
        .filter_map(|t| t.fix.filter(|f| f.moving).map(|f| (t.state.level(), f.position)))
        .collect();
    let drives = BuildingDrives::new(&day.building, day.settings.robot_speed_mps);
    rovers
        .iter()
        .map(|rover| {
            let own = moving.iter().filter(|m| m.0 == rover.level);
            let near = own.min_by(|a, c| (a.1 - rover.position).norm().total_cmp(&(c.1 - rover.position).norm()));
            if near.is_some() || policy == BuildingPolicy::Reactive {
                return near.copied();
            }
            // Nobody moves on its level: the nearest mover elsewhere, by the lifts.
            let start = RobotStart { position: rover.position, level: rover.level, rides_lifts: true };
            let by_lift = |&(level, p): &(usize, Point2<f64>)| {
                let person = ArrivalForecast { level, ..ArrivalForecast::arrived(p, 0) };
                match drives.robot_to_person(&start, &person) {
                    PersonReach::Via { length_m, .. } => length_m,
                    _ => f64::INFINITY,
                }
            };
            moving
                .iter()
                .map(|m| (by_lift(m), *m))
                .filter(|(d, _)| d.is_finite())
                .min_by(|a, c| a.0.total_cmp(&c.0))
                .map(|(_, m)| m)
        })
        .collect()
}
