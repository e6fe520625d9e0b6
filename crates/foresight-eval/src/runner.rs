//! The benchmark runner: per floor, sample the data, prepare every method, score it on
//! clean, noisy and human-like observations, and run the robot-arrival experiment. Floors
//! are independent and run on all cores; every random draw comes from a stream seeded by
//! (seed, floor, purpose), so results do not depend on the thread count.

use super::behaviour::Behaviour;
use super::floor::Floor;
use super::lead::{simulate, Arrival, LeadSettings};
use super::learn::{stream_before, stream_positions, Knowledge, LearnSettings, Observed};
use super::methods::{FloorPredictor, Method};
use super::metrics::{convergence, top_k, Convergence, Score};
use super::noise::with_false_observations;
use super::walk::{human_trajectory, offered_classes, sample_transitions, shortest_trajectory, GoalChoice, HumanLike};
use crate::GoalKind;
use foresight_core::geometry::Pose;
use foresight_core::habits::RegionHabits;
use foresight_core::prior_choice::{PriorChoice, WalkScore};
use foresight_core::scenario::Scenario;
use foresight_core::trajectory::Trajectory;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::collections::{BTreeSet, HashSet};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// One environment to evaluate on, with its own test trajectories when it has them.
pub struct FloorSource {
    pub name: String,
    pub scenario: Scenario,
    /// `trajectories.csv` of an external scenario; `None`: sample from the behaviour.
    pub trajectories: Option<Vec<Trajectory>>,
    /// The site's own training walks (`train_trajectories.csv`), disjoint from the test:
    /// what every method that trains trains on. `None`: walks sampled from the behaviour.
    pub training: Option<Vec<Trajectory>>,
}

/// The knobs of a benchmark run.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchConfig {
    pub seed: u64,
    /// Test trajectories sampled per floor (the paper: 300 over 10 floors).
    pub test_per_floor: usize,
    /// Training trajectories per floor for the trajectory baseline (the paper: 30).
    pub training_per_floor: usize,
    /// False-observation probabilities of the Fig. 8 sweep.
    pub noise_levels: Vec<f64>,
    pub human: HumanLike,
    pub lead: LeadSettings,
    /// Which object of the sampled goal class the walks go to.
    pub goal_choice: GoalChoice,
    /// Worker threads (floors run in parallel).
    pub threads: usize,
}

impl BenchConfig {
    /// The paper's setting: 30 test and 30 training trajectories per floor, p = 0 … 1.
    pub fn full() -> Self {
        Self {
            seed: 1,
            test_per_floor: 30,
            training_per_floor: 30,
            noise_levels: (0..=10).map(|i| i as f64 / 10.0).collect(),
            human: HumanLike::default(),
            lead: LeadSettings::default(),
            goal_choice: GoalChoice::default(),
            threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
        }
    }

    /// For CI: fewer trajectories and noise levels (use with fewer floors).
    pub fn quick() -> Self {
        Self { test_per_floor: 12, training_per_floor: 20, noise_levels: vec![0.0, 0.5], ..Self::full() }
    }
}

/// Progress of a run, in test trajectories finished (the CLI draws a bar from it).
pub trait Progress: Sync {
    fn set_total(&self, _trajectories: u64) {}
    fn advance(&self, _trajectories: u64) {}
}

/// Reports nothing.
pub struct NoProgress;
impl Progress for NoProgress {}

/// Fig. 9's example: the belief of `regions-observed` along one trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct Example {
    pub floor: String,
    pub trajectory: String,
    pub truth: usize,
    /// Region labels (their classes), indexed by region id.
    pub labels: Vec<String>,
    /// Fraction of the trajectory at each prediction.
    pub at: Vec<f64>,
    /// Probabilities per prediction, indexed by region id.
    pub probabilities: Vec<Vec<f64>>,
}

/// Everything measured on one floor.
#[derive(Debug, Clone)]
pub struct FloorResult {
    pub name: String,
    pub objects: usize,
    pub regions: usize,
    pub test: Vec<Trajectory>,
    /// Per method, on the test trajectories with perfect observations.
    pub clean: Vec<Score>,
    /// Per method, on the human-like trajectories.
    pub human: Vec<Score>,
    pub human_trajectories: usize,
    /// `[noise level][method]`.
    pub noise: Vec<Vec<Score>>,
    /// `[method][trajectory]`, perfect observations.
    pub convergence: Vec<Vec<Convergence>>,
    /// The paper's known weakness (Sec. 6): per method, the clean scores on trajectories
    /// that pass another region on the way (`[0]`) and on the others (`[1]`).
    pub same_path: Vec<[Score; 2]>,
    /// Test trajectories that pass another region on the way.
    pub same_path_trajectories: usize,
    /// `[method][trajectory]`: the robot experiment, for the methods that predict regions.
    pub arrivals: Vec<Vec<Arrival>>,
    pub example: Option<Example>,
    /// `[method][trajectory]`: the clean score of each test trajectory.
    pub walk_clean: Vec<Vec<Score>>,
    /// `[method][third]`: the clean scores of the predictions made in the first, middle and
    /// last third of each walk's duration (early is where a robot needs the prediction).
    pub thirds: Vec<[Score; 3]>,
    /// Per test trajectory, its position in the learning stream (the transitions learned
    /// before it, [`crate::learn`]); empty without learning.
    pub stream: Vec<usize>,
}

/// How close (geodesic, metres) the walk must come to another region's goal cell for that
/// region to count as "on the same path".
pub(crate) const SAME_PATH_M: f64 = 1.0;

/// Whether the walk passes within [`SAME_PATH_M`] of another region (not its start's, not
/// its goal's) before it arrives: two candidate goals on one path (the paper's Sec. 6).
fn passes_another_region(floor: &Floor, t: &Trajectory) -> bool {
    let s = &floor.scenario;
    let goal = s.region_of_object_index(t.goal_object);
    let start = t.start_object.map(|o| s.region_of_object_index(o));
    let cells: Vec<_> = t.poses.iter().filter_map(|p| s.grid.cell_at(p.pose.position())).collect();
    s.regions.iter().filter(|r| r.id != goal && Some(r.id) != start).any(|r| {
        s.field(r.id)
            .is_some_and(|f| cells.iter().any(|&c| f.distance(s.free_index(), c).is_some_and(|d| d <= SAME_PATH_M)))
    })
}

/// Observation times of one trajectory and the predictions made at them.
type TimedPredictions = (Vec<f64>, Vec<Vec<f64>>);

/// Mixes seed, floor and purpose into one stream seed (SplitMix64 finaliser): the random
/// stream of one item (a walk, a noise draw) of one floor, independent of every other.
pub fn stream(seed: u64, floor: usize, purpose: u64, item: u64) -> ChaCha8Rng {
    let mut z = seed
        ^ (floor as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ purpose.wrapping_mul(0xBF58_476D_1CE4_E5B9)
        ^ item.wrapping_mul(0x94D0_49BB_1331_11EB);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    ChaCha8Rng::seed_from_u64(z ^ (z >> 31))
}

/// The purpose of a stream ([`stream`]): the test walks.
pub const TEST: u64 = 1;
/// The purpose of a stream: the trajectory baseline's training walks.
pub(crate) const TRAINING: u64 = 2;
const HUMAN: u64 = 3;
const NOISE: u64 = 4;
const ROBOT: u64 = 5;

/// Runs the whole benchmark. Results come back in the order of `sources`.
pub fn run(
    sources: Vec<FloorSource>,
    behaviour: &Behaviour,
    methods: &[Box<dyn Method>],
    config: &BenchConfig,
    progress: &dyn Progress,
) -> Vec<FloorResult> {
    run_learning(sources, Behaviours { test: behaviour, training: behaviour }, methods, config, None, progress)
}

/// Which behaviour generates what.
#[derive(Debug, Clone, Copy)]
pub struct Behaviours<'a> {
    /// The test transitions (and the walks along them).
    pub test: &'a Behaviour,
    /// The training walks of the trajectory baseline.
    pub training: &'a Behaviour,
}

/// [`run`] with separate test and training behaviours and, with `learning`, the
/// prequential stream of [`crate::learn`]: the methods that learn ([`Method::learns`])
/// predict each test walk with the model learned from the walks before it.
pub fn run_learning(
    sources: Vec<FloorSource>,
    behaviours: Behaviours<'_>,
    methods: &[Box<dyn Method>],
    config: &BenchConfig,
    learning: Option<&LearnSettings>,
    progress: &dyn Progress,
) -> Vec<FloorResult> {
    let (sources, learned) = match learning {
        Some(settings) => {
            let (sources, transitions) = stream_transitions(sources, behaviours.test, config);
            let positions = stream_positions(&transitions.iter().map(Vec::len).collect::<Vec<_>>());
            let (observed, before) = stream_before(&transitions);
            let observed = std::sync::Arc::new(observed);
            let learned =
                before.into_iter().zip(positions).map(|(b, p)| Some((settings, observed.clone(), b, p))).collect();
            (sources, learned)
        }
        None => {
            let n = sources.len();
            (sources, vec![None; n])
        }
    };
    let total: usize = sources.iter().map(|s| s.trajectories.as_ref().map_or(config.test_per_floor, Vec::len)).sum();
    progress.set_total(total as u64);
    let n = sources.len();
    let queue: Mutex<Vec<Queued<'_>>> = Mutex::new(sources.into_iter().zip(learned).map(Some).collect());
    let results: Mutex<Vec<Option<FloorResult>>> = Mutex::new(vec![None; n]);
    let next = AtomicUsize::new(0);
    std::thread::scope(|s| {
        for _ in 0..config.threads.clamp(1, n.max(1)) {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                if i >= n {
                    break;
                }
                let (source, learned) = queue.lock().expect("no panics while held")[i].take().expect("taken once");
                let r = run_floor(i, source, behaviours, methods, config, learned, progress);
                results.lock().expect("no panics while held")[i] = Some(r);
            });
        }
    });
    results.into_inner().expect("threads joined").into_iter().map(|r| r.expect("every floor ran")).collect()
}

/// What one floor learns from: its settings, the stream's transitions, per test walk how
/// many of them come before it, and its stream position.
type Learning<'a> = (&'a LearnSettings, std::sync::Arc<Vec<Observed>>, Vec<usize>, Vec<usize>);

/// A floor waiting for a worker, with what it learns from.
type Queued<'a> = Option<(FloorSource, Option<Learning<'a>>)>;

/// The test walks of a floor without its own trajectories: transitions drawn from the
/// behaviour, walked along the shortest paths.
fn sample_test(floor: &Floor, index: usize, behaviour: &Behaviour, config: &BenchConfig) -> Vec<Trajectory> {
    let pairs = sample_transitions(
        floor,
        behaviour,
        config.goal_choice,
        config.test_per_floor,
        &HashSet::new(),
        &mut stream(config.seed, index, TEST, 0),
    );
    pairs
        .iter()
        .enumerate()
        .filter_map(|(k, &(a, b))| shortest_trajectory(floor, format!("{}_{k}", floor.name), a, b))
        .collect()
}

/// The class transition of every test walk of every floor, with the classes its walk
/// could go to (the floors
/// built and their walks drawn exactly as [`run_floor`] does, on all cores); the sources
/// come back unchanged.
#[allow(clippy::type_complexity)]
fn stream_transitions(
    sources: Vec<FloorSource>,
    behaviour: &Behaviour,
    config: &BenchConfig,
) -> (Vec<FloorSource>, Vec<Vec<Option<Observed>>>) {
    let n = sources.len();
    let queue: Mutex<Vec<Option<FloorSource>>> = Mutex::new(sources.into_iter().map(Some).collect());
    let results: Mutex<Vec<Option<(FloorSource, Vec<Option<Observed>>)>>> = Mutex::new((0..n).map(|_| None).collect());
    let next = AtomicUsize::new(0);
    std::thread::scope(|s| {
        for _ in 0..config.threads.clamp(1, n.max(1)) {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                if i >= n {
                    break;
                }
                let source = queue.lock().expect("no panics while held")[i].take().expect("taken once");
                let class = |s: &Scenario, t: &Trajectory, offered: Option<BTreeSet<String>>| {
                    Some(Observed::new(&s.objects[t.start_object?].class, &s.objects[t.goal_object].class, offered))
                };
                let FloorSource { name, scenario, trajectories, training } = source;
                let done = match trajectories {
                    // Recorded walks: what was on offer is not known.
                    Some(t) => {
                        let transitions = t.iter().map(|t| class(&scenario, t, None)).collect();
                        (FloorSource { name, scenario, trajectories: Some(t), training }, transitions)
                    }
                    None => {
                        let floor = Floor::new(name, scenario);
                        let transitions = sample_test(&floor, i, behaviour, config)
                            .iter()
                            .map(|t| class(&floor.scenario, t, t.start_object.map(|a| offered_classes(&floor, a))))
                            .collect();
                        let Floor { name, scenario, .. } = floor;
                        (FloorSource { name, scenario, trajectories: None, training }, transitions)
                    }
                };
                results.lock().expect("no panics while held")[i] = Some(done);
            });
        }
    });
    results.into_inner().expect("threads joined").into_iter().map(|r| r.expect("every floor ran")).unzip()
}

/// The training walks of a floor without its own: transitions drawn from the behaviour,
/// none of the test's, walked along the shortest paths; and their human-like variants.
fn sampled_training(
    floor: &Floor,
    index: usize,
    behaviour: &Behaviour,
    config: &BenchConfig,
    test: &[Trajectory],
) -> (Vec<Trajectory>, Vec<Trajectory>) {
    let seed = config.seed;
    let used: HashSet<(usize, usize)> = test.iter().filter_map(|t| Some((t.start_object?, t.goal_object))).collect();
    let pairs = sample_transitions(
        floor,
        behaviour,
        config.goal_choice,
        config.training_per_floor,
        &used,
        &mut stream(seed, index, TRAINING, 0),
    );
    let training: Vec<Trajectory> = pairs
        .iter()
        .enumerate()
        .filter_map(|(k, &(a, b))| shortest_trajectory(floor, format!("{}_train_{k}", floor.name), a, b))
        .collect();
    let mut rng = stream(seed, index, HUMAN, 1);
    let human_training: Vec<Trajectory> = training
        .iter()
        .filter_map(|t| human_trajectory(floor, t.id.clone(), t.start_object?, t.goal_object, &config.human, &mut rng))
        .collect();
    (training, human_training)
}

/// The test walks of a floor (the source's, or sampled from the test behaviour) and the
/// human-like walks that follow them, each with the index of its test walk.
fn test_walks(
    floor: &Floor,
    index: usize,
    given: Option<Vec<Trajectory>>,
    behaviour: &Behaviour,
    config: &BenchConfig,
) -> (Vec<Trajectory>, Vec<(usize, Trajectory)>) {
    let Some(test) = given else {
        let test = sample_test(floor, index, behaviour, config);
        let mut rng = stream(config.seed, index, HUMAN, 0);
        let human = test
            .iter()
            .enumerate()
            .filter_map(|(ti, t)| {
                let a = t.start_object?;
                human_trajectory(floor, format!("{}_human", t.id), a, t.goal_object, &config.human, &mut rng)
                    .map(|h| (ti, h))
            })
            .collect();
        return (test, human);
    };
    (test, Vec::new())
}

/// Per test walk, what the learning methods know when they predict it (the model learned
/// from the walks before it, or the configured one while the prior choice prefers it), and
/// the floor's positions in the learning stream.
fn learned_knowledge(
    floor: &Floor,
    test: &[Trajectory],
    learned: Option<Learning<'_>>,
    methods: &[Box<dyn Method>],
) -> (Vec<Knowledge>, Vec<usize>) {
    let (settings, observed, before, positions) = match learned {
        Some(l) if methods.iter().any(|m| m.learns()) => l,
        Some((_, _, _, positions)) => return (Vec::new(), positions),
        None => return (Vec::new(), Vec::new()),
    };
    // The floor's region habits: its walks come in their order in the stream.
    let s = &floor.scenario;
    let mut habits = RegionHabits::new(s.regions.len());
    let mut choice = PriorChoice::new(2, settings.choice_margin_nats);
    let configured = Knowledge { model: s.model.clone(), priors: s.priors().clone() };
    let mut knowledge = Vec::with_capacity(test.len());
    for (t, &b) in test.iter().zip(&before) {
        let learned = Knowledge::new(s, settings, &observed[..b], &habits);
        let last = t.start_object.map(|o| s.region_of_object_index(o));
        if settings.choose {
            // Score both on the walk once it is over (after it is predicted).
            let mut score = WalkScore::new(2, s.regions.len());
            let priors = [configured.priors.prior(last), learned.priors.prior(last)];
            for i in t.observed() {
                score.observe(&priors, &s.observe(&t.poses[i].pose));
            }
            let chosen = choice.chosen();
            if let Some(scores) = score.of_goal(s.region_of_object_index(t.goal_object)) {
                choice.record(&scores);
            }
            knowledge.push(if chosen == 0 { configured.clone() } else { learned });
        } else {
            knowledge.push(learned);
        }
        if let Some(from) = last {
            habits.observe(from, s.region_of_object_index(t.goal_object), 1.0).expect("the scenario's own regions");
        }
    }
    (knowledge, positions)
}

/// The methods of one floor, prepared, with what scoring them needs.
struct Prepared<'a> {
    floor: &'a Floor,
    methods: &'a [Box<dyn Method>],
    predictors: Vec<Box<dyn FloorPredictor + 'a>>,
    knowledge: Vec<Knowledge>,
    kinds: Vec<GoalKind>,
    /// Per method, the top 5 % of its goals.
    ks: Vec<usize>,
}

impl Prepared<'_> {
    /// Method `m`'s predictions by `p` for test walk `ti`: with what it knows by then if it
    /// learns.
    fn predict(
        &self,
        m: usize,
        p: &dyn FloorPredictor,
        ti: usize,
        start: Option<usize>,
        obs: &[Pose],
    ) -> Vec<Vec<f64>> {
        match self.knowledge.get(ti).filter(|_| self.methods[m].learns()) {
            Some(k) => p.predict_learned(k, start, obs),
            None => p.predict(start, obs),
        }
    }

    /// Adds method `m`'s prediction `pr` of the goal `truth` to `score`.
    fn add(&self, score: &mut Score, m: usize, pr: &[f64], truth: usize) {
        let (floor, kind) = (self.floor, self.kinds[m]);
        score.add(pr, truth, self.ks[m], |a, b| floor.goal_distance(kind, a, b));
    }
}

/// What the test walks give, per method, with perfect and with false observations.
struct TestScores {
    clean: Vec<Score>,
    noise: Vec<Vec<Score>>,
    convergence: Vec<Vec<Convergence>>,
    same_path: Vec<[Score; 2]>,
    same_path_trajectories: usize,
    example: Option<Example>,
    /// Per method and test walk: the clean predictions and their times, for the lead.
    clean_predictions: Vec<Vec<TimedPredictions>>,
    walk_clean: Vec<Vec<Score>>,
    thirds: Vec<[Score; 3]>,
}

/// Scores every method on every test walk: clean (overall, per walk, per third, by whether
/// the walk passes another region), the convergence, the example figure, and with each
/// level of false observations.
fn score_test_walks(
    prepared: &Prepared<'_>,
    test: &[Trajectory],
    index: usize,
    config: &BenchConfig,
    progress: &dyn Progress,
) -> TestScores {
    let (floor, n) = (prepared.floor, prepared.methods.len());
    let levels = &config.noise_levels;
    let mut out = TestScores {
        clean: vec![Score::default(); n],
        noise: vec![vec![Score::default(); n]; levels.len()],
        convergence: vec![Vec::new(); n],
        same_path: vec![[Score::default(), Score::default()]; n],
        same_path_trajectories: 0,
        example: None,
        clean_predictions: vec![Vec::new(); n],
        walk_clean: vec![Vec::with_capacity(test.len()); n],
        thirds: vec![[Score::default(); 3]; n],
    };
    let example_method = prepared.methods.iter().position(|m| m.name() == "regions-observed");
    for (ti, t) in test.iter().enumerate() {
        let idx = t.observed();
        let obs: Vec<_> = idx.iter().map(|&i| t.poses[i].pose).collect();
        let at: Vec<f64> = idx.iter().map(|&i| t.poses[i].t / t.duration().max(1e-9)).collect();
        let times: Vec<f64> = idx.iter().map(|&i| t.poses[i].t).collect();
        let passes = passes_another_region(floor, t);
        out.same_path_trajectories += usize::from(passes);
        for (m, p) in prepared.predictors.iter().enumerate() {
            let truth = floor.truth(prepared.kinds[m], t.goal_object);
            let preds = prepared.predict(m, p.as_ref(), ti, t.start_object, &obs);
            let mut walk = Score::default();
            for (pr, &f) in preds.iter().zip(&at) {
                let third = ((f * 3.0) as usize).min(2);
                prepared.add(&mut out.thirds[m][third], m, pr, truth);
                prepared.add(&mut out.clean[m], m, pr, truth);
                prepared.add(&mut walk, m, pr, truth);
                prepared.add(&mut out.same_path[m][usize::from(!passes)], m, pr, truth);
            }
            out.walk_clean[m].push(walk);
            let c = convergence(&preds, &at, truth);
            out.clean_predictions[m].push((times.clone(), preds.clone()));
            if Some(m) == example_method
                && out.example.is_none()
                && preds.len() >= 8
                && c.first.is_some_and(|f| f > 0.0)
                && c.stays.is_some()
            {
                out.example = Some(Example {
                    floor: floor.name.clone(),
                    trajectory: t.id.clone(),
                    truth,
                    labels: floor.scenario.regions.iter().map(|r| r.classes.join("+")).collect(),
                    at: at.clone(),
                    probabilities: preds.clone(),
                });
            }
            out.convergence[m].push(c);
        }
        for (li, &p) in levels.iter().enumerate() {
            if p == 0.0 {
                continue;
            }
            let mut rng = stream(config.seed, index, NOISE, (li * 100_000 + ti) as u64);
            let noisy = with_false_observations(floor, &obs, p, &mut rng);
            for (m, pred) in prepared.predictors.iter().enumerate() {
                let truth = floor.truth(prepared.kinds[m], t.goal_object);
                for pr in prepared.predict(m, pred.as_ref(), ti, t.start_object, &noisy) {
                    prepared.add(&mut out.noise[li][m], m, &pr, truth);
                }
            }
        }
        progress.advance(1);
    }
    for (li, &p) in levels.iter().enumerate() {
        if p == 0.0 {
            out.noise[li] = out.clean.clone();
        }
    }
    out
}

/// The robot experiment for every region method, from the same robot starts: each test
/// walk with the robot following the method's clean beliefs.
fn robot_arrivals(
    prepared: &Prepared<'_>,
    test: &[Trajectory],
    clean_predictions: &[Vec<TimedPredictions>],
    index: usize,
    config: &BenchConfig,
) -> Vec<Vec<Arrival>> {
    (0..prepared.methods.len())
        .map(|m| {
            if prepared.kinds[m] != GoalKind::Regions {
                return Vec::new();
            }
            test.iter()
                .enumerate()
                .filter_map(|(ti, t)| {
                    let (times, preds) = &clean_predictions[m][ti];
                    let belief_at = |now: f64| {
                        let k = times.iter().rposition(|&x| x <= now + 1e-9).unwrap_or(0);
                        preds.get(k).cloned().unwrap_or_default()
                    };
                    let mut rng = stream(config.seed, index, ROBOT, ti as u64);
                    simulate(prepared.floor, t, &config.lead, &mut rng, &belief_at)
                })
                .collect()
        })
        .collect()
}

fn run_floor(
    index: usize,
    source: FloorSource,
    behaviours: Behaviours<'_>,
    methods: &[Box<dyn Method>],
    config: &BenchConfig,
    learned: Option<Learning<'_>>,
    progress: &dyn Progress,
) -> FloorResult {
    let expected = source.trajectories.as_ref().map_or(config.test_per_floor, Vec::len);
    let site_training = source.training;
    let floor = Floor::new(source.name, source.scenario);
    let (test, human) = test_walks(&floor, index, source.trajectories, behaviours.test, config);
    let (knowledge, stream_at) = learned_knowledge(&floor, &test, learned, methods);
    let (training, human_training) = match site_training {
        // The site's own walks are people's: they train the human-like predictors too.
        Some(t) => (t.clone(), t),
        None => sampled_training(&floor, index, behaviours.training, config, &test),
    };
    let kinds: Vec<_> = methods.iter().map(|m| m.goals()).collect();
    let prepared = Prepared {
        floor: &floor,
        methods,
        predictors: methods.iter().map(|m| m.prepare(&floor, &training)).collect(),
        knowledge,
        ks: kinds.iter().map(|&k| top_k(floor.goal_count(k))).collect(),
        kinds,
    };
    let scores = score_test_walks(&prepared, &test, index, config, progress);
    progress.advance(expected.saturating_sub(test.len()) as u64);

    // Recorded walks have no human-like variants: nothing to prepare for them (a fit to a
    // site's walks is the costly part of preparing).
    let mut human_scores = vec![Score::default(); methods.len()];
    if !human.is_empty() {
        let human_predictors: Vec<_> = methods.iter().map(|m| m.prepare(&floor, &human_training)).collect();
        for (ti, t) in &human {
            let obs = t.observations();
            for (m, p) in human_predictors.iter().enumerate() {
                let truth = floor.truth(prepared.kinds[m], t.goal_object);
                for pr in prepared.predict(m, p.as_ref(), *ti, t.start_object, &obs) {
                    prepared.add(&mut human_scores[m], m, &pr, truth);
                }
            }
        }
    }
    let arrivals = robot_arrivals(&prepared, &test, &scores.clean_predictions, index, config);

    FloorResult {
        name: floor.name.clone(),
        objects: floor.scenario.objects.len(),
        regions: floor.scenario.regions.len(),
        human_trajectories: human.len(),
        same_path: scores.same_path,
        same_path_trajectories: scores.same_path_trajectories,
        test,
        clean: scores.clean,
        human: human_scores,
        noise: scores.noise,
        convergence: scores.convergence,
        arrivals,
        example: scores.example,
        walk_clean: scores.walk_clean,
        thirds: scores.thirds,
        stream: stream_at,
    }
}
