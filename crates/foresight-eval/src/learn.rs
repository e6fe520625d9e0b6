//! Prequential evaluation of online learning (`eval --learn`): the test walks of all
//! floors form one stream, taken round-robin over the floors (walk 0 of every floor, then
//! walk 1, ...), as the interactions of one organisation whose people follow one routine
//! reach a shared model. Each walk is predicted with the model that learned the
//! transitions of the walks before it in the stream (test, then train: no walk is
//! predicted by a model that saw it), and its own transition (start object class → goal
//! object class) is learned after it.
//!
//! The learned model is the Dirichlet posterior of [`LearnedModel`]: the configured counts
//! as pseudo-counts with weight `weight`, plus the stream's counts, smoothed with α.

use foresight_core::model::{InteractionModel, LearnedModel, ModelError, TransitionCounts};
use foresight_core::scenario::{PriorTables, Scenario};

/// How the learned methods learn.
#[derive(Debug, Clone, PartialEq)]
pub struct LearnSettings {
    /// The configured model's counts (the pseudo-counts of the posterior).
    pub configured: TransitionCounts,
    /// Their weight w in the posterior.
    pub weight: f64,
    /// Add-α smoothing, as for the configured model.
    pub alpha: f64,
    /// Width of the learning curve's bins, in transitions learned.
    pub curve_bin: usize,
}

/// The weight of the configured counts the benchmark's learning uses unless told
/// otherwise (EVALUATION.md, "Learning each building's habits").
pub const DEFAULT_WEIGHT: f64 = 0.25;
/// Default width of a learning-curve bin, transitions.
pub const DEFAULT_CURVE_BIN: usize = 50;

impl LearnSettings {
    pub fn new(configured: TransitionCounts, weight: f64, alpha: f64) -> Result<Self, ModelError> {
        LearnedModel::new(configured.clone(), weight, alpha)?;
        Ok(Self { configured, weight, alpha, curve_bin: DEFAULT_CURVE_BIN })
    }

    /// The posterior after `observed`.
    pub fn posterior(&self, observed: &TransitionCounts) -> LearnedModel {
        let mut m = LearnedModel::new(self.configured.clone(), self.weight, self.alpha).expect("checked in new");
        m.set_observed(observed.clone());
        m
    }
}

/// What a learned predictor knows when it predicts one walk: the model and its priors on
/// the floor's regions.
#[derive(Debug, Clone)]
pub struct Knowledge {
    pub model: InteractionModel,
    pub priors: PriorTables,
}

impl Knowledge {
    /// The model of `learned` over the scenario's classes, and its regional priors (no
    /// distance field is touched).
    pub fn new(scenario: &Scenario, learned: &LearnedModel) -> Self {
        let model = learned.model(scenario.objects.iter().map(|o| o.class.as_str()));
        Self::of_model(scenario, model)
    }

    pub fn of_model(scenario: &Scenario, model: InteractionModel) -> Self {
        let priors = scenario.priors_for(&model);
        Self { model, priors }
    }
}

/// The stream position of every walk, `[floor][walk]`: round-robin over the floors in
/// their order, a floor that has run out of walks skipped.
pub fn stream_positions(lengths: &[usize]) -> Vec<Vec<usize>> {
    let mut out: Vec<Vec<usize>> = lengths.iter().map(|&n| Vec::with_capacity(n)).collect();
    let mut next = 0;
    for k in 0..lengths.iter().copied().max().unwrap_or(0) {
        for (f, &n) in lengths.iter().enumerate() {
            if k < n {
                out[f].push(next);
                next += 1;
            }
        }
    }
    out
}

/// Per floor and walk, the counts of the transitions before it in the stream.
/// `transitions[floor][walk]` is the walk's (from class, to class), `None` if it has no
/// start object (nothing to learn from it).
pub fn counts_before(transitions: &[Vec<Option<(String, String)>>]) -> Vec<Vec<TransitionCounts>> {
    let lengths: Vec<usize> = transitions.iter().map(Vec::len).collect();
    let positions = stream_positions(&lengths);
    let mut order: Vec<(usize, usize, usize)> = Vec::new();
    for (f, ps) in positions.iter().enumerate() {
        for (k, &g) in ps.iter().enumerate() {
            order.push((g, f, k));
        }
    }
    order.sort_unstable();
    let mut out: Vec<Vec<TransitionCounts>> = lengths.iter().map(|&n| vec![TransitionCounts::new(); n]).collect();
    let mut seen = TransitionCounts::new();
    for (_, f, k) in order {
        out[f][k] = seen.clone();
        if let Some((a, b)) = &transitions[f][k] {
            seen.add(a, b, 1);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_stream_goes_round_robin_over_the_floors() {
        assert_eq!(stream_positions(&[3, 1, 2]), vec![vec![0, 3, 5], vec![1], vec![2, 4]]);
        assert_eq!(stream_positions(&[]), Vec::<Vec<usize>>::new());
    }

    #[test]
    fn each_walk_sees_exactly_the_transitions_before_it() {
        let t = |a: &str, b: &str| Some((a.to_string(), b.to_string()));
        // Stream order: f0w0 (bed→cup), f1w0 (cup→bed), f0w1 (none), f1w1 (bed→cup), f0w2.
        let walks = vec![vec![t("bed", "cup"), None, t("cup", "toilet")], vec![t("cup", "bed"), t("bed", "cup")]];
        let before = counts_before(&walks);
        assert_eq!(before[0][0].total(), 0, "the first walk is predicted by the configured model");
        assert_eq!((before[1][0].total(), before[1][0].get("bed", "cup")), (1, 1));
        assert_eq!((before[0][1].total(), before[0][1].get("cup", "bed")), (2, 1));
        assert_eq!(before[1][1].total(), 2, "a walk without a start object teaches nothing");
        assert_eq!((before[0][2].total(), before[0][2].get("bed", "cup")), (3, 2));
        assert_eq!(before[0][2].get("cup", "toilet"), 0, "never its own transition");
    }
}

#[cfg(test)]
mod runner_tests {
    use super::*;
    use crate::behaviour::Behaviour;
    use crate::methods::{learned_methods, standard_methods, Method};
    use crate::runner::{run, run_learning, Behaviours, BenchConfig, FloorSource};
    use crate::NoProgress;

    fn sources() -> Vec<FloorSource> {
        let layouts: [&[(&str, f64)]; 2] = [
            &[("bed", 1.0), ("cup", 9.0), ("toilet", 16.0), ("bottle", 26.0)],
            &[("toilet", 2.0), ("bed", 10.0), ("bottle", 19.0), ("cup", 28.0)],
        ];
        layouts
            .iter()
            .enumerate()
            .map(|(i, l)| {
                let floor = crate::testutil::corridor(l);
                FloorSource { name: format!("c{i}"), scenario: floor.scenario, trajectories: None }
            })
            .collect()
    }

    fn behaviour(heavy: &str) -> Behaviour {
        let mut c = TransitionCounts::new();
        for a in ["bed", "cup", "toilet", "bottle"] {
            for b in ["bed", "cup", "toilet", "bottle"] {
                if a != b {
                    c.add(a, b, if b == heavy { 12 } else { 1 });
                }
            }
        }
        Behaviour::new(&c)
    }

    fn config() -> BenchConfig {
        BenchConfig {
            test_per_floor: 12,
            training_per_floor: 4,
            noise_levels: vec![0.0, 0.5],
            threads: 2,
            ..BenchConfig::full()
        }
    }

    #[test]
    fn learning_changes_only_the_learned_methods_and_starts_from_the_configured_model() {
        let b = behaviour("toilet");
        let mut methods = standard_methods();
        methods.truncate(2); // regions-observed, regions-unobserved
        let base = run(sources(), &b, &methods, &config(), &NoProgress);
        let learned: Vec<Box<dyn Method>> = learned_methods().into_iter().take(2).collect();
        methods.extend(learned);
        // The corridors' configured model: every pair of their (unique) classes once, α = 1.
        let mut configured = TransitionCounts::new();
        for a in ["bed", "cup", "toilet", "bottle"] {
            for c in ["bed", "cup", "toilet", "bottle"] {
                configured.add(a, c, 1);
            }
        }
        let settings = LearnSettings::new(configured, 1.0, 1.0).unwrap();
        let behaviours = Behaviours { test: &b, training: &b };
        let with = run_learning(sources(), behaviours, &methods, &config(), Some(&settings), &NoProgress);
        for (f, g) in base.iter().zip(&with) {
            assert_eq!(f.clean[..], g.clean[..2], "the methods that do not learn are untouched");
            assert_eq!(
                f.noise.iter().map(|n| n[..].to_vec()).collect::<Vec<_>>(),
                g.noise.iter().map(|n| n[..2].to_vec()).collect::<Vec<_>>()
            );
            assert_eq!(g.stream.len(), g.test.len());
        }
        // Stream position 0 (floor 0's first walk) is predicted by the configured model:
        // its learned scores equal its base scores. Later walks learn the heavy toilet row.
        let first = with[0].stream.iter().position(|&g| g == 0).unwrap();
        assert_eq!(with[0].walk_clean[2][first], with[0].walk_clean[0][first]);
        assert_eq!(with[0].walk_clean[3][first], with[0].walk_clean[1][first]);
        let acc = |m: usize| {
            let mut s = crate::metrics::Score::default();
            with.iter().for_each(|f| s.merge(&f.clean[m]));
            s.summary().accuracy
        };
        assert!(acc(3) > acc(1), "learning the toilet habit helps without the last region: {} vs {}", acc(3), acc(1));
        let report = crate::Report {
            methods: methods.iter().map(|m| m.name().into()).collect(),
            noise_levels: vec![0.0, 0.5],
            floors: with,
        };
        let curve = report.learning_curve(2, 10);
        assert_eq!(curve.iter().map(|p| p.walks).sum::<usize>(), report.test_trajectories());
        assert_eq!(curve[0].transitions, 0);
        assert_eq!(curve[1].transitions, 10);
        assert!(report.to_json()["learning_curve"]["regions-observed-learned"].is_array());
    }
}
