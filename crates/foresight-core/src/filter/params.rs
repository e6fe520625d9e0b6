//! The goal filter's parameters and their validation.

use crate::model::normalized;

/// Parameters of the filter; defaults chosen by the sweep on training floors (docs/evaluation/filter.md).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FilterParams {
    /// β: how strongly a wasted metre counts against a goal, per metre.
    pub rationality_per_m: f64,
    /// κ: exponent of the paper's heading factor (Δa + 1)^−κ.
    pub heading_exponent: f64,
    /// δ: weight of the distance at first sight, (L_0 + 1)^−δ, a prior that people walk to
    /// the nearer of the places offering what they need (1: the paper's Eq. 6 once).
    pub start_distance_exponent: f64,
    /// Goal-switching rate per second.
    pub switch_rate_per_s: f64,
    /// w: weight of the outlier component.
    pub outlier_weight: f64,
    /// d: exponent of the current pose's distance term (L + 1)^−d on the published belief
    /// (0: none, the default).
    pub current_distance_exponent: f64,
    /// Jumps faster than this between accepted observations are rejected.
    pub max_speed_mps: f64,
    /// Slack added to the speed gate, metres (sensor noise).
    pub gate_margin_m: f64,
    /// Rejected observations remembered as witnesses: when a new observation is
    /// consistent with one of them but not with the anchor, the anchor was false.
    pub max_witnesses: usize,
    /// Witnesses older than this (seconds) no longer count.
    pub witness_window_s: f64,
    /// Observations closer in time than this to the last accepted one are skipped: at
    /// camera rates a step is a few centimetres, below the grid's resolution, and its
    /// "progress" would be quantisation noise.
    pub min_step_interval_s: f64,
    /// τ: the prior the filter starts from and re-draws from is the model's raised to τ
    /// and renormalised (1: the model's prior itself). A site's fit sets it when its
    /// people follow the interaction model less (or more) than its counts say.
    pub prior_exponent: f64,
    /// c: exponent of the centre-heading factor (Δc + 1)^−c on every step, Δc the angle to
    /// the straight line to the region's centre
    /// ([`crate::belief::LikelihoodParams::centre_heading_exponent`]; 0: none).
    pub centre_heading_exponent: f64,
    /// ρ: evidence older than about 1/ρ seconds fades. Each step the belief becomes
    /// b^λ · prior^(1−λ) (renormalised) with λ = exp(−ρ·Δt) before the new evidence: the
    /// observations of a real walk are correlated (a person heading for the stairs at one
    /// second still is at the next), and multiplying all of them in counts the same evidence
    /// many times over. 0: perfect memory, the filter as designed for independent steps.
    pub forgetting_rate_per_s: f64,
}

impl Default for FilterParams {
    fn default() -> Self {
        Self {
            rationality_per_m: 0.75,
            heading_exponent: 3.0,
            start_distance_exponent: 1.0,
            switch_rate_per_s: 0.01,
            outlier_weight: 0.05,
            current_distance_exponent: 0.0,
            max_speed_mps: 1.5,
            gate_margin_m: 0.5,
            max_witnesses: 4,
            witness_window_s: 3.0,
            min_step_interval_s: 0.5,
            prior_exponent: 1.0,
            centre_heading_exponent: 0.0,
            forgetting_rate_per_s: 0.0,
        }
    }
}

/// A filter parameter out of its range: the field's name (its key in the `[filter]` table)
/// and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{key}: {reason}")]
pub struct InvalidFilterParam {
    pub key: &'static str,
    pub reason: String,
}

impl FilterParams {
    /// The ranges every consumer relies on: every real parameter finite and ≥ 0, the
    /// outlier weight at most 1 (a mixture weight), at most 64 witnesses (each one costs a
    /// gate check per rejected observation).
    pub fn validate(&self) -> Result<(), InvalidFilterParam> {
        for (key, v) in [
            ("rationality_per_m", self.rationality_per_m),
            ("heading_exponent", self.heading_exponent),
            ("start_distance_exponent", self.start_distance_exponent),
            ("switch_rate_per_s", self.switch_rate_per_s),
            ("outlier_weight", self.outlier_weight),
            ("current_distance_exponent", self.current_distance_exponent),
            ("max_speed_mps", self.max_speed_mps),
            ("gate_margin_m", self.gate_margin_m),
            ("witness_window_s", self.witness_window_s),
            ("min_step_interval_s", self.min_step_interval_s),
            ("prior_exponent", self.prior_exponent),
            ("centre_heading_exponent", self.centre_heading_exponent),
            ("forgetting_rate_per_s", self.forgetting_rate_per_s),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(InvalidFilterParam { key, reason: format!("must be a finite number ≥ 0, not {v}") });
            }
        }
        if self.max_witnesses > 64 {
            return Err(InvalidFilterParam {
                key: "max_witnesses",
                reason: format!("must be at most 64, not {}", self.max_witnesses),
            });
        }
        if self.outlier_weight > 1.0 {
            return Err(InvalidFilterParam {
                key: "outlier_weight",
                reason: format!("must be at most 1, not {}", self.outlier_weight),
            });
        }
        Ok(())
    }
}

impl FilterParams {
    /// `prior` raised to τ and renormalised; untouched when τ = 1 (the defaults stay
    /// bit-identical) or when nothing of it is left.
    pub(super) fn weighted_prior(&self, prior: Vec<f64>) -> Vec<f64> {
        if self.prior_exponent == 1.0 {
            return prior;
        }
        // A goal the prior rules out (the region just left) stays out even at τ = 0.
        let raised: Vec<f64> = prior.iter().map(|&p| if p > 0.0 { p.powf(self.prior_exponent) } else { 0.0 }).collect();
        if raised.iter().sum::<f64>() > 0.0 {
            normalized(raised)
        } else {
            prior
        }
    }
}
