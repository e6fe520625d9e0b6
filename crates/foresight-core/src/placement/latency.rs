//! Placement in time: each round, send every robot where it minimises the expected
//! assistance latency of the people's next arrivals (docs/method.md §5b).
//!
//! Eq. (9) sums belief-weighted *distances*, so a lone robot for several people parks
//! between everyone's goals, close to nobody, and it ignores *when* each person arrives.
//! A robot only has to reach a goal before the person does. Here each person's next
//! arrival is a set of terms (goal g, probability p, time until arrival T), and a robot
//! given a waypoint w (a region's goal point, or a person to follow) is scored by the
//! latency it would give each term:
//!
//! - at a goal h: it is there after a = d(r, h)/v and learns the person's goal when they
//!   arrive: latency max(0, a − T) when the goal is h (0 if it is there in time), and
//!   d(h, g)/v + max(0, a − T) when it is another goal g (the drive between the two).
//! - following person k: it reaches the person after d(r, p_k)/v and then walks their
//!   path with them, so it reaches the person's goal g at (d(r, p_k) + L_kg)/v: latency
//!   = max(0, (d(r, p_k) + L_kg)/v − T_kg). Whatever the goal, it is near: the hedge for
//!   a flat belief, while a sharp belief makes the goal itself the better waypoint.
//!
//! One robot serves one arrival at a time, so a robot is given to one person's next
//! arrival (a receding-horizon assignment): the objective is Σ over terms of
//! ω(T) · p · min over the robots given to that person of the latency, an arrival nobody
//! is given to counting [`UNSERVED_S`]. Arrivals far ahead are discounted by
//! ω(T) = exp(−T / horizon): a robot can still move before they come, and the next round
//! re-decides. A robot standing between two people's goals therefore serves neither;
//! the people who have arrived (T = 0, ω = 1) come first, then the walkers, then the
//! standing people whose dwell is due. The assignment is greedy, the (robot, person,
//! waypoint) of largest decrease first, until every robot has one or none gains: a second
//! robot given to the same person covers the goals the first does not (a facility
//! location per person, as E[min over robots] of Eq. 9 is). A robot that gains nothing
//! keeps its position.
//!
//! Cost per round: O(M² · Σ_k W_k · J_k) for M robots and, per person k, W_k waypoints
//! (their goals and themselves) and J_k terms, every distance a table or field lookup:
//! no search.

use nalgebra::Point2;

mod robots;
use robots::RobotAt;
pub use robots::{PersonReach, RobotStart, SiteTravel};

/// One person's next arrival, as placement sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct ArrivalForecast {
    /// Where the person is now.
    pub position: Point2<f64>,
    /// The level of the site `position` is on (0 on a site of one map).
    pub level: usize,
    /// (goal, probability, seconds until the person arrives there). An arrival that has
    /// happened and waits for a robot is one goal with probability 1 and T = 0.
    pub goals: Vec<(usize, f64, f64)>,
    /// Path length from the person to each goal of `goals`, metres (same order):
    /// what a robot that follows the person drives after reaching them.
    pub path_m: Vec<f64>,
    /// Whether a robot may follow the person (`false` for an arrival that already happened).
    pub followable: bool,
    /// Whether the person is walking: a following robot is sent to their position (its
    /// own local planner keeps its distance), where a standing person is waited for
    /// [`LatencySettings::follow_distance_m`] away.
    pub walking: bool,
    /// Seconds before the person sets off (0 for one walking): a robot that follows a
    /// standing person waits beside them that long, then trails them to the goal.
    pub dwell_s: f64,
}

/// Goals with less probability than this are left out of a forecast: they change no
/// decision and would cost a term each.
pub(crate) const MIN_FORECAST_PROBABILITY: f64 = 1e-3;

/// At most this many goals (the most likely) per forecast: a round's cost grows with the
/// square of a person's goals (each goal is a waypoint and a term), and on a site of
/// hundreds of regions a belief spreads thin over most of them.
pub(crate) const MAX_FORECAST_GOALS: usize = 8;

impl ArrivalForecast {
    /// A person at `position` who sets off after `wait_s` and walks at `speed_mps` to one
    /// of the goals of `belief`: its `MAX_FORECAST_GOALS` most likely with at least
    /// `MIN_FORECAST_PROBABILITY`, at the belief's own path lengths (`travel`'s where the
    /// belief has none); unreachable goals are left out.
    pub fn toward(
        position: Point2<f64>,
        belief: &crate::belief::Belief,
        wait_s: f64,
        speed_mps: f64,
        walking: bool,
        travel: &impl TravelDistances,
    ) -> Self {
        let mut likely: Vec<_> = belief.regions.iter().filter(|r| r.probability >= MIN_FORECAST_PROBABILITY).collect();
        likely.sort_by(|a, b| b.probability.total_cmp(&a.probability).then(a.region.cmp(&b.region)));
        likely.truncate(MAX_FORECAST_GOALS);
        let (mut goals, mut path_m) = (Vec::new(), Vec::new());
        for r in likely {
            let g = r.region.index();
            let length = r.path_length_m.unwrap_or_else(|| travel.to_goal(position, g));
            if length.is_finite() {
                goals.push((g, r.probability, wait_s + length / speed_mps));
                path_m.push(length);
            }
        }
        Self { position, level: 0, goals, path_m, followable: true, walking, dwell_s: wait_s }
    }

    /// A person who has arrived at `goal` and waits for a robot there: one certain goal,
    /// T = 0, nobody to follow.
    pub fn arrived(position: Point2<f64>, goal: usize) -> Self {
        Self {
            position,
            level: 0,
            goals: vec![(goal, 1.0, 0.0)],
            path_m: vec![0.0],
            followable: false,
            walking: false,
            dwell_s: 0.0,
        }
    }
}

/// Distances the objective needs. Geodesic where the site has fields, in metres;
/// `f64::INFINITY` for unreachable.
pub trait TravelDistances {
    /// From a point to goal `g`'s goal point.
    fn to_goal(&self, from: Point2<f64>, g: usize) -> f64;
    /// From a point to each of `goals` (a site finds the point's cell once).
    fn to_goals(&self, from: Point2<f64>, goals: &[usize]) -> Vec<f64> {
        goals.iter().map(|&g| self.to_goal(from, g)).collect()
    }
    /// From goal `h`'s goal point to goal `g`'s.
    fn goal_to_goal(&self, h: usize, g: usize) -> f64;
    /// Goal `g`'s goal point: where a robot sent to wait there goes.
    fn goal_point(&self, g: usize) -> Option<Point2<f64>>;
}

/// Parameters of the latency objective.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatencySettings {
    /// Robot driving speed, m/s.
    pub robot_speed_mps: f64,
    /// ω(T) = exp(−T / horizon_s): how far ahead an arrival still weighs, seconds.
    pub horizon_s: f64,
    /// A robot following a standing person waits this far from them, metres (the paper's
    /// 1.5 m exclusion: no robot is parked on a person).
    pub follow_distance_m: f64,
}

impl Default for LatencySettings {
    fn default() -> Self {
        Self { robot_speed_mps: 1.0, horizon_s: 30.0, follow_distance_m: 1.5 }
    }
}

/// A parameter of [`LatencySettings`] out of its range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{name} must be {what} (got {value})")]
pub struct InvalidLatencySetting {
    pub name: &'static str,
    pub what: &'static str,
    pub value: f64,
}

impl LatencySettings {
    /// Every parameter in range, the first one that is not named.
    pub fn validate(&self) -> Result<(), InvalidLatencySetting> {
        let positive = |name, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(InvalidLatencySetting { name, what: "positive and finite", value })
            }
        };
        positive("robot_speed_mps", self.robot_speed_mps)?;
        positive("horizon_s", self.horizon_s)?;
        if !(self.follow_distance_m.is_finite() && self.follow_distance_m >= 0.0) {
            return Err(InvalidLatencySetting {
                name: "follow_distance_m",
                what: "finite and not negative",
                value: self.follow_distance_m,
            });
        }
        Ok(())
    }
}

/// Where a robot is sent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Waypoint {
    /// Wait at a goal's goal point.
    Goal(usize),
    /// Follow a person (index into the forecasts).
    Follow(usize),
    /// Nothing to gain anywhere: stay where it is.
    Stay,
}

/// A robot's decision.
#[derive(Debug, Clone, PartialEq)]
pub struct LatencyTarget {
    pub waypoint: Waypoint,
    pub target: Point2<f64>,
    /// The level `target` is on: the goal's, the followed person's, or the robot's own when
    /// it stays (0 on a site of one map).
    pub level: usize,
    /// This robot's share of the objective: Σ over the terms it serves best of
    /// ω · p · latency, seconds.
    pub expected_latency_s: f64,
    /// The people (forecast indices) at least `super::SERVES_MASS` of whose
    /// probability this robot serves best.
    pub people: Vec<usize>,
}

/// The latency an arrival gets when no robot serves it, seconds: as long as the longest
/// dwell of a person waiting for help (a robot that comes later than that finds nobody).
pub(crate) const UNSERVED_S: f64 = 300.0;

/// One term of the objective: person, goal, weight ω · p, time to arrival.
struct Term {
    person: usize,
    goal: usize,
    probability: f64,
    weight: f64,
    eta_s: f64,
    path_m: f64,
}

/// Chooses a waypoint for every robot (same order as `robots`) on a site of one map.
pub fn place_for_latency(
    people: &[ArrivalForecast],
    robots: &[Point2<f64>],
    travel: &impl TravelDistances,
    settings: &LatencySettings,
) -> Vec<LatencyTarget> {
    let robots: Vec<RobotStart> = robots.iter().map(|&p| RobotStart::on_map(p)).collect();
    place_for_latency_on(people, &robots, travel, settings)
}

/// [`place_for_latency`] on any site: robots and people on their levels, each robot
/// driving where `travel` says it can (a robot that may not ride a lift serves its own
/// level only, and a robot that may is sent to another level when that serves best).
pub fn place_for_latency_on(
    people: &[ArrivalForecast],
    robots: &[RobotStart],
    travel: &impl SiteTravel,
    settings: &LatencySettings,
) -> Vec<LatencyTarget> {
    let (terms, of_person) = terms_of(people, settings);
    let waypoints = waypoints_of(people, &terms, &of_person, travel);
    let at = RobotAt::all(robots, &terms, people, travel);
    let mut best = vec![UNSERVED_S; terms.len()];
    let mut by: Vec<Option<usize>> = vec![None; terms.len()];
    let mut chosen: Vec<Option<Waypoint>> = vec![None; robots.len()];
    // Lazy greedy (Minoux): a (robot, person, waypoint)'s gain Σ ω p max(0, best − lat)
    // only shrinks as the person's `best` falls, so a gain computed earlier bounds the
    // current one. The top bound is recomputed when the person was served since (or was
    // never evaluated), and taken when fresh: the picks of the plain greedy.
    let drives = goal_drives(&terms, &of_person, &waypoints, travel, settings.robot_speed_mps);
    let v = settings.robot_speed_mps;
    // Robot `r` at person `k`'s waypoint `i`: the latency of each of the person's terms.
    let latencies = |r: usize, k: usize, i: usize| {
        let (w, robot, terms) = (waypoints[k][i], &at[r], &terms);
        let reach = match w {
            Waypoint::Follow(f) => reach_s(robot, people, f, settings),
            _ => 0.0,
        };
        let drive = drives[k][i].iter().copied().chain(std::iter::repeat(0.0));
        of_person[k]
            .clone()
            .zip(drive)
            .map(move |(j, drive_s)| (j, latency_reached(robot, w, &terms[j], reach, drive_s, people, settings)))
    };
    // The gain of [`latencies`] against `best`: the greedy's inner loop, with a goal
    // waypoint's arrival time divided out once rather than per term (the same operations
    // on the same values as `latency_reached`, so the same bits).
    let gain = |r: usize, k: usize, i: usize, best: &[f64]| -> f64 {
        let of = |j: usize, l: f64| terms[j].weight * (best[j] - l).max(0.0);
        let js = of_person[k].clone();
        match waypoints[k][i] {
            Waypoint::Goal(h) => {
                let arrive_s = at[r].to_goal[h] / v;
                js.zip(&drives[k][i])
                    .map(|(j, &drive_s)| of(j, (drive_s + (arrive_s - terms[j].eta_s).max(0.0)).min(UNSERVED_S)))
                    .sum()
            }
            Waypoint::Follow(f) => {
                let (reach, keep) = (reach_s(&at[r], people, f, settings), follow_keep_m(&people[f], settings));
                js.map(|j| of(j, at[r].following(reach, keep, &terms[j], v))).sum()
            }
            Waypoint::Stay => latencies(r, k, i).map(|(j, l)| of(j, l)).sum(),
        }
    };
    // One bound per (robot, person): the person's best waypoint for the robot (the lowest
    // on ties, as the plain greedy's scan), so the heap holds robots × people entries.
    let best_waypoint = |r: usize, k: usize, best: &[f64]| -> Option<(f64, usize)> {
        let mut top: Option<(f64, usize)> = None;
        for i in 0..waypoints[k].len() {
            let g = gain(r, k, i, best);
            if g > 0.0 && top.is_none_or(|(t, _)| g > t) {
                top = Some((g, i));
            }
        }
        top
    };
    let mut served_times = vec![0usize; people.len()];
    let mut heap = first_bounds(&at, people, &waypoints, &terms, &of_person, &drives, settings);
    let mut left = robots.len();
    while left > 0 {
        let Some(top) = heap.pop() else { break };
        if chosen[top.r].is_some() {
            continue;
        }
        if top.version != served_times[top.k] {
            if let Some((gain, i)) = best_waypoint(top.r, top.k, &best) {
                heap.push(Bound { gain, i, version: served_times[top.k], ..top });
            }
            continue;
        }
        chosen[top.r] = Some(waypoints[top.k][top.i]);
        left -= 1;
        served_times[top.k] += 1;
        for (j, l) in latencies(top.r, top.k, top.i) {
            if l < best[j] {
                best[j] = l;
                by[j] = Some(top.r);
            }
        }
    }
    let served = Served { terms: &terms, best: &best, by: &by };
    (0..robots.len()).map(|r| served.target(r, &at[r], chosen[r], people, travel, settings)).collect()
}

/// The waypoints a robot may serve each person from: their goals (that have a goal
/// point), and the person.
fn waypoints_of(
    people: &[ArrivalForecast],
    terms: &[Term],
    of_person: &[std::ops::Range<usize>],
    travel: &impl SiteTravel,
) -> Vec<Vec<Waypoint>> {
    (0..people.len())
        .map(|k| {
            let goals = of_person[k].clone().map(|j| terms[j].goal).filter(|&g| travel.wait_point(g).is_some());
            goals.map(Waypoint::Goal).chain(people[k].followable.then_some(Waypoint::Follow(k))).collect()
        })
        .collect()
}

/// The lazy greedy's first heap: one entry per (robot, person) with a positive
/// [`gain_bound`]. The first bounds need not be exact, only at least the exact gain (the
/// greedy evaluates a pair exactly when its bound comes to the top, as it does a stale
/// one); they take a few operations per term where the exact best waypoint takes one pass
/// over the terms per waypoint, and most pairs never come to the top. Collected as a
/// vector in (robot, person) order and heapified, as `BinaryHeap::from`.
fn first_bounds(
    at: &[RobotAt],
    people: &[ArrivalForecast],
    waypoints: &[Vec<Waypoint>],
    terms: &[Term],
    of_person: &[std::ops::Range<usize>],
    drives: &[Vec<Vec<f64>>],
    settings: &LatencySettings,
) -> std::collections::BinaryHeap<Bound> {
    let tables: Vec<BoundTables> =
        (0..people.len()).map(|k| BoundTables::of(&waypoints[k], &terms[of_person[k].clone()], &drives[k])).collect();
    (0..at.len())
        .flat_map(|r| (0..people.len()).map(move |k| (r, k)))
        .filter_map(|(r, k)| {
            let mine = &terms[of_person[k].clone()];
            let gain = gain_bound(&at[r], &waypoints[k], mine, &tables[k], people, k, settings);
            (gain > 0.0).then_some(Bound { gain, r, k, i: 0, version: UNEVALUATED })
        })
        .collect()
}

/// The version of a [`Bound`] that was never evaluated exactly: unlike every person's
/// count of assignments, so the loop evaluates it when it comes to the top.
const UNEVALUATED: usize = usize::MAX;

/// What [`gain_bound`] needs of a person's goal waypoints beyond the robot's arrival
/// times, the same for every robot (built once a round, [`BoundTables::of`]): per term,
/// the waypoint at the term's own goal, if there is one, and the shortest drive from any
/// other goal waypoint to the term's goal.
struct BoundTables {
    own: Vec<Option<usize>>,
    other_drive_s: Vec<f64>,
}

impl BoundTables {
    fn of(waypoints: &[Waypoint], terms: &[Term], drives: &[Vec<f64>]) -> Self {
        let own: Vec<Option<usize>> =
            terms.iter().map(|t| waypoints.iter().position(|w| *w == Waypoint::Goal(t.goal))).collect();
        let other_drive_s = (0..terms.len())
            .map(|j| {
                (0..waypoints.len())
                    .filter(|&i| matches!(waypoints[i], Waypoint::Goal(_)) && own[j] != Some(i))
                    .map(|i| drives[i][j])
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        Self { own, other_drive_s }
    }
}

/// An upper bound of the best gain of robot `r` for person `k` (their `waypoints` and
/// `terms`, no robot given to them yet: every term's best is [`UNSERVED_S`]), with a
/// term's latency bounded below by its least over the waypoints: at the term's own goal,
/// the latency there less the drive from that goal to itself (at least 0); at another goal, no less than the shortest drive from another goal
/// plus the earliest arrival at any goal less the term's time; following, the latency
/// itself. Every operation is monotone in its inputs and the terms are summed in the same
/// order as the exact gain's, so the bound holds in floating point too, not only in the
/// reals.
fn gain_bound(
    r: &RobotAt,
    waypoints: &[Waypoint],
    terms: &[Term],
    tables: &BoundTables,
    people: &[ArrivalForecast],
    k: usize,
    settings: &LatencySettings,
) -> f64 {
    let v = settings.robot_speed_mps;
    let earliest_s = waypoints
        .iter()
        .filter_map(|w| if let Waypoint::Goal(h) = *w { Some(r.to_goal[h] / v) } else { None })
        .fold(f64::INFINITY, f64::min);
    // Following: the latency itself, with the robot's reach of the person found once.
    let follows = waypoints.iter().any(|w| matches!(w, Waypoint::Follow(_)));
    let follow = follows.then(|| (reach_s(r, people, k, settings), follow_keep_m(&people[k], settings)));
    terms
        .iter()
        .enumerate()
        .map(|(j, t)| {
            let elsewhere = (tables.other_drive_s[j] + (earliest_s - t.eta_s).max(0.0)).min(UNSERVED_S);
            // At the term's own goal the drive is left out: at least 0.
            let here =
                tables.own[j].map_or(f64::INFINITY, |_| (r.to_goal[t.goal] / v - t.eta_s).clamp(0.0, UNSERVED_S));
            let following = follow.map_or(f64::INFINITY, |(reach, keep)| following_latency(reach, keep, t, v));
            t.weight * (UNSERVED_S - elsewhere.min(here).min(following)).max(0.0)
        })
        .sum()
}

/// Per person and goal waypoint, the drive from the waypoint to each of the person's goals
/// in seconds, looked up once a round: the same for every robot (empty for the others).
fn goal_drives(
    terms: &[Term],
    of_person: &[std::ops::Range<usize>],
    waypoints: &[Vec<Waypoint>],
    travel: &impl SiteTravel,
    v: f64,
) -> Vec<Vec<Vec<f64>>> {
    let to_goals = |k: usize, h| of_person[k].clone().map(|j| travel.goal_drive_m(h, terms[j].goal) / v).collect();
    (0..waypoints.len())
        .map(|k| {
            waypoints[k].iter().map(|w| if let Waypoint::Goal(h) = *w { to_goals(k, h) } else { Vec::new() }).collect()
        })
        .collect()
}

/// The terms of every person's forecast with a positive probability, person after person,
/// and each person's as a range of them.
fn terms_of(people: &[ArrivalForecast], settings: &LatencySettings) -> (Vec<Term>, Vec<std::ops::Range<usize>>) {
    let mut terms: Vec<Term> = Vec::new();
    let mut of_person = Vec::with_capacity(people.len());
    for (person, f) in people.iter().enumerate() {
        let first = terms.len();
        for (&(goal, probability, eta_s), &path_m) in f.goals.iter().zip(&f.path_m).filter(|((_, p, _), _)| *p > 0.0) {
            let weight = probability * (-eta_s.max(0.0) / settings.horizon_s).exp();
            terms.push(Term { person, goal, probability, weight, eta_s, path_m });
        }
        of_person.push(first..terms.len());
    }
    (terms, of_person)
}

/// The greedy's outcome: per term, its best latency and the robot that gives it.
struct Served<'a> {
    terms: &'a [Term],
    best: &'a [f64],
    by: &'a [Option<usize>],
}

impl Served<'_> {
    /// Robot `r`'s target: its chosen waypoint as a point, the expected latency it saves,
    /// and the people it serves (most of whose mass it holds).
    fn target(
        &self,
        r: usize,
        robot: &RobotAt,
        chosen: Option<Waypoint>,
        people: &[ArrivalForecast],
        travel: &impl SiteTravel,
        settings: &LatencySettings,
    ) -> LatencyTarget {
        let (position, own_level) = (robot.start.position, robot.start.level);
        let mut share = 0.0;
        let mut mass = vec![0.0; people.len()];
        for (j, t) in self.terms.iter().enumerate().filter(|(j, _)| self.by[*j] == Some(r)) {
            share += t.weight * self.best[j];
            mass[t.person] += t.probability;
        }
        let served = (0..people.len()).filter(|&k| mass[k] >= super::SERVES_MASS).collect();
        let (waypoint, target, level) = match chosen {
            Some(Waypoint::Goal(g)) => {
                let point = travel.wait_point(g).expect("goals with a point");
                (Waypoint::Goal(g), point, travel.goal_level(g).unwrap_or(own_level))
            }
            Some(Waypoint::Follow(k)) => {
                let keep = if people[k].walking { 0.0 } else { settings.follow_distance_m };
                // From another level the robot comes out of the lift: it waits on that side.
                let from = match robot.reach(k) {
                    PersonReach::Via { landing, .. } => landing,
                    _ => position,
                };
                (Waypoint::Follow(k), behind(people[k].position, from, keep), people[k].level)
            }
            Some(Waypoint::Stay) | None => (Waypoint::Stay, position, own_level),
        };
        LatencyTarget { waypoint, target, level, expected_latency_s: share, people: served }
    }
}

/// A gain bound of the lazy greedy: robot `r` for person `k` from their best waypoint
/// `i`, computed after the person's `version`-th assignment. Ordered by gain, then by the
/// lowest (robot, person, waypoint), as the plain greedy's scan breaks ties.
struct Bound {
    gain: f64,
    r: usize,
    k: usize,
    i: usize,
    version: usize,
}

impl PartialEq for Bound {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == std::cmp::Ordering::Equal
    }
}

impl Eq for Bound {}

impl PartialOrd for Bound {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Bound {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        use std::cmp::Reverse;
        self.gain
            .total_cmp(&other.gain)
            .then_with(|| Reverse((self.r, self.k, self.i)).cmp(&Reverse((other.r, other.k, other.i))))
    }
}

/// The latency robot `r` gives term `t` when sent to `w`, seconds, everything looked up
/// afresh (the tests' reference; the greedy looks the drives and reaches up once). A robot
/// follows a person for that person's own arrival only: it reaches them, waits beside a
/// standing person (at [`LatencySettings::follow_distance_m`]) until they set off, and
/// trails them to the goal, so it is there after the person unless it outruns them.
#[cfg(test)]
fn latency(
    r: &RobotAt,
    w: Waypoint,
    t: &Term,
    people: &[ArrivalForecast],
    travel: &impl SiteTravel,
    settings: &LatencySettings,
) -> f64 {
    let (reach, drive_s) = match w {
        Waypoint::Follow(k) => (reach_s(r, people, k, settings), 0.0),
        Waypoint::Goal(h) => (0.0, travel.goal_drive_m(h, t.goal) / settings.robot_speed_mps),
        Waypoint::Stay => (0.0, 0.0),
    };
    latency_reached(r, w, t, reach, drive_s, people, settings)
}

/// When a following robot may set off behind the person: once it has reached them and
/// they have ended their dwell, seconds from now.
fn reach_s(r: &RobotAt, people: &[ArrivalForecast], k: usize, settings: &LatencySettings) -> f64 {
    (person_distance(r, people, k) / settings.robot_speed_mps).max(people[k].dwell_s)
}

/// The latency robot `r` gives term `t` at `w` with what the round looked up once: the
/// following robot's [`reach_s`] of `w`'s person (read only for [`Waypoint::Follow`]; the
/// same for every term of that person, and a scan of their goals) and the drive from a
/// goal waypoint to the term's goal, seconds (read only for [`Waypoint::Goal`]).
fn latency_reached(
    r: &RobotAt,
    w: Waypoint,
    t: &Term,
    reach: f64,
    drive_s: f64,
    people: &[ArrivalForecast],
    settings: &LatencySettings,
) -> f64 {
    let v = settings.robot_speed_mps;
    match w {
        Waypoint::Goal(h) => (drive_s + (r.to_goal[h] / v - t.eta_s).max(0.0)).min(UNSERVED_S),
        Waypoint::Follow(k) if k == t.person => r.following(reach, follow_keep_m(&people[k], settings), t, v),
        // Never evaluated: a robot follows a person for their own arrival only, and staying
        // is what a robot does when no waypoint gains, not a waypoint of its own.
        Waypoint::Follow(_) | Waypoint::Stay => UNSERVED_S,
    }
}

/// How far behind a person a following robot keeps: at their side while they walk, at
/// [`LatencySettings::follow_distance_m`] while they stand.
fn follow_keep_m(person: &ArrivalForecast, settings: &LatencySettings) -> f64 {
    if person.walking {
        0.0
    } else {
        settings.follow_distance_m
    }
}

/// The latency of term `t` for a robot following its person, which can set off behind
/// them after `reach` seconds and keeps `keep` metres behind: it is at the goal after
/// the person unless it outruns them.
#[inline]
fn following_latency(reach: f64, keep: f64, t: &Term, v: f64) -> f64 {
    let at_goal = reach + (keep + t.path_m) / v;
    (at_goal - t.eta_s).clamp(0.0, UNSERVED_S)
}

/// Distance from a robot to person `k`. On another level, the path by lift the site gives
/// (∞ when there is none). On the same map no field starts at a person, so the larger of
/// the straight line and the landmark bound max_g |d(r, g) − d(p, g)| over the person's
/// goals on that map (the triangle inequality through each goal: both are lower bounds of
/// the path, and the landmark bound sees walls between them).
fn person_distance(r: &RobotAt, people: &[ArrivalForecast], k: usize) -> f64 {
    let person = &people[k];
    match r.reach(k) {
        PersonReach::Via { length_m, .. } => return length_m,
        PersonReach::Never => return f64::INFINITY,
        PersonReach::SameMap => {}
    }
    let straight = nalgebra::distance(&r.start.position, &person.position);
    person
        .goals
        .iter()
        .zip(&person.path_m)
        .map(|(&(g, _, _), &p)| {
            let d = r.to_goal[g];
            if d.is_finite() && p.is_finite() && !r.elsewhere(g) {
                (d - p).abs()
            } else {
                0.0
            }
        })
        .fold(straight, f64::max)
}

/// The point `distance` metres from `person` towards `robot` (the robot itself when
/// it is nearer than that): where a following robot waits.
fn behind(person: Point2<f64>, robot: Point2<f64>, distance: f64) -> Point2<f64> {
    let away = robot - person;
    let n = away.norm();
    if n <= distance {
        robot
    } else {
        person + away * (distance / n)
    }
}

#[cfg(test)]
mod tests;
