//! Observation types that cannot be wrong, and the field checks that make them.
//!
//! Every transport (protobuf over Zenoh, ROS 2, LCM) converts its messages by hand into
//! these types through [`Check`], so a message with a missing stamp or pose, a non-finite
//! number, a negative range or an unusable id is rejected the same way everywhere, with an
//! [`InvalidMessage`] naming the message and the field.

use crate::geometry::Pose;
use nalgebra::Point2;

/// Time of validity: seconds since the Unix epoch, as stamped by the sender.
pub type Stamp = f64;

/// Why a decoded message was rejected. Every variant names the message and the field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InvalidMessage {
    #[error("{message}: field `{field}` is missing")]
    Missing { message: &'static str, field: &'static str },
    #[error("{message}: field `{field}` is empty")]
    Empty { message: &'static str, field: &'static str },
    #[error("{message}: field `{field}` is not a finite number")]
    NotFinite { message: &'static str, field: &'static str },
    #[error("{message}: field `{field}` is not usable in a key expression (it holds `/`, `*`, `$`, `?` or `#`)")]
    NotKeyChunk { message: &'static str, field: &'static str },
    #[error("{message}: field `{field}` is out of range ({value})")]
    OutOfRange { message: &'static str, field: &'static str, value: f64 },
    #[error("{message}: field `{field}` is {len} bytes long (at most {max})")]
    TooLong { message: &'static str, field: &'static str, len: usize, max: usize },
    #[error("{message}: field `{field}` begins with `@` (reserved in Zenoh key expressions)")]
    Reserved { message: &'static str, field: &'static str },
}

/// The longest id any message may carry, bytes: ids become chunks of key expressions,
/// and Zenoh cannot write a key of 65,536 bytes or more. A deployment's own, usually
/// smaller bound is `TrackerSettings::max_id_bytes`.
pub const MAX_ID_BYTES: usize = 1024;

/// A validated person detection (protobuf `PersonDetection`).
#[derive(Debug, Clone, PartialEq)]
pub struct Detection {
    pub stamp: Stamp,
    pub sensor_id: String,
    pub sensor_pose: Pose,
    pub person_id: String,
    /// Direction to the person in the sensor frame, radians.
    pub bearing: f64,
    /// The camera's own depth measurement, metres (≥ 0).
    pub range: Option<f64>,
    /// The person's body orientation in the sensor frame, radians.
    pub body_yaw: Option<f64>,
    pub confidence: f32,
}

/// A validated laser range to a detected person (protobuf `RangeReading`).
#[derive(Debug, Clone, PartialEq)]
pub struct RangeObs {
    pub stamp: Stamp,
    pub sensor_id: String,
    pub sensor_pose: Pose,
    pub person_id: String,
    pub bearing: f64,
    /// Metres, ≥ 0.
    pub range: f64,
}

/// What a person interacted with.
#[derive(Debug, Clone, PartialEq)]
pub enum InteractionTarget {
    /// An id in the semantic map.
    Object(String),
    /// Only the class is known; resolved with the nearest object of that class.
    Class { class: String, position: Point2<f64> },
}

/// A validated interaction (protobuf `Interaction`).
#[derive(Debug, Clone, PartialEq)]
pub struct InteractionObs {
    pub stamp: Stamp,
    pub sensor_id: String,
    pub person_id: String,
    pub target: InteractionTarget,
}

/// A validated robot state (protobuf `RobotState`).
#[derive(Debug, Clone, PartialEq)]
pub struct RobotObs {
    pub stamp: Stamp,
    pub robot_id: String,
    pub pose: Pose,
    pub available: bool,
}

/// Checks one message's fields, naming the message in every error.
pub struct Check {
    pub message: &'static str,
}

impl Check {
    /// A stamp given as (seconds, nanoseconds) since the Unix epoch; `None`: missing.
    pub fn stamp(&self, t: Option<(i64, i32)>) -> Result<Stamp, InvalidMessage> {
        let (seconds, nanos) = t.ok_or(InvalidMessage::Missing { message: self.message, field: "stamp" })?;
        if !(0..1_000_000_000).contains(&nanos) {
            return Err(InvalidMessage::OutOfRange {
                message: self.message,
                field: "stamp.nanos",
                value: f64::from(nanos),
            });
        }
        Ok(seconds as f64 + f64::from(nanos) * 1e-9)
    }

    /// Ids become chunks of key expressions (`beliefs/PERSON_ID`): non-empty, no
    /// wildcards, not `@...` (reserved by Zenoh), at most [`MAX_ID_BYTES`].
    pub fn id(&self, field: &'static str, s: String) -> Result<String, InvalidMessage> {
        if s.is_empty() {
            Err(InvalidMessage::Empty { message: self.message, field })
        } else if s.len() > MAX_ID_BYTES {
            Err(InvalidMessage::TooLong { message: self.message, field, len: s.len(), max: MAX_ID_BYTES })
        } else if s.starts_with('@') {
            Err(InvalidMessage::Reserved { message: self.message, field })
        } else if !is_key_chunk(&s) {
            Err(InvalidMessage::NotKeyChunk { message: self.message, field })
        } else {
            Ok(s)
        }
    }

    pub fn finite(&self, field: &'static str, v: f64) -> Result<f64, InvalidMessage> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(InvalidMessage::NotFinite { message: self.message, field })
        }
    }

    pub fn range(&self, field: &'static str, v: f64) -> Result<f64, InvalidMessage> {
        let v = self.finite(field, v)?;
        if v < 0.0 {
            return Err(InvalidMessage::OutOfRange { message: self.message, field, value: v });
        }
        Ok(v)
    }

    /// `fields` names the pose's fields: (pose, pose.x, pose.y, pose.theta).
    pub fn pose(&self, fields: [&'static str; 4], p: Option<Pose>) -> Result<Pose, InvalidMessage> {
        let p = p.ok_or(InvalidMessage::Missing { message: self.message, field: fields[0] })?;
        Ok(Pose::new(self.finite(fields[1], p.x)?, self.finite(fields[2], p.y)?, self.finite(fields[3], p.theta)?))
    }
}

/// Whether `s` can stand as one chunk of a Zenoh key expression.
pub fn is_key_chunk(s: &str) -> bool {
    !s.is_empty() && !s.contains(['/', '*', '$', '?', '#'])
}

/// One validated input of any kind, as every transport hands it to the engine.
#[derive(Debug, Clone, PartialEq)]
pub enum Observation {
    Detection(Detection),
    Range(RangeObs),
    Interaction(InteractionObs),
    Robot(RobotObs),
}

impl Observation {
    /// When it was valid: its sender's stamp.
    pub fn stamp(&self) -> Stamp {
        match self {
            Observation::Detection(d) => d.stamp,
            Observation::Range(r) => r.stamp,
            Observation::Interaction(i) => i.stamp,
            Observation::Robot(r) => r.stamp,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_are_bounded_and_not_reserved() {
        let c = Check { message: "PersonDetection" };
        assert_eq!(c.id("person_id", "p1".into()), Ok("p1".to_string()));
        assert_eq!(c.id("person_id", "x".repeat(MAX_ID_BYTES)).map(|s| s.len()), Ok(MAX_ID_BYTES));
        let e = c.id("person_id", "x".repeat(66_000)).unwrap_err();
        assert_eq!(
            e,
            InvalidMessage::TooLong { message: "PersonDetection", field: "person_id", len: 66_000, max: 1024 }
        );
        assert!(e.to_string().contains("person_id") && e.to_string().contains("66000 bytes"));
        let e = c.id("person_id", "@admin".into()).unwrap_err();
        assert!(matches!(e, InvalidMessage::Reserved { field: "person_id", .. }), "{e}");
        assert!(c.id("person_id", "a@b".into()).is_ok());
    }
}
