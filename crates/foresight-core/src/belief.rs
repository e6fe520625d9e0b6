//! Likelihood and belief (docs/method.md §4): Eq. (6), (7) and (8).

use super::geometry::Pose;
use super::regions::{ActivityRegion, RegionId};

/// What the path from the person to one region looks like.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathObservation {
    /// L(P_{h→R}): shortest 8-connected path length on the inflated map, metres.
    pub length_m: f64,
    /// Δa(θ_h, θ_opt) in radians, in [0, π].
    pub heading_error_rad: f64,
}

/// Eq. (6): P(S | R_i) = (L + 1)^-1 · (Δa + 1)^-1. `None` (unreachable) gives 0.
pub fn likelihood(observation: Option<PathObservation>) -> f64 {
    match observation {
        Some(o) => 1.0 / (o.length_m + 1.0) / (o.heading_error_rad + 1.0),
        None => 0.0,
    }
}

/// The exponents of Eq. (6) and a temperature on the prior: P(R_i | S) ∝
/// I_R(R_i)^τ · (L + 1)^−a · (Δa + 1)^−b. The paper prints a = b = τ = 1 (the `Default`);
/// real people weigh the terms differently (docs/evaluation/real_people.md), so a site may fit
/// them to its own walks (`foresight model fit`). With the defaults every belief is computed
/// by exactly the paper's arithmetic, bit for bit.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LikelihoodParams {
    /// a: exponent of the path-length factor (L + 1)^−a.
    pub path_length_exponent: f64,
    /// b: exponent of the heading factor (Δa + 1)^−b.
    pub heading_exponent: f64,
    /// τ: exponent of the prior, the weight of the interaction model against the likelihood.
    pub prior_exponent: f64,
    /// c: exponent of a factor beyond the paper, (Δc + 1)^−c with Δc the angle between the
    /// person's heading and the straight line to the region's centre (0: no such factor, the
    /// paper). In open space people head for where they are going, not along a grid path's
    /// first metre; whether a site's people do is for its fit to say.
    pub centre_heading_exponent: f64,
}

impl Default for LikelihoodParams {
    fn default() -> Self {
        Self { path_length_exponent: 1.0, heading_exponent: 1.0, prior_exponent: 1.0, centre_heading_exponent: 0.0 }
    }
}

/// Per region, the angle in [0, π] between the pose's heading and the straight line to the
/// region's centre (the factor of [`LikelihoodParams::centre_heading_exponent`]).
pub fn centre_heading_errors(pose: &Pose, regions: &[ActivityRegion]) -> Vec<f64> {
    regions.iter().map(|r| pose.heading_error_to(r.center)).collect()
}

/// A likelihood parameter out of its range: the parameter's name and its value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{key}: must be a finite number ≥ 0, not {value}")]
pub struct InvalidLikelihoodParam {
    pub key: &'static str,
    pub value: f64,
}

impl LikelihoodParams {
    /// Every exponent finite and ≥ 0: a negative one would favour the far and the wrongly
    /// headed goals, and an infinite one makes every belief 0/0.
    pub fn validate(&self) -> Result<(), InvalidLikelihoodParam> {
        for (key, value) in [
            ("path_length_exponent", self.path_length_exponent),
            ("heading_exponent", self.heading_exponent),
            ("prior_exponent", self.prior_exponent),
            ("centre_heading_exponent", self.centre_heading_exponent),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(InvalidLikelihoodParam { key, value });
            }
        }
        Ok(())
    }

    /// Eq. (6) with these exponents. An exponent of 1 is not raised at all, so the paper's
    /// values give [`likelihood`] exactly.
    pub fn likelihood(&self, observation: Option<PathObservation>) -> f64 {
        match observation {
            Some(o) => {
                1.0 / raised(o.length_m + 1.0, self.path_length_exponent)
                    / raised(o.heading_error_rad + 1.0, self.heading_exponent)
            }
            None => 0.0,
        }
    }

    /// [`Self::likelihood`] times the centre-heading factor for an angle `centre_error_rad`
    /// (nothing when c = 0).
    pub(crate) fn likelihood_centred(&self, observation: Option<PathObservation>, centre_error_rad: f64) -> f64 {
        let l = self.likelihood(observation);
        if self.centre_heading_exponent == 0.0 {
            l
        } else {
            l / (centre_error_rad + 1.0).powf(self.centre_heading_exponent)
        }
    }

    /// The prior raised to τ (τ = 1: the prior itself, untouched). A goal the prior rules
    /// out (the region just left) stays out even at τ = 0.
    pub(crate) fn weighted_prior(&self, prior: &[f64]) -> Vec<f64> {
        prior.iter().map(|&p| if p > 0.0 { raised(p, self.prior_exponent) } else { 0.0 }).collect()
    }
}

/// `x^e`, exactly `x` when `e` is 1 (the paper's arithmetic stays bit-identical).
fn raised(x: f64, e: f64) -> f64 {
    if e == 1.0 {
        x
    } else {
        x.powf(e)
    }
}

/// Eq. (7) when the prior is I_R(R_i | R_L) (last interaction observed), Eq. (8) when it is
/// I_R(R_i) (not observed): P(R_i | S) = η · P(S | R_i) · prior_i. `None` when the product
/// is zero everywhere (no reachable candidate goal), instead of dividing by zero.
pub fn posterior(prior: &[f64], likelihood: &[f64]) -> Option<Vec<f64>> {
    let product: Vec<f64> = prior.iter().zip(likelihood).map(|(p, l)| p * l).collect();
    let eta: f64 = product.iter().sum();
    (eta > 0.0).then(|| product.into_iter().map(|x| x / eta).collect())
}

/// One region's line of a belief.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionBelief {
    pub region: RegionId,
    pub prior: f64,
    pub likelihood: f64,
    pub probability: f64,
    pub path_length_m: Option<f64>,
    pub heading_error_rad: Option<f64>,
}

/// The belief over every region for one observation.
#[derive(Debug, Clone, PartialEq)]
pub struct Belief {
    /// Indexed by region id.
    pub regions: Vec<RegionBelief>,
    /// False when no candidate goal is reachable from the person: every probability is 0.
    pub reachable: bool,
}

impl Belief {
    /// Assembles the belief from the per-region prior and observations (Eq. 6 then 7/8).
    pub fn from_parts(prior: &[f64], observations: &[Option<PathObservation>]) -> Self {
        Self::from_parts_with(&LikelihoodParams::default(), prior, observations)
    }

    /// [`Self::from_parts`] with other exponents (a site's fit); `prior` is the model's, the
    /// line's `prior` reports it unweighted.
    pub(crate) fn from_parts_with(
        params: &LikelihoodParams,
        prior: &[f64],
        observations: &[Option<PathObservation>],
    ) -> Self {
        Self::from_parts_centred(params, prior, observations, &[])
    }

    /// [`Self::from_parts_with`] with the centre-heading angles of every region
    /// ([`centre_heading_errors`]; read only when c ≠ 0, may be empty then).
    pub(crate) fn from_parts_centred(
        params: &LikelihoodParams,
        prior: &[f64],
        observations: &[Option<PathObservation>],
        centre_errors: &[f64],
    ) -> Self {
        let likelihoods: Vec<f64> = if params.centre_heading_exponent == 0.0 {
            observations.iter().map(|o| params.likelihood(*o)).collect()
        } else {
            observations.iter().zip(centre_errors).map(|(o, &c)| params.likelihood_centred(*o, c)).collect()
        };
        let post = if params.prior_exponent == 1.0 {
            posterior(prior, &likelihoods)
        } else {
            posterior(&params.weighted_prior(prior), &likelihoods)
        };
        let reachable = post.is_some();
        let post = post.unwrap_or_else(|| vec![0.0; prior.len()]);
        let regions = (0..prior.len())
            .map(|i| RegionBelief {
                region: RegionId(i as u32),
                prior: prior[i],
                likelihood: likelihoods[i],
                probability: post[i],
                path_length_m: observations[i].map(|o| o.length_m),
                heading_error_rad: observations[i].map(|o| o.heading_error_rad),
            })
            .collect();
        Self { regions, reachable }
    }

    /// The regions by probability, descending (ties by id).
    pub fn ranked(&self) -> Vec<&RegionBelief> {
        let mut v: Vec<&RegionBelief> = self.regions.iter().collect();
        v.sort_by(|a, b| b.probability.total_cmp(&a.probability).then(a.region.cmp(&b.region)));
        v
    }

    /// The most likely region, if any is reachable.
    pub fn most_likely(&self) -> Option<RegionId> {
        self.reachable.then(|| self.ranked()[0].region)
    }

    /// Probabilities indexed by region id.
    pub fn probabilities(&self) -> Vec<f64> {
        self.regions.iter().map(|r| r.probability).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq6_by_hand() {
        // L = 3 m, Δa = 1 rad: 1/4 · 1/2 = 0.125.
        let l = likelihood(Some(PathObservation { length_m: 3.0, heading_error_rad: 1.0 }));
        assert!((l - 0.125).abs() < 1e-15);
        assert_eq!(likelihood(None), 0.0);
    }

    #[test]
    fn eq7_by_hand() {
        // Priors 0.5, 0.3, 0.2; likelihoods 0.1, 0.5, 0: products 0.05, 0.15, 0 → 0.25, 0.75, 0.
        let p = posterior(&[0.5, 0.3, 0.2], &[0.1, 0.5, 0.0]).unwrap();
        assert!((p[0] - 0.25).abs() < 1e-12 && (p[1] - 0.75).abs() < 1e-12 && p[2] == 0.0);
        assert_eq!(posterior(&[0.5, 0.5], &[0.0, 0.0]), None);
    }

    #[test]
    fn exponents_by_hand_and_the_defaults_are_the_paper() {
        let o = Some(PathObservation { length_m: 3.0, heading_error_rad: 1.0 });
        // a = 2, b = 0.5: 4^-2 · 2^-0.5 = 0.0625 / √2.
        let p = LikelihoodParams { path_length_exponent: 2.0, heading_exponent: 0.5, ..LikelihoodParams::default() };
        assert!((p.likelihood(o) - 0.0625 / 2f64.sqrt()).abs() < 1e-15);
        // The defaults: the paper's formula, bit for bit, on awkward values.
        let d = LikelihoodParams::default();
        for (l, h) in [(0.1, 0.3), (7.77, 2.9), (1e-9, 3.1)] {
            let o = Some(PathObservation { length_m: l, heading_error_rad: h });
            assert_eq!(d.likelihood(o).to_bits(), likelihood(o).to_bits());
        }
        // τ = 2 squares the prior 0.8, 0.2 into 0.64, 0.04; the likelihoods are 1/4 · 1/2 = 0.125
        // (L = 3, Δa = 1) and 1/2 · 1 = 0.5 (L = 1, Δa = 0).
        let t = LikelihoodParams { prior_exponent: 2.0, ..d };
        let b = Belief::from_parts_with(
            &t,
            &[0.8, 0.2],
            &[o, Some(PathObservation { length_m: 1.0, heading_error_rad: 0.0 })],
        );
        // 0.64 · 0.125 = 0.08, 0.04 · 0.5 = 0.02 → 0.8, 0.2.
        assert!((b.regions[0].probability - 0.8).abs() < 1e-12 && (b.regions[1].probability - 0.2).abs() < 1e-12);
        assert_eq!(b.regions[0].prior, 0.8, "the line reports the model's prior");
        // c = 1 with centre angles 1 and 0 rad: 1/4 · 1/2 · 1/2 and 1/2 · 1 · 1.
        let c = LikelihoodParams { centre_heading_exponent: 1.0, ..d };
        assert!((c.likelihood_centred(o, 1.0) - 0.0625).abs() < 1e-15);
        assert_eq!(d.likelihood_centred(o, 1.0), d.likelihood(o), "c = 0: no factor");
    }

    #[test]
    fn invalid_exponents_are_named() {
        let bad = LikelihoodParams { heading_exponent: -1.0, ..LikelihoodParams::default() };
        assert_eq!(bad.validate().unwrap_err().key, "heading_exponent");
        let nan = LikelihoodParams { prior_exponent: f64::NAN, ..LikelihoodParams::default() };
        assert!(nan.validate().unwrap_err().to_string().starts_with("prior_exponent: must be"));
        assert!(LikelihoodParams::default().validate().is_ok());
    }

    #[test]
    fn unreachable_everywhere_says_so() {
        let b = Belief::from_parts(&[0.5, 0.5], &[None, None]);
        assert!(!b.reachable);
        assert_eq!(b.most_likely(), None);
        assert!(b.regions.iter().all(|r| r.probability == 0.0));
    }
}
