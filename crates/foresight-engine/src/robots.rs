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

    fn entry(&mut self, id: &str) -> Result<&mut Robot, RobotRejected> {
        if !self.robots.contains_key(id) {
            if self.robots.len() >= self.max {
                return Err(RobotRejected::Refused);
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

    /// A robot's liveliness token appeared (`true`) or disappeared (`false`: the robot is
    /// forgotten). Returns whether anything changed.
    pub fn set_alive(&mut self, id: &str, alive: bool) -> Result<bool, RobotRejected> {
        if alive {
            let robot = self.entry(id)?;
            let changed = !robot.alive;
            robot.alive = true;
            Ok(changed)
        } else {
            Ok(self.robots.remove(id).is_some())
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
