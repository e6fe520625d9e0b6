//! `[lcm]` in `foresight.toml`: off unless present. Its settings, their keys, defaults and
//! checks, live below the node and this crate ([`foresight_adapter::settings::lcm`]), so
//! that the node's `Config` holds them checked when the file is loaded; here under the
//! names this crate's users know. The channels of a site ([`Channels`]) are this crate's.

pub use foresight_adapter::settings::lcm::{LcmConfig, LcmConfigError};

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

    #[test]
    fn channel_names_keep_the_ids_as_given() {
        let c = Channels::new("Lab");
        assert_eq!(c.placement("r1"), "FORESIGHT_Lab_PLACEMENT_r1");
        assert_eq!(c.robot_state(), "FORESIGHT_Lab_ROBOT_STATE");
        assert_eq!(c.beliefs(), "FORESIGHT_Lab_BELIEFS");
    }
}
