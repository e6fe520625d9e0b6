//! People tracking: from validated observations to one track per person (docs/method.md §3).
//!
//! Pure: no Zenoh, no tokio, no clocks. Time enters only as message stamps (time of
//! validity, seconds since the Unix epoch) and as an explicit `now` passed by the caller.
//!
//! The data path through this module reads straight:
//! decoded message → [`observation`] → observation → [`fusion`] → [`Tracker`] → [`Track`].
//! - [`observation`]: observation types (and the field checks every transport uses) that cannot hold a
//!   non-finite number or an empty id; errors name the message and the field.
//! - [`fusion`]: X_h = sensor pose ⊕ (range along bearing) and θ_h = sensor yaw + body yaw.
//! - [`tracker`]: one track per person, out-of-order and TTL handling, the last
//!   interaction's region. Every observation that is not used is counted.
pub mod fusion;
pub mod observation;
pub mod tracker;

pub use fusion::{Placed, RangeSource};
pub use observation::{
    is_key_chunk, Check, Detection, InteractionObs, InteractionTarget, InvalidMessage, Observation, RangeObs, RobotObs,
    Stamp, MAX_ID_BYTES,
};
pub use tracker::{Fix, Outcome, Semantics, Track, Tracker, TrackerCounters, TrackerSettings};
