//! The benchmark across levels: walks between objects of a building's levels, through its
//! lifts when the goal is on another level, predicted by the building-wide belief
//! ([`Building::belief`]) against what a per-level deployment predicts (the paper's belief
//! over the person's current level only) and the simple rules.
//!
//! Walks as the paper's Table 1: a start object drawn uniformly over every level's objects,
//! the goal class from the true behaviour's row of its class, the goal the region of that
//! class nearest by the building's path length (the typical transition), the walk the
//! shortest path (to the best lift, the ride, from the lift to the goal) at 1 m/s with one
//! pose per second; a prediction at every pose before arrival, the person's last region the
//! start's. Walks that need more than one ride are skipped (counted).

use super::behaviour::Behaviour;
use super::metrics::{top_k, Score, Summary};
use foresight_core::belief::LikelihoodParams;
use foresight_core::building::Building;
use foresight_core::field::DistanceField;
use foresight_core::geometry::Pose;
use foresight_core::grid::Cell;
use foresight_core::regions::RegionId;
use nalgebra::Point2;
use rand::Rng;
use std::collections::BTreeMap;

/// One walk: where it started, its goal, its poses with their level.
#[derive(Debug, Clone)]
pub struct BuildingWalk {
    pub start_region: RegionId,
    pub goal_region: RegionId,
    pub poses: Vec<(usize, Pose)>,
    pub cross_level: bool,
}

/// The methods compared.
pub const METHODS: [&str; 4] = ["regions-building", "regions-level", "nearest-goal", "prior-only"];

/// The benchmark's result: per method, per slice (`building`, `level <name>`,
/// `same-level walks`, `cross-level walks`, `cross-level walks, before the ride`), the
/// paper's three metrics (accuracy, top 5 %, the building path length from the predicted
/// region to the true one).
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct BuildingReport {
    pub walks: usize,
    pub cross_level_walks: usize,
    /// Walks dropped because they need two rides or more, or have no path.
    pub skipped: usize,
    pub regions: usize,
    pub scores: BTreeMap<String, BTreeMap<String, Summary>>,
    /// Per method and slice, how often the level with the most probability (summed over its
    /// regions) is the goal's level: what a robot on the goal's level needs to know first.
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

/// The shortest walk from `start` on `level` to region `goal`, with at most one ride.
fn plan(b: &Building, level: usize, start: Cell, goal: RegionId) -> Option<Vec<(usize, Point2<f64>)>> {
    let (l, r) = b.region_level(goal);
    let target = b.levels()[l].scenario.field(r)?;
    if l == level {
        return leg(b, level, target, start);
    }
    let index_here = b.levels()[level].scenario.free_index();
    let index_there = b.levels()[l].scenario.free_index();
    let best = (0..b.portals().len())
        .filter_map(|p| {
            let here = b.stop_field(p, level)?;
            let there = b.stop_field(p, l)?;
            let cost = here.distance(index_here, start)?
                + b.ride_cost_m(p, level, l)?
                + target.distance(index_there, there.goal())?;
            Some((cost, p))
        })
        .min_by(|a, c| a.0.total_cmp(&c.0))?;
    let here = b.stop_field(best.1, level)?;
    let there = b.stop_field(best.1, l)?;
    let mut cells = leg(b, level, here, start)?;
    cells.extend(leg(b, l, target, there.goal())?);
    Some(cells)
}

/// Draws `n` walks (module docs).
pub fn sample_walks<R: Rng>(b: &Building, behaviour: &Behaviour, n: usize, rng: &mut R) -> (Vec<BuildingWalk>, usize) {
    let objects: Vec<(usize, usize)> = b
        .levels()
        .iter()
        .enumerate()
        .flat_map(|(l, level)| (0..level.scenario.objects.len()).map(move |o| (l, o)))
        .collect();
    let (mut walks, mut skipped, mut attempts) = (Vec::new(), 0, 0);
    while walks.len() < n && attempts < 20 * n {
        attempts += 1;
        let (level, o) = objects[rng.random_range(0..objects.len())];
        let s = &b.levels()[level].scenario;
        let object = &s.objects[o];
        let start_region = b.global_region(level, s.region_of_object_index(o));
        let Some(start) = s.start_cell(object.center()) else { continue };
        let pose = Pose::new(s.grid.center(start).x, s.grid.center(start).y, 0.0);
        let lengths = b.observe(level, &pose);
        let has = |class: &str| {
            b.regions().iter().any(|r| {
                r.id != start_region && r.classes.iter().any(|c| c == class) && lengths[r.id.index()].is_some()
            })
        };
        let Some(goal_class) = behaviour.sample_next(&object.class, has, rng) else { continue };
        let goal = b
            .regions()
            .iter()
            .filter(|r| r.id != start_region && r.classes.iter().any(|c| c == goal_class))
            .filter_map(|r| lengths[r.id.index()].map(|o| (o.length_m, r.id)))
            .min_by(|a, c| a.0.total_cmp(&c.0));
        let Some((length, goal)) = goal else { continue };
        if length < super::walk::MIN_PATH_M {
            continue;
        }
        let Some(cells) = plan(b, level, start, goal) else {
            skipped += 1;
            continue;
        };
        let poses = resample(&cells);
        let cross_level = b.region_level(goal).0 != level;
        walks.push(BuildingWalk { start_region, goal_region: goal, poses, cross_level });
    }
    (walks, skipped)
}

/// Building path length between every two regions' goals (the distance metric).
fn region_distances(b: &Building) -> Vec<Vec<f64>> {
    b.regions()
        .iter()
        .map(|r| {
            let (level, local) = b.region_level(r.id);
            let s = &b.levels()[level].scenario;
            match s.goal_cell(local) {
                Some(c) => {
                    let p = s.grid.center(c);
                    b.observe(level, &Pose::new(p.x, p.y, 0.0))
                        .iter()
                        .map(|o| o.map_or(f64::INFINITY, |o| o.length_m))
                        .collect()
                }
                None => vec![f64::INFINITY; b.regions().len()],
            }
        })
        .collect()
}

/// Scores every method on `walks`.
pub fn evaluate(b: &Building, walks: &[BuildingWalk], skipped: usize) -> BuildingReport {
    let params = LikelihoodParams::default();
    let n = b.regions().len();
    let k = top_k(n);
    let distances = region_distances(b);
    let mut scores: BTreeMap<&str, BTreeMap<String, Score>> = BTreeMap::new();
    let mut levels_right: BTreeMap<&str, BTreeMap<String, (u64, u64)>> = BTreeMap::new();
    let level_of = |p: &[f64]| {
        let mut mass = vec![0.0; b.levels().len()];
        for (i, q) in p.iter().enumerate() {
            mass[b.region_level(RegionId(i as u32)).0] += q;
        }
        super::metrics::most_likely(&mass)
    };
    for walk in walks {
        let start_level = b.region_level(walk.start_region).0;
        let arrival = walk.poses.len().saturating_sub(1);
        for &(level, pose) in &walk.poses[..arrival] {
            let building = b.belief(&params, level, &pose, Some(walk.start_region));
            let scenario = &b.levels()[level].scenario;
            let last_here = (level == start_level).then(|| b.region_level(walk.start_region).1);
            let mut level_only = vec![0.0; n];
            for r in &scenario.belief(&pose, last_here).regions {
                level_only[b.global_region(level, r.region).index()] = r.probability;
            }
            // Ranked by path length alone: the nearest region first.
            let nearest: Vec<f64> = building
                .regions
                .iter()
                .map(|r| match r.path_length_m {
                    Some(l) if r.region != walk.start_region => 1.0 / (1.0 + l),
                    _ => 0.0,
                })
                .collect();
            let predictions: [Vec<f64>; 4] = [
                building.regions.iter().map(|r| r.probability).collect(),
                level_only,
                nearest,
                b.priors().prior(Some(walk.start_region)).to_vec(),
            ];
            let mut slices = vec!["building".to_owned(), format!("level {}", b.levels()[level].name)];
            slices.push(if walk.cross_level { "cross-level walks".into() } else { "same-level walks".into() });
            if walk.cross_level && level == start_level {
                slices.push("cross-level walks, before the ride".into());
            }
            let truth = walk.goal_region.index();
            let truth_level = b.region_level(walk.goal_region).0;
            for (method, p) in METHODS.iter().zip(&predictions) {
                let per = scores.entry(method).or_default();
                let right = level_of(p) == Some(truth_level);
                let levels = levels_right.entry(method).or_default();
                for slice in &slices {
                    per.entry(slice.clone()).or_default().add(p, truth, k, |a, t| distances[a][t]);
                    let (n, r) = levels.entry(slice.clone()).or_default();
                    *n += 1;
                    *r += u64::from(right);
                }
            }
        }
    }
    BuildingReport {
        walks: walks.len(),
        cross_level_walks: walks.iter().filter(|w| w.cross_level).count(),
        skipped,
        regions: n,
        scores: scores
            .into_iter()
            .map(|(m, per)| (m.to_owned(), per.into_iter().map(|(s, score)| (s, score.summary())).collect()))
            .collect(),
        level_accuracy: levels_right
            .into_iter()
            .map(|(m, per)| {
                (m.to_owned(), per.into_iter().map(|(s, (n, r))| (s, r as f64 / n.max(1) as f64)).collect())
            })
            .collect(),
    }
}
