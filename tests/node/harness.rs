//! A predictor and its peers on loopback: free ports, multicast scouting off, every await
//! under a timeout. (Zenoh runs its own runtime, so `tokio::time::pause` cannot drive it:
//! the node's intervals are set short instead.)

use foresight::core::building::Building;
use foresight::core::geometry::Pose;
use foresight::core::scenario::Scenario;
use foresight::node::codec;
use foresight::node::Rounds;
use foresight::node::{Keys, Mode, NodeParams, NodeSettings, NodeStats, Predictor, StatsHandle, ZenohSettings};
use foresight::proto;
use foresight::wire::stamp_to_proto;
use std::sync::Arc;
use std::time::Duration;
use tokio::sync::oneshot;

pub const SITE: &str = "test";

/// Awaits `f` for at most `secs`, failing the test with `what` on timeout.
pub async fn within<T>(secs: f64, what: &str, f: impl std::future::IntoFuture<Output = T>) -> T {
    match tokio::time::timeout(Duration::from_secs_f64(secs), f).await {
        Ok(v) => v,
        Err(_) => panic!("timed out after {secs} s: {what}"),
    }
}

pub use foresight_testkit::free_port;

pub fn endpoint(port: u16) -> String {
    format!("tcp/127.0.0.1:{port}")
}

/// The tests' four-object room ([`foresight_testkit::room`]), shared.
pub fn room() -> Arc<Scenario> {
    Arc::new(foresight_testkit::room())
}

/// Node parameters for tests: fast rounds.
pub fn fast_params() -> NodeParams {
    let mut p = NodeParams { rounds: Rounds::Every(0.1), stats_interval_s: 1.0, ..NodeParams::default() };
    p.tracker.person_ttl_s = 30.0;
    p
}

/// A running predictor: its endpoint (when it listens), stats, and how to stop it.
pub struct Running {
    pub stats: StatsHandle,
    stop: Option<oneshot::Sender<()>>,
    task: Option<tokio::task::JoinHandle<NodeStats>>,
}

impl Running {
    /// Stops the node and returns its final counters.
    pub async fn stop(mut self) -> NodeStats {
        let _ = self.stop.take().unwrap().send(());
        within(10.0, "predictor shutdown", self.task.take().unwrap()).await.unwrap()
    }

    /// Waits until the counters satisfy `pred`.
    pub async fn wait_for(&self, secs: f64, what: &str, pred: impl Fn(&NodeStats) -> bool) -> NodeStats {
        within(secs, what, async {
            loop {
                let s = self.stats.snapshot();
                if pred(&s) {
                    return s;
                }
                tokio::time::sleep(Duration::from_millis(20)).await;
            }
        })
        .await
    }
}

/// Starts a predictor on `scenario` with the given Zenoh settings.
pub async fn start_predictor(scenario: Arc<Scenario>, zenoh: ZenohSettings, params: NodeParams) -> Running {
    start_predictor_with(scenario, zenoh.to_zenoh().unwrap(), params).await
}

/// Starts a predictor on `scenario` with this Zenoh config.
pub async fn start_predictor_with(scenario: Arc<Scenario>, zenoh: zenoh::Config, params: NodeParams) -> Running {
    start_predictor_from(NodeSettings {
        site: SITE.into(),
        building: Arc::new(Building::single(scenario)),
        zenoh,
        params,
    })
    .await
}

/// Starts a predictor with these settings.
pub async fn start_predictor_from(settings: NodeSettings) -> Running {
    start_predictor_within(settings, 10.0).await
}

/// [`start_predictor_from`], the start bounded by `secs` (a large building, or a partition
/// that waits for the other predictors' tables).
pub async fn start_predictor_within(settings: NodeSettings, secs: f64) -> Running {
    let node = within(secs, "predictor start", Predictor::start(settings)).await.unwrap();
    let stats = node.stats();
    let (tx, rx) = oneshot::channel::<()>();
    let task = tokio::spawn(async move { node.run(async move { rx.await.ok() }).await.unwrap() });
    Running { stats, stop: Some(tx), task: Some(task) }
}

/// A predictor in peer mode listening on a free loopback port; returns it and its endpoint.
pub async fn start_peer_predictor(scenario: Arc<Scenario>, params: NodeParams) -> (Running, String) {
    let ep = endpoint(free_port());
    let node = start_predictor(scenario, ZenohSettings::loopback(Mode::Peer, vec![ep.clone()], vec![]), params).await;
    (node, ep)
}

/// A peer node and a peer client session connected to it, declarations settled.
pub async fn peer_node_and_client(scenario: Arc<Scenario>, params: NodeParams) -> (Running, zenoh::Session) {
    let (node, ep) = start_peer_predictor(scenario, params).await;
    let client = session(Mode::Peer, &ep).await;
    inputs_routed(&client).await;
    settle().await;
    (node, client)
}

/// Waits (bounded) until what `client` puts on the node's input keys reaches a subscriber
/// (the node's): a put before the route exists is dropped by Zenoh, so a test that puts
/// inputs must not start before. Observed, not slept on.
pub async fn inputs_routed(client: &zenoh::Session) {
    let k = keys();
    for key in [k.detections("cam"), k.ranges("cam"), k.interactions("cam"), k.robot_state("r1")] {
        let publisher = within(5.0, "declare a publisher", client.declare_publisher(key.clone())).await.unwrap();
        within(60.0, &format!("a subscriber of {key}"), async {
            while !publisher.matching_status().await.unwrap().matching() {
                tokio::time::sleep(Duration::from_millis(10)).await;
            }
        })
        .await;
    }
}

/// A Zenoh router listening on `ep` (loopback, scouting off).
pub async fn router(ep: &str) -> zenoh::Session {
    let c = ZenohSettings::loopback(Mode::Router, vec![ep.to_owned()], vec![]).to_zenoh().unwrap();
    within(10.0, "router open", zenoh::open(c)).await.unwrap()
}

/// A session connecting to `ep`.
pub async fn session(mode: Mode, ep: &str) -> zenoh::Session {
    let config = ZenohSettings::loopback(mode, vec![], vec![ep.to_owned()]).to_zenoh().unwrap();
    within(10.0, "session open", zenoh::open(config)).await.unwrap()
}

/// Gives declarations a moment to propagate.
pub async fn settle() {
    tokio::time::sleep(Duration::from_millis(300)).await;
}

pub fn keys() -> Keys {
    Keys::new(SITE).unwrap()
}

pub async fn put<M: codec::Schema>(s: &zenoh::Session, key: String, m: &M) {
    within(5.0, "put", codec::put(s, &key, m)).await.unwrap();
}

/// A detection by a camera at the origin facing +x, placing `person` at `pose` (with depth
/// and body orientation).
pub fn detection(person: &str, stamp: f64, pose: Pose) -> proto::PersonDetection {
    proto::PersonDetection {
        stamp: Some(stamp_to_proto(stamp)),
        sensor_id: "cam".into(),
        sensor_pose: Some(proto::Pose2D { x: 0.0, y: 0.0, theta: 0.0 }),
        person_id: person.into(),
        bearing: pose.y.atan2(pose.x),
        range: Some(pose.x.hypot(pose.y)),
        body_yaw: Some(pose.theta),
        confidence: 1.0,
        level: String::new(),
    }
}

pub fn interaction(person: &str, stamp: f64, object_id: &str) -> proto::Interaction {
    proto::Interaction {
        stamp: Some(stamp_to_proto(stamp)),
        sensor_id: "cam".into(),
        person_id: person.into(),
        object_id: object_id.into(),
        object_class: String::new(),
        position: None,
        level: String::new(),
    }
}

/// Decodes every sample that is already queued.
pub fn drain<M: codec::Schema>(
    sub: &zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>,
) -> Vec<(String, M)> {
    let mut out = Vec::new();
    while let Ok(Some(s)) = sub.try_recv() {
        out.push((s.key_expr().to_string(), codec::decode_bytes::<M>(&s.payload().to_bytes()).unwrap()));
    }
    out
}
