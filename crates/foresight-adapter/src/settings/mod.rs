//! The transports' sections of `foresight.toml` — `[ros2]`, `[rmf]` and `[lcm]` — as plain
//! data, parsed and validated: below the node and the transports, so that the node's
//! `Config` holds them typed and checked when the file is loaded (it cannot name the
//! transports, which depend on it), and each transport takes them as they are (its crate
//! re-exports its own at its top: `foresight_ros2::Ros2Config`, `foresight_lcm::LcmConfig`,
//! `foresight_ros2::rmf::RmfConfig`).
//!
//! Each section is read in two steps, as the node's own sections are: serde reads its
//! shape (`Raw*`, unknown keys are errors), then `from_raw` checks its values, every error
//! naming the section and the key (`[lcm] url: ...`). `from_table` does both for a table
//! read on its own.

pub mod lcm;
pub mod rmf;
pub mod ros2;
pub mod waypoints;

pub use lcm::{BadUrl, LcmConfig, LcmConfigError, RawLcm, UdpmUrl};
pub use rmf::{RawRmf, RmfConfig, RmfConfigError, TaskPolicy};
pub use ros2::{AttachmentFormat, RawRos2, Ros2Config, Ros2ConfigError, Ros2Robot};
pub use waypoints::{Waypoint, Waypoints, WaypointsError};

/// How long a robot whose states stop stays present (seconds), when a section does not say
/// (`robot_timeout_s` of `[ros2]`, `[lcm]` and `[rmf]`).
pub const DEFAULT_ROBOT_TIMEOUT_S: f64 = 10.0;

fn default_robot_timeout_s() -> f64 {
    DEFAULT_ROBOT_TIMEOUT_S
}

/// `v` when it is a finite number > 0; the reason when it is not.
fn positive(v: f64) -> Result<f64, String> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!("must be a finite number > 0, not {v}"))
    }
}

/// The index and reason of the first of `ids` (robots, sensors, fleets) that cannot be one
/// chunk of a key expression, as the ids the service keys by must be.
fn unusable_id<'a>(ids: impl IntoIterator<Item = &'a String>) -> Option<(usize, String)> {
    ids.into_iter()
        .enumerate()
        .find(|(_, id)| !foresight_core::tracking::is_key_chunk(id))
        .map(|(i, id)| (i, format!("`{id}` is not a usable id (one key chunk: no `/`, `*`, `$`, `#`, `?`, `@`)")))
}

/// A table read on its own into a section's shape; the error is serde's message (the
/// caller names the section).
fn shape<T: serde::de::DeserializeOwned>(table: toml::Table) -> Result<T, String> {
    toml::Value::Table(table).try_into().map_err(|e: toml::de::Error| e.message().to_owned())
}

/// Whether `topic` is an absolute ROS 2 topic name (`/a/b`: letters, digits, `_`); the
/// reason when it is not.
fn check_topic(topic: &str) -> Result<String, String> {
    let ok = topic.starts_with('/')
        && topic.len() > 1
        && !topic.ends_with('/')
        && !topic.contains("//")
        && topic.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'/');
    if ok {
        Ok(topic.to_owned())
    } else {
        Err(format!("`{topic}` is not an absolute ROS 2 topic name (/a/b, letters, digits, _)"))
    }
}
