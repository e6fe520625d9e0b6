//! Distance fields: one reverse Dijkstra search per region goal cell, computed once on the
//! static map, so that path length L and heading θ_opt (Eq. 6) become lookups (§4, §8).
//!
//! The grid graph is undirected (every move costs the same both ways and the corner rule
//! is symmetric), so the distance *to* the goal from every cell equals the distance *from*
//! the goal: one Dijkstra from the goal answers every start cell. [`super::astar`] is the
//! per-query reference these fields are tested against.

use super::grid::{Cell, OccupancyGrid};
use nalgebra::Point2;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Maps grid cells to dense indices over the free cells only, so fields store nothing
/// for walls and furniture. Shared by all fields of a scenario.
#[derive(Debug, Clone)]
pub struct FreeIndex {
    compact: Vec<u32>,
}

const NOT_FREE: u32 = u32::MAX;

impl FreeIndex {
    pub fn new(grid: &OccupancyGrid) -> Self {
        let mut next = 0u32;
        let compact = (0..grid.len())
            .map(|c| {
                if grid.is_free(c) {
                    next += 1;
                    next - 1
                } else {
                    NOT_FREE
                }
            })
            .collect();
        Self { compact }
    }
    pub fn get(&self, c: Cell) -> Option<usize> {
        let i = self.compact[c];
        (i != NOT_FREE).then_some(i as usize)
    }
    pub fn free_count(&self) -> usize {
        self.compact.iter().filter(|&&i| i != NOT_FREE).count()
    }
}

/// Geodesic distance in metres from every free cell to one goal cell.
#[derive(Debug, Clone)]
pub struct DistanceField {
    goal: Cell,
    /// Per free cell (see [`FreeIndex`]); `f32::INFINITY` where the goal is unreachable.
    dist: Vec<f32>,
}

/// Orders non-negative floats by their bit pattern (valid for finite values ≥ 0).
fn key(d: f64) -> Reverse<u64> {
    Reverse(d.to_bits())
}

impl DistanceField {
    /// Dijkstra from `goal` over the free cells of `grid`. `goal` must be free.
    pub fn compute(grid: &OccupancyGrid, index: &FreeIndex, goal: Cell) -> Self {
        assert!(grid.is_free(goal), "distance field goal must be a free cell");
        let mut dist64 = vec![f64::INFINITY; index.free_count()];
        let mut heap = BinaryHeap::new();
        dist64[index.get(goal).expect("free")] = 0.0;
        heap.push((key(0.0), goal));
        while let Some((Reverse(bits), c)) = heap.pop() {
            let d = f64::from_bits(bits);
            if d > dist64[index.get(c).expect("free")] {
                continue;
            }
            for (n, cost) in grid.neighbors(c) {
                let ni = index.get(n).expect("neighbours are free");
                let nd = d + cost;
                if nd < dist64[ni] {
                    dist64[ni] = nd;
                    heap.push((key(nd), n));
                }
            }
        }
        Self { goal, dist: dist64.into_iter().map(|d| d as f32).collect() }
    }

    pub fn goal(&self) -> Cell {
        self.goal
    }

    /// Path length L in metres from `c` to the goal; `None` when `c` is blocked or the goal
    /// is unreachable from it.
    pub fn distance(&self, index: &FreeIndex, c: Cell) -> Option<f64> {
        let d = self.dist[index.get(c)?];
        d.is_finite().then_some(d as f64)
    }

    /// The next cell on a shortest path from `c` to the goal: the neighbour minimising
    /// move cost + remaining distance (first in move order on ties). `None` at the goal
    /// or when unreachable.
    pub fn next_step(&self, grid: &OccupancyGrid, index: &FreeIndex, c: Cell) -> Option<Cell> {
        if c == self.goal {
            return None;
        }
        self.distance(index, c)?;
        let mut best: Option<(f64, Cell)> = None;
        for (n, cost) in grid.neighbors(c) {
            if let Some(d) = self.distance(index, n) {
                let total = cost + d;
                if best.is_none_or(|(b, _)| total < b - 1e-9) {
                    best = Some((total, n));
                }
            }
        }
        best.map(|(_, n)| n)
    }

    /// The cells of a shortest path from `start` to the goal, both included.
    pub fn path(&self, grid: &OccupancyGrid, index: &FreeIndex, start: Cell) -> Option<Vec<Cell>> {
        self.distance(index, start)?;
        let mut path = vec![start];
        let mut c = start;
        while let Some(n) = self.next_step(grid, index, c) {
            path.push(n);
            c = n;
            if path.len() > grid.len() {
                unreachable!("a shortest path never revisits a cell");
            }
        }
        Some(path)
    }

    /// The point reached by following the shortest path from `start` for `lookahead` metres,
    /// or the goal if it comes first (the target of θ_opt, §8).
    pub fn lookahead_point(
        &self,
        grid: &OccupancyGrid,
        index: &FreeIndex,
        start: Cell,
        lookahead: f64,
    ) -> Option<Point2<f64>> {
        let mut c = start;
        let mut walked = 0.0;
        self.distance(index, start)?;
        while walked + 1e-9 < lookahead {
            match self.next_step(grid, index, c) {
                Some(n) => {
                    walked += nalgebra::distance(&grid.center(c), &grid.center(n));
                    c = n;
                }
                None => break,
            }
        }
        Some(grid.center(c))
    }

    /// Bytes held by this field (for the memory figures of the benchmarks).
    pub fn heap_bytes(&self) -> usize {
        self.dist.len() * std::mem::size_of::<f32>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::astar::astar;
    use crate::core::grid::CellState;
    use proptest::prelude::*;

    fn random_grid(w: usize, h: usize, walls: &[bool]) -> OccupancyGrid {
        let states: Vec<CellState> =
            walls.iter().map(|&b| if b { CellState::Occupied } else { CellState::Free }).collect();
        OccupancyGrid::new(w, h, 0.05, Point2::new(-1.0, 2.0), &states, 0.0).unwrap()
    }

    fn path_cost(grid: &OccupancyGrid, path: &[Cell]) -> f64 {
        path.windows(2)
            .map(|w| {
                let step = grid.neighbors(w[0]).find(|(n, _)| *n == w[1]);
                step.expect("consecutive path cells must be legal moves").1
            })
            .sum()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]
        /// Field value == A* cost for random start/goal pairs on random maps, and
        /// following the field reproduces a path of exactly that cost.
        #[test]
        fn field_matches_astar(
            (w, h, walls) in (3usize..24, 3usize..24).prop_flat_map(|(w, h)| {
                (Just(w), Just(h), proptest::collection::vec(proptest::bool::weighted(0.3), w * h))
            }),
            picks in proptest::collection::vec((0usize..10_000, 0usize..10_000), 4),
        ) {
            let grid = random_grid(w, h, &walls);
            let free: Vec<Cell> = grid.free_cells().collect();
            prop_assume!(free.len() >= 2);
            let index = FreeIndex::new(&grid);
            for (a, b) in picks {
                let (start, goal) = (free[a % free.len()], free[b % free.len()]);
                let field = DistanceField::compute(&grid, &index, goal);
                let reference = astar(&grid, start, goal);
                match (field.distance(&index, start), reference) {
                    (None, None) => {}
                    (Some(d), Some((cost, _))) => {
                        prop_assert!((d - cost).abs() < 1e-4, "field {d} vs A* {cost}");
                        let path = field.path(&grid, &index, start).unwrap();
                        prop_assert_eq!(*path.first().unwrap(), start);
                        prop_assert_eq!(*path.last().unwrap(), goal);
                        prop_assert!((path_cost(&grid, &path) - cost).abs() < 1e-4);
                    }
                    (f, r) => prop_assert!(false, "field {:?} vs A* {:?}", f, r.map(|x| x.0)),
                }
            }
        }
    }

    #[test]
    fn corridor_distance_and_lookahead() {
        // A 1-cell-high corridor of 10 cells at 1 m: distance is the cell count.
        let grid = random_grid(10, 1, &[false; 10]);
        let index = FreeIndex::new(&grid);
        let field = DistanceField::compute(&grid, &index, 9);
        assert!((field.distance(&index, 0).unwrap() - 9.0 * 0.05).abs() < 1e-6);
        let p = field.lookahead_point(&grid, &index, 0, 0.2).unwrap();
        assert!((p - grid.center(4)).norm() < 1e-9, "0.2 m = 4 cells of 0.05 m");
        let p = field.lookahead_point(&grid, &index, 7, 1.0).unwrap();
        assert!((p - grid.center(9)).norm() < 1e-9, "the goal comes first");
    }

    #[test]
    fn walls_make_cells_unreachable() {
        let grid = random_grid(3, 1, &[false, true, false]);
        let index = FreeIndex::new(&grid);
        let field = DistanceField::compute(&grid, &index, 2);
        assert_eq!(field.distance(&index, 0), None);
        assert_eq!(field.distance(&index, 1), None);
    }
}
