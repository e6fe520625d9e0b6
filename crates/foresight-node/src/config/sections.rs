//! Each section of `foresight.toml` validates itself into the settings it holds, every
//! error naming its key (`invalid(key, reason)`): what [`Config::from_toml`] assembles.

use super::*;

/// Makes the error of a key.
pub(super) type Invalid<'a> = &'a dyn Fn(&str, String) -> ConfigError;

impl RawScenario {
    /// `[scenario]`: the file limits, when the distance fields are built, the level a
    /// plain map is (`level`: one key chunk, as the site's ids are), and whether the site
    /// is every level of its building (`levels = "all"`).
    pub(super) fn validate(&self, invalid: Invalid<'_>) -> Result<ScenarioSection, ConfigError> {
        if self.dir.is_empty() {
            return Err(invalid("scenario.dir", "must not be empty".into()));
        }
        let (whole_building, owned_levels) = match (&self.levels, &self.level) {
            (None, _) => (false, None),
            (Some(_), Some(_)) => {
                return Err(invalid(
                    "scenario.levels",
                    "`levels` serves several levels of a building; `level` names the one level a site serves: give one of them".into(),
                ))
            }
            (Some(RawLevels::Word(w)), None) if w == "all" => (true, None),
            (Some(RawLevels::Word(other)), None) => {
                return Err(invalid(
                    "scenario.levels",
                    format!(
                        "must be \"all\" (every level of the building) or a list of level names (this predictor's), not \"{other}\"; one level is `level` or DIR@LEVEL"
                    ),
                ))
            }
            (Some(RawLevels::Names(names)), None) => (true, Some(owned_levels(names, invalid)?)),
        };
        match self.level.as_deref() {
            Some("") => return Err(invalid("scenario.level", "must not be empty".into())),
            Some(l) if !foresight_core::tracking::is_key_chunk(l) => {
                return Err(invalid(
                    "scenario.level",
                    format!("`{l}` is not one key chunk (no `/`, `*`, `$`, `?`, `#`)"),
                ))
            }
            _ => {}
        }
        let mut limits = FileLimits::default();
        if let Some(n) = self.max_cells {
            if n == 0 {
                return Err(invalid("scenario.max_cells", "must be at least 1".into()));
            }
            limits.max_cells = n;
        }
        if let Some(n) = self.max_objects {
            if n == 0 {
                return Err(invalid("scenario.max_objects", "must be at least 1".into()));
            }
            limits.max_objects = n;
        }
        let fields = match self.fields.as_str() {
            "upfront" => FieldBuild::Upfront,
            "on_first_use" => FieldBuild::OnFirstUse,
            other => {
                return Err(invalid(
                    "scenario.fields",
                    format!("must be \"upfront\" or \"on_first_use\", not \"{other}\""),
                ))
            }
        };
        for (sender, level) in &self.sender_levels {
            if ![sender, level].into_iter().all(|s| foresight_core::tracking::is_key_chunk(s)) {
                return Err(invalid(
                    &format!("scenario.sender_levels.{sender}"),
                    "a sensor's or robot's id and a level's name, each one key chunk, not empty".into(),
                ));
            }
        }
        Ok(ScenarioSection {
            limits,
            fields,
            level: self.level.clone(),
            whole_building,
            owned_levels,
            sender_levels: self.sender_levels.clone(),
        })
    }
}

/// `[scenario] levels = [...]`: at least one name, each one key chunk, none twice.
fn owned_levels(names: &[String], invalid: Invalid<'_>) -> Result<Vec<String>, ConfigError> {
    if names.is_empty() {
        return Err(invalid("scenario.levels", "a list of this predictor's levels must name at least one".into()));
    }
    for (i, name) in names.iter().enumerate() {
        if !foresight_core::tracking::is_key_chunk(name) {
            return Err(invalid(
                &format!("scenario.levels[{i}]"),
                format!("`{name}` is not a level name (one key chunk)"),
            ));
        }
        if names[..i].contains(name) {
            return Err(invalid(&format!("scenario.levels[{i}]"), format!("`{name}` is listed twice")));
        }
    }
    Ok(names.to_vec())
}

/// `[scenario]`, validated (what [`Config`] keeps of it).
pub(super) struct ScenarioSection {
    pub(super) limits: FileLimits,
    pub(super) fields: FieldBuild,
    pub(super) level: Option<String>,
    pub(super) whole_building: bool,
    pub(super) owned_levels: Option<Vec<String>>,
    pub(super) sender_levels: std::collections::BTreeMap<String, String>,
}

/// `predictor` (with `[filter]`, validated by [`FilterParams::validate`]).
pub(super) fn predictor(name: &str, filter: FilterParams, invalid: Invalid<'_>) -> Result<BeliefMethod, ConfigError> {
    if let Err(e) = filter.validate() {
        return Err(invalid(&format!("filter.{}", e.key), e.reason));
    }
    match name {
        "paper" => Ok(BeliefMethod::Paper),
        "filter" => Ok(BeliefMethod::Filter(filter)),
        other => Err(invalid("predictor", format!("must be \"paper\" or \"filter\", not \"{other}\""))),
    }
}

impl RawNode {
    /// `[node]`, with the predictor and objective already validated: the node's parameters
    /// (learning and failover are set by their own sections).
    pub(super) fn validate(
        &self,
        method: BeliefMethod,
        objective: foresight_engine::PlacementObjective,
        base: &Path,
        invalid: Invalid<'_>,
    ) -> Result<NodeParams, ConfigError> {
        self.check_ranges(invalid)?;
        Ok(NodeParams {
            method,
            objective,
            rounds: Rounds::from_interval_s(self.belief_interval_s),
            visible_s: self.visible_s,
            max_robots: self.max_robots,
            serve_arrivals_m: (self.serve_arrivals_m > 0.0).then_some(self.serve_arrivals_m),
            handover: (self.handover_window_s > 0.0).then_some(foresight_engine::Handover {
                radius_m: self.handover_radius_m,
                window_s: self.handover_window_s,
            }),
            stats_interval_s: self.stats_interval_s,
            max_input_keys: self.max_input_keys,
            max_declared_keys: self.max_declared_keys,
            tracker: TrackerSettings {
                max_people: self.max_people,
                person_ttl_s: self.person_ttl_s,
                max_id_bytes: self.max_id_bytes,
                stamp_window_s: self.stamp_window_s,
                ..TrackerSettings::default()
            },
            learning: None,
            failover: None,
            people_state_file: (!self.people_state_file.is_empty()).then(|| base.join(&self.people_state_file)),
            // `[scenario.sender_levels]`, `[placement] lift_robots` and `prior`, set by `Config::read`.
            sender_levels: Default::default(),
            lift_robots: Default::default(),
            prior_given_object: false,
        })
    }

    fn check_ranges(&self, invalid: Invalid<'_>) -> Result<(), ConfigError> {
        let periods = Rounds::PERIOD_RANGE;
        if !(self.belief_interval_s == 0.0 || periods.contains(&self.belief_interval_s)) {
            return Err(invalid(
                "node.belief_interval_s",
                format!(
                    "must be 0 (a round after every input) or between {} and {} s, not {}",
                    periods.start(),
                    periods.end(),
                    self.belief_interval_s
                ),
            ));
        }
        let durations = [self.person_ttl_s, self.visible_s, self.stats_interval_s, self.stamp_window_s];
        for ((key, low, high), v) in DURATION_RANGES.into_iter().zip(durations) {
            let within = if low == 0.0 { v > 0.0 && v <= high } else { (low..=high).contains(&v) };
            if !within {
                let low = if low == 0.0 { "> 0".to_owned() } else { format!("≥ {low}") };
                return Err(invalid(key, format!("must be {low} and ≤ {high} s, not {v}")));
            }
        }
        if !(0.0..=100.0).contains(&self.serve_arrivals_m) {
            return Err(invalid(
                "node.serve_arrivals_m",
                format!("must be 0 (off) or a distance ≤ 100 m, not {}", self.serve_arrivals_m),
            ));
        }
        if !(0.0..=3600.0).contains(&self.handover_window_s) {
            return Err(invalid(
                "node.handover_window_s",
                format!("must be 0 (off) or a time ≤ 3600 s, not {}", self.handover_window_s),
            ));
        }
        if !(self.handover_radius_m > 0.0 && self.handover_radius_m <= 20.0) {
            return Err(invalid(
                "node.handover_radius_m",
                format!("must be > 0 and ≤ 20 m, not {}", self.handover_radius_m),
            ));
        }
        let max_id = foresight_core::tracking::MAX_ID_BYTES;
        if !(1..=max_id).contains(&self.max_id_bytes) {
            return Err(invalid(
                "node.max_id_bytes",
                format!("must be between 1 and {max_id}, not {}", self.max_id_bytes),
            ));
        }
        for (key, v) in [("node.max_people", self.max_people), ("node.max_robots", self.max_robots)] {
            if v == 0 {
                return Err(invalid(key, "must be at least 1".into()));
            }
        }
        if !(1..=MAX_INPUT_KEYS).contains(&self.max_input_keys) {
            return Err(invalid(
                "node.max_input_keys",
                format!("must be between 1 and {MAX_INPUT_KEYS}, not {}", self.max_input_keys),
            ));
        }
        if self.max_declared_keys > self.max_input_keys {
            return Err(invalid(
                "node.max_declared_keys",
                format!("must be at most max_input_keys ({}), not {}", self.max_input_keys, self.max_declared_keys),
            ));
        }
        Ok(())
    }
}

impl RawFailover {
    /// `[failover]`: the election's settings, when enabled.
    pub(super) fn validate(self, invalid: Invalid<'_>) -> Result<Option<LeadershipSettings>, ConfigError> {
        for (key, v) in [("failover.lease_s", self.lease_s), ("failover.settle_s", self.settle_s)] {
            if !(v.is_finite() && (0.0..=60.0).contains(&v)) {
                return Err(invalid(key, format!("must be between 0 and 60 s, not {v}")));
            }
        }
        if self.lease_s < 0.1 {
            return Err(invalid("failover.lease_s", format!("must be at least 0.1 s, not {}", self.lease_s)));
        }
        Ok(self.enabled.then_some(LeadershipSettings { lease_s: self.lease_s, settle_s: self.settle_s }))
    }
}

impl RawRecord {
    /// `[record]`: the file (relative to the config's directory) and when to rotate.
    pub(super) fn validate(self, base: &Path, invalid: Invalid<'_>) -> Result<RecordConfig, ConfigError> {
        if self.file.is_empty() {
            return Err(invalid("record.file", "must not be empty".into()));
        }
        if !(self.rotate_mb.is_finite() && self.rotate_mb >= 0.0) {
            return Err(invalid("record.rotate_mb", format!("must be a finite number ≥ 0, not {}", self.rotate_mb)));
        }
        let rotate_bytes = (self.rotate_mb > 0.0).then(|| (self.rotate_mb * 1e6).ceil() as u64);
        Ok(RecordConfig { file: base.join(&self.file), rotate_bytes })
    }
}

impl RawFoxglove {
    /// `[foxglove]`: where the live view listens, and the level it shows of a whole
    /// building (`level`, by name; checked against the building when the view starts).
    pub(super) fn validate(self, invalid: Invalid<'_>) -> Result<(String, Option<String>), ConfigError> {
        if self.level.as_deref().is_some_and(|l| !foresight_core::tracking::is_key_chunk(l)) {
            return Err(invalid("foxglove.level", "must be a level's name (one key chunk, not empty)".into()));
        }
        if is_host_port(&self.listen) {
            Ok((self.listen, self.level))
        } else {
            Err(invalid(
                "foxglove.listen",
                format!("must be HOST:PORT (e.g. \"{DEFAULT_FOXGLOVE_LISTEN}\"), not \"{}\"", self.listen),
            ))
        }
    }
}

impl RawZenoh {
    /// `[zenoh]`: the session's settings (checked when the Zenoh config is built).
    pub(super) fn settings(self, base: &Path) -> ZenohSettings {
        ZenohSettings {
            config_file: (!self.config.is_empty()).then(|| base.join(&self.config)),
            mode: self.mode,
            connect: self.connect.unwrap_or_default(),
            listen: self.listen.unwrap_or_default(),
            multicast_scouting: self.multicast_scouting,
            allow_insecure: self.allow_insecure,
        }
    }
}

/// The shapes of the transports' tables (`foresight_adapter::settings`); the file's other
/// sections are `Raw`'s.
#[derive(Debug, Deserialize)]
struct TransportShapes {
    ros2: Option<foresight_adapter::settings::RawRos2>,
    lcm: Option<foresight_adapter::settings::RawLcm>,
    rmf: Option<foresight_adapter::settings::RawRmf>,
}

/// The transports' sections of a file: `[ros2]`, `[lcm]` and `[rmf]`, checked; `None`:
/// the section is absent (off), or was not read ([`super::Transports::Skip`]).
#[derive(Debug, Default)]
pub(super) struct TransportSections {
    pub(super) ros2: Option<Ros2Config>,
    pub(super) lcm: Option<LcmConfig>,
    pub(super) rmf: Option<RmfConfig>,
}

impl TransportSections {
    /// Checks the tables by `foresight_adapter::settings` (the RMF waypoints file read
    /// relative to `base`, the config file's directory) and their Zenoh endpoints by
    /// Zenoh's own parser, so that a bad value stops the service before its scenario
    /// loads; each error names the file, the section and the key.
    pub(super) fn check(text: &str, path: &Path, base: &Path) -> Result<TransportSections, ConfigError> {
        // Read from the file's text, not from the tables `Raw` holds: serde's errors then
        // carry the file's line and the key, as every other section's do.
        let shapes: TransportShapes =
            toml::from_str(text).map_err(|e| ConfigError::Parse { path: path.into(), source: Box::new(e) })?;
        let ros2 = shapes.ros2.map(Ros2Config::from_raw).transpose();
        let ros2 = ros2.map_err(|error| ConfigError::Ros2 { path: path.into(), error })?;
        let lcm = shapes.lcm.map(LcmConfig::from_raw).transpose();
        let lcm = lcm.map_err(|error| ConfigError::Lcm { path: path.into(), error })?;
        let rmf = shapes.rmf.map(|r| RmfConfig::from_raw(r, base)).transpose();
        let rmf = rmf.map_err(|error| ConfigError::Rmf { path: path.into(), error })?;
        let endpoints = [("ros2", ros2.as_ref().map(|r| &r.connect)), ("rmf", rmf.as_ref().map(|r| &r.connect))];
        for (section, connect) in endpoints {
            for (i, endpoint) in connect.into_iter().flatten().enumerate() {
                if let Err(e) = endpoint.parse::<zenoh::config::EndPoint>() {
                    return Err(ConfigError::Invalid {
                        path: path.into(),
                        key: format!("{section}.connect[{i}]"),
                        reason: format!("`{endpoint}` is not a Zenoh endpoint: {e}"),
                    });
                }
            }
        }
        Ok(TransportSections { ros2, lcm, rmf })
    }
}
