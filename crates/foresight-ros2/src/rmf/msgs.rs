//! The Open-RMF messages foresight reads and writes, field for field as the `.msg` files of
//! open-rmf's `rmf_internal_msgs` declare them (copies in `tests/fixtures/rmf/`), encoded
//! as CDR by [`crate::msgs::encode`]; their type hashes are in [`crate::typehash`].

use crate::msgs::Time;
use serde::{Deserialize, Serialize};

/// `rmf_fleet_msgs/msg/Location`: a robot's place in the building's map frame (metres).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Location {
    pub t: Time,
    pub x: f32,
    pub y: f32,
    pub yaw: f32,
    pub obey_approach_speed_limit: bool,
    pub approach_speed_limit: f32,
    pub level_name: String,
    pub index: u64,
}

/// `rmf_fleet_msgs/msg/RobotMode`.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct RobotMode {
    pub mode: u32,
    pub mode_request_id: u64,
    pub performing_action: String,
}

impl RobotMode {
    pub const IDLE: u32 = 0;
    pub const CHARGING: u32 = 1;
    pub const MOVING: u32 = 2;
    pub const PAUSED: u32 = 3;
    pub const WAITING: u32 = 4;
    pub const EMERGENCY: u32 = 5;
    pub const GOING_HOME: u32 = 6;
    pub const DOCKING: u32 = 7;
    pub const ADAPTER_ERROR: u32 = 8;
    pub const CLEANING: u32 = 9;
    pub const PERFORMING_ACTION: u32 = 10;
    pub const ACTION_COMPLETED: u32 = 11;
}

/// `rmf_fleet_msgs/msg/RobotState`: `task_id` is the booking id of the task the robot is
/// performing (empty when it has none), as the fleet adapter fills it
/// (`FleetUpdateHandle.cpp`, `convert_state`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct RobotState {
    pub name: String,
    pub model: String,
    pub task_id: String,
    pub seq: u64,
    pub mode: RobotMode,
    pub battery_percent: f32,
    pub location: Location,
    pub path: Vec<Location>,
}

/// `rmf_fleet_msgs/msg/FleetState`: one fleet adapter's robots, on `/fleet_states`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FleetState {
    pub name: String,
    pub robots: Vec<RobotState>,
}

/// `rmf_task_msgs/msg/ApiRequest`: a JSON request of RMF's task API, on `task_api_requests`.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct ApiRequest {
    pub json_msg: String,
    pub request_id: String,
}

/// `rmf_task_msgs/msg/ApiResponse`, on `task_api_responses`.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct ApiResponse {
    /// `TYPE_UNINITIALIZED` 0, `TYPE_ACKNOWLEDGE` 1 (the request lives longer),
    /// `TYPE_RESPONDING` 2 (the answer).
    #[serde(rename = "type")]
    pub kind: u8,
    pub json_msg: String,
    pub request_id: String,
}

impl ApiResponse {
    pub const ACKNOWLEDGE: u8 = 1;
    pub const RESPONDING: u8 = 2;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msgs::{decode, encode};

    #[test]
    fn a_fleet_state_is_laid_out_as_cdr_aligns_it() {
        let m = FleetState {
            name: "f".into(),
            robots: vec![RobotState {
                name: "r".into(),
                mode: RobotMode { mode: RobotMode::IDLE, ..Default::default() },
                battery_percent: 50.0,
                location: Location { x: 1.0, y: 2.0, level_name: "L1".into(), ..Default::default() },
                ..Default::default()
            }],
        };
        let bytes = encode(&m);
        // header | "f\0" (len 4 + 2, padded to 12) | 1 robot (4) | "r\0" (4 + 2, pad 2) ...
        assert_eq!(&bytes[4..10], b"\x02\0\0\0f\0");
        assert_eq!(&bytes[12..16], &1u32.to_le_bytes());
        assert_eq!(decode::<FleetState>(&bytes).unwrap(), m);
    }
}
