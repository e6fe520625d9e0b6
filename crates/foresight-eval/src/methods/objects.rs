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

/// `objects-observed-by-region`: [`ObjectsMethod`]'s posterior over objects summed over
/// each region's objects, and scored as a region prediction. Not a method of the paper: it
/// measures how much of the object baseline's gap to the regions method is the counting of
/// goals (an object prediction is wrong when it names the other chair at the same table)
/// rather than the object-level model and likelihood (docs/evaluation/paper.md, "The objects baseline").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ObjectsByRegion;

impl Method for ObjectsByRegion {
    fn name(&self) -> &str {
        "objects-observed-by-region"
    }
    fn goals(&self) -> GoalKind {
        GoalKind::Regions
    }
    fn prepare<'f>(&self, floor: &'f Floor, training: &[Trajectory]) -> Box<dyn FloorPredictor + 'f> {
        Box::new(ByRegion { floor, objects: ObjectsMethod { observed: true }.prepare(floor, training) })
    }
}

struct ByRegion<'f> {
    floor: &'f Floor,
    objects: Box<dyn FloorPredictor + 'f>,
}

impl FloorPredictor for ByRegion<'_> {
    fn predict(&self, start_object: Option<usize>, observations: &[Pose]) -> Vec<Vec<f64>> {
        let s = &self.floor.scenario;
        self.objects
            .predict(start_object, observations)
            .into_iter()
            .map(|p| s.regions.iter().map(|r| r.objects.iter().map(|&o| p[o]).sum()).collect())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::corridor;

    #[test]
    fn by_region_sums_the_object_posterior_over_each_region() {
        // Two chairs at one table (one region), a sofa far away (another).
        let floor = corridor(&[("chair", 3.0), ("chair", 3.4), ("table", 3.2), ("sofa", 25.0)]);
        let s = &floor.scenario;
        assert_eq!(s.regions.len(), 2, "the chairs and the table form one region");
        let pose = Pose::new(10.0, 1.0, 0.0);
        let objects = ObjectsMethod { observed: true }.prepare(&floor, &[]).predict(Some(0), &[pose]);
        let regions = ObjectsByRegion.prepare(&floor, &[]).predict(Some(0), &[pose]);
        assert_eq!(regions[0].len(), s.regions.len());
        for r in &s.regions {
            let sum: f64 = r.objects.iter().map(|&i| objects[0][i]).sum();
            assert!((regions[0][r.id.index()] - sum).abs() < 1e-12);
        }
        let total: f64 = regions[0].iter().sum();
        assert!((total - 1.0).abs() < 1e-9 || total == 0.0, "a distribution: {total}");
    }
}
