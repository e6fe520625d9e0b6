//! `[placement]` of `foresight.toml`: which objective places the robots, and the latency
//! objective's parameters (docs/method.md §5b). Each key defaults to the code's default.

use foresight_engine::{LatencyObjective, PlacementObjective};
use serde::Deserialize;

/// `[placement]` as written in the file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub(crate) struct RawPlacement {
    /// `"eq9"` (the paper's Eq. 9) or `"latency"`.
    objective: String,
    robot_speed_mps: f64,
    horizon_s: f64,
    follow_distance_m: f64,
    walking_speed_mps: f64,
    mean_dwell_s: f64,
}

impl Default for RawPlacement {
    fn default() -> Self {
        let l = LatencyObjective::default();
        Self {
            objective: PlacementObjective::DEFAULT_NAME.to_owned(),
            robot_speed_mps: l.placement.robot_speed_mps,
            horizon_s: l.placement.horizon_s,
            follow_distance_m: l.placement.follow_distance_m,
            walking_speed_mps: l.walking_speed_mps,
            mean_dwell_s: l.mean_dwell_s,
        }
    }
}

impl RawPlacement {
    /// The objective, or the key (under `placement.`) that is wrong and why.
    pub(crate) fn objective(&self) -> Result<PlacementObjective, (String, String)> {
        let mut latency = LatencyObjective {
            walking_speed_mps: self.walking_speed_mps,
            mean_dwell_s: self.mean_dwell_s,
            ..LatencyObjective::default()
        };
        latency.placement.robot_speed_mps = self.robot_speed_mps;
        latency.placement.horizon_s = self.horizon_s;
        latency.placement.follow_distance_m = self.follow_distance_m;
        latency
            .validate()
            .map_err(|e| (format!("placement.{}", e.name), format!("must be {}, not {}", e.what, e.value)))?;
        match self.objective.as_str() {
            "eq9" => Ok(PlacementObjective::Eq9),
            "latency" => Ok(PlacementObjective::Latency(latency)),
            other => Err(("placement.objective".into(), format!("must be \"latency\" or \"eq9\", not \"{other}\""))),
        }
    }
}
