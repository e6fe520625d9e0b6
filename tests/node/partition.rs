//! The Open-RMF hotel (`../shared/maps/rmf_hotel`: L1, L2, L3 and two lifts; skipped with a
//! message where it is absent) served by one predictor (`levels = "all"`, site `one`) and
//! by two (`levels = ["L1"]` and `["L2", "L3"]`, site `two`), every one a client of one
//! router: the same inputs, put to both sites, give the same beliefs bit for bit, and the
//! same placements (Eq. 9: placements made from beliefs and positions only; the latency
//! objective's forecasts depend on each round's time, which differs between processes,
//! and are compared in the engine's tests). A person who rides a lift is handed over
//! between the two predictors by id and, under a new id, by the lift's exit.

use super::harness::*;
use crate::util::{shared_building, Process};
use foresight::core::building::Building;
use foresight::core::geometry::Pose;
use foresight::node::{now, Config, Keys, Mode};
use foresight::proto;
use foresight::wire::stamp_to_proto;
use nalgebra::Point2;
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;
use std::time::{Duration, Instant};

type Sub = zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>;

/// `[zenoh]` of a client of the router at `ep` (loopback, scouting off).
fn client_of(ep: &str) -> String {
    format!("[zenoh]\nmode = \"client\"\nconnect = [\"{ep}\"]\nmulticast_scouting = false\n")
}

/// The configuration of a predictor of the hotel on `site` serving `levels`, a client of
/// the router at `ep`.
fn hotel_config(dir: &Path, site: &str, levels: &str, ep: &str) -> Config {
    let text = format!(
        "site = \"{site}\"\n[scenario]\ndir = \"{}\"\nlevels = {levels}\n[placement]\nobjective = \"eq9\"\n\
         [node]\nbelief_interval_s = 0.1\nperson_ttl_s = 60.0\nstats_interval_s = 1.0\n{}",
        dir.display(),
        client_of(ep)
    );
    Config::from_toml(&text, &dir.join("foresight.toml")).unwrap()
}

/// Starts a predictor of `config` on `building`.
async fn start_on(config: &Config, building: Arc<Building>) -> Running {
    start_predictor_within(config.node_settings(building).unwrap(), 120.0).await
}

/// The partitions' predictors, started side by side: each waits at start-up for the
/// other's tables.
async fn two_partitions(dir: &Path, ep: &str) -> (Running, Running) {
    let (a, b) = (hotel_config(dir, "two", "[\"L1\"]", ep), hotel_config(dir, "two", "[\"L2\", \"L3\"]", ep));
    let (pa, pb) = (Arc::new(a.load_site().unwrap()), Arc::new(b.load_site().unwrap()));
    assert!(pa.is_partition() && pb.is_partition());
    tokio::join!(start_on(&a, pa), start_on(&b, pb))
}

/// Cells along the shortest path from `from` to portal `portal`'s stop on `level`, about a
/// metre apart, ending at the stop.
fn walk_to_lift(b: &Building, level: usize, portal: usize, from: Point2<f64>) -> Vec<Point2<f64>> {
    let s = &b.levels()[level].scenario;
    let field = b.stop_field(portal, level).unwrap();
    let start = s.start_cell(from).unwrap();
    let path = field.path(&s.grid, s.free_index(), start).unwrap();
    let every = (1.0 / s.grid.resolution()).round() as usize;
    let mut points: Vec<Point2<f64>> = path.iter().step_by(every).map(|&c| s.grid.center(c)).collect();
    points.push(s.grid.center(*path.last().unwrap()));
    points
}

/// What the test puts and what it hears, on both sites.
struct Sites {
    client: zenoh::Session,
    keys: [Keys; 2],
    beliefs: [Sub; 2],
    placements: [Sub; 2],
    heard: [Vec<proto::GoalBelief>; 2],
    latest: [BTreeMap<String, proto::Placement>; 2],
}

impl Sites {
    async fn detection(&self, person: &str, stamp: f64, level: &str, at: Point2<f64>, yaw: f64) {
        let mut d = detection(person, stamp, Pose::new(at.x, at.y, yaw));
        d.level = level.into();
        for k in &self.keys {
            put(&self.client, k.detections("cam"), &d).await;
        }
    }

    async fn interaction(&self, person: &str, stamp: f64, level: &str, object: &str) {
        let mut i = interaction(person, stamp, object);
        i.level = level.into();
        for k in &self.keys {
            put(&self.client, k.interactions("cam"), &i).await;
        }
    }

    /// Waits for both sites' belief of `person` at `stamp`, asserts they are the same
    /// (but for the publisher's epoch) and returns it.
    async fn same_belief(&mut self, person: &str, stamp: f64) -> proto::GoalBelief {
        let at = Some(stamp_to_proto(stamp));
        let mut found: [Option<proto::GoalBelief>; 2] = [None, None];
        within(30.0, &format!("both sites' belief of {person} at {stamp}"), async {
            loop {
                for ((heard, sub), found) in self.heard.iter_mut().zip(&self.beliefs).zip(found.iter_mut()) {
                    heard.extend(drain::<proto::GoalBelief>(sub).into_iter().map(|(_, b)| b));
                    *found = heard.iter().find(|b| b.person_id == person && b.stamp == at).cloned();
                }
                if found.iter().all(Option::is_some) {
                    return;
                }
                tokio::time::sleep(Duration::from_millis(20)).await;
            }
        })
        .await;
        let [Some(mut one), Some(mut two)] = found else { unreachable!() };
        (one.epoch, two.epoch) = (0, 0);
        assert_eq!(one, two, "the belief of {person} at {stamp}");
        one
    }

    /// Waits until both sites' newest placements of every robot are the same (but for
    /// their stamps and epochs). The split site's follow the other partition's people a
    /// round later, so they are compared once they have settled.
    async fn same_placements(&mut self, robots: usize, what: &str) {
        let strip = |p: &proto::Placement| proto::Placement { stamp: None, epoch: 0, ..p.clone() };
        let mut last = (Vec::new(), Vec::new());
        let settled = tokio::time::timeout(Duration::from_secs(30), async {
            loop {
                for i in 0..2 {
                    for (_, p) in drain::<proto::Placement>(&self.placements[i]) {
                        self.latest[i].insert(p.robot_id.clone(), p);
                    }
                }
                let [one, two] = &self.latest;
                last = (one.values().map(strip).collect(), two.values().map(strip).collect());
                if last.0.len() == robots && last.0 == last.1 {
                    return;
                }
                tokio::time::sleep(Duration::from_millis(50)).await;
            }
        })
        .await;
        assert!(settled.is_ok(), "placements {what}: one predictor {:?}, two {:?}", last.0, last.1);
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_hotel_over_two_predictors_believes_and_places_as_one() {
    let Some(dir) = shared_building("rmf_hotel") else { return };
    let ep = endpoint(free_port());
    let router = router(&ep).await;
    let started = Instant::now();
    let whole = hotel_config(&dir, "one", "\"all\"", &ep);
    let b = Arc::new(whole.load_site().unwrap());
    let (one, (a, bb)) = tokio::join!(start_on(&whole, b.clone()), two_partitions(&dir, &ep));
    eprintln!("three predictors of the hotel started in {:.1} s", started.elapsed().as_secs_f64());
    let (l1, l2, l3) = (b.level_named("L1").unwrap(), b.level_named("L2").unwrap(), b.level_named("L3").unwrap());
    let lift = (0..b.portals().len())
        .find(|&p| [l1, l2].iter().all(|&l| b.portals()[p].stops.iter().any(|s| s.level == l)))
        .expect("a lift between L1 and L2");

    let client = session(Mode::Client, &ep).await;
    let keys = [Keys::new("one").unwrap(), Keys::new("two").unwrap()];
    let subscribe = |key: String| within(5.0, "subscribe", client.declare_subscriber(key));
    let beliefs = [subscribe(keys[0].belief("*")).await.unwrap(), subscribe(keys[1].belief("*")).await.unwrap()];
    let placements =
        [subscribe(keys[0].placement("*")).await.unwrap(), subscribe(keys[1].placement("*")).await.unwrap()];
    let mut tokens = Vec::new();
    for k in &keys {
        for r in ["r1", "r2", "r3"] {
            tokens.push(within(5.0, "token", client.liveliness().declare_token(k.robot_alive(r))).await.unwrap());
        }
    }
    // A robot on each level, at a region's goal; put until every predictor has heard all
    // three (the routes from the client to each exist then), and the partitions each other.
    let goal_of = |level: usize, i: usize| {
        let s = &b.levels()[level].scenario;
        s.grid.center(s.goal_cell(s.regions[i].id).unwrap())
    };
    let robots = [("r1", "L1", goal_of(l1, 1)), ("r2", "L2", goal_of(l2, 2)), ("r3", "L3", goal_of(l3, 3))];
    within(60.0, "every predictor hears the robots", async {
        loop {
            for k in &keys {
                for (id, level, at) in robots {
                    let state = proto::RobotState {
                        stamp: Some(stamp_to_proto(now())),
                        robot_id: id.into(),
                        pose: Some(proto::Pose2D { x: at.x, y: at.y, theta: 0.0 }),
                        available: true,
                        level: level.into(),
                    };
                    put(&client, k.robot_state(id), &state).await;
                }
            }
            let available = |r: &Running| r.stats.snapshot().robots_available;
            if (available(&one), available(&a), available(&bb)) == (3, 1, 2) {
                return;
            }
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
    })
    .await;
    for node in [&a, &bb] {
        node.wait_for(60.0, "each partition hears the other's rounds", |s| s.partition_rounds_received > 0).await;
    }
    let mut sites = Sites {
        client,
        keys,
        beliefs,
        placements,
        heard: [Vec::new(), Vec::new()],
        latest: [BTreeMap::new(), BTreeMap::new()],
    };

    // p uses an object on L1 and walks to the lift; L2's predictor is handed p.
    let s1s = &b.levels()[l1].scenario;
    let object = &s1s.objects[0];
    let t0 = now();
    sites.interaction("p", t0, "L1", &object.id).await;
    let region = s1s.region_of_object(&object.id).unwrap();
    let walk = walk_to_lift(&b, l1, lift, goal_of(l1, region.index()));
    let steps: Vec<Point2<f64>> = walk.iter().rev().take(4).rev().copied().collect();
    let mut t = t0;
    for (i, at) in steps.iter().enumerate() {
        t = now().max(t + 0.01);
        let next = steps.get(i + 1).unwrap_or(at);
        sites.detection("p", t, "L1", *at, (next.y - at.y).atan2(next.x - at.x)).await;
        let belief = sites.same_belief("p", t).await;
        assert_eq!((belief.level.as_str(), belief.last_region_id), ("L1", Some(region.0)));
    }
    bb.wait_for(60.0, "L2's predictor takes p's hand-off", |s| s.handoffs_taken > 0).await;
    sites.same_placements(3, "with p by the lift on L1").await;

    // p comes out of the lift on L2 by the same id and walks off: their last interaction
    // came with the hand-off.
    let l2_walk: Vec<Point2<f64>> = walk_to_lift(&b, l2, lift, goal_of(l2, 0)).into_iter().rev().take(5).collect();
    let released_before = a.stats.snapshot().people_released;
    for at in &l2_walk {
        t = now().max(t + 0.01);
        sites.detection("p", t, "L2", *at, 0.0).await;
        let belief = sites.same_belief("p", t).await;
        assert_eq!((belief.level.as_str(), belief.last_region_id), ("L2", Some(region.0)));
    }
    a.wait_for(60.0, "L1's predictor releases p", |s| s.people_released > released_before).await;
    sites.same_placements(3, "with p on L2").await;

    // u uses an object on L2, walks to the lift, and comes out on L1 under a new id.
    let s2s = &b.levels()[l2].scenario;
    let object = &s2s.objects[s2s.objects.len() / 2];
    let taken = a.stats.snapshot().handoffs_taken;
    let t1 = now().max(t + 0.01);
    sites.interaction("u2", t1, "L2", &object.id).await;
    let region_u = b.global_region(l2, s2s.region_of_object(&object.id).unwrap());
    let walk = walk_to_lift(&b, l2, lift, goal_of(l2, s2s.region_of_object(&object.id).unwrap().index()));
    let mut t = t1;
    for at in walk.iter().rev().take(3).rev() {
        t = now().max(t + 0.01);
        sites.detection("u2", t, "L2", *at, 0.0).await;
        sites.same_belief("u2", t).await;
    }
    a.wait_for(60.0, "L1's predictor takes u2's hand-off", |s| s.handoffs_taken > taken).await;
    // Out of the lift on L1 after the ride's shortest time (stamped ahead of the clock,
    // within the admission window: nothing waits for the ride).
    let ride = b.shortest_ride_s(lift, l2, l1).unwrap();
    let mut t = t + ride + 0.5;
    let out: Vec<Point2<f64>> = walk_to_lift(&b, l1, lift, goal_of(l1, 0)).into_iter().rev().take(3).collect();
    for at in &out {
        sites.detection("u1", t, "L1", *at, 0.0).await;
        let belief = sites.same_belief("u1", t).await;
        assert_eq!((belief.level.as_str(), belief.last_region_id), ("L1", Some(region_u.0)), "u1 is u2");
        t += 0.5;
    }
    for node in [&one, &a] {
        node.wait_for(60.0, "u2 handed over to u1", |s| s.tracker.handed_over > 0).await;
    }
    sites.same_placements(3, "with u on L1").await;

    for node in [one, a, bb] {
        node.stop().await;
    }
    router.close().await.unwrap();
}

/// A predictor of `config/demo_two_floors` on `levels`, with `[failover]`, a client of the
/// router at `ep`.
async fn two_floors_with_failover(levels: &str, ep: &str) -> Running {
    let dir = foresight_testkit::workspace_root().join("config/demo_two_floors");
    let text = format!(
        "site = \"{SITE}\"\n[scenario]\ndir = \"{}\"\nlevels = {levels}\n\
         [node]\nbelief_interval_s = 0.1\nstats_interval_s = 1.0\n\
         [failover]\nenabled = true\nlease_s = 1.0\nsettle_s = 0.5\n{}",
        dir.display(),
        client_of(ep)
    );
    let config = Config::from_toml(&text, &dir.join("foresight.toml")).unwrap();
    let site = Arc::new(config.load_site().unwrap());
    start_on(&config, site).await
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn failover_runs_per_partition_and_the_others_follow_the_new_leader() {
    let ep = endpoint(free_port());
    let router = router(&ep).await;
    // G's partition has an active/standby pair; F1's one predictor, whose election is its
    // own: it leads F1 while one of G's leads G.
    let (g1, g2, f1) = tokio::join!(
        two_floors_with_failover("[\"G\"]", &ep),
        two_floors_with_failover("[\"G\"]", &ep),
        two_floors_with_failover("[\"F1\"]", &ep)
    );
    let leads = |r: &Running| r.stats.snapshot().leadership_claims > 0;
    f1.wait_for(60.0, "F1's predictor leads its partition", |s| s.leadership_claims > 0).await;
    within(30.0, "one of G's predictors leads G's partition", async {
        while !(leads(&g1) || leads(&g2)) {
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    })
    .await;
    assert!(!(leads(&g1) && leads(&g2)), "one leader per partition");
    f1.wait_for(60.0, "F1's predictor hears G's rounds", |s| s.partition_rounds_received > 0).await;
    let (active, standby) = if leads(&g1) { (g1, g2) } else { (g2, g1) };
    standby.wait_for(60.0, "G's standby hears F1's rounds", |s| s.partition_rounds_received > 0).await;

    // G's leader stops: its standby takes over, and F1's predictor takes the new leader's
    // rounds (a higher epoch) and hand-offs.
    active.stop().await;
    standby.wait_for(60.0, "G's standby takes over", |s| s.leadership_claims > 0).await;
    let client = session(Mode::Client, &ep).await;
    let taken = f1.stats.snapshot().handoffs_taken;
    let mut d = detection("p", now(), Pose::new(5.0, 5.0, 0.0));
    d.level = "G".into();
    within(30.0, "F1's predictor takes a hand-off from G's new leader", async {
        while f1.stats.snapshot().handoffs_taken == taken {
            d.stamp = Some(stamp_to_proto(now()));
            put(&client, keys().detections("cam"), &d).await;
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
    })
    .await;
    assert_eq!(f1.stats.snapshot().partition_rounds_superseded, 0, "the new leader's epoch is higher");
    client.close().await.unwrap();
    for node in [standby, f1] {
        node.stop().await;
    }
    router.close().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_partition_counts_and_drops_rounds_that_are_not_of_its_building() {
    let ep = endpoint(free_port());
    let router = router(&ep).await;
    let (g, f1) = tokio::join!(two_floors_with_failover("[\"G\"]", &ep), two_floors_with_failover("[\"F1\"]", &ep));
    g.wait_for(60.0, "G's predictor hears F1's rounds", |s| s.partition_rounds_received > 0).await;
    let client = session(Mode::Client, &ep).await;
    let key = keys().partition_rounds("F1");
    // Not a PartitionRound; a partition that is no level of the building; a hand-off on a
    // level it lacks.
    within(5.0, "put", client.put(&key, vec![0xffu8, 0xff, 0xff])).await.unwrap();
    let round =
        |partition: &str| proto::PartitionRound { partition: partition.into(), epoch: u64::MAX, ..Default::default() };
    put(&client, key.clone(), &round("X9")).await;
    let mut off = round("F1");
    off.handoffs.push(proto::PersonHandoff { person_id: "p".into(), level: "L9".into(), ..Default::default() });
    put(&client, key.clone(), &off).await;
    g.wait_for(60.0, "three rounds refused", |s| s.partition_rounds_invalid >= 3).await;
    // F1's own rounds still come and are taken.
    let before = g.stats.snapshot().partition_rounds_received;
    g.wait_for(60.0, "F1's rounds go on", |s| s.partition_rounds_received > before + 3).await;
    assert_eq!(g.stats.snapshot().handoffs_taken, 0);
    client.close().await.unwrap();
    for node in [g, f1] {
        node.stop().await;
    }
    router.close().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn two_foresight_run_processes_serve_the_two_floors_and_hand_a_person_over() {
    let ep = endpoint(free_port());
    let router = router(&ep).await;
    let dir = tempfile::tempdir().unwrap();
    let building = foresight_testkit::workspace_root().join("config/demo_two_floors");
    let config = |levels: &str| {
        let path = dir.path().join(format!("{}.toml", levels.trim_matches(|c: char| !c.is_alphanumeric())));
        let text = format!(
            "site = \"{SITE}\"\n[scenario]\ndir = \"{}\"\nlevels = {levels}\n[node]\nbelief_interval_s = 0.1\n{}",
            building.display(),
            client_of(&ep)
        );
        std::fs::write(&path, &text).unwrap();
        (path, Config::from_toml(&text, &dir.path().join("x.toml")).unwrap())
    };
    let ((g_path, g_config), (f1_path, _)) = (config("[\"G\"]"), config("[\"F1\"]"));
    let (g, f1) = (Process::run(&g_path), Process::run(&f1_path));
    let site = g_config.load_site().unwrap();
    let (gl, object) = (site.level_named("G").unwrap(), "office_1_desk_1");
    let region = site.region_of_object(gl, object).unwrap();

    let client = session(Mode::Client, &ep).await;
    let beliefs: Sub = within(5.0, "subscribe", client.declare_subscriber(keys().belief("*"))).await.unwrap();
    let on = |level: &str, t: f64| {
        let mut d = detection("p", t, Pose::new(5.0, 5.0, 0.0));
        d.level = level.into();
        d
    };
    let mut used = interaction("p", now(), object);
    used.level = "G".into();
    // Until G's process answers (both have started: each waits for the other's tables).
    let first = |level: &'static str| {
        let (client, beliefs, used, on) = (&client, &beliefs, &used, &on);
        async move {
            within(120.0, &format!("a belief of p on {level}"), async {
                loop {
                    if level == "G" {
                        put(client, keys().interactions("cam"), used).await;
                    }
                    put(client, keys().detections("cam"), &on(level, now())).await;
                    tokio::time::sleep(Duration::from_millis(100)).await;
                    if let Some((_, b)) =
                        drain::<proto::GoalBelief>(beliefs).into_iter().find(|(_, b)| b.level == level)
                    {
                        return b;
                    }
                }
            })
            .await
        }
    };
    let on_g = first("G").await;
    assert_eq!(on_g.last_region_id, Some(region.0));
    // Once F1's process holds p's hand-off (its counters, as its stats queryable answers
    // them), p is seen on F1: F1's process believes with p's last interaction on G.
    within(30.0, "F1's process takes p's hand-off", async {
        loop {
            let replies = within(5.0, "get stats", client.get(keys().stats("*"))).await.unwrap();
            while let Ok(reply) = replies.recv_async().await {
                let Ok(sample) = reply.result() else { continue };
                let stats: serde_json::Value = serde_json::from_slice(&sample.payload().to_bytes()).unwrap();
                if stats["handoffs_taken"].as_u64() > Some(0) {
                    return;
                }
            }
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
    })
    .await;
    let on_f1 = first("F1").await;
    assert_eq!(on_f1.last_region_id, Some(region.0), "the hand-off carried p's last interaction");
    assert_eq!(on_f1.regions.len(), site.regions().len());
    client.close().await.unwrap();
    let (err_g, err_f1) = (g.stop(), f1.stop());
    for err in [&err_g, &err_f1] {
        assert!(err.contains("every level's tables have come"), "{err}");
    }
    assert!(err_g.contains("person taken over by another level's predictor"), "{err_g}");
    router.close().await.unwrap();
}
