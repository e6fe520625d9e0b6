//! Beyond the paper: the recursive goal filter (`core::filter`) over activity regions,
//! `regions-filter` (last interaction observed) and `regions-filter-unobserved`.

use super::{FloorPredictor, Method};
use crate::floor::{Floor, GoalKind};
use crate::learn::Knowledge;
use foresight_core::filter::{FilterParams, GoalFilter};
use foresight_core::geometry::Pose;
use foresight_core::scenario::PriorTables;
use foresight_core::trajectory::Trajectory;

/// The benchmark observes one pose per second (docs/method.md §6).
pub const OBSERVATION_PERIOD_S: f64 = 1.0;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilterMethod {
    pub observed: bool,
    pub params: FilterParams,
}

impl Method for FilterMethod {
    fn name(&self) -> &str {
        if self.observed {
            "regions-filter"
        } else {
            "regions-filter-unobserved"
        }
    }
    fn goals(&self) -> GoalKind {
        GoalKind::Regions
    }
    fn prepare<'f>(&self, floor: &'f Floor, _training: &[Trajectory]) -> Box<dyn FloorPredictor + 'f> {
        Box::new(Prepared { floor, method: *self })
    }
}

struct Prepared<'f> {
    floor: &'f Floor,
    method: FilterMethod,
}

impl FloorPredictor for Prepared<'_> {
    fn predict(&self, start_object: Option<usize>, observations: &[Pose]) -> Vec<Vec<f64>> {
        self.with(self.floor.scenario.priors(), start_object, observations)
    }
    fn predict_learned(&self, k: &Knowledge, start_object: Option<usize>, observations: &[Pose]) -> Vec<Vec<f64>> {
        self.with(&k.priors, start_object, observations)
    }
}

impl Prepared<'_> {
    fn with(&self, priors: &PriorTables, start_object: Option<usize>, observations: &[Pose]) -> Vec<Vec<f64>> {
        let s = &self.floor.scenario;
        let last = start_object.filter(|_| self.method.observed).map(|o| s.region_of_object_index(o));
        filter_walk(s, priors, last, self.method.params, observations)
    }
}

/// The goal filter with `params` over one walk's observations, one every
/// [`OBSERVATION_PERIOD_S`], from the prior of `last`: the probabilities after each.
pub(super) fn filter_walk(
    scenario: &foresight_core::scenario::Scenario,
    priors: &PriorTables,
    last: Option<foresight_core::regions::RegionId>,
    params: foresight_core::filter::FilterParams,
    observations: &[Pose],
) -> Vec<Vec<f64>> {
    let mut filter = GoalFilter::with_prior(last, priors.prior(last).to_vec(), params);
    observations
        .iter()
        .enumerate()
        .map(|(i, pose)| {
            filter.update(scenario, pose, i as f64 * OBSERVATION_PERIOD_S);
            filter.probabilities().to_vec()
        })
        .collect()
}
