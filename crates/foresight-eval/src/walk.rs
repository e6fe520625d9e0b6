//! Test data on one floor: transitions (start object → goal object) drawn from the true
//! behaviour, and the walks between them — the paper's shortest paths at 1 m/s, one pose
//! per second, and a human-like variant.

use super::behaviour::Behaviour;
use super::floor::Floor;
use foresight_core::geometry::Pose;
use foresight_core::trajectory::{TimedPose, Trajectory};
use nalgebra::{Point2, Vector2};
use rand::Rng;
use std::collections::HashSet;

/// A walk shorter than this gives too few predictions to score, metres.
pub const MIN_PATH_M: f64 = 2.0;

/// Which object of the goal class a person walks to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GoalChoice {
    /// The nearest one by walking distance: the *typical* transition (the paper samples its
    /// test set from 64 typical object-to-object transitions; someone at the fridge who
    /// wants a table uses the kitchen table, not a desk across the building).
    #[default]
    Nearest,
    /// Any object of the class, uniformly: a harder, less realistic test set.
    Uniform,
}

/// Draws up to `n` transitions: a start object chosen uniformly, the goal class from the
/// true behaviour row of its class (restricted to classes with an object in another
/// region that can be walked to), the goal object among those by `choice`. Pairs in
/// `exclude` are skipped (training and test sets stay disjoint).
pub fn sample_transitions<R: Rng>(
    floor: &Floor,
    behaviour: &Behaviour,
    choice: GoalChoice,
    n: usize,
    exclude: &HashSet<(usize, usize)>,
    rng: &mut R,
) -> Vec<(usize, usize)> {
    let s = &floor.scenario;
    let starts: Vec<usize> = (0..s.objects.len())
        .filter(|&o| floor.object_cell(o).is_some() && !behaviour.successors(&s.objects[o].class).is_empty())
        .collect();
    let mut out = Vec::new();
    let mut attempts = 0;
    while out.len() < n && !starts.is_empty() && attempts < n * 100 {
        attempts += 1;
        let start = starts[rng.random_range(0..starts.len())];
        let goals = candidate_goals(floor, start);
        let class = &s.objects[start].class;
        let Some(next) = behaviour.sample_next(class, |c| goals.iter().any(|&g| s.objects[g].class == c), rng) else {
            continue;
        };
        let of_class: Vec<usize> = goals.into_iter().filter(|&g| s.objects[g].class == next).collect();
        let goal = match choice {
            GoalChoice::Uniform => of_class[rng.random_range(0..of_class.len())],
            GoalChoice::Nearest => nearest_goal(floor, start, &of_class),
        };
        if !exclude.contains(&(start, goal)) {
            out.push((start, goal));
        }
    }
    out
}

/// The objects a walk from `start` may go to: in another region, reachable, and at least
/// [`MIN_PATH_M`] away.
fn candidate_goals(floor: &Floor, start: usize) -> Vec<usize> {
    let s = &floor.scenario;
    let Some(from) = floor.object_cell(start) else { return Vec::new() };
    let region = s.region_of_object_index(start);
    (0..s.objects.len())
        .filter(|&g| {
            s.region_of_object_index(g) != region
                && floor.object_field(g).and_then(|f| f.distance(s.free_index(), from)).is_some_and(|d| d >= MIN_PATH_M)
        })
        .collect()
}

/// The classes a walk from `start` can go to under [`sample_transitions`]: those with an
/// object among its candidate goals (another region, reachable, at least [`MIN_PATH_M`]
/// away). The goal class is drawn from the behaviour's row restricted to these.
pub(crate) fn offered_classes(floor: &Floor, start: usize) -> std::collections::BTreeSet<String> {
    let s = &floor.scenario;
    candidate_goals(floor, start).into_iter().map(|g| s.objects[g].class.clone()).collect()
}

/// Of `goals`, the nearest to `start` by walking distance (lower index on ties).
fn nearest_goal(floor: &Floor, start: usize, goals: &[usize]) -> usize {
    let s = &floor.scenario;
    let from = floor.object_cell(start);
    let d = |g: usize| from.and_then(|c| floor.object_field(g)?.distance(s.free_index(), c)).unwrap_or(f64::INFINITY);
    *goals.iter().min_by(|&&a, &&b| d(a).total_cmp(&d(b)).then(a.cmp(&b))).expect("not empty")
}

/// The probability of each goal object of a walk from `start` under
/// [`sample_transitions`] (before its exclusion of used pairs): the behaviour's class
/// weights restricted to the classes with a candidate goal, renormalised, then the
/// class's object by `choice`. What a predictor that knew the generator would use.
pub fn goal_distribution(floor: &Floor, behaviour: &Behaviour, choice: GoalChoice, start: usize) -> Vec<(usize, f64)> {
    let s = &floor.scenario;
    let goals = candidate_goals(floor, start);
    let classes: Vec<(&str, u64)> = behaviour
        .successors(&s.objects[start].class)
        .iter()
        .filter(|(c, _)| goals.iter().any(|&g| s.objects[g].class == *c))
        .map(|(c, w)| (c.as_str(), *w))
        .collect();
    let total: u64 = classes.iter().map(|(_, w)| w).sum();
    let mut out = Vec::new();
    for (class, w) in classes.into_iter().filter(|_| total > 0) {
        let p = w as f64 / total as f64;
        let of_class: Vec<usize> = goals.iter().copied().filter(|&g| s.objects[g].class == class).collect();
        match choice {
            GoalChoice::Nearest => out.push((nearest_goal(floor, start, &of_class), p)),
            GoalChoice::Uniform => out.extend(of_class.iter().map(|&g| (g, p / of_class.len() as f64))),
        }
    }
    out
}

/// The goal objects a walk from `start` can have under [`sample_transitions`] whatever the
/// behaviour, with their class and the share of the class's probability each gets under
/// `choice`: per class with a candidate goal, its nearest object (share 1) or every object
/// of the class (share 1/count). Classes in name order.
pub(crate) fn goal_candidates(floor: &Floor, choice: GoalChoice, start: usize) -> Vec<(String, usize, f64)> {
    let s = &floor.scenario;
    let goals = candidate_goals(floor, start);
    let classes: std::collections::BTreeSet<&str> = goals.iter().map(|&g| s.objects[g].class.as_str()).collect();
    let mut out = Vec::new();
    for class in classes {
        let of_class: Vec<usize> = goals.iter().copied().filter(|&g| s.objects[g].class == class).collect();
        match choice {
            GoalChoice::Nearest => out.push((class.to_string(), nearest_goal(floor, start, &of_class), 1.0)),
            GoalChoice::Uniform => {
                out.extend(of_class.iter().map(|&g| (class.to_string(), g, 1.0 / of_class.len() as f64)))
            }
        }
    }
    out
}

/// The shortest path from `start`'s goal cell to `goal`'s as a polyline of cell centres.
pub(crate) fn shortest_polyline(floor: &Floor, start: usize, goal: usize) -> Option<Vec<Point2<f64>>> {
    let s = &floor.scenario;
    let cells = floor.object_field(goal)?.path(&s.grid, s.free_index(), floor.object_cell(start)?)?;
    Some(cells.into_iter().map(|c| s.grid.center(c)).collect())
}

/// The paper's test trajectory: the shortest path walked at 1 m/s, one pose per second,
/// heading = direction of motion, plus the arrival pose.
pub(crate) fn shortest_trajectory(floor: &Floor, id: String, start: usize, goal: usize) -> Option<Trajectory> {
    let line = Polyline::new(shortest_polyline(floor, start, goal)?);
    let mut poses = Vec::new();
    let mut s = 0.0;
    while s < line.length - 1e-9 {
        poses.push(TimedPose { t: s, pose: line.pose(s, 1.0) });
        s += 1.0;
    }
    poses.push(TimedPose { t: line.length, pose: line.pose(line.length, 1.0) });
    Some(Trajectory { id, start_object: Some(start), goal_object: goal, poses })
}

/// How a human-like walk departs from the paper's ideal one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HumanLike {
    /// Standing at the start object before walking off, whole seconds (uniform).
    pub pause_s: (u32, u32),
    /// The walker's mean speed, m/s.
    pub speed_mps: f64,
    /// Walking speed each second: the mean times a normal factor around 1 with this
    /// spread, the factor clamped to `speed_range`.
    pub speed_sd: f64,
    pub speed_range: (f64, f64),
    /// Heading noise (body sway, looking around), normal, radians.
    pub heading_sd: f64,
}

impl Default for HumanLike {
    fn default() -> Self {
        Self { pause_s: (1, 3), speed_mps: 1.0, speed_sd: 0.15, speed_range: (0.6, 1.4), heading_sd: 0.2 }
    }
}

/// A human-like walk between the same objects: the grid path straightened where the
/// line of sight allows and its corners rounded (people do not walk 45° zig-zags), speed
/// and heading noise, and a short pause at the start facing the object just used.
pub fn human_trajectory<R: Rng>(
    floor: &Floor,
    id: String,
    start: usize,
    goal: usize,
    params: &HumanLike,
    rng: &mut R,
) -> Option<Trajectory> {
    let raw = shortest_polyline(floor, start, goal)?;
    let line = Polyline::new(smooth(floor, &straighten(floor, &raw)));
    let pause = rng.random_range(params.pause_s.0..=params.pause_s.1) as usize;
    let origin = line.point(0.0);
    let object = floor.scenario.objects[start].center();
    let facing = if (object - origin).norm() > 1e-6 {
        (object.y - origin.y).atan2(object.x - origin.x)
    } else {
        line.pose(0.0, 1.0).theta
    };
    let mut poses: Vec<TimedPose> =
        (0..pause).map(|t| TimedPose { t: t as f64, pose: Pose::new(origin.x, origin.y, facing) }).collect();
    let mut s = 0.0;
    let mut t = pause as f64;
    while s < line.length - 1e-9 {
        let mut pose = line.pose(s, 1.0);
        pose.theta = foresight_core::geometry::wrap_angle(pose.theta + params.heading_sd * normal(rng));
        poses.push(TimedPose { t, pose });
        let v =
            params.speed_mps * (1.0 + params.speed_sd * normal(rng)).clamp(params.speed_range.0, params.speed_range.1);
        let step = v.min(line.length - s);
        t += step / v;
        s += step;
    }
    poses.push(TimedPose { t, pose: line.pose(line.length, 1.0) });
    Some(Trajectory { id, start_object: Some(start), goal_object: goal, poses })
}

/// A standard normal draw (Box–Muller; rand 0.9 alone has no normal distribution).
fn normal<R: Rng>(rng: &mut R) -> f64 {
    let u: f64 = rng.random_range(f64::EPSILON..1.0);
    let v: f64 = rng.random_range(0.0..1.0);
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

/// Whether the straight segment a–b stays on free cells (sampled at half a cell).
fn visible(floor: &Floor, a: Point2<f64>, b: Point2<f64>) -> bool {
    let g = &floor.scenario.grid;
    let n = ((b - a).norm() / (g.resolution() / 2.0)).ceil().max(1.0) as usize;
    (0..=n).all(|i| g.cell_at(a + (b - a) * (i as f64 / n as f64)).is_some_and(|c| g.is_free(c)))
}

/// String pulling: from each kept point, jump to the farthest later point still in
/// sight (scanning every 4th cell of the path, which keeps it cheap and changes little).
fn straighten(floor: &Floor, path: &[Point2<f64>]) -> Vec<Point2<f64>> {
    let mut pts: Vec<Point2<f64>> = path.iter().step_by(4).copied().collect();
    if pts.last() != path.last() {
        pts.push(*path.last().expect("paths are non-empty"));
    }
    let mut out = vec![pts[0]];
    let mut i = 0;
    while i + 1 < pts.len() {
        let mut j = i + 1;
        while j + 1 < pts.len() && visible(floor, pts[i], pts[j + 1]) {
            j += 1;
        }
        out.push(pts[j]);
        i = j;
    }
    out
}

/// Two rounds of Chaikin corner cutting; a cut point on a blocked cell keeps the corner.
fn smooth(floor: &Floor, pts: &[Point2<f64>]) -> Vec<Point2<f64>> {
    let g = &floor.scenario.grid;
    let free = |p: Point2<f64>| g.cell_at(p).is_some_and(|c| g.is_free(c));
    let mut cur = pts.to_vec();
    for _ in 0..2 {
        if cur.len() < 3 {
            break;
        }
        let mut next = vec![cur[0]];
        for i in 1..cur.len() - 1 {
            let a = cur[i] + (cur[i - 1] - cur[i]) * 0.25;
            let b = cur[i] + (cur[i + 1] - cur[i]) * 0.25;
            if free(a) && free(b) && visible(floor, a, b) {
                next.extend([a, b]);
            } else {
                next.push(cur[i]);
            }
        }
        next.push(cur[cur.len() - 1]);
        cur = next;
    }
    cur
}

/// A polyline parametrised by arc length.
struct Polyline {
    points: Vec<Point2<f64>>,
    /// Arc length at each point.
    at: Vec<f64>,
    length: f64,
}

impl Polyline {
    fn new(points: Vec<Point2<f64>>) -> Self {
        let mut at = vec![0.0];
        for w in points.windows(2) {
            at.push(at.last().expect("non-empty") + (w[1] - w[0]).norm());
        }
        let length = *at.last().expect("non-empty");
        Self { points, at, length }
    }

    fn point(&self, s: f64) -> Point2<f64> {
        let s = s.clamp(0.0, self.length);
        let i = self.at.partition_point(|&a| a <= s).clamp(1, self.points.len().max(2) - 1);
        if self.points.len() == 1 {
            return self.points[0];
        }
        let (a, b) = (self.at[i - 1], self.at[i]);
        let f = if b > a { (s - a) / (b - a) } else { 0.0 };
        self.points[i - 1] + (self.points[i] - self.points[i - 1]) * f
    }

    /// Pose at arc length `s`, heading towards the point `ahead` metres further (the
    /// direction of motion over the next second); at the end, the last direction.
    fn pose(&self, s: f64, ahead: f64) -> Pose {
        let p = self.point(s);
        let (a, b) = if s + 1e-9 < self.length { (p, self.point(s + ahead)) } else { (self.point(s - ahead), p) };
        let d: Vector2<f64> = b - a;
        let theta = if d.norm() > 1e-9 { d.y.atan2(d.x) } else { 0.0 };
        Pose::new(p.x, p.y, theta)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polyline_poses_point_along_the_motion() {
        let l = Polyline::new(vec![Point2::new(0.0, 0.0), Point2::new(2.0, 0.0), Point2::new(2.0, 2.0)]);
        assert_eq!(l.length, 4.0);
        let p = l.pose(1.0, 1.0);
        assert!((p.x - 1.0).abs() < 1e-12 && p.theta.abs() < 1e-12);
        let p = l.pose(3.0, 1.0);
        assert!((p.y - 1.0).abs() < 1e-12 && (p.theta - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        let end = l.pose(4.0, 1.0);
        assert!((end.y - 2.0).abs() < 1e-12 && (end.theta - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }
}
