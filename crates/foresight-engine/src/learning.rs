//! Online learning of the site's interaction model: the engine counts the object-class
//! transitions it observes (a person's last interaction changes from one class to the
//! next) into a [`LearnedModel`] and predicts with its Dirichlet posterior from then on.
//!
//! Whether the learned posterior is used is itself learned: the engine scores both the
//! configured model and the posterior on every finished walk of the site (the mean
//! log-probability each one's belief gave the region the person reached,
//! [`foresight_core::prior_choice`]) and predicts with the one ahead by the margin. A
//! posterior that converges to the site's rows is not always the prior that predicts best
//! with Eq. (1); this keeps learning from making the beliefs worse (docs/evaluation/habits.md).
//!
//! Poisoning guard: one person, and one sensor, may contribute at most a configured
//! number of transitions per hour of stamps (fixed windows `⌊stamp / 3600⌋`); what is over
//! the cap is not learned and is counted.

use foresight_core::model::{InteractionModel, LearnedModel, ModelError, TransitionCounts};
#[cfg(doc)]
use foresight_core::prior_choice::WalkScore;
use foresight_core::prior_choice::{PriorChoice, DEFAULT_MARGIN_NATS};
use foresight_core::tracking::Stamp;
use serde::Serialize;
use std::collections::HashMap;

/// How the site learns.
#[derive(Debug, Clone, PartialEq)]
pub struct LearningSettings {
    /// Weight w of the configured counts in the posterior (1: they count as observed).
    pub weight: f64,
    /// Transitions one person may contribute per hour.
    pub max_per_person_per_hour: u32,
    /// Transitions one sensor may contribute per hour.
    pub max_per_sensor_per_hour: u32,
    /// Choose between the configured model and the posterior by their scores on the
    /// site's walks (`false`: always the posterior).
    pub choose: bool,
    /// How far ahead the posterior must be to be used, nats.
    pub choice_margin_nats: f64,
}

impl Default for LearningSettings {
    fn default() -> Self {
        Self {
            weight: 1.0,
            max_per_person_per_hour: 30,
            max_per_sensor_per_hour: 600,
            choose: true,
            choice_margin_nats: DEFAULT_MARGIN_NATS,
        }
    }
}

/// Which prior the beliefs start from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PriorInUse {
    /// The configured model, as without learning.
    Configured,
    /// The learned posterior.
    Learned,
}

/// The configured model's index among the choice's candidates (the posterior is 1).
const CONFIGURED: usize = 0;

/// What learning did with the transitions it was shown.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize)]
pub struct LearningCounters {
    /// Transitions counted into the model.
    pub learned: u64,
    /// Transitions over the per-person cap, not learned.
    pub capped_person: u64,
    /// Transitions over the per-sensor cap, not learned.
    pub capped_sensor: u64,
    /// Finished walks on which the configured model and the posterior were scored.
    pub walks_scored: u64,
    /// The prior in use now.
    pub prior: Option<PriorInUse>,
}

/// What became of one transition.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Learned {
    Counted,
    CappedPerson,
    CappedSensor,
}

/// The site's learned model and the caps' accounting.
#[derive(Debug, Clone)]
pub struct SiteLearning {
    model: LearnedModel,
    settings: LearningSettings,
    /// Per person and per sensor: (hour window, transitions counted in it).
    person: HashMap<String, (i64, u32)>,
    sensor: HashMap<String, (i64, u32)>,
    counters: LearningCounters,
    /// The configured model (0) against the posterior (1); `None` without choosing.
    choice: Option<PriorChoice>,
    /// Counts or choice changed since [`Self::take_changed`] was last asked.
    changed: bool,
}

impl SiteLearning {
    /// Learning on top of the configured counts, smoothed with `alpha` as the configured
    /// model is.
    pub fn new(configured: TransitionCounts, alpha: f64, settings: LearningSettings) -> Result<Self, ModelError> {
        Ok(Self {
            model: LearnedModel::new(configured, settings.weight, alpha)?,
            person: HashMap::new(),
            sensor: HashMap::new(),
            choice: settings.choose.then(|| PriorChoice::new(2, settings.choice_margin_nats)),
            settings,
            counters: LearningCounters::default(),
            changed: false,
        })
    }

    /// The prior the beliefs should start from now.
    pub fn prior_in_use(&self) -> PriorInUse {
        match self.choice.as_ref().map(PriorChoice::chosen) {
            Some(CONFIGURED) => PriorInUse::Configured,
            _ => PriorInUse::Learned,
        }
    }

    /// The choice's state (what the state file keeps), if the site chooses.
    pub fn choice(&self) -> Option<&PriorChoice> {
        self.choice.as_ref()
    }

    /// Replaces the choice's totals (a reloaded state, or a reset); ignored when the site
    /// does not choose or the totals are not one per candidate.
    pub fn set_choice_totals(&mut self, totals: Vec<f64>, walks: u64) {
        if self.choice.is_some() && totals.len() == 2 && totals.iter().all(|t| t.is_finite()) {
            self.choice = Some(PriorChoice::from_totals(totals, walks, self.settings.choice_margin_nats));
            self.changed = true;
        }
    }

    /// Adds a finished walk's scores `[configured, learned]` ([`WalkScore::of_goal`]).
    pub(crate) fn record_walk(&mut self, scores: &[f64]) {
        if let Some(choice) = &mut self.choice {
            let before = choice.walks();
            choice.record(scores);
            if choice.walks() > before {
                self.counters.walks_scored += 1;
                self.changed = true;
            }
        }
    }

    /// Counts `from → to` seen from `person` by `sensor` at `stamp`, unless a cap says no.
    /// A person is charged before the sensor: a transition refused for the person does not
    /// use up the sensor's budget.
    pub fn learn(&mut self, from: &str, to: &str, person: &str, sensor: &str, stamp: Stamp) -> Learned {
        let hour = (stamp / 3600.0).floor() as i64;
        let used = |map: &HashMap<String, (i64, u32)>, key: &str| match map.get(key) {
            Some(&(h, n)) if h == hour => n,
            _ => 0,
        };
        if used(&self.person, person) >= self.settings.max_per_person_per_hour {
            self.counters.capped_person += 1;
            return Learned::CappedPerson;
        }
        if used(&self.sensor, sensor) >= self.settings.max_per_sensor_per_hour {
            self.counters.capped_sensor += 1;
            return Learned::CappedSensor;
        }
        for (map, key) in [(&mut self.person, person), (&mut self.sensor, sensor)] {
            // Windows of other hours are of no use any more: keep the map small.
            if map.len() > 4096 {
                map.retain(|_, (h, _)| *h == hour);
            }
            let e = map.entry(key.to_string()).or_insert((hour, 0));
            if e.0 != hour {
                *e = (hour, 0);
            }
            e.1 += 1;
        }
        self.model.observe(from, to, 1);
        self.counters.learned += 1;
        self.changed = true;
        Learned::Counted
    }

    /// The posterior over the learned classes plus `extra_classes` (the scenario's).
    pub fn model<'a>(&self, extra_classes: impl IntoIterator<Item = &'a str>) -> InteractionModel {
        self.model.model(extra_classes)
    }

    pub fn learned(&self) -> &LearnedModel {
        &self.model
    }

    /// The observed counts (what the state file holds).
    pub fn observed(&self) -> &TransitionCounts {
        self.model.observed()
    }

    /// Replaces the observed counts (a reloaded state file, or a reset).
    pub fn set_observed(&mut self, observed: TransitionCounts) {
        self.model.set_observed(observed);
        self.changed = true;
    }

    /// The counters, with the prior in use now.
    pub fn counters(&self) -> LearningCounters {
        LearningCounters { prior: Some(self.prior_in_use()), ..self.counters.clone() }
    }

    pub fn settings(&self) -> &LearningSettings {
        &self.settings
    }

    /// Whether the counts changed since the last call (the model must be rebuilt, the
    /// state saved).
    pub(crate) fn take_changed(&mut self) -> bool {
        std::mem::take(&mut self.changed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn configured() -> TransitionCounts {
        let mut c = TransitionCounts::new();
        c.add("cup", "table", 2);
        c
    }

    #[test]
    fn caps_per_person_and_sensor_per_hour() {
        let settings =
            LearningSettings { max_per_person_per_hour: 2, max_per_sensor_per_hour: 3, ..LearningSettings::default() };
        let mut l = SiteLearning::new(configured(), 1.0, settings).unwrap();
        assert_eq!(l.learn("cup", "bed", "p1", "s1", 10.0), Learned::Counted);
        assert_eq!(l.learn("cup", "bed", "p1", "s1", 20.0), Learned::Counted);
        assert_eq!(l.learn("cup", "bed", "p1", "s1", 30.0), Learned::CappedPerson);
        assert_eq!(l.learn("cup", "bed", "p2", "s1", 40.0), Learned::Counted);
        assert_eq!(l.learn("cup", "bed", "p3", "s1", 50.0), Learned::CappedSensor);
        assert_eq!(l.learn("cup", "bed", "p3", "s2", 60.0), Learned::Counted);
        // The next hour starts every budget afresh.
        assert_eq!(l.learn("cup", "bed", "p1", "s1", 3600.0), Learned::Counted);
        let prior = Some(PriorInUse::Configured);
        assert_eq!(
            l.counters(),
            LearningCounters { learned: 5, capped_person: 1, capped_sensor: 1, walks_scored: 0, prior }
        );
        assert_eq!(l.observed().get("cup", "bed"), 5);
        assert!(l.take_changed() && !l.take_changed());
        // Posterior (w = 1, α = 1, vocabulary {bed, cup, table}): row cup = bed 5 + 1,
        // cup 1, table 2 + 1 over 10.
        let m = l.model([]);
        assert!((m.transition("cup", "bed") - 0.6).abs() < 1e-12);
        assert!((m.transition("cup", "table") - 0.3).abs() < 1e-12);
    }
}
