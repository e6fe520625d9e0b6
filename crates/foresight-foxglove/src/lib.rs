//! The live view: what the node publishes, served to Foxglove over its WebSocket protocol
//! (the `foxglove` SDK's server), with no Zenoh in sight.
//!
//! [`LiveView::start`] binds the server and starts a thread of its own; the node (or a
//! replay) hands it each round's beliefs and placements, robot states and presence, and
//! its counters through a [`LiveViewHandle`], which never blocks: a full queue drops the
//! frame and counts it ([`LiveViewHandle::dropped`]). The thread turns frames into
//! messages (module `scene`) and logs them to the server, whose per-client queue drops
//! the oldest messages for a slow client; with no client subscribed nothing is encoded
//! twice.
//!
//! What is counted is this queue's drops only (`view.dropped` on `/foresight/stats`, and
//! [`LiveViewSummary::dropped`]). Drops per client cannot be: the `foxglove` 0.30 server
//! queues at most `message_backlog_size` messages per client (1,024 by default) and, when
//! a client's queue is full, drops its oldest message without telling its caller (the
//! count stays inside the SDK; it logs `outbox for client ADDR full` at most every 30 s);
//! its `ServerListener` is called on connections, subscriptions and client messages, not on
//! drops, and `WebSocketServerHandle` exposes `client_count()` and no statistics. Logging
//! never waits for a client either way (the server's send is a `try_send`).
//!
//! Channels (frame `map`):
//!
//! | topic | schema | what |
//! |---|---|---|
//! | `/map` | `foxglove.Grid` | the inflated occupancy grid, every `map_every` |
//! | `/scene/building` | `foxglove.SceneUpdate` | the objects, every `map_every` |
//! | `/scene/regions` | `foxglove.SceneUpdate` | the regions coloured by the summed probability over the people, every round |
//! | `/scene/people` | `foxglove.SceneUpdate` | each person: position, heading, line to the most likely region, top regions |
//! | `/scene/robots` | `foxglove.SceneUpdate` | each robot: pose, target, line to it |
//! | `/foresight/beliefs` | `foresight.v1.GoalBelief` | the beliefs, as put on Zenoh |
//! | `/foresight/placements` | `foresight.v1.Placement` | the placements, as put on Zenoh |
//! | `/foresight/stats` | JSON | the node's counters and the view's own |
//!
//! foresight's channels carry the protobuf bytes with the contract's descriptor set
//! ([`foresight_wire::FILE_DESCRIPTOR_SET`]) as schema, message encoding `protobuf`.
//!
//! Of a whole building the view shows one level on these topics ([`ViewedLevel`]), or every
//! level side by side ([`LiveView::start_side_by_side`]): each level's five scene topics
//! prefixed with its name (`/L2/map`, `/L2/scene/people`, ...) in a frame named after it,
//! and `/tf` (`foxglove.FrameTransforms`) placing each level's frame in `map`, left to right,
//! [`SIDE_BY_SIDE_GAP_M`] apart; the foresight channels are shared.

mod level;
mod panes;
mod scene;

pub use level::ViewedLevel;
pub use panes::SIDE_BY_SIDE_GAP_M;
use panes::{PaneSpec, PaneState};
use scene::FRAME;

use foresight_core::scenario::Scenario;
use foresight_wire::{proto, Schema as _};
use foxglove::messages::{FrameTransforms, Grid, SceneUpdate};
use foxglove::{Channel, ChannelBuilder, Context, PartialMetadata, RawChannel, Schema};
use prost::Message as _;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError, SyncSender, TrySendError};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};
use tracing::{info, warn};

/// Topics of the view (module docs).
pub mod topics {
    pub const MAP: &str = "/map";
    pub const BUILDING: &str = "/scene/building";
    pub const REGIONS: &str = "/scene/regions";
    pub const PEOPLE: &str = "/scene/people";
    pub const ROBOTS: &str = "/scene/robots";
    pub const BELIEFS: &str = "/foresight/beliefs";
    pub const PLACEMENTS: &str = "/foresight/placements";
    pub const STATS: &str = "/foresight/stats";
    /// With every level side by side: where each level's frame lies in `map`.
    pub const TRANSFORMS: &str = "/tf";
}

/// Why the view could not start.
#[derive(Debug, thiserror::Error)]
pub enum LiveViewError {
    #[error("foxglove listen address `{0}`: expected HOST:PORT (e.g. 127.0.0.1:8765)")]
    BadListen(String),
    #[error("foxglove server on {listen}: {reason}")]
    Server { listen: String, reason: String },
    #[error("foxglove view: cannot start its thread: {0}")]
    Thread(std::io::Error),
}

/// Where the server listens: `HOST:PORT`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Listen {
    pub host: String,
    pub port: u16,
}

impl std::str::FromStr for Listen {
    type Err = LiveViewError;
    /// `HOST:PORT`, `[IPV6]:PORT`; port 0 lets the system choose.
    fn from_str(s: &str) -> Result<Listen, LiveViewError> {
        let bad = || LiveViewError::BadListen(s.to_owned());
        let (host, port) = s.rsplit_once(':').ok_or_else(bad)?;
        let host = host.strip_prefix('[').and_then(|h| h.strip_suffix(']')).unwrap_or(host);
        if host.is_empty() || host.contains(['/', ' ']) {
            return Err(bad());
        }
        Ok(Listen { host: host.to_owned(), port: port.parse().map_err(|_| bad())? })
    }
}

impl std::fmt::Display for Listen {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.host.contains(':') {
            write!(f, "[{}]:{}", self.host, self.port)
        } else {
            write!(f, "{}:{}", self.host, self.port)
        }
    }
}

/// How the view runs.
#[derive(Debug, Clone)]
pub struct LiveViewOptions {
    pub listen: Listen,
    /// Frames the queue to the view's thread holds; more are dropped and counted.
    pub queue: usize,
    /// The map and the objects are sent again this often, for viewers that connect later.
    pub map_every: Duration,
    /// A person's entity disappears this long after their last belief (seconds).
    pub person_lifetime_s: f64,
    /// A robot's entity disappears this long after its last state or placement (seconds).
    pub robot_lifetime_s: f64,
    /// On a site of several levels, the one the scene shows (the scenario the view is
    /// started with is its map); `None`: the site is one level.
    pub level: Option<ViewedLevel>,
}

impl LiveViewOptions {
    pub fn new(listen: Listen) -> Self {
        Self {
            listen,
            queue: 1024,
            map_every: Duration::from_secs(5),
            person_lifetime_s: 3.0,
            robot_lifetime_s: 10.0,
            level: None,
        }
    }
}

/// One frame for the view's thread.
enum Frame {
    Round { now: f64, beliefs: Vec<proto::GoalBelief>, placements: Vec<proto::Placement> },
    RobotState { payload: Vec<u8>, at: f64 },
    RobotAlive { robot_id: String, alive: bool, at: f64 },
    Counters { json: String, at: f64 },
    Stop,
}

/// Where frames go; cheap to clone, never blocks.
#[derive(Clone)]
pub struct LiveViewHandle {
    tx: SyncSender<Frame>,
    dropped: Arc<AtomicU64>,
}

impl LiveViewHandle {
    fn send(&self, frame: Frame) {
        if let Err(TrySendError::Full(_) | TrySendError::Disconnected(_)) = self.tx.try_send(frame) {
            self.dropped.fetch_add(1, Ordering::Relaxed);
        }
    }

    /// A belief round at `now` (seconds since the Unix epoch) and what it put out.
    pub fn round(&self, now: f64, beliefs: &[proto::GoalBelief], placements: &[proto::Placement]) {
        self.send(Frame::Round { now, beliefs: beliefs.to_vec(), placements: placements.to_vec() });
    }

    /// A robot state sample (`foresight.v1.RobotState` bytes) the node took at `at`; one
    /// that does not decode is counted by the view.
    pub fn robot_state(&self, payload: &[u8], at: f64) {
        self.send(Frame::RobotState { payload: payload.to_vec(), at });
    }

    /// A robot appeared or went.
    pub fn robot_alive(&self, robot_id: &str, alive: bool, at: f64) {
        self.send(Frame::RobotAlive { robot_id: robot_id.to_owned(), alive, at });
    }

    /// The node's counters, a JSON object, published on `/foresight/stats` with the
    /// view's own (`view.frames`, `view.dropped`, `view.bad_robot_states`).
    pub fn counters(&self, json: String, at: f64) {
        self.send(Frame::Counters { json, at });
    }

    /// Frames dropped so far because the queue was full.
    pub fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }
}

/// What a stopped view did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LiveViewSummary {
    /// Frames taken from the queue.
    pub frames: u64,
    /// Frames dropped because the queue was full.
    pub dropped: u64,
    /// Robot state samples that did not decode.
    pub bad_robot_states: u64,
}

/// The running view (module docs).
pub struct LiveView {
    handle: LiveViewHandle,
    thread: JoinHandle<LiveViewSummary>,
    port: u16,
}

impl LiveView {
    /// Binds the server (an error names the address) and starts the view's thread: the
    /// scene of `scenario` (of a building, the level `options.level`) on the plain topics.
    pub fn start(options: LiveViewOptions, scenario: Arc<Scenario>) -> Result<LiveView, LiveViewError> {
        let pane = PaneSpec { level: options.level.clone(), scenario, prefix: String::new(), frame: FRAME.into() };
        Self::start_panes(options, vec![pane])
    }

    /// [`Self::start`] of every level of a building side by side (`[foxglove] level =
    /// "all"`): each level's scene on topics of its own, prefixed by its name (`/L2/map`,
    /// `/L2/scene/people`, ...), in a frame named after it, which `/tf` places in `map` to the
    /// right of the previous level's (module docs). `options.level` is not read.
    pub fn start_side_by_side(
        options: LiveViewOptions,
        levels: Vec<(ViewedLevel, Arc<Scenario>)>,
    ) -> Result<LiveView, LiveViewError> {
        let panes = levels
            .into_iter()
            .map(|(level, scenario)| PaneSpec {
                prefix: format!("/{}", level.name),
                frame: level.name.clone(),
                level: Some(level),
                scenario,
            })
            .collect();
        Self::start_panes(options, panes)
    }

    fn start_panes(options: LiveViewOptions, panes: Vec<PaneSpec>) -> Result<LiveView, LiveViewError> {
        let (tx, rx) = mpsc::sync_channel(options.queue.max(1));
        let dropped = Arc::new(AtomicU64::new(0));
        let handle = LiveViewHandle { tx, dropped: dropped.clone() };
        let (ready_tx, ready_rx) = mpsc::sync_channel(1);
        let thread = std::thread::Builder::new()
            .name("foresight-foxglove".into())
            .spawn(move || {
                let started = serve(&options, panes);
                let (runtime, server, view) = match started {
                    Ok(ok) => ok,
                    Err(e) => {
                        let _ = ready_tx.send(Err(e));
                        return LiveViewSummary::default();
                    }
                };
                let _ = ready_tx.send(Ok(server.port()));
                let summary = view_loop(view, &options, rx, &dropped);
                runtime.block_on(server.stop().wait());
                summary
            })
            .map_err(LiveViewError::Thread)?;
        match ready_rx.recv() {
            Ok(Ok(port)) => Ok(LiveView { handle, thread, port }),
            Ok(Err(e)) => {
                let _ = thread.join();
                Err(e)
            }
            Err(_) => Err(LiveViewError::Server { listen: "?".into(), reason: "the view's thread stopped".into() }),
        }
    }

    /// Where to send frames.
    pub fn handle(&self) -> LiveViewHandle {
        self.handle.clone()
    }

    /// The port the server listens on (the configured one, or the system's choice for 0).
    pub fn port(&self) -> u16 {
        self.port
    }

    /// Sends what is queued, stops the server and says what the view did.
    pub fn finish(self) -> LiveViewSummary {
        // A blocking send: the thread drains the queue first.
        let _ = self.handle.tx.send(Frame::Stop);
        self.thread.join().unwrap_or_default()
    }
}

/// One pane's channels (module `panes`).
struct PaneChannels {
    spec: PaneSpec,
    state: PaneState,
    map: Channel<Grid>,
    building: Channel<SceneUpdate>,
    regions: Channel<SceneUpdate>,
    people: Channel<SceneUpdate>,
    robots: Channel<SceneUpdate>,
}

/// The channels of the view, and their context (dropping it closes them).
struct View {
    _context: Arc<Context>,
    panes: Vec<PaneChannels>,
    /// With several panes: where their frames lie.
    transforms: Option<Channel<FrameTransforms>>,
    beliefs: Arc<RawChannel>,
    placements: Arc<RawChannel>,
    stats: Arc<RawChannel>,
}

fn serve(
    options: &LiveViewOptions,
    panes: Vec<PaneSpec>,
) -> Result<(tokio::runtime::Runtime, foxglove::WebSocketServerHandle, View), LiveViewError> {
    let listen = options.listen.to_string();
    let failed = |reason: String| LiveViewError::Server { listen: listen.clone(), reason };
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(1)
        .thread_name("foresight-foxglove-ws")
        .enable_all()
        .build()
        .map_err(|e| failed(e.to_string()))?;
    let ctx = Context::new();
    let own = |topic: &str, name: &str| {
        ChannelBuilder::new(topic)
            .context(&ctx)
            .message_encoding("protobuf")
            .schema(Schema::new(name, "protobuf", foresight_wire::FILE_DESCRIPTOR_SET))
            .build_raw()
            .map_err(|e| failed(format!("channel {topic}: {e}")))
    };
    let transforms = (panes.len() > 1).then(|| ChannelBuilder::new(topics::TRANSFORMS).context(&ctx).build());
    let panes = panes
        .into_iter()
        .map(|spec| PaneChannels {
            map: ChannelBuilder::new(spec.topic(topics::MAP)).context(&ctx).build(),
            building: ChannelBuilder::new(spec.topic(topics::BUILDING)).context(&ctx).build(),
            regions: ChannelBuilder::new(spec.topic(topics::REGIONS)).context(&ctx).build(),
            people: ChannelBuilder::new(spec.topic(topics::PEOPLE)).context(&ctx).build(),
            robots: ChannelBuilder::new(spec.topic(topics::ROBOTS)).context(&ctx).build(),
            spec,
            state: PaneState::default(),
        })
        .collect();
    let view = View {
        _context: ctx.clone(),
        panes,
        transforms,
        beliefs: own(topics::BELIEFS, proto::GoalBelief::NAME)?,
        placements: own(topics::PLACEMENTS, proto::Placement::NAME)?,
        stats: ChannelBuilder::new(topics::STATS)
            .context(&ctx)
            .message_encoding("json")
            .schema(Schema::new("foresight.Stats", "jsonschema", &br#"{"type":"object"}"#[..]))
            .build_raw()
            .map_err(|e| failed(format!("channel {}: {e}", topics::STATS)))?,
    };
    let server = runtime
        .block_on(
            ctx.websocket_server().name("foresight").bind(options.listen.host.clone(), options.listen.port).start(),
        )
        .map_err(|e| failed(e.to_string()))?;
    info!(listen = %Listen { port: server.port(), ..options.listen.clone() }, "foxglove live view: ws://{}:{}", options.listen.host, server.port());
    Ok((runtime, server, view))
}

fn nanos(t: f64) -> PartialMetadata {
    PartialMetadata { log_time: Some(scene::timestamp(t).total_nanos()) }
}

fn view_loop(
    mut view: View,
    options: &LiveViewOptions,
    rx: mpsc::Receiver<Frame>,
    dropped: &AtomicU64,
) -> LiveViewSummary {
    let (mut frames, mut bad_robot_states) = (0u64, 0u64);
    // The latest time seen (a round's, a sample's): the clock of the view, so that a
    // replay's view runs in the recording's time.
    let mut latest = 0.0f64;
    let mut last_map: Option<Instant> = None;
    let lifetimes = (options.person_lifetime_s, options.robot_lifetime_s);
    loop {
        if last_map.is_none_or(|t| t.elapsed() >= options.map_every) {
            let at = if latest > 0.0 { latest } else { wall_now() };
            if let Some(tf) = &view.transforms {
                tf.log_with_meta(&panes::side_by_side(view.panes.iter().map(|p| &p.spec), at), nanos(at));
            }
            for p in &view.panes {
                p.map.log_with_meta(&p.spec.map(at), nanos(at));
                p.building.log_with_meta(&p.spec.objects(at), nanos(at));
                p.regions.log_with_meta(&p.spec.regions(&p.state, at), nanos(at));
            }
            last_map = Some(Instant::now());
        }
        let frame = match rx.recv_timeout(options.map_every.min(Duration::from_secs(1))) {
            Ok(frame) => frame,
            Err(RecvTimeoutError::Timeout) => continue,
            Err(RecvTimeoutError::Disconnected) => break,
        };
        frames += 1;
        match frame {
            Frame::Stop => break,
            Frame::Round { now, beliefs, placements } => {
                latest = latest.max(now);
                round(&mut view, lifetimes, now, &beliefs, &placements);
            }
            Frame::RobotState { payload, at } => {
                latest = latest.max(at);
                match proto::RobotState::decode(&payload[..]) {
                    Ok(s) => robot_state(&mut view, &s, at, options.robot_lifetime_s),
                    Err(_) => bad_robot_states += 1,
                }
            }
            Frame::RobotAlive { robot_id, alive, at } => {
                for p in view.panes.iter_mut().filter(|_| !alive) {
                    if p.state.robots.remove(&robot_id).is_some() {
                        p.robots.log_with_meta(&scene::deletions([format!("robot/{robot_id}")], at), nanos(at));
                    }
                }
            }
            Frame::Counters { json, at } => {
                let own = format!(
                    r#""view":{{"frames":{frames},"dropped":{},"bad_robot_states":{bad_robot_states}}}"#,
                    dropped.load(Ordering::Relaxed),
                );
                let body = json.trim();
                let merged = match body.strip_suffix('}') {
                    Some(head) if head.trim_end().ends_with('{') => format!("{head}{own}}}"),
                    Some(head) if head.trim_start().starts_with('{') => format!("{head},{own}}}"),
                    _ => format!("{{{own}}}"),
                };
                view.stats.log_with_meta(merged.as_bytes(), nanos(at));
            }
        }
    }
    let summary = LiveViewSummary { frames, dropped: dropped.load(Ordering::Relaxed), bad_robot_states };
    if summary.dropped > 0 {
        warn!(dropped = summary.dropped, "the foxglove view's queue was full: frames dropped");
    }
    summary
}

/// A robot state: drawn on the pane of its level, taken off the others'.
fn robot_state(view: &mut View, s: &proto::RobotState, at: f64, lifetime_s: f64) {
    for p in &mut view.panes {
        if !p.spec.has_state(s) {
            if p.state.robots.remove(&s.robot_id).is_some() {
                let id = format!("robot/{}", s.robot_id);
                p.robots.log_with_meta(&scene::deletions([id], at), nanos(at));
            }
            continue;
        }
        let r = p.state.robots.entry(s.robot_id.clone()).or_default();
        r.0 = s.pose;
        let e = scene::robot_entity(&s.robot_id, r.0.as_ref(), r.1.as_ref(), at, lifetime_s);
        p.robots.log_with_meta(&p.spec.framed(SceneUpdate { deletions: vec![], entities: vec![e] }), nanos(at));
    }
}

/// A round: the node's messages as they are, and each pane's scene.
fn round(
    view: &mut View,
    lifetimes: (f64, f64),
    now: f64,
    beliefs: &[proto::GoalBelief],
    placements: &[proto::Placement],
) {
    let meta = nanos(now);
    if view.beliefs.has_sinks() {
        for b in beliefs {
            view.beliefs.log_with_meta(&b.encode_to_vec(), meta);
        }
    }
    if view.placements.has_sinks() {
        for p in placements {
            view.placements.log_with_meta(&p.encode_to_vec(), meta);
        }
    }
    for p in &mut view.panes {
        let out = p.spec.round(&mut p.state, lifetimes, now, beliefs, placements);
        if let Some(people) = &out.people {
            p.people.log_with_meta(people, meta);
        }
        p.regions.log_with_meta(&out.regions, meta);
        if let Some(robots) = &out.robots {
            p.robots.log_with_meta(robots, meta);
        }
    }
}

fn wall_now() -> f64 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0.0, |d| d.as_secs_f64())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn demo() -> Arc<Scenario> {
        let files = foresight_files::scenario::ScenarioFiles::builtin_demo();
        Arc::new(
            foresight_files::scenario::build_scenario(files, &foresight_files::LoadOptions::default())
                .unwrap()
                .scenario,
        )
    }

    #[test]
    fn listen_addresses_parse_and_bad_ones_are_named() {
        assert_eq!("127.0.0.1:8765".parse::<Listen>().unwrap(), Listen { host: "127.0.0.1".into(), port: 8765 });
        let v6: Listen = "[::1]:9000".parse().unwrap();
        assert_eq!((v6.host.as_str(), v6.port), ("::1", 9000));
        assert_eq!(v6.to_string(), "[::1]:9000");
        for bad in ["8765", "host:", ":1", "a b:1", "h:99999"] {
            let e = bad.parse::<Listen>().unwrap_err().to_string();
            assert!(e.contains(bad) && e.contains("HOST:PORT"), "{e}");
        }
    }

    /// Every topic the shipped layout names is one the view serves, and it has the panels
    /// the README promises.
    #[test]
    fn the_shipped_layout_shows_the_view_s_topics() {
        let layout: serde_json::Value =
            serde_json::from_str(include_str!("../../../config/foxglove-layout.json")).unwrap();
        let served = [
            topics::MAP,
            topics::BUILDING,
            topics::REGIONS,
            topics::PEOPLE,
            topics::ROBOTS,
            topics::BELIEFS,
            topics::PLACEMENTS,
            topics::STATS,
        ];
        let panels = layout["configById"].as_object().unwrap();
        for kind in ["3D!", "Plot!", "RawMessages!"] {
            assert!(panels.keys().any(|k| k.starts_with(kind)), "no {kind} panel");
        }
        let mut named = Vec::new();
        for (id, config) in panels {
            if let Some(topics) = config["topics"].as_object() {
                named.extend(topics.keys().cloned());
            }
            if let Some(path) = config["topicPath"].as_str() {
                named.push(path.to_owned());
            }
            for p in config["paths"].as_array().into_iter().flatten() {
                named.push(p["value"].as_str().unwrap().to_owned());
            }
            assert!(id.contains('!'), "{id}");
        }
        assert!(named.len() >= 8, "{named:?}");
        for path in named {
            let topic = path.split(['{', '.']).next().unwrap();
            assert!(served.contains(&topic), "the layout names {topic} ({path}), which the view does not serve");
        }
        let layout_ids = layout["layout"].to_string();
        for id in panels.keys() {
            assert!(layout_ids.contains(id.as_str()), "panel {id} is not placed in the layout");
        }
    }

    #[test]
    fn a_full_queue_drops_and_counts_instead_of_blocking() {
        let (tx, _rx) = mpsc::sync_channel(2);
        let h = LiveViewHandle { tx, dropped: Arc::new(AtomicU64::new(0)) };
        let started = Instant::now();
        for i in 0..10 {
            h.round(f64::from(i), &[], &[]);
        }
        assert_eq!(h.dropped(), 8);
        assert!(started.elapsed() < Duration::from_secs(1));
    }

    #[test]
    fn a_taken_port_is_an_error_naming_the_address() {
        let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        let port = taken.local_addr().unwrap().port();
        let listen = Listen { host: "127.0.0.1".into(), port };
        let Err(e) = LiveView::start(LiveViewOptions::new(listen), demo()) else { panic!("started on a taken port") };
        assert!(e.to_string().contains(&format!("127.0.0.1:{port}")), "{e}");
    }

    #[test]
    fn the_view_serves_on_a_port_and_takes_every_frame_sent() {
        let view = LiveView::start(LiveViewOptions::new(Listen { host: "127.0.0.1".into(), port: 0 }), demo()).unwrap();
        assert!(std::net::TcpStream::connect(("127.0.0.1", view.port())).is_ok());
        let h = view.handle();
        let state = proto::RobotState {
            stamp: None,
            robot_id: "r".into(),
            pose: Some(proto::Pose2D { x: 1.0, y: 2.0, theta: 0.0 }),
            available: true,
            level: String::new(),
        };
        h.robot_state(&state.encode_to_vec(), 1.0);
        h.robot_state(b"\xff\xff not protobuf", 1.0);
        h.round(2.0, &[], &[]);
        h.counters("{\"a\":1}".into(), 2.0);
        h.robot_alive("r", false, 3.0);
        let s = view.finish();
        assert_eq!(s, LiveViewSummary { frames: 6, dropped: 0, bad_robot_states: 1 }, "five frames and the stop");
    }
}
