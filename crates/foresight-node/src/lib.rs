//! The service: a thin async shell around the pure core and [`foresight_core::tracking`].
//!
//! - `config`: `foresight.toml` → validated [`Config`]; Zenoh config building.
//! - [`codec`]: protobuf payloads and encodings; decode + validate.
//! - `intake`: the input subscription's callback (sort by key, check the encoding,
//!   queue) and the loop's decoding of what it queued.
//! - `input_keys`: input keys declared in the node's session, for Zenoh's route cache.
//! - `predictor`: the node: subscriptions, queryable, liveliness, and the event loop
//!   (a closed enum of events), started with [`Predictor::start`] and run until the
//!   `shutdown` future resolves.
//! - [`security`]: mutual TLS and access control by Zenoh's mechanisms; the
//!   secure-by-default check (development certificates are made by `foresight certs`).
//!
//! The adapter contract (`Adapter`, `InputTap`, `AdapterInput`) is `foresight-adapter`'s;
//! the key expressions of a site are [`Keys`] (`foresight-wire`).
//!
//! Invariant: nothing here computes a belief or a placement; that is `foresight-core`.
mod atomic_file;
pub mod codec;
mod config;
mod input_keys;
mod intake;
mod leader;
pub mod learning_state;
mod people_state;
mod placement_config;
mod predictor;
pub mod security;
mod stats;

pub use config::{
    failover_lease, free_loopback_endpoint, Config, ConfigError, LearningConfig, Mode, NodeParams, Rounds,
    ZenohSettings, DEFAULT_FOXGLOVE_LISTEN,
};
pub use foresight_wire::keys::Keys;
pub use predictor::{run, NodeError, NodeSettings, Predictor};
pub use stats::{NodeStats, StatsHandle, TopicStats};

/// Seconds since the Unix epoch, from the system clock: the node's processing time.
pub use foresight_adapter::wall_clock as now;
