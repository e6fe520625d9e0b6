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
    let table = Table { map, scenario, people, objective: "eq9", candidates: scenario.placement_candidates().len() };
    time_rounds(&table, robot_counts, budget, min_runs, |robots| {
        std::hint::black_box(scenario.place(&people_in, robots));
    })
}

/// What a row of part 6 is about.
struct Table<'a> {
    map: &'a str,
    scenario: &'a Scenario,
    people: usize,
    objective: &'static str,
    candidates: usize,
}

/// Times `round` for each robot count (robots at random points of the floor, the same
/// for both objectives), repeating it until `budget` has passed (at least `min_runs` times).
fn time_rounds(
    table: &Table<'_>,
    robot_counts: &[usize],
    budget: Duration,
    min_runs: usize,
    round: impl Fn(&[Point2<f64>]),
) -> Vec<PlacementReport> {
    let (lo, hi) = table.scenario.grid.bounds();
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
                round(&robots);
                ms.push(t.elapsed().as_secs_f64() * 1e3);
            }
            PlacementReport {
                objective: table.objective,
                map: table.map.to_string(),
                regions: table.scenario.regions.len(),
                people: table.people,
                robots: n,
                candidates: table.candidates,
                runs: ms.len(),
                ms: median(&mut ms),
            }
        })
        .collect()
}

/// Times the latency objective ([`foresight_core::placement::place_for_latency`]) on the
/// same people: each walking at 1 m/s towards their belief's most likely regions, the
/// forecast the engine makes of a walking person ([`foresight_core::placement::ArrivalForecast::toward`]).
pub fn bench_latency_placement(
    map: &str,
    scenario: &Scenario,
    people: usize,
    robot_counts: &[usize],
    budget: Duration,
    min_runs: usize,
) -> Vec<PlacementReport> {
    use foresight_core::placement::{place_for_latency, ArrivalForecast, LatencySettings};
    let poses = random_poses(scenario, people, 7);
    let forecasts: Vec<ArrivalForecast> = poses
        .iter()
        .map(|p| ArrivalForecast::toward(p.position(), &scenario.belief(p, None), 0.0, 1.0, true, scenario))
        .collect();
    // The region table is built once per scenario, before the first timed round.
    std::hint::black_box(scenario.region_distances());
    let settings = LatencySettings::default();
    let table = Table { map, scenario, people, objective: "latency", candidates: 0 };
    time_rounds(&table, robot_counts, budget, min_runs, |robots| {
        std::hint::black_box(place_for_latency(&forecasts, robots, scenario, &settings));
    })
}
