//! MCAP recordings of the node and their deterministic replay, with no network in sight.
//!
//! A recording holds, in the order the node's loop took them, every input sample (on its
//! Zenoh key, with the message's protobuf schema), every robot appearing or leaving, every
//! belief round's time (`foresight/SITE/rounds`), and each round's beliefs and
//! placements right after it. Every channel is `protobuf` with its schema embedded (one
//! descriptor set: the wire contract and [`proto`]'s own messages); chunks are zstd
//! compressed and carry CRCs, as does the summary. What replay needs beside the inputs
//! (the building's files, the interaction model, the node's configuration) travels in the
//! file as attachments and metadata ([`RecordingHeader`]).
//!
//! - `writer`: [`McapSink`], the file writer, and [`Recorder`], which runs one on a
//!   thread of its own behind a bounded queue (a full queue drops and counts), rotating
//!   files by size and finishing a chunk at least every second.
//! - `reader`: [`Recording::open`], every record checked (CRCs, schemas, encodings).
//! - [`replay`](mod@replay): the recorded inputs through an [`foresight_engine::Engine`], rounds at the
//!   recorded times, outputs compared with the recorded ones.
//! - `walks`: the people's walks in a recording (detections between two interactions),
//!   what `foresight eval --from` scores and `foresight model fit --from` fits on.
//!
//! Invariant: replaying a recording with the settings it carries gives byte-identical
//! belief and placement messages, whether or not the recording holds its outputs.

mod reader;
pub mod replay;
mod walks;
mod writer;

pub use reader::{Event, InputKind, ReadError, Recording};
pub use replay::{replay, Pacing, ReplayRound, ReplayStats};
pub use walks::{reconstruct, Skipped, Walk, WalkError, Walks};
pub use writer::{McapSink, RecordError, Recorder, RecorderHandle, RecorderOptions, RecorderSummary};

pub mod proto {
    //! The recording's own messages (`foresight.record.v1`): events of the node that are
    //! no message on Zenoh.
    include!(concat!(env!("OUT_DIR"), "/foresight.record.v1.rs"));
}

/// The serialized `FileDescriptorSet` every channel of a recording embeds as its schema:
/// the wire contract (`foresight.v1`) and [`proto`] (`foresight.record.v1`).
pub const FILE_DESCRIPTOR_SET: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/recording.fds"));

/// Full protobuf names of the recording's own messages.
pub(crate) const ROUND_SCHEMA: &str = "foresight.record.v1.Round";
pub(crate) const ROBOT_PRESENCE_SCHEMA: &str = "foresight.record.v1.RobotPresence";

/// The message encoding of every channel.
pub(crate) const MESSAGE_ENCODING: &str = "protobuf";

/// What replay needs beside the inputs: where, with which building, model and settings.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordingHeader {
    pub site: String,
    /// What made the recording (`foresight run`, `foresight demo`, `foresight replay`).
    pub source: String,
    /// The node's configuration, as `foresight.toml` text: its scenario and model are
    /// [`Self::scenario`], whatever paths it names.
    pub config_toml: String,
    pub scenario: ScenarioFiles,
}

/// The building's files and the interaction model that was used, verbatim.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioFiles {
    pub map_yaml: String,
    /// The map image's file name (as `map.yaml` names it).
    pub image_name: String,
    pub image: Vec<u8>,
    pub objects_yaml: String,
    /// The interaction model the node used (the configured file, the scenario's own or the
    /// built-in one).
    pub model_csv: String,
    /// The site's building level, by name (metadata `level`); `None`: the site's map named
    /// no level, as in a recording whose metadata has no `level`.
    pub level: Option<String>,
}

/// Names of the header's metadata record and attachments.
pub mod names {
    pub const METADATA: &str = "foresight.recording";
    pub const END_METADATA: &str = "foresight.recording.end";
    pub const MAP_YAML: &str = "scenario/map.yaml";
    pub const OBJECTS_YAML: &str = "scenario/objects.yaml";
    pub const IMAGE_PREFIX: &str = "scenario/";
    pub const MODEL_CSV: &str = "model/interaction_model.csv";
    /// The version of the layout described here, in [`METADATA`] under `format`.
    pub const FORMAT: &str = "1";
}

/// Seconds since the Unix epoch → MCAP nanoseconds (0 before the epoch).
pub fn nanos(t: f64) -> u64 {
    if t.is_finite() && t > 0.0 {
        (t * 1e9).round() as u64
    } else {
        0
    }
}
