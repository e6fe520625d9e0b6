//! A person's walk from one object to the next: timed poses plus the objects at both ends.

use crate::geometry::Pose;
use nalgebra::Point2;

/// One pose of a trajectory, `t` seconds after its start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimedPose {
    pub t: f64,
    pub pose: Pose,
}

/// A test or training trajectory on one floor (objects are indices into the scenario).
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    pub id: String,
    /// The object the person used last; `None` when that interaction was not observed.
    pub start_object: Option<usize>,
    /// The object the person walks to; its region is the true goal.
    pub goal_object: usize,
    pub poses: Vec<TimedPose>,
}

/// Below this a person has not moved between two poses, metres.
const STILL_M: f64 = 0.01;

impl Trajectory {
    /// Indices of the poses at which a prediction is made: the person is visible and
    /// moving (docs/method.md §4), i.e. is somewhere else at the next pose. A pause (the same
    /// position twice) and the arrival pose, which has no next one, are not predicted on.
    pub fn observed(&self) -> Vec<usize> {
        (0..self.poses.len().saturating_sub(1))
            .filter(|&i| (self.poses[i + 1].pose.position() - self.poses[i].pose.position()).norm() > STILL_M)
            .collect()
    }

    /// The observed poses themselves.
    pub fn observations(&self) -> Vec<Pose> {
        self.observed().into_iter().map(|i| self.poses[i].pose).collect()
    }

    /// Time of the last pose (arrival), seconds.
    pub fn duration(&self) -> f64 {
        self.poses.last().map_or(0.0, |p| p.t)
    }

    /// Position at time `t`, linearly interpolated between poses, clamped to both ends.
    pub fn position_at(&self, t: f64) -> Point2<f64> {
        let p = &self.poses;
        if t <= p[0].t {
            return p[0].pose.position();
        }
        for w in p.windows(2) {
            if t <= w[1].t {
                let span = w[1].t - w[0].t;
                let f = if span > 0.0 { (t - w[0].t) / span } else { 1.0 };
                return w[0].pose.position() + (w[1].pose.position() - w[0].pose.position()) * f;
            }
        }
        p[p.len() - 1].pose.position()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn traj(points: &[(f64, f64, f64)]) -> Trajectory {
        Trajectory {
            id: "t".into(),
            start_object: None,
            goal_object: 0,
            poses: points.iter().map(|&(t, x, y)| TimedPose { t, pose: Pose::new(x, y, 0.0) }).collect(),
        }
    }

    #[test]
    fn pauses_and_arrival_are_not_observed() {
        let t = traj(&[(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (2.0, 1.0, 0.0), (3.0, 2.0, 0.0)]);
        assert_eq!(t.observed(), vec![1, 2]);
        assert_eq!(t.position_at(1.5), Point2::new(0.5, 0.0));
        assert_eq!(t.position_at(9.0), Point2::new(2.0, 0.0));
        assert_eq!(t.duration(), 3.0);
    }
}
