//! The robots the engine places: presence, last state, availability; bounded.
//!
//! A robot is present while its liveliness token is up (Zenoh robots), or, for a robot
//! whose adapter declared a lease (ROS 2, LCM and Open-RMF robots, which have no token),
//! while its states keep coming at most the lease apart, by their receive times. Presence
//! is decided here, in explicit time, so a recording replays it exactly.

use foresight_core::tracking::{RobotObs, Stamp};
use nalgebra::Point2;
use std::collections::BTreeMap;

/// What the engine knows about one robot.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Robot {
    /// Its liveliness token is up.
    pub alive: bool,
    /// Its newest state.
    pub state: Option<RobotObs>,
    /// Its states keep it present, at most this many seconds apart (declared by its adapter).
    pub lease_s: Option<f64>,
    /// Present by its states until then: the newest state's receive time plus the lease.
    pub heard_until: Option<Stamp>,
    /// The building level of its newest state (0 on a one-level site).
    level: usize,
}

impl Robot {
    /// Its token is up, or its states came within their lease.
    pub fn present(&self) -> bool {
        self.alive || self.heard_until.is_some()
    }

    /// The building level it is on: its newest state's.
    pub fn level(&self) -> usize {
        self.level
    }

    /// Where it is, when it may be placed: present, a state received, and available.
    pub fn eligible(&self) -> Option<Point2<f64>> {
        let s = self.state.as_ref()?;
        (self.present() && s.available).then(|| s.pose.position())
    }
}

/// Which robots may ride lifts to other levels (`[placement] lift_robots`): with the latency
/// objective such a robot may be sent to any level a lift joins to its own; every other
/// robot serves its own level only.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub enum LiftRobots {
    /// None (the default: a robot rides a lift only where the site says so).
    #[default]
    Nobody,
    /// Every robot.
    Everyone,
    /// The robots of these ids.
    Named(std::collections::BTreeSet<String>),
}

impl LiftRobots {
    /// Whether robot `id` may ride lifts.
    pub fn admits(&self, id: &str) -> bool {
        match self {
            LiftRobots::Nobody => false,
            LiftRobots::Everyone => true,
            LiftRobots::Named(ids) => ids.contains(id),
        }
    }
}

/// The robots of a site, in id order, at most `max` of them.
#[derive(Debug, Clone, Default)]
pub struct Robots {
    max: usize,
    robots: BTreeMap<String, Robot>,
}

/// Why a robot's input was not taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RobotRejected {
    /// A new robot while `max` are known.
    Refused,
    /// Older than the robot's newest state.
    Stale,
}

impl Robots {
    pub fn new(max: usize) -> Self {
        Self { max, robots: BTreeMap::new() }
    }

    /// A robot's slot, made if needed. When all `max` are taken, a robot that is not
    /// present (the one with the oldest state) gives its slot up: states alone never lock
    /// out robots that announce themselves. Full of present robots: refused.
    fn entry(&mut self, id: &str) -> Result<&mut Robot, RobotRejected> {
        if !self.robots.contains_key(id) {
            if self.robots.len() >= self.max {
                let oldest_tokenless = self
                    .robots
                    .iter()
                    .filter(|(_, r)| !r.present())
                    .min_by(|a, b| {
                        let stamp = |r: &Robot| r.state.as_ref().map_or(f64::NEG_INFINITY, |s| s.stamp);
                        stamp(a.1).total_cmp(&stamp(b.1))
                    })
                    .map(|(id, _)| id.clone());
                let Some(evicted) = oldest_tokenless else { return Err(RobotRejected::Refused) };
                self.robots.remove(&evicted);
            }
            self.robots.insert(id.to_owned(), Robot::default());
        }
        Ok(self.robots.get_mut(id).expect("inserted above"))
    }

    /// A robot's state on `level`, received at `received`; an older one than the newest
    /// known is stale. A robot with a lease is present until `received` plus the lease.
    pub fn observe(&mut self, r: RobotObs, level: usize, received: Stamp) -> Result<(), RobotRejected> {
        let robot = self.entry(&r.robot_id)?;
        if robot.state.as_ref().is_some_and(|s| r.stamp < s.stamp) {
            return Err(RobotRejected::Stale);
        }
        if let Some(lease) = robot.lease_s {
            robot.heard_until = Some(robot.heard_until.map_or(received + lease, |t| t.max(received + lease)));
        }
        robot.state = Some(r);
        robot.level = level;
        Ok(())
    }

    /// Declares that the robot `id` is present while its states come at most `lease_s`
    /// apart, from its next state on. Anything but a positive, finite time ends the
    /// declaration and the presence it gave, at once (the robot left: another level, its
    /// fleet said so).
    pub fn set_lease(&mut self, id: &str, lease_s: f64) -> Result<(), RobotRejected> {
        let robot = self.entry(id)?;
        robot.lease_s = (lease_s.is_finite() && lease_s > 0.0).then_some(lease_s);
        if robot.lease_s.is_none() {
            robot.heard_until = None;
        }
        Ok(())
    }

    /// Robots whose states stopped for longer than their lease by `now` are no longer
    /// present; returns their ids, in id order.
    pub fn expire(&mut self, now: Stamp) -> Vec<String> {
        let mut gone = Vec::new();
        for (id, r) in &mut self.robots {
            if r.heard_until.is_some_and(|t| t < now) {
                r.heard_until = None;
                gone.push(id.clone());
            }
        }
        gone
    }

    /// A robot's liveliness token appeared (`true`) or disappeared (`false`). A robot
    /// whose token went keeps its last state, without a token: unless its states keep it
    /// present by a lease, it is not placed, and it is the first to give its slot up to a
    /// new robot. When its token comes back (a router restart takes every token away and
    /// gives them back), it is placed at once from that state instead of waiting for its
    /// next one. Returns whether anything changed.
    pub(crate) fn set_alive(&mut self, id: &str, alive: bool) -> Result<bool, RobotRejected> {
        if alive {
            let robot = self.entry(id)?;
            let changed = !robot.alive;
            robot.alive = true;
            Ok(changed)
        } else {
            Ok(self.robots.get_mut(id).is_some_and(|r| std::mem::replace(&mut r.alive, false)))
        }
    }

    pub fn get(&self, id: &str) -> Option<&Robot> {
        self.robots.get(id)
    }

    /// Every robot, in id order.
    pub fn iter(&self) -> impl Iterator<Item = (&str, &Robot)> {
        self.robots.iter().map(|(id, r)| (id.as_str(), r))
    }

    /// Robots present (a token, or states within their lease).
    pub fn live(&self) -> usize {
        self.robots.values().filter(|r| r.present()).count()
    }

    /// Robots that may be placed now.
    pub fn available(&self) -> usize {
        self.robots.values().filter(|r| r.eligible().is_some()).count()
    }

    pub fn len(&self) -> usize {
        self.robots.len()
    }

    pub fn is_empty(&self) -> bool {
        self.robots.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use foresight_core::geometry::Pose;

    fn state(id: &str, stamp: f64) -> RobotObs {
        RobotObs { stamp, robot_id: id.into(), pose: Pose::new(1.0, 1.0, 0.0), available: true }
    }

    #[test]
    fn states_without_a_token_never_lock_out_robots_with_one() {
        let mut robots = Robots::new(3);
        // A flood of 100,000 ids that only publish states: memory stays at `max` entries.
        for i in 0..100_000 {
            robots.observe(state(&format!("flood{i}"), f64::from(i)), 0, f64::from(i)).unwrap();
            assert!(robots.len() <= 3);
        }
        // Real robots announce themselves and take the slots.
        for id in ["a", "b", "c"] {
            assert_eq!(robots.set_alive(id, true), Ok(true));
            robots.observe(state(id, 1e6), 0, 1e6).unwrap();
        }
        assert_eq!((robots.live(), robots.available()), (3, 3));
        // Full of live robots: new ones are refused, by state or by token.
        assert_eq!(robots.observe(state("late", 1e6), 0, 1e6), Err(RobotRejected::Refused));
        assert_eq!(robots.set_alive("late", true), Err(RobotRejected::Refused));
        // A robot that leaves frees its slot for a new one.
        assert_eq!(robots.set_alive("a", false), Ok(true));
        assert_eq!(robots.set_alive("a", false), Ok(false), "already gone");
        assert_eq!(robots.set_alive("late", true), Ok(true));
        assert_eq!(robots.live(), 3);
        assert!(robots.get("a").is_none(), "the tokenless robot gave its slot up");
    }

    #[test]
    fn a_robot_whose_token_comes_back_is_placed_from_its_last_state() {
        let mut robots = Robots::new(4);
        robots.set_alive("r1", true).unwrap();
        robots.observe(state("r1", 10.0), 0, 10.0).unwrap();
        assert!(robots.get("r1").unwrap().eligible().is_some());
        // The router goes away: the token with it; the robot is not placed.
        assert_eq!(robots.set_alive("r1", false), Ok(true));
        assert_eq!((robots.live(), robots.available()), (0, 0));
        // The router is back, and the token: placed from the state it had, no new state needed.
        assert_eq!(robots.set_alive("r1", true), Ok(true));
        assert_eq!(robots.get("r1").unwrap().eligible(), Some(Point2::new(1.0, 1.0)));
    }

    #[test]
    fn a_leased_robot_is_present_while_its_states_come_within_the_lease() {
        let mut robots = Robots::new(4);
        robots.set_lease("r1", 2.0).unwrap();
        assert_eq!(robots.live(), 0, "declared, not heard");
        // Heard at receive times 100 and 101.5 (its own stamps are the robot's clock).
        robots.observe(state("r1", 7.0), 0, 100.0).unwrap();
        assert_eq!((robots.live(), robots.available()), (1, 1));
        robots.observe(state("r1", 8.0), 0, 101.5).unwrap();
        // Present until 103.5, the newest receive time plus the lease.
        assert!(robots.expire(103.5).is_empty());
        assert_eq!(robots.expire(103.6), vec!["r1".to_string()]);
        assert_eq!((robots.live(), robots.available()), (0, 0));
        assert!(robots.expire(200.0).is_empty(), "gone once");
        // Its next state brings it back; a token that comes and goes leaves the lease as it
        // was; an ended lease ends its presence at once, until it is declared again.
        robots.observe(state("r1", 9.0), 0, 300.0).unwrap();
        assert_eq!(robots.live(), 1);
        assert_eq!(robots.set_alive("r1", true), Ok(true));
        assert_eq!(robots.set_alive("r1", false), Ok(true));
        assert_eq!(robots.live(), 1, "still within its lease");
        robots.set_lease("r1", 0.0).unwrap();
        assert_eq!(robots.live(), 0);
        robots.observe(state("r1", 10.0), 0, 301.0).unwrap();
        assert_eq!(robots.live(), 0, "no lease: its states alone do not make it present");
        robots.set_lease("r1", 2.0).unwrap();
        robots.observe(state("r1", 11.0), 0, 302.0).unwrap();
        assert_eq!(robots.live(), 1);
        // A robot without a lease is not made present by its states.
        robots.observe(state("r2", 1.0), 0, 301.0).unwrap();
        assert!(robots.get("r2").unwrap().eligible().is_none());
        // A present leased robot keeps its slot against state-only robots.
        let mut full = Robots::new(1);
        full.set_lease("r1", 2.0).unwrap();
        full.observe(state("r1", 1.0), 0, 10.0).unwrap();
        assert_eq!(full.observe(state("flood", 1.0), 0, 10.0), Err(RobotRejected::Refused));
        // A lease that is not a positive, finite time ends the declaration.
        full.set_lease("r1", f64::NAN).unwrap();
        assert_eq!(full.live(), 0);
    }
}
