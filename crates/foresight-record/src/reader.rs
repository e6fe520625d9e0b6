//! Reading recordings: [`Recording::open`] reads a whole file, checking every CRC (chunks,
//! attachments, data and summary sections), that every channel is protobuf with its schema, and that the
//! header replay needs is there. Every error names the file and what is wrong.

use super::{
    names, BuildingLayout, BuildingRecord, RecordingHeader, ScenarioFiles, MESSAGE_ENCODING, ROBOT_PRESENCE_SCHEMA,
    ROUND_SCHEMA,
};
use crate::proto::{RobotPresence, Round};
use foresight_wire::{proto, Schema};
use mcap::read::parse_record;
use mcap::records::{MessageHeader, Record};
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
use prost::Message as _;
use std::borrow::Cow;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

/// Why a recording cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    #[error("{}: {error}", path.display())]
    Io { path: PathBuf, error: std::io::Error },
    #[error("{}: not a readable MCAP file: {error}", path.display())]
    Mcap { path: PathBuf, error: mcap::McapError },
    #[error("{}: {what}", path.display())]
    Invalid { path: PathBuf, what: String },
}

pub use foresight_wire::InputKind;

/// One event of a recording, in file order (the order the node's loop took them).
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// An input sample: its key, what it carries, its payload, when the node took it (s).
    Input { key: String, kind: InputKind, payload: Vec<u8>, received: f64 },
    /// A robot appeared or went.
    RobotAlive { robot_id: String, alive: bool, at: f64 },
    /// A robot's adapter declared its lease: present while its states come at most
    /// `lease_s` apart (a `lease_s` that is not a positive, finite time: that presence
    /// ended; `foresight_engine::Robots::set_lease`).
    RobotLease { robot_id: String, lease_s: f64, at: f64 },
    /// A belief round at this time (exactly as the engine got it).
    Round { now: f64, epoch: u64 },
    /// A belief the round before it put out (its protobuf bytes).
    Belief { key: String, payload: Vec<u8> },
    /// A placement the round before it put out.
    Placement { key: String, payload: Vec<u8> },
}

impl Event {
    /// When the node took it (inputs, robots' presence, rounds); `None` for the outputs,
    /// which belong to the round before them.
    pub fn time(&self) -> Option<f64> {
        match self {
            Event::Input { received, .. } => Some(*received),
            Event::RobotAlive { at, .. } | Event::RobotLease { at, .. } => Some(*at),
            Event::Round { now, .. } => Some(*now),
            Event::Belief { .. } | Event::Placement { .. } => None,
        }
    }
}

/// A recording read into memory.
#[derive(Debug, Clone)]
pub struct Recording {
    pub path: PathBuf,
    pub header: RecordingHeader,
    pub events: Vec<Event>,
    /// Whether the file has belief or placement channels (a recording stripped of its
    /// outputs has none).
    pub has_outputs: bool,
    /// Events the recorder dropped (its closing metadata); `None` when the file has none.
    pub dropped: Option<u64>,
    /// Messages on channels that are none of the above (read, not used).
    pub ignored: u64,
}

impl Recording {
    /// Reads and checks `path` (module docs).
    pub fn open(path: &Path) -> Result<Recording, ReadError> {
        let bytes = std::fs::read(path).map_err(|error| ReadError::Io { path: path.to_owned(), error })?;
        Recording::from_bytes(path, &bytes)
    }

    /// Reads and checks a recording held in memory, as if read from `path`.
    pub fn from_bytes(path: &Path, bytes: &[u8]) -> Result<Recording, ReadError> {
        let mcap_err = |error| ReadError::Mcap { path: path.to_owned(), error };
        let mut scan = Scan::default();
        let mut records = records(bytes);
        while let Some(record) = records.next() {
            if let Err(e) = scan.record(path, record.map_err(mcap_err)?) {
                // A damaged file's records need not make sense before its CRCs are checked
                // (a chunk's is checked once it is read through, the data section's at its
                // end): when one fails further on, the damage is what is wrong.
                if let Some(Err(damage)) = records.find(Result::is_err) {
                    return Err(mcap_err(damage));
                }
                return Err(e);
            }
        }
        if !scan.saw_footer {
            return Err(invalid(path, "truncated: the file ends before its footer".into()));
        }
        let header = read_header(path, &scan.metadata, &mut scan.attachments)?;
        let dropped =
            scan.metadata.get(names::END_METADATA).and_then(|m| m.get("dropped")).and_then(|d| d.parse().ok());
        let Scan { events, has_outputs, ignored, .. } = scan;
        Ok(Recording { path: path.to_owned(), header, events, has_outputs, dropped, ignored })
    }
}

/// A [`ReadError::Invalid`] for `path`.
fn invalid(path: &Path, what: String) -> ReadError {
    ReadError::Invalid { path: path.to_owned(), what }
}

/// What one pass over the records of a file collects: the events in file order and what
/// the header is put together from afterwards (metadata, attachments). The schemas and
/// channels are kept because every later message is checked against them.
#[derive(Default)]
struct Scan {
    schemas: HashMap<u16, String>,
    /// Channel id → (topic, what it carries).
    channels: HashMap<u16, (String, Carries)>,
    metadata: HashMap<String, BTreeMap<String, String>>,
    attachments: HashMap<String, Vec<u8>>,
    events: Vec<Event>,
    has_outputs: bool,
    ignored: u64,
    saw_footer: bool,
}

impl Scan {
    /// Takes in the next record of the file; the first bad schema, channel or message ends
    /// the read with its error.
    fn record(&mut self, path: &Path, record: Record<'static>) -> Result<(), ReadError> {
        let invalid = |what: String| invalid(path, what);
        match record {
            Record::Schema { header, data } => {
                if header.encoding != "protobuf" {
                    return Err(invalid(format!(
                        "schema {} (`{}`) is `{}`, not protobuf",
                        header.id, header.name, header.encoding
                    )));
                }
                if data.is_empty() {
                    return Err(invalid(format!("schema {} (`{}`) has no descriptor set", header.id, header.name)));
                }
                self.schemas.insert(header.id, header.name);
            }
            Record::Channel(c) => {
                let Some(schema) = self.schemas.get(&c.schema_id) else {
                    return Err(invalid(format!("channel `{}` has no schema (id {})", c.topic, c.schema_id)));
                };
                if c.message_encoding != MESSAGE_ENCODING {
                    return Err(invalid(format!(
                        "channel `{}` has message encoding `{}`, not `{MESSAGE_ENCODING}`",
                        c.topic, c.message_encoding
                    )));
                }
                let carries = Carries::of_schema(schema);
                self.has_outputs |= matches!(carries, Carries::Belief | Carries::Placement);
                self.channels.insert(c.id, (c.topic, carries));
            }
            Record::Message { header, data } => {
                let Some((topic, carries)) = self.channels.get(&header.channel_id) else {
                    return Err(invalid(format!(
                        "message {} is on channel {}, which was never defined",
                        header.sequence, header.channel_id
                    )));
                };
                match decode_message(path, &header, data, topic, *carries)? {
                    Some(event) => self.events.push(event),
                    None => self.ignored += 1,
                }
            }
            Record::Attachment { header, data, .. } => {
                self.attachments.insert(header.name, data.into_owned());
            }
            Record::Metadata(m) => {
                self.metadata.insert(m.name, m.metadata);
            }
            Record::Footer(_) => self.saw_footer = true,
            _ => {}
        }
        Ok(())
    }
}

/// The event a message on `topic` stands for, decoded by what its channel carries; `None`
/// for a channel that carries nothing replay uses.
fn decode_message(
    path: &Path,
    header: &MessageHeader,
    data: Cow<'_, [u8]>,
    topic: &str,
    carries: Carries,
) -> Result<Option<Event>, ReadError> {
    let bad = |what: &str, e: prost::DecodeError| {
        invalid(path, format!("message {} on `{topic}`: not a {what}: {e}", header.sequence))
    };
    let event = match carries {
        Carries::Input(kind) => Event::Input {
            key: topic.to_owned(),
            kind,
            payload: data.into_owned(),
            received: header.log_time as f64 / 1e9,
        },
        Carries::Round => {
            let m = Round::decode(&data[..]).map_err(|e| bad(ROUND_SCHEMA, e))?;
            Event::Round { now: m.now_s, epoch: m.epoch }
        }
        Carries::RobotPresence => {
            let m = RobotPresence::decode(&data[..]).map_err(|e| bad(ROBOT_PRESENCE_SCHEMA, e))?;
            let at = header.log_time as f64 / 1e9;
            if let Some(lease_s) = m.lease_s {
                Event::RobotLease { robot_id: m.robot_id, lease_s, at }
            } else {
                Event::RobotAlive { robot_id: m.robot_id, alive: m.alive, at }
            }
        }
        Carries::Belief => Event::Belief { key: topic.to_owned(), payload: data.into_owned() },
        Carries::Placement => Event::Placement { key: topic.to_owned(), payload: data.into_owned() },
        Carries::Other => return Ok(None),
    };
    Ok(Some(event))
}

/// The recording's header from its foresight metadata and the scenario attachments replay
/// needs (taken out of `attachments`); checked in this order, so the first missing piece is
/// the one reported.
fn read_header(
    path: &Path,
    metadata: &HashMap<String, BTreeMap<String, String>>,
    attachments: &mut HashMap<String, Vec<u8>>,
) -> Result<RecordingHeader, ReadError> {
    let invalid = |what: String| invalid(path, what);
    let Some(meta) = metadata.get(names::METADATA) else {
        return Err(invalid(format!("no `{}` metadata: not a foresight recording", names::METADATA)));
    };
    let field = |key: &str| {
        meta.get(key).cloned().ok_or_else(|| invalid(format!("metadata `{}` has no `{key}`", names::METADATA)))
    };
    let format = field("format")?;
    if format != names::FORMAT {
        return Err(invalid(format!("recording format `{format}`, this foresight reads `{}`", names::FORMAT)));
    }
    let image_name = field("image_name")?;
    let mut take = |name: &str| {
        attachments.remove(name).ok_or_else(|| invalid(format!("no attachment `{name}` (replay needs it)")))
    };
    let text = |name: &str, bytes: Vec<u8>| {
        String::from_utf8(bytes).map_err(|_| invalid(format!("attachment `{name}` is not UTF-8 text")))
    };
    let scenario = ScenarioFiles {
        map_yaml: text(names::MAP_YAML, take(names::MAP_YAML)?)?,
        image: take(&format!("{}{image_name}", names::IMAGE_PREFIX))?,
        image_name,
        objects_yaml: text(names::OBJECTS_YAML, take(names::OBJECTS_YAML)?)?,
        model_csv: text(names::MODEL_CSV, take(names::MODEL_CSV)?)?,
        // Optional: a recording of a site whose map names no level has none.
        level: meta.get("level").cloned(),
    };
    let building = match take(names::BUILDING_LAYOUT).ok() {
        None => None,
        Some(bytes) => {
            let layout: BuildingLayout = serde_json::from_slice(&bytes)
                .map_err(|e| invalid(format!("attachment `{}`: {e}", names::BUILDING_LAYOUT)))?;
            let mut levels = Vec::new();
            for (i, level) in layout.levels.iter().enumerate().skip(1) {
                let dir = format!("{}{i}/", names::LEVELS_PREFIX);
                let image_name = field(&format!("level_{i}_image_name"))?;
                let (map, objects) = (format!("{dir}map.yaml"), format!("{dir}objects.yaml"));
                levels.push(ScenarioFiles {
                    map_yaml: text(&map, take(&map)?)?,
                    image: take(&format!("{dir}{image_name}"))?,
                    image_name,
                    objects_yaml: text(&objects, take(&objects)?)?,
                    model_csv: String::new(),
                    level: Some(level.name.clone()),
                });
            }
            Some(BuildingRecord { levels, layout })
        }
    };
    Ok(RecordingHeader {
        site: field("site")?,
        source: field("source")?,
        config_toml: field("config_toml")?,
        scenario,
        building,
    })
}

/// What a channel carries, from its schema's name.
#[derive(Debug, Clone, Copy)]
enum Carries {
    Input(InputKind),
    Round,
    RobotPresence,
    Belief,
    Placement,
    Other,
}

impl Carries {
    fn of_schema(name: &str) -> Carries {
        if let Some(kind) = InputKind::of_schema(name) {
            return Carries::Input(kind);
        }
        match name {
            ROUND_SCHEMA => Carries::Round,
            ROBOT_PRESENCE_SCHEMA => Carries::RobotPresence,
            n if n == proto::GoalBelief::NAME => Carries::Belief,
            n if n == proto::Placement::NAME => Carries::Placement,
            _ => Carries::Other,
        }
    }
}

/// Every record of an MCAP file in order, chunks unpacked, with every CRC checked: the
/// chunks', the attachments', the data section's and the summary section's.
fn records(bytes: &[u8]) -> impl Iterator<Item = Result<Record<'static>, mcap::McapError>> + '_ {
    let options = LinearReaderOptions::default()
        .with_record_length_limit(bytes.len())
        .with_validate_chunk_crcs(true)
        .with_validate_data_section_crc(true)
        .with_validate_summary_section_crc(true);
    let mut reader = LinearReader::new_with_options(options);
    let mut rest = bytes;
    std::iter::from_fn(move || {
        while let Some(event) = reader.next_event() {
            match event {
                Ok(LinearReadEvent::ReadRequest(need)) => {
                    let n = need.min(rest.len());
                    reader.insert(n).copy_from_slice(&rest[..n]);
                    reader.notify_read(n);
                    rest = &rest[n..];
                }
                Ok(LinearReadEvent::Record { data, opcode }) => {
                    return Some(parse_record(opcode, data).map(Record::into_owned));
                }
                Err(e) => return Some(Err(e)),
            }
        }
        None
    })
}
