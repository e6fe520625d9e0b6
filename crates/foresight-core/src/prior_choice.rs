//! Prequential choice of the prior: predict with the candidate prior that has predicted
//! this building's finished walks best so far.
//!
//! A learned interaction model converges to the rows of the behaviour it sees, and that is
//! not always the prior that predicts best with Eq. (1): the regional prior spreads a
//! class's mass over every region holding it, so a sharper, more correct class model can
//! give the beliefs less accuracy than the configured one (docs/evaluation/habits.md
//! measures it on the default behaviour). What matters to a robot is
//! the belief, so the candidates are judged by their beliefs: once a walk has ended at its
//! goal, each candidate is scored by the mean log-probability its belief (Eq. 6–8, from
//! the same path observations) gave that goal over the walk's observations — a proper
//! scoring rule, computed on walks the candidates had not seen (test, then train: Dawid's
//! prequential principle). The candidate with the highest total is used for the next walks;
//! ties go to the lower index, so the configured model (candidate 0 by convention) keeps
//! its place until another has done better.
//!
//! The score needs no extra path search: the observations of a pose are computed once and
//! combined with each candidate's prior.

use crate::belief::{likelihood, posterior, PathObservation};
use crate::regions::RegionId;

/// A belief that gives the goal less than this counts as this: one bad step costs at most
/// ln(1e-4) ≈ −9.2, so a single surprise cannot outweigh a building's history.
pub(crate) const PROBABILITY_FLOOR: f64 = 1e-4;

/// One walk's running log-scores: per candidate and region, the sum over the observations
/// so far of ln P(region | S) under that candidate's prior.
#[derive(Debug, Clone, PartialEq)]
pub struct WalkScore {
    sums: Vec<Vec<f64>>,
    steps: u32,
}

impl WalkScore {
    pub fn new(candidates: usize, regions: usize) -> Self {
        Self { sums: vec![vec![0.0; regions]; candidates], steps: 0 }
    }

    /// Adds one observation: `priors[k]` is candidate k's prior for this person now (given
    /// their last region, or Eq. 4), `observations` the paths to every region. An
    /// observation from which no region is reachable is not scored.
    pub fn observe(&mut self, priors: &[&[f64]], observations: &[Option<PathObservation>]) {
        assert_eq!(priors.len(), self.sums.len(), "one prior per candidate");
        let likelihoods: Vec<f64> = observations.iter().map(|o| likelihood(*o)).collect();
        let posteriors: Vec<Option<Vec<f64>>> = priors.iter().map(|p| posterior(p, &likelihoods)).collect();
        if posteriors.iter().any(Option::is_none) {
            return;
        }
        for (sums, post) in self.sums.iter_mut().zip(posteriors.into_iter().flatten()) {
            for (s, p) in sums.iter_mut().zip(post) {
                *s += p.max(PROBABILITY_FLOOR).ln();
            }
        }
        self.steps += 1;
    }

    /// Observations scored so far.
    pub fn steps(&self) -> u32 {
        self.steps
    }

    /// Per candidate, the mean log-probability of `goal` over the walk; `None` for a walk
    /// with nothing scored or a goal outside the regions.
    pub fn of_goal(&self, goal: RegionId) -> Option<Vec<f64>> {
        if self.steps == 0 {
            return None;
        }
        let n = f64::from(self.steps);
        self.sums.iter().map(|s| s.get(goal.index()).map(|x| x / n)).collect()
    }
}

/// The candidates' totals over the finished walks, and the choice they make.
#[derive(Debug, Clone, PartialEq)]
pub struct PriorChoice {
    totals: Vec<f64>,
    walks: u64,
    margin: f64,
}

/// How far, in nats of total score, another candidate must be ahead of the first (the
/// configured model) to replace it: e, a likelihood ratio of about 2.7 for the walks so
/// far. With no margin, the learned posterior takes over on a chance lead over a building's
/// first walks and costs accuracy where the configured model was the better one
/// (docs/evaluation/habits.md: −0.009 against −0.001 on the default behaviour, eight seeds); a larger
/// margin delays the gains where the building's behaviour is another.
pub const DEFAULT_MARGIN_NATS: f64 = 1.0;

impl PriorChoice {
    /// No walks yet, over `candidates`; `margin_nats` as [`DEFAULT_MARGIN_NATS`] (a
    /// negative or non-finite margin counts as 0).
    pub fn new(candidates: usize, margin_nats: f64) -> Self {
        Self::from_totals(vec![0.0; candidates], 0, margin_nats)
    }

    /// A choice restored from its totals (a state file).
    pub fn from_totals(totals: Vec<f64>, walks: u64, margin_nats: f64) -> Self {
        assert!(!totals.is_empty(), "at least one candidate");
        let margin = if margin_nats.is_finite() { margin_nats.max(0.0) } else { 0.0 };
        Self { totals, walks, margin }
    }

    /// Adds a finished walk's scores ([`WalkScore::of_goal`]), one per candidate.
    pub fn record(&mut self, scores: &[f64]) {
        assert_eq!(scores.len(), self.totals.len(), "one score per candidate");
        if scores.iter().all(|s| s.is_finite()) {
            self.totals.iter_mut().zip(scores).for_each(|(t, s)| *t += s);
            self.walks += 1;
        }
    }

    /// The candidate to predict with: the highest total, the lowest index on ties.
    pub fn chosen(&self) -> usize {
        let mut best = 0;
        for (k, &t) in self.totals.iter().enumerate() {
            let needed = if best == 0 { self.margin } else { 0.0 };
            if t > self.totals[best] + needed {
                best = k;
            }
        }
        best
    }

    pub fn totals(&self) -> &[f64] {
        &self.totals
    }

    /// Walks recorded.
    pub fn walks(&self) -> u64 {
        self.walks
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(length_m: f64) -> Option<PathObservation> {
        Some(PathObservation { length_m, heading_error_rad: 0.0 })
    }

    #[test]
    fn a_walk_scores_each_candidate_by_its_belief_in_the_goal_by_hand() {
        // Two regions at 1 m and 3 m: likelihoods 1/2 and 1/4. Candidate 0's prior is
        // uniform: beliefs (2/3, 1/3). Candidate 1's prior (0.2, 0.8): (0.1, 0.2)/0.3 =
        // (1/3, 2/3).
        let mut w = WalkScore::new(2, 2);
        let (uniform, skewed) = ([0.5, 0.5], [0.2, 0.8]);
        w.observe(&[&uniform, &skewed], &[at(1.0), at(3.0)]);
        w.observe(&[&uniform, &skewed], &[at(1.0), at(3.0)]);
        assert_eq!(w.steps(), 2);
        let goal1 = w.of_goal(RegionId(1)).unwrap();
        assert!((goal1[0] - (1.0f64 / 3.0).ln()).abs() < 1e-12);
        assert!((goal1[1] - (2.0f64 / 3.0).ln()).abs() < 1e-12);
        let mut choice = PriorChoice::new(2, 0.0);
        assert_eq!(choice.chosen(), 0, "before any walk, the first candidate");
        choice.record(&goal1);
        assert_eq!(choice.chosen(), 1, "the skewed prior predicted the far goal better");
        choice.record(&w.of_goal(RegionId(0)).unwrap());
        assert_eq!(choice.walks(), 2);
        assert_eq!(choice.chosen(), 0, "and exactly as much worse on the near one: a tie, back to the first");
        // Ahead by ln 2 ≈ 0.69 nats after one walk: not enough for a margin of 1 nat, enough after two.
        let mut guarded = PriorChoice::new(2, DEFAULT_MARGIN_NATS);
        guarded.record(&goal1);
        assert_eq!(guarded.chosen(), 0);
        guarded.record(&goal1);
        assert_eq!(guarded.chosen(), 1);
        assert!((guarded.totals()[1] - guarded.totals()[0] - 2.0 * 2f64.ln()).abs() < 1e-12);
    }

    #[test]
    fn zero_probabilities_are_floored_and_unreachable_poses_not_scored() {
        let mut w = WalkScore::new(2, 2);
        // Candidate 1 rules the goal out entirely.
        w.observe(&[&[0.5, 0.5], &[1.0, 0.0]], &[at(0.0), at(0.0)]);
        // Nothing reachable: not scored.
        w.observe(&[&[0.5, 0.5], &[1.0, 0.0]], &[None, None]);
        assert_eq!(w.steps(), 1);
        let s = w.of_goal(RegionId(1)).unwrap();
        assert!((s[0] - 0.5f64.ln()).abs() < 1e-12);
        assert!((s[1] - PROBABILITY_FLOOR.ln()).abs() < 1e-12);
        assert_eq!(w.of_goal(RegionId(2)), None, "no such region");
        assert_eq!(WalkScore::new(2, 2).of_goal(RegionId(0)), None, "nothing observed");
        let mut c = PriorChoice::new(2, 0.0);
        c.record(&[f64::NAN, 0.0]);
        assert_eq!(c.walks(), 0, "a score that is not a number is not recorded");
    }
}
