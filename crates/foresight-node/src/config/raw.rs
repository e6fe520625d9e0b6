//! The file's schema, exactly its shape: what serde reads before anything is checked.

use super::*;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Raw {
    #[serde(default = "default_site")]
    pub(crate) site: String,
    #[serde(default)]
    pub(crate) scenario: RawScenario,
    #[serde(default)]
    pub(crate) model: RawModel,
    #[serde(default)]
    pub(crate) zenoh: RawZenoh,
    #[serde(default)]
    pub(crate) node: RawNode,
    /// `paper` (Eq. 7/8) or `filter` (the recursive goal filter).
    #[serde(default = "default_predictor")]
    pub(crate) predictor: String,
    /// `region` (Eq. 1 given the last interaction's region) or `object` (given the class
    /// of the object used last).
    #[serde(default = "default_prior")]
    pub(crate) prior: String,
    /// Parameters of the goal filter: every field of `core::filter::FilterParams`, each
    /// defaulting to the code's default.
    #[serde(default)]
    pub(crate) filter: FilterParams,
    /// `[ros2]`: ROS 2 robots (off without it). The transports' tables are admitted here
    /// unread and read into their shapes (`foresight_adapter::settings`) only when they
    /// are checked (`TransportSections::check`), so that a recording's configuration
    /// replays whatever its transports' sections held.
    #[serde(rename = "ros2")]
    _ros2: Option<serde::de::IgnoredAny>,
    /// `[lcm]`: LCM robots and hosts (off without it).
    #[serde(rename = "lcm")]
    _lcm: Option<serde::de::IgnoredAny>,
    /// `[rmf]`: Open-RMF fleets (off without it).
    #[serde(rename = "rmf")]
    _rmf: Option<serde::de::IgnoredAny>,
    /// Online learning of the interaction model.
    #[serde(default)]
    pub(crate) learning: RawLearning,
    /// Recording to MCAP (off without it).
    #[serde(default)]
    pub(crate) record: Option<RawRecord>,
    /// The Foxglove live view (off without it).
    #[serde(default)]
    pub(crate) foxglove: Option<RawFoxglove>,
    /// Active/standby predictors per site (off without it).
    #[serde(default)]
    pub(crate) failover: RawFailover,
    /// The placement objective and its parameters.
    #[serde(default)]
    pub(crate) placement: crate::placement_config::RawPlacement,
}

/// `[failover]`: several predictors per site, one active (`foresight_engine::Leadership`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub(crate) struct RawFailover {
    pub(crate) enabled: bool,
    pub(crate) lease_s: f64,
    pub(crate) settle_s: f64,
}

impl Default for RawFailover {
    fn default() -> Self {
        let d = LeadershipSettings::default();
        Self { enabled: false, lease_s: d.lease_s, settle_s: d.settle_s }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawFoxglove {
    #[serde(default = "default_foxglove_listen")]
    pub(crate) listen: String,
    /// The level the view shows of a whole building (default: its first).
    pub(crate) level: Option<String>,
}

/// Where the Foxglove live view listens unless `[foxglove] listen` says otherwise.
pub const DEFAULT_FOXGLOVE_LISTEN: &str = "127.0.0.1:8765";

pub(crate) fn default_foxglove_listen() -> String {
    DEFAULT_FOXGLOVE_LISTEN.into()
}

/// Whether `s` is `HOST:PORT` (`[IPV6]:PORT`), the form `[foxglove] listen` takes.
pub fn is_host_port(s: &str) -> bool {
    s.rsplit_once(':').is_some_and(|(host, port)| {
        let host = host.strip_prefix('[').and_then(|h| h.strip_suffix(']')).unwrap_or(host);
        !host.is_empty() && !host.contains(['/', ' ']) && port.parse::<u16>().is_ok()
    })
}

pub(crate) fn default_predictor() -> String {
    "paper".into()
}

pub(crate) fn default_prior() -> String {
    "region".into()
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRecord {
    pub(crate) file: String,
    /// Start a new file once one holds this many megabytes (10^6 bytes); 0 or absent: never.
    #[serde(default)]
    pub(crate) rotate_mb: f64,
}

pub(crate) fn default_site() -> String {
    "demo".into()
}

/// `[scenario] levels`: a word (`"all"`) or a list of level names.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub(crate) enum RawLevels {
    Word(String),
    Names(Vec<String>),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawScenario {
    #[serde(default = "default_scenario_dir")]
    pub(crate) dir: String,
    /// "upfront" or "on_first_use" ([`FieldBuild`]).
    #[serde(default = "default_fields")]
    pub(crate) fields: String,
    /// Fields of large floors in a byte per free cell (`Config::compact_fields`).
    #[serde(default = "default_compact_fields")]
    pub(crate) compact_fields: bool,
    /// Bounds on the scenario's files ([`FileLimits`]).
    pub(crate) max_cells: Option<u64>,
    pub(crate) max_objects: Option<usize>,
    /// The building level a plain map is, by name (`Config::scenario_level`).
    pub(crate) level: Option<String>,
    /// "all": every level of the scenario's building (`Config::whole_building`); a list
    /// of level names: those levels of it, the others served by other predictors
    /// (`Config::owned_levels`).
    pub(crate) levels: Option<RawLevels>,
    /// Sensor or robot id → the level its messages are on when they name none.
    #[serde(default)]
    pub(crate) sender_levels: std::collections::BTreeMap<String, String>,
}
impl Default for RawScenario {
    fn default() -> Self {
        Self {
            dir: default_scenario_dir(),
            fields: default_fields(),
            compact_fields: default_compact_fields(),
            max_cells: None,
            max_objects: None,
            level: None,
            levels: None,
            sender_levels: Default::default(),
        }
    }
}
pub(crate) fn default_compact_fields() -> bool {
    true
}
pub(crate) fn default_fields() -> String {
    "upfront".into()
}
pub(crate) fn default_scenario_dir() -> String {
    "demo".into()
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawModel {
    #[serde(default = "default_model_file")]
    pub(crate) file: String,
    #[serde(default = "default_alpha")]
    pub(crate) alpha: f64,
}
impl Default for RawModel {
    fn default() -> Self {
        Self { file: default_model_file(), alpha: default_alpha() }
    }
}
pub(crate) fn default_model_file() -> String {
    "interaction_model.csv".into()
}
pub(crate) fn default_alpha() -> f64 {
    1.0
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawZenoh {
    #[serde(default)]
    pub(crate) config: String,
    pub(crate) mode: Option<Mode>,
    pub(crate) connect: Option<Vec<String>>,
    pub(crate) listen: Option<Vec<String>>,
    pub(crate) multicast_scouting: Option<bool>,
    /// Accept listening on a non-loopback endpoint without TLS.
    #[serde(default)]
    pub(crate) allow_insecure: bool,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub(crate) struct RawNode {
    pub(crate) belief_interval_s: f64,
    pub(crate) person_ttl_s: f64,
    pub(crate) max_people: usize,
    pub(crate) max_robots: usize,
    pub(crate) visible_s: f64,
    pub(crate) stats_interval_s: f64,
    pub(crate) max_id_bytes: usize,
    pub(crate) stamp_window_s: f64,
    pub(crate) serve_arrivals_m: f64,
    /// Tracking across levels by a portal's exit: the window (0: off) and the radius.
    pub(crate) handover_window_s: f64,
    pub(crate) handover_radius_m: f64,
    pub(crate) max_input_keys: usize,
    pub(crate) max_declared_keys: usize,
    /// Where people's last interactions are kept across restarts ("": nowhere).
    pub(crate) people_state_file: String,
}
impl Default for RawNode {
    fn default() -> Self {
        let p = NodeParams::default();
        Self {
            belief_interval_s: match p.rounds {
                Rounds::Every(s) => s,
                Rounds::Immediate | Rounds::OnRequest => 0.0,
            },
            person_ttl_s: p.tracker.person_ttl_s,
            max_people: p.tracker.max_people,
            max_robots: p.max_robots,
            visible_s: p.visible_s,
            stats_interval_s: p.stats_interval_s,
            max_id_bytes: p.tracker.max_id_bytes,
            stamp_window_s: p.tracker.stamp_window_s,
            serve_arrivals_m: p.serve_arrivals_m.unwrap_or(0.0),
            handover_window_s: p.handover.map_or(0.0, |h| h.window_s),
            handover_radius_m: p.handover.unwrap_or_default().radius_m,
            max_input_keys: p.max_input_keys,
            max_declared_keys: p.max_declared_keys,
            people_state_file: String::new(),
        }
    }
}

/// The most input keys `[node] max_input_keys` may number (each costs a name and a map
/// entry per receive thread).
pub(crate) const MAX_INPUT_KEYS: usize = 1_000_000;

/// The accepted range of each duration key, seconds (lower bound exclusive when 0).
pub(crate) const DURATION_RANGES: [(&str, f64, f64); 4] = [
    ("node.person_ttl_s", 0.0, 86_400.0),
    ("node.visible_s", 0.0, 86_400.0),
    ("node.stats_interval_s", 0.1, 86_400.0),
    ("node.stamp_window_s", 0.0, 86_400.0),
];
