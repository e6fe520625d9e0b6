//! Learned variants of the model-based methods (`<method>-learned`): the same predictor,
//! given per walk the model learned so far ([`crate::learn`]); and `<method>-site-trained`,
//! the same predictor with a fixed model trained on the site's own transitions (the
//! reference a learned model should approach).

use super::{FloorPredictor, Method};
use crate::floor::{Floor, GoalKind};
use crate::learn::Knowledge;
use foresight_core::geometry::Pose;
use foresight_core::model::{InteractionModel, TransitionCounts};
use foresight_core::trajectory::Trajectory;

/// `<base>-learned`: predicts with the knowledge the runner gives it per walk.
pub struct Learned {
    base: Box<dyn Method>,
    name: String,
}

impl Learned {
    pub fn new(base: Box<dyn Method>) -> Self {
        let name = format!("{}-learned", base.name());
        Self { base, name }
    }
}

impl Method for Learned {
    fn name(&self) -> &str {
        &self.name
    }
    fn goals(&self) -> GoalKind {
        self.base.goals()
    }
    fn prepare<'f>(&self, floor: &'f Floor, training: &[Trajectory]) -> Box<dyn FloorPredictor + 'f> {
        self.base.prepare(floor, training)
    }
    fn learns(&self) -> bool {
        true
    }
}

/// `<base>-site-trained`: the base predictor with a fixed model from `counts`.
pub struct SiteTrained {
    base: Box<dyn Method>,
    name: String,
    counts: TransitionCounts,
    alpha: f64,
}

impl SiteTrained {
    pub fn new(base: Box<dyn Method>, counts: TransitionCounts, alpha: f64) -> Self {
        let name = format!("{}-site-trained", base.name());
        Self { base, name, counts, alpha }
    }
}

impl Method for SiteTrained {
    fn name(&self) -> &str {
        &self.name
    }
    fn goals(&self) -> GoalKind {
        self.base.goals()
    }
    fn prepare<'f>(&self, floor: &'f Floor, training: &[Trajectory]) -> Box<dyn FloorPredictor + 'f> {
        let s = &floor.scenario;
        let model = InteractionModel::new(&self.counts, self.alpha, s.objects.iter().map(|o| o.class.as_str()))
            .expect("alpha checked by the caller");
        Box::new(Fixed { inner: self.base.prepare(floor, training), knowledge: Knowledge::of_model(s, model) })
    }
}

struct Fixed<'f> {
    inner: Box<dyn FloorPredictor + 'f>,
    knowledge: Knowledge,
}

impl FloorPredictor for Fixed<'_> {
    fn predict(&self, start_object: Option<usize>, observations: &[Pose]) -> Vec<Vec<f64>> {
        self.inner.predict_learned(&self.knowledge, start_object, observations)
    }
}
