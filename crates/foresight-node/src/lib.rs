//! The service: a thin async shell around the pure core and [`foresight_core::tracking`].
//!
//! - [`config`]: `foresight.toml` → validated [`Config`]; Zenoh config building.
//! - [`keys`]: the key expressions of a site.
//! - [`codec`]: protobuf payloads and encodings; decode + validate.
//! - `intake`: the input subscription's callback (sort by key, check the encoding,
//!   queue) and the loop's decoding of what it queued.
//! - [`input_keys`]: input keys declared in the node's session, for Zenoh's route cache.
//! - [`predictor`]: the node: subscriptions, queryable, liveliness, and the event loop
//!   (a closed enum of events), started with [`Predictor::start`] and run until the
//!   `shutdown` future resolves.
//! - [`security`]: mutual TLS and access control by Zenoh's mechanisms; the
//!   secure-by-default check; development certificates.
//!
//! Invariant: nothing here computes a belief or a placement; that is `foresight-core`.
pub mod adapter;
mod atomic_file;
pub mod codec;
pub mod config;
pub mod input_keys;
mod intake;
mod leader;
pub mod learning_state;
pub mod people_state;
mod placement_config;
pub mod predictor;
pub mod security;
pub mod stats;

pub use adapter::{Adapter, AdapterInput, AdapterInputs, Counters, InputMessage, InputTap, PublishedRound, ReportSink};
pub use config::{Config, ConfigError, Mode, NodeParams, Rounds, ZenohSettings};
pub use foresight_wire::keys::{self, Keys};
pub use predictor::{run, NodeError, NodeSettings, Predictor};
pub use stats::{NodeStats, StatsHandle, TopicStats};

/// Seconds since the Unix epoch, from the system clock: the node's processing time.
pub use foresight_adapter::wall_clock as now;
