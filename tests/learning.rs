//! Online learning in the service: interactions through Zenoh are learned, saved to the
//! state file, reloaded by a restarted node, and give the same beliefs after the restart.

use crate::node::harness::*;
use foresight::core::geometry::Pose;
use foresight::core::model::{LearnedModel, TransitionCounts};
use foresight::core::scenario::Scenario;
use foresight::engine::LearningSettings;
use foresight::node::learning_state::{load_state, NodeLearning};
use foresight::node::{now, Mode, NodeParams};
use foresight::proto;
use std::collections::HashMap;
use std::path::Path;
use std::time::Duration;

const CAP_PER_PERSON: u32 = 30;

/// The room's own counts (`foresight_testkit::room`).
fn configured() -> TransitionCounts {
    foresight_testkit::every_pair_twice()
}

fn params(state_file: &Path) -> NodeParams {
    let mut p = fast_params();
    p.learning = Some(NodeLearning {
        state_file: state_file.into(),
        configured: configured(),
        alpha: 1.0,
        // The beliefs checked below are the posterior's: no choice of prior.
        settings: LearningSettings {
            weight: 1.0,
            max_per_person_per_hour: CAP_PER_PERSON,
            max_per_sensor_per_hour: 10_000,
            choose: false,
            ..LearningSettings::default()
        },
    });
    p
}

/// A day at the room: 12 residents, each with a routine of 20 interactions (bed → table →
/// refrigerator → sofa ... with a habit of their own), and one sensor glitch that reports
/// the same person at the bed and the sofa 100 times (over the per-person cap).
fn day() -> Vec<(String, &'static str)> {
    let objects = ["bed_1", "table_1", "fridge_1", "sofa_1"];
    let mut out = Vec::new();
    for p in 0..12 {
        for k in 0..20usize {
            // Resident p goes round the room with a stride of 1 or 3 (their habit).
            let stride = if p % 3 == 0 { 3 } else { 1 };
            out.push((format!("resident{p}"), objects[(p + k * stride) % 4]));
        }
    }
    for k in 0..101 {
        out.push(("glitch".to_string(), if k % 2 == 0 { "bed_1" } else { "sofa_1" }));
    }
    out
}

fn class_of(object: &str) -> &'static str {
    match object {
        "bed_1" => "bed",
        "table_1" => "table",
        "fridge_1" => "refrigerator",
        "sofa_1" => "sofa",
        _ => unreachable!(),
    }
}

/// What the day should teach, counted here: consecutive pairs per person, at most the cap
/// per person and hour of stamps.
fn expected(day: &[(String, &'static str)], stamp: impl Fn(usize) -> f64) -> (TransitionCounts, u64) {
    let mut last: HashMap<&str, &str> = HashMap::new();
    let mut used: HashMap<(&str, i64), u32> = HashMap::new();
    let (mut counts, mut capped) = (TransitionCounts::new(), 0);
    for (i, (person, object)) in day.iter().enumerate() {
        if let Some(prev) = last.insert(person, object) {
            let n = used.entry((person, (stamp(i) / 3600.0).floor() as i64)).or_default();
            if *n < CAP_PER_PERSON {
                counts.add(class_of(prev), class_of(object), 1);
                *n += 1;
            } else {
                capped += 1;
            }
        }
    }
    (counts, capped)
}

/// The belief the node gives `person` after an interaction at the bed and one detection.
async fn belief_after_the_bed(humans: &zenoh::Session, watcher: &zenoh::Session, person: &str) -> proto::GoalBelief {
    let sub = within(5.0, "subscribe", watcher.declare_subscriber(keys().belief(person))).await.unwrap();
    settle().await;
    put(humans, keys().interactions("cam"), &interaction(person, now(), "bed_1")).await;
    tokio::time::sleep(Duration::from_millis(100)).await;
    put(humans, keys().detections("cam"), &detection(person, now(), Pose::new(4.0, 5.0, -0.3))).await;
    within(5.0, "a belief", async {
        loop {
            if let Some((_, b)) = drain::<proto::GoalBelief>(&sub).pop() {
                return b;
            }
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    })
    .await
}

/// The belief expected from the learned model `counts`, computed here from the scenario.
fn expected_belief(scenario: &Scenario, counts: &TransitionCounts, b: &proto::GoalBelief) -> Vec<f64> {
    let mut learned = LearnedModel::new(configured(), 1.0, 1.0).unwrap();
    learned.set_observed(counts.clone());
    let priors = scenario.priors_for(&learned.model(scenario.objects.iter().map(|o| o.class.as_str())));
    let p = b.person_pose.unwrap();
    scenario.belief_with(&priors, &Pose::new(p.x, p.y, p.theta), scenario.region_of_object("bed_1")).probabilities()
}

fn by_region(b: &proto::GoalBelief, n: usize) -> Vec<f64> {
    let mut out = vec![0.0; n];
    for r in &b.regions {
        out[r.region_id as usize] = r.probability;
    }
    out
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_day_of_interactions_is_learned_saved_and_survives_a_restart() {
    let dir = std::env::temp_dir().join(format!("foresight-learning-it-{}", std::process::id()));
    let state = dir.join("learned.csv");
    let _ = std::fs::remove_dir_all(&dir);
    let scenario = room();
    let day = day();

    let (node, ep) = start_peer_predictor(room(), params(&state)).await;
    let humans = session(Mode::Peer, &ep).await;
    let watcher = session(Mode::Peer, &ep).await;
    inputs_routed(&humans).await;
    settle().await;
    let t0 = now();
    let stamp = |i: usize| t0 + i as f64 * 0.001;
    let (want, capped) = expected(&day, stamp);
    assert!(want.total() > 200 && capped > 0, "the day teaches {} and caps {capped}", want.total());
    for (i, (person, object)) in day.iter().enumerate() {
        put(&humans, keys().interactions("cam"), &interaction(person, stamp(i), object)).await;
        if i % 50 == 49 {
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    }
    let stats = node
        .wait_for(10.0, "the day learned", |s| s.learning.learned + s.learning.capped_person >= want.total() + capped)
        .await;
    assert_eq!((stats.learning.learned, stats.learning.capped_person), (want.total(), capped));
    assert_eq!(stats.learning.capped_sensor, 0);
    let before = belief_after_the_bed(&humans, &watcher, "visitor1").await;
    let n = scenario.regions.len();
    let expect = expected_belief(&scenario, &want, &before);
    for (got, want) in by_region(&before, n).iter().zip(&expect) {
        assert!((got - want).abs() < 1e-9, "{:?} vs {expect:?}", by_region(&before, n));
    }
    // The learned habit moves the belief away from the configured model's.
    let p = before.person_pose.unwrap();
    let configured_belief =
        scenario.belief(&Pose::new(p.x, p.y, p.theta), scenario.region_of_object("bed_1")).probabilities();
    let moved: f64 = by_region(&before, n).iter().zip(&configured_belief).map(|(a, b)| (a - b).abs()).sum();
    assert!(moved > 0.01, "learning changed the belief by only {moved}");
    humans.close().await.unwrap();
    watcher.close().await.unwrap();
    node.stop().await;
    // The state file holds exactly the learned counts (the visitor's single interaction
    // taught nothing).
    assert_eq!(load_state(&state).unwrap(), want);

    // A restarted node reloads them: the same belief for the same pose and last region.
    let (node, ep) = start_peer_predictor(room(), params(&state)).await;
    let humans = session(Mode::Peer, &ep).await;
    let watcher = session(Mode::Peer, &ep).await;
    let after = belief_after_the_bed(&humans, &watcher, "visitor2").await;
    assert_eq!(after.person_pose, before.person_pose);
    for (a, b) in by_region(&after, n).iter().zip(by_region(&before, n)) {
        assert!((a - b).abs() < 1e-12, "{after:?} vs {before:?}");
    }
    humans.close().await.unwrap();
    watcher.close().await.unwrap();
    let stats = node.stop().await;
    assert_eq!(stats.learning.learned, 0, "nothing new learned after the restart");
    assert_eq!(load_state(&state).unwrap(), want);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_corrupt_state_file_stops_the_start_with_its_name_and_line() {
    let dir = std::env::temp_dir().join(format!("foresight-learning-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let state = dir.join("learned.csv");
    std::fs::write(&state, "from,to,count\nbed,sofa,2\nbed,table,-1\n").unwrap();
    let runtime = tokio::runtime::Builder::new_multi_thread().worker_threads(1).enable_all().build().unwrap();
    let settings = foresight::node::NodeSettings {
        site: SITE.into(),
        building: std::sync::Arc::new(foresight::core::building::Building::single(room())),
        zenoh: foresight::node::ZenohSettings::loopback(Mode::Peer, vec![endpoint(free_port())], vec![])
            .to_zenoh()
            .unwrap(),
        params: params(&state),
    };
    let err = match runtime.block_on(foresight::node::Predictor::start(settings)) {
        Ok(_) => panic!("started on a corrupt state file"),
        Err(e) => e.to_string(),
    };
    assert!(err.contains("learned.csv") && err.contains("line 3") && err.contains("-1"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `foresight model show|export|reset` on a config whose `[learning]` names a state file.
#[test]
fn the_model_command_shows_exports_and_resets_the_learned_counts() {
    use crate::util::{foresight, path_str, stdout};
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("interaction_model.csv"), "from,to,count\nbed,sofa,2\nsofa,bed,1\n").unwrap();
    std::fs::write(dir.path().join("learned.csv"), "from,to,count\nbed,sofa,1\nbed,table,3\n").unwrap();
    let config = dir.path().join("foresight.toml");
    std::fs::write(
        &config,
        "site = \"home\"\n[learning]\nenabled = true\nstate_file = \"learned.csv\"\nweight = 2.0\n",
    )
    .unwrap();
    let c = path_str(&config);
    let choice = dir.path().join("learned.choice.json");
    std::fs::write(&choice, r#"{"candidates": ["configured", "learned"], "totals": [-9.5, -7.25], "walks": 4}"#)
        .unwrap();
    let show = foresight(&["model", "show", "--config", &c]);
    assert!(show.status.success(), "{show:?}");
    let text = stdout(&show);
    assert!(text.contains("learned 4 transitions") && text.contains("bed,table,3"), "{text}");
    // 2.25 nats ahead over 4 walks, over the default margin of 1: the posterior is in use.
    assert!(text.contains("prior: the posterior") && text.contains("over 4 walks") && text.contains("+2.25"), "{text}");
    // Posterior row bed (w = 2, α = 1, vocabulary {bed, sofa, table}): sofa 2·2 + 1 + 1 = 6,
    // table 3 + 1 = 4, bed 1: the most likely next class after the bed is the sofa, 6/11.
    assert!(text.contains(&format!("{:.3}", 6.0 / 11.0)), "{text}");
    let out = dir.path().join("exported.csv");
    assert!(foresight(&["model", "export", &path_str(&out), "--config", &c]).status.success());
    // w · configured + learned: bed→sofa 2·2 + 1, bed→table 3, sofa→bed 2·1.
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "from,to,count\nbed,sofa,5\nbed,table,3\nsofa,bed,2\n");
    assert!(foresight(&["model", "reset", "--config", &c]).status.success());
    assert_eq!(load_state(&dir.path().join("learned.csv")).unwrap(), TransitionCounts::new());
    assert!(!choice.exists(), "reset forgets the prior choice too");
    let off = dir.path().join("off.toml");
    std::fs::write(&off, "site = \"home\"\n").unwrap();
    let refused = foresight(&["model", "show", "--config", &path_str(&off)]);
    assert!(!refused.status.success() && crate::util::stderr(&refused).contains("not enabled"));
}

/// The prior choice through Zenoh: walks between the bed and the sofa, which the learned
/// counts predict far better than the room's uniform configured model, make the node
/// predict with the posterior; the choice is saved beside the counts and a restarted node
/// predicts with the posterior from its start.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_prior_choice_is_learned_from_walks_and_survives_a_restart() {
    use foresight::engine::PriorInUse;
    use foresight::node::learning_state::{choice_file, load_choice};
    let dir = tempfile::tempdir().unwrap();
    let state = dir.path().join("learned.csv");
    std::fs::write(&state, "from,to,count\nbed,sofa,200\nsofa,bed,200\n").unwrap();
    let mut p = params(&state);
    p.learning.as_mut().unwrap().settings.choose = true;
    let (node, ep) = start_peer_predictor(room(), p.clone()).await;
    let humans = session(Mode::Peer, &ep).await;
    inputs_routed(&humans).await;
    settle().await;
    let stats = node.wait_for(5.0, "stats", |s| s.learning.prior.is_some()).await;
    assert_eq!(stats.learning.prior, Some(PriorInUse::Configured), "no walk scored yet");
    // Stamps 1 s apart (the walk is scored once a second of stamps), sent every 0.45 s:
    // from 1.5 s behind the clock they end 6.5 s ahead of it, within the stamp window
    // (10 s), and the person stays visible (fixes at most 2 s old).
    let mut t = now() - 1.5;
    put(&humans, keys().interactions("cam"), &interaction("walker", t, "bed_1")).await;
    tokio::time::sleep(Duration::from_millis(450)).await;
    for walk in 0..3 {
        let (from, to, object, yaw) =
            if walk % 2 == 0 { (2.0, 10.0, "sofa_1", 0.0) } else { (10.0, 2.0, "bed_1", std::f64::consts::PI) };
        for k in 0..5 {
            t += 1.0;
            let x = from + (to - from) * k as f64 / 4.0;
            put(&humans, keys().detections("cam"), &detection("walker", t, Pose::new(x, 6.5, yaw))).await;
            tokio::time::sleep(Duration::from_millis(450)).await;
        }
        t += 0.5;
        put(&humans, keys().interactions("cam"), &interaction("walker", t, object)).await;
        tokio::time::sleep(Duration::from_millis(450)).await;
    }
    let stats = node.wait_for(10.0, "three walks scored", |s| s.learning.walks_scored >= 3).await;
    assert_eq!(stats.learning.walks_scored, 3);
    assert_eq!(stats.tracker.stamps_out_of_window, 0);
    assert_eq!(stats.learning.prior, Some(PriorInUse::Learned));
    humans.close().await.unwrap();
    node.stop().await;
    let saved = load_choice(&choice_file(&state)).unwrap().expect("the choice was saved");
    assert_eq!(saved.walks, 3);
    assert!(saved.totals[1] > saved.totals[0] + 1.0, "{saved:?}");

    // The restarted node starts with the posterior, and has scored nothing itself.
    let (node, _ep) = start_peer_predictor(room(), p).await;
    let stats = node.wait_for(5.0, "stats", |s| s.learning.prior.is_some()).await;
    assert_eq!((stats.learning.prior, stats.learning.walks_scored), (Some(PriorInUse::Learned), 0));
    node.stop().await;
    assert_eq!(load_choice(&choice_file(&state)).unwrap(), Some(saved));
}
