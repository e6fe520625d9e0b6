//! False observations (Fig. 8): with probability p an update sees a random pose instead of
//! the true one — a uniformly random free position with a uniformly random orientation.
//!
//! The paper draws "a random visible pose"; with a person always visible (its setting) a
//! random free position is the same thing.

use super::floor::Floor;
use foresight_core::geometry::Pose;
use rand::Rng;

/// Replaces each observation with a random one with probability `p`.
pub(crate) fn with_false_observations<R: Rng>(floor: &Floor, observations: &[Pose], p: f64, rng: &mut R) -> Vec<Pose> {
    let g = &floor.scenario.grid;
    let free = floor.free_cells();
    observations
        .iter()
        .map(|&o| {
            // Draw both numbers always, so that the stream does not depend on earlier outcomes.
            let flip = rng.random_bool(p.clamp(0.0, 1.0));
            let cell = free[rng.random_range(0..free.len())];
            let jitter = (rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5));
            let theta = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
            if flip {
                let c = g.center(cell);
                Pose::new(c.x + jitter.0 * g.resolution(), c.y + jitter.1 * g.resolution(), theta)
            } else {
                o
            }
        })
        .collect()
}
