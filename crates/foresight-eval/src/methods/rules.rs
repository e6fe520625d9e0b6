//! The simple rules every method must beat to earn its keep on a site: `nearest-goal`,
//! `smallest-heading`, `likelihood-only` (Eq. 6 with no prior) and `prior-only` (the
//! interaction model with no observation). They run on every scenario beside the methods,
//! so that a table shows at once whether the method's extra machinery pays on the data.
//!
//! Each rule is a distribution over the candidate goals (the regions other than the one the
//! person just left, when it is observed; reachable ones only, for the rules that look at
//! the person), so that top 5 % and the distance are scored as for any method.

use super::{FloorPredictor, Method};
use crate::floor::{Floor, GoalKind};
use crate::learn::Knowledge;
use foresight_core::belief::likelihood;
use foresight_core::geometry::Pose;
use foresight_core::model::normalized;
use foresight_core::scenario::PriorTables;
use foresight_core::trajectory::Trajectory;

/// Which rule.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rule {
    /// The goal with the shortest path from the person: P ∝ (L + 1)^−1.
    NearestGoal,
    /// The goal whose centre lies most nearly straight ahead: P ∝ (Δ + 1)^−1 with Δ the
    /// angle between the person's heading and the straight line to the region's centre.
    SmallestHeading,
    /// Eq. 6 alone: P ∝ (L + 1)^−1 · (Δa + 1)^−1 (the paper's belief with a uniform prior).
    LikelihoodOnly,
    /// The regional prior alone, Eq. 1 (Eq. 4 when the last region is not observed): the
    /// start's most frequent successor wins.
    PriorOnly,
}

/// One simple rule as a benchmark method; it uses the start object when it is known.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RuleMethod {
    pub rule: Rule,
}

/// The four rules, in the order of the table.
pub fn rule_methods() -> Vec<Box<dyn Method>> {
    [Rule::NearestGoal, Rule::SmallestHeading, Rule::LikelihoodOnly, Rule::PriorOnly]
        .into_iter()
        .map(|rule| Box::new(RuleMethod { rule }) as Box<dyn Method>)
        .collect()
}

impl Method for RuleMethod {
    fn name(&self) -> &str {
        match self.rule {
            Rule::NearestGoal => "nearest-goal",
            Rule::SmallestHeading => "smallest-heading",
            Rule::LikelihoodOnly => "likelihood-only",
            Rule::PriorOnly => "prior-only",
        }
    }
    fn goals(&self) -> GoalKind {
        GoalKind::Regions
    }
    fn prepare<'f>(&self, floor: &'f Floor, _training: &[Trajectory]) -> Box<dyn FloorPredictor + 'f> {
        Box::new(Prepared { floor, rule: self.rule })
    }
    /// `prior-only` is the model itself: with `--learn` it predicts with the learned one.
    fn learns(&self) -> bool {
        self.rule == Rule::PriorOnly
    }
}

struct Prepared<'f> {
    floor: &'f Floor,
    rule: Rule,
}

impl Prepared<'_> {
    fn with(&self, priors: &PriorTables, start_object: Option<usize>, observations: &[Pose]) -> Vec<Vec<f64>> {
        let s = &self.floor.scenario;
        let last = start_object.map(|o| s.region_of_object_index(o));
        if self.rule == Rule::PriorOnly {
            return vec![priors.prior(last).to_vec(); observations.len()];
        }
        let candidate = |i: usize| last.is_none_or(|l| l.index() != i);
        observations
            .iter()
            .map(|pose| {
                let weights: Vec<f64> = s
                    .observe(pose)
                    .iter()
                    .enumerate()
                    .map(|(i, o)| match (o, candidate(i)) {
                        (Some(o), true) => match self.rule {
                            Rule::NearestGoal => 1.0 / (o.length_m + 1.0),
                            Rule::SmallestHeading => 1.0 / (pose.heading_error_to(s.regions[i].center) + 1.0),
                            _ => likelihood(Some(*o)),
                        },
                        _ => 0.0,
                    })
                    .collect();
                normalized(weights)
            })
            .collect()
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

    /// On the corridor bed (x 1), cup (12), bottle (18), toilet (29), a walk from the bed
    /// to the toilet: the nearest goal is the cup until the person is past it, and every
    /// goal ahead is straight ahead, so the heading rule ties them and the lowest region
    /// index (in the corridor's order) wins; the bed, the start, never has any weight.
    #[test]
    fn the_rules_by_hand_on_one_corridor() {
        let floor = crate::testutil::corridor(&[("bed", 1.0), ("cup", 12.0), ("bottle", 18.0), ("toilet", 29.0)]);
        let region = |o: usize| floor.scenario.region_of_object_index(o).index();
        let walk = shortest_trajectory(&floor, "t".into(), 0, 3).unwrap().observations();
        let nearest = RuleMethod { rule: Rule::NearestGoal }.prepare(&floor, &[]).predict(Some(0), &walk);
        let first = &nearest[0];
        assert_eq!(first[region(0)], 0.0, "the start region is not a candidate");
        // At x ≈ 1: L ≈ 11, 17, 28 to the cup, bottle and toilet: weights 1/(L+1) normalised.
        let l: Vec<f64> = (1..4).map(|o| floor.scenario.observe(&walk[0])[region(o)].unwrap().length_m).collect();
        let w: Vec<f64> = l.iter().map(|l| 1.0 / (l + 1.0)).collect();
        let total: f64 = w.iter().sum();
        for (o, w) in (1..4).zip(&w) {
            assert!((first[region(o)] - w / total).abs() < 1e-12);
        }
        assert_eq!(crate::metrics::most_likely(&nearest[5]), Some(region(1)));
        assert_eq!(crate::metrics::most_likely(nearest.last().unwrap()), Some(region(3)));
        let heading = RuleMethod { rule: Rule::SmallestHeading }.prepare(&floor, &[]).predict(Some(0), &walk);
        // Walking along +x, every goal ahead has Δ ≈ 0 (they lie on the corridor's axis).
        let ahead = &heading[2];
        assert!((ahead[region(1)] - ahead[region(3)]).abs() < 0.05, "{ahead:?}");
        let prior = RuleMethod { rule: Rule::PriorOnly }.prepare(&floor, &[]).predict(Some(0), &walk);
        let expected = floor.scenario.prior(Some(foresight_core::regions::RegionId(region(0) as u32)));
        assert!(prior.iter().all(|p| p.as_slice() == expected));
    }
}
