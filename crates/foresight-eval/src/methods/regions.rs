//! The paper's method: activity regions as goals, Eq. (7) with the last region observed,
//! Eq. (8) without it. Memoryless: every prediction uses only the current pose.

use super::{FloorPredictor, Method};
use crate::floor::{Floor, GoalKind};
use crate::learn::Knowledge;
use foresight_core::geometry::Pose;
use foresight_core::scenario::PriorTables;
use foresight_core::trajectory::Trajectory;

/// `regions-observed` / `regions-unobserved`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RegionsMethod {
    /// Use the start object's region as R_L (Eq. 7) or not (Eq. 8).
    pub observed: bool,
}

impl Method for RegionsMethod {
    fn name(&self) -> &str {
        if self.observed {
            "regions-observed"
        } else {
            "regions-unobserved"
        }
    }
    fn goals(&self) -> GoalKind {
        GoalKind::Regions
    }
    fn prepare<'f>(&self, floor: &'f Floor, _training: &[Trajectory]) -> Box<dyn FloorPredictor + 'f> {
        Box::new(Prepared { floor, observed: self.observed })
    }
}

struct Prepared<'f> {
    floor: &'f Floor,
    observed: bool,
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
        let last = start_object.filter(|_| self.observed).map(|o| s.region_of_object_index(o));
        observations.iter().map(|pose| s.belief_with(priors, pose, last).probabilities()).collect()
    }
}
