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

/// One person's next arrival, as placement sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct ArrivalForecast {
    /// Where the person is now.
    pub position: Point2<f64>,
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
pub const MIN_FORECAST_PROBABILITY: f64 = 1e-3;

/// At most this many goals (the most likely) per forecast: a round's cost grows with the
/// square of a person's goals (each goal is a waypoint and a term), and on a site of
/// hundreds of regions a belief spreads thin over most of them.
pub const MAX_FORECAST_GOALS: usize = 8;

impl ArrivalForecast {
    /// A person at `position` who sets off after `wait_s` and walks at `speed_mps` to one
    /// of the goals of `belief`: its [`MAX_FORECAST_GOALS`] most likely with at least
    /// [`MIN_FORECAST_PROBABILITY`], at the belief's own path lengths (`travel`'s where the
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
        Self { position, goals, path_m, followable: true, walking, dwell_s: wait_s }
    }

    /// A person who has arrived at `goal` and waits for a robot there: one certain goal,
    /// T = 0, nobody to follow.
    pub fn arrived(position: Point2<f64>, goal: usize) -> Self {
        Self {
            position,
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
    /// This robot's share of the objective: Σ over the terms it serves best of
    /// ω · p · latency, seconds.
    pub expected_latency_s: f64,
    /// The people (forecast indices) at least [`super::SERVES_MASS`] of whose
    /// probability this robot serves best.
    pub people: Vec<usize>,
}

/// The latency an arrival gets when no robot serves it, seconds: as long as the longest
/// dwell of a person waiting for help (a robot that comes later than that finds nobody).
pub const UNSERVED_S: f64 = 300.0;

/// One term of the objective: person, goal, weight ω · p, time to arrival.
struct Term {
    person: usize,
    goal: usize,
    probability: f64,
    weight: f64,
    eta_s: f64,
    path_m: f64,
}

/// A robot as the objective reads it: where it is, and its path length to every goal of
/// the round (indexed by goal, ∞ for goals no term has), looked up once per round.
struct RobotAt {
    position: Point2<f64>,
    to_goal: Vec<f64>,
}

impl RobotAt {
    fn new(position: Point2<f64>, goals: &[usize], travel: &impl TravelDistances) -> Self {
        let mut to_goal = vec![f64::INFINITY; goals.iter().max().map_or(0, |g| g + 1)];
        for (&g, d) in goals.iter().zip(travel.to_goals(position, goals)) {
            to_goal[g] = d;
        }
        Self { position, to_goal }
    }
}

/// Chooses a waypoint for every robot (same order as `robots`).
pub fn place_for_latency(
    people: &[ArrivalForecast],
    robots: &[Point2<f64>],
    travel: &impl TravelDistances,
    settings: &LatencySettings,
) -> Vec<LatencyTarget> {
    // The terms, person after person, and each person's as a range of them.
    let mut terms: Vec<Term> = Vec::new();
    let mut of_person: Vec<std::ops::Range<usize>> = Vec::with_capacity(people.len());
    for (person, f) in people.iter().enumerate() {
        let first = terms.len();
        for (&(goal, probability, eta_s), &path_m) in f.goals.iter().zip(&f.path_m).filter(|((_, p, _), _)| *p > 0.0) {
            let weight = probability * (-eta_s.max(0.0) / settings.horizon_s).exp();
            terms.push(Term { person, goal, probability, weight, eta_s, path_m });
        }
        of_person.push(first..terms.len());
    }
    // The waypoints a robot may serve a person from: their goals (that have a goal
    // point), and the person.
    let waypoints: Vec<Vec<Waypoint>> = (0..people.len())
        .map(|k| {
            let goals = of_person[k].clone().map(|j| terms[j].goal).filter(|&g| travel.goal_point(g).is_some());
            goals.map(Waypoint::Goal).chain(people[k].followable.then_some(Waypoint::Follow(k))).collect()
        })
        .collect();
    let mut goals: Vec<usize> = terms.iter().map(|t| t.goal).collect();
    goals.sort_unstable();
    goals.dedup();
    let at: Vec<RobotAt> = robots.iter().map(|&r| RobotAt::new(r, &goals, travel)).collect();
    let mut best = vec![UNSERVED_S; terms.len()];
    let mut by: Vec<Option<usize>> = vec![None; terms.len()];
    let mut chosen: Vec<Option<Waypoint>> = vec![None; robots.len()];
    // Lazy greedy (Minoux): a (robot, person, waypoint)'s gain Σ ω p max(0, best − lat)
    // only shrinks as the person's `best` falls, so a gain computed earlier bounds the
    // current one. The top bound is recomputed when the person was served since, and
    // taken when fresh: the picks of the plain greedy, at about one evaluation per option.
    let gain = |r: usize, k: usize, w: Waypoint, best: &[f64]| -> f64 {
        of_person[k]
            .clone()
            .map(|j| terms[j].weight * (best[j] - latency(&at[r], w, &terms[j], people, travel, settings)).max(0.0))
            .sum()
    };
    // One bound per (robot, person): the person's best waypoint for the robot (the lowest
    // on ties, as the plain greedy's scan), so the heap holds robots × people entries.
    let best_waypoint = |r: usize, k: usize, best: &[f64]| -> Option<(f64, usize)> {
        let mut top: Option<(f64, usize)> = None;
        for (i, &w) in waypoints[k].iter().enumerate() {
            let g = gain(r, k, w, best);
            if g > 0.0 && top.is_none_or(|(t, _)| g > t) {
                top = Some((g, i));
            }
        }
        top
    };
    let mut served_times = vec![0usize; people.len()];
    let mut bounds = Vec::with_capacity(robots.len() * people.len());
    for r in 0..robots.len() {
        for k in 0..people.len() {
            if let Some((gain, i)) = best_waypoint(r, k, &best) {
                bounds.push(Bound { gain, r, k, i, version: 0 });
            }
        }
    }
    let mut heap = std::collections::BinaryHeap::from(bounds);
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
        let w = waypoints[top.k][top.i];
        chosen[top.r] = Some(w);
        left -= 1;
        served_times[top.k] += 1;
        for j in of_person[top.k].clone() {
            let l = latency(&at[top.r], w, &terms[j], people, travel, settings);
            if l < best[j] {
                best[j] = l;
                by[j] = Some(top.r);
            }
        }
    }
    robots
        .iter()
        .enumerate()
        .map(|(r, &position)| {
            let mut share = 0.0;
            let mut mass = vec![0.0; people.len()];
            for (j, t) in terms.iter().enumerate().filter(|(j, _)| by[*j] == Some(r)) {
                share += t.weight * best[j];
                mass[t.person] += t.probability;
            }
            let served = (0..people.len()).filter(|&k| mass[k] >= super::SERVES_MASS).collect();
            let (waypoint, target) = match chosen[r] {
                Some(Waypoint::Goal(g)) => (Waypoint::Goal(g), travel.goal_point(g).expect("goals with a point")),
                Some(Waypoint::Follow(k)) => {
                    let keep = if people[k].walking { 0.0 } else { settings.follow_distance_m };
                    (Waypoint::Follow(k), behind(people[k].position, position, keep))
                }
                Some(Waypoint::Stay) | None => (Waypoint::Stay, position),
            };
            LatencyTarget { waypoint, target, expected_latency_s: share, people: served }
        })
        .collect()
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

/// The latency robot `r` gives term `t` when sent to `w`, seconds. A robot follows a
/// person for that person's own arrival only: it reaches them, waits beside a standing
/// person (at [`LatencySettings::follow_distance_m`]) until they set off, and trails them
/// to the goal, so it is there after the person unless it outruns them.
fn latency(
    r: &RobotAt,
    w: Waypoint,
    t: &Term,
    people: &[ArrivalForecast],
    travel: &impl TravelDistances,
    settings: &LatencySettings,
) -> f64 {
    let v = settings.robot_speed_mps;
    let fixed = |to_w: f64, w_to_g: f64| (w_to_g / v + (to_w / v - t.eta_s).max(0.0)).min(UNSERVED_S);
    match w {
        Waypoint::Goal(h) => fixed(r.to_goal[h], travel.goal_to_goal(h, t.goal)),
        Waypoint::Follow(k) if k == t.person => {
            let person = &people[k];
            let keep = if person.walking { 0.0 } else { settings.follow_distance_m };
            let at_goal = (person_distance(r, person) / v).max(person.dwell_s) + (keep + t.path_m) / v;
            (at_goal - t.eta_s).clamp(0.0, UNSERVED_S)
        }
        // Never evaluated: a robot follows a person for their own arrival only, and staying
        // is what a robot does when no waypoint gains, not a waypoint of its own.
        Waypoint::Follow(_) | Waypoint::Stay => UNSERVED_S,
    }
}

/// Distance from a robot to a person: no field starts at a person, so the larger of the
/// straight line and the landmark bound max_g |d(r, g) − d(p, g)| over the person's goals
/// (the triangle inequality through each goal: both are lower bounds of the path, and
/// the landmark bound sees walls between them).
fn person_distance(r: &RobotAt, person: &ArrivalForecast) -> f64 {
    let straight = nalgebra::distance(&r.position, &person.position);
    person
        .goals
        .iter()
        .zip(&person.path_m)
        .map(|(&(g, _, _), &p)| {
            let d = r.to_goal[g];
            if d.is_finite() && p.is_finite() {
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
mod tests {
    use super::*;

    /// Goals on a line at x = 0, 10, 20, …; straight-line distances.
    struct Line(Vec<f64>);

    impl TravelDistances for Line {
        fn to_goal(&self, from: Point2<f64>, g: usize) -> f64 {
            nalgebra::distance(&from, &Point2::new(self.0[g], 0.0))
        }
        fn goal_to_goal(&self, h: usize, g: usize) -> f64 {
            (self.0[h] - self.0[g]).abs()
        }
        fn goal_point(&self, g: usize) -> Option<Point2<f64>> {
            Some(Point2::new(self.0[g], 0.0))
        }
    }

    fn walker(x: f64, goals: &[(usize, f64)], line: &Line, speed: f64) -> ArrivalForecast {
        let position = Point2::new(x, 0.0);
        let path_m: Vec<f64> = goals.iter().map(|&(g, _)| line.to_goal(position, g)).collect();
        ArrivalForecast {
            position,
            goals: goals.iter().zip(&path_m).map(|(&(g, p), &d)| (g, p, d / speed)).collect(),
            path_m,
            followable: true,
            walking: true,
            dwell_s: 0.0,
        }
    }

    fn waiting(g: usize, line: &Line) -> ArrivalForecast {
        ArrivalForecast::arrived(line.goal_point(g).unwrap(), g)
    }

    #[test]
    fn the_person_who_has_arrived_is_served_before_one_still_walking() {
        // Goals at 0, 10, 20, 30. One person waits at 30 (T = 0); another walks to 0 and
        // arrives in 50 s. The lone robot at 15 goes to the one waiting: by hand, the gain
        // there is 1 · (300 − 15) = 285, at goal 0 for the walker e^(−50/30) · 300 = 56.7.
        let line = Line(vec![0.0, 10.0, 20.0, 30.0]);
        let people = [waiting(3, &line), walker(50.0, &[(0, 1.0)], &line, 1.0)];
        let t = place_for_latency(&people, &[Point2::new(15.0, 0.0)], &line, &LatencySettings::default());
        assert_eq!(t[0].waypoint, Waypoint::Goal(3));
        assert_eq!(t[0].target, Point2::new(30.0, 0.0));
        assert!((t[0].expected_latency_s - 15.0).abs() < 1e-9, "{t:?}");
        assert_eq!(t[0].people, vec![0]);
    }

    #[test]
    fn a_lone_robot_does_not_park_between_two_people_who_wait() {
        // Two people wait at 0 and 20; the robot stands at 10, on goal 1 between them.
        // Eq. 9 (and any sum of distances) keeps it there, 10 m from both, serving nobody;
        // it must drive to one of them (each 10 s away; the lower goal on the tie).
        let line = Line(vec![0.0, 10.0, 20.0]);
        let people = [waiting(0, &line), waiting(2, &line)];
        let t = place_for_latency(&people, &[Point2::new(10.0, 0.0)], &line, &LatencySettings::default());
        assert_eq!(t[0].waypoint, Waypoint::Goal(0));
        assert_eq!(t[0].people, vec![0]);
    }

    #[test]
    fn a_sharp_belief_is_committed_to_and_a_flat_one_hedged_by_following() {
        // Goals at 0 and 20; the person at 10 walks at 1 m/s (10 s to either); the robot at
        // 10, 3 m off the line. Sharp (0.95 to goal 1): the robot drives to goal 1 (10.4 m,
        // 0.4 s late), far better than following (3 m + 10 m: 3 s late).
        let line = Line(vec![0.0, 20.0]);
        let robot = [Point2::new(10.0, 3.0)];
        let s = LatencySettings::default();
        let sharp = walker(10.0, &[(0, 0.05), (1, 0.95)], &line, 1.0);
        let t = place_for_latency(&[sharp], &robot, &line, &s);
        assert_eq!(t[0].waypoint, Waypoint::Goal(1));
        // Flat (0.5 / 0.5): at a goal, half the time 20 s away; following, 3 s late for
        // either: it follows, sent to the walking person's position; a standing person
        // it waits for 1.5 m away.
        let mut flat = walker(10.0, &[(0, 0.5), (1, 0.5)], &line, 1.0);
        let t = place_for_latency(std::slice::from_ref(&flat), &robot, &line, &s);
        assert_eq!(t[0].waypoint, Waypoint::Follow(0));
        assert_eq!(t[0].target, Point2::new(10.0, 0.0));
        flat.walking = false;
        let t = place_for_latency(&[flat], &robot, &line, &s);
        assert_eq!(t[0].waypoint, Waypoint::Follow(0));
        assert!((nalgebra::distance(&t[0].target, &Point2::new(10.0, 0.0)) - 1.5).abs() < 1e-9);
        // Trailing a standing person from 1.5 m: 3 s to reach them, then 1.5 + 10 m behind
        // them, 4.5 s after their arrival at either goal (a goal: 0.4 s or 20.4 s).
        let weight = (-10.0f64 / 30.0).exp();
        assert!((t[0].expected_latency_s - weight * 4.5).abs() < 1e-9, "{t:?}");
    }

    #[test]
    fn while_a_person_dwells_a_second_robot_waits_at_their_likely_goal() {
        // Goals at 0 and 20; a person stands at 10 for another 20 s, then walks 10 s to
        // goal 1 (0.7) or goal 0 (0.3). Robot 0 stands beside them, robot 1 at 5. By hand:
        // robot 0 following is 1.5 s late at either goal; robot 1 can reach goal 1 (15 m) in
        // 15 s < 30 s: on time. The first pick is robot 0 following (its gain over nobody is
        // the largest), then robot 1 goes to goal 1, turning its 1.5 s into 0 (robot 1 at
        // goal 0 would only gain 0.3 · 1.5).
        let line = Line(vec![0.0, 20.0]);
        let mut dwelling = walker(10.0, &[(0, 0.3), (1, 0.7)], &line, 1.0);
        dwelling.walking = false;
        dwelling.dwell_s = 20.0;
        for g in &mut dwelling.goals {
            g.2 += 20.0;
        }
        let robots = [Point2::new(11.5, 0.0), Point2::new(5.0, 0.0)];
        let t = place_for_latency(&[dwelling], &robots, &line, &LatencySettings::default());
        assert_eq!(t[0].waypoint, Waypoint::Follow(0));
        assert_eq!(t[1].waypoint, Waypoint::Goal(1));
        let w = (-30.0f64 / 30.0).exp();
        assert!((t[0].expected_latency_s - w * 0.3 * 1.5).abs() < 1e-9, "{t:?}");
        assert!(t[1].expected_latency_s.abs() < 1e-9, "{t:?}");
    }

    #[test]
    fn a_robot_already_at_the_right_goal_stays() {
        let line = Line(vec![0.0, 20.0]);
        let people = [walker(12.0, &[(0, 0.2), (1, 0.8)], &line, 1.0)];
        let t = place_for_latency(&people, &[Point2::new(20.0, 0.0)], &line, &LatencySettings::default());
        assert_eq!(t[0].waypoint, Waypoint::Goal(1));
        assert_eq!(t[0].target, Point2::new(20.0, 0.0));
    }

    #[test]
    fn two_robots_split_two_arrivals_and_a_third_is_not_sent_twice() {
        // Two people wait at 0 and 30; robots at 5, 25 and 29. Robot 2 (1 m away, gain
        // 299) takes goal 3, robot 0 (gain 295) goal 0; robot 1 would be later than both
        // at either, gains nothing and stays.
        let line = Line(vec![0.0, 10.0, 20.0, 30.0]);
        let people = [waiting(0, &line), waiting(3, &line)];
        let robots = [Point2::new(5.0, 0.0), Point2::new(25.0, 0.0), Point2::new(29.0, 0.0)];
        let t = place_for_latency(&people, &robots, &line, &LatencySettings::default());
        assert_eq!(t[0].waypoint, Waypoint::Goal(0));
        assert_eq!(t[2].waypoint, Waypoint::Goal(3));
        assert_eq!(t[1].waypoint, Waypoint::Stay);
        assert_eq!(t[1].target, robots[1]);
        assert!((t[0].expected_latency_s - 5.0).abs() < 1e-9);
        assert!((t[2].expected_latency_s - 1.0).abs() < 1e-9);
        assert_eq!((t[0].people.clone(), t[2].people.clone()), (vec![0], vec![1]));
    }

    #[test]
    fn the_greedy_matches_exhaustive_search_on_one_robot() {
        // One robot: the greedy's single pick is the (person, waypoint) of largest
        // decrease of the objective, checked against every one evaluated directly.
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let line = Line((0..6).map(|i| f64::from(i) * 7.0).collect());
        for _ in 0..200 {
            let people: Vec<ArrivalForecast> = (0..rng.random_range(1..5))
                .map(|_| {
                    let raw: Vec<f64> = (0..6).map(|_| rng.random_range(0.0..1.0)).collect();
                    let sum: f64 = raw.iter().sum();
                    let goals: Vec<(usize, f64)> = raw.iter().enumerate().map(|(g, r)| (g, r / sum)).collect();
                    walker(rng.random_range(0.0..35.0), &goals, &line, rng.random_range(0.6..1.4))
                })
                .collect();
            let robot = Point2::new(rng.random_range(0.0..35.0), rng.random_range(-3.0..3.0));
            let s = LatencySettings::default();
            let t = place_for_latency(&people, &[robot], &line, &s);
            let at = RobotAt::new(robot, &(0..6).collect::<Vec<_>>(), &line);
            // The decrease of the objective when the robot serves person k from w.
            let gain = |k: usize, w: Waypoint| -> f64 {
                let f = &people[k];
                f.goals
                    .iter()
                    .zip(&f.path_m)
                    .map(|(&(goal, p, eta_s), &path_m)| {
                        let weight = p * (-eta_s / s.horizon_s).exp();
                        let term = Term { person: k, goal, probability: p, weight, eta_s, path_m };
                        let l = latency(&at, w, &term, &people, &line, &s);
                        term.weight * (UNSERVED_S - l).max(0.0)
                    })
                    .sum()
            };
            let options: Vec<(usize, Waypoint)> = (0..people.len())
                .flat_map(|k| (0..6).map(Waypoint::Goal).chain([Waypoint::Follow(k)]).map(move |w| (k, w)))
                .collect();
            let most = options.iter().map(|&(k, w)| gain(k, w)).fold(0.0, f64::max);
            let picked = match t[0].waypoint {
                Waypoint::Follow(k) => gain(k, t[0].waypoint),
                Waypoint::Goal(_) => (0..people.len()).map(|k| gain(k, t[0].waypoint)).fold(0.0, f64::max),
                Waypoint::Stay => panic!("no waypoint: {:?}", t[0]),
            };
            assert!((picked - most).abs() < 1e-9 * most.max(1.0), "{:?}: {picked} vs {most}", t[0].waypoint);
        }
    }

    /// The plain greedy the lazy one must agree with: every (robot, person, waypoint)
    /// re-evaluated at every pick. Returns each robot's waypoint.
    fn plain_greedy(people: &[ArrivalForecast], robots: &[Point2<f64>], line: &Line) -> Vec<Option<Waypoint>> {
        let s = LatencySettings::default();
        let terms: Vec<Term> = people
            .iter()
            .enumerate()
            .flat_map(|(k, f)| {
                f.goals.iter().zip(&f.path_m).map(move |(&(goal, p, eta_s), &path_m)| Term {
                    person: k,
                    goal,
                    probability: p,
                    weight: p * (-eta_s / s.horizon_s).exp(),
                    eta_s,
                    path_m,
                })
            })
            .collect();
        let at: Vec<RobotAt> =
            robots.iter().map(|&r| RobotAt::new(r, &(0..line.0.len()).collect::<Vec<_>>(), line)).collect();
        let mut best = vec![UNSERVED_S; terms.len()];
        let mut chosen = vec![None; robots.len()];
        for _ in 0..robots.len() {
            let mut pick: Option<(f64, usize, usize, Waypoint)> = None;
            for r in (0..robots.len()).filter(|&r| chosen[r].is_none()) {
                for (k, f) in people.iter().enumerate() {
                    let ways = f.goals.iter().map(|g| Waypoint::Goal(g.0)).chain([Waypoint::Follow(k)]);
                    for w in ways {
                        let gain: f64 = (0..terms.len())
                            .filter(|&j| terms[j].person == k)
                            .map(|j| {
                                let l = latency(&at[r], w, &terms[j], people, line, &s);
                                terms[j].weight * (best[j] - l).max(0.0)
                            })
                            .sum();
                        if gain > 0.0 && pick.is_none_or(|(g, ..)| gain > g) {
                            pick = Some((gain, r, k, w));
                        }
                    }
                }
            }
            let Some((_, r, k, w)) = pick else { break };
            chosen[r] = Some(w);
            for j in (0..terms.len()).filter(|&j| terms[j].person == k) {
                best[j] = best[j].min(latency(&at[r], w, &terms[j], people, line, &s));
            }
        }
        chosen
    }

    #[test]
    fn the_lazy_greedy_picks_what_the_plain_greedy_picks() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
        let line = Line((0..8).map(|i| f64::from(i) * 5.0).collect());
        for _ in 0..200 {
            let people: Vec<ArrivalForecast> = (0..rng.random_range(1..7))
                .map(|_| {
                    if rng.random_bool(0.3) {
                        return waiting(rng.random_range(0..8), &line);
                    }
                    let raw: Vec<f64> = (0..3).map(|_| rng.random_range(0.01..1.0)).collect();
                    let sum: f64 = raw.iter().sum();
                    let goals: Vec<(usize, f64)> =
                        raw.iter().map(|r| (rng.random_range(0..8), r / sum)).collect::<Vec<_>>();
                    let mut goals = goals;
                    goals.sort_by_key(|g| g.0);
                    goals.dedup_by_key(|g| g.0);
                    walker(rng.random_range(0.0..35.0), &goals, &line, rng.random_range(0.6..1.4))
                })
                .collect();
            let robots: Vec<Point2<f64>> = (0..rng.random_range(1..9))
                .map(|_| Point2::new(rng.random_range(0.0..35.0), rng.random_range(-2.0..2.0)))
                .collect();
            let lazy: Vec<Option<Waypoint>> = place_for_latency(&people, &robots, &line, &LatencySettings::default())
                .iter()
                .map(|t| (t.waypoint != Waypoint::Stay).then_some(t.waypoint))
                .collect();
            assert_eq!(lazy, plain_greedy(&people, &robots, &line));
        }
    }

    #[test]
    fn settings_are_validated_by_name() {
        assert!(LatencySettings::default().validate().is_ok());
        let e = LatencySettings { horizon_s: 0.0, ..Default::default() }.validate().unwrap_err();
        assert_eq!(e.name, "horizon_s");
        let e = LatencySettings { robot_speed_mps: f64::NAN, ..Default::default() }.validate().unwrap_err();
        assert_eq!(e.name, "robot_speed_mps");
        let e = LatencySettings { follow_distance_m: -1.0, ..Default::default() }.validate().unwrap_err();
        assert_eq!(e.name, "follow_distance_m");
    }
}
