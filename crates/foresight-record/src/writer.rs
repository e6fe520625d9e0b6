//! Writing recordings: [`McapSink`] writes one MCAP file in the caller's thread;
//! [`Recorder`] runs sinks on a thread of its own behind a bounded queue, rotating files
//! by size, and is what the node's loop talks to (through a [`RecorderHandle`], which
//! never blocks: a full queue drops the event and counts it).

use super::{names, nanos, RecordingHeader, FILE_DESCRIPTOR_SET, MESSAGE_ENCODING};
use super::{ROBOT_PRESENCE_SCHEMA, ROUND_SCHEMA};
use crate::proto::{RobotPresence, Round};
use foresight_wire::keys::Keys;
use foresight_wire::{proto, stamp_to_proto, Schema};
use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, Compression, WriteOptions};
use prost::Message as _;
use std::borrow::Cow;
use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError, SyncSender, TrySendError};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};
use tracing::{error, info, warn};

/// Why a recording could not be written. Every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("{}: {error}", path.display())]
    Io { path: PathBuf, error: std::io::Error },
    #[error("{}: writing MCAP: {error}", path.display())]
    Mcap { path: PathBuf, error: mcap::McapError },
    #[error("{}: the recorder's thread stopped unexpectedly", path.display())]
    Thread { path: PathBuf },
    #[error("{}: {error}", path.display())]
    Site { path: PathBuf, error: foresight_wire::keys::BadSite },
}

/// How a [`Recorder`] writes.
#[derive(Debug, Clone)]
pub struct RecorderOptions {
    /// The first file; later ones (after rotation) are `STEM-0001.mcap`, `STEM-0002.mcap`...
    pub path: PathBuf,
    /// Start a new file once one is this large (bytes on disk); `None`: never.
    pub rotate_bytes: Option<u64>,
    /// Uncompressed bytes per chunk (a crash loses at most the chunk being filled).
    pub chunk_bytes: u64,
    /// A chunk is finished and written at least this often, however small.
    pub flush_every: Duration,
    /// Events the queue to the writing thread holds; more are dropped and counted.
    pub queue: usize,
}

impl RecorderOptions {
    pub fn new(path: impl Into<PathBuf>) -> Self {
        Self {
            path: path.into(),
            rotate_bytes: None,
            chunk_bytes: 256 * 1024,
            flush_every: Duration::from_secs(1),
            queue: 65_536,
        }
    }
}

/// One MCAP file being written (module docs).
pub struct McapSink {
    path: PathBuf,
    writer: mcap::Writer<File>,
    keys: Keys,
    schemas: HashMap<&'static str, u16>,
    channels: HashMap<String, u16>,
    sequence: u32,
    messages: u64,
}

fn mcap_error(path: &Path) -> impl FnOnce(mcap::McapError) -> RecordError + '_ {
    move |error| RecordError::Mcap { path: path.to_owned(), error }
}

impl McapSink {
    /// Creates `path` and writes the header: the metadata record and the attachments.
    pub fn create(path: &Path, header: &RecordingHeader, chunk_bytes: u64) -> Result<McapSink, RecordError> {
        let file = File::create(path).map_err(|error| RecordError::Io { path: path.to_owned(), error })?;
        let options = WriteOptions::new()
            .profile("foresight")
            .compression(Some(Compression::Zstd))
            .compression_threads(0)
            .chunk_size(Some(chunk_bytes))
            .calculate_chunk_crcs(true)
            .calculate_data_section_crc(true)
            .calculate_summary_section_crc(true)
            .calculate_attachment_crcs(true);
        let mut writer = options.create(file).map_err(mcap_error(path))?;
        let s = &header.scenario;
        let mut metadata = BTreeMap::from([
            ("format".to_owned(), names::FORMAT.to_owned()),
            ("site".to_owned(), header.site.clone()),
            ("source".to_owned(), header.source.clone()),
            ("config_toml".to_owned(), header.config_toml.clone()),
            ("image_name".to_owned(), s.image_name.clone()),
            ("foresight_version".to_owned(), env!("CARGO_PKG_VERSION").to_owned()),
        ]);
        if let Some(level) = &s.level {
            metadata.insert("level".to_owned(), level.clone());
        }
        let others = header.building.as_ref().map_or(&[][..], |b| &b.levels[..]);
        for (i, level) in others.iter().enumerate() {
            metadata.insert(format!("level_{}_image_name", i + 1), level.image_name.clone());
        }
        writer.write_metadata(&Metadata { name: names::METADATA.into(), metadata }).map_err(mcap_error(path))?;
        let image = format!("{}{}", names::IMAGE_PREFIX, s.image_name);
        let mut attachments: Vec<(String, &str, Cow<'_, [u8]>)> = vec![
            (names::MAP_YAML.into(), "application/yaml", Cow::Borrowed(s.map_yaml.as_bytes())),
            (image, "application/octet-stream", Cow::Borrowed(&s.image[..])),
            (names::OBJECTS_YAML.into(), "application/yaml", Cow::Borrowed(s.objects_yaml.as_bytes())),
            (names::MODEL_CSV.into(), "text/csv", Cow::Borrowed(s.model_csv.as_bytes())),
        ];
        if let Some(building) = &header.building {
            let layout = serde_json::to_vec(&building.layout).expect("a layout serialises");
            attachments.push((names::BUILDING_LAYOUT.into(), "application/json", Cow::Owned(layout)));
            for (i, level) in building.levels.iter().enumerate() {
                let dir = format!("{}{}/", names::LEVELS_PREFIX, i + 1);
                attachments.extend([
                    (format!("{dir}map.yaml"), "application/yaml", Cow::Borrowed(level.map_yaml.as_bytes())),
                    (format!("{dir}{}", level.image_name), "application/octet-stream", Cow::Borrowed(&level.image[..])),
                    (format!("{dir}objects.yaml"), "application/yaml", Cow::Borrowed(level.objects_yaml.as_bytes())),
                ]);
            }
        }
        for (name, media_type, data) in attachments {
            let attachment = Attachment { log_time: 0, create_time: 0, name, media_type: media_type.into(), data };
            writer.attach(&attachment).map_err(mcap_error(path))?;
        }
        Ok(McapSink {
            path: path.to_owned(),
            writer,
            keys: Keys::new(&header.site).map_err(|error| RecordError::Site { path: path.to_owned(), error })?,
            schemas: HashMap::new(),
            channels: HashMap::new(),
            sequence: 0,
            messages: 0,
        })
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Messages written so far.
    pub fn messages(&self) -> u64 {
        self.messages
    }

    fn channel(&mut self, topic: &str, schema: &'static str) -> Result<u16, RecordError> {
        if let Some(&id) = self.channels.get(topic) {
            return Ok(id);
        }
        let schema_id = match self.schemas.get(schema) {
            Some(&id) => id,
            None => {
                let id =
                    self.writer.add_schema(schema, "protobuf", FILE_DESCRIPTOR_SET).map_err(mcap_error(&self.path))?;
                self.schemas.insert(schema, id);
                id
            }
        };
        let id = self
            .writer
            .add_channel(schema_id, topic, MESSAGE_ENCODING, &BTreeMap::new())
            .map_err(mcap_error(&self.path))?;
        self.channels.insert(topic.to_owned(), id);
        Ok(id)
    }

    fn write(&mut self, topic: &str, schema: &'static str, data: &[u8], at: f64) -> Result<(), RecordError> {
        let channel_id = self.channel(topic, schema)?;
        let t = nanos(at);
        let header = MessageHeader { channel_id, sequence: self.sequence, log_time: t, publish_time: t };
        self.sequence = self.sequence.wrapping_add(1);
        self.messages += 1;
        self.writer.write_to_known_channel(&header, data).map_err(mcap_error(&self.path))
    }

    /// An input sample, as the node took it.
    pub fn input(&mut self, key: &str, schema: &'static str, payload: &[u8], received: f64) -> Result<(), RecordError> {
        self.write(key, schema, payload, received)
    }

    /// A robot appeared or went.
    pub fn robot_alive(&mut self, robot_id: &str, alive: bool, at: f64) -> Result<(), RecordError> {
        self.presence(
            RobotPresence { stamp: Some(stamp_to_proto(at)), robot_id: robot_id.to_owned(), alive, lease_s: None },
            at,
        )
    }

    /// A robot's adapter declared its lease.
    pub fn robot_lease(&mut self, robot_id: &str, lease_s: f64, at: f64) -> Result<(), RecordError> {
        let robot_id = robot_id.to_owned();
        self.presence(
            RobotPresence { stamp: Some(stamp_to_proto(at)), robot_id, alive: false, lease_s: Some(lease_s) },
            at,
        )
    }

    fn presence(&mut self, m: RobotPresence, at: f64) -> Result<(), RecordError> {
        let topic = self.keys.robot_alive(&m.robot_id);
        self.write(&topic, ROBOT_PRESENCE_SCHEMA, &m.encode_to_vec(), at)
    }

    /// A belief round at `now` and what it put out, beliefs first.
    pub fn round(
        &mut self,
        now: f64,
        epoch: u64,
        beliefs: &[proto::GoalBelief],
        placements: &[proto::Placement],
    ) -> Result<(), RecordError> {
        let m = Round { stamp: Some(stamp_to_proto(now)), now_s: now, epoch };
        let topic = self.keys.rounds();
        self.write(&topic, ROUND_SCHEMA, &m.encode_to_vec(), now)?;
        for b in beliefs {
            let topic = self.keys.belief(&b.person_id);
            self.write(&topic, proto::GoalBelief::NAME, &b.encode_to_vec(), now)?;
        }
        for p in placements {
            let topic = self.keys.placement(&p.robot_id);
            self.write(&topic, proto::Placement::NAME, &p.encode_to_vec(), now)?;
        }
        Ok(())
    }

    /// Finishes the chunk being filled and writes it out.
    pub fn flush(&mut self) -> Result<(), RecordError> {
        self.writer.flush().map_err(mcap_error(&self.path))
    }

    /// Writes the closing metadata (events dropped before this file's end, the next file
    /// if any), the summary and the footer.
    pub fn finish(mut self, dropped: u64, next: Option<&Path>) -> Result<PathBuf, RecordError> {
        let mut metadata = BTreeMap::from([
            ("dropped".to_owned(), dropped.to_string()),
            ("messages".to_owned(), self.messages.to_string()),
        ]);
        if let Some(next) = next.and_then(Path::file_name) {
            metadata.insert("next_file".to_owned(), next.to_string_lossy().into_owned());
        }
        self.writer
            .write_metadata(&Metadata { name: names::END_METADATA.into(), metadata })
            .map_err(mcap_error(&self.path))?;
        self.writer.finish().map_err(mcap_error(&self.path))?;
        Ok(self.path)
    }
}

/// One event for the writing thread.
enum Item {
    Input { key: String, schema: &'static str, payload: Vec<u8>, received: f64 },
    RobotAlive { robot_id: String, alive: bool, at: f64 },
    RobotLease { robot_id: String, lease_s: f64, at: f64 },
    Round { now: f64, epoch: u64, beliefs: Vec<proto::GoalBelief>, placements: Vec<proto::Placement> },
    Stop,
}

/// What a finished [`Recorder`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct RecorderSummary {
    /// Every file, in order.
    pub files: Vec<PathBuf>,
    pub messages: u64,
    /// Events dropped because the queue was full (a replay of such a recording differs).
    pub dropped: u64,
}

/// Records on a thread of its own (module docs).
pub struct Recorder {
    handle: RecorderHandle,
    thread: JoinHandle<Result<RecorderSummary, RecordError>>,
    path: PathBuf,
}

/// Where events go to be recorded; cheap to clone, never blocks.
#[derive(Clone)]
pub struct RecorderHandle {
    tx: SyncSender<Item>,
    dropped: Arc<AtomicU64>,
}

impl RecorderHandle {
    fn send(&self, item: Item) {
        if let Err(TrySendError::Full(_) | TrySendError::Disconnected(_)) = self.tx.try_send(item) {
            self.dropped.fetch_add(1, Ordering::Relaxed);
        }
    }

    /// An input sample the node took.
    pub fn input(&self, key: &str, schema: &'static str, payload: &[u8], received: f64) {
        self.send(Item::Input { key: key.to_owned(), schema, payload: payload.to_vec(), received });
    }

    /// A robot appeared or went.
    pub fn robot_alive(&self, robot_id: &str, alive: bool, at: f64) {
        self.send(Item::RobotAlive { robot_id: robot_id.to_owned(), alive, at });
    }

    /// A robot's adapter declared its lease.
    pub fn robot_lease(&self, robot_id: &str, lease_s: f64, at: f64) {
        self.send(Item::RobotLease { robot_id: robot_id.to_owned(), lease_s, at });
    }

    /// A belief round and its outputs, published with `epoch`.
    pub fn round(&self, now: f64, epoch: u64, beliefs: &[proto::GoalBelief], placements: &[proto::Placement]) {
        self.send(Item::Round { now, epoch, beliefs: beliefs.to_vec(), placements: placements.to_vec() });
    }

    /// Events dropped so far (queue full).
    pub fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }
}

/// `STEM-NNNN.EXT` beside `first`.
fn segment_path(first: &Path, n: usize) -> PathBuf {
    let stem = first.file_stem().map_or_else(|| "recording".into(), |s| s.to_string_lossy().into_owned());
    let ext = first.extension().map_or_else(|| "mcap".into(), |s| s.to_string_lossy().into_owned());
    first.with_file_name(format!("{stem}-{n:04}.{ext}"))
}

impl Recorder {
    /// Creates the first file (so that a bad path fails here) and starts the thread.
    pub fn start(options: RecorderOptions, header: RecordingHeader) -> Result<Recorder, RecordError> {
        let sink = McapSink::create(&options.path, &header, options.chunk_bytes)?;
        let (tx, rx) = mpsc::sync_channel(options.queue.max(1));
        let dropped = Arc::new(AtomicU64::new(0));
        let handle = RecorderHandle { tx, dropped: dropped.clone() };
        let path = options.path.clone();
        let thread = std::thread::Builder::new()
            .name("foresight-record".into())
            .spawn(move || write_loop(sink, rx, options, header, dropped))
            .map_err(|error| RecordError::Io { path: path.clone(), error })?;
        info!(file = %path.display(), "recording");
        Ok(Recorder { handle, thread, path })
    }

    /// Where to send events.
    pub fn handle(&self) -> RecorderHandle {
        self.handle.clone()
    }

    /// Writes what is queued, closes the file and returns what was written.
    pub fn finish(self) -> Result<RecorderSummary, RecordError> {
        // A blocking send: the writer drains the queue.
        let _ = self.handle.tx.send(Item::Stop);
        self.thread.join().map_err(|_| RecordError::Thread { path: self.path })?
    }
}

fn write_loop(
    mut sink: McapSink,
    rx: mpsc::Receiver<Item>,
    options: RecorderOptions,
    header: RecordingHeader,
    dropped: Arc<AtomicU64>,
) -> Result<RecorderSummary, RecordError> {
    let mut files = Vec::new();
    let mut messages = 0;
    let mut last_flush = Instant::now();
    let mut since_size_check = 0u32;
    loop {
        let item = match rx.recv_timeout(options.flush_every) {
            Ok(item) => Some(item),
            Err(RecvTimeoutError::Timeout) => None,
            Err(RecvTimeoutError::Disconnected) => Some(Item::Stop),
        };
        let result = match item {
            Some(Item::Stop) => break,
            Some(Item::Input { key, schema, payload, received }) => sink.input(&key, schema, &payload, received),
            Some(Item::RobotAlive { robot_id, alive, at }) => sink.robot_alive(&robot_id, alive, at),
            Some(Item::RobotLease { robot_id, lease_s, at }) => sink.robot_lease(&robot_id, lease_s, at),
            Some(Item::Round { now, epoch, beliefs, placements }) => sink.round(now, epoch, &beliefs, &placements),
            None => Ok(()),
        };
        if let Err(e) = result {
            error!("recording stopped: {e}");
            return Err(e);
        }
        since_size_check = since_size_check.saturating_add(1);
        if last_flush.elapsed() >= options.flush_every {
            sink.flush()?;
            last_flush = Instant::now();
            since_size_check = u32::MAX;
        }
        if let Some(limit) = options.rotate_bytes {
            if since_size_check >= 256 {
                since_size_check = 0;
                let size = std::fs::metadata(sink.path()).map(|m| m.len()).unwrap_or(0);
                if size >= limit {
                    let next = segment_path(&options.path, files.len() + 1);
                    let fresh = McapSink::create(&next, &header, options.chunk_bytes)?;
                    let old = std::mem::replace(&mut sink, fresh);
                    messages += old.messages();
                    files.push(old.finish(dropped.load(Ordering::Relaxed), Some(&next))?);
                    info!(file = %next.display(), "recording rotated");
                }
            }
        }
    }
    messages += sink.messages();
    let dropped = dropped.load(Ordering::Relaxed);
    if dropped > 0 {
        warn!(dropped, "the recorder's queue was full: events dropped, a replay will differ");
    }
    files.push(sink.finish(dropped, None)?);
    Ok(RecorderSummary { files, messages, dropped })
}
