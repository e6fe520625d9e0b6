//! ROS 2 robots on the foresight service through rmw_zenoh (Jazzy and later): no DDS, and
//! no ROS installation to build or test.
//!
//! - [`typehash`]: ROS 2 type descriptions and their `RIHS01` hashes.
//! - [`msgs`]: the messages (`geometry_msgs` poses, `std_msgs/Bool`,
//!   `foresight_msgs/GoalBelief`) as CDR through `cdr-encoding`.
//! - [`graph`]: rmw_zenoh's data keys, liveliness tokens, QoS strings and attachments.
//! - [`Ros2Config`]: the `[ros2]` table of `foresight.toml`, read and checked with the
//!   whole file (`foresight_adapter::settings`).
//! - `adapter`: the node adapter (node `/foresight`): placements and beliefs out, robot
//!   poses and availability in.
//! - [`rmf`]: Open-RMF fleets: fleet states in, placements out as RMF tasks.
mod adapter;
pub mod graph;
pub mod msgs;
pub mod rmf;
pub mod typehash;

pub use adapter::{Ros2Adapter, Ros2StartError, Ros2Stats};
pub use foresight_adapter::settings::{Ros2Config, Ros2ConfigError, Ros2Robot};
