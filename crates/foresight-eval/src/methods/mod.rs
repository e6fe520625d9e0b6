//! The prediction methods the benchmark compares, behind one small trait.
//!
//! A [`Method`] is prepared once per floor ([`Method::prepare`]: tables, fields, training)
//! into a [`FloorPredictor`], which then predicts along one trajectory at a time. To add a
//! method: implement both traits and add it to [`standard_methods`] (or pass it to
//! [`crate::run`] yourself); its name becomes a key of `methods` in `eval --json`.

mod filter;
mod fitted;
mod hmm;
mod learned;
mod objects;
mod oracle;
mod practical;
mod regions;
mod rules;

pub use filter::{FilterMethod, OBSERVATION_PERIOD_S};
pub use fitted::{FittedMethod, NOISY_FIT_FALSE_RATE};
pub use hmm::{HmmSettings, MarkovChains, TrajectoryHmm};
pub use learned::{Learned, SiteTrained};
pub use objects::{ObjectsByRegion, ObjectsMethod};
pub use oracle::BayesCeiling;
pub use practical::LearnedCeiling;
pub use regions::{RegionsLastObject, RegionsMethod};
pub use rules::{rule_methods, Rule, RuleMethod};

use super::floor::{Floor, GoalKind};
use super::learn::Knowledge;
use foresight_core::geometry::Pose;
use foresight_core::trajectory::Trajectory;

/// One way of predicting the next navigation goal.
pub trait Method: Send + Sync {
    /// The key in reports (`regions-observed`, ...).
    fn name(&self) -> &str;
    /// Whether it predicts regions or single objects.
    fn goals(&self) -> GoalKind;
    /// Everything the method computes once per floor. `training` are trajectories on this
    /// floor disjoint from the test set (only learning methods look at them).
    fn prepare<'f>(&self, floor: &'f Floor, training: &[Trajectory]) -> Box<dyn FloorPredictor + 'f>;
    /// Whether the runner gives it the model learned so far for each walk
    /// ([`FloorPredictor::predict_learned`], `eval --learn`).
    fn learns(&self) -> bool {
        false
    }
}

/// A method ready to predict on one floor.
pub trait FloorPredictor: Send + Sync {
    /// One distribution over the goals (indexed like the floor's regions or objects) per
    /// observation. Output `i` may depend only on `observations[..=i]`: the benchmark asks
    /// for the whole trajectory at once so that stateful filters need no extra protocol.
    /// `start_object` is the object the person used last, when it was observed. An
    /// all-zero distribution means "no prediction" (scored as wrong).
    fn predict(&self, start_object: Option<usize>, observations: &[Pose]) -> Vec<Vec<f64>>;
    /// [`Self::predict`] with another interaction model and its priors in place of the
    /// scenario's (a learned one). Methods that use no model ignore it.
    fn predict_learned(
        &self,
        _knowledge: &Knowledge,
        start_object: Option<usize>,
        observations: &[Pose],
    ) -> Vec<Vec<f64>> {
        self.predict(start_object, observations)
    }
}

/// The methods whose prior is the interaction model, in their `-learned` variant
/// (`eval --learn`), in the order of [`standard_methods`]; the filters with `params`.
pub fn learned_methods(params: foresight_core::filter::FilterParams) -> Vec<Box<dyn Method>> {
    vec![
        Box::new(Learned::new(Box::new(RegionsMethod { observed: true }))),
        Box::new(Learned::new(Box::new(RegionsMethod { observed: false }))),
        Box::new(Learned::new(Box::new(ObjectsMethod { observed: true }))),
        Box::new(Learned::new(Box::new(FilterMethod { observed: true, params }))),
        Box::new(Learned::new(Box::new(FilterMethod { observed: false, params }))),
    ]
}

/// The paper's five rows of Table 1, in its order, then the goal filter (beyond the paper)
/// with `params`.
pub fn standard_methods(params: foresight_core::filter::FilterParams) -> Vec<Box<dyn Method>> {
    vec![
        Box::new(RegionsMethod { observed: true }),
        Box::new(RegionsMethod { observed: false }),
        Box::new(ObjectsMethod { observed: true }),
        Box::new(ObjectsMethod { observed: false }),
        Box::new(TrajectoryHmm::default()),
        Box::new(FilterMethod { observed: true, params }),
        Box::new(FilterMethod { observed: false, params }),
    ]
}

/// The simple rules ([`rule_methods`]) and the methods fitted to the floor's training
/// walks (the filters from `params`): the rows that follow [`standard_methods`] in `eval`.
pub fn reference_and_fitted_methods(params: foresight_core::filter::FilterParams) -> Vec<Box<dyn Method>> {
    let mut methods = rule_methods();
    methods.push(Box::new(RegionsLastObject));
    methods.push(Box::new(FittedMethod::Belief));
    methods.push(Box::new(FittedMethod::Filter(params)));
    methods.push(Box::new(FittedMethod::NoisyFilter(params)));
    methods
}
