//! The "true" behaviour of the simulated people: a class-to-class transition table
//! written from common sense (`config/behaviour.csv`), which generates both the
//! interaction data the predictor learns from and the test transitions it is scored on.
//!
//! The predictor never sees this table. It sees only the 161 transitions sampled from it
//! (the paper's 161 recorded human-object transitions, docs/method.md §6), counted into
//! `config/interaction_model.csv`. The gap between the true table and the learned,
//! smoothed counts is the same gap the paper had between its recordings and its people.

use foresight_core::model::TransitionCounts;
use rand::Rng;
use std::collections::BTreeMap;

/// How many transitions the learned default model is counted from (paper Sec. 5.1).
pub(crate) const TRAINING_TRANSITIONS: usize = 161;
/// The seed of the committed `config/interaction_model.csv`.
pub const TRAINING_SEED: u64 = 161;

/// The true behaviour of the simulated people (`config/behaviour.csv`, raw weights in the
/// `from,to,count` format), embedded. Only the evaluation reads it; the predictor never does.
pub(crate) const BEHAVIOUR_CSV: &str = include_str!("../../../config/behaviour.csv");

/// The embedded behaviour table, parsed.
pub fn default_behaviour() -> Behaviour {
    let counts = foresight_files::csv_tables::parse_counts(
        std::path::Path::new("<built-in config/behaviour.csv>"),
        BEHAVIOUR_CSV,
    )
    .expect("the embedded behaviour table is valid (tested)");
    Behaviour::new(&counts)
}

/// The true transition weights: `from → [(to, weight)]`, sorted by class name.
#[derive(Debug, Clone, PartialEq)]
pub struct Behaviour {
    rows: BTreeMap<String, Vec<(String, u64)>>,
}

impl Behaviour {
    /// Uses raw weights as relative probabilities; rows with total weight 0 are dropped.
    pub fn new(weights: &TransitionCounts) -> Self {
        let mut rows: BTreeMap<String, Vec<(String, u64)>> = BTreeMap::new();
        for (from, to, n) in weights.iter() {
            if n > 0 {
                rows.entry(from.to_string()).or_default().push((to.to_string(), n));
            }
        }
        Self { rows }
    }

    /// Classes a person can leave (those with a row).
    pub fn sources(&self) -> impl Iterator<Item = &str> {
        self.rows.keys().map(String::as_str)
    }

    /// The weighted successors of `from` (empty for a class without a row).
    pub fn successors(&self, from: &str) -> &[(String, u64)] {
        self.rows.get(from).map_or(&[], Vec::as_slice)
    }

    /// Draws the next class after `from` among the successors that `allowed` accepts,
    /// weights renormalised; `None` when none is allowed.
    pub fn sample_next<R: Rng>(&self, from: &str, allowed: impl Fn(&str) -> bool, rng: &mut R) -> Option<&str> {
        let choices: Vec<&(String, u64)> = self.successors(from).iter().filter(|(c, _)| allowed(c)).collect();
        let total: u64 = choices.iter().map(|(_, w)| w).sum();
        if total == 0 {
            return None;
        }
        let mut pick = rng.random_range(0..total);
        for (c, w) in choices {
            if pick < *w {
                return Some(c);
            }
            pick -= w;
        }
        unreachable!("pick < total")
    }

    /// Interaction sequences that hold exactly `transitions` consecutive pairs: random
    /// walks of 2 to 7 transitions from a uniformly chosen class, like short recorded
    /// episodes (make coffee, drink it at the desk, ...).
    pub fn sample_sequences<R: Rng>(&self, transitions: usize, rng: &mut R) -> Vec<Vec<String>> {
        let sources: Vec<&str> = self.sources().collect();
        let mut out = Vec::new();
        let mut left = transitions;
        while left > 0 && !sources.is_empty() {
            let len = rng.random_range(2..=7usize).min(left);
            let mut seq = vec![sources[rng.random_range(0..sources.len())].to_string()];
            while seq.len() <= len {
                match self.sample_next(seq.last().expect("non-empty"), |_| true, rng) {
                    Some(n) => seq.push(n.to_string()),
                    None => break,
                }
            }
            left -= seq.len() - 1;
            if seq.len() > 1 {
                out.push(seq);
            }
        }
        out
    }
}

/// The learned default model: `TRAINING_TRANSITIONS` transitions sampled with
/// [`TRAINING_SEED`] from the true behaviour, counted. `config/interaction_model.csv` is
/// this, formatted (a test checks it).
pub fn training_counts(behaviour: &Behaviour) -> TransitionCounts {
    training_counts_with_seed(behaviour, TRAINING_SEED)
}

/// `TRAINING_TRANSITIONS` transitions of `behaviour` sampled with `seed`: another sample
/// of the same size (`eval --site-seed`: how much the site-trained reference itself varies).
pub fn training_counts_with_seed(behaviour: &Behaviour, seed: u64) -> TransitionCounts {
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let seqs = behaviour.sample_sequences(TRAINING_TRANSITIONS, &mut rng);
    TransitionCounts::learn(seqs.iter().map(Vec::as_slice))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn table() -> Behaviour {
        let mut c = TransitionCounts::new();
        c.add("bed", "wardrobe", 3);
        c.add("bed", "toilet", 1);
        c.add("toilet", "bed", 1);
        c.add("wardrobe", "bed", 1);
        c.add("wardrobe", "toilet", 0);
        Behaviour::new(&c)
    }

    #[test]
    fn sequences_hold_exactly_the_asked_transitions() {
        let b = table();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let seqs = b.sample_sequences(161, &mut rng);
        assert_eq!(seqs.iter().map(|s| s.len() - 1).sum::<usize>(), 161);
        // Zero weights never happen.
        assert!(seqs.iter().all(|s| s.windows(2).all(|w| !(w[0] == "wardrobe" && w[1] == "toilet"))));
    }

    #[test]
    fn sampling_follows_the_weights_and_the_filter() {
        let b = table();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        let n = 4000;
        let wardrobe = (0..n).filter(|_| b.sample_next("bed", |_| true, &mut rng) == Some("wardrobe")).count();
        let share = wardrobe as f64 / n as f64;
        assert!((share - 0.75).abs() < 0.03, "{share}");
        assert_eq!(b.sample_next("bed", |c| c == "toilet", &mut rng), Some("toilet"));
        assert_eq!(b.sample_next("bed", |_| false, &mut rng), None);
        assert_eq!(b.sample_next("sofa", |_| true, &mut rng), None);
    }
}
