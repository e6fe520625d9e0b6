//! `[rmf]` in `foresight.toml`: off unless present. Its settings, their keys, defaults and
//! checks (the waypoints file loaded, relative to the config file), live below the node
//! and this crate ([`foresight_adapter::settings::rmf`]), so that the node's `Config` holds
//! them checked when the file is loaded; here under the names this crate's users know.
//!
//! A robot is known to foresight as `<fleet>.<robot>`.

pub use foresight_adapter::settings::rmf::{RmfConfig, RmfConfigError};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rmf::tasks::TaskPolicy;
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
