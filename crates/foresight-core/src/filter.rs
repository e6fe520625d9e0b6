//! Beyond the paper: a recursive Bayesian goal filter over activity regions.
//!
//! The paper's belief (Eq. 7/8) is memoryless: every update sees only the current pose,
//! so it forgets the path walked so far and one false observation moves it completely.
//! This filter accumulates evidence, in the spirit of inverse planning with
//! Boltzmann-rational agents (Baker et al. 2009; Ziebart et al. 2009):
//!
//! b_t(R) ∝ P(o_t | R, o_{t−1}) · Σ_R' T(R | R') b_{t−1}(R')
//!
//! - **Transition** T: with probability `1 − exp(−switch_rate·Δt)` the person re-draws a
//!   goal from the paper's prior (Eq. 1 or 4), so a change of mind is followed.
//! - **Progress**: a person walking to R reduces the geodesic distance to R by about the
//!   length of each step. The excess e = L_t(R) − max(L_{t−1}(R) − step, 0) ≥ 0 is what
//!   the step wasted with respect to R; P ∝ exp(−β·e) with rationality β per metre. The
//!   distances are distance-field lookups like the paper's likelihood: no new searches.
//! - **Heading**: the paper's factor (Δa + 1)^−κ.
//! - **Distance now** (optional, exponent d, 0 by default): the published belief is the
//!   accumulated one times the paper's (L + 1)^−d of the current pose. Of the regions a
//!   walk has made equal progress toward (rooms along one corridor), the nearest is where
//!   it most often ends; the progress term cannot tell them apart until the walk turns.
//!   The term is applied to what is published, not accumulated, so it counts the distance
//!   once rather than again at every step. Whether it pays depends on the building
//!   (docs/evaluation/filter.md measures it on generated floors and a hospital): it is a site setting.
//! - **Robustness**: an outlier component, P = (1 − w)·P_model + w, bounds what any
//!   single observation can do; a gate rejects physically impossible jumps (faster than
//!   `max_speed_mps`) outright. Rejected observations are kept as witnesses: when a new
//!   observation agrees with one of them but not with the anchor, the anchor itself was
//!   the false one (or the track switched): the filter goes back to its belief from before
//!   that anchor (the evidence before it was sound) and continues from the two.

use super::belief::{centre_heading_errors, Belief, PathObservation, RegionBelief};
use super::building::Building;
use super::geometry::Pose;
use super::model::normalized;
use super::regions::RegionId;
use super::scenario::Scenario;

pub use params::{FilterParams, InvalidFilterParam};

mod params;

/// The last observation the filter accepted.
#[derive(Debug, Clone)]
struct Anchor {
    pose: Pose,
    time_s: f64,
    observations: Vec<Option<PathObservation>>,
    /// Per region, the centre-heading angle (empty when c = 0).
    centre: Vec<f64>,
}

/// What one update did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UpdateOutcome {
    /// Used as evidence.
    Accepted,
    /// Rejected by the speed gate (a false observation, most likely).
    Rejected,
    /// Inconsistent with the anchor but consistent with a recent rejected observation:
    /// the anchor was false; the filter dropped its update and continued from these two.
    Reanchored,
    /// Older than or as old as the last accepted observation: ignored.
    Stale,
    /// Within `min_step_interval_s` of the last accepted observation: skipped.
    TooSoon,
}

/// Which belief a site publishes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum BeliefMethod {
    /// The paper's memoryless belief, Eq. 7/8.
    #[default]
    Paper,
    /// The recursive goal filter of this module.
    Filter(FilterParams),
}

/// The recursive goal filter for one person.
#[derive(Debug, Clone)]
pub struct GoalFilter {
    params: FilterParams,
    last_region: Option<RegionId>,
    /// The prior of `last_region` (the scenario's, or a learned model's).
    prior: Vec<f64>,
    /// The accumulated belief (the filter's state).
    belief: Vec<f64>,
    /// What is published when it differs from `belief`: `belief` times the current
    /// distance term (d > 0 and some region reachable from the anchor).
    weighted: Option<Vec<f64>>,
    last_likelihood: Vec<f64>,
    anchor: Option<Anchor>,
    /// Recently rejected observations, kept to recognise a false anchor.
    witnesses: Vec<Anchor>,
    /// The belief before the anchor was accepted: what is left when the anchor turns out
    /// false (the evidence before it was sound; only its own update and the steps from it
    /// are discarded).
    before_anchor: Vec<f64>,
}

impl GoalFilter {
    /// Starts from the paper's prior: Eq. 1 given the last region, Eq. 4 without.
    pub fn new(scenario: &Scenario, last_region: Option<RegionId>, params: FilterParams) -> Self {
        Self::with_prior(last_region, scenario.prior(last_region).to_vec(), params)
    }

    /// Starts from `prior`, the prior of `last_region` under some model (a learned one:
    /// [`Scenario::priors_for`]); it is also what a change of mind re-draws from.
    pub fn with_prior(last_region: Option<RegionId>, prior: Vec<f64>, params: FilterParams) -> Self {
        let prior = params.weighted_prior(prior);
        let belief = prior.clone();
        let n = belief.len();
        Self {
            params,
            last_region,
            prior,
            before_anchor: belief.clone(),
            weighted: None,
            belief,
            last_likelihood: vec![1.0; n],
            anchor: None,
            witnesses: Vec::new(),
        }
    }

    /// A new interaction was observed: the next goal is a new question, restart from its prior
    /// (keeping the anchor, so the next step still measures progress).
    pub fn set_last_region(&mut self, scenario: &Scenario, last_region: Option<RegionId>) {
        self.set_last_region_with_prior(last_region, scenario.prior(last_region).to_vec());
    }

    /// [`Self::set_last_region`] with the prior of `last_region` under some model.
    pub fn set_last_region_with_prior(&mut self, last_region: Option<RegionId>, prior: Vec<f64>) {
        let prior = self.params.weighted_prior(prior);
        self.last_region = last_region;
        self.belief.clone_from(&prior);
        self.prior = prior;
        self.before_anchor.clone_from(&self.belief);
        self.publish();
    }

    pub fn last_region(&self) -> Option<RegionId> {
        self.last_region
    }

    /// The published probabilities, indexed by region id.
    pub fn probabilities(&self) -> &[f64] {
        self.weighted.as_deref().unwrap_or(&self.belief)
    }

    /// Incorporates one observation of the person at time `time_s` (seconds, any origin).
    pub fn update(&mut self, scenario: &Scenario, pose: &Pose, time_s: f64) -> UpdateOutcome {
        let centred = self.params.centre_heading_exponent != 0.0;
        self.update_observed(pose, time_s, || {
            let centre = if centred { centre_heading_errors(pose, &scenario.regions) } else { Vec::new() };
            (scenario.observe(pose), centre)
        })
    }

    /// [`Self::update`] for a person on `level` of a building: the paths to every level's
    /// regions ([`Building::observe`]); on a one-level building, exactly [`Self::update`].
    pub fn update_in_building(&mut self, building: &Building, level: usize, pose: &Pose, time_s: f64) -> UpdateOutcome {
        let centred = self.params.centre_heading_exponent != 0.0;
        self.update_observed(pose, time_s, || {
            let centre = if centred { centre_heading_errors(pose, building.regions()) } else { Vec::new() };
            (building.observe(level, pose), centre)
        })
    }

    /// [`Self::update`] with L and Δa of the pose, and its centre-heading angles (read only
    /// when c ≠ 0, may be empty then), from `observe` (called only when the update needs
    /// them): a fit that runs the filter over the same walks many times computes them once.
    pub fn update_observed(
        &mut self,
        pose: &Pose,
        time_s: f64,
        observe: impl FnOnce() -> (Vec<Option<PathObservation>>, Vec<f64>),
    ) -> UpdateOutcome {
        // Time checks first: the path lookups below are the expensive part of an update,
        // and at camera rates most observations are skipped here.
        if let Some(anchor) = &self.anchor {
            let dt = time_s - anchor.time_s;
            if dt <= 0.0 {
                return UpdateOutcome::Stale;
            }
            if dt < self.params.min_step_interval_s {
                return UpdateOutcome::TooSoon;
            }
        }
        let (observations, centre) = observe();
        let current = Anchor { pose: *pose, time_s, observations, centre };
        let Some(anchor) = self.anchor.take() else {
            self.first_sight_of(current);
            return UpdateOutcome::Accepted;
        };
        if self.reachable(&anchor, &current) {
            self.witnesses.clear();
            self.step(&anchor, current);
            return UpdateOutcome::Accepted;
        }
        // Two recent observations that agree with each other but not with the anchor: the
        // anchor was the false one (e.g. the very first sighting). Drop its update and go on
        // from them.
        let window = self.params.witness_window_s;
        let witness =
            self.witnesses.iter().rev().find(|w| time_s - w.time_s <= window && self.reachable(w, &current)).cloned();
        if let Some(w) = witness {
            self.witnesses.clear();
            self.belief.clone_from(&self.before_anchor);
            self.first_sight_of(w.clone());
            self.step(&w, current);
            return UpdateOutcome::Reanchored;
        }
        self.witnesses.push(current);
        let keep = self.params.max_witnesses;
        if self.witnesses.len() > keep {
            self.witnesses.drain(..self.witnesses.len() - keep);
        }
        self.anchor = Some(anchor);
        UpdateOutcome::Rejected
    }

    /// Whether `b` is physically possible after `a` (the speed gate).
    fn reachable(&self, a: &Anchor, b: &Anchor) -> bool {
        let dt = b.time_s - a.time_s;
        dt > 0.0
            && nalgebra::distance(&a.pose.position(), &b.pose.position())
                <= self.params.max_speed_mps * dt + self.params.gate_margin_m
    }

    /// The first observation of a track: the paper's Eq. 6 is all there is.
    fn first_sight_of(&mut self, current: Anchor) {
        self.before_anchor.clone_from(&self.belief);
        let lik: Vec<f64> = current
            .observations
            .iter()
            .enumerate()
            .map(|(i, o)| self.robust(self.first_sight(*o) * self.centre_factor(&current, i)))
            .collect();
        self.absorb(lik);
        self.anchor = Some(current);
        self.publish();
    }

    /// One accepted step from `from` to `current`: transition, then progress and heading.
    fn step(&mut self, from: &Anchor, current: Anchor) {
        self.before_anchor.clone_from(&self.belief);
        self.predict(current.time_s - from.time_s);
        let step = nalgebra::distance(&current.pose.position(), &from.pose.position());
        let lik: Vec<f64> = current
            .observations
            .iter()
            .zip(&from.observations)
            .enumerate()
            .map(|(i, (now, before))| self.step_likelihood(step, *now, *before, self.centre_factor(&current, i)))
            .collect();
        self.absorb(lik);
        self.anchor = Some(current);
        self.publish();
    }

    /// The transition step: keep the goal, or re-draw it from the prior.
    fn predict(&mut self, dt: f64) {
        let switch = 1.0 - (-self.params.switch_rate_per_s * dt).exp();
        for (b, p) in self.belief.iter_mut().zip(&self.prior) {
            *b = (1.0 - switch) * *b + switch * p;
        }
        if self.params.forgetting_rate_per_s > 0.0 {
            let keep = (-self.params.forgetting_rate_per_s * dt).exp();
            let faded: Vec<f64> =
                self.belief.iter().zip(&self.prior).map(|(b, p)| b.powf(keep) * p.powf(1.0 - keep)).collect();
            if faded.iter().sum::<f64>() > 0.0 {
                self.belief = normalized(faded);
            }
        }
    }

    /// P(o_t | R, o_{t−1}) for one region, before the outlier mixture.
    fn step_likelihood(
        &self,
        step: f64,
        now: Option<PathObservation>,
        before: Option<PathObservation>,
        centre: f64,
    ) -> f64 {
        let p = &self.params;
        let model = match (now, before) {
            (None, _) => 0.0,
            (Some(n), b) => {
                let progress = match b {
                    // The best a step of this length could do is bring L to max(L − step, 0):
                    // inside the region's reach, walking among its objects wastes nothing.
                    Some(b) => (-(p.rationality_per_m * (n.length_m - (b.length_m - step).max(0.0)).max(0.0))).exp(),
                    None => 1.0,
                };
                let heading = (n.heading_error_rad + 1.0).powf(-p.heading_exponent);
                progress * heading * centre
            }
        };
        self.robust(model)
    }

    /// The centre-heading factor (Δc + 1)^−c of region `i` at `at`; exactly 1 when c = 0.
    fn centre_factor(&self, at: &Anchor, i: usize) -> f64 {
        match at.centre.get(i) {
            Some(&a) if self.params.centre_heading_exponent != 0.0 => {
                (a + 1.0).powf(-self.params.centre_heading_exponent)
            }
            _ => 1.0,
        }
    }

    /// Eq. 6 with exponents: (L + 1)^−δ · (Δa + 1)^−κ (δ = κ = 1 is the paper's).
    fn first_sight(&self, o: Option<PathObservation>) -> f64 {
        o.map_or(0.0, |o| {
            (o.length_m + 1.0).powf(-self.params.start_distance_exponent)
                * (o.heading_error_rad + 1.0).powf(-self.params.heading_exponent)
        })
    }

    fn robust(&self, model: f64) -> f64 {
        (1.0 - self.params.outlier_weight) * model + self.params.outlier_weight
    }

    fn absorb(&mut self, lik: Vec<f64>) {
        let post: Vec<f64> = self.belief.iter().zip(&lik).map(|(b, l)| b * l).collect();
        if post.iter().sum::<f64>() > 0.0 {
            self.belief = normalized(post);
        }
        self.last_likelihood = lik;
    }

    /// `weighted` from `belief` and the anchor: times the current distance term (0 for a
    /// region the anchor cannot reach, as in Eq. 6); none when d = 0 or nothing is
    /// reachable, and the belief itself is published. It needs no outlier term: it is not
    /// accumulated, so a false pose changes one published belief, never the state.
    fn publish(&mut self) {
        let d = self.params.current_distance_exponent;
        self.weighted = match &self.anchor {
            Some(anchor) if d > 0.0 => {
                let weighted: Vec<f64> = self
                    .belief
                    .iter()
                    .zip(&anchor.observations)
                    .map(|(b, o)| b * o.map_or(0.0, |o| (o.length_m + 1.0).powf(-d)))
                    .collect();
                (weighted.iter().sum::<f64>() > 0.0).then(|| normalized(weighted))
            }
            _ => None,
        };
    }

    /// The filtered belief in the same shape as the paper's, for publishing and evaluation.
    pub fn belief(&self) -> Belief {
        let prior = &self.prior;
        let obs = self.anchor.as_ref().map(|a| a.observations.clone()).unwrap_or_else(|| vec![None; prior.len()]);
        let published = self.probabilities();
        let regions = (0..prior.len())
            .map(|i| RegionBelief {
                region: RegionId(i as u32),
                prior: prior[i],
                likelihood: self.last_likelihood[i],
                probability: published[i],
                path_length_m: obs[i].map(|o| o.length_m),
                heading_error_rad: obs[i].map(|o| o.heading_error_rad),
            })
            .collect();
        let reachable = published.iter().any(|&p| p > 0.0) && obs.iter().any(|o| o.is_some());
        Belief { regions, reachable }
    }
}

#[cfg(test)]
mod tests;
