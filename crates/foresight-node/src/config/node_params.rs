//! `[node]`: the node's own parameters, validated.

use super::*;

/// The node's own parameters (`[node]`; all optional).
#[derive(Debug, Clone, PartialEq)]
pub struct NodeParams {
    /// The paper's belief or the recursive goal filter (`predictor` key).
    pub method: BeliefMethod,
    /// When belief rounds happen (`belief_interval_s`: default every 1 s; the paper's
    /// robot: 5 s; 0: after every input).
    pub rounds: Rounds,
    /// A person last seen longer ago than this is not "visible": no new beliefs.
    pub visible_s: f64,
    /// At most this many robots are followed; more are refused and counted.
    pub max_robots: usize,
    /// Serving arrivals within this distance of the region (`serve_arrivals_m`; 0: off).
    pub serve_arrivals_m: Option<f64>,
    /// Tracking across levels by a portal's exit (`handover_window_s`, 0: off;
    /// `handover_radius_m`).
    pub handover: Option<foresight_engine::Handover>,
    /// The stats line is logged this often.
    pub stats_interval_s: f64,
    /// At most this many input keys are numbered (the node's private `input_keys`); samples on further
    /// keys are taken with their keys spelt out, and counted (`input_samples_unnumbered`).
    pub max_input_keys: usize,
    /// At most this many steady input keys are declared at a time for Zenoh's route cache
    /// (the node's private `input_keys`; at most `max_input_keys`, 0: none).
    pub max_declared_keys: usize,
    pub tracker: TrackerSettings,
    /// What placement minimises (`[placement]`).
    pub objective: foresight_engine::PlacementObjective,
    /// The robots that may ride lifts between levels (`[placement] lift_robots`).
    pub lift_robots: foresight_engine::LiftRobots,
    /// A person's prior given the class of the object they used last (`prior = "object"`).
    pub prior_given_object: bool,
    /// Online learning of the interaction model (`[learning]`); `None`: off.
    pub learning: Option<NodeLearning>,
    /// Active/standby election among the site's predictors (`[failover]`); `None`: this
    /// predictor is the site's only one and publishes from the start, with its start
    /// time in milliseconds as epoch.
    pub failover: Option<LeadershipSettings>,
    /// People's last interactions are kept here across restarts (`people_state_file`,
    /// `crate::people_state`); `None`: a restart forgets them.
    pub people_state_file: Option<PathBuf>,
    /// `[scenario.sender_levels]`: a sensor's or robot's id → the level its messages are
    /// on when they name none ([`foresight_wire::SiteLevels::with_senders`]).
    pub sender_levels: std::collections::BTreeMap<String, String>,
}

/// When the node runs a belief round (beliefs, then placements).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rounds {
    /// On a timer with this period, seconds: each person's belief at most this often.
    Every(f64),
    /// Right after every input (`belief_interval_s = 0`; what the latency benchmark measures).
    Immediate,
    /// Only when an adapter asks, with the round's time ([`foresight_adapter::AdapterInput::Round`]):
    /// replay and simulations in virtual time.
    OnRequest,
}

impl Rounds {
    /// The shortest and longest timer periods accepted, seconds.
    pub(crate) const PERIOD_RANGE: std::ops::RangeInclusive<f64> = 0.001..=3600.0;

    /// `belief_interval_s` as rounds: 0 is immediate.
    pub(crate) fn from_interval_s(interval_s: f64) -> Self {
        if interval_s == 0.0 {
            Rounds::Immediate
        } else {
            Rounds::Every(interval_s)
        }
    }
}

impl NodeParams {
    /// What the engine decides with.
    pub fn engine(&self) -> foresight_engine::EngineSettings {
        foresight_engine::EngineSettings {
            method: self.method,
            visible_s: self.visible_s,
            max_robots: self.max_robots,
            serve_arrivals_m: self.serve_arrivals_m,
            objective: self.objective,
            tracker: self.tracker.clone(),
            handover: self.handover,
            lift_robots: self.lift_robots.clone(),
            prior_given_object: self.prior_given_object,
            // Another predictor's people count for three of its rounds (at least 3 s).
            peer_ttl_s: match self.rounds {
                Rounds::Every(period_s) => (3.0 * period_s).max(3.0),
                Rounds::Immediate | Rounds::OnRequest => 3.0,
            },
        }
    }
}

impl Default for NodeParams {
    fn default() -> Self {
        Self {
            method: BeliefMethod::Paper,
            rounds: Rounds::Every(1.0),
            visible_s: 2.0,
            max_robots: 64,
            serve_arrivals_m: Some(foresight_engine::EngineSettings::SERVE_ARRIVALS_M),
            handover: Some(foresight_engine::Handover::default()),
            stats_interval_s: 10.0,
            max_input_keys: crate::input_keys::MAX_NUMBERED_INPUT_KEYS,
            max_declared_keys: crate::input_keys::MAX_DECLARED_INPUT_KEYS,
            tracker: TrackerSettings::default(),
            objective: foresight_engine::PlacementObjective::site_default(),
            lift_robots: foresight_engine::LiftRobots::Nobody,
            prior_given_object: false,
            learning: None,
            failover: None,
            people_state_file: None,
            sender_levels: Default::default(),
        }
    }
}
