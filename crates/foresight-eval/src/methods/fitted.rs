//! `regions-observed-fitted` and `regions-filter-fitted`: the paper's belief and the goal
//! filter with their parameters fitted ([`crate::fit`]) to the floor's training walks
//! (a site's `train_trajectories.csv`, or the walks the benchmark samples for the
//! trajectory baseline), never to the test walks. Without training walks they are the
//! paper's belief and the configured filter.
//!
//! `regions-filter-fitted-noisy` is the filter fitted to the same walks with half their
//! observations false (random poses, as Fig. 8 draws them): a site whose detector
//! reports people where they are not fits on walks with such detections, and maximum
//! likelihood then trusts a single pose less than it would on clean walks.

use super::{FloorPredictor, Method};
use crate::fit::{fit_filter, fit_likelihood, fit_walks, fit_walks_with_false_observations};
use crate::floor::{Floor, GoalKind};
use crate::learn::Knowledge;
use foresight_core::belief::LikelihoodParams;
use foresight_core::filter::FilterParams;
use foresight_core::geometry::Pose;
use foresight_core::scenario::PriorTables;
use foresight_core::trajectory::Trajectory;
use rand::SeedableRng;

/// Which method is fitted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FittedMethod {
    /// Eq. 7 with τ, a, b fitted, from the scenario's likelihood settings.
    Belief,
    /// The goal filter (last interaction observed) with its parameters fitted from these.
    Filter(FilterParams),
    /// The goal filter fitted from these on the walks with a share
    /// ([`NOISY_FIT_FALSE_RATE`]) of their observations false.
    NoisyFilter(FilterParams),
}

/// The share of a training walk's observations replaced by random poses for
/// `regions-filter-fitted-noisy`.
pub const NOISY_FIT_FALSE_RATE: f64 = 0.5;

/// The seed of the false observations a noisy fit trains on (fixed: a fit is
/// deterministic, and independent of the test walks' noise).
const NOISY_FIT_SEED: u64 = 0x6e6f_6973_7966_6974;

impl Method for FittedMethod {
    fn name(&self) -> &str {
        match self {
            Self::Belief => "regions-observed-fitted",
            Self::Filter(_) => "regions-filter-fitted",
            Self::NoisyFilter(_) => "regions-filter-fitted-noisy",
        }
    }
    fn goals(&self) -> GoalKind {
        GoalKind::Regions
    }
    fn prepare<'f>(&self, floor: &'f Floor, training: &[Trajectory]) -> Box<dyn FloorPredictor + 'f> {
        let s = &floor.scenario;
        let fit = match *self {
            Self::Belief => {
                let walks = fit_walks(s, training, true);
                Fit::Belief(fit_likelihood(s.priors(), &walks, s.settings.likelihood).params)
            }
            Self::Filter(start) => Fit::Filter(fit_filter(s.priors(), &fit_walks(s, training, true), start).params),
            Self::NoisyFilter(start) => {
                let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(NOISY_FIT_SEED);
                let walks = fit_walks_with_false_observations(floor, training, NOISY_FIT_FALSE_RATE, &mut rng);
                Fit::Filter(fit_filter(s.priors(), &walks, start).params)
            }
        };
        Box::new(Prepared { floor, fit })
    }
}

#[derive(Debug, Clone, Copy)]
enum Fit {
    Belief(LikelihoodParams),
    Filter(FilterParams),
}

struct Prepared<'f> {
    floor: &'f Floor,
    fit: Fit,
}

impl Prepared<'_> {
    fn with(&self, priors: &PriorTables, start_object: Option<usize>, observations: &[Pose]) -> Vec<Vec<f64>> {
        let s = &self.floor.scenario;
        let last = start_object.map(|o| s.region_of_object_index(o));
        match self.fit {
            Fit::Belief(p) => {
                observations.iter().map(|pose| s.belief_with_params(&p, priors, pose, last).probabilities()).collect()
            }
            Fit::Filter(p) => super::filter::filter_walk(s, priors, last, p, observations),
        }
    }
}

impl FloorPredictor for Prepared<'_> {
    fn predict(&self, start_object: Option<usize>, observations: &[Pose]) -> Vec<Vec<f64>> {
        self.with(self.floor.scenario.priors(), start_object, observations)
    }
    fn predict_learned(&self, k: &Knowledge, start_object: Option<usize>, observations: &[Pose]) -> Vec<Vec<f64>> {
        self.with(&k.priors, start_object, observations)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::walk::shortest_trajectory;

    /// Without training walks the fitted rows are their unfitted methods, prediction for
    /// prediction.
    #[test]
    fn without_walks_they_are_the_unfitted_methods() {
        let floor = crate::testutil::corridor(&[("bed", 1.0), ("cup", 12.0), ("bottle", 18.0), ("toilet", 29.0)]);
        let walk = shortest_trajectory(&floor, "t".into(), 0, 3).unwrap().observations();
        let pairs: [(Box<dyn Method>, Box<dyn Method>); 2] = [
            (Box::new(FittedMethod::Belief), Box::new(super::super::RegionsMethod { observed: true })),
            (
                Box::new(FittedMethod::Filter(FilterParams::default())),
                Box::new(super::super::FilterMethod { observed: true, params: FilterParams::default() }),
            ),
        ];
        for (fitted, plain) in pairs {
            let a = fitted.prepare(&floor, &[]).predict(Some(0), &walk);
            let b = plain.prepare(&floor, &[]).predict(Some(0), &walk);
            assert_eq!(a, b, "{}", fitted.name());
        }
    }

    /// On the corridor the model says that people at the bed go on to the toilet (50 of 52
    /// times), but these people walk to the cup, the nearest goal. The paper's belief follows
    /// the prior all the way (the cup's likelihood is at most 20/3 times the toilet's, the
    /// prior 25 times smaller); fitted on such walks, both methods learn to trust the prior
    /// less and the distance more, and name the cup.
    #[test]
    fn the_fit_learns_what_the_walks_show() {
        use foresight_core::model::{InteractionModel, TransitionCounts};
        let mut floor = crate::testutil::corridor(&[("bed", 1.0), ("cup", 12.0), ("bottle", 18.0), ("toilet", 29.0)]);
        let mut counts = TransitionCounts::new();
        counts.add("bed", "toilet", 50);
        counts.add("bed", "cup", 1);
        counts.add("bed", "bottle", 1);
        let model = InteractionModel::new(&counts, 0.0, ["bed", "cup", "bottle", "toilet"]).unwrap();
        floor.scenario.set_model(model);
        let walk = shortest_trajectory(&floor, "t".into(), 0, 1).unwrap();
        let training = vec![walk.clone(); 5];
        let truth = floor.scenario.region_of_object_index(1).index();
        let hits = |m: &dyn Method| {
            let p = m.prepare(&floor, &training).predict(Some(0), &walk.observations());
            (p.iter().filter(|b| crate::metrics::most_likely(b) == Some(truth)).count(), p.len())
        };
        let (paper, n) = hits(&super::super::RegionsMethod { observed: true });
        assert_eq!(paper, 0, "the paper's belief names the toilet throughout");
        assert_eq!(hits(&FittedMethod::Belief), (n, n));
        let params = FilterParams::default();
        let (filter, _) = hits(&super::super::FilterMethod { observed: true, params });
        let (fitted, _) = hits(&FittedMethod::Filter(params));
        assert!(fitted > filter && fitted >= n - 1, "fitted filter {fitted} of {n}, configured {filter}");
    }
}
