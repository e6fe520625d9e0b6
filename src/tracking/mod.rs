//! People tracking: from validated observations to one track per person (method.md §3).
//!
//! Pure: no Zenoh, no tokio, no clocks. Time enters only as message stamps (time of
//! validity, seconds since the Unix epoch) and as an explicit `now` passed by the caller.
//!
//! The data path through this module reads straight:
//! decoded message → [`validate`] → observation → [`fusion`] → [`Tracker`] → [`Track`].
//! - [`validate`]: decoded protobuf messages into observation types that cannot hold a
//!   non-finite number or an empty id; errors name the message and the field.
//! - [`fusion`]: X_h = sensor pose ⊕ (range along bearing) and θ_h = sensor yaw + body yaw.
//! - [`tracker`]: one track per person, out-of-order and TTL handling, the last
//!   interaction's region. Every observation that is not used is counted.
pub mod fusion;
pub mod tracker;
pub mod validate;

pub use fusion::{heading_from_body, place_detection, Placed, RangeSource};
pub use tracker::{Outcome, Semantics, Track, Tracker, TrackerCounters, TrackerSettings};
pub use validate::{
    is_key_chunk, stamp_to_proto, Detection, InteractionObs, InteractionTarget, InvalidMessage, RangeObs, RobotObs,
    Stamp,
};
