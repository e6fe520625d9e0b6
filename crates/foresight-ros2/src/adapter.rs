//! The ROS 2 adapter: foresight as a ROS 2 node `/foresight` on rmw_zenoh.
//!
//! Out: each configured robot's placement as `geometry_msgs/msg/PoseStamped` (frame
//! `map`, z = 0, orientation about +z) on its placement topic, and every changed belief
//! as `foresight_msgs/msg/GoalBelief` on the beliefs topic; each sample with the rmw_zenoh
//! attachment (sequence number from 1, strictly increasing per publisher; publishing
//! time; the publisher's GID). In: each robot's `geometry_msgs/msg/PoseWithCovarianceStamped`
//! (its yaw from the quaternion) and, when configured, its availability as
//! `std_msgs/msg/Bool`. The pose topic is subscribed transient local, as amcl publishes
//! it: amcl publishes only as the robot moves, so a robot parked when foresight starts is
//! seen through the newest pose in its publisher's cache. A robot is present while a
//! publisher of its pose topic is in the ROS graph (told to the node as a liveliness token:
//! a parked robot whose amcl runs stays) or its poses come within `robot_timeout_s` (its
//! lease, declared at start); the engine decides, in explicit time. Its states are stamped
//! with the time they arrived (robots on simulated time stay comparable). The node and
//! every publisher and subscriber are announced with rmw_zenoh liveliness tokens, so
//! `ros2 node list` and `ros2 topic list` show them.
//!
//! The cache is read with zenoh-ext's `AdvancedSubscriber`, the implementation behind
//! rmw_zenoh's own (zenoh-c wraps it), rather than by querying `<key>/@adv/...` by hand: the
//! history query, the detection of publishers that start later and the ordering of cached
//! and live samples then follow the AdvancedPublisher that rmw_zenoh declares for a
//! transient-local publisher (tested against eclipse-zenoh's from 1.5.1 to 1.10.2).

use crate::graph::{self, EntityKind, NodeIdentity, Qos};
use crate::msgs::{self, Header, Point, Pose, PoseStamped, Quaternion, Time};
use crate::typehash::{self, TypeDescription};
use crate::Ros2Config;
use foresight_adapter::{Adapter, AdapterInput, AdapterInputs, InputMessage, PublishedRound, ReportSink};
use foresight_node::{Mode, ZenohSettings};
use foresight_wire::{proto, stamp_to_proto};
use std::collections::BTreeMap;
use tokio::sync::mpsc;
use tracing::{debug, info, warn};
use zenoh_ext::{AdvancedSubscriberBuilderExt, HistoryConfig};

/// What the adapter counted.
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize)]
pub struct Ros2Stats {
    pub poses: u64,
    pub availability: u64,
    /// Payloads that are not CDR of the topic's type.
    pub decode_failed: u64,
    /// Poses that decode but make no sense (non-finite numbers).
    pub invalid: u64,
    /// Samples or inputs dropped because a queue was full.
    pub queue_full: u64,
    pub placements_sent: u64,
    pub beliefs_sent: u64,
    /// Outputs dropped because the send queue was full.
    pub send_dropped: u64,
    /// Puts that Zenoh refused.
    pub publish_failed: u64,
}

type Shared = foresight_adapter::Counters<Ros2Stats>;

/// Why the adapter could not start.
#[derive(Debug, thiserror::Error)]
pub enum Ros2StartError {
    #[error("ROS 2 zenoh session: {0}")]
    Config(#[from] foresight_node::ConfigError),
    #[error("ROS 2 zenoh: {what}: {reason}")]
    Zenoh { what: String, reason: String },
}

pub(crate) fn zenoh_error(what: impl Into<String>) -> impl FnOnce(zenoh::Error) -> Ros2StartError {
    let what = what.into();
    move |e| Ros2StartError::Zenoh { what, reason: e.to_string() }
}

/// The session a ROS-side adapter uses: the node's own, or, when `connect` names routers
/// (rmw_zenohd), a client session of its own to them, multicast scouting off.
pub(crate) async fn ros_session(
    connect: &[String],
    node_session: &zenoh::Session,
) -> Result<zenoh::Session, Ros2StartError> {
    if connect.is_empty() {
        return Ok(node_session.clone());
    }
    let settings = ZenohSettings::loopback(Mode::Client, vec![], connect.to_vec());
    let settings = ZenohSettings { multicast_scouting: Some(false), ..settings };
    zenoh::open(settings.to_zenoh()?).await.map_err(zenoh_error("opening the client session"))
}

/// Declares the liveliness tokens of a node and its endpoints (the ROS graph shows them
/// while the returned tokens live).
pub(crate) async fn declare_tokens(
    session: &zenoh::Session,
    tokens: &[String],
) -> Result<Vec<zenoh::liveliness::LivelinessToken>, Ros2StartError> {
    let mut declared = Vec::new();
    for t in tokens {
        declared.push(session.liveliness().declare_token(t.as_str()).await.map_err(zenoh_error(format!("token {t}")))?);
    }
    Ok(declared)
}

/// One publisher: its data key and GID; its sequence number lives in the send task.
#[derive(Debug, Clone)]
struct Publisher {
    key: String,
    gid: [u8; 16],
}

enum Out {
    Placement(usize, Vec<u8>),
    Belief(Vec<u8>),
}

enum In {
    Pose(usize, Vec<u8>),
    Available(usize, Vec<u8>),
    /// A liveliness token of the domain appeared (`true`) or disappeared.
    Graph(String, bool),
}

/// The adapter's handle on the node's loop (`publish` only queues).
pub struct Ros2Adapter {
    /// Robot id → index of its placement publisher.
    robots: BTreeMap<String, usize>,
    beliefs: bool,
    out: mpsc::Sender<Out>,
    stats: Shared,
    node_stats: Option<ReportSink>,
    identity: NodeIdentity,
    tokens: Vec<String>,
    _declared: Vec<zenoh::liveliness::LivelinessToken>,
    _subscribers: Vec<zenoh::pubsub::Subscriber<()>>,
    _pose_subscribers: Vec<PoseSubscriber>,
    _graph: zenoh::pubsub::Subscriber<()>,
}

const QUEUE: usize = 4096;

/// The node's entities in the ROS graph, numbered as declared: their liveliness tokens.
struct Entities<'a> {
    identity: &'a NodeIdentity,
    tokens: Vec<String>,
}

impl<'a> Entities<'a> {
    fn new(identity: &'a NodeIdentity) -> Self {
        Self { identity, tokens: vec![identity.token(0, EntityKind::Node, None)] }
    }

    /// A publisher or subscriber of `topic`: its token (entity ids count from 1).
    fn add(&mut self, kind: EntityKind, topic: &str, ty: &TypeDescription, qos: Qos) -> String {
        let token = self.identity.token(self.tokens.len() as u64, kind, Some((topic, ty, qos)));
        self.tokens.push(token.clone());
        token
    }
}

type PoseSubscriber = zenoh_ext::AdvancedSubscriber<()>;

/// Subscribes to every robot's pose (transient local, with its publishers' history) and
/// availability, each sample queued to the receiver as its robot's.
async fn subscribe_robots(
    session: &zenoh::Session,
    config: &Ros2Config,
    entities: &mut Entities<'_>,
    in_tx: &mpsc::Sender<In>,
    stats: &Shared,
) -> Result<(Vec<zenoh::pubsub::Subscriber<()>>, Vec<PoseSubscriber>), Ros2StartError> {
    let domain = config.domain_id;
    let (mut subscribers, mut pose_subscribers) = (Vec::new(), Vec::new());
    for (i, robot) in config.robots.iter().enumerate() {
        let enqueue = |available: bool| {
            let (tx, st) = (in_tx.clone(), stats.clone());
            move |sample: zenoh::sample::Sample| {
                let bytes = sample.payload().to_bytes().into_owned();
                let input = if available { In::Available(i, bytes) } else { In::Pose(i, bytes) };
                if tx.try_send(input).is_err() {
                    st.count(|s| s.queue_full += 1);
                }
            }
        };
        // The pose: transient local, as amcl publishes it (rmw_zenoh's subscription of
        // a transient-local topic, `SubscriptionData::init`): an AdvancedSubscriber
        // that queries the publishers' caches (`<key>/@adv/**`, at most the newest
        // sample of each), now and for every publisher that appears later, and is
        // detectable by them. Unlike rmw_zenoh it asks for no recovery of missed
        // samples: an older pose delivered late is superseded by the next one anyway.
        let ty = &typehash::POSE_WITH_COVARIANCE_STAMPED;
        entities.add(EntityKind::Subscriber, &robot.pose_topic, ty, Qos::POSE);
        let key = graph::data_key(domain, &robot.pose_topic, ty);
        let sub = session
            .declare_subscriber(&key)
            .history(HistoryConfig::default().detect_late_publishers().max_samples(Qos::POSE.depth as usize))
            .subscriber_detection()
            .callback(enqueue(false))
            .await
            .map_err(zenoh_error(format!("subscribing to {key} (with its publishers' history)")))?;
        pose_subscribers.push(sub);
        if let Some(topic) = &robot.available_topic {
            entities.add(EntityKind::Subscriber, topic, &typehash::BOOL, Qos::ENDPOINT);
            let key = graph::data_key(domain, topic, &typehash::BOOL);
            let sub = session
                .declare_subscriber(&key)
                .callback(enqueue(true))
                .await
                .map_err(zenoh_error(format!("subscribing to {key}")))?;
            subscribers.push(sub);
        }
    }
    Ok((subscribers, pose_subscribers))
}

/// Watches the domain's ROS graph (its liveliness tokens, those already there first):
/// which robots' pose publishers are up.
async fn watch_graph(
    session: &zenoh::Session,
    domain: u32,
    tx: mpsc::Sender<In>,
    stats: Shared,
) -> Result<zenoh::pubsub::Subscriber<()>, Ros2StartError> {
    let graph_key = format!("@ros2_lv/{domain}/**");
    session
        .liveliness()
        .declare_subscriber(&graph_key)
        .history(true)
        .callback(move |sample| {
            let put = sample.kind() == zenoh::sample::SampleKind::Put;
            if tx.try_send(In::Graph(sample.key_expr().as_str().to_owned(), put)).is_err() {
                stats.count(|s| s.queue_full += 1);
            }
        })
        .await
        .map_err(zenoh_error(format!("watching {graph_key}")))
}

impl Ros2Adapter {
    /// Declares the node, its publishers and subscribers, on `node_session` or, when
    /// `[ros2] connect` is given, on a client session of its own to that router.
    pub async fn start(
        config: &Ros2Config,
        node_session: &zenoh::Session,
        inputs: AdapterInputs,
        node_stats: Option<ReportSink>,
    ) -> Result<Ros2Adapter, Ros2StartError> {
        let session = ros_session(&config.connect, node_session).await?;
        let identity = NodeIdentity::root(config.domain_id, session.zid().to_string(), "foresight");
        let mut entities = Entities::new(&identity);
        let domain = config.domain_id;
        let mut publishers = Vec::new();
        let mut robots = BTreeMap::new();
        for robot in &config.robots {
            let token =
                entities.add(EntityKind::Publisher, &robot.placement_topic, &typehash::POSE_STAMPED, Qos::ENDPOINT);
            robots.insert(robot.id.clone(), publishers.len());
            publishers.push(Publisher {
                key: graph::data_key(domain, &robot.placement_topic, &typehash::POSE_STAMPED),
                gid: graph::gid_of(&token),
            });
        }
        let belief_publisher = config.beliefs_topic.as_ref().map(|topic| {
            let token = entities.add(EntityKind::Publisher, topic, &typehash::GOAL_BELIEF, Qos::ENDPOINT);
            Publisher { key: graph::data_key(domain, topic, &typehash::GOAL_BELIEF), gid: graph::gid_of(&token) }
        });
        let stats = Shared::default();
        let (in_tx, in_rx) = mpsc::channel(QUEUE);
        let (subscribers, pose_subscribers) = subscribe_robots(&session, config, &mut entities, &in_tx, &stats).await?;
        let graph_watch = watch_graph(&session, domain, in_tx, stats.clone()).await?;
        let tokens = entities.tokens;
        let declared = declare_tokens(&session, &tokens).await?;
        let (out, out_rx) = mpsc::channel(QUEUE);
        tokio::spawn(send_task(
            session.clone(),
            publishers,
            belief_publisher,
            config.attachment,
            out_rx,
            stats.clone(),
        ));
        let receiver = Receiver {
            ids: config.robots.iter().map(|r| r.id.clone()).collect(),
            levels: config.robots.iter().map(|r| r.level.clone().unwrap_or_default()).collect(),
            pose_topics: config.robots.iter().map(|r| r.pose_topic.clone()).collect(),
            pose_publishers: vec![Default::default(); config.robots.len()],
            has_available_topic: config.robots.iter().map(|r| r.available_topic.is_some()).collect(),
            state: vec![RobotState::default(); config.robots.len()],
            inputs,
            stats: stats.clone(),
        };
        for robot in &config.robots {
            receiver.send(AdapterInput::RobotLease { robot_id: robot.id.clone(), lease_s: config.robot_timeout_s });
        }
        tokio::spawn(receiver.run(in_rx));
        info!(zid = identity.zid, robots = config.robots.len(), domain, "ROS 2 adapter started (node /foresight)");
        Ok(Ros2Adapter {
            robots,
            beliefs: config.beliefs_topic.is_some(),
            out,
            stats,
            node_stats,
            identity,
            tokens,
            _declared: declared,
            _subscribers: subscribers,
            _pose_subscribers: pose_subscribers,
            _graph: graph_watch,
        })
    }

    pub fn stats(&self) -> Ros2Stats {
        self.stats.snapshot()
    }

    /// The node as the ROS graph sees it.
    pub fn identity(&self) -> &NodeIdentity {
        &self.identity
    }

    /// The liveliness tokens declared: the node's first.
    pub fn tokens(&self) -> &[String] {
        &self.tokens
    }

    fn send(&self, out: Out) -> bool {
        if self.out.try_send(out).is_err() {
            self.stats.count(|s| s.send_dropped += 1);
            return false;
        }
        true
    }
}

fn time_of(t: Option<&prost_types::Timestamp>) -> Time {
    t.map_or_else(Time::default, |t| Time {
        sec: t.seconds.clamp(0, i64::from(i32::MAX)) as i32,
        nanosec: t.nanos as u32,
    })
}

/// The `PoseStamped` of a placement: the placement's stamp, frame `map`, z = 0, the
/// target's heading as a rotation about +z.
pub fn wait_pose(p: &proto::Placement) -> PoseStamped {
    let target = p.target.unwrap_or_default();
    PoseStamped {
        header: Header { stamp: time_of(p.stamp.as_ref()), frame_id: "map".into() },
        pose: Pose {
            position: Point { x: target.x, y: target.y, z: 0.0 },
            orientation: Quaternion::from_yaw(target.theta),
        },
    }
}

/// The `foresight_msgs/msg/GoalBelief` of a belief.
pub(crate) fn goal_belief(b: &proto::GoalBelief) -> msgs::GoalBelief {
    let pose = b.person_pose.unwrap_or_default();
    msgs::GoalBelief {
        header: Header { stamp: time_of(b.stamp.as_ref()), frame_id: "map".into() },
        person_id: b.person_id.clone(),
        person_pose: msgs::Pose2D { x: pose.x, y: pose.y, theta: pose.theta },
        has_last_region: b.last_region_id.is_some(),
        last_region_id: b.last_region_id.unwrap_or(0),
        region_ids: b.regions.iter().map(|r| r.region_id).collect(),
        probabilities: b.regions.iter().map(|r| r.probability).collect(),
        level: b.level.clone(),
    }
}

impl Adapter for Ros2Adapter {
    fn name(&self) -> &str {
        "ros2"
    }

    fn publish(&mut self, round: &PublishedRound<'_>) {
        let (mut placements, mut beliefs) = (0, 0);
        for p in round.placements {
            if let Some(&i) = self.robots.get(&p.robot_id) {
                placements += u64::from(self.send(Out::Placement(i, msgs::encode(&wait_pose(p)))));
            }
        }
        if self.beliefs {
            for b in round.beliefs {
                beliefs += u64::from(self.send(Out::Belief(msgs::encode(&goal_belief(b)))));
            }
        }
        self.stats.count(|s| {
            s.placements_sent += placements;
            s.beliefs_sent += beliefs;
        });
        if let Some(node) = &self.node_stats {
            node.report("ros2", serde_json::to_value(self.stats()).unwrap_or_default());
        }
    }
}

fn now_ns() -> i64 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos() as i64)
}

async fn send_task(
    session: zenoh::Session,
    placements: Vec<Publisher>,
    beliefs: Option<Publisher>,
    format: graph::AttachmentFormat,
    mut rx: mpsc::Receiver<Out>,
    stats: Shared,
) {
    let mut sequences = vec![0i64; placements.len() + 1];
    while let Some(out) = rx.recv().await {
        let (index, publisher, payload) = match out {
            Out::Placement(i, payload) => (i, &placements[i], payload),
            Out::Belief(payload) => match &beliefs {
                Some(b) => (placements.len(), b, payload),
                None => continue,
            },
        };
        sequences[index] += 1;
        let attachment = graph::attachment(format, sequences[index], now_ns(), &publisher.gid);
        if let Err(e) = session.put(&publisher.key, payload).attachment(attachment).await {
            stats.count(|s| s.publish_failed += 1);
            warn!(key = publisher.key, "ROS 2 put failed: {e}");
        }
    }
}

#[derive(Debug, Clone, Default)]
struct RobotState {
    last: Option<proto::RobotState>,
    available: bool,
}

struct Receiver {
    ids: Vec<String>,
    /// Per robot, the level its states name (`[[ros2.robot]] level`; empty: the site's).
    levels: Vec<String>,
    pose_topics: Vec<String>,
    /// Per robot, the liveliness tokens of the publishers of its pose topic.
    pose_publishers: Vec<std::collections::BTreeSet<String>>,
    has_available_topic: Vec<bool>,
    state: Vec<RobotState>,
    inputs: AdapterInputs,
    stats: Shared,
}

impl Receiver {
    async fn run(mut self, mut rx: mpsc::Receiver<In>) {
        while let Some(input) = rx.recv().await {
            match input {
                In::Pose(i, bytes) => self.on_pose(i, &bytes),
                In::Available(i, bytes) => self.on_available(i, &bytes),
                In::Graph(token, put) => self.on_graph(token, put),
            }
            if self.inputs.is_closed() {
                debug!("the node stopped: ROS 2 receiver ends");
                return;
            }
        }
    }

    fn send(&self, input: AdapterInput) {
        if self.inputs.try_send(input).is_err() {
            self.stats.count(|s| s.queue_full += 1);
        }
    }

    fn available(&self, i: usize) -> bool {
        !self.has_available_topic[i] || self.state[i].available
    }

    fn on_pose(&mut self, i: usize, bytes: &[u8]) {
        let m: msgs::PoseWithCovarianceStamped = match msgs::decode(bytes) {
            Ok(m) => m,
            Err(e) => {
                debug!(robot = self.ids[i], "ROS 2 pose dropped: {e}");
                self.stats.count(|s| s.decode_failed += 1);
                return;
            }
        };
        let p = m.pose.pose;
        let state = proto::RobotState {
            stamp: Some(stamp_to_proto(foresight_adapter::wall_clock())),
            robot_id: self.ids[i].clone(),
            pose: Some(proto::Pose2D { x: p.position.x, y: p.position.y, theta: p.orientation.yaw() }),
            available: self.available(i),
            // `amcl_pose` names no level: the configured one, else the site's.
            level: self.levels[i].clone(),
        };
        if let Err(e) = InputMessage::RobotState(state.clone()).validate() {
            debug!(robot = self.ids[i], "ROS 2 pose dropped: {e}");
            self.stats.count(|s| s.invalid += 1);
            return;
        }
        self.stats.count(|s| s.poses += 1);
        self.state[i].last = Some(state.clone());
        self.send(AdapterInput::Message(InputMessage::RobotState(state)));
    }

    fn on_available(&mut self, i: usize, bytes: &[u8]) {
        let m: msgs::Bool = match msgs::decode(bytes) {
            Ok(m) => m,
            Err(e) => {
                debug!(robot = self.ids[i], "ROS 2 availability dropped: {e}");
                self.stats.count(|s| s.decode_failed += 1);
                return;
            }
        };
        self.stats.count(|s| s.availability += 1);
        self.state[i].available = m.data;
        // The newest pose again, with the new availability (same stamp: not stale).
        if let Some(mut last) = self.state[i].last.clone() {
            last.available = m.data;
            self.state[i].last = Some(last.clone());
            self.send(AdapterInput::Message(InputMessage::RobotState(last)));
        }
    }

    /// A publisher of a robot's pose topic came or went: the robot's liveliness, to the
    /// node, is whether any is left.
    fn on_graph(&mut self, token: String, put: bool) {
        let Some(topic) = graph::publisher_topic(&token) else { return };
        for i in 0..self.pose_topics.len() {
            if self.pose_topics[i] != topic {
                continue;
            }
            let was = !self.pose_publishers[i].is_empty();
            if put {
                self.pose_publishers[i].insert(token.clone());
            } else {
                self.pose_publishers[i].remove(&token);
            }
            let alive = !self.pose_publishers[i].is_empty();
            if was != alive {
                info!(robot = self.ids[i], "ROS 2 robot's pose publisher {}", if alive { "appeared" } else { "left" });
                self.send(AdapterInput::RobotAlive { robot_id: self.ids[i].clone(), alive });
            }
        }
    }
}
