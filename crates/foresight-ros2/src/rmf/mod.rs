//! Open-RMF fleets on foresight: the robots of every RMF fleet adapter in, placements out as
//! RMF tasks, over rmw_zenoh like the rest of this crate.
//!
//! - [`msgs`]: `rmf_fleet_msgs` and `rmf_task_msgs` as CDR.
//! - [`Waypoints`]: the nav graph's named waypoints (`[rmf] waypoints`).
//! - [`tasks`]: the sans-IO rules that turn placements into task requests and cancels.
//! - [`RmfConfig`]: the `[rmf]` table, read and checked with the whole file
//!   (`foresight_adapter::settings`).
//! - [`adapter`]: the node adapter (node `/foresight_rmf`).
pub mod adapter;
pub mod msgs;
pub mod tasks;

pub use adapter::{RmfAdapter, RmfStats};
pub use foresight_adapter::settings::{RmfConfig, RmfConfigError, Waypoint, Waypoints, WaypointsError};
