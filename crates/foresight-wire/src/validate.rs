//! Decoded protobuf messages → the core's observation types (wire types stop here).
//!
//! Every message is converted by hand (`TryFrom`) through the core's [`Check`], which
//! names the message and the field of every rejection.

use crate::proto;
use foresight_core::geometry::Pose;
use foresight_core::tracking::{
    Check, Detection, InteractionObs, InteractionTarget, InvalidMessage, RangeObs, RobotObs,
};

fn stamp(t: Option<prost_types::Timestamp>) -> Option<(i64, i32)> {
    t.map(|t| (t.seconds, t.nanos))
}

fn pose(p: Option<proto::Pose2D>) -> Option<Pose> {
    p.map(|p| Pose::new(p.x, p.y, p.theta))
}

const SENSOR_POSE: [&str; 4] = ["sensor_pose", "sensor_pose.x", "sensor_pose.y", "sensor_pose.theta"];

impl TryFrom<proto::PersonDetection> for Detection {
    type Error = InvalidMessage;
    fn try_from(m: proto::PersonDetection) -> Result<Self, InvalidMessage> {
        let c = Check { message: "PersonDetection" };
        let confidence = m.confidence;
        if !confidence.is_finite() {
            return Err(InvalidMessage::NotFinite { message: c.message, field: "confidence" });
        }
        Ok(Detection {
            stamp: c.stamp(stamp(m.stamp))?,
            sensor_id: c.id("sensor_id", m.sensor_id)?,
            sensor_pose: c.pose(SENSOR_POSE, pose(m.sensor_pose))?,
            person_id: c.id("person_id", m.person_id)?,
            bearing: c.finite("bearing", m.bearing)?,
            range: m.range.map(|r| c.range("range", r)).transpose()?,
            body_yaw: m.body_yaw.map(|y| c.finite("body_yaw", y)).transpose()?,
            confidence,
        })
    }
}

impl TryFrom<proto::RangeReading> for RangeObs {
    type Error = InvalidMessage;
    fn try_from(m: proto::RangeReading) -> Result<Self, InvalidMessage> {
        let c = Check { message: "RangeReading" };
        Ok(RangeObs {
            stamp: c.stamp(stamp(m.stamp))?,
            sensor_id: c.id("sensor_id", m.sensor_id)?,
            sensor_pose: c.pose(SENSOR_POSE, pose(m.sensor_pose))?,
            person_id: c.id("person_id", m.person_id)?,
            bearing: c.finite("bearing", m.bearing)?,
            range: c.range("range", m.range)?,
        })
    }
}

impl TryFrom<proto::Interaction> for InteractionObs {
    type Error = InvalidMessage;
    fn try_from(m: proto::Interaction) -> Result<Self, InvalidMessage> {
        let c = Check { message: "Interaction" };
        let stamp = c.stamp(stamp(m.stamp))?;
        let sensor_id = c.id("sensor_id", m.sensor_id)?;
        let person_id = c.id("person_id", m.person_id)?;
        let target = if !m.object_id.is_empty() {
            InteractionTarget::Object(m.object_id)
        } else {
            if m.object_class.is_empty() {
                return Err(InvalidMessage::Empty { message: c.message, field: "object_id" });
            }
            let class = m.object_class;
            let p = c.pose(["position", "position.x", "position.y", "position.theta"], pose(m.position))?;
            InteractionTarget::Class { class, position: p.position() }
        };
        Ok(InteractionObs { stamp, sensor_id, person_id, target })
    }
}

impl TryFrom<proto::RobotState> for RobotObs {
    type Error = InvalidMessage;
    fn try_from(m: proto::RobotState) -> Result<Self, InvalidMessage> {
        let c = Check { message: "RobotState" };
        Ok(RobotObs {
            stamp: c.stamp(stamp(m.stamp))?,
            robot_id: c.id("robot_id", m.robot_id)?,
            pose: c.pose(["pose", "pose.x", "pose.y", "pose.theta"], pose(m.pose))?,
            available: m.available,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point2;

    fn ts(seconds: i64, nanos: i32) -> Option<prost_types::Timestamp> {
        Some(prost_types::Timestamp { seconds, nanos })
    }
    fn pose(x: f64, y: f64, theta: f64) -> Option<proto::Pose2D> {
        Some(proto::Pose2D { x, y, theta })
    }
    fn detection() -> proto::PersonDetection {
        proto::PersonDetection {
            stamp: ts(100, 500_000_000),
            sensor_id: "cam".into(),
            sensor_pose: pose(1.0, 2.0, 0.5),
            person_id: "p1".into(),
            bearing: 0.1,
            range: Some(2.0),
            body_yaw: None,
            confidence: 0.9,
            level: String::new(),
        }
    }

    /// One case: a mutation of a valid detection and the expected error (None: valid).
    fn check(mutate: impl FnOnce(&mut proto::PersonDetection), expected: Option<InvalidMessage>) {
        let mut m = detection();
        mutate(&mut m);
        assert_eq!(Detection::try_from(m).err(), expected);
    }

    #[test]
    fn detection_fields_are_checked() {
        use InvalidMessage::*;
        let m = "PersonDetection";
        check(|_| {}, None);
        check(|d| d.stamp = None, Some(Missing { message: m, field: "stamp" }));
        check(|d| d.stamp = ts(1, -1), Some(OutOfRange { message: m, field: "stamp.nanos", value: -1.0 }));
        check(|d| d.sensor_id.clear(), Some(Empty { message: m, field: "sensor_id" }));
        check(|d| d.person_id.clear(), Some(Empty { message: m, field: "person_id" }));
        check(|d| d.person_id = "a/b".into(), Some(NotKeyChunk { message: m, field: "person_id" }));
        check(|d| d.sensor_id = "**".into(), Some(NotKeyChunk { message: m, field: "sensor_id" }));
        check(|d| d.sensor_pose = None, Some(Missing { message: m, field: "sensor_pose" }));
        check(|d| d.sensor_pose = pose(f64::NAN, 0.0, 0.0), Some(NotFinite { message: m, field: "sensor_pose.x" }));
        check(
            |d| d.sensor_pose = pose(0.0, 0.0, f64::INFINITY),
            Some(NotFinite { message: m, field: "sensor_pose.theta" }),
        );
        check(|d| d.bearing = f64::NAN, Some(NotFinite { message: m, field: "bearing" }));
        check(|d| d.range = Some(f64::NEG_INFINITY), Some(NotFinite { message: m, field: "range" }));
        check(|d| d.range = Some(-0.5), Some(OutOfRange { message: m, field: "range", value: -0.5 }));
        check(|d| d.range = None, None);
        check(|d| d.body_yaw = Some(f64::NAN), Some(NotFinite { message: m, field: "body_yaw" }));
        check(|d| d.confidence = f32::NAN, Some(NotFinite { message: m, field: "confidence" }));
    }

    #[test]
    fn detection_converts_stamp_and_optionals() {
        let d = Detection::try_from(detection()).unwrap();
        assert!((d.stamp - 100.5).abs() < 1e-9);
        assert_eq!(d.sensor_pose, Pose::new(1.0, 2.0, 0.5));
        assert_eq!(d.range, Some(2.0));
        assert_eq!(d.body_yaw, None);
    }

    #[test]
    fn range_reading_fields_are_checked() {
        let ok = proto::RangeReading {
            stamp: ts(5, 0),
            sensor_id: "laser".into(),
            sensor_pose: pose(0.0, 0.0, 0.0),
            person_id: "p".into(),
            bearing: 0.0,
            range: 1.5,
            level: String::new(),
        };
        assert_eq!(RangeObs::try_from(ok.clone()).unwrap().range, 1.5);
        let e = RangeObs::try_from(proto::RangeReading { range: f64::NAN, ..ok.clone() }).unwrap_err();
        assert_eq!(e, InvalidMessage::NotFinite { message: "RangeReading", field: "range" });
        assert_eq!(e.to_string(), "RangeReading: field `range` is not a finite number");
        let e = RangeObs::try_from(proto::RangeReading { person_id: String::new(), ..ok }).unwrap_err();
        assert_eq!(e, InvalidMessage::Empty { message: "RangeReading", field: "person_id" });
    }

    #[test]
    fn interaction_needs_an_object_id_or_a_class_with_position() {
        let base = proto::Interaction {
            stamp: ts(5, 0),
            sensor_id: "cam".into(),
            person_id: "p".into(),
            object_id: "cup_1".into(),
            object_class: String::new(),
            position: None,
            level: String::new(),
        };
        let i = InteractionObs::try_from(base.clone()).unwrap();
        assert_eq!(i.target, InteractionTarget::Object("cup_1".into()));
        let by_class = proto::Interaction {
            object_id: String::new(),
            object_class: "cup".into(),
            position: pose(1.0, 2.0, 0.0),
            ..base.clone()
        };
        assert_eq!(
            InteractionObs::try_from(by_class.clone()).unwrap().target,
            InteractionTarget::Class { class: "cup".into(), position: Point2::new(1.0, 2.0) }
        );
        let neither = proto::Interaction { object_id: String::new(), ..base };
        assert_eq!(
            InteractionObs::try_from(neither).unwrap_err(),
            InvalidMessage::Empty { message: "Interaction", field: "object_id" }
        );
        let no_position = proto::Interaction { position: None, ..by_class };
        assert_eq!(
            InteractionObs::try_from(no_position).unwrap_err(),
            InvalidMessage::Missing { message: "Interaction", field: "position" }
        );
    }

    #[test]
    fn robot_state_fields_are_checked() {
        let ok = proto::RobotState {
            stamp: ts(1, 0),
            robot_id: "r1".into(),
            pose: pose(1.0, 1.0, 0.0),
            available: true,
            level: String::new(),
        };
        assert!(RobotObs::try_from(ok.clone()).unwrap().available);
        assert_eq!(
            RobotObs::try_from(proto::RobotState { pose: pose(0.0, f64::NAN, 0.0), ..ok.clone() }).unwrap_err(),
            InvalidMessage::NotFinite { message: "RobotState", field: "pose.y" }
        );
        assert_eq!(
            RobotObs::try_from(proto::RobotState { robot_id: String::new(), ..ok }).unwrap_err(),
            InvalidMessage::Empty { message: "RobotState", field: "robot_id" }
        );
    }
}
