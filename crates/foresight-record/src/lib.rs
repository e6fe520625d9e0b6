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

use foresight_core::building::{Portal, PortalKind, PortalStop};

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
    /// The site's map: its only level, or a whole building's first level.
    pub scenario: ScenarioFiles,
    /// A whole building's other levels and its portals (a site of `[scenario] levels =
    /// "all"`); `None`: the site is one level.
    pub building: Option<BuildingRecord>,
}

/// What a recording of a whole building holds beside its first level (the header's
/// `scenario`): the other levels' files (their `model_csv` empty: a building has one
/// model, the first level's), and the layout (attachment `building/layout.json`: every
/// level's name, elevation and image file name, and the portals with their costs as the
/// predictor had them, so that replay builds the same building).
#[derive(Debug, Clone, PartialEq)]
pub struct BuildingRecord {
    pub levels: Vec<ScenarioFiles>,
    pub layout: BuildingLayout,
}

/// The levels' names and elevations and the portals of a building, as JSON in a recording.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BuildingLayout {
    pub levels: Vec<LevelLayout>,
    pub portals: Vec<PortalLayout>,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LevelLayout {
    pub name: String,
    pub elevation: f64,
}

/// A portal as recorded: its costs in metres of walking (the core's, exactly).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PortalLayout {
    pub name: String,
    /// `lift` or `stairs`.
    pub kind: String,
    pub board_cost_m: f64,
    pub per_level_cost_m: f64,
    /// (level index, x, y) of each stop.
    pub stops: Vec<(usize, f64, f64)>,
}

impl BuildingLayout {
    /// The layout of levels named and raised as `levels` says, joined by `portals`.
    pub fn new(levels: impl IntoIterator<Item = (String, f64)>, portals: &[Portal]) -> BuildingLayout {
        let levels = levels.into_iter().map(|(name, elevation)| LevelLayout { name, elevation }).collect();
        let portals = portals
            .iter()
            .map(|p| PortalLayout {
                name: p.name.clone(),
                kind: match p.kind {
                    PortalKind::Lift => "lift".into(),
                    PortalKind::Stairs => "stairs".into(),
                },
                board_cost_m: p.board_cost_m,
                per_level_cost_m: p.per_level_cost_m,
                stops: p.stops.iter().map(|s| (s.level, s.position.x, s.position.y)).collect(),
            })
            .collect();
        BuildingLayout { levels, portals }
    }

    /// The portals as the core has them; `None` for a kind this foresight does not know.
    pub fn portals(&self) -> Option<Vec<Portal>> {
        self.portals
            .iter()
            .map(|p| {
                let kind = match p.kind.as_str() {
                    "lift" => PortalKind::Lift,
                    "stairs" => PortalKind::Stairs,
                    _ => return None,
                };
                let stops = p
                    .stops
                    .iter()
                    .map(|&(level, x, y)| PortalStop { level, position: nalgebra::Point2::new(x, y) })
                    .collect();
                Some(Portal {
                    name: p.name.clone(),
                    kind,
                    stops,
                    board_cost_m: p.board_cost_m,
                    per_level_cost_m: p.per_level_cost_m,
                })
            })
            .collect()
    }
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
    /// A whole building's layout ([`super::BuildingLayout`]), and the prefix of its other
    /// levels' files (`levels/I/map.yaml`, `levels/I/objects.yaml`, `levels/I/IMAGE`,
    /// I from 1, the image's name in metadata `level_I_image_name`).
    pub const BUILDING_LAYOUT: &str = "building/layout.json";
    pub const LEVELS_PREFIX: &str = "levels/";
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
