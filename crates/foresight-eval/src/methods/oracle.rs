//! `bayes-ceiling`: not a method a robot could run, but the best any method can score on
//! this benchmark's clean walks. It knows what generated them: the true behaviour (not a
//! model learned from 161 transitions), the goal choice, and that a walk is the field's
//! shortest path at 1 m/s. Its belief after each observation is the exact posterior
//! P(goal region | start object, observations so far) under that generator, so no causal
//! predictor can have a higher expected accuracy on the same walks: the ceiling against
//! which a target such as "accuracy ≥ 0.85" can be judged (docs/evaluation/filter.md, "The ceiling").
//!
//! With false observations (Fig. 8) it is still exact: a false pose is a random point with
//! a random heading, which coincides with a candidate walk's pose with probability 0, so an
//! observation that matches no candidate carries no information and is ignored, and one that
//! matches some candidates rules out the others. Human-like walks match no candidate; there
//! it falls back to the prior and means nothing. It needs the start object (observed).

use super::{FloorPredictor, Method};
use crate::behaviour::Behaviour;
use crate::floor::{Floor, GoalKind};
use crate::walk::{goal_distribution, shortest_trajectory, GoalChoice};
use foresight_core::geometry::Pose;
use foresight_core::model::normalized;
use foresight_core::trajectory::Trajectory;

/// The Bayes-optimal predictor of the benchmark's own generator (see the module docs).
#[derive(Debug, Clone)]
pub struct BayesCeiling {
    pub behaviour: Behaviour,
    pub choice: GoalChoice,
}

impl Method for BayesCeiling {
    fn name(&self) -> &str {
        "bayes-ceiling"
    }
    fn goals(&self) -> GoalKind {
        GoalKind::Regions
    }
    fn prepare<'f>(&self, floor: &'f Floor, _training: &[Trajectory]) -> Box<dyn FloorPredictor + 'f> {
        let walks = floor.scenario.objects.iter().map(|_| std::sync::OnceLock::new()).collect();
        Box::new(Prepared { floor, behaviour: self.behaviour.clone(), choice: self.choice, walks })
    }
}

/// A candidate walk: its goal region, its probability, its observations.
type Candidate = (usize, f64, Vec<Pose>);

struct Prepared<'f> {
    floor: &'f Floor,
    behaviour: Behaviour,
    choice: GoalChoice,
    /// Per start object, every walk the generator could make from it: computed once, on
    /// the first trajectory that starts there (many test walks share a start object).
    walks: Vec<std::sync::OnceLock<Vec<Candidate>>>,
}

impl Prepared<'_> {
    /// Every walk the generator could have made from `start`, with its probability.
    fn candidates(&self, start: usize) -> &[Candidate] {
        self.walks[start].get_or_init(|| {
            let s = &self.floor.scenario;
            goal_distribution(self.floor, &self.behaviour, self.choice, start)
                .into_iter()
                .filter_map(|(goal, p)| {
                    let walk = shortest_trajectory(self.floor, String::new(), start, goal)?;
                    Some((s.region_of_object_index(goal).index(), p, walk.observations()))
                })
                .collect()
        })
    }
}

/// Two poses of walks generated the same way are the same pose.
fn same(a: &Pose, b: &Pose) -> bool {
    (a.x - b.x).abs() < 1e-9 && (a.y - b.y).abs() < 1e-9 && (a.theta - b.theta).abs() < 1e-9
}

impl FloorPredictor for Prepared<'_> {
    fn predict(&self, start_object: Option<usize>, observations: &[Pose]) -> Vec<Vec<f64>> {
        let s = &self.floor.scenario;
        let regions = s.regions.len();
        let Some(start) = start_object else { return vec![vec![0.0; regions]; observations.len()] };
        let candidates = self.candidates(start);
        let mut alive = vec![true; candidates.len()];
        observations
            .iter()
            .enumerate()
            .map(|(i, o)| {
                let matches: Vec<bool> =
                    candidates.iter().map(|(_, _, w)| w.get(i).is_some_and(|q| same(q, o))).collect();
                if matches.iter().zip(&alive).any(|(&m, &a)| m && a) {
                    alive.iter_mut().zip(&matches).for_each(|(a, &m)| *a &= m);
                }
                let mut belief = vec![0.0; regions];
                for ((region, p, _), _) in candidates.iter().zip(&alive).filter(|(_, &a)| a) {
                    belief[*region] += p;
                }
                normalized(belief)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use foresight_core::model::TransitionCounts;

    /// A corridor with four regions in a row, bed at x 1, cup 12, bottle 18, toilet 29; from
    /// the bed people go to the cup (1), the bottle (1) or the toilet (2). All three walks
    /// share their first 10 m: the prior until the cup is passed, then the cup is ruled
    /// out, then the bottle; a false observation in between changes nothing.
    #[test]
    fn posterior_by_hand_on_one_shared_path() {
        let floor = crate::testutil::corridor(&[("bed", 1.0), ("cup", 12.0), ("bottle", 18.0), ("toilet", 29.0)]);
        let mut weights = TransitionCounts::new();
        weights.add("bed", "cup", 1);
        weights.add("bed", "bottle", 1);
        weights.add("bed", "toilet", 2);
        let method = BayesCeiling { behaviour: Behaviour::new(&weights), choice: GoalChoice::Nearest };
        let p = method.prepare(&floor, &[]);
        let region = |o: usize| floor.scenario.region_of_object_index(o).index();
        let (cup, bottle, toilet) = (region(1), region(2), region(3));
        let walk = shortest_trajectory(&floor, "t".into(), 0, 3).unwrap().observations();
        assert!(walk.len() >= 27, "one observation per metre of 28 m");
        let mut observed = walk.clone();
        observed[14] = Pose::new(5.0, 0.3, 2.0); // a false observation
        let beliefs = p.predict(Some(0), &observed);
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        for (i, b) in beliefs.iter().enumerate() {
            let expected = match i {
                // The cup walk's last observation is its pose at 10 m (it arrives at 11 m).
                0..=10 => [0.25, 0.25, 0.5],
                11..=16 => [0.0, 1.0 / 3.0, 2.0 / 3.0],
                _ => [0.0, 0.0, 1.0],
            };
            assert!(
                close(b[cup], expected[0]) && close(b[bottle], expected[1]) && close(b[toilet], expected[2]),
                "observation {i}: {b:?}"
            );
        }
        // Without the start object it makes no prediction.
        assert!(p.predict(None, &walk).iter().all(|b| b.iter().all(|&x| x == 0.0)));
    }
}
