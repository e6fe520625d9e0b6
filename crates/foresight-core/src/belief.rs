//! Likelihood and belief (docs/method.md §4): Eq. (6), (7) and (8).

use super::regions::RegionId;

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
        let likelihoods: Vec<f64> = observations.iter().map(|o| likelihood(*o)).collect();
        let post = posterior(prior, &likelihoods);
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
    fn unreachable_everywhere_says_so() {
        let b = Belief::from_parts(&[0.5, 0.5], &[None, None]);
        assert!(!b.reachable);
        assert_eq!(b.most_likely(), None);
        assert!(b.regions.iter().all(|r| r.probability == 0.0));
    }
}
