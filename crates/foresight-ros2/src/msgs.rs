//! The ROS 2 messages foresight reads and writes, as serde types encoded by `cdr-encoding`
//! (CDR little-endian after the 4-byte encapsulation header `00 01 00 00`, as rmw_zenoh's
//! payloads are). Field order is the `.msg` order; the type hashes are in [`crate::typehash`].

use byteorder::{BigEndian, LittleEndian};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Time {
    pub sec: i32,
    pub nanosec: u32,
}

impl Time {
    /// Seconds since the Unix epoch (rounded to the nanosecond; negative and overflowing
    /// values are clamped into `Time`'s range).
    pub fn from_secs(t: f64) -> Time {
        let sec = t.floor();
        let nanosec = (((t - sec) * 1e9).round() as i64).clamp(0, 999_999_999) as u32;
        Time { sec: sec.clamp(f64::from(i32::MIN), f64::from(i32::MAX)) as i32, nanosec }
    }
    pub fn as_secs(self) -> f64 {
        f64::from(self.sec) + f64::from(self.nanosec) * 1e-9
    }
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    pub stamp: Time,
    pub frame_id: String,
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Point {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

impl Quaternion {
    /// A rotation by `theta` about +z: (0, 0, sin θ/2, cos θ/2).
    pub fn from_yaw(theta: f64) -> Quaternion {
        let (s, c) = (theta / 2.0).sin_cos();
        Quaternion { x: 0.0, y: 0.0, z: s, w: c }
    }
    /// The rotation's yaw (about +z), for any unit quaternion.
    pub fn yaw(&self) -> f64 {
        let Quaternion { x, y, z, w } = *self;
        (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z))
    }
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    pub position: Point,
    pub orientation: Quaternion,
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseStamped {
    pub header: Header,
    pub pose: Pose,
}

/// `float64[36]`: a fixed array, written without a length (serde's tuple).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Covariance(pub [f64; 36]);

impl Default for Covariance {
    fn default() -> Self {
        Covariance([0.0; 36])
    }
}

impl Serialize for Covariance {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeTuple;
        let mut t = s.serialize_tuple(36)?;
        for v in &self.0 {
            t.serialize_element(v)?;
        }
        t.end()
    }
}

impl<'de> Deserialize<'de> for Covariance {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = Covariance;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("36 float64")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Covariance, A::Error> {
                let mut out = [0.0; 36];
                for (i, slot) in out.iter_mut().enumerate() {
                    *slot = seq.next_element()?.ok_or_else(|| serde::de::Error::invalid_length(i, &self))?;
                }
                Ok(Covariance(out))
            }
        }
        d.deserialize_tuple(36, Visitor)
    }
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseWithCovariance {
    pub pose: Pose,
    pub covariance: Covariance,
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseWithCovarianceStamped {
    pub header: Header,
    pub pose: PoseWithCovariance,
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Bool {
    pub data: bool,
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose2D {
    pub x: f64,
    pub y: f64,
    pub theta: f64,
}

/// `foresight_msgs/msg/GoalBelief` (`ros2/foresight_msgs/msg/GoalBelief.msg`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct GoalBelief {
    pub header: Header,
    pub person_id: String,
    pub person_pose: Pose2D,
    pub has_last_region: bool,
    pub last_region_id: u32,
    pub region_ids: Vec<u32>,
    pub probabilities: Vec<f64>,
    /// The building level of `person_pose` (the protobuf message's `level`).
    pub level: String,
}

/// Why a payload is not the expected message.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CdrError {
    #[error("shorter than the 4-byte encapsulation header")]
    NoHeader,
    #[error("encapsulation {0:02x} {1:02x} is not plain CDR (00 00 or 00 01)")]
    Encapsulation(u8, u8),
    #[error("CDR: {0}")]
    Cdr(String),
}

/// The encapsulation header of little-endian plain CDR.
pub(crate) const CDR_LE: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// Header, then the message in little-endian CDR.
pub fn encode<T: Serialize>(message: &T) -> Vec<u8> {
    let body = cdr_encoding::to_vec::<T, LittleEndian>(message).expect("these messages always serialise");
    let mut out = Vec::with_capacity(4 + body.len());
    out.extend_from_slice(&CDR_LE);
    out.extend_from_slice(&body);
    out
}

/// Decodes a payload of either byte order (the header says which).
pub fn decode<T: DeserializeOwned>(payload: &[u8]) -> Result<T, CdrError> {
    let (header, body) = payload.split_at_checked(4).ok_or(CdrError::NoHeader)?;
    let cdr = |e: cdr_encoding::Error| CdrError::Cdr(e.to_string());
    match (header[0], header[1]) {
        (0x00, 0x01) => Ok(cdr_encoding::from_bytes::<T, LittleEndian>(body).map_err(cdr)?.0),
        (0x00, 0x00) => Ok(cdr_encoding::from_bytes::<T, BigEndian>(body).map_err(cdr)?.0),
        (a, b) => Err(CdrError::Encapsulation(a, b)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pose_stamped_is_laid_out_as_cdr_aligns_it() {
        let m = PoseStamped {
            header: Header { stamp: Time { sec: 1, nanosec: 2 }, frame_id: "map".into() },
            pose: Pose { position: Point { x: 1.0, y: 2.0, z: 0.0 }, orientation: Quaternion::from_yaw(0.0) },
        };
        let bytes = encode(&m);
        // header 4 | sec 4, nanosec 4 | len 4, "map\0" 4 | 7 doubles (already 8-aligned at 16).
        assert_eq!(bytes.len(), 4 + 8 + 8 + 7 * 8);
        assert_eq!(&bytes[..4], &CDR_LE);
        assert_eq!(&bytes[12..20], b"\x04\0\0\0map\0");
        assert_eq!(decode::<PoseStamped>(&bytes).unwrap(), m);
        assert_eq!(decode::<PoseStamped>(&bytes[..3]), Err(CdrError::NoHeader));
        assert!(decode::<PoseStamped>(&bytes[..30]).is_err());
        let mut other = bytes.clone();
        other[1] = 0x07;
        assert!(matches!(decode::<PoseStamped>(&other), Err(CdrError::Encapsulation(0, 7))));
    }

    #[test]
    fn yaw_and_quaternion_agree() {
        for theta in [-3.0, -1.0, 0.0, 0.5, 3.1] {
            assert!((Quaternion::from_yaw(theta).yaw() - theta).abs() < 1e-12);
        }
    }
}
