//! [`Engine`]: tracker, per-person beliefs, robots and placement, in explicit time.
//!
//! The engine's site is a [`Building`]: a plain map is a building of one level
//! ([`Building::single`], which changes no value). Every observation comes with the index
//! of the level it is on (0 on a one-level site). A person is one track whatever level they
//! are seen on: a detection on another level than their last moves them there (their
//! motion starts afresh, since positions on two levels are not comparable), and their
//! belief is over every level's regions, by the paths through the lifts and stairs
//! ([`Building::observe`]). A robot is on the level of its newest state. With Eq. 9 it is
//! placed on that level's map, for the share of each person's belief on that level (people
//! on other levels come to it by a portal and exclude no place near them). With the latency
//! objective the whole building is one problem: a robot serves its own level, and one that
//! may ride lifts ([`EngineSettings::lift_robots`]) is sent to another when that serves best
//! (`placing`). On a building split over several predictors ([`Building::partition`]) the
//! engine serves its own levels and exchanges hand-offs, claims and people with the others
//! (`partition`, [`Round::peers`]).

use crate::latency::PlacementObjective;
use crate::learning::{Learned, LearningCounters, PriorInUse, SiteLearning};
use crate::placing::{place, place_for_latency, placement_goals, update_arrivals};
use crate::robots::{LiftRobots, RobotRejected, Robots};
use foresight_core::belief::Belief;
use foresight_core::building::Building;
use foresight_core::filter::{BeliefMethod, GoalFilter};
use foresight_core::geometry::Pose;
use foresight_core::prior_choice::WalkScore;
use foresight_core::regions::RegionId;
use foresight_core::scenario::{PriorTables, Scenario};
use foresight_core::tracking::{
    InteractionTarget, Observation, Outcome, Stamp, Tracker, TrackerCounters, TrackerSettings,
};
use nalgebra::Point2;
use serde::Serialize;
use std::sync::Arc;

mod beliefs;
mod levels;
mod partition;
pub use levels::Handover;
use levels::LevelObjects;
pub use partition::{Claim, PeerPerson, PeerRound, PersonHandoff};

/// What the engine decides with.
#[derive(Debug, Clone, PartialEq)]
pub struct EngineSettings {
    /// The paper's belief (Eq. 7/8) or the recursive goal filter.
    pub method: BeliefMethod,
    /// A person whose newest fix is older than this at a round gets no new belief, seconds.
    pub visible_s: f64,
    /// At most this many robots are followed; more are refused and counted.
    pub max_robots: usize,
    /// Serving arrivals (docs/method.md §5): a person who has arrived at a region (an
    /// interaction there) while no robot was within this many metres of the region counts,
    /// for placement, as needing help there for certain, until a robot comes that near or
    /// the person leaves; `None`: robots are placed on the predicted next goals alone, as
    /// in the paper.
    pub serve_arrivals_m: Option<f64>,
    /// What placement minimises: Eq. (9) (the default here, the paper's), or the expected
    /// latency of the next arrivals (a site's default: [`PlacementObjective::site_default`]).
    pub objective: PlacementObjective,
    pub tracker: TrackerSettings,
    /// Tracking across levels by the lift's exit (`None`: only by person id): a new person
    /// seen near a portal's stop is the person last seen at the same portal on another
    /// level within the window ([`Handover`]).
    pub handover: Option<Handover>,
    /// The robots that may ride lifts to other levels (latency objective; with Eq. 9 every
    /// robot is placed on its own level).
    pub lift_robots: LiftRobots,
    /// Beyond the paper: a person's prior given the class of the object they used last
    /// rather than every type of its region ([`PriorTables::prior_given_class`]; Eq. (1)
    /// itself for a region of one type, and for a person whose class is not known).
    pub prior_given_object: bool,
    /// On a building split over predictors: another predictor's people count for
    /// placement this long after they came, seconds ([`Engine::set_peer_people`]).
    pub peer_ttl_s: f64,
}

impl EngineSettings {
    /// The distance within which a robot serves an arrival, by default: the paper's 1.5 m
    /// zone around the goal region.
    pub const SERVE_ARRIVALS_M: f64 = 1.5;
}

impl Default for EngineSettings {
    fn default() -> Self {
        Self {
            method: BeliefMethod::Paper,
            visible_s: 2.0,
            max_robots: 64,
            serve_arrivals_m: Some(Self::SERVE_ARRIVALS_M),
            objective: PlacementObjective::Eq9,
            tracker: TrackerSettings::default(),
            handover: Some(Handover::default()),
            lift_robots: LiftRobots::Nobody,
            prior_given_object: false,
            peer_ttl_s: 3.0,
        }
    }
}

/// The belief last computed for a person, and what it was computed from.
#[derive(Debug, Clone)]
struct Computed {
    revision: u64,
    last_region: Option<RegionId>,
    /// The class of the last interaction, when the prior is given it.
    last_class: Option<String>,
    /// The level and position of the fix it was computed from.
    level: usize,
    position: Point2<f64>,
    /// `None`: no region was reachable from the person.
    belief: Option<Belief>,
}

/// What the engine keeps per person, inside the person's track (so it expires with it).
#[derive(Debug, Clone, Default)]
pub struct PersonState {
    /// The level of the person's newest fix (0 until one is placed).
    level: usize,
    computed: Option<Computed>,
    /// The recursive goal filter (only with [`BeliefMethod::Filter`]), and the class its
    /// prior was given (with [`EngineSettings::prior_given_object`]).
    filter: Option<GoalFilter>,
    filter_class: Option<String>,
    /// The class of the person's last interaction (what a learned transition starts from).
    last_class: Option<String>,
    /// The last region whose arrival was looked at, and whether the person still waits
    /// there for a robot (serving arrivals).
    pub(crate) arrival: Option<RegionId>,
    pub(crate) awaiting: Option<RegionId>,
    /// The walk since the last interaction, scored for the prior choice, and the stamp
    /// of the fix it last scored.
    walk: Option<(WalkScore, Stamp)>,
}

/// A walk is scored at most once per this many seconds of stamps: the score needs one
/// path lookup per region, and at camera rates most fixes add nothing (the benchmark's
/// walks have one pose per second).
const WALK_SCORE_INTERVAL_S: f64 = 1.0;

impl PersonState {
    /// The newest belief, if one was computed and a region was reachable.
    pub fn belief(&self) -> Option<&Belief> {
        self.computed.as_ref()?.belief.as_ref()
    }

    /// The level and position the newest belief was computed at (with that belief).
    pub(crate) fn computed_at(&self) -> Option<(usize, Point2<f64>)> {
        self.computed.as_ref().filter(|c| c.belief.is_some()).map(|c| (c.level, c.position))
    }

    /// The level of the person's newest fix (0 until one is placed, and on a one-level site).
    pub fn level(&self) -> usize {
        self.level
    }

    /// The region where the person arrived and waits for a robot (serving arrivals).
    pub fn awaiting(&self) -> Option<RegionId> {
        self.awaiting
    }
}

/// What the engine remembers of a person across a restart of the service: the last
/// interaction (its region, and the class a learned transition starts from) and when the
/// person was last seen (so that the TTL still counts from then).
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct PersonMemory {
    pub person_id: String,
    pub last_region: u32,
    pub last_class: Option<String>,
    pub last_interaction: Stamp,
    pub last_seen: Stamp,
}

/// Counters of everything the engine did not use or could not answer, and of what it made.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct EngineCounters {
    pub tracker: TrackerCounters,
    /// People tracked now.
    pub people: usize,
    /// Beliefs computed (each person at most once per round, when its track changed).
    pub beliefs: u64,
    /// Beliefs not given out because no region is reachable from the person.
    pub beliefs_unreachable: u64,
    /// Placements computed.
    pub placements: u64,
    /// Available robots that got no target in a round (fewer candidates than robots).
    pub placements_unassigned: u64,
    /// Robot states or liveliness tokens of new robots while `max_robots` are followed.
    pub robots_refused: u64,
    /// Robot states older than the robot's newest.
    pub robot_states_stale: u64,
    /// Robots no longer present because their states stopped for longer than their lease.
    pub robots_timed_out: u64,
    /// Robots present now (a liveliness token, or states within their lease).
    pub robots_live: usize,
    /// Robots that may be placed now (live, a state received, available).
    pub robots_available: usize,
    /// Online learning of the interaction model (zeros when it is off).
    pub learning: LearningCounters,
    /// Observations on a level the site does not have (an embedder's level index out of
    /// range; the wire maps only the site's levels).
    pub unknown_level: u64,
    /// Observations on a level another predictor of the building owns.
    pub not_owned_level: u64,
    /// Other predictors' hand-offs taken, and refused (a level of this one, a newer fix
    /// here, a full tracker); tracks dropped because another predictor claimed them.
    pub handoffs_taken: u64,
    pub handoffs_refused: u64,
    pub released: u64,
}

/// A belief given out by a round.
#[derive(Debug, Clone, PartialEq)]
pub struct BeliefOut<'a> {
    pub person_id: &'a str,
    /// The stamp of the fix it was computed from.
    pub stamp: Stamp,
    /// The level the pose is on.
    pub level: usize,
    pub pose: Pose,
    pub last_region: Option<RegionId>,
    pub belief: &'a Belief,
}

/// A placement given out by a round.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacementOut<'a> {
    pub robot_id: &'a str,
    /// The round's time.
    pub stamp: Stamp,
    /// The level the target is on: the robot's own, unless the robot may ride lifts and is
    /// sent to another level (the latency objective, `EngineSettings::lift_robots`).
    pub level: usize,
    pub target: Point2<f64>,
    pub expected_distance_m: f64,
    /// With the latency objective: this robot's share of the expected latency, seconds
    /// (`None` with Eq. 9).
    pub expected_latency_s: Option<f64>,
    /// The people it serves, with their positions (the first one is the nearest goal's);
    /// the people on the robot's level come first, then those on other levels (whose
    /// positions are on their own level).
    pub people: Vec<(&'a str, Point2<f64>)>,
}

/// What one round gives out.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Round<'a> {
    /// Ids of the people dropped by this round (unseen for the TTL), in id order.
    pub expired: Vec<String>,
    /// Tracks handed over at a portal since the last round (old id, new id), in the
    /// order they were: the old ids are no longer tracked ([`Handover`]).
    pub handed_over: Vec<(String, String)>,
    /// Ids of the robots no longer present since this round (no state within their
    /// lease), in id order.
    pub robots_timed_out: Vec<String>,
    /// Beliefs that changed since the last round, in person-id order.
    pub beliefs: Vec<BeliefOut<'a>>,
    /// One placement per available live robot that got a target, in robot-id order.
    pub placements: Vec<PlacementOut<'a>>,
    /// People whose belief was due but from whom no region is reachable (no belief given).
    pub unreachable: u64,
    /// Available live robots that got no target (fewer candidates than robots).
    pub unassigned: u64,
    /// For the other predictors of a partitioned building ([`PeerRound`]; empty otherwise).
    pub peers: PeerRound,
}

/// The service's state and decisions (module docs).
pub struct Engine {
    building: Arc<Building>,
    settings: EngineSettings,
    tracker: Tracker<PersonState>,
    robots: Robots,
    counters: EngineCounters,
    /// The priors beliefs start from: the scenario's, or the learned model's.
    priors: Arc<PriorTables>,
    /// The configured model's priors (the scenario's), built once.
    configured: Arc<PriorTables>,
    /// With learning: the configured model's priors and the posterior's, the two
    /// candidates of the prior choice ([`crate::learning`]).
    candidates: Option<[Arc<PriorTables>; 2]>,
    learning: Option<SiteLearning>,
    /// Hand-overs at portals since the last round.
    handed_over: Vec<(String, String)>,
    /// What the other predictors of a partitioned building told, and what to tell them.
    peers: partition::Peers,
}

impl Engine {
    /// An engine on a plain map (a one-level site).
    pub fn new(scenario: Arc<Scenario>, settings: EngineSettings) -> Self {
        Self::on_building(Arc::new(Building::single(scenario)), settings)
    }

    /// An engine on a building: people and robots on any of its levels.
    pub fn on_building(building: Arc<Building>, settings: EngineSettings) -> Self {
        let configured = Arc::new(prior_tables(&building, &settings, building.priors().clone(), building.model()));
        Self {
            tracker: Tracker::new(settings.tracker.clone()),
            robots: Robots::new(settings.max_robots),
            priors: configured.clone(),
            configured,
            building,
            settings,
            counters: EngineCounters::default(),
            candidates: None,
            learning: None,
            handed_over: Vec::new(),
            peers: Default::default(),
        }
    }

    /// An engine that learns the site's interaction model online (`crate::learning`),
    /// starting from what `learning` holds (a reloaded state): its posterior is the prior
    /// of every belief from the start.
    pub fn with_learning(building: Arc<Building>, settings: EngineSettings, learning: SiteLearning) -> Self {
        let mut engine = Self::on_building(building, settings);
        engine.learning = Some(learning);
        engine.refresh_priors();
        engine
    }

    /// The online learning state, if the engine learns.
    pub fn learning(&self) -> Option<&SiteLearning> {
        self.learning.as_ref()
    }

    /// The priors beliefs start from now.
    pub fn priors(&self) -> &PriorTables {
        &self.priors
    }

    /// Rebuilds the priors from the learned model (products of the model's rows over the
    /// regions' classes; the distance fields are untouched).
    fn refresh_priors(&mut self) {
        if let Some(l) = &mut self.learning {
            l.take_changed();
            let model = l.model(self.building.object_classes());
            let learned =
                Arc::new(prior_tables(&self.building, &self.settings, self.building.priors_for(&model), &model));
            let configured = self.configured.clone();
            self.priors = match l.prior_in_use() {
                PriorInUse::Configured => configured.clone(),
                PriorInUse::Learned => learned.clone(),
            };
            self.candidates = l.choice().is_some().then_some([configured, learned]);
        }
    }

    /// The class an interaction on `level` is with, as the level's map knows it.
    fn interaction_class(&self, level: usize, target: &InteractionTarget) -> Option<String> {
        match target {
            InteractionTarget::Object(id) => {
                self.building.levels()[level].scenario.object(id).map(|(_, o)| o.class.clone())
            }
            InteractionTarget::Class { class, .. } => Some(class.clone()),
        }
    }

    /// The site: its levels, and every level's regions numbered across the building.
    pub fn building(&self) -> &Arc<Building> {
        &self.building
    }

    pub fn settings(&self) -> &EngineSettings {
        &self.settings
    }

    /// The people's tracks, with their belief state.
    pub fn tracker(&self) -> &Tracker<PersonState> {
        &self.tracker
    }

    pub fn robots(&self) -> &Robots {
        &self.robots
    }

    /// Every tracked person's last interaction, in id order (people with none are left
    /// out: a restart loses nothing of theirs that the next detection does not give back).
    pub fn people_memory(&self) -> Vec<PersonMemory> {
        self.tracker
            .tracks()
            .filter_map(|t| {
                Some(PersonMemory {
                    person_id: t.person_id.clone(),
                    last_region: t.last_region?.0,
                    last_class: t.state.last_class.clone(),
                    last_interaction: t.last_interaction()?,
                    last_seen: t.last_seen,
                })
            })
            .collect()
    }

    /// Restores people's last interactions at `now` (after a restart): those last seen
    /// within the person TTL, with a region of this site, and not tracked already.
    /// Returns how many were restored.
    pub fn remember(&mut self, memory: &[PersonMemory], now: Stamp) -> usize {
        let (ttl, regions) = (self.settings.tracker.person_ttl_s, self.building.regions().len());
        let mut restored = 0;
        for m in memory {
            let fresh = now - m.last_seen <= ttl && m.last_seen <= now + self.settings.tracker.stamp_window_s;
            if !fresh || m.last_region as usize >= regions {
                continue;
            }
            let region = RegionId(m.last_region);
            if let Some(track) = self.tracker.restore(&m.person_id, region, m.last_interaction, m.last_seen) {
                track.state.last_class = m.last_class.clone();
                restored += 1;
            }
        }
        restored
    }

    /// The counters, with the people and robots counted now.
    pub fn counters(&self) -> EngineCounters {
        EngineCounters {
            tracker: self.tracker.counters().clone(),
            people: self.tracker.len(),
            robots_live: self.robots.live(),
            robots_available: self.robots.available(),
            learning: self.learning.as_ref().map(SiteLearning::counters).unwrap_or_default(),
            ..self.counters.clone()
        }
    }

    /// Takes one observation on the first level (a one-level site's only one), received
    /// when it was stamped (virtual time: simulations and tests). Returns what became of it
    /// for people (`None` for a robot state, which is taken or counted as refused or stale).
    pub fn observe(&mut self, observation: Observation) -> Option<Outcome> {
        self.observe_on(0, observation)
    }

    /// [`Engine::observe`] of an observation on `level` (an index into the building's levels).
    pub fn observe_on(&mut self, level: usize, observation: Observation) -> Option<Outcome> {
        let received = observation.stamp();
        self.take(level, observation, received)
    }

    /// [`Engine::observe`] with the receive time (a robot's lease runs on it).
    fn take(&mut self, level: usize, observation: Observation, received: Stamp) -> Option<Outcome> {
        if level >= self.building.levels().len() {
            self.counters.unknown_level += 1;
            return None;
        }
        if !self.building.owns(level) {
            self.counters.not_owned_level += 1;
            return None;
        }
        match observation {
            Observation::Detection(d) => {
                let person = self.arrives_on(&d.person_id, level, d.stamp);
                let outcome = self.tracker.observe_detection(d);
                Some(self.placed_on(person, level, outcome))
            }
            Observation::Range(r) => {
                let person = self.arrives_on(&r.person_id, level, r.stamp);
                let outcome = self.tracker.observe_range(r);
                Some(self.placed_on(person, level, outcome))
            }
            Observation::Interaction(i) => {
                let learn = (self.learning.is_some() || self.settings.prior_given_object).then(|| {
                    (self.interaction_class(level, &i.target), i.person_id.clone(), i.sensor_id.clone(), i.stamp)
                });
                let region_before = learn.as_ref().and_then(|(_, person, _, _)| self.tracker.get(person)?.last_region);
                let objects = LevelObjects { building: &self.building, level };
                let outcome = self.tracker.observe_interaction(i, &objects);
                if let (Outcome::Updated, Some((Some(class), person, sensor, stamp))) = (&outcome, learn) {
                    let learned = self.learn_transition(class, &person, &sensor, stamp);
                    self.end_walk(&person, region_before, learned);
                }
                Some(outcome)
            }
            Observation::Robot(r) => {
                if let Err(e) = self.robots.observe(r, level, received) {
                    self.count_robot_rejection(e);
                }
                None
            }
        }
    }

    /// Takes one observation received at `received` (the receiver's clock): first
    /// admitted ([`Tracker::admit`]: id length, stamp window; refusals counted), then
    /// [`Engine::observe`]. `None` also for a refused one.
    pub fn observe_received(&mut self, observation: Observation, received: Stamp) -> Option<Outcome> {
        self.observe_received_on(0, observation, received)
    }

    /// [`Engine::observe_received`] of an observation on `level`.
    pub fn observe_received_on(&mut self, level: usize, observation: Observation, received: Stamp) -> Option<Outcome> {
        if !self.tracker.admit(&observation, received) {
            return None;
        }
        self.take(level, observation, received)
    }

    /// Declares that the robot has no liveliness token and is present while its states
    /// come at most `lease_s` apart by their receive times ([`Robots::set_lease`]; how the
    /// ROS 2, LCM and Open-RMF adapters announce their robots). Returns whether it was
    /// taken (not when `max_robots` present robots are followed).
    pub fn robot_lease(&mut self, robot_id: &str, lease_s: f64) -> bool {
        match self.robots.set_lease(robot_id, lease_s) {
            Ok(()) => true,
            Err(e) => {
                self.count_robot_rejection(e);
                false
            }
        }
    }

    /// A robot's liveliness token appeared or disappeared (a robot without its token is
    /// not placed; its last state is kept for when the token comes back: `Robots::set_alive`).
    /// Returns whether anything changed.
    pub fn robot_alive(&mut self, robot_id: &str, alive: bool) -> bool {
        match self.robots.set_alive(robot_id, alive) {
            Ok(changed) => changed,
            Err(e) => {
                self.count_robot_rejection(e);
                false
            }
        }
    }

    /// The person's last interaction is now with `class`: the change from the previous
    /// class is a transition to learn (a repeated class is not a transition). Returns what
    /// became of it, `None` when there was no transition.
    fn learn_transition(&mut self, class: String, person: &str, sensor: &str, stamp: Stamp) -> Option<Learned> {
        let track = self.tracker.get_mut(person)?;
        let previous = track.state.last_class.replace(class.clone());
        let (Some(learning), Some(from)) = (&mut self.learning, previous) else { return None };
        if from == class {
            return None;
        }
        let learned = learning.learn(&from, &class, person, sensor, stamp);
        if learned == Learned::Counted {
            tracing::debug!(person, from = from.as_str(), to = class.as_str(), "learned a transition");
        }
        Some(learned)
    }

    /// The person's walk from `from` ended with an interaction in their new last region:
    /// the candidates' scores of that region go to the prior choice, if the transition was
    /// learned (the same caps hold for the choice as for the counts), and a new walk starts.
    fn end_walk(&mut self, person: &str, from: Option<RegionId>, learned: Option<Learned>) {
        let Some(track) = self.tracker.get_mut(person) else { return };
        let walk = track.state.walk.take();
        let (Some(goal), Some(learning)) = (track.last_region, &mut self.learning) else { return };
        if from.is_none_or(|f| f == goal) || learned != Some(Learned::Counted) {
            return;
        }
        if let Some(scores) = walk.and_then(|(w, _)| w.of_goal(goal)) {
            learning.record_walk(&scores);
        }
    }

    fn count_robot_rejection(&mut self, e: RobotRejected) {
        match e {
            RobotRejected::Refused => self.counters.robots_refused += 1,
            RobotRejected::Stale => self.counters.robot_states_stale += 1,
        }
    }

    /// One round at `now`: expires people and the robots whose lease ran out, computes the
    /// beliefs that changed (each person at most once per round), then places every
    /// available present robot for everyone's newest belief (coordinated, §5).
    pub fn round(&mut self, now: Stamp) -> Round<'_> {
        let expired = self.tracker.expire(now);
        let handed_over = std::mem::take(&mut self.handed_over);
        let robots_timed_out = self.robots.expire(now);
        self.counters.robots_timed_out += robots_timed_out.len() as u64;
        let before = (self.counters.beliefs_unreachable, self.counters.placements_unassigned);
        if self.learning.as_mut().is_some_and(SiteLearning::take_changed) {
            self.refresh_priors();
        }
        let changed = self.update_beliefs(now);
        if let Some(zone_m) = self.settings.serve_arrivals_m {
            update_arrivals(&self.building, &mut self.tracker, &self.robots, zone_m);
        }
        let (handoffs, claims) = self.handoffs();
        let building = &self.building;
        let (tracker, robots, counters) = (&self.tracker, &self.robots, &mut self.counters);
        let others = self.peers.current(now, self.settings.peer_ttl_s);
        let mut people = Vec::new();
        let placements = match self.settings.objective {
            PlacementObjective::Eq9 => {
                let own = placement_goals(building, tracker);
                people = partition::people_for_peers(building, &own, None);
                place(building, partition::with_peers(own, &others, building), robots, counters, now)
            }
            PlacementObjective::Latency(objective) => {
                let own = objective.forecasts(building, tracker, now);
                if building.is_partition() {
                    people = partition::people_for_peers(building, &placement_goals(building, tracker), Some(&own));
                }
                let forecasts = partition::forecasts_with_peers(own, &others, building);
                let riders = &self.settings.lift_robots;
                place_for_latency(&objective, building, forecasts, robots, riders, counters, now)
            }
        };
        let peers = PeerRound { handoffs, claims, people };
        let unreachable = self.counters.beliefs_unreachable - before.0;
        let unassigned = self.counters.placements_unassigned - before.1;
        let people: Vec<_> = self.tracker.tracks().collect();
        let beliefs = changed
            .into_iter()
            .filter_map(|i| {
                let track = people[i];
                let c = track.state.computed.as_ref()?;
                Some(BeliefOut {
                    person_id: &track.person_id,
                    stamp: track.fix?.stamp,
                    level: c.level,
                    pose: track.pose()?,
                    last_region: c.last_region,
                    belief: c.belief.as_ref()?,
                })
            })
            .collect();
        Round { expired, handed_over, robots_timed_out, beliefs, placements, unreachable, unassigned, peers }
    }
}

/// `tables` (of `model` on the building's regions) with the rows given the last object's
/// class when the settings ask for them ([`EngineSettings::prior_given_object`]).
fn prior_tables(
    building: &Building,
    settings: &EngineSettings,
    tables: PriorTables,
    model: &foresight_core::model::InteractionModel,
) -> PriorTables {
    if !settings.prior_given_object {
        return tables;
    }
    let prior_settings = building.levels()[0].scenario.settings.prior;
    tables.with_class_rows(model, building.regions(), prior_settings)
}
