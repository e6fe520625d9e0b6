//! Prequential evaluation of online learning (`eval --learn`): the test walks of all
//! floors form one stream, taken round-robin over the floors (walk 0 of every floor, then
//! walk 1, ...), as the interactions of one organisation whose people follow one routine
//! reach a shared model. Each walk is predicted with the model that learned the
//! transitions of the walks before it in the stream (test, then train: no walk is
//! predicted by a model that saw it), and its own transition (start object class → goal
//! object class) is learned after it.
//!
//! The learned model is the Dirichlet posterior of each row of the interaction model: the
//! configured counts as pseudo-counts with weight `weight`, plus the stream's counts,
//! smoothed with α ([`LearnedModel`]'s formula). A walk's goal class is not drawn from the
//! whole row: only the classes with an object in another region the person can walk to
//! are offered (`crate::walk::offered_classes`; an office has no bed), which is the row
//! restricted to them and renormalised — the same as drawing from the whole row and
//! drawing again while the class is not offered. Counting the goal alone would learn the
//! restricted rows, pooled over floors that offer different classes; the posterior
//! instead counts the draws the person would have rejected as missing data, expected
//! under the current posterior (EM), so that it estimates the whole row, which is what
//! Eq. 1 needs (its normaliser η handles what a floor offers).

use foresight_core::habits::RegionHabits;
use foresight_core::model::{InteractionModel, LearnedModel, ModelError, TransitionCounts};
use foresight_core::prior_choice::DEFAULT_MARGIN_NATS;
use foresight_core::scenario::{PriorTables, Scenario};
use std::collections::{BTreeMap, BTreeSet};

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
    /// Concentration c of the building's own region habits ([`RegionHabits`]): each
    /// floor also counts its region transitions, and the regional prior is their
    /// hierarchical posterior with the class-level row worth c transitions. `None`: the
    /// class model alone.
    pub region_concentration: Option<f64>,
    /// Choose per floor (one building), prequentially, between the configured model and
    /// the learned posterior by how well their beliefs predicted the floor's finished walks
    /// ([`foresight_core::prior_choice`]), as the service does; `false`: always the learned
    /// posterior.
    pub choose: bool,
    /// The margin of that choice ([`foresight_core::prior_choice::DEFAULT_MARGIN_NATS`]).
    pub choice_margin_nats: f64,
}

/// The weight of the configured counts the benchmark's learning uses unless told
/// otherwise (docs/evaluation/habits.md, "Prequential evaluation").
pub const DEFAULT_WEIGHT: f64 = 0.25;
/// Default width of a learning-curve bin, transitions.
pub const DEFAULT_CURVE_BIN: usize = 50;

/// EM stops when no expected count moves by more than this, or after [`EM_MAX_ROUNDS`].
const EM_TOLERANCE: f64 = 1e-9;
const EM_MAX_ROUNDS: usize = 500;

/// One learned transition: the class the person left, the class they walked to, and the
/// classes that were on offer for that walk (`None`: unknown, taken as every class).
#[derive(Debug, Clone, PartialEq)]
pub struct Observed {
    pub from: String,
    pub to: String,
    pub offered: Option<BTreeSet<String>>,
}

impl Observed {
    pub fn new(from: &str, to: &str, offered: Option<BTreeSet<String>>) -> Self {
        Self { from: from.to_string(), to: to.to_string(), offered }
    }
}

impl LearnSettings {
    pub fn new(configured: TransitionCounts, weight: f64, alpha: f64) -> Result<Self, ModelError> {
        LearnedModel::new(configured.clone(), weight, alpha)?;
        Ok(Self {
            configured,
            weight,
            alpha,
            curve_bin: DEFAULT_CURVE_BIN,
            region_concentration: None,
            choose: true,
            choice_margin_nats: DEFAULT_MARGIN_NATS,
        })
    }

    /// The expected counts of the whole rows after `observed`, over the classes of the
    /// configured counts, of `observed` and `extra_classes`: each transition counts once
    /// for its goal, and each walk whose offer left out classes adds, per class x left
    /// out, the expected number of draws of x before an offered class came up,
    /// θ(x) / θ(offered), under the posterior those counts give (iterated to the fixed
    /// point). A walk that offered every class counts exactly once.
    pub(crate) fn expected_counts<'a>(
        &self,
        observed: &[Observed],
        extra_classes: impl IntoIterator<Item = &'a str>,
    ) -> BTreeMap<(String, String), f64> {
        let mut vocabulary = self.configured.classes();
        for o in observed {
            vocabulary.insert(o.from.clone());
            vocabulary.insert(o.to.clone());
            vocabulary.extend(o.offered.iter().flatten().cloned());
        }
        vocabulary.extend(extra_classes.into_iter().map(str::to_string));
        let mut direct: BTreeMap<(String, String), f64> = BTreeMap::new();
        for o in observed {
            *direct.entry((o.from.clone(), o.to.clone())).or_default() += 1.0;
        }
        // Walks with classes left out, per row, as the offered set's flags over the vocabulary.
        let classes: Vec<&String> = vocabulary.iter().collect();
        let mut restricted: BTreeMap<&str, Vec<Vec<bool>>> = BTreeMap::new();
        for o in observed {
            if let Some(offered) = &o.offered {
                let flags: Vec<bool> = classes.iter().map(|c| offered.contains(*c) || **c == o.to).collect();
                if flags.iter().any(|f| !f) {
                    restricted.entry(o.from.as_str()).or_default().push(flags);
                }
            }
        }
        let mut counts = direct.clone();
        for (from, walks) in restricted {
            let base: Vec<f64> = classes
                .iter()
                .map(|to| {
                    self.weight * self.configured.get(from, to) as f64
                        + self.alpha
                        + direct.get(&(from.to_string(), to.to_string())).copied().unwrap_or(0.0)
                })
                .collect();
            let mut missing = vec![0.0; classes.len()];
            for _ in 0..EM_MAX_ROUNDS {
                let row: Vec<f64> = base.iter().zip(&missing).map(|(b, m)| b + m).collect();
                let mut next = vec![0.0; classes.len()];
                for flags in &walks {
                    let offered: f64 = row.iter().zip(flags).filter(|(_, &f)| f).map(|(r, _)| r).sum();
                    for (i, (&r, &f)) in row.iter().zip(flags).enumerate() {
                        if !f && offered > 0.0 {
                            next[i] += r / offered;
                        }
                    }
                }
                let moved = next.iter().zip(&missing).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
                missing = next;
                if moved < EM_TOLERANCE {
                    break;
                }
            }
            for (to, m) in classes.iter().zip(missing) {
                if m > 0.0 {
                    *counts.entry((from.to_string(), to.to_string())).or_default() += m;
                }
            }
        }
        counts
    }

    /// The posterior after `observed`, as a model over its classes and `extra_classes`
    /// (the scenario's): I(a | b) = (w·n₀(b→a) + m(b→a) + α) / Σ_x (w·n₀(b→x) + m(b→x) + α)
    /// with m the `Self::expected_counts`. With every class offered, m is the plain
    /// count and this is [`LearnedModel::model`].
    pub fn posterior<'a>(
        &self,
        observed: &[Observed],
        extra_classes: impl IntoIterator<Item = &'a str> + Clone,
    ) -> InteractionModel {
        let m = self.expected_counts(observed, extra_classes.clone());
        let mut known = self.configured.classes();
        for (f, t) in m.keys() {
            known.insert(f.clone());
            known.insert(t.clone());
        }
        let count = |f: &str, t: &str| {
            self.weight * self.configured.get(f, t) as f64
                + m.get(&(f.to_string(), t.to_string())).copied().unwrap_or(0.0)
        };
        InteractionModel::from_pseudo_counts(known, count, self.alpha, extra_classes).expect("alpha checked in new")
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
    /// The posterior of `settings` after `observed` over the scenario's classes, and its
    /// regional priors (no distance field is touched), with the floor's own region
    /// `habits` on top when the settings learn them.
    pub fn new(scenario: &Scenario, settings: &LearnSettings, observed: &[Observed], habits: &RegionHabits) -> Self {
        let model = settings.posterior(observed, scenario.objects.iter().map(|o| o.class.as_str()));
        let mut knowledge = Self::of_model(scenario, model);
        if let Some(c) = settings.region_concentration {
            knowledge.priors = knowledge.priors.with_habits(habits, c, scenario.settings.prior);
        }
        knowledge
    }

    pub(crate) fn of_model(scenario: &Scenario, model: InteractionModel) -> Self {
        let priors = scenario.priors_for(&model);
        Self { model, priors }
    }
}

/// The interaction model a site learns from its own walks (`train_trajectories.csv`): the
/// Dirichlet posterior with the configured counts, weighted by `weight`, as the prior and
/// each walk's start and goal classes as one observed transition (walks with no start
/// object teach nothing), over the scenario's classes. What was on offer is the whole
/// site for a recorded walk, so every class counts as offered.
pub fn site_model(
    scenario: &Scenario,
    configured: TransitionCounts,
    weight: f64,
    alpha: f64,
    walks: &[foresight_core::trajectory::Trajectory],
) -> Result<InteractionModel, ModelError> {
    let settings = LearnSettings::new(configured, weight, alpha)?;
    let class = |o: usize| scenario.objects[o].class.as_str();
    let observed: Vec<Observed> =
        walks.iter().filter_map(|t| Some(Observed::new(class(t.start_object?), class(t.goal_object), None))).collect();
    Ok(settings.posterior(&observed, scenario.objects.iter().map(|o| o.class.as_str())))
}

/// The stream position of every walk, `[floor][walk]`: round-robin over the floors in
/// their order, a floor that has run out of walks skipped.
pub(crate) fn stream_positions(lengths: &[usize]) -> Vec<Vec<usize>> {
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

/// The learnable transitions of the whole stream in stream order, and per floor and walk
/// how many of them come before it. `transitions[floor][walk]` is the walk's transition,
/// `None` if it has no start object (nothing to learn from it).
pub(crate) fn stream_before(transitions: &[Vec<Option<Observed>>]) -> (Vec<Observed>, Vec<Vec<usize>>) {
    let lengths: Vec<usize> = transitions.iter().map(Vec::len).collect();
    let positions = stream_positions(&lengths);
    let mut order: Vec<(usize, usize, usize)> = Vec::new();
    for (f, ps) in positions.iter().enumerate() {
        for (k, &g) in ps.iter().enumerate() {
            order.push((g, f, k));
        }
    }
    order.sort_unstable();
    let mut before: Vec<Vec<usize>> = lengths.iter().map(|&n| vec![0; n]).collect();
    let mut stream = Vec::new();
    for (_, f, k) in order {
        before[f][k] = stream.len();
        if let Some(t) = &transitions[f][k] {
            stream.push(t.clone());
        }
    }
    (stream, before)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The corridor's model counts every pair once; two walks bed → toilet and one with no
    /// start at weight 0.5, α = 1: the bed row is (0.5·1 + 1) per class plus 2 for the
    /// toilet, so toilet (0.5 + 2 + 1) / (4 · 1.5 + 2) = 3.5 / 8.
    #[test]
    fn a_site_model_counts_its_walks_on_the_configured_prior() {
        use foresight_core::trajectory::Trajectory;
        let floor = crate::testutil::corridor(&[("bed", 1.0), ("cup", 12.0), ("bottle", 18.0), ("toilet", 29.0)]);
        let s = &floor.scenario;
        let mut configured = TransitionCounts::new();
        for a in ["bed", "cup", "bottle", "toilet"] {
            for b in ["bed", "cup", "bottle", "toilet"] {
                configured.add(a, b, 1);
            }
        }
        let walk = |start| Trajectory { id: "w".into(), start_object: start, goal_object: 3, poses: Vec::new() };
        let m = site_model(s, configured, 0.5, 1.0, &[walk(Some(0)), walk(Some(0)), walk(None)]).unwrap();
        assert!((m.transition("bed", "toilet") - 3.5 / 8.0).abs() < 1e-12);
        assert!((m.transition("bed", "cup") - 1.5 / 8.0).abs() < 1e-12);
        assert!((m.transition("cup", "toilet") - 0.25).abs() < 1e-12, "rows without walks keep the prior");
    }

    #[test]
    fn the_stream_goes_round_robin_over_the_floors() {
        assert_eq!(stream_positions(&[3, 1, 2]), vec![vec![0, 3, 5], vec![1], vec![2, 4]]);
        assert_eq!(stream_positions(&[]), Vec::<Vec<usize>>::new());
    }

    #[test]
    fn each_walk_sees_exactly_the_transitions_before_it() {
        let t = |a: &str, b: &str| Some(Observed::new(a, b, None));
        // Stream order: f0w0 (bed→cup), f1w0 (cup→bed), f0w1 (none), f1w1 (bed→cup), f0w2.
        let walks = vec![vec![t("bed", "cup"), None, t("cup", "toilet")], vec![t("cup", "bed"), t("bed", "cup")]];
        let (stream, before) = stream_before(&walks);
        let pairs: Vec<(&str, &str)> = stream.iter().map(|o| (o.from.as_str(), o.to.as_str())).collect();
        assert_eq!(pairs, [("bed", "cup"), ("cup", "bed"), ("bed", "cup"), ("cup", "toilet")]);
        assert_eq!(before[0][0], 0, "the first walk is predicted by the configured model");
        assert_eq!(before[1][0], 1);
        assert_eq!(before[0][1], 2);
        assert_eq!(before[1][1], 2, "a walk without a start object teaches nothing");
        assert_eq!(before[0][2], 3, "never its own transition");
    }

    fn offer(classes: &[&str]) -> Option<BTreeSet<String>> {
        Some(classes.iter().map(|c| c.to_string()).collect())
    }

    #[test]
    fn walks_that_offered_every_class_are_the_plain_dirichlet_posterior() {
        let mut configured = TransitionCounts::new();
        configured.add("cup", "table", 3);
        configured.add("bed", "cup", 1);
        let settings = LearnSettings::new(configured.clone(), 0.5, 1.0).unwrap();
        let all = offer(&["bed", "cup", "table"]);
        let observed = [Observed::new("cup", "bed", all.clone()), Observed::new("cup", "bed", None)];
        let m = settings.posterior(&observed, []);
        let mut reference = LearnedModel::new(configured, 0.5, 1.0).unwrap();
        reference.observe("cup", "bed", 2);
        let r = reference.model([]);
        for a in ["bed", "cup", "table"] {
            for b in ["bed", "cup", "table"] {
                assert!((m.transition(a, b) - r.transition(a, b)).abs() < 1e-15, "{a} → {b}");
            }
        }
    }

    #[test]
    fn classes_left_out_of_the_offer_count_as_expected_rejected_draws_by_hand() {
        // w = 0, α = 1, classes {a, b, c, y}; row y: y→a with only {a, b} offered, y→c
        // with {a, b, c}. Row y before the missing draws: (a, b, c, y) = (2, 1, 2, 1).
        // Missing draws m, under θ ∝ (2, 1, 2 + m_c, 1 + m_y):
        //   m_c = θc / (θa + θb) = (2 + m_c) / 3                      → m_c = 1;
        //   m_y = θy / (θa + θb) + θy / (θa + θb + θc) = (1 + m_y)/3 + (1 + m_y)/6 → m_y = 1.
        // Row y = (2, 1, 3, 2) / 8.
        let settings = LearnSettings::new(TransitionCounts::new(), 0.0, 1.0).unwrap();
        let observed = [Observed::new("y", "a", offer(&["a", "b"])), Observed::new("y", "c", offer(&["a", "b", "c"]))];
        let m = settings.posterior(&observed, ["a", "b", "c"]);
        let close = |x: f64, v: f64| (x - v).abs() < 1e-9;
        assert!(close(m.transition("y", "a"), 2.0 / 8.0), "{}", m.transition("y", "a"));
        assert!(close(m.transition("y", "b"), 1.0 / 8.0));
        assert!(close(m.transition("y", "c"), 3.0 / 8.0));
        assert!(close(m.transition("y", "y"), 2.0 / 8.0));
        // The other rows saw nothing: uniform.
        assert!(close(m.transition("a", "b"), 0.25));
    }

    #[test]
    fn the_posterior_recovers_the_whole_row_from_restricted_walks() {
        // True row bed → (cup 1, sofa 1, toilet 2). Half the walks are on floors without a
        // toilet: their goal is drawn from (cup, sofa) only. Counting goals gives toilet
        // 0.5 · 0.5 = 0.25, the row says 0.5; the posterior must find 0.5.
        use crate::behaviour::Behaviour;
        use rand::SeedableRng;
        let mut c = TransitionCounts::new();
        c.add("bed", "cup", 1);
        c.add("bed", "sofa", 1);
        c.add("bed", "toilet", 2);
        let table = Behaviour::new(&c);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let n = 4000;
        let observed: Vec<Observed> = (0..n)
            .map(|i| {
                let offered: &[&str] = if i % 2 == 0 { &["cup", "sofa"] } else { &["cup", "sofa", "toilet"] };
                let to = table.sample_next("bed", |x| offered.contains(&x), &mut rng).unwrap();
                Observed::new("bed", to, offer(offered))
            })
            .collect();
        let settings = LearnSettings::new(TransitionCounts::new(), 0.0, 1.0).unwrap();
        let m = settings.posterior(&observed, ["bed", "cup", "sofa", "toilet"]);
        // Binomial sd of the toilet share over the 2000 walks that offered it: ~0.011; the
        // α mass on bed (1/(n+4) of the row) is negligible.
        let toilet = m.transition("bed", "toilet");
        assert!((toilet - 0.5).abs() < 0.04, "{toilet}");
        assert!((m.transition("bed", "cup") - 0.25).abs() < 0.03);
        let counted = observed.iter().filter(|o| o.to == "toilet").count() as f64 / n as f64;
        assert!((counted - 0.25).abs() < 0.03, "plain counting is biased: {counted}");
    }
}

#[cfg(test)]
mod runner_tests {
    use super::*;
    use crate::behaviour::Behaviour;
    use crate::methods::{learned_methods, standard_methods, Method};
    use crate::runner::{run, run_learning, Behaviours, BenchConfig, FloorSource};
    use crate::NoProgress;
    use foresight_core::filter::FilterParams;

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
                FloorSource { name: format!("c{i}"), scenario: floor.scenario, trajectories: None, training: None }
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
        let mut methods = standard_methods(FilterParams::default());
        methods.truncate(2); // regions-observed, regions-unobserved
        let base = run(sources(), &b, &methods, &config(), &NoProgress);
        let learned: Vec<Box<dyn Method>> = learned_methods(FilterParams::default()).into_iter().take(2).collect();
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
