//! Part 1: one belief update, (a) by distance-field lookups ([`Scenario::belief`]) and
//! (b) the paper's way, one forward A* per region per update, on the same poses.

use super::{median, BeliefUpdateReport};
use foresight_core::astar::astar;
use foresight_core::belief::{Belief, PathObservation};
use foresight_core::field::lookahead_along;
use foresight_core::geometry::Pose;
use foresight_core::grid::Cell;
use foresight_core::regions::RegionId;
use foresight_core::scenario::Scenario;
use rand::{Rng, SeedableRng};
use std::time::{Duration, Instant};

/// `n` poses on free cells (uniform over the free cells) with uniform headings, from a
/// fixed seed: the same people for every method and every run.
pub fn random_poses(scenario: &Scenario, n: usize, seed: u64) -> Vec<Pose> {
    let free: Vec<Cell> = scenario.grid.free_cells().collect();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let p = scenario.grid.center(free[rng.random_range(0..free.len())]);
            Pose::new(p.x, p.y, rng.random_range(-std::f64::consts::PI..std::f64::consts::PI))
        })
        .collect()
}

/// L and Δa for every region by forward A* from the person's cell to each region's goal
/// cell, θ_opt by walking the A* path with the same look-ahead rule as
/// [`foresight_core::field::DistanceField::lookahead_point`] (§8).
pub(crate) fn observe_by_astar(scenario: &Scenario, pose: &Pose) -> Vec<Option<PathObservation>> {
    let start = scenario.start_cell(pose.position());
    let grid = &scenario.grid;
    (0..scenario.regions.len())
        .map(|r| {
            let start = start?;
            let goal = scenario.goal_cell(RegionId(r as u32))?;
            let (length_m, path) = astar(grid, start, goal)?;
            let heading_error_rad = if start == goal {
                0.0
            } else {
                pose.heading_error_to(grid.center(lookahead_along(grid, &path, scenario.settings.lookahead_m)))
            };
            Some(PathObservation { length_m, heading_error_rad })
        })
        .collect()
}

/// The paper's belief update: A* per region, then Eq. 6 and 8 as in [`Scenario::belief`].
pub(crate) fn belief_by_astar(scenario: &Scenario, pose: &Pose) -> Belief {
    Belief::from_parts(scenario.prior(None), &observe_by_astar(scenario, pose))
}

/// Times both methods on `poses`. (b) runs over as many of them as fit in `astar_budget`
/// (at least `min_astar_poses`); (a) over all of them, each once, and the first updates
/// of (a) are compared with (b): the same updates. Each pose is timed once because that
/// is the service's case (a new pose per belief, over hundreds of megabytes of fields:
/// nothing of the last update is still cached); repeating the same few poses would
/// time warm caches instead.
pub fn bench_belief_update(
    map: &str,
    scenario: &Scenario,
    poses: &[Pose],
    astar_budget: Duration,
    min_astar_poses: usize,
) -> BeliefUpdateReport {
    let mut astar_ns = Vec::new();
    let mut astar_beliefs = Vec::new();
    let t0 = Instant::now();
    for (i, pose) in poses.iter().enumerate() {
        if i >= min_astar_poses && t0.elapsed() > astar_budget {
            break;
        }
        let t = Instant::now();
        let b = std::hint::black_box(belief_by_astar(scenario, pose));
        astar_ns.push(t.elapsed().as_nanos() as f64);
        astar_beliefs.push(b);
    }
    let used = astar_beliefs.len();
    let mut field_ns = Vec::new();
    let mut field_beliefs = Vec::new();
    for (i, pose) in poses.iter().enumerate() {
        let t = Instant::now();
        let b = std::hint::black_box(scenario.belief(pose, None));
        field_ns.push(t.elapsed().as_nanos() as f64);
        if i < used {
            field_beliefs.push(b);
        }
    }
    let tolerance = scenario.field_tolerance_m();
    let mut max_diff: f64 = 0.0;
    let mut agree = true;
    let mut heading_diffs = 0usize;
    let mut compared = 0usize;
    for (a, b) in field_beliefs.iter().zip(&astar_beliefs) {
        for (ra, rb) in a.regions.iter().zip(&b.regions) {
            match (ra.path_length_m, rb.path_length_m) {
                (None, None) => {}
                (Some(x), Some(y)) => {
                    compared += 1;
                    max_diff = max_diff.max((x - y).abs());
                    agree &= (x - y).abs() <= tolerance;
                    // Equal-length paths may bend differently: θ_opt is then allowed to differ.
                    if (ra.heading_error_rad.unwrap() - rb.heading_error_rad.unwrap()).abs() > 1e-6 {
                        heading_diffs += 1;
                    }
                }
                _ => agree = false,
            }
        }
    }
    let field = median(&mut field_ns);
    let astar = median(&mut astar_ns);
    BeliefUpdateReport {
        map: map.to_string(),
        cells: scenario.grid.len(),
        free_cells: scenario.free_index().free_count(),
        regions: scenario.regions.len(),
        poses: used,
        field_poses: poses.len(),
        field_ns: field,
        astar_ns: astar,
        ratio: astar / field,
        lengths_agree: agree,
        paths_compared: compared,
        max_length_diff_m: max_diff,
        length_tolerance_m: tolerance,
        heading_differs_fraction: if compared == 0 { 0.0 } else { heading_diffs as f64 / compared as f64 },
    }
}
