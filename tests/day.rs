//! `foresight day` over the real node: the same short day driven through a predictor on
//! loopback (detections, interactions and robot states put on its Zenoh keys, rounds
//! requested through its adapter inputs, placements read back from Zenoh) gives the same
//! arrivals, latencies and robot metres as the in-process engine.

use crate::node::harness::{endpoint, free_port, inputs_routed, keys, put, session, settle, within, SITE};
use foresight::adapter::{Adapter, AdapterInput, AdapterInputs, InputMessage, PublishedRound};
use foresight::core::building::Building;
use foresight::core::filter::BeliefMethod;
use foresight::core::model::TransitionCounts;
use foresight::core::tracking::{InteractionTarget, Observation, Stamp};
use foresight::engine::PlacementObjective;
use foresight::eval::behaviour::Behaviour;
use foresight::node::Rounds;
use foresight::node::{Mode, NodeParams, NodeSettings, Predictor, StatsHandle, ZenohSettings};
use foresight::proto;
use foresight::wire::{stamp_from_proto, stamp_to_proto};
use foresight_day::sim::latency_objective;
use foresight_day::{days, run, run_service, Day, DaySettings, EngineService, Outcome, Policy, Service};
use nalgebra::Point2;
use std::sync::{mpsc, Arc};
use std::time::{Duration, Instant};
use zenoh::handlers::FifoChannelHandler;
use zenoh::pubsub::Subscriber;
use zenoh::sample::Sample;

/// Tells the test each round's time and how many placements it put out.
struct RoundDone(mpsc::Sender<(Stamp, usize)>);

impl Adapter for RoundDone {
    fn name(&self) -> &str {
        "day-test"
    }
    fn publish(&mut self, round: &PublishedRound<'_>) {
        let _ = self.0.send((round.now, round.placements.len()));
    }
}

/// The day's service side, over Zenoh (called from a blocking thread).
struct NodeService {
    rt: tokio::runtime::Handle,
    client: zenoh::Session,
    inputs: AdapterInputs,
    stats: StatsHandle,
    placements: Subscriber<FifoChannelHandler<Sample>>,
    rounds: mpsc::Receiver<(Stamp, usize)>,
    route: Route,
    /// Inputs sent so far, and robots announced.
    sent: u64,
    robots: usize,
    tokens: Vec<zenoh::liveliness::LivelinessToken>,
}

const WAIT: Duration = Duration::from_secs(10);

impl NodeService {
    /// Polls the node's counters until `pred` holds (bounded).
    fn wait_for(&self, what: &str, pred: impl Fn(&foresight::node::NodeStats) -> bool) {
        let start = Instant::now();
        while !pred(&self.stats.snapshot()) {
            assert!(start.elapsed() < WAIT, "timed out waiting for {what}: {:?}", self.stats.snapshot());
            std::thread::sleep(Duration::from_millis(1));
        }
    }
}

/// How the day's inputs reach the node.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Route {
    /// Put on the site's Zenoh keys, robots announced by liveliness tokens.
    Zenoh,
    /// Through the node's adapter inputs, robots announced by their leases, as the ROS 2
    /// and LCM adapters feed it.
    Adapter,
}

/// An observation of the day as the input message a camera host or robot sends.
fn input_message(observation: Observation) -> InputMessage {
    match observation {
        Observation::Detection(d) => InputMessage::Detection(proto::PersonDetection {
            stamp: Some(stamp_to_proto(d.stamp)),
            sensor_id: d.sensor_id,
            sensor_pose: Some(d.sensor_pose.into()),
            person_id: d.person_id,
            bearing: d.bearing,
            range: d.range,
            body_yaw: d.body_yaw,
            confidence: d.confidence,
            level: String::new(),
        }),
        Observation::Interaction(i) => {
            let InteractionTarget::Object(object_id) = i.target else { panic!("the day names objects") };
            InputMessage::Interaction(proto::Interaction {
                stamp: Some(stamp_to_proto(i.stamp)),
                sensor_id: i.sensor_id,
                person_id: i.person_id,
                object_id,
                object_class: String::new(),
                position: None,
                level: String::new(),
            })
        }
        Observation::Robot(r) => InputMessage::RobotState(proto::RobotState {
            stamp: Some(stamp_to_proto(r.stamp)),
            robot_id: r.robot_id,
            pose: Some(r.pose.into()),
            available: r.available,
            level: String::new(),
        }),
        Observation::Range(_) => panic!("the day sends no range readings"),
    }
}

impl Service for NodeService {
    fn observe(&mut self, observation: Observation) {
        let message = input_message(observation);
        self.sent += 1;
        if self.route == Route::Adapter {
            self.inputs.blocking_send(AdapterInput::Message(message)).unwrap();
            return;
        }
        let key = message.key(&keys());
        self.rt.block_on(async {
            match &message {
                InputMessage::Detection(m) => put(&self.client, key, m).await,
                InputMessage::Interaction(m) => put(&self.client, key, m).await,
                InputMessage::RobotState(m) => put(&self.client, key, m).await,
                InputMessage::Range(m) => put(&self.client, key, m).await,
            }
        });
    }

    fn robot_alive(&mut self, robot_id: &str) {
        self.robots += 1;
        if self.route == Route::Adapter {
            // As the ROS 2 and LCM adapters announce their robots: a lease, no token (the
            // receive times are the wall clock's, later than the day's virtual rounds, so
            // the lease holds all day).
            let input = AdapterInput::RobotLease { robot_id: robot_id.to_owned(), lease_s: 30.0 };
            self.inputs.blocking_send(input).unwrap();
            return;
        }
        let token = self
            .rt
            .block_on(within(5.0, "robot token", self.client.liveliness().declare_token(keys().robot_alive(robot_id))))
            .unwrap();
        self.tokens.push(token);
    }

    fn round(&mut self, now: Stamp) -> Vec<(String, Point2<f64>)> {
        // Adapter inputs and the round request share one queue: the node takes the inputs
        // first. Zenoh's inputs come by another path: wait until the node has them all.
        if self.route == Route::Zenoh {
            let (sent, live) = (self.sent, self.robots);
            self.wait_for("every input taken", |s| {
                s.detections.received + s.interactions.received + s.robot_states.received == sent
                    && s.robots_live == live
            });
        }
        self.inputs.blocking_send(AdapterInput::Round { now }).unwrap();
        let (at, count) = self.rounds.recv_timeout(WAIT).expect("the round ran");
        assert_eq!(at, now);
        let mut out = Vec::with_capacity(count);
        while out.len() < count {
            let sample = self.placements.recv_timeout(WAIT).unwrap().expect("a placement");
            let p: proto::Placement = foresight::node::codec::decode_bytes(&sample.payload().to_bytes()).unwrap();
            assert_eq!(stamp_from_proto(p.stamp.as_ref().unwrap()), now);
            let target = p.target.unwrap();
            out.push((p.robot_id, Point2::new(target.x, target.y)));
        }
        out
    }
}

/// The short day of the tests below: two people, two robots, a minute in the test room.
fn short_day() -> Day {
    let scenario = std::sync::Arc::try_unwrap(crate::node::harness::room()).unwrap_or_else(|_| panic!("one owner"));
    short_day_in(scenario)
}

/// The short day in `scenario` (the test room, or one built alike from files).
pub fn short_day_in(scenario: foresight::core::scenario::Scenario) -> Day {
    let mut counts = TransitionCounts::new();
    for a in ["bed", "refrigerator", "sofa", "table"] {
        for b in ["bed", "refrigerator", "sofa", "table"] {
            if a != b {
                counts.add(a, b, 2);
            }
        }
    }
    let settings =
        DaySettings { people: 2, robots: 2, duration_s: 60.0, dwell_s: (5.0, 12.0), seed: 4, ..DaySettings::default() };
    days(scenario, &Behaviour::new(&counts), &[settings]).unwrap().pop().unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_short_day_over_zenoh_gives_the_in_process_figures() {
    let day = short_day();
    let expected = run(&day, Policy::Paper);
    // The paper's policy: its belief, placed by Eq. 9 (the service's default is the latency
    // objective, which the next test runs).
    let params = NodeParams { objective: PlacementObjective::Eq9, ..NodeParams::default() };
    day_over_zenoh(day, expected, params, |_| {}).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_short_day_with_the_latency_objective_over_zenoh_gives_the_in_process_figures() {
    let day = short_day();
    let method = BeliefMethod::Filter(day.settings.filter);
    let objective = PlacementObjective::Latency(latency_objective(&day));
    let expected = run_service(&day, &mut EngineService::with_objective(&day, method, objective));
    day_over_zenoh(day, expected, NodeParams { method, objective, ..NodeParams::default() }, |_| {}).await;
}

/// Drives `day` through a predictor with `params` on loopback and checks that it gives
/// `expected`, the in-process figures; `setup` sees the predictor before it runs (to add
/// input taps and adapters, a recorder's).
pub async fn day_over_zenoh(day: Day, expected: Outcome, params: NodeParams, setup: impl FnOnce(&mut Predictor)) {
    day_through_node(day, expected, params, Route::Zenoh, setup).await;
}

/// [`day_over_zenoh`], the inputs taking `route`.
pub async fn day_through_node(
    day: Day,
    expected: Outcome,
    params: NodeParams,
    route: Route,
    setup: impl FnOnce(&mut Predictor),
) {
    assert!(expected.arrivals.len() >= 3, "the day must have arrivals to compare: {expected:?}");
    let ep = endpoint(free_port());
    let mut params = NodeParams { rounds: Rounds::OnRequest, ..params };
    // The day runs in virtual time: its stamps are not near the receive time.
    params.tracker.stamp_window_s = f64::INFINITY;
    let settings = NodeSettings {
        site: SITE.into(),
        building: Arc::new(Building::single(day.scenario.clone())),
        zenoh: ZenohSettings::loopback(Mode::Peer, vec![ep.clone()], vec![]).to_zenoh().unwrap(),
        params,
    };
    let mut node = within(10.0, "predictor start", Predictor::start(settings)).await.unwrap();
    let (done_tx, done_rx) = mpsc::channel();
    node.add_adapter(Box::new(RoundDone(done_tx)));
    setup(&mut node);
    let (inputs, stats) = (node.adapter_inputs(), node.stats());
    let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
    let task = tokio::spawn(async move { node.run(async move { stopped.await.ok() }).await.unwrap() });
    let client = session(Mode::Peer, &ep).await;
    let placements = client.declare_subscriber(keys().placement("*")).await.unwrap();
    inputs_routed(&client).await;
    settle().await;
    let mut service = NodeService {
        rt: tokio::runtime::Handle::current(),
        client,
        inputs,
        stats,
        placements,
        rounds: done_rx,
        route,
        sent: 0,
        robots: 0,
        tokens: Vec::new(),
    };
    let (over_zenoh, service) = within(
        120.0,
        "the day over zenoh",
        tokio::task::spawn_blocking(move || (run_service(&day, &mut service), service)),
    )
    .await
    .unwrap();
    drop(service);
    let _ = stop.send(());
    within(10.0, "predictor shutdown", task).await.unwrap();
    assert_eq!(over_zenoh, expected);
}
