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

/// `regions-observed-last-object`: the paper's belief with the regional prior given the
/// class of the object used last rather than every type of its region (the service's
/// `prior = "object"`, [`PriorTables::prior_given_class`]). Beyond the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RegionsLastObject;

impl Method for RegionsLastObject {
    fn name(&self) -> &str {
        "regions-observed-last-object"
    }
    fn goals(&self) -> GoalKind {
        GoalKind::Regions
    }
    fn prepare<'f>(&self, floor: &'f Floor, _training: &[Trajectory]) -> Box<dyn FloorPredictor + 'f> {
        let s = &floor.scenario;
        let priors = s.priors().clone().with_class_rows(&s.model, &s.regions, s.settings.prior);
        Box::new(LastObject { floor, priors })
    }
}

struct LastObject<'f> {
    floor: &'f Floor,
    /// The scenario's priors with their rows given the last object's class.
    priors: PriorTables,
}

impl FloorPredictor for LastObject<'_> {
    fn predict(&self, start_object: Option<usize>, observations: &[Pose]) -> Vec<Vec<f64>> {
        let s = &self.floor.scenario;
        let last = start_object.map(|o| (s.region_of_object_index(o), s.objects[o].class.as_str()));
        let prior = self.priors.prior_given_class(last.map(|l| l.0), last.map(|l| l.1));
        observations
            .iter()
            .map(|pose| {
                let likelihoods: Vec<f64> =
                    s.observe(pose).into_iter().map(|o| s.settings.likelihood.likelihood(o)).collect();
                foresight_core::belief::posterior(&prior, &likelihoods).unwrap_or_else(|| vec![0.0; prior.len()])
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::corridor_with_model;
    use foresight_core::model::{InteractionModel, TransitionCounts};

    /// A chair and a table at one spot (one region), a sofa and a bed far apart; who used
    /// the chair goes to the sofa, who used the table to the bed, who used the sofa or the
    /// bed to the chair.
    fn floor() -> Floor {
        let mut c = TransitionCounts::new();
        c.add("chair", "sofa", 9);
        c.add("table", "bed", 9);
        c.add("sofa", "chair", 9);
        c.add("bed", "chair", 9);
        let model = InteractionModel::new(&c, 0.0, []).unwrap();
        let objects = [("chair", 3.0), ("table", 3.2), ("sofa", 12.0), ("bed", 26.0)];
        Floor::new("corridor", corridor_with_model(&objects, model))
    }

    #[test]
    fn the_last_objects_class_conditions_the_prior_and_a_one_type_region_is_eq_1() {
        let floor = floor();
        let s = &floor.scenario;
        assert_eq!(s.regions.len(), 3, "the chair and the table form one region");
        let poses = [Pose::new(18.0, 1.0, 0.0), Pose::new(18.0, 1.0, std::f64::consts::PI)];
        let sofa = s.region_of_object_index(2).index();
        let bed = s.region_of_object_index(3).index();
        // From the sofa's one-type region: exactly the paper's belief.
        let paper = RegionsMethod { observed: true }.prepare(&floor, &[]).predict(Some(2), &poses);
        let ours = RegionsLastObject.prepare(&floor, &[]).predict(Some(2), &poses);
        for (a, b) in paper.iter().flatten().zip(ours.iter().flatten()) {
            assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        }
        // From the chair: Eq. (1) gives the sofa and the bed the same prior (the chair's and
        // the table's rows added); the chair alone gives the bed none.
        let eq1 = RegionsMethod { observed: true }.prepare(&floor, &[]).predict(Some(0), &poses);
        let chair = RegionsLastObject.prepare(&floor, &[]).predict(Some(0), &poses);
        let table = RegionsLastObject.prepare(&floor, &[]).predict(Some(1), &poses);
        assert!(eq1[0][bed] > 0.2 && eq1[0][sofa] > 0.2, "{:?}", eq1[0]);
        assert_eq!((chair[0][sofa], chair[0][bed]), (1.0, 0.0));
        assert_eq!((table[1][sofa], table[1][bed]), (0.0, 1.0));
    }
}
