//! Faults: late joiners, a router restart, the router absent at start-up, and
//! active/standby predictors (one killed, one paused and resumed). Loopback only, free
//! ports, multicast scouting off; every wait bounded.

use crate::node::harness::*;
use crate::util::{write_scenario, Process};
use foresight::core::geometry::Pose;
use foresight::demo::robot_sim::{run_robot, SimRobot};
use foresight::node::{now, Mode, ZenohSettings};
use foresight::proto;
use foresight::wire::EpochGate;
use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use tokio::sync::oneshot;

type Sub = zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>;

/// A client's Zenoh config for a router at `ep`, with the reconnection tuned as the
/// README says: wait for the router at start-up (`timeout_ms: -1`, no exit), and retry
/// every 100 ms growing to 250 ms.
fn client_config(ep: &str) -> zenoh::Config {
    let mut c = ZenohSettings::loopback(Mode::Client, vec![], vec![ep.to_owned()]).to_zenoh().unwrap();
    for (key, value) in CLIENT_RETRY {
        c.insert_json5(key, value).unwrap();
    }
    c
}

/// The reconnection settings of [`client_config`], as `[zenoh]` JSON5 keys.
const CLIENT_RETRY: [(&str, &str); 3] = [
    ("connect/timeout_ms", "-1"),
    ("connect/exit_on_failure", "false"),
    ("connect/retry", "{ period_init_ms: 100, period_max_ms: 250, period_increase_factor: 1.5 }"),
];

async fn client(ep: &str) -> zenoh::Session {
    within(10.0, "client open", zenoh::open(client_config(ep))).await.unwrap()
}

/// Every message of `sub` received so far, with its arrival time.
fn drain_timed<M: foresight::node::codec::Schema>(sub: &Sub) -> Vec<(Instant, M)> {
    let mut out = Vec::new();
    while let Ok(Some(s)) = sub.try_recv() {
        out.push((Instant::now(), foresight::node::codec::decode_bytes::<M>(&s.payload().to_bytes()).unwrap()));
    }
    out
}

/// Waits for the first message of `sub` that satisfies `pred`; returns it with the time it
/// was taken off the queue.
async fn first<M: foresight::node::codec::Schema>(
    secs: f64,
    what: &str,
    sub: &Sub,
    pred: impl Fn(&M) -> bool,
) -> (Instant, M) {
    within(secs, what, async {
        loop {
            let s = sub.recv_async().await.unwrap();
            let m = foresight::node::codec::decode_bytes::<M>(&s.payload().to_bytes()).unwrap();
            if pred(&m) {
                return (Instant::now(), m);
            }
        }
    })
    .await
}

/// Detections of `person` pacing back and forth on a line from `a` to `b` (0.1 m every
/// 50 ms) until `stop` is set.
fn pace(session: zenoh::Session, person: &'static str, a: (f64, f64), b: (f64, f64), stop: Arc<Mutex<bool>>) {
    tokio::spawn(async move {
        let k = keys();
        let length = (b.0 - a.0).hypot(b.1 - a.1);
        let mut s: f64 = 0.0;
        let mut forward = true;
        while !*stop.lock().unwrap() {
            let f = (s / length).clamp(0.0, 1.0);
            let (x, y) = (a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1));
            let theta = if forward { (b.1 - a.1).atan2(b.0 - a.0) } else { (a.1 - b.1).atan2(a.0 - b.0) };
            // A put that fails while the router is away is simply lost, like a real camera's.
            let _ = foresight::node::codec::put(
                &session,
                &k.detections("cam"),
                &detection(person, now(), Pose::new(x, y, theta)),
            )
            .await;
            s += if forward { 0.1 } else { -0.1 };
            if s >= length || s <= 0.0 {
                forward = !forward;
            }
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
    });
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn late_joiners_get_every_persons_latest_belief_and_their_own_placement_within_a_second() {
    let (node, ep) = start_peer_predictor(room(), fast_params()).await;
    let humans = session(Mode::Peer, &ep).await;
    let early = within(5.0, "subscribe", humans.declare_subscriber(keys().belief("**"))).await.unwrap();
    let placements = within(5.0, "subscribe", humans.declare_subscriber(keys().placement("r1"))).await.unwrap();
    inputs_routed(&humans).await;
    settle().await;
    let robot_session = humans.clone();
    let (stop_robot, rx) = oneshot::channel::<()>();
    let robot = tokio::spawn(async move {
        let r = SimRobot::new("r1", Pose::new(6.0, 4.0, 0.0));
        run_robot(&robot_session, &keys(), r, Duration::from_millis(100), rx, |_, _| {}).await.unwrap()
    });
    node.wait_for(10.0, "the robot", |s| s.robots_available == 1).await;
    let k = keys();
    for (i, person) in ["p1", "p2", "p3"].into_iter().enumerate() {
        let y = 2.0 + 1.5 * i as f64;
        for step in 0..5 {
            let pose = Pose::new(4.0 + 0.2 * f64::from(step), y, 0.0);
            put(&humans, k.detections("cam"), &detection(person, now(), pose)).await;
            tokio::time::sleep(Duration::from_millis(30)).await;
        }
    }
    node.wait_for(10.0, "beliefs of three people", |s| s.beliefs_published >= 3 && s.placements_published >= 1).await;
    // Every detection tracked, then two rounds (a placement each) after that: the second
    // began after the last detection, so the beliefs it publishes are the latest.
    node.wait_for(10.0, "all 15 detections tracked", |s| s.tracker.placed_depth >= 15).await;
    let rounds_before = node.stats.snapshot().placements_published;
    node.wait_for(10.0, "two rounds more", |s| s.placements_published >= rounds_before + 2).await;
    // Published is not yet received: wait (bounded) until every belief the node has
    // published (the people stand still now, so no new one comes) and a placement have
    // reached the test's subscribers.
    let mut latest: BTreeMap<String, proto::GoalBelief> = BTreeMap::new();
    let mut last_placement = None;
    let mut received = 0u64;
    within(10.0, "every published belief and a placement at the subscribers", async {
        while latest.len() < 3 || received < node.stats.snapshot().beliefs_published || last_placement.is_none() {
            for (_, b) in drain::<proto::GoalBelief>(&early) {
                received += 1;
                latest.insert(b.person_id.clone(), b);
            }
            last_placement = drain::<proto::Placement>(&placements).pop().map(|p| p.1).or(last_placement.take());
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    })
    .await;
    assert_eq!(latest.len(), 3, "{latest:?}");
    let last_placement = last_placement.expect("placements reached the test");

    // A dashboard that connects now, and a robot process restarted mid-day.
    let late = session(Mode::Peer, &ep).await;
    let started = Instant::now();
    let replies = within(5.0, "get beliefs", late.get(keys().belief("**"))).await.unwrap();
    let mut got: BTreeMap<String, proto::GoalBelief> = BTreeMap::new();
    while let Ok(reply) = replies.recv_async().await {
        let sample = reply.result().expect("a sample");
        let b = foresight::node::codec::decode_bytes::<proto::GoalBelief>(&sample.payload().to_bytes()).unwrap();
        assert_eq!(sample.key_expr().as_str(), keys().belief(&b.person_id));
        got.insert(b.person_id.clone(), b);
    }
    let replies = within(5.0, "get the placement", late.get(keys().placement("r1"))).await.unwrap();
    let mut placement = None;
    while let Ok(reply) = replies.recv_async().await {
        let sample = reply.result().expect("a sample");
        placement =
            Some(foresight::node::codec::decode_bytes::<proto::Placement>(&sample.payload().to_bytes()).unwrap());
    }
    let took = started.elapsed();
    assert!(took < Duration::from_secs(1), "the latest took {took:?}");
    assert_eq!(got, latest, "every person's latest belief, exactly as published");
    let placement = placement.expect("the robot's latest placement");
    // Placements go out every round; the latest differs from the one seen a moment ago
    // only in its stamp.
    assert_eq!(
        (placement.robot_id.as_str(), placement.target, placement.epoch),
        ("r1", last_placement.target, last_placement.epoch)
    );
    assert!(placement.epoch > 0 && got.values().all(|b| b.epoch == placement.epoch), "one epoch");
    let stats = node.stats.snapshot();
    assert_eq!(stats.latest_queries, 3, "the robot's own at its start, and the late joiner's two");
    let _ = stop_robot.send(());
    within(5.0, "robot stop", robot).await.unwrap();
    late.close().await.unwrap();
    humans.close().await.unwrap();
    node.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_router_restart_resumes_beliefs_and_placements_within_a_second_without_stale_beliefs() {
    let ep = endpoint(free_port());
    let first_router = router(&ep).await;
    let mut params = fast_params();
    params.visible_s = 1.0;
    let node = start_predictor_with(room(), client_config(&ep), params).await;
    let humans = client(&ep).await;
    let reader = client(&ep).await;
    let beliefs: Sub = within(5.0, "subscribe", reader.declare_subscriber(keys().belief("**"))).await.unwrap();
    // The robot records the time of every placement it takes.
    let taken: Arc<Mutex<Vec<Instant>>> = Arc::default();
    let (stop_robot, rx) = oneshot::channel::<()>();
    let robot_session = client(&ep).await;
    let robot = {
        let taken = taken.clone();
        tokio::spawn(async move {
            let r = SimRobot::new("r1", Pose::new(6.0, 4.0, 0.0));
            let record = move |_: &SimRobot, _: &proto::Placement| taken.lock().unwrap().push(Instant::now());
            run_robot(&robot_session, &keys(), r, Duration::from_millis(100), rx, record).await.unwrap()
        })
    };
    let stop = Arc::new(Mutex::new(false));
    pace(humans.clone(), "p1", (3.0, 3.0), (9.0, 3.0), stop.clone());
    first::<proto::GoalBelief>(10.0, "beliefs before the restart", &beliefs, |_| true).await;
    node.wait_for(10.0, "the robot placed", |s| s.placements_published >= 3).await;

    // The router goes away for 2 s and comes back on the same port.
    within(10.0, "router close", first_router.close()).await.unwrap();
    let gone = Instant::now();
    tokio::time::sleep(Duration::from_secs(2)).await;
    drain_timed::<proto::GoalBelief>(&beliefs);
    let back_at = now();
    let back = Instant::now();
    let second_router = router(&ep).await;
    let (belief_at, belief) = first::<proto::GoalBelief>(10.0, "a belief after the restart", &beliefs, |_| true).await;
    let placement_at = within(10.0, "a placement after the restart", async {
        loop {
            if let Some(&t) = taken.lock().unwrap().iter().find(|&&t| t > back) {
                return t;
            }
            tokio::time::sleep(Duration::from_millis(10)).await;
        }
    })
    .await;
    let (b, p) = (belief_at - back, placement_at - back);
    eprintln!("router restart: beliefs after {b:?}, placements after {p:?} (router away {:?})", back - gone);
    assert!(b < Duration::from_secs(1), "beliefs resumed after {b:?}");
    assert!(p < Duration::from_secs(1), "placements resumed after {p:?}");
    // Nothing from before the outage: every belief is of a fix taken after the router came back.
    tokio::time::sleep(Duration::from_millis(500)).await;
    let after: Vec<proto::GoalBelief> =
        std::iter::once(belief).chain(drain_timed(&beliefs).into_iter().map(|(_, m)| m)).collect();
    for m in &after {
        let stamp = foresight::wire::stamp_from_proto(m.stamp.as_ref().unwrap());
        assert!(stamp >= back_at - 0.05, "a belief from a stale fix: {stamp} < {back_at}");
    }
    let stats = node.stats.snapshot();
    assert_eq!(stats.robots_live, 1, "the robot is known again");
    *stop.lock().unwrap() = true;
    let _ = stop_robot.send(());
    within(5.0, "robot stop", robot).await.unwrap();
    node.stop().await;
    for s in [humans, reader] {
        s.close().await.unwrap();
    }
    second_router.close().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_node_started_while_its_router_is_down_waits_for_it() {
    let ep = endpoint(free_port());
    let config = client_config(&ep);
    let starting = tokio::spawn(async move { start_predictor_with(room(), config, fast_params()).await });
    tokio::time::sleep(Duration::from_millis(1000)).await;
    assert!(!starting.is_finished(), "the node gave up without its router");
    let r = router(&ep).await;
    let node = within(10.0, "the node connects", starting).await.unwrap();
    let humans = client(&ep).await;
    let reader = client(&ep).await;
    let beliefs: Sub = within(5.0, "subscribe", reader.declare_subscriber(keys().belief("**"))).await.unwrap();
    let stop = Arc::new(Mutex::new(false));
    pace(humans.clone(), "p1", (3.0, 3.0), (9.0, 3.0), stop.clone());
    first::<proto::GoalBelief>(5.0, "a belief", &beliefs, |b| b.person_id == "p1").await;
    *stop.lock().unwrap() = true;
    node.stop().await;
    humans.close().await.unwrap();
    reader.close().await.unwrap();
    r.close().await.unwrap();
}

// ---- active/standby: two `foresight run` processes --------------------------------

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_standby_takes_over_within_a_second_and_a_resumed_old_leader_steps_down() {
    let dir = tempfile::tempdir().unwrap();
    write_scenario(dir.path());
    let ep = endpoint(free_port());
    let text = format!(
        "site = \"{SITE}\"\n[scenario]\ndir = \"{}\"\n[model]\nfile = \"{}\"\n\
         [zenoh]\nmode = \"client\"\nconnect = [\"{ep}\"]\n\
         [node]\nbelief_interval_s = 0.1\n[failover]\nenabled = true\nlease_s = 1.0\nsettle_s = 0.5\n",
        dir.path().display(),
        concat!(env!("CARGO_MANIFEST_DIR"), "/config/interaction_model.csv"),
    );
    let config = dir.path().join("foresight.toml");
    std::fs::write(&config, text).unwrap();

    let r = router(&ep).await;
    let (humans, reader) = (client(&ep).await, client(&ep).await);
    let beliefs: Sub = within(5.0, "subscribe", reader.declare_subscriber(keys().belief("**"))).await.unwrap();
    let stop = Arc::new(Mutex::new(false));
    pace(humans.clone(), "p1", (0.5, 2.0), (2.0, 2.0), stop.clone());

    let a = Process::run(&config);
    let (_, first_a) = first::<proto::GoalBelief>(30.0, "the first predictor's beliefs", &beliefs, |_| true).await;
    let epoch_a = first_a.epoch;
    let b = Process::run(&config);
    // b watches and stays standby: for 2 s every belief is still a's.
    tokio::time::sleep(Duration::from_secs(2)).await;
    let meanwhile = drain_timed::<proto::GoalBelief>(&beliefs);
    assert!(meanwhile.len() >= 5, "beliefs flowed: {}", meanwhile.len());
    assert!(meanwhile.iter().all(|(_, m)| m.epoch == epoch_a), "only the active predictor publishes");

    // a is killed: b publishes the next beliefs within a second, with a higher epoch.
    a.signal("KILL");
    let killed = Instant::now();
    let (t, first_b) = first::<proto::GoalBelief>(5.0, "the standby's beliefs", &beliefs, |m| m.epoch != epoch_a).await;
    let takeover = t - killed;
    let epoch_b = first_b.epoch;
    eprintln!("failover after a kill: {takeover:?}, epochs {epoch_a} -> {epoch_b}");
    assert!(takeover < Duration::from_secs(1), "took over after {takeover:?}");
    assert!(epoch_b > epoch_a);
    drop(a);

    // a restarted is the standby now; b is paused beyond the lease, then resumed.
    let c = Process::run(&config);
    tokio::time::sleep(Duration::from_secs(2)).await;
    drain_timed::<proto::GoalBelief>(&beliefs);
    b.signal("STOP");
    let paused = Instant::now();
    let (t, first_c) =
        first::<proto::GoalBelief>(5.0, "the restarted predictor takes over", &beliefs, |m| m.epoch > epoch_b).await;
    let takeover = t - paused;
    let epoch_c = first_c.epoch;
    eprintln!("failover after a pause: {takeover:?} (lease 1 s), epochs {epoch_b} -> {epoch_c}");
    assert!(takeover < Duration::from_secs(2), "took over {takeover:?} after the pause (lease 1 s)");
    tokio::time::sleep(Duration::from_secs(1)).await;
    b.signal("CONT");
    let resumed = Instant::now();
    tokio::time::sleep(Duration::from_secs(2)).await;
    let after = drain_timed::<proto::GoalBelief>(&beliefs);
    let mut gate = EpochGate::default();
    gate.admit(epoch_c);
    let stale: Vec<Duration> = after.iter().filter(|(_, m)| m.epoch == epoch_b).map(|(t, _)| *t - resumed).collect();
    eprintln!("the resumed old leader's beliefs: {} (within {:?} of resuming)", stale.len(), stale.iter().max());
    assert!(
        stale.iter().all(|d| *d < Duration::from_secs(1)),
        "the old leader published for more than a lease: {stale:?}"
    );
    assert!(
        after.iter().filter(|(_, m)| m.epoch == epoch_b).all(|(_, m)| !gate.admit(m.epoch)),
        "its beliefs read as stale"
    );
    assert!(after.iter().filter(|(_, m)| m.epoch == epoch_c).count() >= 5, "the new leader goes on");
    // A late joiner's `get` is answered by the active predictor alone.
    let replies = within(5.0, "get", reader.get(keys().belief("**"))).await.unwrap();
    let mut epochs = Vec::new();
    while let Ok(reply) = replies.recv_async().await {
        let s = reply.result().expect("a sample");
        epochs.push(foresight::node::codec::decode_bytes::<proto::GoalBelief>(&s.payload().to_bytes()).unwrap().epoch);
    }
    assert_eq!(epochs, [epoch_c], "one answer, from the active predictor");
    *stop.lock().unwrap() = true;
    let err_b = b.stderr();
    assert!(err_b.contains("stepped down") && err_b.contains("Stalled"), "{err_b}");
    drop(c);
    for s in [humans, reader, r] {
        s.close().await.unwrap();
    }
}

/// One life of a node on `params`: p1 (after using the sofa, with `sofa`) walks from
/// x = `x`; returns the node's first belief of p1.
async fn one_life(params: &foresight::node::NodeParams, sofa: bool, x: f64) -> proto::GoalBelief {
    let (node, ep) = start_peer_predictor(room(), params.clone()).await;
    let s = session(Mode::Peer, &ep).await;
    let beliefs: Sub = within(5.0, "subscribe", s.declare_subscriber(keys().belief("p1"))).await.unwrap();
    settle().await;
    if sofa {
        put(&s, keys().interactions("cam"), &interaction("p1", now(), "sofa_1")).await;
    }
    for step in 0..4 {
        let pose = Pose::new(x - 0.2 * f64::from(step), 5.0, 3.1);
        put(&s, keys().detections("cam"), &detection("p1", now(), pose)).await;
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    let (_, b) = first::<proto::GoalBelief>(5.0, "a belief", &beliefs, |_| true).await;
    s.close().await.unwrap();
    node.stop().await;
    b
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_restarted_node_remembers_each_persons_last_interaction() {
    let dir = tempfile::tempdir().unwrap();
    let sofa = room().region_of_object("sofa_1").unwrap().0;
    let mut params = fast_params();
    params.people_state_file = Some(dir.path().join("state").join("people.json"));
    // First life: p1 uses the sofa, then walks.
    assert_eq!(one_life(&params, true, 9.0).await.last_region_id, Some(sofa));
    // Second life, on the same state file: p1 is seen again, with no new interaction.
    let b = one_life(&params, false, 8.0).await;
    assert_eq!(b.last_region_id, Some(sofa), "the last interaction survived the restart");
    // A third life past the person TTL remembers nothing.
    params.tracker.person_ttl_s = 0.5;
    tokio::time::sleep(Duration::from_millis(700)).await;
    assert_eq!(one_life(&params, false, 7.0).await.last_region_id, None, "forgotten after the TTL");
}
