//! Protobuf over Zenoh: payload bytes, encoding `application/protobuf;foresight.v1.NAME`,
//! and decoding into validated observations (wire types stop here).

use crate::proto;
use crate::tracking::InvalidMessage;
use prost::Message;
use zenoh::bytes::{Encoding, ZBytes};

/// A foresight message and its full protobuf name (the Zenoh encoding's schema).
pub trait Schema: Message + Default {
    const NAME: &'static str;
}

macro_rules! schema {
    ($($t:ident),*) => {$(
        impl Schema for proto::$t {
            const NAME: &'static str = concat!("foresight.v1.", stringify!($t));
        }
    )*};
}
schema!(Pose2D, PersonDetection, RangeReading, Interaction, RobotState, GoalBelief, Placement, RegionMap, Region);

/// `application/protobuf` with the message's full name as schema.
pub fn encoding<M: Schema>() -> Encoding {
    Encoding::APPLICATION_PROTOBUF.with_schema(M::NAME)
}

/// The protobuf bytes of a message, as a Zenoh payload.
pub fn encode<M: Schema>(message: &M) -> ZBytes {
    ZBytes::from(message.encode_to_vec())
}

/// Why a payload was dropped.
#[derive(Debug, thiserror::Error)]
pub enum DecodeError {
    /// The sample says it carries something else.
    #[error("encoding `{found}` is not `{expected}`")]
    WrongEncoding { found: String, expected: String },
    #[error("not a protobuf {message}: {source}")]
    Protobuf { message: &'static str, source: prost::DecodeError },
    #[error(transparent)]
    Invalid(#[from] InvalidMessage),
}

impl DecodeError {
    /// Whether the payload decoded but made no sense (as opposed to not decoding at all).
    pub fn is_invalid(&self) -> bool {
        matches!(self, DecodeError::Invalid(_))
    }
}

/// A core pose on the wire (core types are converted at the boundary, ARCHITECTURE.md).
impl From<crate::core::geometry::Pose> for proto::Pose2D {
    fn from(p: crate::core::geometry::Pose) -> Self {
        proto::Pose2D { x: p.x, y: p.y, theta: p.theta }
    }
}

/// Puts one message with its protobuf encoding (`application/protobuf;NAME`).
pub async fn put<M: Schema>(session: &zenoh::Session, key: &str, message: &M) -> zenoh::Result<()> {
    session.put(key, encode(message)).encoding(encoding::<M>()).await
}

/// Checks a sample's encoding against `expected`, a message's [`encoding`]: the default
/// (raw bytes), `application/protobuf` without a schema, or with that message's schema are
/// accepted; anything else is another message. `expected` is built once by the caller:
/// this runs for every input sample on Zenoh's receive thread, and building an encoding
/// with a schema allocates. The usual encodings are recognised by value; only an unusual
/// one is compared in its text form (what the rule is stated in).
pub fn check_encoding(encoding: &Encoding, expected: &Encoding) -> Result<(), DecodeError> {
    if encoding == expected || *encoding == Encoding::default() || *encoding == Encoding::APPLICATION_PROTOBUF {
        return Ok(());
    }
    let found = encoding.to_string();
    let plain = Encoding::APPLICATION_PROTOBUF.to_string();
    let named = expected.to_string();
    if found == plain || found == named {
        Ok(())
    } else {
        Err(DecodeError::WrongEncoding { found, expected: named })
    }
}

/// Decodes a payload into the message `M`.
pub fn decode_bytes<M: Schema>(bytes: &[u8]) -> Result<M, DecodeError> {
    M::decode(bytes).map_err(|source| DecodeError::Protobuf { message: M::NAME, source })
}

/// Decodes a payload into `M` and validates it into `T` (its encoding is checked
/// beforehand, [`check_encoding`]).
pub fn decode_validated<M, T>(bytes: &[u8]) -> Result<T, DecodeError>
where
    M: Schema,
    T: TryFrom<M, Error = InvalidMessage>,
{
    Ok(T::try_from(decode_bytes::<M>(bytes)?)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tracking::Detection;

    #[test]
    fn names_and_encodings() {
        assert_eq!(proto::GoalBelief::NAME, "foresight.v1.GoalBelief");
        assert_eq!(encoding::<proto::GoalBelief>().to_string(), "application/protobuf;foresight.v1.GoalBelief");
        assert!(check_encoding(&encoding::<proto::GoalBelief>(), &encoding::<proto::GoalBelief>()).is_ok());
        assert!(check_encoding(&Encoding::default(), &encoding::<proto::GoalBelief>()).is_ok());
        assert!(check_encoding(&Encoding::APPLICATION_PROTOBUF, &encoding::<proto::GoalBelief>()).is_ok());
        assert!(check_encoding(&encoding::<proto::Placement>(), &encoding::<proto::GoalBelief>()).is_err());
        assert!(check_encoding(&Encoding::TEXT_PLAIN, &encoding::<proto::GoalBelief>()).is_err());
    }

    #[test]
    fn round_trip_and_garbage() {
        let m = proto::PersonDetection {
            stamp: Some(prost_types::Timestamp { seconds: 3, nanos: 0 }),
            sensor_id: "cam".into(),
            sensor_pose: Some(proto::Pose2D { x: 1.0, y: 2.0, theta: 0.0 }),
            person_id: "p".into(),
            bearing: 0.5,
            range: Some(1.0),
            body_yaw: None,
            confidence: 1.0,
        };
        let bytes = encode(&m).to_bytes().into_owned();
        let back: proto::PersonDetection = decode_bytes(&bytes).unwrap();
        assert_eq!(back, m);
        assert!(Detection::try_from(back).is_ok());
        let garbage = decode_bytes::<proto::PersonDetection>(&[0xff, 0xff, 0xff, 0xff]).unwrap_err();
        assert!(!garbage.is_invalid());
        assert!(garbage.to_string().starts_with("not a protobuf foresight.v1.PersonDetection"));
        // Empty bytes decode to the default message, which validation rejects.
        let empty: proto::PersonDetection = decode_bytes(&[]).unwrap();
        assert!(Detection::try_from(empty).is_err());
    }
}
