//! The robots of the latency objective: where each starts, on which level, whether it may
//! ride lifts ([`RobotStart`]), and what the objective reads of a site for them
//! ([`SiteTravel`]: one map, or a building's levels), looked up once per round ([`RobotAt`]).

use super::{following_latency, ArrivalForecast, Term, TravelDistances, UNSERVED_S};
use nalgebra::Point2;

/// A robot as the objective places it: where it is, on which level of the site (0 on a
/// site of one map), and whether it may ride lifts to the other levels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotStart {
    pub position: Point2<f64>,
    pub level: usize,
    pub rides_lifts: bool,
}

impl RobotStart {
    /// A robot on a site of one map.
    pub fn on_map(position: Point2<f64>) -> Self {
        Self { position, level: 0, rides_lifts: false }
    }
}

/// How a robot reaches a person ([`SiteTravel::robot_to_person`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PersonReach {
    /// Both on the same map: the objective bounds the path itself (no field starts at a
    /// person: the straight line and the landmark bound through the person's goals).
    SameMap,
    /// On another level, reached by lift: the path's length, metres of driving (the ride's
    /// time at the robot's speed included), and where it comes out on the person's level.
    Via { length_m: f64, landing: Point2<f64> },
    /// Not at all (another level, and the robot may not ride, or no lift joins them).
    Never,
}

/// What the objective reads of a site: every [`TravelDistances`] is a site of one map
/// (every robot and person on it), and a building's levels joined by lifts is another
/// (`crate::building::BuildingDrives`), where a robot's paths depend on its level and on
/// whether it may ride.
pub trait SiteTravel {
    /// Path lengths from the robot to each of `goals`, metres of driving (∞: unreachable).
    fn robot_to_goals(&self, robot: &RobotStart, goals: &[usize]) -> Vec<f64>;
    /// How the robot reaches the person.
    fn robot_to_person(&self, robot: &RobotStart, person: &ArrivalForecast) -> PersonReach;
    /// [`Self::robot_to_person`] for each of `people` (a site whose robot paths need a search
    /// of their own does it once for all of them).
    fn robot_to_people(&self, robot: &RobotStart, people: &[ArrivalForecast]) -> Vec<PersonReach> {
        people.iter().map(|p| self.robot_to_person(robot, p)).collect()
    }
    /// The drive from goal `h`'s goal point to goal `g`'s, metres.
    fn goal_drive_m(&self, h: usize, g: usize) -> f64;
    /// Goal `g`'s goal point: where a robot sent to wait there goes.
    fn wait_point(&self, g: usize) -> Option<Point2<f64>>;
    /// The level goal `g` is on; `None` on a site of one map (every goal is on the robot's).
    fn goal_level(&self, g: usize) -> Option<usize>;
}

impl<T: TravelDistances + ?Sized> SiteTravel for T {
    fn robot_to_goals(&self, robot: &RobotStart, goals: &[usize]) -> Vec<f64> {
        self.to_goals(robot.position, goals)
    }
    fn robot_to_person(&self, _: &RobotStart, _: &ArrivalForecast) -> PersonReach {
        PersonReach::SameMap
    }
    fn goal_drive_m(&self, h: usize, g: usize) -> f64 {
        self.goal_to_goal(h, g)
    }
    fn wait_point(&self, g: usize) -> Option<Point2<f64>> {
        self.goal_point(g)
    }
    fn goal_level(&self, _: usize) -> Option<usize> {
        None
    }
}

/// A robot as the objective reads it: where it is, its path length to every goal of the
/// round (indexed by goal, ∞ for goals no term has), looked up once per round, and how it
/// reaches each person (empty on a site of one map: every person is on its map).
pub(super) struct RobotAt {
    pub(super) start: RobotStart,
    pub(super) to_goal: Vec<f64>,
    to_person: Vec<PersonReach>,
    /// Per goal, whether it is on another level than the robot's (empty on a site of one
    /// map): a robot that may not ride follows nobody there, and no landmark bound is taken
    /// through it (a person's path there and the robot's are not of one metric: stairs, and
    /// rides at walking speed).
    elsewhere: Vec<bool>,
}

impl RobotAt {
    /// Every robot, with its path to each goal the terms name and to every person.
    pub(super) fn all(
        robots: &[RobotStart],
        terms: &[Term],
        people: &[ArrivalForecast],
        travel: &impl SiteTravel,
    ) -> Vec<RobotAt> {
        let mut goals: Vec<usize> = terms.iter().map(|t| t.goal).collect();
        goals.sort_unstable();
        goals.dedup();
        robots.iter().map(|r| RobotAt::new(r, &goals, people, travel)).collect()
    }

    pub(super) fn new(
        start: &RobotStart,
        goals: &[usize],
        people: &[ArrivalForecast],
        travel: &impl SiteTravel,
    ) -> Self {
        let mut to_goal = vec![f64::INFINITY; goals.iter().max().map_or(0, |g| g + 1)];
        for (&g, d) in goals.iter().zip(travel.robot_to_goals(start, goals)) {
            to_goal[g] = d;
        }
        let mut to_person = travel.robot_to_people(start, people);
        if to_person.iter().all(|r| *r == PersonReach::SameMap) {
            to_person.clear();
        }
        let mut elsewhere = vec![false; to_goal.len()];
        for &g in goals {
            elsewhere[g] = travel.goal_level(g).is_some_and(|l| l != start.level);
        }
        if !elsewhere.contains(&true) {
            elsewhere.clear();
        }
        Self { start: *start, to_goal, to_person, elsewhere }
    }

    /// Whether goal `g` is on another level than the robot's.
    pub(super) fn elsewhere(&self, g: usize) -> bool {
        self.elsewhere.get(g).copied().unwrap_or(false)
    }

    /// The latency of term `t` when the robot follows its person ([`following_latency`]),
    /// unless it cannot follow them to the term's goal.
    pub(super) fn following(&self, reach: f64, keep: f64, t: &Term, v: f64) -> f64 {
        if !self.start.rides_lifts && self.elsewhere(t.goal) {
            UNSERVED_S
        } else {
            following_latency(reach, keep, t, v)
        }
    }

    /// How it reaches person `k`.
    pub(super) fn reach(&self, k: usize) -> PersonReach {
        self.to_person.get(k).copied().unwrap_or(PersonReach::SameMap)
    }
}
