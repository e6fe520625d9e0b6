//! The service's input messages, one home for every path that takes them: the node's Zenoh
//! intake, the adapters (ROS 2, LCM, Open-RMF), which translate their own wire into these
//! messages, and the recordings and their replay.
//!
//! An adapter hands the node an [`InputMessage`] rather than a validated observation so that
//! every input goes through the same validation and reaches a recording as the same bytes:
//! replaying a recording decodes exactly what the engine was given, whichever transport it
//! came by.

use super::keys::Keys;
use super::{decode_validated, proto, DecodeError, Schema};
use foresight_core::tracking::{InvalidMessage, Observation};
use prost::Message;

/// What an input message is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum InputKind {
    Detection,
    Range,
    Interaction,
    RobotState,
}

impl InputKind {
    pub const ALL: [InputKind; 4] =
        [InputKind::Detection, InputKind::Range, InputKind::Interaction, InputKind::RobotState];

    /// The message's full protobuf name (`foresight.v1.…`).
    pub fn schema(self) -> &'static str {
        match self {
            InputKind::Detection => proto::PersonDetection::NAME,
            InputKind::Range => proto::RangeReading::NAME,
            InputKind::Interaction => proto::Interaction::NAME,
            InputKind::RobotState => proto::RobotState::NAME,
        }
    }

    /// The kind whose full protobuf name is `name`.
    pub fn of_schema(name: &str) -> Option<InputKind> {
        InputKind::ALL.into_iter().find(|k| k.schema() == name)
    }

    /// A payload of this kind, decoded and validated.
    pub fn decode(self, bytes: &[u8]) -> Result<Observation, DecodeError> {
        Ok(match self {
            InputKind::Detection => Observation::Detection(decode_validated::<proto::PersonDetection, _>(bytes)?),
            InputKind::Range => Observation::Range(decode_validated::<proto::RangeReading, _>(bytes)?),
            InputKind::Interaction => Observation::Interaction(decode_validated::<proto::Interaction, _>(bytes)?),
            InputKind::RobotState => Observation::Robot(decode_validated::<proto::RobotState, _>(bytes)?),
        })
    }
}

/// One input message, not yet validated.
#[derive(Debug, Clone, PartialEq)]
pub enum InputMessage {
    Detection(proto::PersonDetection),
    Range(proto::RangeReading),
    Interaction(proto::Interaction),
    RobotState(proto::RobotState),
}

impl InputMessage {
    pub fn kind(&self) -> InputKind {
        match self {
            InputMessage::Detection(_) => InputKind::Detection,
            InputMessage::Range(_) => InputKind::Range,
            InputMessage::Interaction(_) => InputKind::Interaction,
            InputMessage::RobotState(_) => InputKind::RobotState,
        }
    }

    /// The protobuf bytes, as a Zenoh publisher would send them.
    pub fn encode(&self) -> Vec<u8> {
        match self {
            InputMessage::Detection(m) => m.encode_to_vec(),
            InputMessage::Range(m) => m.encode_to_vec(),
            InputMessage::Interaction(m) => m.encode_to_vec(),
            InputMessage::RobotState(m) => m.encode_to_vec(),
        }
    }

    /// The key the message would have been published on by a native Zenoh sender:
    /// `detections/SENSOR`, `ranges/SENSOR`, `interactions/SENSOR` or `robots/ROBOT/state`.
    pub fn key(&self, keys: &Keys) -> String {
        match self {
            InputMessage::Detection(m) => keys.detections(&m.sensor_id),
            InputMessage::Range(m) => keys.ranges(&m.sensor_id),
            InputMessage::Interaction(m) => keys.interactions(&m.sensor_id),
            InputMessage::RobotState(m) => keys.robot_state(&m.robot_id),
        }
    }

    /// The validated observation, by the same rules as a decoded payload's
    /// ([`foresight_core::tracking::Check`]).
    pub fn validate(self) -> Result<Observation, InvalidMessage> {
        Ok(match self {
            InputMessage::Detection(m) => Observation::Detection(m.try_into()?),
            InputMessage::Range(m) => Observation::Range(m.try_into()?),
            InputMessage::Interaction(m) => Observation::Interaction(m.try_into()?),
            InputMessage::RobotState(m) => Observation::Robot(m.try_into()?),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stamp_to_proto;

    fn messages() -> Vec<InputMessage> {
        let pose = Some(proto::Pose2D { x: 1.25, y: -0.5, theta: 0.3 });
        vec![
            InputMessage::Detection(proto::PersonDetection {
                stamp: Some(stamp_to_proto(1.0e9 + 0.123_456_789)),
                sensor_id: "cam1".into(),
                person_id: "p1".into(),
                sensor_pose: pose,
                bearing: 0.25,
                range: Some(3.5),
                ..Default::default()
            }),
            InputMessage::Interaction(proto::Interaction {
                stamp: Some(stamp_to_proto(3600.5)),
                sensor_id: "cam2".into(),
                person_id: "p1".into(),
                object_id: "fridge".into(),
                position: pose,
                ..Default::default()
            }),
            InputMessage::RobotState(proto::RobotState {
                stamp: Some(stamp_to_proto(7.0)),
                robot_id: "r1".into(),
                pose,
                available: true,
            }),
        ]
    }

    #[test]
    fn an_input_message_validates_to_what_its_bytes_decode_to() {
        // What replay decodes from a recording is what the engine was given.
        let keys = Keys::new("hq").unwrap();
        for m in messages() {
            let (kind, bytes, key) = (m.kind(), m.encode(), m.key(&keys));
            assert_eq!(InputKind::of_schema(kind.schema()), Some(kind));
            let direct = m.clone().validate().unwrap();
            assert_eq!(kind.decode(&bytes).unwrap(), direct, "{key}");
        }
        let [d, i, r] = messages().try_into().unwrap();
        assert_eq!(d.key(&keys), "foresight/hq/detections/cam1");
        assert_eq!(i.key(&keys), "foresight/hq/interactions/cam2");
        assert_eq!(r.key(&keys), "foresight/hq/robots/r1/state");
    }

    #[test]
    fn an_invalid_message_is_refused_as_its_payload_would_be() {
        let InputMessage::RobotState(mut r) = messages().remove(2) else { unreachable!() };
        r.robot_id = "a/b".into();
        let bytes = InputMessage::RobotState(r.clone()).encode();
        assert!(InputMessage::RobotState(r).validate().is_err());
        assert!(InputKind::RobotState.decode(&bytes).unwrap_err().is_invalid());
        assert_eq!(InputKind::of_schema("foresight.v1.Placement"), None);
    }
}
