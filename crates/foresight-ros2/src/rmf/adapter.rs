//! The Open-RMF adapter: an RMF deployment's robots on foresight, with no per-robot
//! configuration. A ROS 2 node `/foresight_rmf` on rmw_zenoh:
//!
//! - **In**: `rmf_fleet_msgs/FleetState` on `fleet_states` (every fleet adapter's robots:
//!   name, level, pose, mode, task). Each robot of a configured fleet on foresight's level
//!   becomes robot `<fleet>.<robot>`, stamped with the time its state arrived, available as
//!   `robot_available` says. A robot is present while its fleet's states name it within
//!   `robot_timeout_s` (its lease, declared when it first appears; the engine decides), and
//!   gone at once when it is seen on another level.
//! - **Out**: each placement of such a robot as RMF tasks (`Dispatcher`'s rules):
//!   `rmf_task_msgs/ApiRequest` on `task_api_requests`, reliable and transient local as
//!   RMF's own requesters publish it (rmw_zenoh: an AdvancedPublisher with a cache of one
//!   sample, publisher detection and sporadic heartbeats), each sample with rmw_zenoh's
//!   attachment. The answers (`ApiResponse` on `task_api_responses`) tell which tasks RMF
//!   booked and under which id, so that a replaced task is cancelled.
//!
//! The JSON validates against the schemas of open-rmf's `rmf_api_msgs` and of
//! `rmf_fleet_adapter` (`compose`, `go_to_place`, `place`), as the integration test checks
//! with Python's `jsonschema` and a simulated RMF fleet.

use super::msgs::{ApiRequest, ApiResponse, FleetState, RobotState};
use super::tasks::{robot_available, Answer, Dispatcher, Request};
use super::RmfConfig;
use crate::adapter::{declare_tokens, ros_session, zenoh_error, Ros2StartError};
use crate::graph::{self, EntityKind, NodeIdentity, Qos};
use crate::msgs;
use crate::typehash;
use foresight_adapter::{Adapter, AdapterInput, AdapterInputs, InputMessage, PublishedRound, ReportSink};
use foresight_wire::{proto, stamp_to_proto, SiteLevels};
use std::collections::BTreeMap;
use std::time::Duration;
use tokio::sync::mpsc;
use tracing::{debug, info, warn};
use zenoh_ext::{AdvancedPublisherBuilderExt, CacheConfig, MissDetectionConfig};

/// What the adapter counted.
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize)]
pub struct RmfStats {
    pub fleet_states: u64,
    /// Robot states taken (one per robot per fleet state).
    pub robot_states: u64,
    /// Payloads that are not CDR of the topic's type.
    pub decode_failed: u64,
    /// Robot states of fleets not configured.
    pub other_fleet: u64,
    /// Robot states on another level than foresight's map.
    pub other_level: u64,
    /// Robots whose names make no foresight id, or whose pose is not finite.
    pub invalid: u64,
    pub tasks_sent: u64,
    pub cancels_sent: u64,
    pub tasks_accepted: u64,
    pub tasks_refused: u64,
    pub cancels_refused: u64,
    /// Answers to foresight's requests that are not the JSON RMF's schemas say.
    pub answers_malformed: u64,
    /// Inputs dropped because a queue was full.
    pub queue_full: u64,
    /// Puts that Zenoh refused.
    pub publish_failed: u64,
    /// Placements on a level that has no waypoint (a whole building whose level names
    /// are not RMF's): no task can be sent.
    pub placements_without_waypoint: u64,
}

type Shared = foresight_adapter::Counters<RmfStats>;

enum Work {
    FleetState(Vec<u8>),
    Answer(Vec<u8>),
    Round(f64, Vec<proto::Placement>),
}

/// The adapter's handle on the node's loop (`publish` only queues).
pub struct RmfAdapter {
    work: mpsc::Sender<Work>,
    stats: Shared,
    node_stats: Option<ReportSink>,
    tokens: Vec<String>,
    _declared: Vec<zenoh::liveliness::LivelinessToken>,
    _subscribers: Vec<zenoh::pubsub::Subscriber<()>>,
}

const QUEUE: usize = 4096;

impl RmfAdapter {
    /// Declares node `/foresight_rmf`, its publisher and subscribers, on `node_session` or,
    /// when `[rmf] connect` is given, on a client session of its own to that router.
    /// `site` is the node's levels: with several (a whole building), RMF's level names are
    /// the site's, so a robot's state names its RMF level and a placement's level picks the
    /// waypoint's; with one, the site's level is `[rmf] level`'s (robots elsewhere are gone).
    pub async fn start(
        config: &RmfConfig,
        node_session: &zenoh::Session,
        inputs: AdapterInputs,
        node_stats: Option<ReportSink>,
        site: &SiteLevels,
    ) -> Result<RmfAdapter, Ros2StartError> {
        let session = ros_session(&config.connect, node_session).await?;
        let identity = NodeIdentity::root(config.domain_id, session.zid().to_string(), "foresight_rmf");
        let domain = config.domain_id;
        // RMF's requesters: reliable, transient local, keep last 1 (rmf_demos_tasks); the
        // answers as RMF's fleet adapter publishes them: reliable, transient local, 100.
        let requests_qos = Qos { reliability: 1, durability: 1, history: 1, depth: 1 };
        let answers_qos = Qos { reliability: 1, durability: 1, history: 1, depth: 100 };
        let endpoints = [
            (EntityKind::Subscriber, &config.fleet_states_topic, &typehash::RMF_FLEET_STATE, Qos::ENDPOINT),
            (EntityKind::Publisher, &config.task_api_requests_topic, &typehash::RMF_API_REQUEST, requests_qos),
            (EntityKind::Subscriber, &config.task_api_responses_topic, &typehash::RMF_API_RESPONSE, answers_qos),
        ];
        let mut tokens = vec![identity.token(0, EntityKind::Node, None)];
        for (i, (kind, topic, ty, qos)) in endpoints.iter().enumerate() {
            tokens.push(identity.token(i as u64 + 1, *kind, Some((topic, ty, *qos))));
        }
        let gid = graph::gid_of(&tokens[2]);
        let stats = Shared::default();
        let (work_tx, work_rx) = mpsc::channel(QUEUE);
        let mut subscribers = Vec::new();
        for (topic, ty, answers) in [
            (&config.fleet_states_topic, &typehash::RMF_FLEET_STATE, false),
            (&config.task_api_responses_topic, &typehash::RMF_API_RESPONSE, true),
        ] {
            let key = graph::data_key(domain, topic, ty);
            let (tx, st) = (work_tx.clone(), stats.clone());
            let sub = session
                .declare_subscriber(&key)
                .callback(move |sample: zenoh::sample::Sample| {
                    let bytes = sample.payload().to_bytes().into_owned();
                    let work = if answers { Work::Answer(bytes) } else { Work::FleetState(bytes) };
                    if tx.try_send(work).is_err() {
                        st.count(|s| s.queue_full += 1);
                    }
                })
                .await
                .map_err(zenoh_error(format!("subscribing to {key}")))?;
            subscribers.push(sub);
        }
        let key = graph::data_key(domain, &config.task_api_requests_topic, &typehash::RMF_API_REQUEST);
        let publisher = session
            .declare_publisher(key.clone())
            .cache(CacheConfig::default().max_samples(requests_qos.depth as usize))
            .sample_miss_detection(MissDetectionConfig::default().sporadic_heartbeat(Duration::from_secs(1)))
            .publisher_detection()
            .await
            .map_err(zenoh_error(format!("publishing on {key}")))?;
        let declared = declare_tokens(&session, &tokens).await?;
        let worker = Worker {
            config: config.clone(),
            dispatcher: Dispatcher::new(config.policy.clone(), config.waypoints.clone(), &identity.zid),
            robots: BTreeMap::new(),
            levels_named: site.count() > 1,
            publisher,
            gid,
            sequence: 0,
            inputs,
            stats: stats.clone(),
        };
        tokio::spawn(worker.run(work_rx));
        info!(zid = identity.zid, domain, fleets = ?config.fleets, "Open-RMF adapter started (node /foresight_rmf)");
        Ok(RmfAdapter { work: work_tx, stats, node_stats, tokens, _declared: declared, _subscribers: subscribers })
    }

    pub fn stats(&self) -> RmfStats {
        self.stats.snapshot()
    }

    /// The liveliness tokens declared: the node's first.
    pub fn tokens(&self) -> &[String] {
        &self.tokens
    }
}

impl Adapter for RmfAdapter {
    fn name(&self) -> &str {
        "rmf"
    }

    fn publish(&mut self, round: &PublishedRound<'_>) {
        // Only robots named `<fleet>.<robot>` can be RMF's; the worker knows which are.
        let placements: Vec<proto::Placement> =
            round.placements.iter().filter(|p| p.robot_id.contains('.')).cloned().collect();
        if !placements.is_empty() && self.work.try_send(Work::Round(round.now, placements)).is_err() {
            self.stats.count(|s| s.queue_full += 1);
        }
        if let Some(node) = &self.node_stats {
            node.report("rmf", serde_json::to_value(self.stats()).unwrap_or_default());
        }
    }
}

/// The level an RMF robot's state names: on a site of several levels its RMF level (the
/// building's names); on one level, empty, the site's (which RMF levels reach foresight's
/// map is `[rmf] level`'s, so that RMF's level names and the building file's need not be
/// the same).
fn state_level(levels_named: bool, rmf_level: &str) -> &str {
    if levels_named {
        rmf_level
    } else {
        ""
    }
}

struct Worker {
    config: RmfConfig,
    dispatcher: Dispatcher,
    /// Robots announced to the node (`RobotLease`), by foresight id: when each was last seen
    /// (the adapter forgets a robot silent for `robot_timeout_s`; its presence is the
    /// engine's to decide).
    robots: BTreeMap<String, f64>,
    /// The site has several levels, named as RMF names them ([`RmfAdapter::start`]).
    levels_named: bool,
    publisher: zenoh_ext::AdvancedPublisher<'static>,
    gid: [u8; 16],
    sequence: i64,
    inputs: AdapterInputs,
    stats: Shared,
}

impl Worker {
    async fn run(mut self, mut rx: mpsc::Receiver<Work>) {
        let mut tick = tokio::time::interval(Duration::from_millis(250));
        loop {
            tokio::select! {
                work = rx.recv() => match work {
                    Some(Work::FleetState(bytes)) => self.on_fleet_state(&bytes),
                    Some(Work::Answer(bytes)) => self.on_answer(&bytes),
                    Some(Work::Round(now, placements)) => self.on_round(now, &placements).await,
                    None => return,
                },
                _ = tick.tick() => self.expire(foresight_adapter::wall_clock()),
            }
            if self.inputs.is_closed() {
                debug!("the node stopped: RMF worker ends");
                return;
            }
        }
    }

    fn send(&self, input: AdapterInput) {
        if self.inputs.try_send(input).is_err() {
            self.stats.count(|s| s.queue_full += 1);
        }
    }

    /// The robot left (another level): its lease ends, and its presence with it, at once.
    fn gone(&mut self, id: &str, why: &str) {
        if self.robots.remove(id).is_some() {
            info!(robot = id, "RMF robot gone ({why})");
            self.send(AdapterInput::RobotLease { robot_id: id.to_owned(), lease_s: 0.0 });
        }
    }

    fn on_fleet_state(&mut self, bytes: &[u8]) {
        let fleet: FleetState = match msgs::decode(bytes) {
            Ok(m) => m,
            Err(e) => {
                debug!("RMF fleet state dropped: {e}");
                self.stats.count(|s| s.decode_failed += 1);
                return;
            }
        };
        self.stats.count(|s| s.fleet_states += 1);
        if !self.config.fleets.is_empty() && !self.config.fleets.contains(&fleet.name) {
            self.stats.count(|s| s.other_fleet += fleet.robots.len() as u64);
            return;
        }
        let now = foresight_adapter::wall_clock();
        for robot in &fleet.robots {
            self.on_robot(now, &fleet.name, robot);
        }
    }

    fn on_robot(&mut self, now: f64, fleet: &str, robot: &RobotState) {
        let id = format!("{fleet}.{}", robot.name);
        if !foresight_core::tracking::is_key_chunk(&robot.name) {
            debug!(robot = robot.name, fleet, "RMF robot name makes no foresight id: dropped");
            self.stats.count(|s| s.invalid += 1);
            return;
        }
        if self.config.policy.level.as_ref().is_some_and(|l| *l != robot.location.level_name) {
            self.stats.count(|s| s.other_level += 1);
            self.gone(&id, "on another level");
            return;
        }
        self.dispatcher.robot_state(&id, fleet, robot);
        let available = robot_available(robot, self.dispatcher.task_of(&id), self.config.policy.min_battery_percent);
        let l = &robot.location;
        let state = proto::RobotState {
            stamp: Some(stamp_to_proto(now)),
            robot_id: id.clone(),
            pose: Some(proto::Pose2D { x: f64::from(l.x), y: f64::from(l.y), theta: f64::from(l.yaw) }),
            available,
            level: state_level(self.levels_named, &l.level_name).to_owned(),
        };
        if let Err(e) = InputMessage::RobotState(state.clone()).validate() {
            debug!(robot = id, "RMF robot state dropped: {e}");
            self.stats.count(|s| s.invalid += 1);
            return;
        }
        self.stats.count(|s| s.robot_states += 1);
        if self.robots.insert(id.clone(), now).is_none() {
            info!(robot = id, level = l.level_name, "RMF robot appeared");
            self.send(AdapterInput::RobotLease { robot_id: id, lease_s: self.config.robot_timeout_s });
        }
        self.send(AdapterInput::Message(InputMessage::RobotState(state)));
    }

    async fn on_round(&mut self, now: f64, placements: &[proto::Placement]) {
        for p in placements {
            if !self.robots.contains_key(&p.robot_id) {
                continue;
            }
            let target = p.target.unwrap_or_default();
            if self.levels_named && self.config.waypoints.nearest(Some(&p.level), target.x, target.y).is_none() {
                debug!(robot = p.robot_id, level = p.level, "no RMF waypoint on the placement's level: no task");
                self.stats.count(|s| s.placements_without_waypoint += 1);
                continue;
            }
            let requests = match self.levels_named {
                true => {
                    self.dispatcher.placement_on(now, &p.robot_id, Some(&p.level), (target.x, target.y, target.theta))
                }
                false => self.dispatcher.placement(now, &p.robot_id, target.x, target.y, target.theta),
            };
            for request in requests {
                self.put(&request).await;
            }
        }
    }

    async fn put(&mut self, request: &Request) {
        let message = ApiRequest { json_msg: request.json().to_owned(), request_id: request.request_id().to_owned() };
        self.sequence += 1;
        let attachment = graph::attachment(
            self.config.attachment,
            self.sequence,
            (foresight_adapter::wall_clock() * 1e9) as i64,
            &self.gid,
        );
        match self.publisher.put(msgs::encode(&message)).attachment(attachment).await {
            Ok(()) => match request {
                Request::Task { robot_id, waypoint, request_id, .. } => {
                    info!(robot = robot_id, waypoint, request_id, "RMF task requested");
                    self.stats.count(|s| s.tasks_sent += 1);
                }
                Request::Cancel { robot_id, task_id, .. } => {
                    info!(robot = robot_id, task_id, "RMF task cancelled (replaced)");
                    self.stats.count(|s| s.cancels_sent += 1);
                }
            },
            Err(e) => {
                warn!(request = request.request_id(), "RMF request put failed: {e}");
                self.stats.count(|s| s.publish_failed += 1);
            }
        }
    }

    fn on_answer(&mut self, bytes: &[u8]) {
        let answer: ApiResponse = match msgs::decode(bytes) {
            Ok(m) => m,
            Err(e) => {
                debug!("RMF task API answer dropped: {e}");
                self.stats.count(|s| s.decode_failed += 1);
                return;
            }
        };
        match self.dispatcher.answer(foresight_adapter::wall_clock(), &answer.request_id, answer.kind, &answer.json_msg)
        {
            Answer::TaskAccepted { robot_id, task_id } => {
                info!(robot = robot_id, task_id, "RMF booked the task");
                self.stats.count(|s| s.tasks_accepted += 1);
            }
            Answer::TaskRefused { robot_id, errors } => {
                warn!(robot = robot_id, errors, "RMF refused the task");
                self.stats.count(|s| s.tasks_refused += 1);
            }
            Answer::Cancelled { robot_id, task_id } => debug!(robot = robot_id, task_id, "RMF cancelled the task"),
            Answer::CancelRefused { robot_id, task_id, errors } => {
                warn!(robot = robot_id, task_id, errors, "RMF refused to cancel the task");
                self.stats.count(|s| s.cancels_refused += 1);
            }
            Answer::Acknowledged | Answer::NotOurs => {}
            Answer::Malformed { request_id, reason } => {
                warn!(request_id, "RMF's answer is not what its schema says: {reason}");
                self.stats.count(|s| s.answers_malformed += 1);
            }
        }
    }

    /// Forgets the robots its fleets' states have left out for `robot_timeout_s` (the
    /// engine's lease has ended their presence by then).
    fn expire(&mut self, now: f64) {
        let timeout = self.config.robot_timeout_s;
        self.robots.retain(|id, seen| {
            let keep = now - *seen <= timeout;
            if !keep {
                debug!(robot = id, "RMF robot forgotten (absent from its fleet's states)");
            }
            keep
        });
    }
}
