//! Forward A* on the grid: the paper's per-update search, kept as the reference
//! implementation that the distance fields are tested and benchmarked against.

use super::grid::{Cell, OccupancyGrid};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Octile distance between two cells in metres: admissible and consistent for
/// 8-connected moves with costs `resolution` and `√2·resolution`.
fn octile(grid: &OccupancyGrid, a: Cell, b: Cell) -> f64 {
    let (ac, ar) = grid.col_row(a);
    let (bc, br) = grid.col_row(b);
    let dx = ac.abs_diff(bc) as f64;
    let dy = ar.abs_diff(br) as f64;
    grid.resolution() * (dx.max(dy) + (std::f64::consts::SQRT_2 - 1.0) * dx.min(dy))
}

/// Shortest path from `start` to `goal`: its cost in metres and its cells (both ends
/// included), or `None` when either is blocked or no path exists.
pub fn astar(grid: &OccupancyGrid, start: Cell, goal: Cell) -> Option<(f64, Vec<Cell>)> {
    if !grid.is_free(start) || !grid.is_free(goal) {
        return None;
    }
    let mut g = vec![f64::INFINITY; grid.len()];
    let mut parent = vec![usize::MAX; grid.len()];
    let mut closed = vec![false; grid.len()];
    search(grid, start, goal, Cells { g: &mut g, parent: &mut parent, closed: &mut closed }, |_| {})
}

/// [`astar`] with its per-cell arrays kept between searches: a caller that searches often
/// (the building day's robots, every round) pays for the cells a search touches, not for
/// zeroing arrays the size of the grid each time. The same search, so the same paths.
#[derive(Debug, Default)]
pub struct AStar {
    g: Vec<f64>,
    parent: Vec<usize>,
    closed: Vec<bool>,
    touched: Vec<Cell>,
}

impl AStar {
    /// [`astar`] on `grid` (any grid: the arrays grow to the largest searched).
    pub fn search(&mut self, grid: &OccupancyGrid, start: Cell, goal: Cell) -> Option<(f64, Vec<Cell>)> {
        if !grid.is_free(start) || !grid.is_free(goal) {
            return None;
        }
        if self.g.len() < grid.len() {
            self.g.resize(grid.len(), f64::INFINITY);
            self.parent.resize(grid.len(), usize::MAX);
            self.closed.resize(grid.len(), false);
        }
        let touched = &mut self.touched;
        let cells = Cells { g: &mut self.g, parent: &mut self.parent, closed: &mut self.closed };
        let found = search(grid, start, goal, cells, |c| touched.push(c));
        for c in self.touched.drain(..) {
            (self.g[c], self.parent[c], self.closed[c]) = (f64::INFINITY, usize::MAX, false);
        }
        found
    }
}

/// The search's per-cell state: cost so far, parent, settled.
struct Cells<'a> {
    g: &'a mut [f64],
    parent: &'a mut [usize],
    closed: &'a mut [bool],
}

/// The A* loop, telling `touch` every cell whose state it writes.
fn search(
    grid: &OccupancyGrid,
    start: Cell,
    goal: Cell,
    cells: Cells<'_>,
    mut touch: impl FnMut(Cell),
) -> Option<(f64, Vec<Cell>)> {
    let Cells { g, parent, closed } = cells;
    let mut open = BinaryHeap::new();
    g[start] = 0.0;
    touch(start);
    open.push((Reverse(octile(grid, start, goal).to_bits()), start));
    while let Some((_, c)) = open.pop() {
        if closed[c] {
            continue;
        }
        closed[c] = true;
        if c == goal {
            let mut path = vec![goal];
            let mut p = goal;
            while p != start {
                p = parent[p];
                path.push(p);
            }
            path.reverse();
            return Some((g[goal], path));
        }
        for (n, cost) in grid.neighbors(c) {
            let ng = g[c] + cost;
            if ng < g[n] {
                g[n] = ng;
                parent[n] = c;
                touch(n);
                open.push((Reverse((ng + octile(grid, n, goal)).to_bits()), n));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::CellState;
    use nalgebra::Point2;

    #[test]
    fn a_kept_search_finds_the_paths_of_a_fresh_one_on_any_grid() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let mut kept = AStar::default();
        for size in [(30usize, 20usize), (12, 40), (30, 20)] {
            let states: Vec<CellState> = (0..size.0 * size.1)
                .map(|_| if rng.random_bool(0.25) { CellState::Occupied } else { CellState::Free })
                .collect();
            let grid = OccupancyGrid::new(size.0, size.1, 0.1, Point2::new(0.0, 0.0), &states, 0.0).unwrap();
            for _ in 0..50 {
                let (a, b) = (rng.random_range(0..grid.len()), rng.random_range(0..grid.len()));
                assert_eq!(kept.search(&grid, a, b), astar(&grid, a, b), "{size:?}: {a} → {b}");
            }
        }
    }
}
