//! `config/foresight.toml` (docs/interfaces.md, "Configuration"): parsed with serde, then
//! validated into [`Config`], which cannot hold a bad value. Unknown keys are errors that
//! name the key; paths are relative to the config file.

use super::keys::Keys;
pub use super::learning_state::NodeLearning;
use super::predictor::NodeSettings;
use foresight_core::filter::{BeliefMethod, FilterParams};
use foresight_core::scenario::{FieldBuild, Scenario, Settings};
use foresight_core::tracking::TrackerSettings;
use foresight_engine::{LeadershipSettings, LearningSettings};
use foresight_files::map::FileLimits;
use foresight_files::{load_scenario, LoadError, LoadOptions};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// What can be wrong with a configuration. Every variant names the file or the key.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("{}: {source}", path.display())]
    Read { path: PathBuf, source: std::io::Error },
    #[error("{}: {source}", path.display())]
    Parse { path: PathBuf, source: Box<toml::de::Error> },
    #[error("{}: key `{key}`: {reason}", path.display())]
    Invalid { path: PathBuf, key: String, reason: String },
    #[error("zenoh configuration `{key}`: {reason}")]
    Zenoh { key: String, reason: String },
    #[error("interaction model: {0}")]
    Model(#[from] LoadError),
    #[error("{0}")]
    Fit(#[from] crate::learning_state::StateError),
}

// ---- raw: exactly the file's shape -------------------------------------------------

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    #[serde(default = "default_site")]
    site: String,
    #[serde(default)]
    scenario: RawScenario,
    #[serde(default)]
    model: RawModel,
    #[serde(default)]
    zenoh: RawZenoh,
    #[serde(default)]
    node: RawNode,
    /// `paper` (Eq. 7/8) or `filter` (the recursive goal filter).
    #[serde(default = "default_predictor")]
    predictor: String,
    /// Parameters of the goal filter: every field of `core::filter::FilterParams`, each
    /// defaulting to the code's default.
    #[serde(default)]
    filter: FilterParams,
    /// `[ros2]`: checked by the ROS 2 adapter (`foresight-ros2`).
    ros2: Option<toml::Table>,
    /// `[lcm]`: checked by the LCM adapter (`foresight-lcm`).
    lcm: Option<toml::Table>,
    /// Online learning of the interaction model.
    #[serde(default)]
    learning: RawLearning,
    /// Recording to MCAP (off without it).
    #[serde(default)]
    record: Option<RawRecord>,
    /// The Foxglove live view (off without it).
    #[serde(default)]
    foxglove: Option<RawFoxglove>,
    /// Active/standby predictors per site (off without it).
    #[serde(default)]
    failover: RawFailover,
    /// The placement objective and its parameters.
    #[serde(default)]
    placement: crate::placement_config::RawPlacement,
}

/// `[failover]`: several predictors per site, one active (`foresight_engine::Leadership`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct RawFailover {
    enabled: bool,
    lease_s: f64,
    settle_s: f64,
}

impl Default for RawFailover {
    fn default() -> Self {
        let d = LeadershipSettings::default();
        Self { enabled: false, lease_s: d.lease_s, settle_s: d.settle_s }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFoxglove {
    #[serde(default = "default_foxglove_listen")]
    listen: String,
}

/// Where the Foxglove live view listens unless `[foxglove] listen` says otherwise.
pub const DEFAULT_FOXGLOVE_LISTEN: &str = "127.0.0.1:8765";

fn default_foxglove_listen() -> String {
    DEFAULT_FOXGLOVE_LISTEN.into()
}

/// Whether `s` is `HOST:PORT` (`[IPV6]:PORT`), the form `[foxglove] listen` takes.
pub fn is_host_port(s: &str) -> bool {
    s.rsplit_once(':').is_some_and(|(host, port)| {
        let host = host.strip_prefix('[').and_then(|h| h.strip_suffix(']')).unwrap_or(host);
        !host.is_empty() && !host.contains(['/', ' ']) && port.parse::<u16>().is_ok()
    })
}

fn default_predictor() -> String {
    "paper".into()
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRecord {
    file: String,
    /// Start a new file once one holds this many megabytes (10^6 bytes); 0 or absent: never.
    #[serde(default)]
    rotate_mb: f64,
}

fn default_site() -> String {
    "demo".into()
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    #[serde(default = "default_scenario_dir")]
    dir: String,
    /// "upfront" or "on_first_use" ([`FieldBuild`]).
    #[serde(default = "default_fields")]
    fields: String,
    /// Bounds on the scenario's files ([`FileLimits`]).
    max_cells: Option<u64>,
    max_objects: Option<usize>,
}
impl Default for RawScenario {
    fn default() -> Self {
        Self { dir: default_scenario_dir(), fields: default_fields(), max_cells: None, max_objects: None }
    }
}
fn default_fields() -> String {
    "upfront".into()
}
fn default_scenario_dir() -> String {
    "demo".into()
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawModel {
    #[serde(default = "default_model_file")]
    file: String,
    #[serde(default = "default_alpha")]
    alpha: f64,
}
impl Default for RawModel {
    fn default() -> Self {
        Self { file: default_model_file(), alpha: default_alpha() }
    }
}
fn default_model_file() -> String {
    "interaction_model.csv".into()
}
fn default_alpha() -> f64 {
    1.0
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawZenoh {
    #[serde(default)]
    config: String,
    mode: Option<Mode>,
    connect: Option<Vec<String>>,
    listen: Option<Vec<String>>,
    multicast_scouting: Option<bool>,
    /// Accept listening on a non-loopback endpoint without TLS.
    #[serde(default)]
    allow_insecure: bool,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct RawNode {
    belief_interval_s: f64,
    person_ttl_s: f64,
    max_people: usize,
    max_robots: usize,
    visible_s: f64,
    stats_interval_s: f64,
    max_id_bytes: usize,
    stamp_window_s: f64,
    serve_arrivals_m: f64,
    max_input_keys: usize,
    max_declared_keys: usize,
    /// Where people's last interactions are kept across restarts ("": nowhere).
    people_state_file: String,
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
            max_input_keys: p.max_input_keys,
            max_declared_keys: p.max_declared_keys,
            people_state_file: String::new(),
        }
    }
}

/// The most input keys `[node] max_input_keys` may number (each costs a name and a map
/// entry per receive thread).
const MAX_INPUT_KEYS: usize = 1_000_000;

/// The accepted range of each duration key, seconds (lower bound exclusive when 0).
const DURATION_RANGES: [(&str, f64, f64); 4] = [
    ("node.person_ttl_s", 0.0, 86_400.0),
    ("node.visible_s", 0.0, 86_400.0),
    ("node.stats_interval_s", 0.1, 86_400.0),
    ("node.stamp_window_s", 0.0, 86_400.0),
];

// ---- validated ---------------------------------------------------------------------

/// Zenoh session mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    Peer,
    Client,
    Router,
}

impl Mode {
    pub fn as_str(self) -> &'static str {
        match self {
            Mode::Peer => "peer",
            Mode::Client => "client",
            Mode::Router => "router",
        }
    }
}

/// How to open the Zenoh session, the way the Zenoh examples' `CommonArgs` do: a JSON5
/// file (optional), then mode, endpoints and scouting on top of it. Keys left unset keep
/// the file's value; without a file, the defaults are peer mode and no multicast scouting.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ZenohSettings {
    pub config_file: Option<PathBuf>,
    pub mode: Option<Mode>,
    pub connect: Vec<String>,
    pub listen: Vec<String>,
    pub multicast_scouting: Option<bool>,
    /// `allow_insecure`: listening beyond loopback without TLS is accepted
    /// ([`crate::security::check_zenoh`]).
    pub allow_insecure: bool,
}

impl ZenohSettings {
    /// A session on loopback only: `mode`, listening on / connecting to the given
    /// endpoints, multicast scouting off (tests and the demo).
    pub fn loopback(mode: Mode, listen: Vec<String>, connect: Vec<String>) -> Self {
        Self {
            config_file: None,
            mode: Some(mode),
            connect,
            listen,
            multicast_scouting: Some(false),
            allow_insecure: false,
        }
    }

    /// `--connect` / `--listen` from the command line replace the file's lists when given.
    pub fn override_endpoints(&mut self, connect: Vec<String>, listen: Vec<String>) {
        if !connect.is_empty() {
            self.connect = connect;
        }
        if !listen.is_empty() {
            self.listen = listen;
        }
    }

    /// The Zenoh configuration: `Config::from_file`, then `insert_json5` overrides.
    pub fn to_zenoh(&self) -> Result<zenoh::Config, ConfigError> {
        let mut config = match &self.config_file {
            Some(path) => zenoh::Config::from_file(path)
                .map_err(|e| ConfigError::Zenoh { key: path.display().to_string(), reason: e.to_string() })?,
            None => zenoh::Config::default(),
        };
        let mut insert = |key: &str, value: String| {
            config
                .insert_json5(key, &value)
                .map_err(|e| ConfigError::Zenoh { key: key.to_owned(), reason: e.to_string() })
        };
        let mode = self.mode.or(self.config_file.is_none().then_some(Mode::Peer));
        if let Some(mode) = mode {
            insert("mode", json_string(mode.as_str()))?;
        }
        if !self.connect.is_empty() {
            insert("connect/endpoints", json_list(&self.connect))?;
        }
        if !self.listen.is_empty() {
            insert("listen/endpoints", json_list(&self.listen))?;
        }
        let multicast = self.multicast_scouting.or(self.config_file.is_none().then_some(false));
        if let Some(on) = multicast {
            insert("scouting/multicast/enabled", on.to_string())?;
        }
        Ok(config)
    }
}

/// Zenoh's default lease, milliseconds (`transport/link/tx/lease`).
const ZENOH_DEFAULT_LEASE_MS: u64 = 10_000;

/// With `[failover]`, a paused predictor's tokens must expire within `lease_s`, so that a
/// standby takes over then: Zenoh's lease is set to it, unless the Zenoh config file set
/// its own (then that one is the operator's choice, and `lease_s` should match it).
pub fn failover_lease(config: &mut zenoh::Config, lease_s: f64) -> Result<(), ConfigError> {
    const KEY: &str = "transport/link/tx/lease";
    let current: Option<u64> = config.get_json(KEY).ok().and_then(|v| v.parse().ok());
    if current.is_none_or(|ms| ms == ZENOH_DEFAULT_LEASE_MS) {
        let ms = (lease_s * 1e3).round().max(100.0) as u64;
        config
            .insert_json5(KEY, &ms.to_string())
            .map_err(|e| ConfigError::Zenoh { key: KEY.to_owned(), reason: e.to_string() })?;
    }
    Ok(())
}

fn json_string(s: &str) -> String {
    serde_json::Value::String(s.to_owned()).to_string()
}
fn json_list(items: &[String]) -> String {
    serde_json::Value::from(items.to_vec()).to_string()
}

/// The node's own parameters (`[node]`; all optional).
#[derive(Debug, Clone, PartialEq)]
pub struct NodeParams {
    /// The paper's belief or the recursive goal filter (`predictor` key).
    pub method: BeliefMethod,
    /// When belief rounds happen (`belief_interval_s`: default every 1 s; the paper's
    /// robot: 5 s; 0: after every input).
    pub rounds: Rounds,
    /// A person last seen longer ago than this is not "visible": no new beliefs.
    pub visible_s: f64,
    /// At most this many robots are followed; more are refused and counted.
    pub max_robots: usize,
    /// Serving arrivals within this distance of the region (`serve_arrivals_m`; 0: off).
    pub serve_arrivals_m: Option<f64>,
    /// The stats line is logged this often.
    pub stats_interval_s: f64,
    /// At most this many input keys are numbered (`node::input_keys`); samples on further
    /// keys are taken with their keys spelt out, and counted (`input_samples_unnumbered`).
    pub max_input_keys: usize,
    /// At most this many steady input keys are declared at a time for Zenoh's route cache
    /// (`node::input_keys`; at most `max_input_keys`, 0: none).
    pub max_declared_keys: usize,
    pub tracker: TrackerSettings,
    /// What placement minimises (`[placement]`).
    pub objective: foresight_engine::PlacementObjective,
    /// Online learning of the interaction model (`[learning]`); `None`: off.
    pub learning: Option<NodeLearning>,
    /// Active/standby election among the site's predictors (`[failover]`); `None`: this
    /// predictor is the site's only one and publishes from the start, with its start
    /// time in milliseconds as epoch.
    pub failover: Option<LeadershipSettings>,
    /// People's last interactions are kept here across restarts (`people_state_file`,
    /// [`crate::people_state`]); `None`: a restart forgets them.
    pub people_state_file: Option<PathBuf>,
}

/// When the node runs a belief round (beliefs, then placements).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rounds {
    /// On a timer with this period, seconds: each person's belief at most this often.
    Every(f64),
    /// Right after every input (`belief_interval_s = 0`; what the latency benchmark measures).
    Immediate,
    /// Only when an adapter asks, with the round's time ([`crate::AdapterInput::Round`]):
    /// replay and simulations in virtual time.
    OnRequest,
}

impl Rounds {
    /// The shortest and longest timer periods accepted, seconds.
    pub const PERIOD_RANGE: std::ops::RangeInclusive<f64> = 0.001..=3600.0;

    /// `belief_interval_s` as rounds: 0 is immediate.
    pub fn from_interval_s(interval_s: f64) -> Self {
        if interval_s == 0.0 {
            Rounds::Immediate
        } else {
            Rounds::Every(interval_s)
        }
    }
}

impl NodeParams {
    /// What the engine decides with.
    pub fn engine(&self) -> foresight_engine::EngineSettings {
        foresight_engine::EngineSettings {
            method: self.method,
            visible_s: self.visible_s,
            max_robots: self.max_robots,
            serve_arrivals_m: self.serve_arrivals_m,
            objective: self.objective,
            tracker: self.tracker.clone(),
        }
    }
}

impl Default for NodeParams {
    fn default() -> Self {
        Self {
            method: BeliefMethod::Paper,
            rounds: Rounds::Every(1.0),
            visible_s: 2.0,
            max_robots: 64,
            serve_arrivals_m: Some(foresight_engine::EngineSettings::SERVE_ARRIVALS_M),
            stats_interval_s: 10.0,
            max_input_keys: crate::input_keys::MAX_NUMBERED_INPUT_KEYS,
            max_declared_keys: crate::input_keys::MAX_DECLARED_INPUT_KEYS,
            tracker: TrackerSettings::default(),
            objective: foresight_engine::PlacementObjective::site_default(),
            learning: None,
            failover: None,
            people_state_file: None,
        }
    }
}

/// A TCP endpoint on 127.0.0.1 whose port was free a moment ago (the OS picks it): for
/// the one-process demo and the loopback benchmarks.
pub fn free_loopback_endpoint() -> std::io::Result<String> {
    let port = std::net::TcpListener::bind("127.0.0.1:0")?.local_addr()?.port();
    Ok(format!("tcp/127.0.0.1:{port}"))
}

/// A validated `foresight.toml`.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    /// The file it was read from.
    pub path: PathBuf,
    pub site: String,
    /// The scenario directory, resolved against the config file's directory.
    pub scenario_dir: PathBuf,
    /// The interaction model file, resolved the same way.
    pub model_file: PathBuf,
    /// The keys `scenario.dir` and `model.file` were left at their documented defaults
    /// (`demo`, `interaction_model.csv`): where no such directory or file is beside the
    /// config, the built-in demo building and default model are used, so that a config
    /// file anywhere, even an empty one, runs.
    pub defaults_fall_back_to_builtin: (bool, bool),
    /// Smoothing α applied to the model's counts.
    pub alpha: f64,
    /// When the regions' distance fields are built (`scenario.fields`).
    pub fields: FieldBuild,
    /// `scenario.max_cells`, `scenario.max_objects` (defaults: [`FileLimits`]).
    pub limits: FileLimits,
    pub zenoh: ZenohSettings,
    pub node: NodeParams,
    /// The `[ros2]` table as written (off when absent), validated by `foresight-ros2`.
    pub ros2: Option<toml::Table>,
    /// The `[lcm]` table as written (off when absent), validated by `foresight-lcm`.
    pub lcm: Option<toml::Table>,
    /// `[learning]`, when enabled.
    pub learning: Option<LearningConfig>,
    /// `[record]`: where the node records its inputs and outputs (MCAP), if anywhere.
    pub record: Option<RecordConfig>,
    /// `[foxglove] listen`: where the live view listens (`HOST:PORT`), when it is on.
    pub foxglove: Option<String>,
    /// Eq. 6's exponents: the paper's, or the site fit's beside the learning state.
    pub likelihood: foresight_core::belief::LikelihoodParams,
}

/// `[record]`, validated.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordConfig {
    /// The (first) file, resolved against the config file's directory.
    pub file: PathBuf,
    /// Rotate after this many bytes on disk.
    pub rotate_bytes: Option<u64>,
}

impl Config {
    /// How to load the configured scenario: the configured model file and α.
    pub fn load_options(&self) -> LoadOptions {
        let defaults = LoadOptions::default();
        let settings = Settings { fields: self.fields, likelihood: self.likelihood, ..defaults.settings };
        let builtin_model = self.defaults_fall_back_to_builtin.1 && !self.model_file.exists();
        let model = (!builtin_model).then(|| self.model_file.clone());
        LoadOptions { model, alpha: self.alpha, settings, limits: self.limits, ..defaults }
    }

    /// The scenario directory to load: the configured one, or `demo` (the built-in
    /// building) when the key was left at its default and no such directory exists.
    pub fn scenario_source(&self) -> PathBuf {
        if self.defaults_fall_back_to_builtin.0 && !self.scenario_dir.exists() {
            PathBuf::from(foresight_files::scenario::BUILTIN_DEMO)
        } else {
            self.scenario_dir.clone()
        }
    }

    /// Loads the scenario directory (errors name the file and what is wrong).
    pub fn load_scenario(&self) -> Result<Scenario, LoadError> {
        Ok(load_scenario(&self.scenario_source(), &self.load_options())?.scenario)
    }

    /// The node's settings, given the loaded scenario.
    pub fn node_settings(&self, scenario: Arc<Scenario>) -> Result<NodeSettings, ConfigError> {
        let mut params = self.node.clone();
        params.learning = self.node_learning()?;
        let mut zenoh = self.zenoh.to_zenoh()?;
        if let Some(f) = &params.failover {
            failover_lease(&mut zenoh, f.lease_s)?;
        }
        Ok(NodeSettings { site: self.site.clone(), scenario, zenoh, params })
    }

    /// What the node learns with: `[learning]` and the configured model's counts (read
    /// from the model file; the built-in default when the file does not exist, as the
    /// scenario loader does). `None` when learning is off.
    pub fn node_learning(&self) -> Result<Option<NodeLearning>, ConfigError> {
        let Some(l) = &self.learning else { return Ok(None) };
        let configured = if self.model_file.exists() {
            let text = std::fs::read_to_string(&self.model_file)
                .map_err(|source| ConfigError::Read { path: self.model_file.clone(), source })?;
            foresight_files::csv_tables::parse_counts(&self.model_file, &text)?
        } else {
            foresight_files::csv_tables::parse_counts(
                Path::new("<built-in config/interaction_model.csv>"),
                foresight_files::scenario::DEFAULT_MODEL_CSV,
            )?
        };
        Ok(Some(NodeLearning {
            state_file: l.state_file.clone(),
            configured,
            alpha: self.alpha,
            settings: l.settings.clone(),
        }))
    }

    /// Reads and validates a config file.
    pub fn from_file(path: &Path) -> Result<Config, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read { path: path.into(), source })?;
        let mut config = Config::from_toml(&text, path)?;
        config.apply_site_fit()?;
        Ok(config)
    }

    /// With learning on and a site fit beside its state file (`foresight model fit
    /// --install`), the fit's `[likelihood]` replaces the paper's exponents and, with
    /// `predictor = "filter"`, its `[filter]` replaces the configured one: the site's own
    /// walks have said how its people walk.
    pub fn apply_site_fit(&mut self) -> Result<(), ConfigError> {
        let Some(l) = &self.learning else { return Ok(()) };
        let Some(fit) = crate::learning_state::load_fit(&crate::learning_state::fit_file(&l.state_file))? else {
            return Ok(());
        };
        self.likelihood = fit.likelihood;
        if let BeliefMethod::Filter(_) = self.node.method {
            self.node.method = BeliefMethod::Filter(fit.filter);
        }
        Ok(())
    }

    /// Validates config text as if read from `path` (relative paths resolve against its directory).
    pub fn from_toml(text: &str, path: &Path) -> Result<Config, ConfigError> {
        let raw: Raw =
            toml::from_str(text).map_err(|e| ConfigError::Parse { path: path.into(), source: Box::new(e) })?;
        let base = path.parent().unwrap_or(Path::new("."));
        let invalid = |key: &str, reason: String| ConfigError::Invalid { path: path.into(), key: key.into(), reason };
        if let Err(e) = Keys::new(&raw.site) {
            return Err(invalid("site", e.to_string()));
        }
        if raw.scenario.dir.is_empty() {
            return Err(invalid("scenario.dir", "must not be empty".into()));
        }
        let mut limits = FileLimits::default();
        if let Some(n) = raw.scenario.max_cells {
            if n == 0 {
                return Err(invalid("scenario.max_cells", "must be at least 1".into()));
            }
            limits.max_cells = n;
        }
        if let Some(n) = raw.scenario.max_objects {
            if n == 0 {
                return Err(invalid("scenario.max_objects", "must be at least 1".into()));
            }
            limits.max_objects = n;
        }
        if !(raw.model.alpha.is_finite() && raw.model.alpha >= 0.0) {
            return Err(invalid("model.alpha", format!("must be a finite number ≥ 0, not {}", raw.model.alpha)));
        }
        let n = &raw.node;
        let periods = Rounds::PERIOD_RANGE;
        if !(n.belief_interval_s == 0.0 || periods.contains(&n.belief_interval_s)) {
            return Err(invalid(
                "node.belief_interval_s",
                format!(
                    "must be 0 (a round after every input) or between {} and {} s, not {}",
                    periods.start(),
                    periods.end(),
                    n.belief_interval_s
                ),
            ));
        }
        for ((key, low, high), v) in
            DURATION_RANGES.into_iter().zip([n.person_ttl_s, n.visible_s, n.stats_interval_s, n.stamp_window_s])
        {
            let within = if low == 0.0 { v > 0.0 && v <= high } else { (low..=high).contains(&v) };
            if !within {
                let low = if low == 0.0 { "> 0".to_owned() } else { format!("≥ {low}") };
                return Err(invalid(key, format!("must be {low} and ≤ {high} s, not {v}")));
            }
        }
        if !(0.0..=100.0).contains(&n.serve_arrivals_m) {
            return Err(invalid(
                "node.serve_arrivals_m",
                format!("must be 0 (off) or a distance ≤ 100 m, not {}", n.serve_arrivals_m),
            ));
        }
        if !(1..=foresight_core::tracking::MAX_ID_BYTES).contains(&n.max_id_bytes) {
            return Err(invalid(
                "node.max_id_bytes",
                format!("must be between 1 and {}, not {}", foresight_core::tracking::MAX_ID_BYTES, n.max_id_bytes),
            ));
        }
        for (key, v) in [("node.max_people", n.max_people), ("node.max_robots", n.max_robots)] {
            if v == 0 {
                return Err(invalid(key, "must be at least 1".into()));
            }
        }
        if !(1..=MAX_INPUT_KEYS).contains(&n.max_input_keys) {
            return Err(invalid(
                "node.max_input_keys",
                format!("must be between 1 and {MAX_INPUT_KEYS}, not {}", n.max_input_keys),
            ));
        }
        if n.max_declared_keys > n.max_input_keys {
            return Err(invalid(
                "node.max_declared_keys",
                format!("must be at most max_input_keys ({}), not {}", n.max_input_keys, n.max_declared_keys),
            ));
        }
        let z = raw.zenoh;
        let zenoh = ZenohSettings {
            config_file: (!z.config.is_empty()).then(|| base.join(&z.config)),
            mode: z.mode,
            connect: z.connect.unwrap_or_default(),
            listen: z.listen.unwrap_or_default(),
            multicast_scouting: z.multicast_scouting,
            allow_insecure: z.allow_insecure,
        };
        let fp = raw.filter;
        if let Err(e) = fp.validate() {
            return Err(invalid(&format!("filter.{}", e.key), e.reason));
        }
        let fields = match raw.scenario.fields.as_str() {
            "upfront" => FieldBuild::Upfront,
            "on_first_use" => FieldBuild::OnFirstUse,
            other => {
                return Err(invalid(
                    "scenario.fields",
                    format!("must be \"upfront\" or \"on_first_use\", not \"{other}\""),
                ))
            }
        };
        let method = match raw.predictor.as_str() {
            "paper" => BeliefMethod::Paper,
            "filter" => BeliefMethod::Filter(fp),
            other => return Err(invalid("predictor", format!("must be \"paper\" or \"filter\", not \"{other}\""))),
        };
        let objective = raw.placement.objective().map_err(|(key, reason)| invalid(&key, reason))?;
        let node = NodeParams {
            method,
            objective,
            rounds: Rounds::from_interval_s(n.belief_interval_s),
            visible_s: n.visible_s,
            max_robots: n.max_robots,
            serve_arrivals_m: (n.serve_arrivals_m > 0.0).then_some(n.serve_arrivals_m),
            stats_interval_s: n.stats_interval_s,
            max_input_keys: n.max_input_keys,
            max_declared_keys: n.max_declared_keys,
            tracker: TrackerSettings {
                max_people: n.max_people,
                person_ttl_s: n.person_ttl_s,
                max_id_bytes: n.max_id_bytes,
                stamp_window_s: n.stamp_window_s,
                ..TrackerSettings::default()
            },
            learning: None,
            failover: None,
            people_state_file: (!n.people_state_file.is_empty()).then(|| base.join(&n.people_state_file)),
        };
        let mut node = node;
        let f = raw.failover;
        for (key, v) in [("failover.lease_s", f.lease_s), ("failover.settle_s", f.settle_s)] {
            if !(v.is_finite() && (0.0..=60.0).contains(&v)) {
                return Err(invalid(key, format!("must be between 0 and 60 s, not {v}")));
            }
        }
        if f.lease_s < 0.1 {
            return Err(invalid("failover.lease_s", format!("must be at least 0.1 s, not {}", f.lease_s)));
        }
        node.failover = f.enabled.then_some(LeadershipSettings { lease_s: f.lease_s, settle_s: f.settle_s });
        let learning = raw.learning.validate(&raw.site, base, &invalid)?;
        let record = match raw.record {
            None => None,
            Some(r) => {
                if r.file.is_empty() {
                    return Err(invalid("record.file", "must not be empty".into()));
                }
                if !(r.rotate_mb.is_finite() && r.rotate_mb >= 0.0) {
                    return Err(invalid(
                        "record.rotate_mb",
                        format!("must be a finite number ≥ 0, not {}", r.rotate_mb),
                    ));
                }
                let rotate_bytes = (r.rotate_mb > 0.0).then(|| (r.rotate_mb * 1e6).ceil() as u64);
                Some(RecordConfig { file: base.join(&r.file), rotate_bytes })
            }
        };
        let foxglove = match raw.foxglove {
            None => None,
            Some(f) if is_host_port(&f.listen) => Some(f.listen),
            Some(f) => {
                return Err(invalid(
                    "foxglove.listen",
                    format!("must be HOST:PORT (e.g. \"{DEFAULT_FOXGLOVE_LISTEN}\"), not \"{}\"", f.listen),
                ))
            }
        };
        Ok(Config {
            path: path.into(),
            site: raw.site,
            scenario_dir: base.join(&raw.scenario.dir),
            model_file: base.join(&raw.model.file),
            defaults_fall_back_to_builtin: (
                raw.scenario.dir == default_scenario_dir(),
                raw.model.file == default_model_file(),
            ),
            alpha: raw.model.alpha,
            fields,
            limits,
            zenoh,
            node,
            ros2: raw.ros2,
            lcm: raw.lcm,
            learning,
            record,
            foxglove,
            likelihood: Default::default(),
        })
    }
}

// ---- [learning] ----------------------------------------------------------------------

/// `[learning]`: online learning of the interaction model, per site.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct RawLearning {
    enabled: bool,
    /// The learned counts; default `learned/SITE.csv` beside the config file.
    state_file: String,
    /// Weight of the configured model's counts in the posterior.
    weight: f64,
    max_per_person_per_hour: u32,
    max_per_sensor_per_hour: u32,
    /// Predict with whichever of the configured model and the posterior has predicted the
    /// site's walks better (`false`: always the posterior).
    choose: bool,
    /// How far ahead, in nats, the posterior must be to be used.
    choice_margin_nats: f64,
}

impl Default for RawLearning {
    fn default() -> Self {
        let d = LearningSettings::default();
        Self {
            enabled: false,
            state_file: String::new(),
            weight: d.weight,
            max_per_person_per_hour: d.max_per_person_per_hour,
            max_per_sensor_per_hour: d.max_per_sensor_per_hour,
            choose: d.choose,
            choice_margin_nats: d.choice_margin_nats,
        }
    }
}

impl RawLearning {
    fn validate(
        self,
        site: &str,
        base: &Path,
        invalid: &dyn Fn(&'static str, String) -> ConfigError,
    ) -> Result<Option<LearningConfig>, ConfigError> {
        if !(self.weight.is_finite() && self.weight >= 0.0) {
            return Err(invalid("learning.weight", format!("must be a finite number ≥ 0, not {}", self.weight)));
        }
        if !(self.choice_margin_nats.is_finite() && self.choice_margin_nats >= 0.0) {
            return Err(invalid(
                "learning.choice_margin_nats",
                format!("must be a finite number ≥ 0, not {}", self.choice_margin_nats),
            ));
        }
        for (key, v) in [
            ("learning.max_per_person_per_hour", self.max_per_person_per_hour),
            ("learning.max_per_sensor_per_hour", self.max_per_sensor_per_hour),
        ] {
            if v == 0 {
                return Err(invalid(key, "must be at least 1".into()));
            }
        }
        if !self.enabled {
            return Ok(None);
        }
        let file = if self.state_file.is_empty() { format!("learned/{site}.csv") } else { self.state_file };
        Ok(Some(LearningConfig {
            state_file: base.join(file),
            settings: LearningSettings {
                weight: self.weight,
                max_per_person_per_hour: self.max_per_person_per_hour,
                max_per_sensor_per_hour: self.max_per_sensor_per_hour,
                choose: self.choose,
                choice_margin_nats: self.choice_margin_nats,
            },
        }))
    }
}

/// A validated, enabled `[learning]`.
#[derive(Debug, Clone, PartialEq)]
pub struct LearningConfig {
    /// Where the learned counts are kept, resolved against the config file's directory.
    pub state_file: PathBuf,
    pub settings: LearningSettings,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Config, ConfigError> {
        Config::from_toml(text, Path::new("/etc/foresight/foresight.toml"))
    }

    #[test]
    fn the_documented_file_parses() {
        let c = parse(
            r#"
site = "lab"
[scenario]
dir = "demo"
[model]
file = "interaction_model.csv"
alpha = 0.5
[zenoh]
config = ""
mode = "client"
connect = ["tcp/127.0.0.1:7447"]
listen = []
multicast_scouting = false
[node]
belief_interval_s = 5.0
person_ttl_s = 10
"#,
        )
        .unwrap();
        assert_eq!(c.site, "lab");
        assert_eq!(c.scenario_dir, Path::new("/etc/foresight/demo"));
        assert_eq!(c.model_file, Path::new("/etc/foresight/interaction_model.csv"));
        assert_eq!(c.alpha, 0.5);
        assert_eq!(c.zenoh.mode, Some(Mode::Client));
        assert_eq!(c.zenoh.connect, vec!["tcp/127.0.0.1:7447".to_string()]);
        assert_eq!(c.zenoh.config_file, None);
        assert_eq!(c.node.rounds, Rounds::Every(5.0));
        assert_eq!(c.node.tracker.person_ttl_s, 10.0);
    }

    #[test]
    fn the_shipped_config_parses() {
        let c = Config::from_toml(include_str!("../../../config/foresight.toml"), Path::new("config/foresight.toml"))
            .unwrap();
        assert_eq!(c.site, "demo");
        assert_eq!(c.scenario_dir, Path::new("config/demo"));
        assert_eq!(c.model_file, Path::new("config/interaction_model.csv"));
        assert_eq!(c.zenoh.mode, Some(Mode::Peer));
        assert_eq!(c.zenoh.multicast_scouting, Some(false));
        assert_eq!(c.node, NodeParams::default());
    }

    /// The commented values in `config/foresight.toml` are the code's defaults: every
    /// commented `key = value` line, uncommented, parses to exactly the default config.
    #[test]
    fn the_shipped_comments_state_the_code_defaults() {
        let shipped = include_str!("../../../config/foresight.toml");
        // Up to the first commented-out table (the optional transports' examples).
        let uncommented: String = shipped
            .lines()
            .take_while(|l| !l.starts_with("# ["))
            .map(|l| match l.strip_prefix("# ") {
                Some(rest) if rest.split_once(" = ").is_some_and(|(k, _)| !k.contains(' ')) => rest,
                _ => l,
            })
            .collect::<Vec<_>>()
            .join("\n");
        assert!(uncommented.contains("\nmax_witnesses = 4"), "every filter parameter is listed");
        assert!(uncommented.contains("\nmean_dwell_s = 120.0"), "every placement parameter is listed");
        let with = Config::from_toml(&format!("{uncommented}\npredictor_check = 0"), Path::new("x.toml"));
        assert!(with.is_err(), "unknown keys are still errors");
        let a = Config::from_toml(
            &uncommented.replace("predictor = \"paper\"", "predictor = \"filter\""),
            Path::new("x.toml"),
        )
        .unwrap();
        let b = Config::from_toml("predictor = \"filter\"", Path::new("x.toml")).unwrap();
        assert_eq!(a.node, b.node, "the documented filter values are the defaults");
        let BeliefMethod::Filter(p) = a.node.method else { panic!() };
        assert_eq!(p, FilterParams::default());
        // The [node] values shown are the defaults too.
        let shown = Config::from_toml(shipped, Path::new("x.toml")).unwrap();
        assert_eq!(shown.node, NodeParams::default());
    }

    #[test]
    fn a_config_anywhere_falls_back_to_the_builtin_building_and_model() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("foresight.toml");
        std::fs::write(&path, "").unwrap();
        let c = Config::from_file(&path).unwrap();
        assert_eq!(c.scenario_source(), Path::new("demo"));
        assert_eq!(c.load_options().model, None, "the built-in default model");
        let scenario = c.load_scenario().unwrap();
        assert!(scenario.regions.len() > 5, "the demo building");
        // A model named explicitly must exist: the error names it.
        std::fs::write(&path, "[model]\nfile = \"mine.csv\"").unwrap();
        let e = Config::from_file(&path).unwrap().load_scenario().unwrap_err().to_string();
        assert!(e.contains("mine.csv"), "{e}");
        // A scenario directory named explicitly must exist too.
        std::fs::write(&path, "[scenario]\ndir = \"lab\"").unwrap();
        let e = Config::from_file(&path).unwrap().load_scenario().unwrap_err().to_string();
        assert!(e.contains("lab"), "{e}");
    }

    #[test]
    fn failover_and_the_people_state_are_validated_and_resolved() {
        let c =
            parse("[failover]\nenabled = true\nlease_s = 2.5\n[node]\npeople_state_file = \"state/p.json\"").unwrap();
        assert_eq!(c.node.failover, Some(LeadershipSettings { lease_s: 2.5, settle_s: 0.5 }));
        assert_eq!(c.node.people_state_file.as_deref(), Some(Path::new("/etc/foresight/state/p.json")));
        assert_eq!(parse("[failover]\nlease_s = 2.5").unwrap().node.failover, None, "off unless enabled");
        check_error("[failover]\nlease_s = 0.01", "failover.lease_s");
        check_error("[failover]\nsettle_s = 1e300", "failover.settle_s");
        check_error("[failover]\nlease = 1", "lease");
        // Zenoh's lease follows `lease_s` unless a Zenoh config file set its own.
        let mut z = zenoh::Config::default();
        failover_lease(&mut z, 2.5).unwrap();
        assert_eq!(z.get_json("transport/link/tx/lease").unwrap(), "2500");
        z.insert_json5("transport/link/tx/lease", "3000").unwrap();
        failover_lease(&mut z, 1.0).unwrap();
        assert_eq!(z.get_json("transport/link/tx/lease").unwrap(), "3000", "the operator's own");
    }

    #[test]
    fn every_filter_parameter_is_settable_and_checked() {
        let c = parse("predictor = \"filter\"\n[filter]\ngate_margin_m = 0.25\nmax_witnesses = 2").unwrap();
        let BeliefMethod::Filter(p) = c.node.method else { panic!() };
        assert_eq!((p.gate_margin_m, p.max_witnesses), (0.25, 2));
        check_error("[filter]\nwitness_window_s = -1", "filter.witness_window_s");
        check_error("[filter]\nmax_witnesses = 1000", "filter.max_witnesses");
    }

    #[test]
    fn everything_has_a_default() {
        let c = parse("").unwrap();
        assert_eq!(c.site, "demo");
        assert_eq!(c.alpha, 1.0);
        assert_eq!(c.node, NodeParams::default());
        assert_eq!(c.zenoh, ZenohSettings::default());
    }

    /// One case: config text and a fragment the error message must contain.
    fn check_error(text: &str, expected: &str) {
        let e = parse(text).unwrap_err().to_string();
        assert!(e.contains(expected), "{e:?} does not contain {expected:?}");
        assert!(e.contains("/etc/foresight/foresight.toml"), "{e:?} does not name the file");
    }

    #[test]
    fn bad_configs_name_the_key() {
        check_error("sit = \"demo\"", "unknown field `sit`");
        check_error("[zenoh]\nmulticast = true", "unknown field `multicast`");
        check_error("[node]\nbelief_interval = 1", "unknown field `belief_interval`");
        check_error("[zenoh]\nmode = \"server\"", "unknown variant `server`");
        check_error("[model]\nalpha = -1.0", "model.alpha");
        check_error("[node]\nbelief_interval_s = -1", "node.belief_interval_s");
        check_error("[node]\nmax_people = 0", "node.max_people");
        check_error("site = \"a/b\"", "site");
        check_error("site = ", "line 1");
        check_error("predictor = \"kalman\"", "predictor");
        check_error("[filter]\nrationality = 1", "unknown field `rationality`");
        check_error("predictor = \"filter\"\n[filter]\noutlier_weight = 2.0", "filter.outlier_weight");
        check_error(
            "predictor = \"filter\"\n[filter]\ncurrent_distance_exponent = -1.0",
            "filter.current_distance_exponent",
        );
        check_error("[scenario]\nfields = \"lazy\"", "scenario.fields");
        check_error("[node]\nstats_interval_s = 1e300", "node.stats_interval_s");
        check_error("[node]\nstats_interval_s = 1e-6", "node.stats_interval_s");
        check_error("[node]\nperson_ttl_s = 1e300", "node.person_ttl_s");
        check_error("[node]\nvisible_s = nan", "node.visible_s");
        check_error("[node]\nstamp_window_s = 0", "node.stamp_window_s");
        check_error("[node]\nbelief_interval_s = 1e300", "node.belief_interval_s");
        check_error("[node]\nbelief_interval_s = 1e-9", "node.belief_interval_s");
        check_error("[node]\nmax_id_bytes = 0", "node.max_id_bytes");
        check_error("[node]\nmax_id_bytes = 100000", "node.max_id_bytes");
        check_error("[zenoh]\nallow_insecur = true", "unknown field `allow_insecur`");
        check_error("[node]\nmax_input_keys = 0", "node.max_input_keys");
        check_error("[node]\nmax_input_keys = 2000000", "node.max_input_keys");
        check_error("[node]\nmax_input_keys = 10\nmax_declared_keys = 11", "node.max_declared_keys");
        let c = parse("[node]\nmax_input_keys = 10\nmax_declared_keys = 0").unwrap();
        assert_eq!((c.node.max_input_keys, c.node.max_declared_keys), (10, 0));
        let c = parse("[node]\nmax_id_bytes = 64\nstamp_window_s = 2.5\n[zenoh]\nallow_insecure = true").unwrap();
        assert_eq!((c.node.tracker.max_id_bytes, c.node.tracker.stamp_window_s), (64, 2.5));
        assert!(c.zenoh.allow_insecure);
    }

    #[test]
    fn fields_are_built_upfront_unless_asked_on_first_use() {
        assert_eq!(parse("").unwrap().load_options().settings.fields, FieldBuild::Upfront);
        let c = parse("[scenario]\nfields = \"on_first_use\"").unwrap();
        assert_eq!(c.fields, FieldBuild::OnFirstUse);
        assert_eq!(c.load_options().settings.fields, FieldBuild::OnFirstUse);
        assert_eq!(c.load_options().alpha, 1.0);
    }

    #[test]
    fn the_predictor_is_selectable_per_site() {
        assert_eq!(parse("").unwrap().node.method, BeliefMethod::Paper);
        let c = parse("predictor = \"filter\"\n[filter]\nrationality_per_m = 3.0").unwrap();
        let BeliefMethod::Filter(p) = c.node.method else { panic!("{:?}", c.node.method) };
        assert_eq!(p.rationality_per_m, 3.0);
        assert_eq!(p.outlier_weight, FilterParams::default().outlier_weight);
    }

    #[test]
    fn recording_is_off_unless_configured_and_its_values_are_checked() {
        assert_eq!(parse("").unwrap().record, None);
        let c = parse("[record]\nfile = \"rec/node.mcap\"\nrotate_mb = 1.5").unwrap();
        let r = c.record.unwrap();
        assert_eq!(r.file, Path::new("/etc/foresight/rec/node.mcap"));
        assert_eq!(r.rotate_bytes, Some(1_500_000));
        assert_eq!(parse("[record]\nfile = \"a.mcap\"").unwrap().record.unwrap().rotate_bytes, None);
        let e = parse("[record]\nfile = \"a.mcap\"\nrotate_mb = -1").unwrap_err().to_string();
        assert!(e.contains("record.rotate_mb"), "{e}");
        let e = parse("[record]\nfile = \"\"").unwrap_err().to_string();
        assert!(e.contains("record.file"), "{e}");
    }

    #[test]
    fn the_live_view_is_off_unless_configured_and_its_address_is_checked() {
        assert_eq!(parse("").unwrap().foxglove, None);
        assert_eq!(parse("[foxglove]").unwrap().foxglove.as_deref(), Some(DEFAULT_FOXGLOVE_LISTEN));
        let c = parse("[foxglove]\nlisten = \"[::1]:9000\"").unwrap();
        assert_eq!(c.foxglove.as_deref(), Some("[::1]:9000"));
        for bad in ["8765", "localhost", "127.0.0.1:http", "127.0.0.1:70000", ":8765"] {
            let e = parse(&format!("[foxglove]\nlisten = \"{bad}\"")).unwrap_err().to_string();
            assert!(e.contains("foxglove.listen") && e.contains(bad), "{e}");
        }
        check_error("[foxglove]\nport = 1", "unknown field `port`");
        // The shipped file's commented `[foxglove]` table states the default.
        let shipped = include_str!("../../../config/foresight.toml");
        let table: String = shipped
            .lines()
            .skip_while(|l| *l != "# [foxglove]")
            .take_while(|l| l.starts_with("# "))
            .map(|l| l.trim_start_matches("# ").split(" #").next().unwrap_or_default().to_owned() + "\n")
            .collect();
        assert!(table.starts_with("[foxglove]\nlisten = "), "{table:?}");
        assert_eq!(parse(&table).unwrap().foxglove, parse("[foxglove]").unwrap().foxglove);
    }

    #[test]
    fn command_line_endpoints_override_the_file() {
        let mut z = ZenohSettings { connect: vec!["tcp/127.0.0.1:1".into()], ..Default::default() };
        z.override_endpoints(vec![], vec!["tcp/127.0.0.1:2".into()]);
        assert_eq!(z.connect, vec!["tcp/127.0.0.1:1".to_string()]);
        assert_eq!(z.listen, vec!["tcp/127.0.0.1:2".to_string()]);
        z.override_endpoints(vec!["tcp/127.0.0.1:3".into()], vec![]);
        assert_eq!(z.connect, vec!["tcp/127.0.0.1:3".to_string()]);
    }

    #[test]
    fn zenoh_config_gets_mode_endpoints_and_scouting() {
        let z = ZenohSettings::loopback(Mode::Router, vec!["tcp/127.0.0.1:0".into()], vec![]);
        let c = z.to_zenoh().unwrap();
        assert_eq!(c.get_json("mode").unwrap(), "\"router\"");
        assert_eq!(c.get_json("scouting/multicast/enabled").unwrap(), "false");
        assert!(c.get_json("listen/endpoints").unwrap().contains("tcp/127.0.0.1:0"));
        let bad = ZenohSettings { connect: vec!["not an endpoint".into()], ..Default::default() };
        assert!(matches!(bad.to_zenoh(), Err(ConfigError::Zenoh { .. })));
    }

    /// A site fit beside the learning state replaces the paper's exponents and the
    /// configured filter; a bad value in it is an error naming the file and the key.
    #[test]
    fn a_site_fit_beside_the_learning_state_is_used() {
        let d = tempfile::tempdir().unwrap();
        let config = d.path().join("foresight.toml");
        std::fs::write(&config, "site = \"w\"\npredictor = \"filter\"\n[learning]\nenabled = true\n").unwrap();
        let c = Config::from_file(&config).unwrap();
        assert_eq!(c.likelihood, foresight_core::belief::LikelihoodParams::default(), "no fit yet");
        std::fs::create_dir_all(d.path().join("learned")).unwrap();
        let fit = d.path().join("learned/w.fit.toml");
        let text = "[fit]\nwalks = 3\n[likelihood]\npath_length_exponent = 1.5\nheading_exponent = 0.5\n\
                    prior_exponent = 0.9\ncentre_heading_exponent = 3.0\n[filter]\nforgetting_rate_per_s = 0.5\n";
        std::fs::write(&fit, text).unwrap();
        let c = Config::from_file(&config).unwrap();
        assert_eq!(c.load_options().settings.likelihood.centre_heading_exponent, 3.0);
        assert_eq!(c.likelihood.path_length_exponent, 1.5);
        let BeliefMethod::Filter(p) = c.node.method else { panic!("{:?}", c.node.method) };
        assert_eq!(p, FilterParams { forgetting_rate_per_s: 0.5, ..FilterParams::default() });
        std::fs::write(&fit, text.replace("heading_exponent = 0.5", "heading_exponent = -1")).unwrap();
        let e = Config::from_file(&config).unwrap_err().to_string();
        assert!(e.contains("w.fit.toml") && e.contains("likelihood.heading_exponent"), "{e}");
    }

    #[test]
    fn learning_section_is_validated_and_its_state_file_resolved() {
        let off = parse("").unwrap();
        assert_eq!(off.learning, None);
        let on = parse("site = \"ward3\"\n[learning]\nenabled = true\nweight = 0.5\n").unwrap();
        let l = on.learning.unwrap();
        assert_eq!(l.state_file, Path::new("/etc/foresight/learned/ward3.csv"));
        assert_eq!(l.settings.weight, 0.5);
        assert_eq!(l.settings.max_per_person_per_hour, LearningSettings::default().max_per_person_per_hour);
        assert!(l.settings.choose && l.settings.choice_margin_nats == 1.0, "the prior choice is on, 1 nat");
        let always = parse("[learning]\nenabled = true\nchoose = false\nchoice_margin_nats = 2.5\n").unwrap();
        let s = always.learning.unwrap().settings;
        assert_eq!((s.choose, s.choice_margin_nats), (false, 2.5));
        let file = parse("[learning]\nenabled = true\nstate_file = \"state/x.csv\"\n").unwrap();
        assert_eq!(file.learning.unwrap().state_file, Path::new("/etc/foresight/state/x.csv"));
        for (text, key) in [
            ("[learning]\nweight = -1.0\n", "learning.weight"),
            ("[learning]\nmax_per_person_per_hour = 0\n", "learning.max_per_person_per_hour"),
            ("[learning]\nmax_per_sensor_per_hour = 0\n", "learning.max_per_sensor_per_hour"),
            ("[learning]\nchoice_margin_nats = -1.0\n", "learning.choice_margin_nats"),
            ("[learning]\nchoice_margin_nats = inf\n", "learning.choice_margin_nats"),
        ] {
            let e = parse(text).unwrap_err().to_string();
            assert!(e.contains(key), "{e}");
        }
        assert!(parse("[learning]\nenable = true\n").unwrap_err().to_string().contains("enable"));
    }
}
