//! The day simulated for one policy: people detected every step, rounds every
//! `round_s`, robots driven along shortest paths to their targets, arrivals timed.

use crate::plan::{robot_id, Day, PersonAt, Segment};
use crate::route::{Robot, Router};
use foresight_core::filter::{BeliefMethod, FilterParams};
use foresight_core::geometry::{Aabb, Pose};
use foresight_core::placement::{place_for_latency, ArrivalForecast, LatencySettings, TravelDistances, NOWHERE};
use foresight_core::regions::RegionId;
use foresight_core::tracking::{Detection, InteractionObs, InteractionTarget, Observation, RobotObs, Stamp};
use foresight_engine::{placement_goals, Engine, EngineSettings, LatencyObjective, PlacementObjective};
use nalgebra::Point2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// The simulated clock's origin, seconds since the Unix epoch (2026-01-01 00:00 UTC): a
/// whole second, so that every step's stamp survives the protobuf round trip exactly.
pub const DAY_START: Stamp = 1_767_225_600.0;

/// The sensor every detection comes from: at the map origin, facing +x.
pub const SENSOR_ID: &str = "day_camera";

/// How robots are placed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Policy {
    /// Parked where the expected distance under the prior alone is smallest.
    Static,
    /// Each robot heads for the nearest moving person's current position.
    Reactive,
    /// Each robot placed by Eq. 9 on all the paper's beliefs, without coordination.
    Independent,
    /// The engine's coordinated placement with the paper's belief.
    Paper,
    /// The engine's coordinated placement with the goal filter.
    Filter,
    /// Coordinated placement given each walking person's true next region.
    Oracle,
    /// The engine's latency objective (docs/method.md §5b) on the goal filter's belief.
    Latency,
    /// The latency objective given every person's future schedule: where and when each
    /// next arrives (the yardstick).
    Clairvoyant,
}

impl Policy {
    pub const ALL: [Policy; 8] = [
        Policy::Static,
        Policy::Reactive,
        Policy::Independent,
        Policy::Paper,
        Policy::Filter,
        Policy::Oracle,
        Policy::Latency,
        Policy::Clairvoyant,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Policy::Static => "static",
            Policy::Reactive => "reactive",
            Policy::Independent => "independent",
            Policy::Paper => "paper",
            Policy::Filter => "filter",
            Policy::Oracle => "oracle",
            Policy::Latency => "latency",
            Policy::Clairvoyant => "clairvoyant",
        }
    }

    /// The belief method of the engine this policy runs (the coordinated ones), the goal
    /// filter with `filter`.
    pub fn method(self, filter: FilterParams) -> Option<BeliefMethod> {
        match self {
            Policy::Paper => Some(BeliefMethod::Paper),
            Policy::Filter | Policy::Latency => Some(BeliefMethod::Filter(filter)),
            _ => None,
        }
    }
}

/// The service as the day sees it: inputs in, each round's robot targets out. The
/// in-process [`EngineService`] is one; a driver of the Zenoh node is another.
pub trait Service {
    fn observe(&mut self, observation: Observation);
    /// A robot's liveliness token appeared.
    fn robot_alive(&mut self, robot_id: &str);
    /// One round at `now`: the target of every robot that got one.
    fn round(&mut self, now: Stamp) -> Vec<(String, Point2<f64>)>;
}

/// The engine in this process.
pub struct EngineService(pub Engine);

impl EngineService {
    pub fn new(day: &Day, method: BeliefMethod) -> Self {
        Self::with_objective(day, method, PlacementObjective::Eq9)
    }

    /// The engine placing with `objective`.
    pub fn with_objective(day: &Day, method: BeliefMethod, objective: PlacementObjective) -> Self {
        let settings = EngineSettings {
            method,
            serve_arrivals_m: day.settings.serve_arrivals_m,
            objective,
            prior_given_object: day.settings.prior_given_object,
            ..EngineSettings::default()
        };
        Self(Engine::new(day.scenario.clone(), settings))
    }
}

/// The latency objective of `day`: the engine's defaults at the day's robot speed.
pub fn latency_objective(day: &Day) -> LatencyObjective {
    let mut objective = LatencyObjective::default();
    objective.placement.robot_speed_mps = day.settings.robot_speed_mps;
    objective
}

impl Service for EngineService {
    fn observe(&mut self, observation: Observation) {
        self.0.observe(observation);
    }
    fn robot_alive(&mut self, robot_id: &str) {
        self.0.robot_alive(robot_id, true);
    }
    fn round(&mut self, now: Stamp) -> Vec<(String, Point2<f64>)> {
        self.0.round(now).placements.into_iter().map(|p| (p.robot_id.to_owned(), p.target)).collect()
    }
}

/// One arrival at a goal region.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arrival {
    pub person: usize,
    pub region: RegionId,
    /// When the person entered the zone (within `zone_m` of the region's box), day seconds.
    pub entry_s: f64,
    /// Until a robot was in the zone: 0 if one already was. For an arrival nobody served
    /// before the person walked on, until then (`served` false).
    pub latency_s: f64,
    /// The person's zone entry minus the first waiting robot's: positive when a robot was
    /// there first, minus the latency otherwise.
    pub lead_s: f64,
    pub served: bool,
}

/// What one policy did on one day.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    pub arrivals: Vec<Arrival>,
    /// Arrivals still waiting for a robot when the day ended (not scored).
    pub open_at_end: usize,
    /// Metres driven by all robots.
    pub robot_m: f64,
    pub person_hours: f64,
}

/// Runs `policy` on `day` in this process.
pub fn run(day: &Day, policy: Policy) -> Outcome {
    match policy {
        Policy::Static => simulate(day, Decider::Fixed(static_targets(day))),
        Policy::Oracle => simulate(day, Decider::Oracle),
        Policy::Reactive => simulate(day, Decider::Reactive(EngineService::new(day, BeliefMethod::Paper).0)),
        Policy::Independent => simulate(day, Decider::Independent(EngineService::new(day, BeliefMethod::Paper).0)),
        Policy::Paper | Policy::Filter => {
            let mut service = EngineService::new(day, policy.method(day.settings.filter).expect("coordinated"));
            simulate(day, Decider::Service(&mut service))
        }
        Policy::Latency => {
            let method = policy.method(day.settings.filter).expect("coordinated");
            let mut service =
                EngineService::with_objective(day, method, PlacementObjective::Latency(latency_objective(day)));
            simulate_routed(day, Decider::Service(&mut service), true)
        }
        Policy::Clairvoyant => simulate_routed(day, Decider::Clairvoyant(latency_objective(day).placement), true),
    }
}

/// Runs the day with a coordinated service (the engine here, or a node elsewhere).
pub fn run_service(day: &Day, service: &mut dyn Service) -> Outcome {
    simulate(day, Decider::Service(service))
}

/// The static policy's parking spots: coordinated placement for the prior alone (no
/// observation, so no person to keep clear of).
pub(crate) fn static_targets(day: &Day) -> Vec<Point2<f64>> {
    let prior = day.scenario.prior(None);
    let targets = day.scenario.place_probabilities(&[(NOWHERE, prior)], &day.robot_starts);
    targets.into_iter().zip(&day.robot_starts).map(|(t, &start)| t.map_or(start, |t| t.target)).collect()
}

enum Decider<'a> {
    Fixed(Vec<Point2<f64>>),
    Reactive(Engine),
    Independent(Engine),
    Service(&'a mut dyn Service),
    Oracle,
    Clairvoyant(LatencySettings),
}

impl Decider<'_> {
    fn observes(&self) -> bool {
        !matches!(self, Decider::Fixed(_) | Decider::Oracle | Decider::Clairvoyant(_))
    }

    fn observe(&mut self, o: Observation) {
        match self {
            Decider::Reactive(e) | Decider::Independent(e) => {
                e.observe(o);
            }
            Decider::Service(s) => s.observe(o),
            Decider::Fixed(_) | Decider::Oracle | Decider::Clairvoyant(_) => {}
        }
    }
}

/// An arrival whose person has not been served yet.
struct Open {
    /// The walk's segment index.
    segment: usize,
    region: RegionId,
    entry_s: Option<f64>,
}

fn simulate(day: &Day, decider: Decider<'_>) -> Outcome {
    simulate_routed(day, decider, false)
}

/// [`simulate`]; with `by_fields`, a robot sent to a region's goal cell drives down that
/// region's distance field instead of an A* (the same length, no search).
fn simulate_routed(day: &Day, mut decider: Decider<'_>, by_fields: bool) -> Outcome {
    let s = &*day.scenario;
    let set = &day.settings;
    let steps = (set.duration_s / set.step_s).round() as usize;
    let per_round = (set.round_s / set.step_s).round().max(1.0) as usize;
    let zones = Zones { boxes: s.regions.iter().map(|r| r.bbox).collect(), zone_m: set.zone_m };
    let router = Router::new(s, by_fields);
    let mut robots: Vec<Robot> = day.robot_starts.iter().map(|&p| Robot::at(p)).collect();
    if let Decider::Service(svc) = &mut decider {
        for i in 0..robots.len() {
            svc.robot_alive(&robot_id(i));
        }
    }
    let mut since: Vec<Vec<Option<f64>>> = vec![vec![None; zones.boxes.len()]; robots.len()];
    let mut arrivals = Arrivals::new(day.people.len());
    let mut last_segment: Vec<Option<usize>> = vec![None; day.people.len()];
    let mut noise = ChaCha8Rng::seed_from_u64(set.seed ^ 0x006e_6f69_7365);
    for k in 0..=steps {
        let t = k as f64 * set.step_s;
        let stamp = DAY_START + t;
        let ats: Vec<_> = day.people.iter().map(|p| p.at(s, t)).collect();
        update_robot_zones(&mut since, &robots, &zones, t);
        arrivals.step(day, &ats, &since, &zones, t);
        if decider.observes() {
            observe_people(day, &mut decider, &ats, &mut last_segment, &mut noise, stamp);
        }
        if k % per_round == 0 {
            let awaiting = arrivals.awaiting(set.serve_arrivals_m.is_some());
            run_round(day, &mut decider, &router, &mut robots, &ats, &awaiting, t);
        }
        let step = set.robot_speed_mps * set.step_s;
        for robot in &mut robots {
            robot.drive(step);
        }
    }
    let Arrivals { open, done: arrivals, .. } = arrivals;
    Outcome {
        arrivals,
        open_at_end: open.iter().filter(|o| o.is_some()).count(),
        robot_m: robots.iter().map(|r| r.driven_m).sum(),
        person_hours: day.person_hours(),
    }
}

/// The regions' zones: a point is in region `g`'s zone within `zone_m` of its box.
struct Zones {
    boxes: Vec<Aabb>,
    zone_m: f64,
}

impl Zones {
    fn inside(&self, p: Point2<f64>, g: usize) -> bool {
        self.boxes[g].distance_to(p) <= self.zone_m
    }
}

/// Keeps `since[robot][zone]`, the time each robot entered each zone it is in now (`None`
/// for the zones it is not in): what an arrival is served by.
fn update_robot_zones(since: &mut [Vec<Option<f64>>], robots: &[Robot], zones: &Zones, t: f64) {
    for (r, robot) in robots.iter().enumerate() {
        for (g, entered) in since[r].iter_mut().enumerate() {
            if zones.inside(robot.position, g) {
                entered.get_or_insert(t);
            } else {
                *entered = None;
            }
        }
    }
}

/// The arrivals of the day being timed: opened when a walk starts, entered at the zone,
/// closed when a robot is there (or when the person walks on unserved).
struct Arrivals {
    /// Per person, the arrival not served yet.
    open: Vec<Option<Open>>,
    /// The walk whose arrival was opened last, per person.
    opened: Vec<Option<usize>>,
    /// Closed arrivals, in the order they closed.
    done: Vec<Arrival>,
}

impl Arrivals {
    fn new(people: usize) -> Arrivals {
        Arrivals { open: (0..people).map(|_| None).collect(), opened: vec![None; people], done: Vec::new() }
    }

    /// Advances every person's arrival to time `t`, the people being at `ats` and the
    /// robots in their zones since `since`.
    fn step(&mut self, day: &Day, ats: &[PersonAt], since: &[Vec<Option<f64>>], zones: &Zones, t: f64) {
        let Arrivals { open, opened, done: arrivals } = self;
        for (i, at) in ats.iter().enumerate() {
            if let Segment::Walk { goal_object, .. } = &day.people[i].segments[at.segment] {
                if opened[i] != Some(at.segment) {
                    opened[i] = Some(at.segment);
                    if let Some(o) = open[i].take() {
                        // Walked on before any robot came.
                        let entry = o.entry_s.unwrap_or(t);
                        arrivals.push(Arrival {
                            person: i,
                            region: o.region,
                            entry_s: entry,
                            latency_s: t - entry,
                            lead_s: entry - t,
                            served: false,
                        });
                    }
                    open[i] = Some(Open { segment: at.segment, region: day.goal_region(*goal_object), entry_s: None });
                }
            }
            let Some(o) = open[i].as_mut() else { continue };
            let g = o.region.index();
            if o.entry_s.is_none() && (zones.inside(at.pose.position(), g) || at.segment != o.segment) {
                o.entry_s = Some(t);
            }
            let Some(entry) = o.entry_s else { continue };
            let first = since.iter().filter_map(|r| r[g]).min_by(f64::total_cmp);
            if let Some(robot_entry) = first {
                arrivals.push(Arrival {
                    person: i,
                    region: o.region,
                    entry_s: entry,
                    // A robot that came after the person came at this step (zones are
                    // checked every step): `robot_entry` is `t`.
                    latency_s: (robot_entry - entry).max(0.0),
                    lead_s: entry - robot_entry,
                    served: true,
                });
                open[i] = None;
            }
        }
    }

    /// Who has arrived and waits for a robot, in truth (what the oracle serves); nobody
    /// unless the day serves arrivals.
    fn awaiting(&self, serve_arrivals: bool) -> Vec<Option<RegionId>> {
        self.open
            .iter()
            .map(|o| {
                let o = o.as_ref().filter(|o| o.entry_s.is_some() && serve_arrivals)?;
                Some(o.region)
            })
            .collect()
    }
}

/// This step's observations of the people: a detection of each (with probability
/// `false_rate` at a random free cell instead), and an interaction when one starts a dwell.
/// Draws from `noise` in person order, so the noise is the same for every policy.
fn observe_people(
    day: &Day,
    decider: &mut Decider<'_>,
    ats: &[PersonAt],
    last_segment: &mut [Option<usize>],
    noise: &mut ChaCha8Rng,
    stamp: Stamp,
) {
    let (s, set) = (&*day.scenario, &day.settings);
    for (i, at) in ats.iter().enumerate() {
        let person = &day.people[i];
        let false_fix = set.false_rate > 0.0 && noise.random_bool(set.false_rate);
        let position = if false_fix { day.free[noise.random_range(0..day.free.len())] } else { at.pose.position() };
        decider.observe(Observation::Detection(detection(&person.id, stamp, position, at.pose.theta)));
        if last_segment[i] != Some(at.segment) {
            if let Segment::Dwell { object, .. } = &person.segments[at.segment] {
                decider.observe(interaction(&person.id, stamp, &s.objects[*object].id));
            }
        }
        last_segment[i] = Some(at.segment);
    }
}

/// The round at day second `t`: the robots' poses to a decider that observes, then its
/// targets, each robot that got one rerouted to it.
fn run_round(
    day: &Day,
    decider: &mut Decider<'_>,
    router: &Router<'_>,
    robots: &mut [Robot],
    ats: &[PersonAt],
    awaiting: &[Option<RegionId>],
    t: f64,
) {
    let stamp = DAY_START + t;
    if decider.observes() {
        for (r, robot) in robots.iter().enumerate() {
            decider.observe(Observation::Robot(RobotObs {
                stamp,
                robot_id: robot_id(r),
                pose: Pose::new(robot.position.x, robot.position.y, 0.0),
                available: true,
            }));
        }
    }
    let targets = decide(day, decider, robots, ats, awaiting, t, stamp);
    for (robot, target) in robots.iter_mut().zip(targets) {
        if let Some(target) = target {
            router.retarget(&day.scenario, robot, target);
        }
    }
}

/// A detection by [`SENSOR_ID`] with depth and body orientation, placing the person at
/// `position` facing `heading`.
pub fn detection(person_id: &str, stamp: Stamp, position: Point2<f64>, heading: f64) -> Detection {
    Detection {
        stamp,
        sensor_id: SENSOR_ID.into(),
        sensor_pose: Pose::new(0.0, 0.0, 0.0),
        person_id: person_id.into(),
        bearing: position.y.atan2(position.x),
        range: Some(position.x.hypot(position.y)),
        body_yaw: Some(heading),
        confidence: 1.0,
    }
}

/// The interaction by [`SENSOR_ID`] of `person_id` with the object `object_id`.
pub fn interaction(person_id: &str, stamp: Stamp, object_id: &str) -> Observation {
    Observation::Interaction(InteractionObs {
        stamp,
        sensor_id: SENSOR_ID.into(),
        person_id: person_id.into(),
        target: InteractionTarget::Object(object_id.into()),
    })
}

/// Each robot's target this round (`None`: keep going where it was going).
fn decide(
    day: &Day,
    decider: &mut Decider<'_>,
    robots: &[Robot],
    ats: &[crate::plan::PersonAt],
    awaiting: &[Option<RegionId>],
    t: f64,
    stamp: Stamp,
) -> Vec<Option<Point2<f64>>> {
    let s = &*day.scenario;
    let positions: Vec<Point2<f64>> = robots.iter().map(|r| r.position).collect();
    match decider {
        Decider::Fixed(targets) => targets.iter().map(|&t| Some(t)).collect(),
        Decider::Oracle => {
            let probabilities: Vec<(Point2<f64>, Vec<f64>)> = ats
                .iter()
                .zip(&day.people)
                .zip(awaiting)
                .map(|((at, person), awaiting)| {
                    let certain = |region: RegionId| {
                        let mut q = vec![0.0; s.regions.len()];
                        q[region.index()] = 1.0;
                        q
                    };
                    let p = match (&person.segments[at.segment], awaiting) {
                        (_, Some(region)) => certain(*region),
                        (Segment::Walk { goal_object, .. }, None) => certain(day.goal_region(*goal_object)),
                        (Segment::Dwell { object, .. }, None) => {
                            s.prior(Some(s.region_of_object_index(*object))).to_vec()
                        }
                    };
                    (at.pose.position(), p)
                })
                .collect();
            let people: Vec<(Point2<f64>, &[f64])> = probabilities.iter().map(|(p, q)| (*p, q.as_slice())).collect();
            s.place_probabilities(&people, &positions).into_iter().map(|t| t.map(|t| t.target)).collect()
        }
        Decider::Clairvoyant(settings) => {
            let forecasts = schedule_forecasts(day, ats, awaiting, t);
            place_for_latency(&forecasts, &positions, s, settings).into_iter().map(|t| Some(t.target)).collect()
        }
        Decider::Service(svc) => {
            let placed = svc.round(stamp);
            (0..robots.len())
                .map(|r| {
                    let id = robot_id(r);
                    placed.iter().find(|(rid, _)| *rid == id).map(|(_, t)| *t)
                })
                .collect()
        }
        Decider::Reactive(engine) => {
            engine.round(stamp);
            let moving: Vec<Point2<f64>> =
                engine.tracker().tracks().filter_map(|t| t.fix.filter(|f| f.moving).map(|f| f.position)).collect();
            positions
                .iter()
                .map(|r| moving.iter().copied().min_by(|a, b| (a - r).norm().total_cmp(&(b - r).norm())))
                .collect()
        }
        Decider::Independent(engine) => {
            engine.round(stamp);
            let goals = placement_goals(engine.building(), engine.tracker());
            let people: Vec<(Point2<f64>, &[f64])> =
                goals.iter().map(|g| (g.position, g.probabilities.as_slice())).collect();
            if people.is_empty() {
                return vec![None; robots.len()];
            }
            positions
                .iter()
                .map(|&r| s.place_probabilities(&people, &[r]).into_iter().next().flatten().map(|t| t.target))
                .collect()
        }
    }
}

/// Each person's next arrival as it will happen: the region of the walk under way or of
/// the next one, and the seconds until it ends; an arrival waiting for a robot now.
fn schedule_forecasts(
    day: &Day,
    ats: &[crate::plan::PersonAt],
    awaiting: &[Option<RegionId>],
    t: f64,
) -> Vec<ArrivalForecast> {
    let s = &*day.scenario;
    ats.iter()
        .zip(&day.people)
        .zip(awaiting)
        .map(|((at, person), awaiting)| {
            let position = at.pose.position();
            if let Some(region) = awaiting {
                return ArrivalForecast::arrived(position, region.index());
            }
            let next = person.segments[at.segment..].iter().find_map(|segment| match segment {
                Segment::Walk { start_s, trajectory, goal_object } => {
                    Some((day.goal_region(*goal_object), start_s + trajectory.duration() - t))
                }
                Segment::Dwell { .. } => None,
            });
            let goals: Vec<(usize, f64, f64)> =
                next.map(|(region, eta)| vec![(region.index(), 1.0, eta.max(0.0))]).unwrap_or_default();
            let path_m = goals.iter().map(|&(g, _, _)| s.to_goal(position, g)).collect();
            let (walking, dwell_s) = match person.segments[at.segment] {
                Segment::Dwell { end_s, .. } => (false, (end_s - t).max(0.0)),
                Segment::Walk { .. } => (true, 0.0),
            };
            ArrivalForecast { position, level: 0, goals, path_m, followable: true, walking, dwell_s }
        })
        .collect()
}
