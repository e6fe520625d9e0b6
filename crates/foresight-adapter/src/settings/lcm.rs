//! `[lcm]`: LCM robots and hosts (`foresight-lcm`); off unless present.
//!
//! ```toml
//! [lcm]
//! url = "udpm://239.255.76.67:7667?ttl=0"
//! robots = ["r1", "r2"]   # robots whose robot_state_t is taken and who get placement_t
//! sensors = []            # sensor ids taken on DETECTIONS, RANGES, INTERACTIONS (empty: any)
//! robot_timeout_s = 10.0  # a robot whose state stops arriving this long is gone
//! beliefs = true          # publish goal_belief_t on FORESIGHT_<SITE>_BELIEFS
//! ```

use serde::Deserialize;
use std::net::Ipv4Addr;

/// What is wrong with an `[lcm]` table; each names the key and says all (no `source`: a
/// chain printed would say it twice).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LcmConfigError {
    #[error("[lcm]: {0}")]
    Table(String),
    #[error("[lcm] url: {0}")]
    Url(BadUrl),
    #[error("[lcm] {key}: {reason}")]
    Invalid { key: String, reason: String },
}

/// `[lcm]` as serde reads it, before its values are checked ([`LcmConfig::from_raw`]).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawLcm {
    #[serde(default = "default_url")]
    url: String,
    #[serde(default)]
    robots: Vec<String>,
    #[serde(default)]
    sensors: Vec<String>,
    #[serde(default = "super::default_robot_timeout_s")]
    robot_timeout_s: f64,
    #[serde(default = "default_true")]
    beliefs: bool,
}

fn default_url() -> String {
    let UdpmUrl { group, port, ttl } = UdpmUrl::default();
    format!("udpm://{group}:{port}?ttl={ttl}")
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
    /// Reads and checks an `[lcm]` table.
    pub fn from_table(table: toml::Table) -> Result<Self, LcmConfigError> {
        Self::from_raw(super::shape(table).map_err(LcmConfigError::Table)?)
    }

    /// Checks the values of an `[lcm]` table serde has read.
    pub fn from_raw(raw: RawLcm) -> Result<Self, LcmConfigError> {
        super::positive(raw.robot_timeout_s)
            .map_err(|reason| LcmConfigError::Invalid { key: "robot_timeout_s".into(), reason })?;
        for (key, ids) in [("robots", &raw.robots), ("sensors", &raw.sensors)] {
            if let Some((i, reason)) = super::unusable_id(ids) {
                return Err(LcmConfigError::Invalid { key: format!("{key}[{i}]"), reason });
            }
        }
        Ok(Self {
            url: raw.url.parse().map_err(LcmConfigError::Url)?,
            robots: raw.robots,
            sensors: raw.sensors,
            robot_timeout_s: raw.robot_timeout_s,
            beliefs: raw.beliefs,
        })
    }
}

/// An `udpm://GROUP:PORT?ttl=N` URL (LCM's UDP multicast).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct UdpmUrl {
    pub group: Ipv4Addr,
    pub port: u16,
    pub ttl: u32,
}

impl Default for UdpmUrl {
    fn default() -> Self {
        Self { group: Ipv4Addr::new(239, 255, 76, 67), port: 7667, ttl: 0 }
    }
}

/// Why a string is no `udpm://` URL.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("LCM URL `{url}`: {reason}")]
pub struct BadUrl {
    pub url: String,
    pub reason: String,
}

impl std::str::FromStr for UdpmUrl {
    type Err = BadUrl;
    fn from_str(url: &str) -> Result<Self, BadUrl> {
        let bad = |reason: &str| BadUrl { url: url.to_owned(), reason: reason.to_owned() };
        let rest = url.strip_prefix("udpm://").ok_or_else(|| bad("only udpm:// is supported"))?;
        let (addr, query) = rest.split_once('?').unwrap_or((rest, ""));
        let mut out = UdpmUrl::default();
        if !addr.is_empty() {
            let (group, port) = addr.split_once(':').unwrap_or((addr, "7667"));
            out.group = group.parse().map_err(|_| bad("the group is not an IPv4 address"))?;
            if !out.group.is_multicast() {
                return Err(bad("the group is not a multicast address (224.0.0.0/4)"));
            }
            out.port = port.parse().map_err(|_| bad("the port is not a number 0–65535"))?;
        }
        for option in query.split('&').filter(|o| !o.is_empty()) {
            match option.split_once('=') {
                Some(("ttl", v)) => out.ttl = v.parse().map_err(|_| bad("ttl is not a number"))?,
                // Receive buffer size: the kernel default is kept.
                Some(("recv_buf_size", v)) if v.parse::<u64>().is_ok() => {}
                _ => return Err(bad(&format!("unknown option `{option}` (known: ttl, recv_buf_size)"))),
            }
        }
        Ok(out)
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
}
