//! The benchmark across levels: Table 1 on a building. Walks between objects of a
//! building's levels, through its lifts when the goal is on another level, predicted by the
//! building-wide belief ([`Building::belief`]), the paper's two baselines across levels (the
//! object-based one with every object of the building a goal, the trajectory-based one with
//! its chains over the levels laid side by side), what a per-level deployment predicts (the
//! paper's belief over the person's current level only) and the simple rules.
//!
//! Walks as the paper's Table 1: a start object drawn uniformly over every level's objects,
//! the goal class from the true behaviour's row of its class (restricted to the classes with
//! an object in another region that the walk can reach at least [`MIN_PATH_M`] away), the
//! goal the object of that class nearest by the building's path length (the typical
//! transition), the walk the shortest path from the start object's cell to the goal's (to
//! the best lift, the ride, from the lift to the goal) at 1 m/s with one pose per second; a
//! prediction at every pose before arrival, the person's last object the start. Walks that
//! need more than one ride are skipped (counted). The trajectory baseline trains on 30
//! further walks per level (the paper's 30 per map), their (start, goal) pairs disjoint
//! from the test walks'.

mod goals;
#[cfg(test)]
mod tests;

use super::behaviour::Behaviour;
use super::methods::{HmmSettings, MarkovChains};
use super::metrics::{top_k, Score, Summary};
use super::walk::MIN_PATH_M;
use foresight_core::belief::{likelihood, posterior};
use foresight_core::building::Building;
use foresight_core::field::DistanceField;
use foresight_core::geometry::Pose;
use foresight_core::grid::Cell;
use foresight_core::habits::RegionHabits;
use foresight_core::model::object_prior;
use foresight_core::regions::RegionId;
use foresight_core::scenario::PriorTables;
use goals::{BuildingObjects, SideBySide};
use nalgebra::Point2;
use rand::Rng;
use std::collections::{BTreeMap, HashSet};

/// One walk: its start and goal objects and their regions (building-wide indices), its
/// poses with their level.
#[derive(Debug, Clone)]
pub struct BuildingWalk {
    pub start_object: usize,
    pub goal_object: usize,
    pub start_region: RegionId,
    pub goal_region: RegionId,
    pub poses: Vec<(usize, Pose)>,
    pub cross_level: bool,
}

impl BuildingWalk {
    /// The poses predicted on: all but the arrival.
    pub fn observed(&self) -> &[(usize, Pose)] {
        &self.poses[..self.poses.len().saturating_sub(1)]
    }
}

/// The methods compared: Table 1's five rows across levels (and, beyond the paper, the
/// regional prior given the last object's class, [`PriorTables::prior_given_class`]), the
/// object baseline scored by region, the building's prior with the training walks' region
/// habits, then what a per-level deployment and the simple rules give.
pub const METHODS: [&str; 11] = [
    "regions-building",
    "regions-building-last-object",
    "regions-building-unobserved",
    "objects-building",
    "objects-building-unobserved",
    "trajectory-hmm",
    "objects-building-by-region",
    "regions-building-habits",
    "regions-level",
    "nearest-goal",
    "prior-only",
];

/// Whether a method of [`METHODS`] predicts single objects (scored against the goal
/// object, top 5 % of the objects) rather than regions. `objects-building-by-region` is the
/// object baseline's posterior summed over each region's objects, scored as a region
/// prediction (as the one-level `objects-observed-by-region`): how much of a gap between
/// the two is the unit a prediction names rather than the model and likelihood.
pub fn predicts_objects(method: &str) -> bool {
    method.starts_with("objects-") && !method.ends_with("-by-region")
}

/// The benchmark's result: per method, per slice (`building`, `level <name>`,
/// `same-level walks`, `cross-level walks`, `cross-level walks, before the ride`), the
/// paper's three metrics (accuracy, top 5 %, the building path length from the predicted
/// goal to the true one).
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct BuildingReport {
    pub walks: usize,
    pub cross_level_walks: usize,
    /// Walks dropped because they need two rides or more, or have no path.
    pub skipped: usize,
    pub regions: usize,
    pub objects: usize,
    /// Walks the trajectory baseline trained on.
    pub training_walks: usize,
    /// How many regions the test walks end in, and the five most walked to (their classes
    /// and walks): how concentrated the destinations are, which a method that learns them
    /// (`trajectory-hmm`) exploits.
    pub goal_regions: usize,
    pub commonest_goals: Vec<(String, usize)>,
    pub scores: BTreeMap<String, BTreeMap<String, Summary>>,
    /// Per method and slice, how often the level with the most probability (summed over its
    /// regions or objects) is the goal's level: what a robot on the goal's level needs to
    /// know first.
    pub level_accuracy: BTreeMap<String, BTreeMap<String, f64>>,
}

fn resample(cells: &[(usize, Point2<f64>)]) -> Vec<(usize, Pose)> {
    let mut out = Vec::new();
    for leg in cells.chunk_by(|a, b| a.0 == b.0) {
        let level = leg[0].0;
        let mut points = vec![leg[0].1];
        let (mut walked, mut next) = (0.0, 1.0);
        for w in leg.windows(2) {
            let (a, b) = (w[0].1, w[1].1);
            let len = (b - a).norm();
            while len > 0.0 && next <= walked + len {
                points.push(a + (b - a) * ((next - walked) / len));
                next += 1.0;
            }
            walked += len;
        }
        for i in 0..points.len() {
            let (from, to) = if i + 1 < points.len() {
                (points[i], points[i + 1])
            } else if i > 0 {
                (points[i - 1], points[i])
            } else {
                (points[i], points[i])
            };
            out.push((level, Pose::new(points[i].x, points[i].y, (to.y - from.y).atan2(to.x - from.x))));
        }
    }
    out
}

fn leg(b: &Building, level: usize, field: &DistanceField, start: Cell) -> Option<Vec<(usize, Point2<f64>)>> {
    let s = &b.levels()[level].scenario;
    Some(field.path(&s.grid, s.free_index(), start)?.into_iter().map(|c| (level, s.grid.center(c))).collect())
}

/// The shortest walk from `start` on `level` to the goal of `target` (a field on
/// `goal_level`), with at most one ride.
fn plan(
    b: &Building,
    level: usize,
    start: Cell,
    goal_level: usize,
    target: &DistanceField,
) -> Option<Vec<(usize, Point2<f64>)>> {
    if goal_level == level {
        return leg(b, level, target, start);
    }
    let index_here = b.levels()[level].scenario.free_index();
    let index_there = b.levels()[goal_level].scenario.free_index();
    let best = (0..b.portals().len())
        .filter_map(|p| {
            let here = b.stop_field(p, level)?;
            let there = b.stop_field(p, goal_level)?;
            let cost = here.distance(index_here, start)?
                + b.ride_cost_m(p, level, goal_level)?
                + target.distance(index_there, there.goal())?;
            Some((cost, p))
        })
        .min_by(|a, c| a.0.total_cmp(&c.0))?;
    let here = b.stop_field(best.1, level)?;
    let there = b.stop_field(best.1, goal_level)?;
    let mut cells = leg(b, level, here, start)?;
    cells.extend(leg(b, goal_level, target, there.goal())?);
    Some(cells)
}

/// The trajectory baseline's training walks per level: the paper's 30 extra trajectories
/// per map, each level a map.
pub const TRAINING_WALKS_PER_LEVEL: usize = 30;

/// How many transitions the class-level prior row is worth in `regions-building-habits`
/// (docs/evaluation/habits.md's C).
pub const HABITS_CONCENTRATION: f64 = 16.0;

/// A building prepared for the benchmark: its objects as goals and the distance tables.
pub struct BuildingBench<'b> {
    b: &'b Building,
    objects: BuildingObjects,
    region_distances: Vec<Vec<f64>>,
    object_distances: Vec<Vec<f64>>,
    /// Each region's and each object's level.
    region_levels: Vec<usize>,
    object_levels: Vec<usize>,
}

impl<'b> BuildingBench<'b> {
    /// Builds a field per object cell and the tables between goals.
    pub fn new(b: &'b Building) -> Self {
        let objects = BuildingObjects::new(b);
        let object_distances = objects.distances(b);
        let region_levels = (0..b.regions().len()).map(|r| b.region_level(RegionId(r as u32)).0).collect();
        let object_levels = objects.objects.iter().map(|o| o.level).collect();
        Self {
            b,
            objects,
            region_distances: goals::region_distances(b),
            object_distances,
            region_levels,
            object_levels,
        }
    }

    /// `n` test walks and [`TRAINING_WALKS_PER_LEVEL`] training walks per level with
    /// (start, goal) pairs disjoint from the test walks', then every method scored on the
    /// test walks (module docs).
    pub fn run<R: Rng>(&self, behaviour: &Behaviour, n: usize, rng: &mut R) -> BuildingReport {
        let (test, skipped) = self.sample_walks(behaviour, n, &HashSet::new(), rng);
        let used = test.iter().map(|w| (w.start_object, w.goal_object)).collect();
        let (training, _) = self.sample_walks(behaviour, TRAINING_WALKS_PER_LEVEL * self.b.levels().len(), &used, rng);
        self.evaluate(&test, &training, skipped)
    }

    /// Draws up to `n` walks (module docs) whose (start, goal) objects are not in `exclude`;
    /// and how many were skipped for needing two rides or more.
    pub fn sample_walks<R: Rng>(
        &self,
        behaviour: &Behaviour,
        n: usize,
        exclude: &HashSet<(usize, usize)>,
        rng: &mut R,
    ) -> (Vec<BuildingWalk>, usize) {
        let (b, objects) = (self.b, &self.objects.objects);
        let (mut walks, mut skipped, mut attempts) = (Vec::new(), 0, 0);
        while walks.len() < n && attempts < 20 * n && !objects.is_empty() {
            attempts += 1;
            let start = rng.random_range(0..objects.len());
            let from = &objects[start];
            let Some(cell) = from.cell else { continue };
            let lengths = self.objects.observe(b, from.level, &goals::at(b, from.level, cell));
            let candidates: Vec<(usize, f64)> = (0..objects.len())
                .filter(|&g| objects[g].region != from.region)
                .filter_map(|g| Some((g, lengths[g]?.length_m)))
                .filter(|&(_, length)| length >= MIN_PATH_M)
                .collect();
            let has = |class: &str| candidates.iter().any(|&(g, _)| objects[g].class == class);
            let Some(goal_class) = behaviour.sample_next(&from.class, has, rng) else { continue };
            let goal = candidates
                .iter()
                .filter(|&&(g, _)| objects[g].class == goal_class)
                .min_by(|a, c| a.1.total_cmp(&c.1).then(a.0.cmp(&c.0)))
                .map(|&(g, _)| g);
            let Some(goal) = goal.filter(|&g| !exclude.contains(&(start, g))) else { continue };
            let to = &objects[goal];
            let Some(cells) = self.objects.field(goal).and_then(|(l, f)| plan(b, from.level, cell, l, f)) else {
                skipped += 1;
                continue;
            };
            walks.push(BuildingWalk {
                start_object: start,
                goal_object: goal,
                start_region: from.region,
                goal_region: to.region,
                poses: resample(&cells),
                cross_level: to.level != from.level,
            });
        }
        (walks, skipped)
    }

    /// The trajectory baseline's chains, trained on `training`'s poses before arrival.
    fn chains(&self, plane: &SideBySide, training: &[BuildingWalk]) -> MarkovChains {
        let data: Vec<(Vec<Point2<f64>>, usize)> = training
            .iter()
            .map(|w| (w.observed().iter().map(|(l, p)| plane.place(*l, p.position())).collect(), w.goal_region.index()))
            .collect();
        let destinations = self.b.regions().len();
        MarkovChains::train(
            HmmSettings::default(),
            plane.lo,
            plane.hi,
            destinations,
            data.iter().map(|(p, d)| (p.as_slice(), *d)),
        )
    }

    /// Scores every method of [`METHODS`] on `walks`, the trajectory baseline trained on
    /// `training`.
    pub fn evaluate(&self, walks: &[BuildingWalk], training: &[BuildingWalk], skipped: usize) -> BuildingReport {
        let b = self.b;
        let plane = SideBySide::new(b);
        let chains = self.chains(&plane, training);
        let predictor = Predictor::new(self, training);
        let mut tally = Tally::default();
        for walk in walks {
            let poses = walk.observed();
            let placed: Vec<Point2<f64>> = poses.iter().map(|(l, p)| plane.place(*l, p.position())).collect();
            let trajectory = chains.posteriors(&placed);
            let start_level = self.objects.objects[walk.start_object].level;
            let priors = predictor.walk_priors(walk);
            for (&(level, pose), hmm) in poses.iter().zip(trajectory) {
                let mut slices = vec!["building".to_owned(), format!("level {}", b.levels()[level].name)];
                slices.push(if walk.cross_level { "cross-level walks".into() } else { "same-level walks".into() });
                if walk.cross_level && level == start_level {
                    slices.push("cross-level walks, before the ride".into());
                }
                for (method, p) in METHODS.iter().zip(predictor.predict(walk, &priors, level, &pose, hmm)) {
                    tally.add(self, method, &slices, walk, &p);
                }
            }
        }
        let mut goal_counts: Vec<(usize, usize)> = Vec::new();
        for w in walks {
            match goal_counts.iter_mut().find(|(_, r)| *r == w.goal_region.index()) {
                Some((n, _)) => *n += 1,
                None => goal_counts.push((1, w.goal_region.index())),
            }
        }
        goal_counts.sort_by(|a, c| c.0.cmp(&a.0).then(a.1.cmp(&c.1)));
        BuildingReport {
            walks: walks.len(),
            cross_level_walks: walks.iter().filter(|w| w.cross_level).count(),
            skipped,
            regions: b.regions().len(),
            objects: self.objects.objects.len(),
            training_walks: training.len(),
            goal_regions: goal_counts.len(),
            commonest_goals: goal_counts
                .iter()
                .take(5)
                .map(|&(walks, r)| (b.regions()[r].classes.join("+"), walks))
                .collect(),
            scores: tally
                .scores
                .into_iter()
                .map(|(m, per)| (m.to_owned(), per.into_iter().map(|(s, score)| (s, score.summary())).collect()))
                .collect(),
            level_accuracy: tally
                .levels
                .into_iter()
                .map(|(m, per)| {
                    (m.to_owned(), per.into_iter().map(|(s, (n, r))| (s, r as f64 / n.max(1) as f64)).collect())
                })
                .collect(),
        }
    }
}

/// What the methods of [`METHODS`] need once per building.
struct Predictor<'a> {
    bench: &'a BuildingBench<'a>,
    classes: Vec<&'a str>,
    /// The object-level prior of the unobserved baseline (a sum over every last object).
    objects_unobserved: Vec<f64>,
    /// The building's prior with the training walks' region transitions as its habits.
    habits: PriorTables,
    /// The building's prior with its rows given the last object's class (the service's
    /// `prior = "object"`).
    by_class: PriorTables,
}

/// The priors of one walk that do not change along it.
struct WalkPriors {
    /// The object baseline's, given the start object.
    objects: Vec<f64>,
    /// The regional prior given the start object's class.
    last_object: Vec<f64>,
}

impl<'a> Predictor<'a> {
    fn new(bench: &'a BuildingBench<'a>, training: &[BuildingWalk]) -> Self {
        let b = bench.b;
        let classes: Vec<&str> = bench.objects.objects.iter().map(|o| o.class.as_str()).collect();
        let objects_unobserved = object_prior(b.model(), &classes, None);
        let mut counts = RegionHabits::new(b.regions().len());
        for w in training {
            counts.observe(w.start_region, w.goal_region, 1.0).expect("the building's own regions");
        }
        let settings = b.levels()[0].scenario.settings.prior;
        let habits = b.priors().with_habits(&counts, HABITS_CONCENTRATION, settings);
        let by_class = b.priors().clone().with_class_rows(b.model(), b.regions(), settings);
        Self { bench, classes, objects_unobserved, habits, by_class }
    }

    /// `walk`'s priors, computed once for all its poses.
    fn walk_priors(&self, walk: &BuildingWalk) -> WalkPriors {
        let class = self.bench.objects.objects[walk.start_object].class.as_str();
        WalkPriors {
            objects: object_prior(self.bench.b.model(), &self.classes, Some(walk.start_object)),
            last_object: self.by_class.prior_given_class(Some(walk.start_region), Some(class)).into_owned(),
        }
    }

    /// Every method's distribution at one pose of `walk` (whose priors are `priors`), in
    /// the order of [`METHODS`]; `hmm` is the trajectory baseline's posterior at this pose.
    fn predict(
        &self,
        walk: &BuildingWalk,
        priors: &WalkPriors,
        level: usize,
        pose: &Pose,
        hmm: Vec<f64>,
    ) -> [Vec<f64>; 11] {
        let b = self.bench.b;
        let n = b.regions().len();
        let observations = b.observe(level, pose);
        let regions = |prior: &[f64]| b.belief_with_prior(level, pose, prior, observations.clone()).probabilities();
        let building = regions(b.priors().prior(Some(walk.start_region)));
        let last_object = regions(&priors.last_object);
        let unobserved = regions(b.priors().prior(None));
        let scenario = &b.levels()[level].scenario;
        let start = &self.bench.objects.objects[walk.start_object];
        let last_here = (level == start.level).then(|| b.region_level(walk.start_region).1);
        let mut level_only = vec![0.0; n];
        for r in &scenario.belief(pose, last_here).regions {
            level_only[b.global_region(level, r.region).index()] = r.probability;
        }
        // Ranked by path length alone: the nearest region first.
        let nearest: Vec<f64> = observations
            .iter()
            .enumerate()
            .map(|(r, o)| match o {
                Some(o) if r != walk.start_region.index() => 1.0 / (1.0 + o.length_m),
                _ => 0.0,
            })
            .collect();
        // The object baseline's likelihood is the paper's Eq. (6) towards each object.
        let lik: Vec<f64> = self.bench.objects.observe(b, level, pose).into_iter().map(likelihood).collect();
        let none = || vec![0.0; lik.len()];
        let objects = posterior(&priors.objects, &lik).unwrap_or_else(none);
        let objects_unobserved = posterior(&self.objects_unobserved, &lik).unwrap_or_else(none);
        let mut by_region = vec![0.0; n];
        for (o, object) in self.bench.objects.objects.iter().enumerate() {
            by_region[object.region.index()] += objects[o];
        }
        [
            building,
            last_object,
            unobserved,
            objects,
            objects_unobserved,
            hmm,
            by_region,
            regions(self.habits.prior(Some(walk.start_region))),
            level_only,
            nearest,
            b.priors().prior(Some(walk.start_region)).to_vec(),
        ]
    }
}

/// The running scores per method and slice.
#[derive(Default)]
struct Tally {
    scores: BTreeMap<&'static str, BTreeMap<String, Score>>,
    /// (predictions, the level with the most probability was the goal's).
    levels: BTreeMap<&'static str, BTreeMap<String, (u64, u64)>>,
}

impl Tally {
    fn add(&mut self, bench: &BuildingBench, method: &'static str, slices: &[String], walk: &BuildingWalk, p: &[f64]) {
        let (truth, goal_levels, distances) = if predicts_objects(method) {
            (walk.goal_object, &bench.object_levels, &bench.object_distances)
        } else {
            (walk.goal_region.index(), &bench.region_levels, &bench.region_distances)
        };
        let k = top_k(goal_levels.len());
        let mut mass = vec![0.0; bench.b.levels().len()];
        for (g, q) in p.iter().enumerate() {
            mass[goal_levels[g]] += q;
        }
        let right = super::metrics::most_likely(&mass) == Some(goal_levels[truth]);
        let per = self.scores.entry(method).or_default();
        let levels = self.levels.entry(method).or_default();
        for slice in slices {
            per.entry(slice.clone()).or_default().add(p, truth, k, |a, t| distances[a][t]);
            let (n, r) = levels.entry(slice.clone()).or_default();
            *n += 1;
            *r += u64::from(right);
        }
    }
}
