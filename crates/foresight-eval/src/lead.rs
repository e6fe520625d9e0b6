//! The robot-arrival experiment (Sec. 5.4): a robot repositions itself on the placement
//! (Eq. 9) while the person walks; the lead is how much earlier it gets near the goal.
//!
//! Setting (docs/method.md §6): person at 1 m/s along the test trajectory, robot at
//! 2 m/s along shortest paths, replanning every 5 s on `Scenario::place` with the belief
//! of the method under test at the latest observation (for the paper's method: Eq. 7 from
//! the person's current pose and last region), starting on a random free cell
//! at least 3 m from the person. Each one's time is when it first comes within 1.5 m of the
//! goal region (its bounding box). A robot that has not arrived when the person does is
//! then called, as in the paper's story ("the robot would be there immediately"): it drives
//! the shortest path to the region and arrives that much later.

use super::floor::Floor;
use foresight_core::astar::astar;
use foresight_core::trajectory::Trajectory;
use nalgebra::Point2;
use rand::Rng;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LeadSettings {
    pub robot_speed_mps: f64,
    pub replan_s: f64,
    pub zone_m: f64,
    pub min_start_distance_m: f64,
    /// Simulation step, seconds.
    pub dt_s: f64,
}

impl Default for LeadSettings {
    fn default() -> Self {
        Self { robot_speed_mps: 2.0, replan_s: 5.0, zone_m: 1.5, min_start_distance_m: 3.0, dt_s: 0.1 }
    }
}

/// Both arrival times of one run, seconds from the trajectory's start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arrival {
    pub person_s: f64,
    pub robot_s: f64,
}

impl Arrival {
    /// Person's minus robot's time: positive when the robot was there first.
    pub fn lead_s(&self) -> f64 {
        self.person_s - self.robot_s
    }
}

/// Simulates one trajectory; `None` when the robot has nowhere to start or the goal
/// region cannot be reached. `belief_at(now)` is the method's belief over regions at
/// time `now` (what the robot would have received last).
pub fn simulate<R: Rng>(
    floor: &Floor,
    t: &Trajectory,
    settings: &LeadSettings,
    rng: &mut R,
    belief_at: &dyn Fn(f64) -> Vec<f64>,
) -> Option<Arrival> {
    let s = &floor.scenario;
    let goal = s.region_of_object_index(t.goal_object);
    let zone = s.region(goal).bbox;
    let inside = |p: Point2<f64>| zone.distance_to(p) <= settings.zone_m;
    let field = s.field(goal)?;
    let dt = settings.dt_s;
    let steps = (t.duration() / dt).ceil() as usize;
    let person_s = (0..=steps).map(|k| k as f64 * dt).find(|&x| inside(t.position_at(x))).unwrap_or(t.duration());

    let start = t.position_at(0.0);
    let free = floor.free_cells();
    let robot_cell = (0..1000).map(|_| free[rng.random_range(0..free.len())]).find(|&c| {
        (s.grid.center(c) - start).norm() >= settings.min_start_distance_m
            && field.distance(s.free_index(), c).is_some()
    })?;
    let mut robot = s.grid.center(robot_cell);
    let mut route: Vec<Point2<f64>> = Vec::new();
    let step = settings.robot_speed_mps * dt;
    let mut next_replan = 0.0;
    for k in 0..=steps {
        let now = k as f64 * dt;
        if inside(robot) {
            return Some(Arrival { person_s, robot_s: now });
        }
        if now + 1e-9 >= next_replan {
            next_replan += settings.replan_s;
            let person = t.position_at(now);
            let belief = belief_at(now);
            if let Some(target) = s.place_probabilities(&[(person, &belief)], &[robot]).into_iter().next().flatten() {
                route = plan(floor, robot, target.target).unwrap_or_default();
            }
        }
        advance(&mut robot, &mut route, step);
    }
    // The person has arrived; the robot is called to the region.
    let now = steps as f64 * dt;
    let from = s.grid.nearest_free(robot, s.settings.start_search_radius_m)?;
    let path = field.path(&s.grid, s.free_index(), from)?;
    let mut walked = 0.0;
    let mut prev = robot;
    for c in path {
        let p = s.grid.center(c);
        walked += (p - prev).norm();
        prev = p;
        if inside(p) {
            break;
        }
    }
    Some(Arrival { person_s, robot_s: now + walked / settings.robot_speed_mps })
}

/// Shortest path (A*) from `from` to `to`, as points to drive through.
fn plan(floor: &Floor, from: Point2<f64>, to: Point2<f64>) -> Option<Vec<Point2<f64>>> {
    let s = &floor.scenario;
    let a = s.grid.nearest_free(from, s.settings.start_search_radius_m)?;
    let b = s.grid.cell_at(to)?;
    let (_, cells) = astar(&s.grid, a, b)?;
    Some(cells.into_iter().skip(1).map(|c| s.grid.center(c)).collect())
}

/// Moves `robot` `step` metres along `route`, dropping the points it passes.
fn advance(robot: &mut Point2<f64>, route: &mut Vec<Point2<f64>>, step: f64) {
    let mut left = step;
    while let Some(&p) = route.first() {
        let d = (p - *robot).norm();
        if d > left {
            *robot += (p - *robot) * (left / d);
            return;
        }
        *robot = p;
        left -= d;
        route.remove(0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn robot_drives_along_its_route() {
        let mut r = Point2::new(0.0, 0.0);
        let mut route = vec![Point2::new(1.0, 0.0), Point2::new(1.0, 1.0)];
        advance(&mut r, &mut route, 0.5);
        assert_eq!((r, route.len()), (Point2::new(0.5, 0.0), 2));
        advance(&mut r, &mut route, 1.0);
        assert!((r - Point2::new(1.0, 0.5)).norm() < 1e-12 && route.len() == 1);
        advance(&mut r, &mut route, 5.0);
        assert_eq!((r, route.len()), (Point2::new(1.0, 1.0), 0));
    }
}
