//! `[zenoh]`: the session's settings and the Zenoh configuration built from them.

use super::*;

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
pub(crate) const ZENOH_DEFAULT_LEASE_MS: u64 = 10_000;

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

pub(crate) fn json_string(s: &str) -> String {
    serde_json::Value::String(s.to_owned()).to_string()
}
pub(crate) fn json_list(items: &[String]) -> String {
    serde_json::Value::from(items.to_vec()).to_string()
}

/// A TCP endpoint on 127.0.0.1 whose port was free a moment ago (the OS picks it): for
/// the one-process demo and the loopback benchmarks.
pub fn free_loopback_endpoint() -> std::io::Result<String> {
    let port = std::net::TcpListener::bind("127.0.0.1:0")?.local_addr()?.port();
    Ok(format!("tcp/127.0.0.1:{port}"))
}
