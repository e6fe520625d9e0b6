//! The protobuf wire contract of foresight (`proto/foresight/v1/*.proto`, package
//! `foresight.v1`) and its conversions to and from the core's types, by hand.
//!
//! - [`proto`]: the generated message types (prost, compiled with protox: no system `protoc`).
//! - [`Schema`]: each message's full protobuf name, the schema transports announce.
//! - [`decode_validated`]: payload bytes → message → the core's observation type, every
//!   rejection naming the message and the field (`validate`).
//! - `inputs`: the input messages as every path takes them (Zenoh, adapters, recordings).
//! - [`SiteLevels`]: the building level of the site, by which an input's `level` is admitted
//!   and which the outputs name (`level`).
//! - `messages`: the core's beliefs, placements and regions as messages.
//! - [`partition`]: what the predictors of a building split over several tell each other.
//!
//! Transports (Zenoh, MCAP, Foxglove) carry these bytes; this crate knows none of them.

mod epoch;
mod inputs;
pub mod keys;
mod level;
mod messages;
pub mod partition;
mod validate;

pub use epoch::EpochGate;
pub use inputs::{InputKind, InputMessage};
pub use level::SiteLevels;
pub use messages::{belief_message, placement_message, region_map, round_messages, stamp_from_proto, stamp_to_proto};

pub mod proto {
    //! Wire types generated from `proto/foresight/v1/*.proto` (package `foresight.v1`).
    //! Core types are not wire types: conversions are written by hand at the boundary.
    include!(concat!(env!("OUT_DIR"), "/foresight.v1.rs"));
}

use foresight_core::tracking::InvalidMessage;
use prost::Message;

/// The serialized `FileDescriptorSet` of the contract (for schemas embedded in recordings
/// and announced to viewers).
pub const FILE_DESCRIPTOR_SET: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/foresight.v1.fds"));

/// A foresight message and its full protobuf name.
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
schema!(
    Pose2D,
    PersonDetection,
    RangeReading,
    Interaction,
    RobotState,
    GoalBelief,
    Placement,
    RegionMap,
    Region,
    LevelTables,
    PartitionRound
);

/// Why a payload was dropped.
#[derive(Debug, thiserror::Error)]
pub enum DecodeError {
    /// The transport says the payload carries something else.
    #[error("encoding `{found}` is not `{expected}`")]
    WrongEncoding { found: String, expected: String },
    #[error("not a protobuf {message}: {source}")]
    Protobuf { message: &'static str, source: prost::DecodeError },
    #[error(transparent)]
    Invalid(#[from] InvalidMessage),
    #[error("{message} payload of {len} bytes is larger than {max}")]
    TooLarge { message: &'static str, len: usize, max: usize },
    /// A valid input whose `level` names another building level than the site's
    /// ([`SiteLevels::admits`]): its poses are not on the site's map.
    #[error("{message} is on level {level:?}, not {}", site_phrase(.site))]
    OtherLevel { message: &'static str, level: String, site: SiteLevels },
}

/// How an [`DecodeError::OtherLevel`] names the site's level.
fn site_phrase(site: &SiteLevels) -> String {
    match (site.names(), site.name()) {
        (_, Some(name)) => format!("the site's level {name:?}"),
        ([], None) => "the site's level, which is unnamed".to_owned(),
        (names, None) => format!("one of the site's levels {names:?}"),
    }
}

/// The largest input payload [`decode_validated`] decodes, bytes: every input message is
/// a few hundred bytes, and decoding allocates what the payload's length fields claim.
pub const MAX_INPUT_BYTES: usize = 64 * 1024;

impl DecodeError {
    /// Whether the payload decoded but made no sense (as opposed to not decoding at all).
    pub fn is_invalid(&self) -> bool {
        matches!(self, DecodeError::Invalid(_))
    }

    /// Whether the message was valid but on another building level than the site's.
    pub fn is_other_level(&self) -> bool {
        matches!(self, DecodeError::OtherLevel { .. })
    }
}

/// A core pose on the wire.
impl From<foresight_core::geometry::Pose> for proto::Pose2D {
    fn from(p: foresight_core::geometry::Pose) -> Self {
        proto::Pose2D { x: p.x, y: p.y, theta: p.theta }
    }
}

/// The protobuf bytes of a message.
pub fn encode<M: Schema>(message: &M) -> Vec<u8> {
    message.encode_to_vec()
}

/// Decodes a payload into the message `M`.
pub fn decode_bytes<M: Schema>(bytes: &[u8]) -> Result<M, DecodeError> {
    M::decode(bytes).map_err(|source| DecodeError::Protobuf { message: M::NAME, source })
}

/// [`decode_bytes`] of an input payload of at most [`MAX_INPUT_BYTES`] (decoding allocates
/// what the payload's length fields claim).
pub(crate) fn decode_input<M: Schema>(bytes: &[u8]) -> Result<M, DecodeError> {
    if bytes.len() > MAX_INPUT_BYTES {
        return Err(DecodeError::TooLarge { message: M::NAME, len: bytes.len(), max: MAX_INPUT_BYTES });
    }
    decode_bytes(bytes)
}

/// Decodes a payload into `M` and validates it into `T`: the fields' checks only. The
/// site's intake takes its inputs through [`InputKind::decode`], which also applies the
/// level rule ([`SiteLevels`]).
pub fn decode_validated<M, T>(bytes: &[u8]) -> Result<T, DecodeError>
where
    M: Schema,
    T: TryFrom<M, Error = InvalidMessage>,
{
    Ok(T::try_from(decode_input::<M>(bytes)?)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use foresight_core::tracking::Detection;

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
            level: String::new(),
        };
        let bytes = encode(&m);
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

    #[test]
    fn the_descriptor_set_names_every_message() {
        let fds = prost_types::FileDescriptorSet::decode(FILE_DESCRIPTOR_SET).unwrap();
        let names: Vec<String> = fds
            .file
            .iter()
            .flat_map(|f| f.message_type.iter().map(move |m| format!("{}.{}", f.package(), m.name())))
            .collect();
        for n in [proto::GoalBelief::NAME, proto::Placement::NAME, proto::PersonDetection::NAME, proto::RegionMap::NAME]
        {
            assert!(names.iter().any(|x| x == n), "{n} missing from {names:?}");
        }
    }
}
