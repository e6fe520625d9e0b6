//! A day in a building of several levels: people walk between the activity regions of every
//! level, riding a lift or taking the stairs when their next region is on another level, and
//! the robots serve them on their own level or, when they may ride lifts, on any level.
//!
//! The question it answers: does a robot that may ride lifts, placed by the latency objective
//! across the building ([`foresight_core::building::BuildingDrives`]), serve people sooner
//! than one that keeps to its level, and sooner than a robot that just follows people?
//!
//! People: each starts at a random object of a class with successors, dwells there (uniform
//! in `dwell_s`), draws the next class from the behaviour table among the classes of the
//! other regions they can reach, walks to the nearest such region by the building's path
//! length (its goal cell, along the shortest path, through at most one portal) at their own
//! speed, and uses an object of that class there. A ride takes the portal's cost over
//! [`WALKING_SPEED_MPS`] (a lift's wait and ride), during which nobody sees them; then they
//! walk on from the portal's stop on the goal's level. Detections come every step from the
//! level they are on, interactions when a dwell starts, as the service would get them.
//!
//! Robots drive at `robot_speed_mps` along shortest paths on their level; a robot that may
//! ride takes a lift (never stairs) to a target on another level, waiting and riding the
//! lift's time. An arrival is timed as in the one-level day ([`crate::sim`]): from the person
//! entering their goal region's zone (or ending the walk) to the first robot in that zone on
//! that level; unserved when the person walks on first.
//!
//! Pure and deterministic per seed, as the one-level day.

mod sim;

pub use sim::{run_building, BuildingPolicy};

use crate::plan::{person_id, DayError, DaySettings};
use foresight_core::building::{Building, PortalKind, WALKING_SPEED_MPS};
use foresight_core::geometry::Pose;
use foresight_core::grid::Cell;
use foresight_core::regions::RegionId;
use foresight_eval::behaviour::Behaviour;
use foresight_eval::walk::MIN_PATH_M;
use nalgebra::Point2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;

/// A polyline on one level, walked or driven from its first point to its last.
#[derive(Debug, Clone, PartialEq)]
pub struct Leg {
    pub level: usize,
    pub points: Vec<Point2<f64>>,
    /// Length walked up to each point, metres.
    along: Vec<f64>,
}

impl Leg {
    fn new(level: usize, points: Vec<Point2<f64>>) -> Self {
        let mut along = Vec::with_capacity(points.len());
        let mut total = 0.0;
        for (i, p) in points.iter().enumerate() {
            if i > 0 {
                total += (p - points[i - 1]).norm();
            }
            along.push(total);
        }
        Self { level, points, along }
    }

    pub fn length_m(&self) -> f64 {
        self.along.last().copied().unwrap_or(0.0)
    }

    /// The pose `d` metres along, heading along the leg (the last heading at its end).
    fn pose_at(&self, d: f64) -> Pose {
        let n = self.points.len();
        if n < 2 {
            let p = self.points.first().copied().unwrap_or_else(Point2::origin);
            return Pose::new(p.x, p.y, 0.0);
        }
        let i = self.along.partition_point(|&a| a <= d).clamp(1, n - 1);
        let (a, b) = (self.points[i - 1], self.points[i]);
        let span = self.along[i] - self.along[i - 1];
        let f = if span > 0.0 { ((d - self.along[i - 1]) / span).clamp(0.0, 1.0) } else { 1.0 };
        let p = a + (b - a) * f;
        Pose::new(p.x, p.y, (b.y - a.y).atan2(b.x - a.x))
    }
}

/// A way from one place to another: a leg, or a leg, a ride of `ride_s` seconds and a leg.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    pub legs: Vec<Leg>,
    pub ride_s: f64,
}

/// Who travels: a person (any portal) or a robot (lifts only).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Traveller {
    Person,
    Robot,
}

/// The field of `level` that ends at `goal`: a region's (its goal cell) or a portal stop's.
fn field_to(b: &Building, level: usize, goal: Cell) -> Option<&foresight_core::field::DistanceField> {
    let s = &b.levels()[level].scenario;
    let region = (0..s.regions.len()).map(|r| RegionId(r as u32)).find(|&r| s.goal_cell(r) == Some(goal));
    let stop = || (0..b.portals().len()).filter_map(|p| b.stop_field(p, level)).find(|f| f.goal() == goal);
    region.and_then(|r| s.field(r)).or_else(stop)
}

/// The cells from `from` to `goal` on `level`: down the field that ends at `goal` when the
/// level has one ([`field_to`]), else an A* (`None`: unreachable).
fn cells_between(b: &Building, level: usize, from: Cell, goal: Cell) -> Option<Vec<Cell>> {
    let s = &b.levels()[level].scenario;
    match field_to(b, level, goal) {
        Some(field) => field.path(&s.grid, s.free_index(), from),
        None if s.components().connected(from, goal) => crate::route::search(&s.grid, from, goal).map(|p| p.1),
        None => None,
    }
}

/// The length of the path from `from` to `goal` on `level`, as [`cells_between`] finds it.
fn length_between(b: &Building, level: usize, from: Cell, goal: Cell) -> Option<f64> {
    let s = &b.levels()[level].scenario;
    match field_to(b, level, goal) {
        Some(field) => field.distance(s.free_index(), from),
        None => cells_between(b, level, from, goal).map(|cells| path_length(s, &cells)),
    }
}

fn path_length(s: &foresight_core::scenario::Scenario, cells: &[Cell]) -> f64 {
    cells.windows(2).map(|w| (s.grid.center(w[1]) - s.grid.center(w[0])).norm()).sum()
}

/// The quickest route at `speed_mps` from `from` on `level` to `goal` on `to_level`: on one
/// level the shortest path; across levels through the one portal (lifts only for a robot)
/// whose walk, ride and walk take least time. `None` when no such route exists.
pub(crate) fn route(
    b: &Building,
    (level, from): (usize, Cell),
    (to_level, goal): (usize, Cell),
    speed_mps: f64,
    who: Traveller,
) -> Option<Route> {
    let leg = |l: usize, a: Cell, z: Cell| {
        let s = &b.levels()[l].scenario;
        Some(Leg::new(l, cells_between(b, l, a, z)?.into_iter().map(|c| s.grid.center(c)).collect()))
    };
    if level == to_level {
        return Some(Route { legs: vec![leg(level, from, goal)?], ride_s: 0.0 });
    }
    let here_index = b.levels()[level].scenario.free_index();
    let best = (0..b.portals().len())
        .filter(|&p| who == Traveller::Person || b.portals()[p].kind == PortalKind::Lift)
        .filter_map(|p| {
            let (here, there) = (b.stop_field(p, level)?, b.stop_field(p, to_level)?);
            let ride_s = b.ride_cost_m(p, level, to_level)? / WALKING_SPEED_MPS;
            let walk_m = here.distance(here_index, from)? + length_between(b, to_level, there.goal(), goal)?;
            Some((walk_m / speed_mps + ride_s, p, ride_s))
        })
        .min_by(|a, c| a.0.total_cmp(&c.0))?;
    let (_, p, ride_s) = best;
    let (here, there) = (b.stop_field(p, level)?.goal(), b.stop_field(p, to_level)?.goal());
    Some(Route { legs: vec![leg(level, from, here)?, leg(to_level, there, goal)?], ride_s })
}

/// One stretch of a person's day in the building.
#[derive(Debug, Clone, PartialEq)]
pub enum Stretch {
    /// Standing at an object of `level` (a level-local object index).
    Dwell { start_s: f64, end_s: f64, level: usize, object: usize },
    /// Walking (and perhaps riding) to region `goal` (building-wide), from `start_s`.
    Walk { start_s: f64, route: Route, goal: RegionId },
}

impl Stretch {
    fn start_s(&self) -> f64 {
        match self {
            Stretch::Dwell { start_s, .. } | Stretch::Walk { start_s, .. } => *start_s,
        }
    }
}

/// Where a person is at some moment: on a level (seen), or in a lift or stair (unseen).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Whereabouts {
    /// The level and pose, `None` while riding.
    pub seen: Option<(usize, Pose)>,
    /// Index of the stretch in [`BuildingPerson::stretches`].
    pub stretch: usize,
}

/// One person's day.
#[derive(Debug, Clone, PartialEq)]
pub struct BuildingPerson {
    pub id: String,
    pub walking_speed_mps: f64,
    pub stretches: Vec<Stretch>,
}

impl BuildingPerson {
    /// Where the person is at `t` (after the day, where the last stretch leaves them).
    pub fn at(&self, b: &Building, t: f64) -> Whereabouts {
        let stretch = self.stretches.partition_point(|s| s.start_s() <= t).saturating_sub(1);
        let seen = match &self.stretches[stretch] {
            Stretch::Walk { start_s, route, .. } => {
                walk_at(route, (t - start_s) * self.walking_speed_mps, self.walking_speed_mps)
            }
            Stretch::Dwell { level, object, .. } => Some((*level, self.dwell_pose(b, stretch, *level, *object))),
        };
        Whereabouts { seen, stretch }
    }

    /// At an object: where the walk there ended, or by the object for the day's first.
    fn dwell_pose(&self, b: &Building, stretch: usize, level: usize, object: usize) -> Pose {
        if let Some(Stretch::Walk { route, .. }) = stretch.checked_sub(1).map(|i| &self.stretches[i]) {
            let last = route.legs.last().expect("a route has a leg");
            return last.pose_at(last.length_m());
        }
        let s = &b.levels()[level].scenario;
        let c = s.objects[object].center();
        let p = s.start_cell(c).map_or(c, |cell| s.grid.center(cell));
        Pose::new(p.x, p.y, 0.0)
    }
}

/// The pose `walked_m` metres into `route` for someone walking at `speed_mps` (a ride counts
/// as the metres they would have walked in its time), `None` while riding.
fn walk_at(route: &Route, walked_m: f64, speed_mps: f64) -> Option<(usize, Pose)> {
    let first = &route.legs[0];
    if walked_m <= first.length_m() || route.legs.len() == 1 {
        return Some((first.level, first.pose_at(walked_m)));
    }
    let after_ride = walked_m - first.length_m() - route.ride_s * speed_mps;
    let second = &route.legs[1];
    (after_ride >= 0.0).then(|| (second.level, second.pose_at(after_ride)))
}

impl Route {
    /// Seconds the route takes at `speed_mps` (the ride at its own time).
    pub fn duration_s(&self, speed_mps: f64) -> f64 {
        self.legs.iter().map(Leg::length_m).sum::<f64>() / speed_mps + self.ride_s
    }
}

/// A day drawn for one building: the same for every policy.
pub struct BuildingDay {
    pub building: Arc<Building>,
    pub settings: DaySettings,
    pub people: Vec<BuildingPerson>,
    /// Where each robot starts: level and free cell centre; robot `i` is [`crate::plan::robot_id`]`(i)`.
    pub robot_starts: Vec<(usize, Point2<f64>)>,
}

impl BuildingDay {
    /// Draws the day (module docs); robot `i` starts on the `i`-th level with objects (in
    /// turn), on a random free cell from which its objects can be reached.
    pub fn new(building: Arc<Building>, behaviour: &Behaviour, settings: DaySettings) -> Result<Self, DayError> {
        settings.validate()?;
        let b = &*building;
        let starts: Vec<(usize, usize)> = b
            .levels()
            .iter()
            .enumerate()
            .flat_map(|(l, level)| (0..level.scenario.objects.len()).map(move |o| (l, o)))
            .filter(|&(l, o)| !behaviour.successors(&b.levels()[l].scenario.objects[o].class).is_empty())
            .collect();
        if starts.is_empty() && settings.people > 0 {
            return Err(DayError::NoActivity);
        }
        let mut rng = ChaCha8Rng::seed_from_u64(settings.seed);
        let people = (0..settings.people)
            .map(|i| person_day(b, behaviour, &settings, &starts, person_id(i), &mut rng))
            .collect::<Result<Vec<_>, _>>()?;
        // Robots start where people's objects can be driven to (not outside the walls or
        // in a closed room), as in the one-level day, the levels taken in turn: a site
        // stations its robots on every floor before it puts a second on any.
        let free: Vec<Vec<Cell>> = b
            .levels()
            .iter()
            .map(|level| {
                let s = &level.scenario;
                let used: std::collections::BTreeSet<u32> =
                    s.objects.iter().filter_map(|o| s.components().of(s.start_cell(o.center())?)).collect();
                (0..s.grid.len())
                    .filter(|&c| s.grid.is_free(c) && s.components().of(c).is_some_and(|k| used.contains(&k)))
                    .collect()
            })
            .collect();
        let stations: Vec<usize> = (0..free.len()).filter(|&l| !free[l].is_empty()).collect();
        if stations.is_empty() {
            return Err(DayError::NoFreeCell);
        }
        let mut robot_rng = ChaCha8Rng::seed_from_u64(settings.seed ^ 0x726f_626f_7473);
        let robot_starts = (0..settings.robots)
            .map(|i| {
                let l = stations[i % stations.len()];
                (l, b.levels()[l].scenario.grid.center(free[l][robot_rng.random_range(0..free[l].len())]))
            })
            .collect();
        Ok(Self { building, settings, people, robot_starts })
    }

    pub(crate) fn person_hours(&self) -> f64 {
        self.people.len() as f64 * self.settings.duration_s / 3600.0
    }
}

/// One person's chain of dwells and walks until the day ends. A person whose objects have
/// no reachable successor dwells on.
fn person_day(
    b: &Building,
    behaviour: &Behaviour,
    settings: &DaySettings,
    starts: &[(usize, usize)],
    id: String,
    rng: &mut ChaCha8Rng,
) -> Result<BuildingPerson, DayError> {
    let (lo, hi) = settings.walking_speed_mps;
    let walking_speed_mps = if lo < hi { rng.random_range(lo..=hi) } else { lo };
    let Some(&(mut level, mut object)) = starts.get(rng.random_range(0..starts.len().max(1))) else {
        return Err(DayError::NoActivity);
    };
    let (mut t, mut stretches) = (0.0, Vec::new());
    let mut at_cell = b.levels()[level].scenario.start_cell(b.levels()[level].scenario.objects[object].center());
    while t < settings.duration_s {
        let dwell = rng.random_range(settings.dwell_s.0..=settings.dwell_s.1);
        stretches.push(Stretch::Dwell { start_s: t, end_s: t + dwell, level, object });
        t += dwell;
        let Some(from) = at_cell.filter(|_| t < settings.duration_s) else { break };
        let Some((goal, goal_object, route)) = next_walk(b, behaviour, (level, from), object, walking_speed_mps, rng)
        else {
            continue;
        };
        let duration = route.duration_s(walking_speed_mps);
        let (goal_level, _) = b.region_level(goal);
        at_cell = route.legs.last().and_then(|l| l.points.last()).and_then(|&p| {
            let s = &b.levels()[goal_level].scenario;
            s.grid.cell_at(p)
        });
        stretches.push(Stretch::Walk { start_s: t, route, goal });
        t += duration;
        (level, object) = (goal_level, goal_object);
    }
    Ok(BuildingPerson { id, walking_speed_mps, stretches })
}

/// The next walk from object `object` at `from` on `level`: the goal region (building-wide),
/// the object of the drawn class there (level-local) and the route to the region's goal.
fn next_walk(
    b: &Building,
    behaviour: &Behaviour,
    (level, from): (usize, Cell),
    object: usize,
    speed_mps: f64,
    rng: &mut ChaCha8Rng,
) -> Option<(RegionId, usize, Route)> {
    let s = &b.levels()[level].scenario;
    let here = b.global_region(level, s.region_of_object_index(object));
    let p = s.grid.center(from);
    let lengths = b.observe(level, &Pose::new(p.x, p.y, 0.0));
    let reachable = |r: &foresight_core::regions::ActivityRegion| {
        r.id != here && lengths[r.id.index()].is_some_and(|o| o.length_m >= MIN_PATH_M)
    };
    let has = |class: &str| b.regions().iter().any(|r| reachable(r) && r.classes.iter().any(|c| c == class));
    let class = behaviour.sample_next(&s.objects[object].class, has, rng)?;
    let goal = b.regions().iter().filter(|r| reachable(r) && r.classes.iter().any(|c| c == class)).min_by(|a, c| {
        let l =
            |r: &foresight_core::regions::ActivityRegion| lengths[r.id.index()].map_or(f64::INFINITY, |o| o.length_m);
        l(a).total_cmp(&l(c))
    })?;
    let (goal_level, local) = b.region_level(goal.id);
    let there = &b.levels()[goal_level].scenario;
    let goal_object = there.region(local).objects.iter().copied().find(|&o| there.objects[o].class == class)?;
    let goal_cell = there.goal_cell(local)?;
    let route = route(b, (level, from), (goal_level, goal_cell), speed_mps, Traveller::Person)?;
    Some((goal.id, goal_object, route))
}

#[cfg(test)]
mod tests;
