//! The day itself, drawn once per seed and shared by every policy: each person's chain of
//! dwells and walks, and where the robots start.

use foresight_core::geometry::Pose;
use foresight_core::regions::RegionId;
use foresight_core::scenario::Scenario;
use foresight_core::trajectory::Trajectory;
use foresight_eval::behaviour::Behaviour;
use foresight_eval::walk::{human_trajectory, HumanLike, MIN_PATH_M};
use foresight_eval::Floor;
use nalgebra::Point2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;

/// What a day looks like.
#[derive(Debug, Clone, PartialEq)]
pub struct DaySettings {
    pub people: usize,
    pub robots: usize,
    /// Length of the day, seconds.
    pub duration_s: f64,
    pub robot_speed_mps: f64,
    /// Belief and placement rounds, seconds apart (the service's `belief_interval_s`).
    pub round_s: f64,
    /// Simulation step: people are detected, robots move and zones are checked this often, seconds.
    pub step_s: f64,
    /// Time at an object before walking on, uniform in this range, seconds.
    pub dwell_s: (f64, f64),
    /// Probability that a detection is false: the person is reported on a random free cell.
    pub false_rate: f64,
    /// A robot within this distance of a goal region's bounding box is there, metres.
    pub zone_m: f64,
    /// Serving arrivals (the engine's `serve_arrivals_m`; the oracle serves the true
    /// arrivals): `None` places robots on the predicted next goals alone, as the paper.
    pub serve_arrivals_m: Option<f64>,
    /// How people walk; each person's mean speed is drawn from `walking_speed_mps`.
    pub walk: HumanLike,
    /// Each person's mean walking speed, uniform in this range, m/s.
    pub walking_speed_mps: (f64, f64),
    /// The goal filter's parameters for the `filter` policy (`[filter]` of a site).
    pub filter: foresight_core::filter::FilterParams,
    /// The engine's prior given the last object's class (the service's `prior = "object"`).
    pub prior_given_object: bool,
    pub seed: u64,
}

impl Default for DaySettings {
    fn default() -> Self {
        Self {
            people: 5,
            robots: 3,
            duration_s: 3600.0,
            robot_speed_mps: 1.0,
            round_s: 1.0,
            step_s: 0.25,
            dwell_s: (20.0, 300.0),
            false_rate: 0.0,
            zone_m: 1.5,
            serve_arrivals_m: Some(foresight_engine::EngineSettings::SERVE_ARRIVALS_M),
            walk: HumanLike::default(),
            walking_speed_mps: Self::WALKING_SPEED_MPS,
            filter: foresight_core::filter::FilterParams::default(),
            prior_given_object: false,
            seed: 1,
        }
    }
}

/// Why a day cannot be simulated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DayError {
    #[error("{field} must be {what} (got {value})")]
    Setting { field: &'static str, what: &'static str, value: f64 },
    #[error("filter.{0}")]
    Filter(#[from] foresight_core::filter::InvalidFilterParam),
    #[error("no object of the scenario has a reachable successor under the behaviour table")]
    NoActivity,
    #[error("the map has no free cell to start a robot on that reaches the people's objects")]
    NoFreeCell,
}

/// One stretch of a person's day.
#[derive(Debug, Clone, PartialEq)]
pub enum Segment {
    /// Standing at an object (the goal of the walk before, or the first object of the day).
    Dwell { start_s: f64, end_s: f64, object: usize },
    /// Walking from one object to the next, `trajectory` timed from `start_s`.
    Walk { start_s: f64, trajectory: Trajectory, goal_object: usize },
}

impl Segment {
    pub(crate) fn start_s(&self) -> f64 {
        match self {
            Segment::Dwell { start_s, .. } | Segment::Walk { start_s, .. } => *start_s,
        }
    }
}

/// A person's whole day, in time order.
#[derive(Debug, Clone, PartialEq)]
pub struct PersonDay {
    pub id: String,
    /// The person's mean walking speed, m/s.
    pub walking_speed_mps: f64,
    pub segments: Vec<Segment>,
}

/// Where a person is at some time, and what they are doing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PersonAt {
    pub pose: Pose,
    /// Index of the segment in [`PersonDay::segments`].
    pub segment: usize,
}

impl PersonDay {
    /// The segment running at `t` (the last one after the day's end).
    pub fn segment_at(&self, t: f64) -> usize {
        self.segments.partition_point(|s| s.start_s() <= t).saturating_sub(1)
    }

    /// Pose at `t`: on a walk, interpolated (heading of the pose before `t`); at an object,
    /// where the walk there ended.
    pub fn at(&self, scenario: &Scenario, t: f64) -> PersonAt {
        let segment = self.segment_at(t);
        let pose = match &self.segments[segment] {
            Segment::Walk { start_s, trajectory, .. } => walk_pose(trajectory, t - start_s),
            Segment::Dwell { object, .. } => match segment.checked_sub(1).map(|i| &self.segments[i]) {
                Some(Segment::Walk { trajectory, .. }) => walk_pose(trajectory, trajectory.duration()),
                _ => {
                    let c = scenario.objects[*object].center();
                    let p = scenario
                        .grid
                        .nearest_free(c, scenario.settings.goal_search_radius_m)
                        .map_or(c, |cell| scenario.grid.center(cell));
                    Pose::new(p.x, p.y, 0.0)
                }
            },
        };
        PersonAt { pose, segment }
    }
}

fn walk_pose(t: &Trajectory, at: f64) -> Pose {
    let p = t.position_at(at);
    let i = t.poses.partition_point(|q| q.t <= at).saturating_sub(1);
    Pose::new(p.x, p.y, t.poses[i].pose.theta)
}

/// A day drawn for one scenario: the same for every policy.
pub struct Day {
    pub scenario: Arc<Scenario>,
    pub settings: DaySettings,
    pub people: Vec<PersonDay>,
    /// Robot start positions (free cell centres), robot `i` is [`robot_id`]`(i)`.
    pub robot_starts: Vec<Point2<f64>>,
    /// Centres of every free cell (where false detections land).
    pub free: Vec<Point2<f64>>,
}

/// The id of robot `i` (zero-padded so that id order is index order).
pub fn robot_id(i: usize) -> String {
    format!("robot_{i:03}")
}

/// The id of person `i`.
pub fn person_id(i: usize) -> String {
    format!("person_{i:03}")
}

fn check(field: &'static str, what: &'static str, value: f64, ok: bool) -> Result<(), DayError> {
    if ok {
        Ok(())
    } else {
        Err(DayError::Setting { field, what, value })
    }
}

impl DaySettings {
    /// People's mean walking speeds by default, m/s: slow to brisk indoor walking.
    pub(crate) const WALKING_SPEED_MPS: (f64, f64) = (0.8, 1.4);

    /// Every setting in its range, named when not.
    pub fn validate(&self) -> Result<(), DayError> {
        let f = |v: f64| v.is_finite() && v > 0.0;
        check("duration_s", "positive", self.duration_s, f(self.duration_s))?;
        check("robot_speed_mps", "positive", self.robot_speed_mps, f(self.robot_speed_mps))?;
        check("step_s", "positive", self.step_s, f(self.step_s))?;
        let per = self.round_s / self.step_s;
        check(
            "round_s",
            "a positive whole multiple of step_s",
            self.round_s,
            f(self.round_s) && (per - per.round()).abs() < 1e-9,
        )?;
        let (a, b) = self.dwell_s;
        check("dwell_s", "0 <= min <= max", b, a.is_finite() && b.is_finite() && 0.0 <= a && a <= b)?;
        let (lo, hi) = self.walking_speed_mps;
        check("walking_speed_mps", "0 < min <= max", lo, f(lo) && f(hi) && lo <= hi)?;
        check("false_rate", "in [0, 1]", self.false_rate, (0.0..=1.0).contains(&self.false_rate))?;
        check("zone_m", "positive", self.zone_m, f(self.zone_m))?;
        if let Some(m) = self.serve_arrivals_m {
            check("serve_arrivals_m", "positive", m, f(m))?;
        }
        self.filter.validate()?;
        Ok(())
    }
}

impl Day {
    /// Draws the day: each person starts at a random object of a class with successors and
    /// then, until the day ends, dwells, draws the next class from `behaviour` (among the
    /// classes with an object in another region that can be walked to, at least
    /// [`MIN_PATH_M`] away), walks human-like to the nearest such object, and so on.
    pub fn new(scenario: Scenario, behaviour: &Behaviour, settings: DaySettings) -> Result<Day, DayError> {
        Ok(days(scenario, behaviour, &[settings])?.pop().expect("one day per settings"))
    }

    /// Person-hours simulated.
    pub(crate) fn person_hours(&self) -> f64 {
        self.people.len() as f64 * self.settings.duration_s / 3600.0
    }

    /// The goal region of a walk segment.
    pub fn goal_region(&self, goal_object: usize) -> RegionId {
        self.scenario.region_of_object_index(goal_object)
    }
}

/// One day per `settings` on the same scenario (its per-object fields built once). With
/// the same seed, person `i` has the same day whatever the number of people, and robot `j`
/// the same start whatever the number of robots.
pub fn days(scenario: Scenario, behaviour: &Behaviour, settings: &[DaySettings]) -> Result<Vec<Day>, DayError> {
    for s in settings {
        s.validate()?;
    }
    let floor = Floor::new("day", scenario);
    let s = &floor.scenario;
    let goals: Vec<Vec<usize>> = (0..s.objects.len()).map(|o| candidate_goals(&floor, o)).collect();
    let starts: Vec<usize> = (0..s.objects.len())
        .filter(|&o| {
            behaviour
                .successors(&s.objects[o].class)
                .iter()
                .any(|(c, _)| goals[o].iter().any(|&g| s.objects[g].class == *c))
        })
        .collect();
    let free_cells = floor.free_cells();
    // Robots start where people's objects can be driven to: on a map whose free space
    // includes the outside of the building or closed rooms, a robot started there could
    // never serve anyone.
    let components = s.components();
    let used: std::collections::BTreeSet<u32> =
        starts.iter().filter_map(|&o| components.of(floor.object_cell(o)?)).collect();
    let robot_cells: Vec<_> = free_cells
        .iter()
        .copied()
        .filter(|&c| used.is_empty() || components.of(c).is_some_and(|k| used.contains(&k)))
        .collect();
    if robot_cells.is_empty() {
        return Err(DayError::NoFreeCell);
    }
    let mut planned = Vec::new();
    for settings in settings {
        if starts.is_empty() && settings.people > 0 {
            return Err(DayError::NoActivity);
        }
        let mut rng = ChaCha8Rng::seed_from_u64(settings.seed);
        let people: Vec<PersonDay> = (0..settings.people)
            .map(|i| person_day(&floor, behaviour, settings, &goals, &starts, person_id(i), &mut rng))
            .collect();
        let mut robot_rng = ChaCha8Rng::seed_from_u64(settings.seed ^ 0x726f_626f_7473);
        let robot_starts: Vec<Point2<f64>> = (0..settings.robots)
            .map(|_| s.grid.center(robot_cells[robot_rng.random_range(0..robot_cells.len())]))
            .collect();
        planned.push((settings.clone(), people, robot_starts));
    }
    let free: Vec<Point2<f64>> = free_cells.iter().map(|&c| s.grid.center(c)).collect();
    let Floor { scenario, .. } = floor;
    let scenario = Arc::new(scenario);
    Ok(planned
        .into_iter()
        .map(|(settings, people, robot_starts)| Day {
            scenario: scenario.clone(),
            settings,
            people,
            robot_starts,
            free: free.clone(),
        })
        .collect())
}

/// One person's chain of dwells and walks until the day ends.
fn person_day(
    floor: &Floor,
    behaviour: &Behaviour,
    settings: &DaySettings,
    goals: &[Vec<usize>],
    starts: &[usize],
    id: String,
    rng: &mut ChaCha8Rng,
) -> PersonDay {
    let s = &floor.scenario;
    let (lo, hi) = settings.walking_speed_mps;
    let walking_speed_mps = if lo < hi { rng.random_range(lo..=hi) } else { lo };
    let walk = HumanLike { speed_mps: walking_speed_mps, ..settings.walk };
    let mut at = starts[rng.random_range(0..starts.len())];
    let mut t = 0.0;
    let mut segments = Vec::new();
    while t < settings.duration_s {
        let dwell = rng.random_range(settings.dwell_s.0..=settings.dwell_s.1);
        segments.push(Segment::Dwell { start_s: t, end_s: t + dwell, object: at });
        t += dwell;
        if t >= settings.duration_s {
            break;
        }
        let options = &goals[at];
        let next = behaviour
            .sample_next(&s.objects[at].class, |c| options.iter().any(|&g| s.objects[g].class == c), rng)
            .map(str::to_owned);
        let goal = match next {
            Some(c) => nearest(floor, at, options.iter().copied().filter(|&g| s.objects[g].class == c)),
            // A class without successors here: anywhere else that can be walked to.
            None if !options.is_empty() => Some(options[rng.random_range(0..options.len())]),
            None => None,
        };
        let Some(trajectory) = goal.and_then(|g| human_trajectory(floor, id.clone(), at, g, &walk, rng)) else {
            // Nowhere to go from here: stay for another dwell.
            continue;
        };
        let goal = goal.expect("a trajectory has a goal");
        let length = trajectory.duration();
        segments.push(Segment::Walk { start_s: t, trajectory, goal_object: goal });
        t += length;
        at = goal;
    }
    PersonDay { id, walking_speed_mps, segments }
}

/// Objects a walk from `start` may go to: in another region, reachable, at least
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

/// Of `goals`, the nearest to `start` by walking distance (lower index on ties).
fn nearest(floor: &Floor, start: usize, goals: impl Iterator<Item = usize>) -> Option<usize> {
    let s = &floor.scenario;
    let from = floor.object_cell(start)?;
    let d = |g: usize| floor.object_field(g).and_then(|f| f.distance(s.free_index(), from)).unwrap_or(f64::INFINITY);
    goals.min_by(|&a, &b| d(a).total_cmp(&d(b)).then(a.cmp(&b)))
}
