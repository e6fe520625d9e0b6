//! Robots' routes: the shortest path on the grid to wherever a round sends a robot.
//!
//! A round may send a robot to a cell it cannot reach (a placement candidate in a closed
//! room, a person reported behind a wall). An A* to such a cell settles every cell the
//! robot can reach before it gives up, and the next round asks again: on a 60 m × 60 m
//! office at 5 cm that is 1.4 M cells per robot per second of simulated time. So a target in
//! another connected component of the free space (the scenario's [`Components`], found
//! once) is refused at once, with the same outcome as the failed search (the robot keeps
//! going where it was going).

use foresight_core::astar::AStar;
use foresight_core::components::Components;
use foresight_core::grid::Cell;
use foresight_core::regions::RegionId;
use foresight_core::scenario::Scenario;
use nalgebra::Point2;
use std::cell::RefCell;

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

/// How a robot gets to a target.
pub(crate) struct Router<'s> {
    /// The scenario's own ([`Scenario::components`]).
    components: &'s Components,
    /// With `by_fields`, a robot sent to a region's goal cell drives down that region's
    /// distance field instead of an A* (the same length, no search).
    by_fields: bool,
}

impl<'s> Router<'s> {
    pub fn new(scenario: &'s Scenario, by_fields: bool) -> Self {
        Self { components: scenario.components(), by_fields }
    }

    /// Sends `robot` to `target` along the shortest path, unless it already goes to that
    /// cell; a target it cannot reach leaves it where it was going.
    pub(crate) fn retarget(&self, s: &Scenario, robot: &mut Robot, target: Point2<f64>) {
        let radius = s.settings.start_search_radius_m;
        let Some(goal) = s.grid.nearest_free(target, radius) else { return };
        if robot.target == Some(goal) {
            return;
        }
        let Some(from) = s.grid.nearest_free(robot.position, radius) else { return };
        if !self.components.connected(from, goal) {
            return;
        }
        let field = self
            .by_fields
            .then(|| (0..s.regions.len()).find(|&g| s.goal_cell(RegionId(g as u32)) == Some(goal)))
            .flatten()
            .and_then(|g| s.field(RegionId(g as u32)));
        let cells = match field.and_then(|f| f.path(&s.grid, s.free_index(), from)) {
            Some(cells) => cells,
            None => match search(&s.grid, from, goal) {
                Some((_, cells)) => cells,
                None => return,
            },
        };
        robot.route = cells.into_iter().map(|c| s.grid.center(c)).collect();
        robot.target = Some(goal);
    }
}

thread_local! {
    /// The day's A*, its per-cell arrays kept: robots search every round, and zeroing
    /// arrays the size of a building's level for each search was most of a day's time.
    static SEARCH: RefCell<AStar> = RefCell::default();
}

/// The shortest path from `from` to `goal` on `grid` ([`foresight_core::astar::astar`]'s).
pub(crate) fn search(grid: &foresight_core::grid::OccupancyGrid, from: Cell, goal: Cell) -> Option<(f64, Vec<Cell>)> {
    SEARCH.with_borrow_mut(|s| s.search(grid, from, goal))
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
