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
    let mut open = BinaryHeap::new();
    g[start] = 0.0;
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
                open.push((Reverse((ng + octile(grid, n, goal)).to_bits()), n));
            }
        }
    }
    None
}
