//! `[rmf]`: Open-RMF fleets (`foresight-ros2`'s `rmf`); off unless present.
//!
//! ```toml
//! [rmf]
//! domain_id = 0                       # the RMF deployment's ROS_DOMAIN_ID
//! connect = ["tcp/127.0.0.1:7447"]    # the rmw_zenohd router; empty: the node's own session
//! fleets = ["tinyRobot"]              # fleets whose robots foresight places; empty: every fleet
//! level = "L1"                        # the RMF level of foresight's map; robots elsewhere are not placed
//! waypoints = "waypoints.csv"         # name,x,y[,level]: the nav graph's named waypoints (relative to this file)
//! fleet_states_topic = "/fleet_states"
//! task_api_requests_topic = "/task_api_requests"
//! task_api_responses_topic = "/task_api_responses"
//! robot_timeout_s = 10.0              # a robot absent from its fleet's states this long is gone
//! min_battery_percent = 20.0          # below it a robot is not available
//! redispatch_distance_m = 1.0         # re-task only when the placement left the task's waypoint this far
//! min_redispatch_interval_s = 10.0    # and at most this often per robot
//! response_timeout_s = 5.0            # an unanswered request is given up after this long
//! requester = "foresight"             # the tasks' requester and label
//! attachment = "v1"                   # as [ros2] attachment
//! ```
//!
//! A robot is known to foresight as `<fleet>.<robot>`.

use super::ros2::AttachmentFormat;
use super::waypoints::{Waypoints, WaypointsError};
use serde::Deserialize;
use std::path::Path;

/// What is wrong with an `[rmf]` table; each names the key and says all (no `source`: a
/// chain printed would say it twice).
#[derive(Debug, thiserror::Error)]
pub enum RmfConfigError {
    #[error("[rmf]: {0}")]
    Table(String),
    #[error("[rmf] {key}: {reason}")]
    Invalid { key: String, reason: String },
    #[error("[rmf] waypoints: {0}")]
    Waypoints(WaypointsError),
}

/// `[rmf]` as serde reads it, before its values are checked ([`RmfConfig::from_raw`]).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRmf {
    #[serde(default)]
    domain_id: u32,
    #[serde(default)]
    connect: Vec<String>,
    #[serde(default)]
    fleets: Vec<String>,
    level: Option<String>,
    waypoints: String,
    #[serde(default = "topic_fleet_states")]
    fleet_states_topic: String,
    #[serde(default = "topic_requests")]
    task_api_requests_topic: String,
    #[serde(default = "topic_responses")]
    task_api_responses_topic: String,
    #[serde(default = "super::default_robot_timeout_s")]
    robot_timeout_s: f64,
    #[serde(default = "default_min_battery_percent")]
    min_battery_percent: f64,
    #[serde(default = "default_redispatch_distance_m")]
    redispatch_distance_m: f64,
    #[serde(default = "default_min_redispatch_interval_s")]
    min_redispatch_interval_s: f64,
    #[serde(default = "default_response_timeout_s")]
    response_timeout_s: f64,
    #[serde(default = "default_requester")]
    requester: String,
    #[serde(default = "v1")]
    attachment: String,
}

fn topic_fleet_states() -> String {
    "/fleet_states".into()
}
fn topic_requests() -> String {
    "/task_api_requests".into()
}
fn topic_responses() -> String {
    "/task_api_responses".into()
}
// The task policy's keys default to `TaskPolicy::default()`, its one home.
fn default_min_battery_percent() -> f64 {
    TaskPolicy::default().min_battery_percent
}
fn default_redispatch_distance_m() -> f64 {
    TaskPolicy::default().redispatch_distance_m
}
fn default_min_redispatch_interval_s() -> f64 {
    TaskPolicy::default().min_redispatch_interval_s
}
fn default_response_timeout_s() -> f64 {
    TaskPolicy::default().response_timeout_s
}
fn default_requester() -> String {
    TaskPolicy::default().requester
}
fn v1() -> String {
    "v1".into()
}

/// The parameters of the rules that turn placements into RMF tasks (`[rmf]`; the rules
/// are `foresight-ros2`'s `rmf::tasks`).
#[derive(Debug, Clone, PartialEq)]
pub struct TaskPolicy {
    pub redispatch_distance_m: f64,
    pub min_redispatch_interval_s: f64,
    pub response_timeout_s: f64,
    /// `requester` and the label of every task (`labels: ["requester=..."]`).
    pub requester: String,
    /// The level of foresight's map; `None`: waypoints of every level.
    pub level: Option<String>,
    /// Below this charge a robot is not available.
    pub min_battery_percent: f64,
}

impl Default for TaskPolicy {
    fn default() -> Self {
        TaskPolicy {
            redispatch_distance_m: 1.0,
            min_redispatch_interval_s: 10.0,
            response_timeout_s: 5.0,
            requester: "foresight".into(),
            level: None,
            min_battery_percent: 20.0,
        }
    }
}

/// The validated `[rmf]` table, its waypoints loaded.
#[derive(Debug, Clone, PartialEq)]
pub struct RmfConfig {
    pub domain_id: u32,
    pub connect: Vec<String>,
    /// Empty: every fleet.
    pub fleets: Vec<String>,
    pub fleet_states_topic: String,
    pub task_api_requests_topic: String,
    pub task_api_responses_topic: String,
    pub robot_timeout_s: f64,
    pub policy: TaskPolicy,
    pub waypoints: Waypoints,
    pub attachment: AttachmentFormat,
}

impl RmfConfig {
    /// Reads and checks an `[rmf]` table; `base`: the directory relative paths
    /// (`waypoints`) are read from.
    pub fn from_table(table: toml::Table, base: &Path) -> Result<Self, RmfConfigError> {
        Self::from_raw(super::shape(table).map_err(RmfConfigError::Table)?, base)
    }

    /// Checks the values of an `[rmf]` table serde has read and loads its waypoints
    /// (relative to `base`).
    pub fn from_raw(raw: RawRmf, base: &Path) -> Result<Self, RmfConfigError> {
        let invalid = |key: &str, reason: String| RmfConfigError::Invalid { key: key.into(), reason };
        let non_negative = |key: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(v)
            } else {
                Err(invalid(key, format!("must be a finite number >= 0, not {v}")))
            }
        };
        for (key, v) in [("robot_timeout_s", raw.robot_timeout_s), ("response_timeout_s", raw.response_timeout_s)] {
            super::positive(v).map_err(|reason| invalid(key, reason))?;
        }
        let topic = |key: &str, t: &str| super::check_topic(t).map_err(|reason| invalid(key, reason));
        let attachment = AttachmentFormat::parse(&raw.attachment).map_err(|reason| invalid("attachment", reason))?;
        if let Some((i, reason)) = super::unusable_id(&raw.fleets) {
            return Err(invalid(&format!("fleets[{i}]"), reason));
        }
        if raw.requester.is_empty() {
            return Err(invalid("requester", "must not be empty".into()));
        }
        let policy = TaskPolicy {
            redispatch_distance_m: non_negative("redispatch_distance_m", raw.redispatch_distance_m)?,
            min_redispatch_interval_s: non_negative("min_redispatch_interval_s", raw.min_redispatch_interval_s)?,
            response_timeout_s: raw.response_timeout_s,
            requester: raw.requester,
            level: raw.level.filter(|l| !l.is_empty()),
            min_battery_percent: non_negative("min_battery_percent", raw.min_battery_percent)?,
        };
        let waypoints = Waypoints::load(&base.join(&raw.waypoints)).map_err(RmfConfigError::Waypoints)?;
        if let Some(level) = &policy.level {
            if waypoints.nearest(Some(level), 0.0, 0.0).is_none() {
                return Err(invalid("level", format!("no waypoint of `{}` is on level `{level}`", raw.waypoints)));
            }
        }
        Ok(RmfConfig {
            domain_id: raw.domain_id,
            connect: raw.connect,
            fleets: raw.fleets,
            fleet_states_topic: topic("fleet_states_topic", &raw.fleet_states_topic)?,
            task_api_requests_topic: topic("task_api_requests_topic", &raw.task_api_requests_topic)?,
            task_api_responses_topic: topic("task_api_responses_topic", &raw.task_api_responses_topic)?,
            robot_timeout_s: raw.robot_timeout_s,
            policy,
            waypoints,
            attachment,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use std::path::Path;

    fn parse(dir: &Path, text: &str) -> Result<RmfConfig, RmfConfigError> {
        RmfConfig::from_table(toml::from_str(text).unwrap(), dir)
    }

    #[test]
    fn defaults_and_errors_that_name_the_key() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("w.csv"), "name,x,y,level\na,1,2,L1\n").unwrap();
        let c = parse(dir.path(), "waypoints = \"w.csv\"").unwrap();
        assert_eq!(c.fleet_states_topic, "/fleet_states");
        assert_eq!(c.task_api_requests_topic, "/task_api_requests");
        assert_eq!(c.policy, TaskPolicy::default());
        assert_eq!(c.waypoints.all().len(), 1);
        let e = |t: &str| parse(dir.path(), t).unwrap_err().to_string();
        assert!(e("").contains("missing field `waypoints`"));
        assert!(e("waypoints = \"none.csv\"").contains("none.csv"));
        assert!(e("waypoints = \"w.csv\"\nlevel = \"L2\"").contains("[rmf] level: no waypoint"));
        assert!(e("waypoints = \"w.csv\"\nfleet = []").contains("unknown field `fleet`"));
        assert!(e("waypoints = \"w.csv\"\nfleets = [\"a/b\"]").contains("[rmf] fleets[0]"));
        assert!(e("waypoints = \"w.csv\"\nredispatch_distance_m = -1").contains("[rmf] redispatch_distance_m"));
        assert!(e("waypoints = \"w.csv\"\nfleet_states_topic = \"fleet_states\"").contains("[rmf] fleet_states_topic"));
        assert!(e("waypoints = \"w.csv\"\nresponse_timeout_s = 0").contains("[rmf] response_timeout_s"));
    }
}
