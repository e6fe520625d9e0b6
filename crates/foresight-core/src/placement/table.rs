//! The candidates × goals distances of a site, computed once and read by every
//! placement round.

use crate::pages::PageBuffer;
use nalgebra::Point2;

/// Distances from every candidate to every goal, candidate-major (one candidate's
/// distances contiguous: every evaluation of a candidate reads them together).
///
/// Why a table: candidates and goals are fixed for a site, so the distances are too; a
/// scenario computes them once ([`crate::scenario::Scenario::place`]) instead of in
/// every round. On the 10,000 m² benchmark floor (13,745 candidates, 500 regions) the
/// table was most of a 100-robot round.
#[derive(Debug, Clone)]
pub(crate) struct DistanceTable {
    goals: usize,
    d: PageBuffer<f64>,
}

impl DistanceTable {
    /// `dist(x, goal)` for every candidate `x` and every goal `0..goals`: Euclidean in
    /// the paper, geodesic as an option.
    pub fn new(candidates: &[Point2<f64>], goals: usize, dist: impl Fn(Point2<f64>, usize) -> f64) -> Self {
        let mut d = PageBuffer::filled(candidates.len() * goals, 0.0);
        if goals > 0 {
            for (row, &x) in d.chunks_exact_mut(goals).zip(candidates) {
                for (g, slot) in row.iter_mut().enumerate() {
                    *slot = dist(x, g);
                }
            }
        }
        Self { goals, d }
    }

    /// Number of goals (columns).
    pub fn goals(&self) -> usize {
        self.goals
    }

    /// Distances from candidate `c` to every goal.
    pub(super) fn row(&self, c: usize) -> &[f64] {
        &self.d[c * self.goals..(c + 1) * self.goals]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_candidates_distances_in_goal_order() {
        let goals = [Point2::new(0.0, 0.0), Point2::new(10.0, 0.0), Point2::new(4.0, 3.0)];
        let candidates = [Point2::new(0.0, 0.0), Point2::new(9.0, 0.0)];
        let t = DistanceTable::new(&candidates, goals.len(), |x, g| nalgebra::distance(&x, &goals[g]));
        assert_eq!(t.goals(), 3);
        assert_eq!(t.row(0), &[0.0, 10.0, 5.0]);
        assert_eq!(t.row(1)[..2], [9.0, 1.0]);
        assert!((t.row(1)[2] - 34f64.sqrt()).abs() < 1e-15);
    }
}
