//! A simulated robot: declares its liveliness token, publishes its state, and drives
//! straight to its latest placement at 2 m/s (the paper's robot speed), ignoring
//! placements of a superseded predictor (their epoch is below the highest seen). The
//! motion is pure ([`SimRobot::step`]); [`run_robot`] is the Zenoh side.

use foresight_core::geometry::Pose;
use foresight_core::tracking::Stamp;
use foresight_node::codec;
use foresight_node::Keys;
use foresight_wire::proto;
use foresight_wire::{stamp_to_proto, EpochGate};
use nalgebra::Point2;
use std::future::Future;
use std::time::Duration;
use tracing::warn;

/// One robot's simulated state.
#[derive(Debug, Clone, PartialEq)]
pub struct SimRobot {
    pub id: String,
    pub pose: Pose,
    pub speed_mps: f64,
    pub available: bool,
    /// The latest placement's target, if any.
    pub target: Option<Pose>,
    /// The highest predictor epoch seen in a placement.
    pub epoch: EpochGate,
}

impl SimRobot {
    pub fn new(id: impl Into<String>, pose: Pose) -> Self {
        Self { id: id.into(), pose, speed_mps: 2.0, available: true, target: None, epoch: EpochGate::default() }
    }

    /// Takes a placement addressed to this robot from the current predictor; others,
    /// and those of a superseded predictor, are ignored. Returns whether it was taken.
    pub fn follow(&mut self, placement: &proto::Placement) -> bool {
        if placement.robot_id != self.id || !self.epoch.admit(placement.epoch) {
            return false;
        }
        match &placement.target {
            Some(t) if t.x.is_finite() && t.y.is_finite() && t.theta.is_finite() => {
                self.target = Some(Pose::new(t.x, t.y, t.theta));
                true
            }
            _ => false,
        }
    }

    /// Distance left to the target.
    pub fn distance_to_target(&self) -> Option<f64> {
        self.target.map(|t| nalgebra::distance(&t.position(), &self.pose.position()))
    }

    /// Drives toward the target for `dt_s` seconds, straight; on arrival takes its heading.
    pub fn step(&mut self, dt_s: f64) {
        let Some(t) = self.target else { return };
        let to: Point2<f64> = t.position();
        let d = to - self.pose.position();
        let left = d.norm();
        let step = self.speed_mps * dt_s;
        if left <= step {
            self.pose = t;
        } else {
            let p = self.pose.position() + d * (step / left);
            self.pose = Pose::new(p.x, p.y, d.y.atan2(d.x));
        }
    }

    /// The RobotState message at `stamp`.
    pub fn state(&self, stamp: Stamp) -> proto::RobotState {
        proto::RobotState {
            stamp: Some(stamp_to_proto(stamp)),
            robot_id: self.id.clone(),
            pose: Some(self.pose.into()),
            available: self.available,
            level: String::new(),
        }
    }
}

/// Runs a simulated robot on `session` until `shutdown` resolves: liveliness token
/// `alive/robot/ID`, state every `period`, placements followed (first the latest one the
/// predictor has for it, asked for with a `get`: a robot restarted mid-day goes on at
/// once); `on_placement` sees each placement taken. Returns the robot's final state.
pub async fn run_robot(
    session: &zenoh::Session,
    keys: &Keys,
    mut robot: SimRobot,
    period: Duration,
    shutdown: impl Future,
    mut on_placement: impl FnMut(&SimRobot, &proto::Placement),
) -> zenoh::Result<SimRobot> {
    let _token = session.liveliness().declare_token(keys.robot_alive(&robot.id)).await?;
    let placements = session.declare_subscriber(keys.placement(&robot.id)).await?;
    let state_key = keys.robot_state(&robot.id);
    let latest = session.get(keys.placement(&robot.id)).timeout(Duration::from_secs(1)).await?;
    while let Ok(reply) = latest.recv_async().await {
        let Ok(sample) = reply.result() else { continue };
        if let Ok(p) = codec::decode_bytes::<proto::Placement>(&sample.payload().to_bytes()) {
            if robot.follow(&p) {
                on_placement(&robot, &p);
            }
        }
    }
    tokio::pin!(shutdown);
    let mut timer = tokio::time::interval(period);
    loop {
        tokio::select! {
            _ = &mut shutdown => break,
            _ = timer.tick() => {
                robot.step(period.as_secs_f64());
                let state = robot.state(foresight_node::now());
                codec::put(session, &state_key, &state).await?;
            }
            sample = placements.recv_async() => {
                let Ok(sample) = sample else { break };
                match codec::decode_bytes::<proto::Placement>(&sample.payload().to_bytes()) {
                    Ok(p) => {
                        if robot.follow(&p) {
                            on_placement(&robot, &p);
                        }
                    }
                    Err(e) => warn!(robot = robot.id, "bad placement: {e}"),
                }
            }
        }
    }
    Ok(robot)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn placement(robot: &str, x: f64, y: f64) -> proto::Placement {
        proto::Placement {
            stamp: None,
            robot_id: robot.into(),
            target: Some(proto::Pose2D { x, y, theta: 1.0 }),
            expected_distance_m: 0.0,
            person_ids: vec![],
            epoch: 0,
            expected_latency_s: None,
            level: String::new(),
        }
    }

    #[test]
    fn drives_at_its_speed_and_stops_on_the_target() {
        let mut r = SimRobot::new("r1", Pose::new(0.0, 0.0, 0.0));
        assert!(!r.follow(&placement("r2", 9.0, 9.0)));
        assert_eq!(r.target, None, "someone else's placement");
        assert!(r.follow(&placement("r1", 3.0, 0.0)));
        r.step(1.0);
        assert!((r.pose.x - 2.0).abs() < 1e-12);
        assert!((r.distance_to_target().unwrap() - 1.0).abs() < 1e-12);
        r.step(1.0);
        assert_eq!(r.pose, Pose::new(3.0, 0.0, 1.0));
        assert_eq!(r.state(5.0).pose.unwrap().x, 3.0);
    }

    #[test]
    fn placements_of_a_superseded_predictor_are_ignored() {
        let mut r = SimRobot::new("r1", Pose::new(0.0, 0.0, 0.0));
        let at = |x, epoch| proto::Placement { epoch, ..placement("r1", x, 0.0) };
        assert!(r.follow(&at(1.0, 500)));
        assert!(r.follow(&at(2.0, 2_000)), "the new leader");
        assert!(!r.follow(&at(9.0, 500)), "the old leader, resumed");
        assert_eq!(r.target.map(|t| t.x), Some(2.0));
    }
}
