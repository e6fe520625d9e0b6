//! `[lcm]` in `foresight.toml`: off unless present.
//!
//! ```toml
//! [lcm]
//! url = "udpm://239.255.76.67:7667?ttl=0"
//! robots = ["r1", "r2"]   # robots whose robot_state_t is taken and who get placement_t
//! sensors = []            # sensor ids taken on DETECTIONS, RANGES, INTERACTIONS (empty: any)
//! robot_timeout_s = 10.0  # a robot whose state stops arriving this long is gone
//! beliefs = true          # publish goal_belief_t on FORESIGHT_<SITE>_BELIEFS
//! ```

use crate::udpm::{BadUrl, UdpmUrl};
use serde::Deserialize;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LcmConfigError {
    #[error("[lcm]: {0}")]
    Table(String),
    #[error("[lcm] url: {0}")]
    Url(#[from] BadUrl),
    #[error("[lcm] {key}: {reason}")]
    Invalid { key: &'static str, reason: String },
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    #[serde(default = "default_url")]
    url: String,
    #[serde(default)]
    robots: Vec<String>,
    #[serde(default)]
    sensors: Vec<String>,
    #[serde(default = "default_timeout")]
    robot_timeout_s: f64,
    #[serde(default = "default_true")]
    beliefs: bool,
}

fn default_url() -> String {
    "udpm://239.255.76.67:7667?ttl=0".into()
}
fn default_timeout() -> f64 {
    10.0
}
fn default_true() -> bool {
    true
}

/// The validated `[lcm]` table.
#[derive(Debug, Clone, PartialEq)]
pub struct LcmConfig {
    pub url: UdpmUrl,
    pub robots: Vec<String>,
    /// Empty: every sensor.
    pub sensors: Vec<String>,
    pub robot_timeout_s: f64,
    pub beliefs: bool,
}

impl LcmConfig {
    pub fn from_table(table: toml::Table) -> Result<Self, LcmConfigError> {
        let raw: Raw = toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| LcmConfigError::Table(e.message().to_owned()))?;
        if !(raw.robot_timeout_s.is_finite() && raw.robot_timeout_s > 0.0) {
            return Err(LcmConfigError::Invalid {
                key: "robot_timeout_s",
                reason: format!("must be a finite number > 0, not {}", raw.robot_timeout_s),
            });
        }
        for (key, ids) in [("robots", &raw.robots), ("sensors", &raw.sensors)] {
            if let Some(bad) = ids.iter().find(|id| !foresight_core::tracking::is_key_chunk(id)) {
                return Err(LcmConfigError::Invalid { key, reason: format!("`{bad}` is not a usable id") });
            }
        }
        Ok(Self {
            url: raw.url.parse()?,
            robots: raw.robots,
            sensors: raw.sensors,
            robot_timeout_s: raw.robot_timeout_s,
            beliefs: raw.beliefs,
        })
    }
}

/// The channels of a site; ids are used as given (not upper-cased).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Channels {
    prefix: String,
}

impl Channels {
    pub fn new(site: &str) -> Self {
        Self { prefix: format!("FORESIGHT_{site}") }
    }
    /// `FORESIGHT_<SITE>_PLACEMENT_<ID>` (out).
    pub fn placement(&self, robot_id: &str) -> String {
        format!("{}_PLACEMENT_{robot_id}", self.prefix)
    }
    /// `FORESIGHT_<SITE>_BELIEFS` (out).
    pub fn beliefs(&self) -> String {
        format!("{}_BELIEFS", self.prefix)
    }
    /// `FORESIGHT_<SITE>_ROBOT_STATE` (in, all robots).
    pub fn robot_state(&self) -> String {
        format!("{}_ROBOT_STATE", self.prefix)
    }
    /// `FORESIGHT_<SITE>_DETECTIONS` (in).
    pub fn detections(&self) -> String {
        format!("{}_DETECTIONS", self.prefix)
    }
    /// `FORESIGHT_<SITE>_RANGES` (in).
    pub fn ranges(&self) -> String {
        format!("{}_RANGES", self.prefix)
    }
    /// `FORESIGHT_<SITE>_INTERACTIONS` (in).
    pub fn interactions(&self) -> String {
        format!("{}_INTERACTIONS", self.prefix)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<LcmConfig, LcmConfigError> {
        LcmConfig::from_table(toml::from_str(text).unwrap())
    }

    #[test]
    fn defaults_and_errors() {
        let c = parse("robots = [\"r1\"]").unwrap();
        assert_eq!(c.url, UdpmUrl::default());
        assert_eq!(c.robots, vec!["r1".to_string()]);
        assert!(c.beliefs && c.sensors.is_empty());
        assert!(parse("robot = []").unwrap_err().to_string().contains("unknown field `robot`"));
        assert!(parse("url = \"udpm://1.2.3.4:7667\"").unwrap_err().to_string().contains("multicast"));
        assert!(parse("robots = [\"a/b\"]").unwrap_err().to_string().contains("robots"));
        assert!(parse("robot_timeout_s = 0").unwrap_err().to_string().contains("robot_timeout_s"));
    }

    #[test]
    fn channel_names_keep_the_ids_as_given() {
        let c = Channels::new("Lab");
        assert_eq!(c.placement("r1"), "FORESIGHT_Lab_PLACEMENT_r1");
        assert_eq!(c.robot_state(), "FORESIGHT_Lab_ROBOT_STATE");
        assert_eq!(c.beliefs(), "FORESIGHT_Lab_BELIEFS");
    }
}
