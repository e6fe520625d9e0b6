//! `config/foresight.toml` (docs/interfaces.md, "Configuration"): parsed with serde, then
//! validated into [`Config`], which cannot hold a bad value. Unknown keys are errors that
//! name the key; paths are relative to the config file.

pub use super::learning_state::NodeLearning;
use super::predictor::NodeSettings;
use foresight_adapter::settings::{LcmConfig, LcmConfigError, RmfConfig, RmfConfigError, Ros2Config, Ros2ConfigError};
use foresight_core::building::Building;
use foresight_core::filter::{BeliefMethod, FilterParams};
use foresight_core::scenario::{FieldBuild, Settings};
use foresight_core::tracking::TrackerSettings;
use foresight_engine::{LeadershipSettings, LearningSettings};
use foresight_files::building::{load_building, load_partition, PortalCosts};
use foresight_files::map::FileLimits;
use foresight_files::{load_scenario, LoadError, LoadOptions};
use foresight_wire::keys::Keys;
use foresight_wire::SiteLevels;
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
    /// `[ros2]` (the error names the key: `[ros2] KEY: ...`). Its message is the whole
    /// story, so it is no `source` (a chain printed would say it twice).
    #[error("{}: {error}", path.display())]
    Ros2 { path: PathBuf, error: Ros2ConfigError },
    /// `[lcm]` (`[lcm] KEY: ...`).
    #[error("{}: {error}", path.display())]
    Lcm { path: PathBuf, error: LcmConfigError },
    /// `[rmf]` (`[rmf] KEY: ...`; a bad waypoints file, its name and line too).
    #[error("{}: {error}", path.display())]
    Rmf { path: PathBuf, error: RmfConfigError },
    #[error("zenoh configuration `{key}`: {reason}")]
    Zenoh { key: String, reason: String },
    #[error("interaction model: {0}")]
    Model(#[from] LoadError),
    /// The site's map (`[scenario]`): its files, named by the error.
    #[error("{0}")]
    Site(LoadError),
    #[error("{0}")]
    Fit(#[from] crate::learning_state::StateError),
}

mod learning;
mod node_params;
mod raw;
mod sections;
#[cfg(test)]
mod tests;
mod zenoh_settings;

pub use learning::LearningConfig;
use learning::*;
pub use node_params::{NodeParams, Rounds};
use raw::*;
pub use raw::{is_host_port, DEFAULT_FOXGLOVE_LISTEN};
use sections::{predictor, TransportSections};
pub use zenoh_settings::{failover_lease, free_loopback_endpoint, Mode, ZenohSettings};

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
    /// `[scenario] level`: the building level a plain map is, by name (a key chunk); the
    /// site's level when the scenario names none of its own ([`Config::site_level`]).
    pub scenario_level: Option<String>,
    /// `[scenario] levels = "all"`: the site is every level of the scenario's building,
    /// joined by its lifts and stairs ([`Config::load_site`]).
    pub whole_building: bool,
    /// `[scenario] levels = ["L2", "L3"]`: the site is the scenario's building, of which this
    /// predictor serves the levels named (their cameras, people and robots); the others
    /// are served by other predictors, with which it exchanges tables at start-up and its
    /// people every round (docs/interfaces.md, "A building over several predictors").
    pub owned_levels: Option<Vec<String>>,
    /// The keys `scenario.dir` and `model.file` were left at their documented defaults
    /// (`demo`, `interaction_model.csv`): where no such directory or file is beside the
    /// config, the built-in demo building and default model are used, so that a config
    /// file anywhere, even an empty one, runs.
    pub defaults_fall_back_to_builtin: (bool, bool),
    /// Smoothing α applied to the model's counts.
    pub alpha: f64,
    /// When the regions' distance fields are built (`scenario.fields`).
    pub fields: FieldBuild,
    /// `scenario.compact_fields`: whether the fields of a large floor (paths over ~2,000
    /// cells) are held in a byte per free cell (the default) or in 16 bits, about twice
    /// the memory for beliefs about a fifth faster (BENCHMARKS.md); the same values either
    /// way. Applied by [`Self::load_site`] ([`foresight_core::field::set_byte_storage`]).
    pub compact_fields: bool,
    /// `scenario.max_cells`, `scenario.max_objects` (defaults: [`FileLimits`]).
    pub limits: FileLimits,
    pub zenoh: ZenohSettings,
    pub node: NodeParams,
    /// `[ros2]`, the ROS 2 adapter's settings (`foresight-ros2`); `None`: off.
    pub ros2: Option<Ros2Config>,
    /// `[lcm]`, the LCM adapter's settings (`foresight-lcm`); `None`: off.
    pub lcm: Option<LcmConfig>,
    /// `[rmf]`, the Open-RMF adapter's settings (`foresight-ros2`), its waypoints file
    /// (relative to the config file's directory) loaded; `None`: off.
    pub rmf: Option<RmfConfig>,
    /// `[learning]`, when enabled.
    pub learning: Option<LearningConfig>,
    /// `[record]`: where the node records its inputs and outputs (MCAP), if anywhere.
    pub record: Option<RecordConfig>,
    /// `[foxglove] listen`: where the live view listens (`HOST:PORT`), when it is on.
    pub foxglove: Option<String>,
    /// `[foxglove] level`: the level the view shows of a whole building (`None`: its first).
    pub foxglove_level: Option<String>,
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

/// Whether [`Config::read`] checks the transports' sections or leaves them unread.
#[derive(Debug, Clone, Copy)]
enum Transports {
    Check,
    Skip,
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

    /// Loads the scenario directory (errors name the file and what is wrong); the level
    /// it is, when it is a building level, is in [`foresight_files::Loaded::level`].
    pub fn load_scenario(&self) -> Result<foresight_files::Loaded, LoadError> {
        load_scenario(&self.scenario_source(), &self.load_options())
    }

    /// The site's level, given the level the loaded scenario is (`scenario_level`: a
    /// building level's name, `DIR@LEVEL`, or the one a recording names): that level, else
    /// `[scenario] level`, else unnamed. A `[scenario] level` that names another level than
    /// the scenario's own is an error naming the key, and so is an `[rmf] level` (the RMF
    /// level whose robots are placed) other than a named site level: its robots would be
    /// placed on another level's map. The node and `foresight replay` both take their level
    /// from here.
    pub fn site_level(&self, scenario_level: Option<&str>) -> Result<SiteLevels, ConfigError> {
        let invalid =
            |key: &str, reason: String| ConfigError::Invalid { path: self.path.clone(), key: key.into(), reason };
        let level = match (scenario_level, self.scenario_level.as_deref()) {
            (Some(own), Some(key)) if own != key => {
                return Err(invalid(
                    "scenario.level",
                    format!("`{key}`, but the scenario is level `{own}` of its building"),
                ))
            }
            (own, key) => SiteLevels::of(own.or(key)),
        };
        let rmf_level = self.rmf.as_ref().and_then(|r| r.policy.level.as_deref());
        if let (Some(rmf), Some(site)) = (rmf_level, level.name()) {
            if rmf != site {
                return Err(invalid("rmf.level", format!("`{rmf}`, but the site's map is level `{site}`")));
            }
        }
        Ok(level)
    }

    /// The site's map, as the node serves it: the scenario's one level (a plain map, or
    /// one level of a building, named by [`Self::site_level`]), or, with `[scenario] levels
    /// = "all"`, every level of the scenario's building joined by its portals (an error
    /// naming `scenario.levels` when the scenario is not a building), or with a list of
    /// levels the partition of the building that owns them ([`Building::partition`]). Its fields are built
    /// in the storage [`Self::compact_fields`] says (a process-wide choice).
    pub fn load_site(&self) -> Result<Building, ConfigError> {
        foresight_core::field::set_byte_storage(self.compact_fields);
        if !self.whole_building {
            let loaded = self.load_scenario().map_err(ConfigError::Site)?;
            let levels = self.site_level(loaded.level.as_deref())?;
            return Ok(Building::single_named(Arc::new(loaded.scenario), levels.name().unwrap_or("")));
        }
        let source = self.scenario_source();
        let file = foresight_files::building::building_file(&source).ok_or_else(|| ConfigError::Invalid {
            path: self.path.clone(),
            key: "scenario.levels".into(),
            reason: format!(
                "`all` needs a building (a directory holding one *.building.yaml or a building.yaml, or the file), not `{}`",
                source.display()
            ),
        })?;
        let loaded = match &self.owned_levels {
            None => load_building(&file, &self.load_options(), PortalCosts::default()),
            Some(owned) => load_partition(&file, &self.load_options(), PortalCosts::default(), owned),
        }
        .map_err(ConfigError::Site)?;
        Ok(loaded.building)
    }

    /// The node's settings on the site's map ([`Self::load_site`]). With several levels,
    /// an `[rmf] level` must be one of them (its robots are placed on that level's map),
    /// and so must every level of `[scenario.sender_levels]` (on one level, another name is
    /// a floor another predictor serves).
    pub fn node_settings(&self, building: Arc<Building>) -> Result<NodeSettings, ConfigError> {
        let levels = SiteLevels::of_building(&building);
        if levels.count() > 1 {
            if let Some((sender, level)) = self.node.sender_levels.iter().find(|(_, l)| !levels.names().contains(l)) {
                return Err(ConfigError::Invalid {
                    path: self.path.clone(),
                    key: format!("scenario.sender_levels.{sender}"),
                    reason: format!("`{level}`, but the site's levels are {levels}"),
                });
            }
        }
        if let Some(rmf) = self.rmf.as_ref().and_then(|r| r.policy.level.as_deref()) {
            if levels.count() > 1 && !levels.names().iter().any(|n| n == rmf) {
                return Err(ConfigError::Invalid {
                    path: self.path.clone(),
                    key: "rmf.level".into(),
                    reason: format!("`{rmf}`, but the site's levels are {levels}"),
                });
            }
        }
        let mut params = self.node.clone();
        params.learning = self.node_learning()?;
        let mut zenoh = self.zenoh.to_zenoh()?;
        if let Some(f) = &params.failover {
            failover_lease(&mut zenoh, f.lease_s)?;
        }
        Ok(NodeSettings { site: self.site.clone(), building, zenoh, params })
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
            foresight_files::scenario::default_model_counts().clone()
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

    /// Validates config text as if read from `path` (relative paths resolve against its
    /// directory): each section validates itself (`sections.rs`; the transports' sections,
    /// `[ros2]`, `[lcm]` and `[rmf]`, in `foresight_adapter::settings`), every error naming
    /// its key.
    pub fn from_toml(text: &str, path: &Path) -> Result<Config, ConfigError> {
        Config::read(text, path, Transports::Check)
    }

    /// [`Config::from_toml`] for a program that starts no adapter (`replay`, `render
    /// --from`, `eval --from`, `model fit`): every section checked but the transports'
    /// (`[ros2]`, `[lcm]`, `[rmf]`), which are left unread and `None` here. A recording's
    /// configuration is read this way: the files its transports name (the RMF waypoints)
    /// are not beside the recording, and a later change of those sections' keys does not
    /// stop an older recording from replaying.
    pub fn from_toml_without_transports(text: &str, path: &Path) -> Result<Config, ConfigError> {
        Config::read(text, path, Transports::Skip)
    }

    /// [`Config::from_toml`], with the transports' sections checked or left unread.
    fn read(text: &str, path: &Path, transports: Transports) -> Result<Config, ConfigError> {
        let raw: Raw =
            toml::from_str(text).map_err(|e| ConfigError::Parse { path: path.into(), source: Box::new(e) })?;
        let base = path.parent().unwrap_or(Path::new("."));
        let TransportSections { ros2, lcm, rmf } = match transports {
            Transports::Check => TransportSections::check(text, path, base)?,
            Transports::Skip => TransportSections::default(),
        };
        let invalid = |key: &str, reason: String| ConfigError::Invalid { path: path.into(), key: key.into(), reason };
        if let Err(e) = Keys::new(&raw.site) {
            return Err(invalid("site", e.to_string()));
        }
        let sections::ScenarioSection {
            limits,
            fields,
            level: scenario_level,
            whole_building,
            owned_levels,
            sender_levels,
        } = raw.scenario.validate(&invalid)?;
        if !(raw.model.alpha.is_finite() && raw.model.alpha >= 0.0) {
            return Err(invalid("model.alpha", format!("must be a finite number ≥ 0, not {}", raw.model.alpha)));
        }
        let method = predictor(&raw.predictor, raw.filter, &invalid)?;
        let objective = raw.placement.objective().map_err(|(key, reason)| invalid(&key, reason))?;
        let mut node = raw.node.validate(method, objective, base, &invalid)?;
        node.lift_robots = raw.placement.lift_robots().map_err(|(key, reason)| invalid(&key, reason))?;
        node.prior_given_object = match raw.prior.as_str() {
            "region" => false,
            "object" => true,
            other => return Err(invalid("prior", format!("must be \"region\" or \"object\", not \"{other}\""))),
        };
        // A ROS 2 robot's `wait_pose` names no level: it cannot be sent to another one.
        if let Some(r) = ros2.iter().flat_map(|r| &r.robots).find(|r| node.lift_robots.admits(&r.id)) {
            let why = format!(
                "ROS 2 robot `{}` cannot ride: its wait_pose names no level (frame `map`); list the robots that may ride by id",
                r.id
            );
            return Err(invalid("placement.lift_robots", why));
        }
        node.sender_levels = sender_levels;
        node.failover = raw.failover.validate(&invalid)?;
        let learning = raw.learning.validate(&raw.site, base, &invalid)?;
        let record = raw.record.map(|r| r.validate(base, &invalid)).transpose()?;
        let (foxglove, foxglove_level) = match raw.foxglove.map(|f| f.validate(&invalid)).transpose()? {
            Some((listen, level)) => (Some(listen), level),
            None => (None, None),
        };
        let zenoh = raw.zenoh.settings(base);
        Ok(Config {
            path: path.into(),
            site: raw.site,
            scenario_dir: base.join(&raw.scenario.dir),
            model_file: base.join(&raw.model.file),
            scenario_level,
            whole_building,
            owned_levels,
            defaults_fall_back_to_builtin: (
                raw.scenario.dir == default_scenario_dir(),
                raw.model.file == default_model_file(),
            ),
            alpha: raw.model.alpha,
            fields,
            compact_fields: raw.scenario.compact_fields,
            limits,
            zenoh,
            node,
            ros2,
            lcm,
            rmf,
            learning,
            record,
            foxglove,
            foxglove_level,
            likelihood: Default::default(),
        })
    }
}
