//! The robots the engine places: liveliness, last state, availability; bounded.

use foresight_core::tracking::RobotObs;
use nalgebra::Point2;
use std::collections::BTreeMap;

/// What the engine knows about one robot.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Robot {
    /// Its liveliness token is up.
    pub alive: bool,
    /// Its newest state.
    pub state: Option<RobotObs>,
}

impl Robot {
    /// Where it is, when it may be placed: alive, a state received, and available.
    pub fn eligible(&self) -> Option<Point2<f64>> {
        let s = self.state.as_ref()?;
        (self.alive && s.available).then(|| s.pose.position())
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

    /// A robot's slot, made if needed. When all `max` are taken, a robot without a
    /// liveliness token (the one with the oldest state) gives its slot up: states alone
    /// never lock out robots that announce themselves. Full of live robots: refused.
    fn entry(&mut self, id: &str) -> Result<&mut Robot, RobotRejected> {
        if !self.robots.contains_key(id) {
            if self.robots.len() >= self.max {
                let oldest_tokenless = self
                    .robots
                    .iter()
                    .filter(|(_, r)| !r.alive)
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

    /// A robot's state; an older one than the newest known is stale.
    pub fn observe(&mut self, r: RobotObs) -> Result<(), RobotRejected> {
        let robot = self.entry(&r.robot_id)?;
        if robot.state.as_ref().is_some_and(|s| r.stamp < s.stamp) {
            return Err(RobotRejected::Stale);
        }
        robot.state = Some(r);
        Ok(())
    }

    /// A robot's liveliness token appeared (`true`) or disappeared (`false`). A robot
    /// whose token went keeps its last state, without a token: it is not placed, and it
    /// is the first to give its slot up to a new robot. When its token comes back (a
    /// router restart takes every token away and gives them back), it is placed at once
    /// from that state instead of waiting for its next one. Returns whether anything
    /// changed.
    pub fn set_alive(&mut self, id: &str, alive: bool) -> Result<bool, RobotRejected> {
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

    /// Robots with a liveliness token.
    pub fn live(&self) -> usize {
        self.robots.values().filter(|r| r.alive).count()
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
            robots.observe(state(&format!("flood{i}"), f64::from(i))).unwrap();
            assert!(robots.len() <= 3);
        }
        // Real robots announce themselves and take the slots.
        for id in ["a", "b", "c"] {
            assert_eq!(robots.set_alive(id, true), Ok(true));
            robots.observe(state(id, 1e6)).unwrap();
        }
        assert_eq!((robots.live(), robots.available()), (3, 3));
        // Full of live robots: new ones are refused, by state or by token.
        assert_eq!(robots.observe(state("late", 1e6)), Err(RobotRejected::Refused));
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
        robots.observe(state("r1", 10.0)).unwrap();
        assert!(robots.get("r1").unwrap().eligible().is_some());
        // The router goes away: the token with it; the robot is not placed.
        assert_eq!(robots.set_alive("r1", false), Ok(true));
        assert_eq!((robots.live(), robots.available()), (0, 0));
        // The router is back, and the token: placed from the state it had, no new state needed.
        assert_eq!(robots.set_alive("r1", true), Ok(true));
        assert_eq!(robots.get("r1").unwrap().eligible(), Some(Point2::new(1.0, 1.0)));
    }
}
