//! `learned-ceiling`: the practical ceiling. The exact posterior of [`super::BayesCeiling`]
//! with only what a deployed predictor could know: the interaction model it was given (or
//! has learned) in place of the true behaviour table, and the same walk model (a walk goes
//! to the nearest object of the next class along the field's shortest path at 1 m/s). A
//! method with the same training data can approach it; the gap to `bayes-ceiling` is what
//! the data lacks, the gap below it is what the method loses.
//!
//! The next class after the start object's is drawn with I(class | start class) among
//! the classes with a candidate goal, renormalised. False observations are handled as in
//! `bayes-ceiling`: one that matches no candidate walk is ignored.

use super::{FloorPredictor, Method};
use crate::floor::{Floor, GoalKind};
use crate::learn::Knowledge;
use crate::walk::{goal_candidates, shortest_trajectory, GoalChoice};
use foresight_core::geometry::Pose;
use foresight_core::model::{normalized, InteractionModel};
use foresight_core::trajectory::Trajectory;
use std::sync::OnceLock;

/// The Bayes-optimal predictor under the predictor's own model (module docs).
#[derive(Debug, Clone, Copy)]
pub struct LearnedCeiling {
    pub choice: GoalChoice,
}

impl Method for LearnedCeiling {
    fn name(&self) -> &str {
        "learned-ceiling"
    }
    fn goals(&self) -> GoalKind {
        GoalKind::Regions
    }
    fn prepare<'f>(&self, floor: &'f Floor, _training: &[Trajectory]) -> Box<dyn FloorPredictor + 'f> {
        let walks = floor.scenario.objects.iter().map(|_| OnceLock::new()).collect();
        Box::new(Prepared { floor, choice: self.choice, walks })
    }
}

/// A candidate walk: the goal's class, its share of the class, its region, its observations.
struct Candidate {
    class: String,
    share: f64,
    region: usize,
    observations: Vec<Pose>,
}

struct Prepared<'f> {
    floor: &'f Floor,
    choice: GoalChoice,
    /// Per start object, every walk the walk model could make from it (computed once).
    walks: Vec<OnceLock<Vec<Candidate>>>,
}

/// Two poses of walks generated the same way are the same pose.
fn same(a: &Pose, b: &Pose) -> bool {
    (a.x - b.x).abs() < 1e-9 && (a.y - b.y).abs() < 1e-9 && (a.theta - b.theta).abs() < 1e-9
}

impl Prepared<'_> {
    fn candidates(&self, start: usize) -> &[Candidate] {
        self.walks[start].get_or_init(|| {
            let s = &self.floor.scenario;
            goal_candidates(self.floor, self.choice, start)
                .into_iter()
                .filter_map(|(class, goal, share)| {
                    let walk = shortest_trajectory(self.floor, String::new(), start, goal)?;
                    Some(Candidate {
                        class,
                        share,
                        region: s.region_of_object_index(goal).index(),
                        observations: walk.observations(),
                    })
                })
                .collect()
        })
    }

    fn with(&self, model: &InteractionModel, start_object: Option<usize>, observations: &[Pose]) -> Vec<Vec<f64>> {
        let s = &self.floor.scenario;
        let regions = s.regions.len();
        let Some(start) = start_object else { return vec![vec![0.0; regions]; observations.len()] };
        let candidates = self.candidates(start);
        let from = &s.objects[start].class;
        let weight: Vec<f64> = candidates.iter().map(|c| model.transition(from, &c.class) * c.share).collect();
        let mut alive = vec![true; candidates.len()];
        observations
            .iter()
            .enumerate()
            .map(|(i, o)| {
                let matches: Vec<bool> =
                    candidates.iter().map(|c| c.observations.get(i).is_some_and(|q| same(q, o))).collect();
                if matches.iter().zip(&alive).any(|(&m, &a)| m && a) {
                    alive.iter_mut().zip(&matches).for_each(|(a, &m)| *a &= m);
                }
                let mut belief = vec![0.0; regions];
                for ((c, w), _) in candidates.iter().zip(&weight).zip(&alive).filter(|(_, &a)| a) {
                    belief[c.region] += w;
                }
                normalized(belief)
            })
            .collect()
    }
}

impl FloorPredictor for Prepared<'_> {
    fn predict(&self, start_object: Option<usize>, observations: &[Pose]) -> Vec<Vec<f64>> {
        self.with(&self.floor.scenario.model, start_object, observations)
    }
    fn predict_learned(&self, k: &Knowledge, start_object: Option<usize>, observations: &[Pose]) -> Vec<Vec<f64>> {
        self.with(&k.model, start_object, observations)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::behaviour::Behaviour;
    use crate::methods::BayesCeiling;
    use foresight_core::model::TransitionCounts;

    /// Bed at x 1, cup 12, bottle 18, toilet 29 on one corridor (every walk from the bed
    /// shares its first 10 m). With a model whose bed row is cup 1 : bottle 1 : toilet 2
    /// (α = 0), the practical ceiling is the oracle of a behaviour table with those weights.
    #[test]
    fn equals_the_oracle_when_the_model_is_the_truth() {
        let floor = crate::testutil::corridor(&[("bed", 1.0), ("cup", 12.0), ("bottle", 18.0), ("toilet", 29.0)]);
        let mut weights = TransitionCounts::new();
        weights.add("bed", "cup", 1);
        weights.add("bed", "bottle", 1);
        weights.add("bed", "toilet", 2);
        let oracle =
            BayesCeiling { behaviour: Behaviour::new(&weights), choice: GoalChoice::Nearest }.prepare(&floor, &[]);
        let ceiling = LearnedCeiling { choice: GoalChoice::Nearest }.prepare(&floor, &[]);
        let model = InteractionModel::new(&weights, 0.0, ["bed", "cup", "bottle", "toilet"]).unwrap();
        let knowledge = Knowledge::of_model(&floor.scenario, model);
        for goal in 1..4 {
            let mut walk = shortest_trajectory(&floor, "t".into(), 0, goal).unwrap().observations();
            walk[3] = Pose::new(5.0, 0.3, 2.0); // a false observation changes neither
            let a = oracle.predict(Some(0), &walk);
            let b = ceiling.predict_learned(&knowledge, Some(0), &walk);
            for (x, y) in a.iter().zip(&b) {
                assert!(x.iter().zip(y).all(|(p, q)| (p - q).abs() < 1e-12), "{x:?} vs {y:?}");
            }
        }
        // The corridor's own model (every pair once, α = 1) gives the bed row 1 : 1 : 1 over
        // the three goals until the cup is passed.
        let first = ceiling.predict(Some(0), &shortest_trajectory(&floor, "t".into(), 0, 3).unwrap().observations());
        let region = |o: usize| floor.scenario.region_of_object_index(o).index();
        assert!((first[0][region(1)] - 1.0 / 3.0).abs() < 1e-12 && (first[0][region(3)] - 1.0 / 3.0).abs() < 1e-12);
        assert!(ceiling.predict(None, &first_obs(&floor)).iter().all(|b| b.iter().all(|&x| x == 0.0)));
    }

    fn first_obs(floor: &Floor) -> Vec<Pose> {
        shortest_trajectory(floor, "t".into(), 0, 2).unwrap().observations()
    }
}
