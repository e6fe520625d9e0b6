//! The trajectory-based baseline [6] (docs/method.md §7): no interactions, no orientation,
//! only where people walked before. Per destination region, a first-order Markov chain
//! over coarse cells learned from training trajectories that end there; the posterior
//! over destinations given the observed prefix is
//! P(D | c_0..c_t) ∝ P(D) · P(c_0 | D) · Π_k P(c_{k+1} | c_k, D),
//! every factor add-β smoothed so that an unseen move or destination is unlikely, not
//! impossible.

use super::{FloorPredictor, Method};
use crate::floor::{Floor, GoalKind};
use foresight_core::geometry::Pose;
use foresight_core::trajectory::Trajectory;
use nalgebra::Point2;
use std::collections::HashMap;

/// Moves are clamped to this many coarse cells in each axis (25 possible moves).
const REACH: i64 = 2;
const MOVES: usize = ((2 * REACH + 1) * (2 * REACH + 1)) as usize;

/// Parameters of the chains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HmmSettings {
    /// Side of a coarse cell, metres (one pose per second at 1 m/s moves about one cell).
    pub cell_m: f64,
    /// Add-β smoothing of the moves out of a cell.
    pub beta_move: f64,
    /// Add-β smoothing of the first cell.
    pub beta_start: f64,
    /// Add-β smoothing of the destination frequencies.
    pub beta_destination: f64,
}

impl Default for HmmSettings {
    fn default() -> Self {
        Self { cell_m: 1.0, beta_move: 0.1, beta_start: 0.1, beta_destination: 1.0 }
    }
}

/// Coarse-cell Markov chains, one per destination.
#[derive(Debug, Clone)]
pub struct MarkovChains {
    settings: HmmSettings,
    origin: Point2<f64>,
    /// Number of coarse cells covering the map (for the start smoothing).
    cells: usize,
    destinations: usize,
    /// Per destination: trajectories that ended there.
    ends: Vec<u64>,
    /// Per destination: first-cell counts.
    starts: Vec<HashMap<(i64, i64), u64>>,
    /// Per destination: per cell, move counts.
    moves: Vec<HashMap<(i64, i64), [u64; MOVES]>>,
    total: u64,
}

impl MarkovChains {
    /// Learns from `(positions, destination)` pairs over a map spanning `lo`–`hi`.
    pub fn train<'a>(
        settings: HmmSettings,
        lo: Point2<f64>,
        hi: Point2<f64>,
        destinations: usize,
        data: impl IntoIterator<Item = (&'a [Point2<f64>], usize)>,
    ) -> Self {
        let span = (hi - lo) / settings.cell_m;
        let cells = (span.x.ceil().max(1.0) * span.y.ceil().max(1.0)) as usize;
        let mut m = Self {
            settings,
            origin: lo,
            cells,
            destinations,
            ends: vec![0; destinations],
            starts: vec![HashMap::new(); destinations],
            moves: vec![HashMap::new(); destinations],
            total: 0,
        };
        for (positions, d) in data {
            if positions.is_empty() || d >= destinations {
                continue;
            }
            m.total += 1;
            m.ends[d] += 1;
            let cs: Vec<(i64, i64)> = positions.iter().map(|p| m.cell(*p)).collect();
            *m.starts[d].entry(cs[0]).or_default() += 1;
            for w in cs.windows(2) {
                m.moves[d].entry(w[0]).or_insert([0; MOVES])[move_index(w[0], w[1])] += 1;
            }
        }
        m
    }

    fn cell(&self, p: Point2<f64>) -> (i64, i64) {
        let v = (p - self.origin) / self.settings.cell_m;
        (v.x.floor() as i64, v.y.floor() as i64)
    }

    /// log P(D) + log P(c_0 | D) for every destination.
    fn start_log(&self, c: (i64, i64)) -> Vec<f64> {
        let s = &self.settings;
        (0..self.destinations)
            .map(|d| {
                let prior = (self.ends[d] as f64 + s.beta_destination)
                    / (self.total as f64 + s.beta_destination * self.destinations as f64);
                let n0 = self.starts[d].get(&c).copied().unwrap_or(0) as f64;
                let first = (n0 + s.beta_start) / (self.ends[d] as f64 + s.beta_start * self.cells as f64);
                prior.ln() + first.ln()
            })
            .collect()
    }

    /// log P(c_{k+1} | c_k, D) for destination `d`.
    fn move_log(&self, d: usize, from: (i64, i64), to: (i64, i64)) -> f64 {
        let b = self.settings.beta_move;
        let (n, row) = match self.moves[d].get(&from) {
            Some(row) => (row[move_index(from, to)] as f64, row.iter().sum::<u64>() as f64),
            None => (0.0, 0.0),
        };
        ((n + b) / (row + b * MOVES as f64)).ln()
    }

    /// The posterior over destinations after each prefix of `positions`.
    pub fn posteriors(&self, positions: &[Point2<f64>]) -> Vec<Vec<f64>> {
        let mut out = Vec::with_capacity(positions.len());
        let mut log: Vec<f64> = Vec::new();
        let mut prev: Option<(i64, i64)> = None;
        for p in positions {
            let c = self.cell(*p);
            match prev {
                None => log = self.start_log(c),
                Some(from) => {
                    for (d, l) in log.iter_mut().enumerate() {
                        *l += self.move_log(d, from, c);
                    }
                }
            }
            prev = Some(c);
            out.push(softmax(&log));
        }
        out
    }
}

fn move_index(from: (i64, i64), to: (i64, i64)) -> usize {
    let dx = (to.0 - from.0).clamp(-REACH, REACH) + REACH;
    let dy = (to.1 - from.1).clamp(-REACH, REACH) + REACH;
    (dy * (2 * REACH + 1) + dx) as usize
}

fn softmax(log: &[f64]) -> Vec<f64> {
    let max = log.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let e: Vec<f64> = log.iter().map(|l| (l - max).exp()).collect();
    let s: f64 = e.iter().sum();
    e.into_iter().map(|x| x / s).collect()
}

/// `trajectory-hmm`: destinations are the activity regions; trained per floor on the
/// observed positions of the training trajectories.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TrajectoryHmm {
    pub settings: HmmSettings,
}

impl Method for TrajectoryHmm {
    fn name(&self) -> &str {
        "trajectory-hmm"
    }
    fn goals(&self) -> GoalKind {
        GoalKind::Regions
    }
    fn prepare<'f>(&self, floor: &'f Floor, training: &[Trajectory]) -> Box<dyn FloorPredictor + 'f> {
        let s = &floor.scenario;
        let (lo, hi) = s.grid.bounds();
        let data: Vec<(Vec<Point2<f64>>, usize)> = training
            .iter()
            .map(|t| {
                let ps = t.observations().iter().map(Pose::position).collect();
                (ps, s.region_of_object_index(t.goal_object).index())
            })
            .collect();
        let chains =
            MarkovChains::train(self.settings, lo, hi, s.regions.len(), data.iter().map(|(p, d)| (p.as_slice(), *d)));
        Box::new(Prepared { chains })
    }
}

struct Prepared {
    chains: MarkovChains,
}

impl FloorPredictor for Prepared {
    fn predict(&self, _start_object: Option<usize>, observations: &[Pose]) -> Vec<Vec<f64>> {
        let ps: Vec<Point2<f64>> = observations.iter().map(Pose::position).collect();
        self.chains.posteriors(&ps)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(x0: f64, x1: f64) -> Vec<Point2<f64>> {
        let n = (x1 - x0).abs().round() as usize;
        (0..=n).map(|i| Point2::new(x0 + (x1 - x0) * i as f64 / n as f64, 0.5)).collect()
    }

    #[test]
    fn moves_are_clamped_into_the_window() {
        assert_eq!(move_index((0, 0), (0, 0)), 12);
        assert_eq!(move_index((0, 0), (9, -9)), move_index((0, 0), (2, -2)));
    }

    #[test]
    fn posterior_favours_the_learned_direction() {
        // A 20 m corridor: destination 0 at the left end, 1 at the right end. Training
        // walks start in the middle; a walk to the right is recognised after one step.
        let lo = Point2::new(0.0, 0.0);
        let hi = Point2::new(20.0, 1.0);
        let left = line(10.0, 1.0);
        let right = line(10.0, 19.0);
        let data = vec![(left.as_slice(), 0), (right.as_slice(), 1)];
        let m = MarkovChains::train(HmmSettings::default(), lo, hi, 2, data);
        let post = m.posteriors(&line(10.0, 15.0));
        assert!((post[0][0] - 0.5).abs() < 1e-12, "the shared start says nothing");
        assert!(post[1..].iter().all(|p| p[1] > 0.9), "{post:?}");
    }

    /// Destinations reached from disjoint starts are trivially separable: trained on those
    /// walks, the baseline is right at every prediction of the same walks.
    #[test]
    fn trivially_separable_destinations_score_one() {
        use crate::metrics::{top_k, Score};
        use crate::walk::shortest_trajectory;
        // Regions: bed (x 1), cup (x 12), bottle (x 18), toilet (x 29). People at the cup go
        // to the bed, people at the bottle to the toilet.
        let floor = crate::testutil::corridor(&[("bed", 1.0), ("cup", 12.0), ("bottle", 18.0), ("toilet", 29.0)]);
        let walks: Vec<Trajectory> = [(1, 0), (2, 3)]
            .iter()
            .map(|&(a, b)| shortest_trajectory(&floor, format!("{a}-{b}"), a, b).unwrap())
            .collect();
        let training: Vec<Trajectory> = walks.iter().cycle().take(6).cloned().collect();
        let p = TrajectoryHmm::default().prepare(&floor, &training);
        let mut score = Score::default();
        for t in &walks {
            let truth = floor.truth(GoalKind::Regions, t.goal_object);
            for pr in p.predict(t.start_object, &t.observations()) {
                score.add(&pr, truth, top_k(4), |a, b| floor.goal_distance(GoalKind::Regions, a, b));
            }
        }
        let s = score.summary();
        assert!(s.predictions >= 20, "{s:?}");
        assert_eq!((s.accuracy, s.top5, s.distance_m), (1.0, 1.0, 0.0));
    }
}
