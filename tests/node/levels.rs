//! A site on a named building level (`[scenario] level`): an input on another level is
//! counted `other_level` and not admitted, whether it comes over Zenoh or from an adapter;
//! one on the site's level or on none is admitted; every output names the site's level;
//! and the node's recording replays, in process and with `foresight replay`, to the same
//! rounds, refusing the same inputs. And one node serving a whole building
//! (`[scenario] levels = "all"`): one track per person across levels, by id and by a
//! lift's exit, beliefs over both levels, a robot placed on its own level, its recording
//! replayed on the building it carries.

use super::harness::*;
use crate::util::{foresight, path_str, stderr, stdout};
use foresight::adapter::{AdapterInput, InputMessage};
use foresight::core::geometry::Pose;
use foresight::engine::Engine;
use foresight::files::scenario::ScenarioFiles as Files;
use foresight::files::LoadOptions;
use foresight::node::{codec, now, Config, Mode, NodeStats, Predictor, StatsHandle, ZenohSettings};
use foresight::proto;
use foresight::record::{replay, Pacing, Recorder, RecorderOptions, Recording, RecordingHeader};
use foresight::recorder_tap::{recorded_building, recorded_whole_building, recorder_hooks, whole_building_header};
use foresight::wire::{stamp_to_proto, SiteLevels};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;
use std::time::Duration;

/// The site's configuration: the room, on level `L1`, rounds every 0.1 s.
fn config_text() -> String {
    format!(
        "site = \"{SITE}\"\n[scenario]\ndir = \".\"\nlevel = \"L1\"\n\
         [node]\nbelief_interval_s = 0.1\nperson_ttl_s = 30.0\nstats_interval_s = 1.0\n"
    )
}

/// What `foresight run --record` writes as the header of a recording of `config` in `dir`.
fn header(dir: &Path, config: &Config, level: &SiteLevels) -> RecordingHeader {
    let files = Files::read_dir_or_builtin(dir).unwrap();
    RecordingHeader {
        site: SITE.into(),
        source: "the levels test".into(),
        config_toml: config_text(),
        scenario: foresight::record::ScenarioFiles {
            map_yaml: files.map_yaml.1,
            image_name: "map.pgm".into(),
            image: files.image.1,
            objects_yaml: files.objects.1,
            model_csv: std::fs::read_to_string(&config.model_file).unwrap(),
            level: level.name().map(str::to_owned),
        },
        building: None,
    }
}

fn on_level(mut d: proto::PersonDetection, level: &str) -> proto::PersonDetection {
    d.level = level.into();
    d
}

/// Waits (bounded) until the node's counters satisfy `pred`.
async fn counters(stats: &StatsHandle, what: &str, pred: impl Fn(&NodeStats) -> bool) -> NodeStats {
    within(20.0, what, async {
        loop {
            let s = stats.snapshot();
            if pred(&s) {
                return s;
            }
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    })
    .await
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn inputs_on_another_level_are_counted_and_not_admitted_and_replay_refuses_them_alike() {
    let dir = tempfile::tempdir().unwrap();
    foresight_testkit::write_room(dir.path());
    let config = Config::from_toml(&config_text(), &dir.path().join("foresight.toml")).unwrap();
    let loaded = config.load_scenario().unwrap();
    assert_eq!(loaded.level, None, "a plain map: the level is the key's");
    let building = config.load_site().unwrap();
    let mut settings = config.node_settings(Arc::new(building)).unwrap();
    let level = SiteLevels::of_building(&settings.building);
    assert_eq!(level, SiteLevels::named("L1"));
    let ep = endpoint(free_port());
    settings.zenoh = ZenohSettings::loopback(Mode::Peer, vec![ep.clone()], vec![]).to_zenoh().unwrap();
    let file = dir.path().join("levels.mcap");
    let recorder = Recorder::start(RecorderOptions::new(&file), header(dir.path(), &config, &level)).unwrap();

    let mut node = within(10.0, "predictor start", Predictor::start(settings)).await.unwrap();
    let (tap, adapter) = recorder_hooks(&recorder);
    node.add_input_tap(tap);
    node.add_adapter(adapter);
    let (stats, adapter_inputs) = (node.stats(), node.adapter_inputs());
    let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
    let task = tokio::spawn(async move { node.run(async move { stopped.await.ok() }).await.unwrap() });

    let client = session(Mode::Peer, &ep).await;
    inputs_routed(&client).await;
    let beliefs = within(5.0, "subscribe", client.declare_subscriber(keys().belief("*"))).await.unwrap();
    settle().await;
    let k = keys();
    // `other` on L2 (over Zenoh, and once through an adapter), `same` on L1, `plain` on none.
    let people = [
        ("other", "L2", Pose::new(4.0, 3.0, 0.0)),
        ("same", "L1", Pose::new(6.0, 4.0, 0.5)),
        ("plain", "", Pose::new(8.0, 5.0, 1.0)),
    ];
    for step in 0..5 {
        for (person, level, pose) in people {
            let pose = Pose::new(pose.x + 0.1 * f64::from(step), pose.y, pose.theta);
            put(&client, k.detections("cam"), &on_level(detection(person, now(), pose), level)).await;
        }
        tokio::time::sleep(Duration::from_millis(30)).await;
    }
    put(
        &client,
        k.interactions("cam"),
        &proto::Interaction { level: "L2".into(), ..interaction("other", now(), "bed_1") },
    )
    .await;
    let state = proto::RobotState {
        stamp: Some(stamp_to_proto(now())),
        robot_id: "r9".into(),
        pose: Some(proto::Pose2D { x: 2.0, y: 4.0, theta: 0.0 }),
        available: true,
        level: "B1".into(),
    };
    put(&client, k.robot_state("r9"), &state).await;
    let through_adapter = on_level(detection("other", now(), Pose::new(4.5, 3.0, 0.0)), "L2");
    adapter_inputs.send(AdapterInput::Message(InputMessage::Detection(through_adapter))).await.unwrap();

    // Every input reached the loop; the other level's were counted, nothing else dropped.
    let s = counters(&stats, "every input in", |s| {
        s.detections.received == 15
            && s.interactions.received == 1
            && s.robot_states.received == 1
            && s.detections.other_level == 6
    })
    .await;
    assert_eq!((s.detections.other_level, s.interactions.other_level, s.robot_states.other_level), (6, 1, 1));
    assert_eq!((s.detections.rejected(), s.interactions.rejected(), s.robot_states.rejected()), (0, 0, 0));
    assert_eq!(s.adapter_messages_invalid, 0);

    assert_eq!(s.people, 2, "only the admitted people are tracked");
    // Beliefs for the two admitted people at their last pose, from a round after every
    // input (`other`'s last detection came before theirs), each naming L1; none ever for
    // `other`.
    let at_last = |b: &proto::GoalBelief| {
        let (_, _, start) = people.iter().find(|p| p.0 == b.person_id).unwrap();
        b.person_pose.is_some_and(|p| (p.x - (start.x + 0.4)).abs() < 1e-6 && (p.y - start.y).abs() < 1e-6)
    };
    let mut seen: BTreeMap<String, Vec<proto::GoalBelief>> = BTreeMap::new();
    within(20.0, "beliefs of `same` and `plain` at their last poses", async {
        while !["same", "plain"].iter().all(|p| seen.get(*p).is_some_and(|bs| bs.iter().any(at_last))) {
            for (_, b) in drain::<proto::GoalBelief>(&beliefs) {
                seen.entry(b.person_id.clone()).or_default().push(b);
            }
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    })
    .await;
    assert_eq!(seen.keys().collect::<Vec<_>>(), ["plain", "same"], "no belief for the person on L2");
    assert!(seen.values().flatten().all(|b| b.level == "L1"), "{seen:?}");
    // The regions name the level too.
    let replies = within(5.0, "regions", client.get(k.regions())).await.unwrap();
    let reply = within(5.0, "a regions reply", replies.recv_async()).await.unwrap();
    let map: proto::RegionMap = codec::decode_bytes(&reply.result().unwrap().payload().to_bytes()).unwrap();
    assert_eq!((map.level.as_str(), map.regions.len()), ("L1", 4));
    client.close().await.unwrap();
    let _ = stop.send(());
    within(10.0, "predictor shutdown", task).await.unwrap();
    recorder.finish().unwrap();

    // Replayed as `foresight replay` does: the recorded building's level, the recorded
    // configuration's rule; the same rounds, and the same inputs refused.
    let recording = Recording::open(&file).unwrap();
    assert_eq!(recording.header.scenario.level.as_deref(), Some("L1"));
    let recorded = Config::from_toml_without_transports(&recording.header.config_toml, &file).unwrap();
    let loaded = recorded_building(&recording.header, &LoadOptions { model: None, ..recorded.load_options() }).unwrap();
    let level = recorded.site_level(loaded.level.as_deref()).unwrap();
    assert_eq!(level, SiteLevels::named("L1"));
    let scenario = Arc::new(loaded.scenario);
    let replay_on = |level: &SiteLevels| {
        let mut engine = Engine::new(scenario.clone(), recorded.node.engine());
        replay(&recording.events, &mut engine, level, Pacing::AsFastAsPossible, true, |_, _, _| {})
    };
    let r = replay_on(&level);
    assert_eq!((r.inputs, r.rejected, r.other_level), (18, 0, 8), "{r:?}");
    assert!(r.rounds >= 3 && r.beliefs > 0, "{r:?}");
    assert_eq!((r.rounds_compared, r.rounds_identical), (r.rounds, r.rounds), "{r:?}");
    // On an unnamed level the same recording admits nothing named, and gives other rounds.
    let unnamed = replay_on(&SiteLevels::unnamed());
    assert_eq!(unnamed.other_level, 8 + 5, "`same`'s L1 is another level there too");
    assert!(unnamed.rounds_identical < unnamed.rounds, "{unnamed:?}");

    let out = foresight(&["replay", &path_str(&file)]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(text.contains("replayed 18 inputs (0 rejected, 8 on other levels)"), "{text}");
    let identical = format!("identical to the recording: {} of {}", r.rounds, r.rounds);
    assert!(text.contains(&identical), "{text}");
}

/// Waits (bounded) until a belief that `pred` accepts has arrived on `sub`, keeping every
/// belief taken in `seen`; returns that belief.
async fn belief_seen(
    sub: &zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>,
    seen: &mut Vec<proto::GoalBelief>,
    what: &str,
    pred: impl Fn(&proto::GoalBelief) -> bool,
) -> proto::GoalBelief {
    within(20.0, what, async {
        loop {
            if let Some(b) = seen.iter().find(|b| pred(b)) {
                return b.clone();
            }
            seen.extend(drain::<proto::GoalBelief>(sub).into_iter().map(|(_, b)| b));
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    })
    .await
}

/// The shipped two-floor demo (`config/demo_two_floors`: the demo building as `G` and
/// `F1`, a lift at (5, 5) and stairs at (1, 5)) served whole: `[scenario] levels = "all"`;
/// the configuration and its text.
fn whole_building_config(dir: &Path) -> (Config, String) {
    let building = foresight_testkit::workspace_root().join("config/demo_two_floors");
    let text = format!(
        "site = \"{SITE}\"\n[scenario]\ndir = \"{}\"\nlevels = \"all\"\n\
         [scenario.sender_levels]\ncam-old = \"F1\"\n\
         [node]\nbelief_interval_s = 0.1\nperson_ttl_s = 30.0\nstats_interval_s = 1.0\n",
        building.display()
    );
    (Config::from_toml(&text, &dir.join("foresight.toml")).unwrap(), text)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn one_node_serves_every_level_and_a_person_who_takes_the_lift_keeps_one_belief() {
    let dir = tempfile::tempdir().unwrap();
    let (config, config_toml) = whole_building_config(dir.path());
    let building = Arc::new(config.load_site().unwrap());
    let per_level = building.levels()[0].scenario.regions.len();
    assert_eq!((building.levels().len(), building.regions().len()), (2, 2 * per_level));
    let mut settings = config.node_settings(building.clone()).unwrap();
    let ep = endpoint(free_port());
    settings.zenoh = ZenohSettings::loopback(Mode::Peer, vec![ep.clone()], vec![]).to_zenoh().unwrap();
    // Recorded as `foresight run --record` records a whole building.
    let file = dir.path().join("building.mcap");
    let building_file = foresight::files::building::building_file(&config.scenario_source()).unwrap();
    let model = config.load_options().model;
    let header = whole_building_header(SITE, config_toml, &building_file, model.as_deref()).unwrap();
    let recorder = Recorder::start(RecorderOptions::new(&file), header).unwrap();
    let mut node = within(10.0, "predictor start", Predictor::start(settings)).await.unwrap();
    let (tap, adapter) = recorder_hooks(&recorder);
    node.add_input_tap(tap);
    node.add_adapter(adapter);
    let stats = node.stats();
    let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
    let task = tokio::spawn(async move { node.run(async move { stopped.await.ok() }).await.unwrap() });

    let client = session(Mode::Peer, &ep).await;
    inputs_routed(&client).await;
    let k = keys();
    let beliefs = within(5.0, "subscribe", client.declare_subscriber(k.belief("*"))).await.unwrap();
    let placements = within(5.0, "subscribe", client.declare_subscriber(k.placement("*"))).await.unwrap();
    let _token = within(5.0, "token", client.liveliness().declare_token(k.robot_alive("up"))).await.unwrap();
    settle().await;

    // The region map: every region of both levels, numbered across the building, each
    // naming its level; the map itself names none.
    let replies = within(5.0, "regions", client.get(k.regions())).await.unwrap();
    let reply = within(5.0, "a regions reply", replies.recv_async()).await.unwrap();
    let map: proto::RegionMap = codec::decode_bytes(&reply.result().unwrap().payload().to_bytes()).unwrap();
    assert_eq!((map.level.as_str(), map.regions.len()), ("", 2 * per_level));
    for (i, r) in map.regions.iter().enumerate() {
        assert_eq!((r.id as usize, r.level.as_str()), (i, if i < per_level { "G" } else { "F1" }));
    }

    // A robot upstairs; the person walks to the lift on G, then is seen on F1 by the
    // same id (a camera on each floor, one person id across the hosts).
    let robot = |t: f64| proto::RobotState {
        stamp: Some(stamp_to_proto(t)),
        robot_id: "up".into(),
        pose: Some(proto::Pose2D { x: 8.0, y: 5.0, theta: 0.0 }),
        available: true,
        level: "F1".into(),
    };
    put(&client, k.robot_state("up"), &robot(now())).await;
    for step in 0..4 {
        let pose = Pose::new(3.5 + 0.3 * f64::from(step), 5.0, 0.0);
        put(&client, k.detections("cam-g"), &on_level(detection("p", now(), pose), "G")).await;
        tokio::time::sleep(Duration::from_millis(30)).await;
    }
    let on_g = |b: &proto::GoalBelief| b.level == "G" && b.person_pose.is_some_and(|p| (p.x - 4.4).abs() < 1e-6);
    let mut seen: Vec<proto::GoalBelief> = Vec::new();
    let g = belief_seen(&beliefs, &mut seen, "the belief on G at the last pose", on_g).await;
    assert_eq!(g.regions.len(), 2 * per_level, "over both levels");
    let upstairs: f64 = g.regions.iter().filter(|r| r.region_id as usize >= per_level).map(|r| r.probability).sum();
    assert!(upstairs > 0.0 && upstairs < 1.0, "{upstairs}");

    // Away from F1's lift, beyond the hand-over's 2 m: however long the steps below take on
    // a loaded machine, `p` is never the one who left by the lift.
    for step in 0..4 {
        let pose = Pose::new(5.5 + 0.6 * f64::from(step), 5.0, 0.0);
        put(&client, k.detections("cam-f1"), &on_level(detection("p", now(), pose), "F1")).await;
        tokio::time::sleep(Duration::from_millis(30)).await;
    }
    // An input on a level the building lacks is counted, not admitted.
    put(&client, k.detections("cam-b"), &on_level(detection("q", now(), Pose::new(4.0, 5.0, 0.0)), "B1")).await;
    let on_f1 = |b: &proto::GoalBelief| b.level == "F1" && b.person_pose.is_some_and(|p| (p.x - 7.3).abs() < 1e-6);
    belief_seen(&beliefs, &mut seen, "the belief on F1 at the last pose", on_f1).await;
    assert!(seen.iter().all(|b| b.person_id == "p"), "no belief for the person on B1");
    let s = counters(&stats, "every input in", |s| s.detections.received == 9).await;
    assert_eq!((s.detections.other_level, s.detections.rejected(), s.people), (1, 0, 1), "one track for p");

    // Another person, numbered by each floor's camera host: `g-5` is last seen at G's
    // lift, then `f-9` steps out of it on F1: the same person, whose track is handed over.
    put(&client, k.detections("cam-g"), &on_level(detection("g-5", now(), Pose::new(4.6, 5.0, 0.0)), "G")).await;
    counters(&stats, "`g-5` tracked", |s| s.people == 2).await;
    // Stamped a ride later (the demo's lift: 5 s per level), as the camera upstairs would.
    let out_of_the_lift = now() + 6.0;
    put(&client, k.detections("cam-f1"), &on_level(detection("f-9", out_of_the_lift, Pose::new(5.4, 5.2, 0.0)), "F1"))
        .await;
    let s = counters(&stats, "the hand-over", |s| s.tracker.handed_over == 1).await;
    assert_eq!(s.people, 2, "`p` and `f-9`, once `g-5`");

    // The robot on F1 is placed on F1 (by the site's default, the latency objective), on a
    // free cell of F1's map.
    let placed = within(20.0, "a placement of the robot upstairs", async {
        loop {
            if let Some((_, p)) = drain::<proto::Placement>(&placements).pop() {
                return p;
            }
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    })
    .await;
    assert_eq!((placed.robot_id.as_str(), placed.level.as_str()), ("up", "F1"));
    let target = placed.target.unwrap();
    let f1 = &building.levels()[1].scenario;
    let cell = f1.grid.cell_at(nalgebra::Point2::new(target.x, target.y)).unwrap();
    assert!(f1.grid.is_free(cell), "{target:?}");

    // An older camera host that names no level, configured on F1
    // (`[scenario.sender_levels]`): its person is on F1.
    put(
        &client,
        k.detections("cam-old"),
        &proto::PersonDetection { sensor_id: "cam-old".into(), ..detection("old", now(), Pose::new(8.0, 5.0, 0.0)) },
    )
    .await;
    let old = belief_seen(&beliefs, &mut seen, "the older camera's person's belief", |b| b.person_id == "old").await;
    assert_eq!(old.level, "F1");

    client.close().await.unwrap();
    let _ = stop.send(());
    within(10.0, "predictor shutdown", task).await.unwrap();
    recorder.finish().unwrap();

    // The recording replays to the same rounds on the building it carries, in process and
    // with `foresight replay`, refusing the same input.
    let recording = Recording::open(&file).unwrap();
    let recorded = Config::from_toml_without_transports(&recording.header.config_toml, &file).unwrap();
    let options = LoadOptions { model: None, ..recorded.load_options() };
    let site = Arc::new(recorded_whole_building(&recording.header, &options).unwrap().unwrap());
    assert_eq!(SiteLevels::of_building(&site), SiteLevels::of_building(&building));
    let mut engine = Engine::on_building(site.clone(), recorded.node.engine());
    // The recorded configuration's senders' levels, as `foresight replay` takes them.
    let levels = SiteLevels::of_building(&site).with_senders(&recorded.node.sender_levels);
    let r = replay(&recording.events, &mut engine, &levels, Pacing::AsFastAsPossible, true, |_, _, _| {});
    assert_eq!((r.inputs, r.rejected, r.other_level), (13, 0, 1), "{r:?}");
    assert!(r.rounds >= 3 && r.beliefs > 0 && r.placements > 0, "{r:?}");
    assert_eq!((r.rounds_compared, r.rounds_identical), (r.rounds, r.rounds), "{r:?}");
    let out = foresight(&["replay", &path_str(&file)]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(text.contains(&format!("identical to the recording: {} of {}", r.rounds, r.rounds)), "{text}");
}
