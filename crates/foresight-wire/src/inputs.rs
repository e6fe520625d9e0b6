//! The service's input messages, one home for every path that takes them: the node's Zenoh
//! intake, the adapters (ROS 2, LCM, Open-RMF), which translate their own wire into these
//! messages, and the recordings and their replay.
//!
//! An adapter hands the node an [`InputMessage`] rather than a validated observation so that
//! every input goes through the same validation and reaches a recording as the same bytes:
//! replaying a recording decodes exactly what the engine was given, whichever transport it
//! came by.
//!
//! The level rule ([`SiteLevels`]) is applied here, in [`InputMessage::admit`], the one step
//! from a message to an observation that the node's intake (Zenoh samples and the adapters'
//! messages), `foresight replay` and the walks of a recording all take: the level is a
//! field of the message, which the core's observation does not carry, and the site's
//! level is known to each caller (the node's settings, a recording's header), so an input
//! on another level is refused the same way live and in replay.

use super::keys::Keys;
use super::{decode_input, proto, DecodeError, Schema, SiteLevels};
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

    /// A payload of this kind, decoded, validated and admitted on one of `site`'s levels
    /// ([`InputMessage::admit`]): what the node and replay give the engine, with the
    /// index of its level.
    pub fn decode(self, bytes: &[u8], site: &SiteLevels) -> Result<(usize, Observation), DecodeError> {
        self.decode_message(bytes)?.admit(site)
    }

    /// A payload of this kind as its message, not yet validated (at most
    /// [`crate::MAX_INPUT_BYTES`]: decoding allocates what the payload's length fields claim).
    pub fn decode_message(self, bytes: &[u8]) -> Result<InputMessage, DecodeError> {
        Ok(match self {
            InputKind::Detection => InputMessage::Detection(decode_input(bytes)?),
            InputKind::Range => InputMessage::Range(decode_input(bytes)?),
            InputKind::Interaction => InputMessage::Interaction(decode_input(bytes)?),
            InputKind::RobotState => InputMessage::RobotState(decode_input(bytes)?),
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

    /// Who sent it: the sensor's id, or the robot's.
    pub fn sender(&self) -> &str {
        match self {
            InputMessage::Detection(m) => &m.sensor_id,
            InputMessage::Range(m) => &m.sensor_id,
            InputMessage::Interaction(m) => &m.sensor_id,
            InputMessage::RobotState(m) => &m.robot_id,
        }
    }

    /// The building level the message says its poses are on (empty: the site's).
    pub fn level(&self) -> &str {
        match self {
            InputMessage::Detection(m) => &m.level,
            InputMessage::Range(m) => &m.level,
            InputMessage::Interaction(m) => &m.level,
            InputMessage::RobotState(m) => &m.level,
        }
    }

    /// The observation the engine is given, with the index of its level among the
    /// site's: the message validated ([`Self::validate`]), then refused when its `level`
    /// is none of `site`'s ([`SiteLevels::index_for`]; [`DecodeError::OtherLevel`]). An
    /// invalid message is invalid whatever its level. Every input of the node and of
    /// replay takes this step (module docs).
    pub fn admit(self, site: &SiteLevels) -> Result<(usize, Observation), DecodeError> {
        let message = self.kind().schema();
        let named = || site.sender_level(self.sender()).filter(|_| self.level().is_empty()).unwrap_or(self.level());
        let level = site.index_for(self.level(), self.sender()).ok_or_else(|| named().to_owned());
        let observation = self.validate()?;
        match level {
            Err(level) => Err(DecodeError::OtherLevel { message, level, site: site.clone() }),
            Ok(index) => Ok((index, observation)),
        }
    }

    /// The validated observation, by the same rules as a decoded payload's
    /// ([`foresight_core::tracking::Check`]): the fields only, whatever the `level` (an
    /// adapter checks what it translates with this; the node admits with [`Self::admit`]).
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
                ..Default::default()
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
            assert_eq!(kind.decode(&bytes, &SiteLevels::unnamed()).unwrap(), (0, direct), "{key}");
            assert_eq!(kind.decode_message(&bytes).unwrap(), m, "{key}");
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
        assert!(InputKind::RobotState.decode(&bytes, &SiteLevels::unnamed()).unwrap_err().is_invalid());
        assert_eq!(InputKind::of_schema("foresight.v1.Placement"), None);
    }

    /// `m` with its `level` field set.
    fn on_level(m: &InputMessage, level: &str) -> InputMessage {
        let mut m = m.clone();
        match &mut m {
            InputMessage::Detection(d) => d.level = level.into(),
            InputMessage::Range(r) => r.level = level.into(),
            InputMessage::Interaction(i) => i.level = level.into(),
            InputMessage::RobotState(r) => r.level = level.into(),
        }
        m
    }

    #[test]
    fn an_input_on_another_level_is_refused_and_one_on_the_sites_or_none_is_admitted_unchanged() {
        let mut all = messages();
        all.push(InputMessage::Range(proto::RangeReading {
            stamp: Some(stamp_to_proto(2.0)),
            sensor_id: "laser".into(),
            sensor_pose: Some(proto::Pose2D { x: 0.0, y: 0.0, theta: 0.0 }),
            person_id: "p1".into(),
            bearing: 0.1,
            range: 2.0,
            ..Default::default()
        }));
        let (l1, unnamed) = (SiteLevels::named("L1"), SiteLevels::unnamed());
        for m in all {
            let kind = m.kind();
            let plain = m.clone().validate().unwrap();
            // (message's level, site, admitted): by the rule, written out case by case.
            let cases =
                [("", &l1, true), ("L1", &l1, true), ("L2", &l1, false), ("", &unnamed, true), ("L1", &unnamed, false)];
            for (level, site, admitted) in cases {
                let m = on_level(&m, level);
                assert_eq!(m.level(), level);
                let bytes = m.encode();
                for got in [m.clone().admit(site), kind.decode(&bytes, site)] {
                    match got {
                        Ok((index, o)) => {
                            assert!(admitted, "{level:?} on {site}: admitted");
                            assert_eq!((index, o), (0, plain.clone()), "the level changes nothing else");
                        }
                        Err(e) => {
                            assert!(!admitted, "{level:?} on {site}: {e}");
                            assert!(e.is_other_level() && !e.is_invalid(), "{e}");
                            let DecodeError::OtherLevel { message, level: got, site: s } = &e else { unreachable!() };
                            assert_eq!((*message, got.as_str(), s), (kind.schema(), level, site));
                        }
                    }
                }
            }
        }
        // The errors name the message, its level and the site's.
        let m = on_level(&messages()[0], "L2");
        assert_eq!(
            m.clone().admit(&l1).unwrap_err().to_string(),
            "foresight.v1.PersonDetection is on level \"L2\", not the site's level \"L1\""
        );
        assert_eq!(
            m.admit(&unnamed).unwrap_err().to_string(),
            "foresight.v1.PersonDetection is on level \"L2\", not the site's level, which is unnamed"
        );
    }

    #[test]
    fn an_invalid_message_on_another_level_is_invalid() {
        let InputMessage::RobotState(mut r) = messages().remove(2) else { unreachable!() };
        r.pose = None;
        r.level = "L2".into();
        let m = InputMessage::RobotState(r);
        assert!(m.clone().admit(&SiteLevels::named("L1")).unwrap_err().is_invalid());
        assert!(InputKind::RobotState.decode(&m.encode(), &SiteLevels::named("L1")).unwrap_err().is_invalid());
    }

    #[test]
    fn a_payload_over_the_limit_is_refused_before_it_is_decoded() {
        let e =
            InputKind::Detection.decode(&vec![0u8; crate::MAX_INPUT_BYTES + 1], &SiteLevels::unnamed()).unwrap_err();
        assert!(matches!(e, DecodeError::TooLarge { message: "foresight.v1.PersonDetection", .. }), "{e}");
        let garbage = InputKind::Interaction.decode(&[0xff, 0xff], &SiteLevels::unnamed()).unwrap_err();
        assert!(garbage.to_string().starts_with("not a protobuf foresight.v1.Interaction"), "{garbage}");
    }
}
