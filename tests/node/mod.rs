//! The service end to end: several Zenoh sessions in one process on loopback.
mod cli;
pub(crate) mod harness;
mod levels;
mod partition;

use foresight::core::geometry::Pose;
use foresight::core::scenario::Scenario;
use foresight::demo::robot_sim::{run_robot, SimRobot};
use foresight::demo::synthetic::{walk_path, Walk};
use foresight::node::codec;
use foresight::node::{now, Mode, ZenohSettings};
use foresight::proto;
use harness::*;
use nalgebra::Point2;
use std::collections::BTreeMap;
use std::time::Duration;
use tokio::sync::oneshot;

/// Walks `person` from one object to another, reporting an interaction at the start and a
/// detection every `period` (`step_m` further each time). Returns the walk.
async fn walk(humans: &zenoh::Session, scenario: &Scenario, person: &str, from: &str, to: &str) -> Walk {
    walk_at(humans, scenario, person, from, to, Duration::from_millis(30)).await
}

/// [`walk`] with 0.15 m every `period`.
async fn walk_at(
    humans: &zenoh::Session,
    scenario: &Scenario,
    person: &str,
    from: &str,
    to: &str,
    period: Duration,
) -> Walk {
    let step_m = 0.15;
    let k = keys();
    let a = scenario.object(from).unwrap().1.center();
    let b = scenario.object(to).unwrap().1.center();
    let w = Walk::new(walk_path(scenario, a, b).unwrap());
    put(humans, k.interactions("cam"), &interaction(person, now(), from)).await;
    let mut s = 0.0;
    while s <= w.length() + step_m {
        put(humans, k.detections("cam"), &detection(person, now(), w.pose_at(s))).await;
        tokio::time::sleep(period).await;
        s += step_m;
    }
    w
}

/// The beliefs must favour the goal over the last part of the walk (the last 3 m) and carry
/// the last interaction's region.
fn check_beliefs(scenario: &Scenario, beliefs: &[(String, proto::GoalBelief)], from: &str, to: &str) {
    let goal = scenario.region_of_object(to).unwrap().0;
    let start = scenario.region_of_object(from).unwrap().0;
    let goal_at = scenario.object(to).unwrap().1.center();
    assert!(beliefs.len() >= 10, "only {} beliefs", beliefs.len());
    let mut late = 0;
    for (key, b) in beliefs {
        assert_eq!(key, &keys().belief(&b.person_id));
        assert_eq!(b.last_region_id, Some(start));
        assert_eq!(b.regions.len(), scenario.regions.len(), "every region in every belief");
        assert!(b.regions.windows(2).all(|w| w[0].probability >= w[1].probability), "sorted");
        let p = b.person_pose.unwrap();
        if nalgebra::distance(&Point2::new(p.x, p.y), &goal_at) <= 3.0 {
            late += 1;
            assert_eq!(b.regions[0].region_id, goal, "top region near the goal, at ({:.2}, {:.2})", p.x, p.y);
        }
    }
    assert!(late >= 3, "only {late} beliefs over the last 3 m");
}

type Sub = zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>;

async fn subscribe(s: &zenoh::Session, key: String) -> Sub {
    within(5.0, "subscribe", s.declare_subscriber(key)).await.unwrap()
}

/// A simulated robot on its own session; stop it to close the session.
struct RobotTask {
    stop: Option<oneshot::Sender<()>>,
    task: tokio::task::JoinHandle<()>,
}

impl RobotTask {
    async fn start(mode: Mode, ep: &str, id: &str, at: Pose) -> RobotTask {
        let s = session(mode, ep).await;
        let (tx, rx) = oneshot::channel::<()>();
        let robot = SimRobot::new(id, at);
        let task = tokio::spawn(async move {
            run_robot(&s, &keys(), robot, Duration::from_millis(100), rx, |_, _| {}).await.unwrap();
            s.close().await.unwrap();
        });
        RobotTask { stop: Some(tx), task }
    }
    async fn stop(mut self) {
        let _ = self.stop.take().unwrap().send(());
        within(10.0, "robot stop", self.task).await.unwrap();
    }
}

/// The latest placement per robot.
fn latest(placements: &[(String, proto::Placement)]) -> BTreeMap<String, proto::Placement> {
    placements.iter().map(|(_, p)| (p.robot_id.clone(), p.clone())).collect()
}

/// One person walking from the fridge to the sofa with two robots listening: beliefs end
/// on the goal, and the two robots are sent to different places.
async fn full_flow(node: &Running, mode: Mode, ep: &str) {
    let scenario = room();
    let humans = session(mode, ep).await;
    let watcher = session(mode, ep).await;
    let beliefs = subscribe(&watcher, keys().belief("*")).await;
    let placements = subscribe(&watcher, keys().placement("*")).await;
    let r1 = RobotTask::start(mode, ep, "r1", Pose::new(2.0, 4.0, 0.0)).await;
    let r2 = RobotTask::start(mode, ep, "r2", Pose::new(10.0, 4.0, 0.0)).await;
    node.wait_for(10.0, "two robots available", |s| s.robots_available == 2).await;
    settle().await;

    walk(&humans, &scenario, "p1", "fridge_1", "sofa_1").await;
    tokio::time::sleep(Duration::from_millis(300)).await;

    check_beliefs(&scenario, &drain::<proto::GoalBelief>(&beliefs), "fridge_1", "sofa_1");
    let all = drain::<proto::Placement>(&placements);
    let last = latest(&all);
    assert_eq!(last.keys().cloned().collect::<Vec<_>>(), ["r1", "r2"], "both robots placed");
    let t = |id: &str| {
        let p = last[id].target.unwrap();
        Point2::new(p.x, p.y)
    };
    assert!(nalgebra::distance(&t("r1"), &t("r2")) > 0.5, "same target {:?}", t("r1"));
    for (key, p) in &all {
        assert_eq!(key, &keys().placement(&p.robot_id));
        assert!(p.expected_distance_m.is_finite());
    }
    assert!(last.values().any(|p| p.person_ids == ["p1"]), "someone serves p1");
    r1.stop().await;
    r2.stop().await;
    humans.close().await.unwrap();
    watcher.close().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_walk_to_a_known_region_ends_on_it_and_two_robots_get_different_targets() {
    let (node, ep) = start_peer_predictor(room(), fast_params()).await;
    full_flow(&node, Mode::Peer, &ep).await;
    let stats = node.stop().await;
    assert_eq!(stats.detections.rejected(), 0);
    assert!(stats.tracker.placed_depth > 0 && stats.tracker.interactions == 1);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn with_predictor_filter_the_beliefs_come_from_the_goal_filter() {
    use foresight::core::filter::{BeliefMethod, FilterParams};
    let mut params = fast_params();
    params.method = BeliefMethod::Filter(FilterParams { min_step_interval_s: 0.2, ..FilterParams::default() });
    let (node, ep) = start_peer_predictor(room(), params).await;
    let scenario = room();
    let humans = session(Mode::Peer, &ep).await;
    let watcher = session(Mode::Peer, &ep).await;
    let beliefs = subscribe(&watcher, keys().belief("*")).await;
    inputs_routed(&humans).await;
    settle().await;
    // 0.15 m every 100 ms: a brisk 1.5 m/s walk, inside the filter's speed gate.
    walk_at(&humans, &scenario, "p1", "fridge_1", "sofa_1", Duration::from_millis(100)).await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    let got = drain::<proto::GoalBelief>(&beliefs);
    check_beliefs(&scenario, &got, "fridge_1", "sofa_1");
    // The filter accumulates: the last belief is sharper than the paper's at the same pose.
    let (_, last) = got.last().unwrap();
    let p = last.person_pose.unwrap();
    let paper = scenario.belief(&Pose::new(p.x, p.y, p.theta), scenario.region_of_object("fridge_1"));
    let goal = scenario.region_of_object("sofa_1").unwrap();
    assert!(last.regions[0].probability > paper.regions[goal.index()].probability, "{last:?}");
    humans.close().await.unwrap();
    watcher.close().await.unwrap();
    node.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_same_flow_through_a_router_with_clients() {
    let ep = endpoint(free_port());
    let router = router(&ep).await;
    let node =
        start_predictor(room(), ZenohSettings::loopback(Mode::Client, vec![], vec![ep.clone()]), fast_params()).await;
    full_flow(&node, Mode::Client, &ep).await;
    node.stop().await;
    router.close().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_regions_queryable_answers_with_every_region() {
    let scenario = room();
    let (node, client) = peer_node_and_client(scenario.clone(), fast_params()).await;
    let map = get_regions(&client).await;
    assert_eq!(map.site, SITE);
    assert_eq!(map.regions.len(), scenario.regions.len());
    for (r, expected) in map.regions.iter().zip(&scenario.regions) {
        assert_eq!(r.id, expected.id.0);
        assert_eq!((r.center_x, r.center_y), (expected.center.x, expected.center.y));
        assert!(r.min_x <= r.center_x && r.center_x <= r.max_x && r.min_y <= r.center_y && r.center_y <= r.max_y);
        let ids: Vec<String> = expected.objects.iter().map(|&o| scenario.objects[o].id.clone()).collect();
        assert_eq!(r.object_ids, ids);
        assert_eq!(r.classes, expected.classes);
    }
    let mut all: Vec<&str> = map.regions.iter().flat_map(|r| r.object_ids.iter().map(String::as_str)).collect();
    all.sort();
    assert_eq!(all, ["bed_1", "fridge_1", "sofa_1", "table_1"]);
    assert_eq!(node.stop().await.regions_queries, 1);
    client.close().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn samples_on_keys_that_are_no_input_are_counted_not_taken() {
    // The node subscribes to the whole site: a misspelt topic, a key one chunk too long
    // and another node's output reach it, and must be counted, never decoded as input.
    let (node, client) = peer_node_and_client(room(), fast_params()).await;
    let d = detection("p", now(), Pose::new(2.0, 2.0, 0.0));
    for key in [
        format!("foresight/{SITE}/detection/cam"),
        format!("foresight/{SITE}/detections/cam/extra"),
        format!("foresight/{SITE}/beliefs/p"),
    ] {
        put(&client, key, &d).await;
    }
    let s = node.wait_for(5.0, "three other keys", |s| s.other_keys == 3).await;
    assert_eq!((s.detections.received, s.people), (0, 0));
    // The right key is still an input.
    put(&client, keys().detections("cam"), &d).await;
    let s = node.wait_for(5.0, "the person tracked", |s| s.people == 1).await;
    assert_eq!((s.detections.received, s.other_keys), (1, 3));
    node.stop().await;
    client.close().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_sample_arrives_before_and_after_its_key_is_declared() {
    // The node declares each input key it sees (node::input_keys) so that Zenoh routes
    // it from a cache: the samples around that declaration, and on two cameras' keys
    // interleaved, must all arrive once.
    let (node, client) = peer_node_and_client(room(), fast_params()).await;
    let t0 = now();
    for i in 0..100 {
        let (camera, person) = if i % 2 == 0 { ("cam_a", "p") } else { ("cam_b", "q") };
        let d = detection(person, t0 + i as f64 * 0.01, Pose::new(2.0 + i as f64 * 0.01, 2.0, 0.0));
        put(&client, keys().detections(camera), &d).await;
    }
    let s = node.wait_for(5.0, "100 detections", |s| s.detections.received == 100).await;
    assert_eq!((s.input_keys_declared, s.other_keys, s.detections.rejected(), s.people), (2, 0, 0, 2));
    assert_eq!(s.tracker.placed_depth + s.tracker.placed_laser + s.tracker.stale, 100, "{:?}", s.tracker);
    node.stop().await;
    client.close().await.unwrap();
}

async fn get_regions(client: &zenoh::Session) -> proto::RegionMap {
    let replies =
        within(5.0, "get regions", client.get(keys().regions()).timeout(Duration::from_secs(5))).await.unwrap();
    let reply = within(5.0, "regions reply", replies.recv_async()).await.unwrap();
    let sample = reply.result().expect("an answer, not an error");
    assert_eq!(sample.encoding().to_string(), "application/protobuf;foresight.v1.RegionMap");
    codec::decode_bytes::<proto::RegionMap>(&sample.payload().to_bytes()).unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn garbage_on_the_detection_topic_is_counted_and_the_node_keeps_answering() {
    let (node, client) = peer_node_and_client(room(), fast_params()).await;
    let k = keys();
    within(5.0, "put garbage", client.put(k.detections("cam"), vec![0xffu8, 0xff, 0xff, 0x01])).await.unwrap();
    within(5.0, "put text", client.put(k.detections("cam"), "hello").encoding(zenoh::bytes::Encoding::TEXT_PLAIN))
        .await
        .unwrap();
    // Decodes, but has no stamp, no ids, no pose: nonsense.
    put(&client, k.detections("cam"), &proto::PersonDetection::default()).await;
    let mut nan = detection("p", now(), Pose::new(2.0, 2.0, 0.0));
    nan.bearing = f64::NAN;
    put(&client, k.detections("cam"), &nan).await;
    let s = node.wait_for(5.0, "four rejections", |s| s.detections.rejected() == 4).await;
    assert_eq!((s.detections.received, s.detections.decode_failed, s.detections.invalid), (4, 2, 2));
    assert_eq!(s.people, 0);
    // The counters are visible over Zenoh too.
    let replies = within(5.0, "get stats", client.get(k.stats("*")).timeout(Duration::from_secs(5))).await.unwrap();
    let reply = within(5.0, "stats reply", replies.recv_async()).await.unwrap();
    let json: serde_json::Value = serde_json::from_slice(&reply.result().unwrap().payload().to_bytes()).unwrap();
    assert_eq!(json["detections"]["decode_failed"], 2, "{json}");
    assert_eq!(json["detections"]["invalid"], 2, "{json}");
    // Still alive: answers queries and tracks people.
    assert_eq!(get_regions(&client).await.regions.len(), 4);
    put(&client, k.detections("cam"), &detection("p", now(), Pose::new(2.0, 2.0, 0.0))).await;
    node.wait_for(5.0, "the person tracked", |s| s.people == 1).await;
    node.stop().await;
    client.close().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_stale_observation_is_ignored() {
    let (node, ep) = start_peer_predictor(room(), fast_params()).await;
    let client = session(Mode::Peer, &ep).await;
    let beliefs = subscribe(&client, keys().belief("p")).await;
    settle().await;
    let k = keys();
    let t = now();
    put(&client, k.detections("cam"), &detection("p", t, Pose::new(3.0, 3.0, 0.0))).await;
    within(5.0, "first belief", beliefs.recv_async()).await.unwrap();
    // Older than the last one, somewhere else: ignored.
    put(&client, k.detections("cam"), &detection("p", t - 5.0, Pose::new(8.0, 6.0, 1.0))).await;
    node.wait_for(5.0, "stale counted", |s| s.tracker.stale == 1).await;
    tokio::time::sleep(Duration::from_millis(400)).await;
    for (_, b) in drain::<proto::GoalBelief>(&beliefs) {
        let p = b.person_pose.unwrap();
        assert!((p.x - 3.0).abs() < 1e-6 && (p.y - 3.0).abs() < 1e-6, "belief from the stale pose {p:?}");
    }
    node.stop().await;
    client.close().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_person_unseen_for_the_ttl_is_dropped() {
    let mut params = fast_params();
    params.tracker.person_ttl_s = 0.5;
    let (node, client) = peer_node_and_client(room(), params).await;
    put(&client, keys().detections("cam"), &detection("p", now(), Pose::new(3.0, 3.0, 0.0))).await;
    node.wait_for(5.0, "tracked", |s| s.people == 1).await;
    let s = node.wait_for(5.0, "dropped", |s| s.people == 0).await;
    assert_eq!(s.tracker.expired, 1);
    node.stop().await;
    client.close().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_robot_whose_session_closes_gets_no_more_placements() {
    let (node, ep) = start_peer_predictor(room(), fast_params()).await;
    let client = session(Mode::Peer, &ep).await;
    let placements = subscribe(&client, keys().placement("*")).await;
    let r1 = RobotTask::start(Mode::Peer, &ep, "r1", Pose::new(2.0, 4.0, 0.0)).await;
    let r2 = RobotTask::start(Mode::Peer, &ep, "r2", Pose::new(10.0, 4.0, 0.0)).await;
    node.wait_for(10.0, "two robots available", |s| s.robots_available == 2).await;
    put(&client, keys().detections("cam"), &detection("p", now(), Pose::new(3.0, 3.0, 0.0))).await;
    let count = |ps: &[(String, proto::Placement)], id: &str| ps.iter().filter(|(_, p)| p.robot_id == id).count();
    within(5.0, "placements for both", async {
        let mut seen = Vec::new();
        while count(&seen, "r1") == 0 || count(&seen, "r2") == 0 {
            tokio::time::sleep(Duration::from_millis(50)).await;
            seen.extend(drain::<proto::Placement>(&placements));
        }
    })
    .await;
    r2.stop().await;
    node.wait_for(5.0, "r2 gone", |s| s.robots_live == 1).await;
    tokio::time::sleep(Duration::from_millis(200)).await;
    drain::<proto::Placement>(&placements);
    tokio::time::sleep(Duration::from_millis(1000)).await;
    let after = drain::<proto::Placement>(&placements);
    assert_eq!(count(&after, "r2"), 0, "placements for a robot that is gone");
    assert!(count(&after, "r1") >= 3, "r1 keeps getting placements: {}", count(&after, "r1"));
    r1.stop().await;
    node.stop().await;
    client.close().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_demo_runs_people_and_two_robots_over_zenoh() {
    use foresight::demo::demo::{run_demo, DemoOptions};
    use foresight::demo::synthetic::SyntheticSettings;
    let options = DemoOptions {
        people: SyntheticSettings { people: 2, seed: 7, speed_mps: 2.0, dwell_s: 0.5, ..SyntheticSettings::default() },
        params: fast_params(),
        camera_period: Duration::from_millis(50),
        view_period: Duration::from_millis(500),
        listen: None,
        level: Default::default(),
    };
    // Runs until a view shows both people with beliefs and both robots with distinct targets.
    let done = |v: &foresight::demo::demo::DemoView| {
        let targets: Vec<_> = v.robots.iter().filter_map(|r| r.placement.as_ref().and_then(|p| p.target)).collect();
        v.people.len() == 2
            && v.people.iter().all(|p| !p.top.is_empty() && p.true_goal.is_some())
            && targets.len() == 2
            && (targets[0].x - targets[1].x).hypot(targets[0].y - targets[1].y) > 0.5
    };
    let (tx, rx) = oneshot::channel::<()>();
    let mut tx = Some(tx);
    let mut last = None;
    let stats = within(
        30.0,
        "demo",
        run_demo(room(), options, rx, |v| {
            if done(v) {
                if let Some(tx) = tx.take() {
                    let _ = tx.send(());
                }
            }
            last = Some(v.clone());
        }),
    )
    .await
    .unwrap();
    let last = last.expect("at least one view");
    assert!(done(&last), "{last}");
    assert!(last.to_string().contains("robot_a"));
    assert!(stats.beliefs_published > 0 && stats.placements_published > 0);
    assert_eq!(stats.tracker.unplaceable + stats.detections.rejected(), 0);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_robot_that_reports_unavailable_gets_no_placements() {
    let (node, ep) = start_peer_predictor(room(), fast_params()).await;
    let client = session(Mode::Peer, &ep).await;
    let placements = subscribe(&client, keys().placement("*")).await;
    let busy = session(Mode::Peer, &ep).await;
    let _token = within(5.0, "token", busy.liveliness().declare_token(keys().robot_alive("busy"))).await.unwrap();
    let mut robot = SimRobot::new("busy", Pose::new(6.0, 4.0, 0.0));
    robot.available = false;
    put(&busy, keys().robot_state("busy"), &robot.state(now())).await;
    let s = node.wait_for(5.0, "robot seen", |s| s.robots_live == 1).await;
    assert_eq!(s.robots_available, 0);
    put(&client, keys().detections("cam"), &detection("p", now(), Pose::new(3.0, 3.0, 0.0))).await;
    node.wait_for(5.0, "a belief", |s| s.beliefs_published >= 1).await;
    tokio::time::sleep(Duration::from_millis(500)).await;
    assert!(drain::<proto::Placement>(&placements).is_empty());
    // Available again: placements follow.
    robot.available = true;
    put(&busy, keys().robot_state("busy"), &robot.state(now())).await;
    within(5.0, "a placement", placements.recv_async()).await.unwrap();
    node.stop().await;
    busy.close().await.unwrap();
    client.close().await.unwrap();
}
