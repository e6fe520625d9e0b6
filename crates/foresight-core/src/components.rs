//! The connected components of a grid's free space, found once.
//!
//! A map's free space is rarely one piece: the outside of a building scanned through its
//! doors, a gap enclosed by furniture once obstacles are inflated, a closed room. A goal
//! cell or a placement candidate in such a pocket has a distance field that reaches nobody,
//! and an A* to it settles every reachable cell before it fails. So the scenario keeps its
//! goals and candidates in the free space people walk in (`Components::walkable`), and
//! a simulator refuses an unreachable target at once.

use crate::grid::{Cell, OccupancyGrid};

/// A label per cell: the connected component of each free cell (8-connected as
/// `OccupancyGrid::neighbors`, the moves A* and the distance fields make).
#[derive(Debug, Clone)]
pub struct Components {
    label: Vec<u32>,
    /// Free cells per component.
    sizes: Vec<usize>,
}

const BLOCKED: u32 = u32::MAX;

impl Components {
    pub fn new(grid: &OccupancyGrid) -> Self {
        let mut label = vec![BLOCKED; grid.len()];
        let mut sizes = Vec::new();
        let mut stack = Vec::new();
        for start in grid.free_cells() {
            if label[start] != BLOCKED {
                continue;
            }
            let k = sizes.len() as u32;
            let mut size = 0;
            label[start] = k;
            stack.push(start);
            while let Some(c) = stack.pop() {
                size += 1;
                for (n, _) in grid.neighbors(c) {
                    if label[n] == BLOCKED {
                        label[n] = k;
                        stack.push(n);
                    }
                }
            }
            sizes.push(size);
        }
        Self { label, sizes }
    }

    /// The component of a free cell (`None` for an occupied one).
    pub fn of(&self, c: Cell) -> Option<u32> {
        Some(self.label[c]).filter(|&k| k != BLOCKED)
    }

    /// Whether a path joins two cells (both free, one component).
    pub fn connected(&self, a: Cell, b: Cell) -> bool {
        self.of(a).is_some_and(|k| self.of(b) == Some(k))
    }

    /// How many components the free space has.
    pub fn count(&self) -> usize {
        self.sizes.len()
    }

    /// The component people walk in: the one holding most of `access` (the free cells by
    /// which objects are reached), the larger on ties, then the lower label; `None` when
    /// `access` is empty.
    pub(crate) fn walkable(&self, access: impl IntoIterator<Item = Cell>) -> Option<u32> {
        let mut votes = vec![0usize; self.sizes.len()];
        for k in access.into_iter().filter_map(|c| self.of(c)) {
            votes[k as usize] += 1;
        }
        (0..self.sizes.len())
            .filter(|&k| votes[k] > 0)
            .max_by(|&a, &b| votes[a].cmp(&votes[b]).then(self.sizes[a].cmp(&self.sizes[b])).then(b.cmp(&a)))
            .map(|k| k as u32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::astar::astar;
    use crate::grid::tests::grid_from_ascii;

    const ROOMS: &str = "\
#########
#..#....#
#..#....#
#..###.##
#..####.#
#########";

    #[test]
    fn components_split_at_walls_and_at_diagonals_a_path_cannot_cut() {
        // Two rooms joined by nothing; the cell at (7, 4) touches the right room only at
        // a corner, which an 8-connected move may not cut (both side cells are walls).
        let grid = grid_from_ascii(ROOMS, 1.0, 0.0);
        let cell = |col, row_from_top: usize| grid.cell(col, grid.height() - 1 - row_from_top);
        let parts = Components::new(&grid);
        assert_eq!(parts.count(), 3);
        assert!(parts.connected(cell(1, 1), cell(2, 4)));
        assert!(parts.connected(cell(4, 1), cell(6, 3)));
        assert!(!parts.connected(cell(1, 1), cell(4, 1)));
        assert!(!parts.connected(cell(7, 4), cell(6, 3)), "a corner-only touch is no path");
        assert!(!parts.connected(cell(3, 1), cell(3, 1)), "a wall cell reaches nothing");
        // The labelling agrees with A* on every pair of free cells.
        let free: Vec<Cell> = grid.free_cells().collect();
        for &a in &free {
            for &b in &free {
                assert_eq!(parts.connected(a, b), astar(&grid, a, b).is_some(), "{a} → {b}");
            }
        }
    }

    #[test]
    fn the_walkable_component_is_where_most_objects_are_reached() {
        let grid = grid_from_ascii(ROOMS, 1.0, 0.0);
        let cell = |col, row_from_top: usize| grid.cell(col, grid.height() - 1 - row_from_top);
        let parts = Components::new(&grid);
        let left = parts.of(cell(1, 1)).unwrap();
        let right = parts.of(cell(4, 1)).unwrap();
        assert_eq!(parts.walkable([cell(1, 1), cell(2, 2), cell(5, 1)]), Some(left));
        // One vote each: the larger room (10 free cells against 8).
        assert_eq!(parts.walkable([cell(1, 1), cell(5, 1)]), Some(right));
        assert_eq!(parts.walkable([cell(3, 1)]), None, "a wall votes for nothing");
        assert_eq!(parts.walkable([]), None);
    }
}
