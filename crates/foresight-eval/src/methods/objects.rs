//! The object-based predecessor [7] (docs/method.md §7): the same Eq. (6)–(8) with single
//! objects as goals, the object-level model I(τ | τ_L) as prior, and the path to the
//! object's own goal cell in the likelihood.

use super::{FloorPredictor, Method};
use crate::floor::{Floor, GoalKind};
use crate::learn::Knowledge;
use foresight_core::belief::{likelihood, posterior};
use foresight_core::geometry::Pose;
use foresight_core::model::object_prior;
use foresight_core::model::InteractionModel;
use foresight_core::trajectory::Trajectory;

/// `objects-observed` / `objects-unobserved`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ObjectsMethod {
    /// Prior given the start object (Eq. 7 analogue) or its marginal (Eq. 8 analogue).
    pub observed: bool,
}

impl Method for ObjectsMethod {
    fn name(&self) -> &str {
        if self.observed {
            "objects-observed"
        } else {
            "objects-unobserved"
        }
    }
    fn goals(&self) -> GoalKind {
        GoalKind::Objects
    }
    fn prepare<'f>(&self, floor: &'f Floor, _training: &[Trajectory]) -> Box<dyn FloorPredictor + 'f> {
        let s = &floor.scenario;
        let classes: Vec<&str> = s.objects.iter().map(|o| o.class.as_str()).collect();
        // The unobserved prior is a sum over every possible last object: compute it once.
        let unobserved = (!self.observed).then(|| object_prior(&s.model, &classes, None));
        Box::new(Prepared { floor, observed: self.observed, unobserved })
    }
}

struct Prepared<'f> {
    floor: &'f Floor,
    observed: bool,
    unobserved: Option<Vec<f64>>,
}

impl FloorPredictor for Prepared<'_> {
    fn predict(&self, start_object: Option<usize>, observations: &[Pose]) -> Vec<Vec<f64>> {
        let s = &self.floor.scenario;
        let prior = match (&self.unobserved, start_object.filter(|_| self.observed)) {
            (Some(p), _) => p.clone(),
            (None, last) => {
                let classes: Vec<&str> = s.objects.iter().map(|o| o.class.as_str()).collect();
                object_prior(&s.model, &classes, last)
            }
        };
        self.with(prior, observations)
    }
    fn predict_learned(&self, k: &Knowledge, start_object: Option<usize>, observations: &[Pose]) -> Vec<Vec<f64>> {
        self.with(self.prior_of(&k.model, start_object), observations)
    }
}

impl Prepared<'_> {
    fn prior_of(&self, model: &InteractionModel, start_object: Option<usize>) -> Vec<f64> {
        let classes: Vec<&str> = self.floor.scenario.objects.iter().map(|o| o.class.as_str()).collect();
        object_prior(model, &classes, start_object.filter(|_| self.observed))
    }

    fn with(&self, prior: Vec<f64>, observations: &[Pose]) -> Vec<Vec<f64>> {
        let n = self.floor.scenario.objects.len();
        observations
            .iter()
            .map(|pose| {
                let lik: Vec<f64> = self.floor.observe_objects(pose).into_iter().map(likelihood).collect();
                posterior(&prior, &lik).unwrap_or_else(|| vec![0.0; n])
            })
            .collect()
    }
}
