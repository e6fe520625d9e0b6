//! Part 6: one coordinated placement round (Eq. 9 for every candidate, greedy over
//! robots) for many people on a large floor.

use super::belief::random_poses;
use super::{median, PlacementReport};
use foresight_core::belief::Belief;
use foresight_core::scenario::Scenario;
use nalgebra::Point2;
use rand::{Rng, SeedableRng};
use std::time::{Duration, Instant};

/// Times [`Scenario::place`] for `people` people (beliefs from random poses) and each
/// robot count, repeating each until `budget` has passed (at least `min_runs` times).
pub fn bench_placement(
    map: &str,
    scenario: &Scenario,
    people: usize,
    robot_counts: &[usize],
    budget: Duration,
    min_runs: usize,
) -> Vec<PlacementReport> {
    let poses = random_poses(scenario, people, 7);
    let beliefs: Vec<Belief> = poses.iter().map(|p| scenario.belief(p, None)).collect();
    let people_in: Vec<(Point2<f64>, &Belief)> = poses.iter().map(|p| p.position()).zip(&beliefs).collect();
    let (lo, hi) = scenario.grid.bounds();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    robot_counts
        .iter()
        .map(|&n| {
            let robots: Vec<Point2<f64>> =
                (0..n).map(|_| Point2::new(rng.random_range(lo.x..hi.x), rng.random_range(lo.y..hi.y))).collect();
            let mut ms = Vec::new();
            let t0 = Instant::now();
            while ms.len() < min_runs.max(1) || t0.elapsed() < budget {
                let t = Instant::now();
                std::hint::black_box(scenario.place(&people_in, &robots));
                ms.push(t.elapsed().as_secs_f64() * 1e3);
            }
            PlacementReport {
                map: map.to_string(),
                regions: scenario.regions.len(),
                people,
                robots: n,
                candidates: scenario.placement_candidates().len(),
                runs: ms.len(),
                ms: median(&mut ms),
            }
        })
        .collect()
}
