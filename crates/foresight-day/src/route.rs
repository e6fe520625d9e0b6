//! Robots' routes: the shortest path on the grid to wherever a round sends a robot.
//!
//! A round may send a robot to a cell it cannot reach (a placement candidate in a closed
//! room, a person reported behind a wall). An A* to such a cell settles every cell the
//! robot can reach before it gives up, and the next round asks again: on a 60 m × 60 m
//! office at 5 cm that is 1.4 M cells per robot per second of simulated time. So the free
//! space is split into its connected components once ([`Router::new`]), and a target in
//! another component is refused at once, with the same outcome as the failed search (the
//! robot keeps going where it was going).

use foresight_core::astar::astar;
use foresight_core::grid::{Cell, OccupancyGrid};
use foresight_core::regions::RegionId;
use foresight_core::scenario::Scenario;
use nalgebra::Point2;

/// A robot as the day moves it.
pub(crate) struct Robot {
    pub position: Point2<f64>,
    /// The cell centres still to drive through, in order.
    pub route: Vec<Point2<f64>>,
    /// The cell the route ends at.
    pub target: Option<Cell>,
    pub driven_m: f64,
}

impl Robot {
    pub fn at(position: Point2<f64>) -> Self {
        Self { position, route: Vec::new(), target: None, driven_m: 0.0 }
    }

    /// Drives `step` metres along the route.
    pub fn drive(&mut self, step: f64) {
        self.driven_m += advance(&mut self.position, &mut self.route, step);
    }
}

/// Which free cells can reach which, and how a robot gets to a target.
pub(crate) struct Router {
    /// The connected component of each cell (8-connected as [`OccupancyGrid::neighbors`],
    /// the moves A* and the distance fields make); [`BLOCKED`] for occupied cells.
    component: Vec<u32>,
    /// With `by_fields`, a robot sent to a region's goal cell drives down that region's
    /// distance field instead of an A* (the same length, no search).
    by_fields: bool,
}

const BLOCKED: u32 = u32::MAX;

impl Router {
    pub fn new(grid: &OccupancyGrid, by_fields: bool) -> Self {
        let mut component = vec![BLOCKED; grid.len()];
        let mut stack = Vec::new();
        let mut next = 0u32;
        for start in grid.free_cells() {
            if component[start] != BLOCKED {
                continue;
            }
            component[start] = next;
            stack.push(start);
            while let Some(c) = stack.pop() {
                for (n, _) in grid.neighbors(c) {
                    if component[n] == BLOCKED {
                        component[n] = next;
                        stack.push(n);
                    }
                }
            }
            next += 1;
        }
        Self { component, by_fields }
    }

    /// Whether a path joins two free cells.
    pub fn connected(&self, a: Cell, b: Cell) -> bool {
        self.component[a] != BLOCKED && self.component[a] == self.component[b]
    }

    /// The connected component of a free cell (`None` for an occupied one).
    pub fn component(&self, c: Cell) -> Option<u32> {
        Some(self.component[c]).filter(|&k| k != BLOCKED)
    }

    /// Sends `robot` to `target` along the shortest path, unless it already goes to that
    /// cell; a target it cannot reach leaves it where it was going.
    pub fn retarget(&self, s: &Scenario, robot: &mut Robot, target: Point2<f64>) {
        let radius = s.settings.start_search_radius_m;
        let Some(goal) = s.grid.nearest_free(target, radius) else { return };
        if robot.target == Some(goal) {
            return;
        }
        let Some(from) = s.grid.nearest_free(robot.position, radius) else { return };
        if !self.connected(from, goal) {
            return;
        }
        let field = self
            .by_fields
            .then(|| (0..s.regions.len()).find(|&g| s.goal_cell(RegionId(g as u32)) == Some(goal)))
            .flatten()
            .and_then(|g| s.field(RegionId(g as u32)));
        let cells = match field.and_then(|f| f.path(&s.grid, s.free_index(), from)) {
            Some(cells) => cells,
            None => match astar(&s.grid, from, goal) {
                Some((_, cells)) => cells,
                None => return,
            },
        };
        robot.route = cells.into_iter().map(|c| s.grid.center(c)).collect();
        robot.target = Some(goal);
    }
}

/// Moves `p` up to `step` metres along `route`, dropping the points it reaches; returns
/// the distance moved.
pub(crate) fn advance(p: &mut Point2<f64>, route: &mut Vec<Point2<f64>>, step: f64) -> f64 {
    let mut left = step;
    let mut reached = 0;
    for &q in route.iter() {
        let d = (q - *p).norm();
        if d > left {
            *p += (q - *p) * (left / d);
            left = 0.0;
            break;
        }
        *p = q;
        left -= d;
        reached += 1;
    }
    route.drain(..reached);
    step - left
}

#[cfg(test)]
mod tests {
    use super::*;
    use foresight_core::grid::CellState;

    /// Top row first: `#` occupied, `.` free; 1 m cells, no inflation.
    fn grid(art: &str) -> OccupancyGrid {
        let rows: Vec<&str> = art.lines().collect();
        let states: Vec<CellState> = rows
            .iter()
            .rev()
            .flat_map(|l| l.chars().map(|ch| if ch == '#' { CellState::Occupied } else { CellState::Free }))
            .collect();
        OccupancyGrid::new(rows[0].len(), rows.len(), 1.0, Point2::origin(), &states, 0.0).unwrap()
    }

    #[test]
    fn components_split_at_walls_and_at_diagonals_a_path_cannot_cut() {
        // Two rooms joined by nothing; the cell at (7, 4) touches the right room only at
        // a corner, which an 8-connected move may not cut (both side cells are walls).
        let grid = grid("#########\n#..#....#\n#..#....#\n#..###.##\n#..####.#\n#########");
        let cell = |col, row_from_top: usize| grid.cell(col, grid.height() - 1 - row_from_top);
        let router = Router::new(&grid, false);
        assert!(router.connected(cell(1, 1), cell(2, 4)));
        assert!(router.connected(cell(4, 1), cell(6, 3)));
        assert!(!router.connected(cell(1, 1), cell(4, 1)));
        assert!(!router.connected(cell(7, 4), cell(6, 3)), "a corner-only touch is no path");
        assert!(!router.connected(cell(3, 1), cell(3, 1)), "a wall cell reaches nothing");
        // The labelling agrees with A* on every pair of free cells.
        let free: Vec<Cell> = grid.free_cells().collect();
        for &a in &free {
            for &b in &free {
                assert_eq!(router.connected(a, b), astar(&grid, a, b).is_some(), "{a} → {b}");
            }
        }
    }
}
