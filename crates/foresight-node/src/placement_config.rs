//! `[placement]` of `foresight.toml`: which objective places the robots, and the latency
//! objective's parameters (docs/method.md §5b). Each key defaults to the code's default.

use foresight_engine::{LatencyObjective, LiftRobots, PlacementObjective};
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
    /// The robots that may ride lifts between levels: ids, or `["*"]` for every robot.
    lift_robots: Vec<String>,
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
            lift_robots: Vec::new(),
        }
    }
}

impl RawPlacement {
    /// The robots that may ride lifts, or the key that is wrong and why.
    pub(crate) fn lift_robots(&self) -> Result<LiftRobots, (String, String)> {
        let key = || "placement.lift_robots".to_owned();
        if !self.lift_robots.is_empty() && self.objective == "eq9" {
            let why = "robots ride lifts with the latency objective only (objective = \"eq9\" places every robot on its own level)";
            return Err((key(), why.into()));
        }
        match self.lift_robots.as_slice() {
            [] => Ok(LiftRobots::Nobody),
            [all] if all == "*" => Ok(LiftRobots::Everyone),
            ids => {
                if let Some(bad) = ids.iter().find(|id| !foresight_core::tracking::is_key_chunk(id)) {
                    return Err((key(), format!("holds robot ids (one key chunk each) or is [\"*\"], not `{bad}`")));
                }
                Ok(LiftRobots::Named(ids.iter().cloned().collect()))
            }
        }
    }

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

#[cfg(test)]
mod tests {
    use crate::config::{Config, ConfigError};
    use foresight_engine::{LatencyObjective, LiftRobots, PlacementObjective};
    use std::path::Path;

    fn objective(placement: &str) -> Result<PlacementObjective, ConfigError> {
        let text = format!("site = \"lab\"\n[scenario]\ndir = \"demo\"\n[placement]\n{placement}\n");
        Ok(Config::from_toml(&text, Path::new("/etc/foresight/foresight.toml"))?.node.objective)
    }

    #[test]
    fn eq9_is_the_default_and_latency_takes_its_parameters() {
        assert_eq!(objective("").unwrap(), PlacementObjective::Latency(LatencyObjective::default()));
        assert_eq!(PlacementObjective::site_default(), PlacementObjective::Latency(LatencyObjective::default()));
        assert_eq!(objective("objective = \"eq9\"").unwrap(), PlacementObjective::Eq9);
        let mut want = LatencyObjective { mean_dwell_s: 60.0, ..LatencyObjective::default() };
        want.placement.robot_speed_mps = 0.7;
        let got = objective("objective = \"latency\"\nrobot_speed_mps = 0.7\nmean_dwell_s = 60").unwrap();
        assert_eq!(got, PlacementObjective::Latency(want));
        // The node hands it to the engine.
        let text = "site = \"lab\"\n[scenario]\ndir = \"demo\"\n[placement]\nobjective = \"latency\"\n";
        let c = Config::from_toml(text, Path::new("f.toml")).unwrap();
        assert_eq!(c.node.engine().objective, PlacementObjective::Latency(LatencyObjective::default()));
    }

    fn lift_robots(placement: &str) -> Result<LiftRobots, ConfigError> {
        let text = format!("site = \"lab\"\n[scenario]\ndir = \"demo\"\n[placement]\n{placement}\n");
        Ok(Config::from_toml(&text, Path::new("f.toml"))?.node.engine().lift_robots)
    }

    #[test]
    fn lift_robots_are_nobody_by_default_everyone_or_named() {
        assert_eq!(lift_robots("").unwrap(), LiftRobots::Nobody);
        assert_eq!(lift_robots("lift_robots = []").unwrap(), LiftRobots::Nobody);
        assert_eq!(lift_robots("lift_robots = [\"*\"]").unwrap(), LiftRobots::Everyone);
        let named = lift_robots("lift_robots = [\"tiny.r1\", \"r2\"]").unwrap();
        assert_eq!(named, LiftRobots::Named(["tiny.r1".to_owned(), "r2".to_owned()].into()));
        assert!(named.admits("r2") && !named.admits("r3") && LiftRobots::Everyone.admits("r3"));
        for bad in [
            "lift_robots = [\"a/b\"]",
            "lift_robots = [\"\"]",
            "lift_robots = [\"*\", \"r1\"]",
            "objective = \"eq9\"\nlift_robots = [\"r1\"]",
        ] {
            let e = lift_robots(bad).unwrap_err().to_string();
            assert!(e.contains("placement.lift_robots") && e.contains("f.toml"), "{bad}: {e}");
        }
    }

    #[test]
    fn a_bad_value_is_named_by_its_key() {
        for (line, key) in [
            ("objective = \"nearest\"", "placement.objective"),
            ("objective = \"latency\"\nhorizon_s = 0", "placement.horizon_s"),
            ("robot_speed_mps = -1", "placement.robot_speed_mps"),
            ("mean_dwell_s = inf", "placement.mean_dwell_s"),
        ] {
            let e = objective(line).unwrap_err().to_string();
            assert!(e.contains(key), "{line}: {e}");
        }
        let e = objective("speed = 1").unwrap_err().to_string();
        assert!(e.contains("speed"), "{e}");
    }
}
