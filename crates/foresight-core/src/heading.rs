//! Where θ_opt points (docs/method.md §4): the direction the heading term compares the
//! person's heading with.
//!
//! The paper's reading, [`HeadingTerm::PathLookahead`], is the point 1 m ahead along "the"
//! shortest path. On an 8-connected grid many shortest paths tie (every mix of straight
//! and diagonal moves in open space), and the one a walk takes depends on the order it
//! tries its moves: on the real maps two valid shortest paths give heading errors up to
//! 0.67 rad apart for the same pose. [`HeadingTerm::SightRing`] depends on the distance
//! field only: of the cells `lookahead_m` away from the person and in their line of sight,
//! the one with the shortest path to the goal, and the mean direction of all such cells
//! when several tie.

use crate::field::{DistanceField, FreeIndex};
use crate::grid::{Cell, OccupancyGrid};

/// Which direction the heading term measures against.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum HeadingTerm {
    /// The point `lookahead_m` along the shortest path the field's walk takes (the
    /// paper's reading; the Table 1 reproduction).
    #[default]
    PathLookahead,
    /// Towards the cells `lookahead_m` away, in line of sight, nearest the goal by path
    /// length: independent of how shortest paths tie.
    SightRing,
}

/// The cells at `radius_m` around `start` that a straight line from it reaches through
/// free cells only, with their direction from `start`: the same for every goal, so a
/// belief computes it once per pose.
pub(crate) fn sight_ring(grid: &OccupancyGrid, start: Cell, radius_m: f64) -> Vec<(Cell, f64)> {
    let r = radius_m / grid.resolution();
    let samples = ((std::f64::consts::TAU * r).ceil() as usize).clamp(16, 64);
    let mut ring: Vec<(Cell, f64)> = Vec::with_capacity(samples);
    for k in 0..samples {
        let a = std::f64::consts::TAU * k as f64 / samples as f64;
        let (dx, dy) = ((r * a.cos()).round() as i64, (r * a.sin()).round() as i64);
        let Some(c) = grid.offset(start, dx, dy) else { continue };
        if ring.iter().any(|&(q, _)| q == c) || !in_sight(grid, start, dx, dy) {
            continue;
        }
        ring.push((c, (dy as f64).atan2(dx as f64)));
    }
    ring
}

/// Whether every cell on the line from `start` to `start + (dx, dy)` is free (the cells a
/// supercover line of that segment visits, sampled at half a cell).
fn in_sight(grid: &OccupancyGrid, start: Cell, dx: i64, dy: i64) -> bool {
    let steps = 2 * dx.abs().max(dy.abs());
    (0..=steps).all(|s| {
        let t = s as f64 / steps.max(1) as f64;
        let (x, y) = ((dx as f64 * t).round() as i64, (dy as f64 * t).round() as i64);
        grid.offset(start, x, y).is_some_and(|c| grid.is_free(c))
    })
}

/// The direction (radians) from the person towards the goal of `field` by the sight
/// ring: the mean direction of the ring cells with the shortest path to the goal. `None`
/// when no ring cell reaches the goal.
pub(crate) fn ring_direction(field: &DistanceField, index: &FreeIndex, ring: &[(Cell, f64)]) -> Option<f64> {
    let lengths: Vec<Option<f64>> = ring.iter().map(|&(c, _)| field.distance(index, c)).collect();
    let best = lengths.iter().flatten().copied().min_by(f64::total_cmp)?;
    // Ties by value: the field's lengths are sums of the same two step lengths.
    let tied = || ring.iter().zip(&lengths).filter(|(_, l)| l.is_some_and(|l| l <= best + 1e-9));
    let (s, c) = tied().fold((0.0, 0.0), |(s, c), ((_, a), _)| (s + a.sin(), c + a.cos()));
    Some(if s == 0.0 && c == 0.0 { tied().next()?.0 .1 } else { s.atan2(c) })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{CellState, OccupancyGrid};
    use nalgebra::Point2;

    /// An open 8 m × 8 m room at 0.1 m.
    fn open_room() -> OccupancyGrid {
        OccupancyGrid::new(80, 80, 0.1, Point2::new(0.0, 0.0), &vec![CellState::Free; 80 * 80], 0.0).unwrap()
    }

    /// θ_opt from `start` to `goal` (columns, rows) by the walk and by the ring.
    fn directions(grid: &OccupancyGrid, start: (usize, usize), goal: (usize, usize)) -> (f64, f64) {
        let index = FreeIndex::new(grid);
        let (s, g) = (grid.cell(start.0, start.1), grid.cell(goal.0, goal.1));
        let field = DistanceField::compute(grid, &index, g);
        let ahead = field.lookahead_point(grid, &index, s, 1.0).unwrap();
        let here = grid.center(s);
        let ring = ring_direction(&field, &index, &sight_ring(grid, s, 1.0)).unwrap();
        ((ahead.y - here.y).atan2(ahead.x - here.x), ring)
    }

    #[test]
    fn the_sight_ring_follows_the_rooms_symmetries_and_the_straight_line() {
        // A goal 6 m east and 2 m north (18.4°): every mix of east and north-east moves is
        // a shortest path. Its transpose (2 m east, 6 m north) must give 90° minus it, its
        // mirror (6 m east, 2 m south) minus it: the room is symmetric, so a direction that
        // depends on the field alone is too.
        let grid = open_room();
        let (path, ring) = directions(&grid, (10, 30), (70, 50));
        let (path_t, ring_t) = directions(&grid, (30, 10), (50, 70));
        let (_, ring_m) = directions(&grid, (10, 50), (70, 30));
        let right = std::f64::consts::FRAC_PI_2;
        assert!((ring + ring_t - right).abs() < 1e-9, "ring {ring} vs transposed {ring_t}");
        assert!((ring + ring_m).abs() < 1e-9, "ring {ring} vs mirrored {ring_m}");
        // Between the extreme shortest paths (0 and 45°), and nearer the straight line to
        // the goal than the walk, which takes its straight moves first.
        assert!((0.0..=std::f64::consts::FRAC_PI_4).contains(&ring), "{ring}");
        let line = 2f64.atan2(6.0);
        assert!((ring - line).abs() < (path - line).abs(), "ring {ring}, walk {path} ({path_t}), line {line}");
    }

    #[test]
    fn walls_block_the_sight_ring() {
        // A wall one cell east of the start, ten cells tall: the cells behind it are hidden.
        let mut states = vec![CellState::Free; 40 * 40];
        for y in 15..25 {
            states[y * 40 + 21] = CellState::Occupied;
        }
        let grid = OccupancyGrid::new(40, 40, 0.1, Point2::new(0.0, 0.0), &states, 0.0).unwrap();
        let ring = sight_ring(&grid, grid.cell(20, 20), 1.0);
        assert!(ring.len() >= 16);
        assert!(ring.iter().all(|(c, _)| grid.col_row(*c) != (30, 20)), "due east is hidden");
        assert!(ring.iter().any(|(c, _)| grid.col_row(*c) == (10, 20)), "due west is in sight");
    }
}
