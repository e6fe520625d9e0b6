//! A building learns from its own recordings: a short synthetic day driven through the
//! node on loopback with the recorder attached gives back, from the recording alone, the
//! walks the day simulated; `foresight eval --from` and `foresight model fit --from` on
//! the recording print what `eval DIR` and `model fit DIR` print on the same walks written
//! as the directory's `trajectories.csv`.

use crate::day::{day_through_node, short_day_in, Route};
use crate::node::harness::SITE;
use crate::util::{foresight, path_str, stderr, stdout};
use foresight::core::geometry::{angle_difference, Pose};
use foresight::core::scenario::Scenario;
use foresight::core::trajectory::Trajectory;
use foresight::files::scenario::{build_scenario, ScenarioFiles as Files};
use foresight::files::LoadOptions;
use foresight::node::NodeParams;
use foresight::record::{
    reconstruct, replay, Event, InputKind, Pacing, Recorder, RecorderOptions, Recording, RecordingHeader,
};
use foresight::recorder_tap::RecorderTap;
use foresight_day::plan::Segment;
use foresight_day::sim::DAY_START;
use foresight_day::{run, Day, Policy};
use std::path::Path;

/// What a recording of the node in the room of `dir` (`foresight_testkit::write_room`) carries, and the
/// room's files.
fn room_header(dir: &Path) -> (RecordingHeader, Files) {
    let files = Files::read_dir_or_builtin(dir).unwrap();
    let header = RecordingHeader {
        site: SITE.into(),
        source: "the walks test".into(),
        config_toml: format!("site = \"{SITE}\"\n"),
        scenario: foresight::record::ScenarioFiles {
            map_yaml: files.map_yaml.1.clone(),
            image_name: "map.pgm".into(),
            image: files.image.1.clone(),
            objects_yaml: files.objects.1.clone(),
            model_csv: files.model.as_ref().unwrap().1.clone(),
            level: None,
        },
        building: None,
    };
    (header, files)
}

/// One walk as compared: person, start and goal objects, (t, x, y, θ) per pose.
type Compared = (String, Option<usize>, usize, Vec<(f64, f64, f64, f64)>);

/// The walks the day should give back, from its plan alone: the day detects every person
/// at every step and reports an interaction at the first step of each dwell (after that
/// step's detection), so a walk from A to B is the person's poses at the steps after the
/// first step of the dwell at A up to the first step of the dwell at B; (start, goal,
/// poses) in the order the walks began, and per person the steps after their last
/// interaction.
fn simulated_walks(day: &Day) -> (Vec<(f64, Compared)>, u64) {
    let s = &day.settings;
    let steps = (s.duration_s / s.step_s).round() as usize;
    let times: Vec<f64> = (0..=steps).map(|k| k as f64 * s.step_s).collect();
    let mut walks = Vec::new();
    let mut after_last = 0;
    for person in &day.people {
        // The first step in each segment (None: the day ended before it).
        let first_step = |segment: usize| times.iter().copied().find(|&t| person.segment_at(t) == segment);
        let mut last_interaction = None;
        for (i, segment) in person.segments.iter().enumerate() {
            if let Segment::Dwell { .. } = segment {
                last_interaction = first_step(i).or(last_interaction);
            }
            let Segment::Walk { goal_object, .. } = segment else { continue };
            let Segment::Dwell { object: start, .. } = person.segments[i - 1] else { panic!("a walk follows a dwell") };
            let (Some(t0), Some(t1)) = (first_step(i - 1), first_step(i + 1)) else { continue };
            let poses = times
                .iter()
                .filter(|&&t| t0 < t && t <= t1)
                .map(|&t| {
                    let p = person.at(&day.scenario, t).pose;
                    ((DAY_START + t) - (DAY_START + t0), p.x, p.y, p.theta)
                })
                .collect();
            walks.push((t0, (person.id.clone(), Some(start), *goal_object, poses)));
        }
        let last = last_interaction.expect("a day starts with a dwell");
        after_last += times.iter().filter(|&&t| t > last).count() as u64;
    }
    walks.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1 .0.cmp(&b.1 .0)));
    (walks, after_last)
}

/// The recorded building, built as `eval --from` builds it.
fn recorded_scenario(header: &RecordingHeader) -> Scenario {
    foresight::recorder_tap::recorded_building(header, &LoadOptions::default()).unwrap().scenario
}

/// `trajectories.csv` with every number in full (Rust's shortest round-trip form), so
/// that the file holds exactly the walks.
fn trajectories_csv(scenario: &Scenario, walks: &[Trajectory]) -> String {
    let mut out = String::from("trajectory_id,t,x,y,theta,start_object,goal_object\n");
    for w in walks {
        let start = &scenario.objects[w.start_object.unwrap()].id;
        let goal = &scenario.objects[w.goal_object].id;
        for p in &w.poses {
            out.push_str(&format!("{},{},{},{},{},{start},{goal}\n", w.id, p.t, p.pose.x, p.pose.y, p.pose.theta));
        }
    }
    out
}

/// Stdout without the lines that differ by nature (the run time, the walks' origin).
fn comparable(out: &str) -> Vec<&str> {
    out.lines()
        .filter(|l| !l.starts_with("run time:") && !l.starts_with("walks from ") && !l.starts_with('#'))
        .filter(|l| !l.starts_with("source = "))
        .collect()
}

/// Drives `day` through the node by `route` with a recorder writing `file` (nothing
/// dropped) and checks the day's figures; returns the node's parameters (the paper's
/// belief placed by Eq. 9).
async fn record_day(day: Day, file: &Path, header: RecordingHeader, route: Route) -> NodeParams {
    let recorder = Recorder::start(RecorderOptions::new(file), header).unwrap();
    let (tap, adapter) = (RecorderTap(recorder.handle()), RecorderTap(recorder.handle()));
    let expected = run(&day, Policy::Paper);
    let params = NodeParams { objective: foresight_engine::PlacementObjective::Eq9, ..NodeParams::default() };
    day_through_node(day, expected, params.clone(), route, move |node| {
        node.add_input_tap(Box::new(tap));
        node.add_adapter(Box::new(adapter));
    })
    .await;
    let summary = tokio::task::spawn_blocking(move || recorder.finish()).await.unwrap().unwrap();
    assert_eq!(summary.dropped, 0);
    params
}

/// A temporary directory holding the tests' room as the scenario directory `site`.
fn room_site() -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let site = dir.path().join("site");
    std::fs::create_dir(&site).unwrap();
    foresight_testkit::write_room(&site);
    (dir, site)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_day_recorded_through_the_node_gives_back_its_walks_and_eval_from_scores_them() {
    let (dir, site) = room_site();
    let (header, files) = room_header(&site);
    let day = short_day_in(build_scenario(files, &LoadOptions::default()).unwrap().scenario);
    let (simulated, after_last) = simulated_walks(&day);
    assert!(simulated.len() >= 4, "the day must have walks to compare: {}", simulated.len());
    let people = day.people.len() as u64;
    let detections = people * ((day.settings.duration_s / day.settings.step_s).round() as u64 + 1);

    // The day through the node, recorded.
    let file = dir.path().join("day.mcap");
    record_day(day, &file, header, Route::Zenoh).await;

    // The walks from the recording alone equal the simulated ones.
    let recording = Recording::open(&file).unwrap();
    let scenario = recorded_scenario(&recording.header);
    let walks = reconstruct(&[recording], &scenario, &Default::default(), NodeParams::default().tracker).unwrap();
    assert_eq!((walks.people as u64, walks.detections), (people, detections));
    assert_eq!(walks.walks.len(), simulated.len(), "{:?}", walks.skipped);
    for (got, (t0, want)) in walks.walks.iter().zip(&simulated) {
        let t = &got.trajectory;
        assert_eq!((&got.person_id, t.start_object, t.goal_object), (&want.0, want.1, want.2), "{}", t.id);
        assert!((got.start_stamp - (DAY_START + t0)).abs() < 1e-6, "{}: starts at {}", t.id, got.start_stamp);
        assert_eq!(t.poses.len(), want.3.len(), "{}", t.id);
        for (p, &(wt, x, y, theta)) in t.poses.iter().zip(&want.3) {
            // Stamps go through protobuf as whole nanoseconds; positions as sensor pose,
            // bearing and range, and back.
            assert!((p.t - wt).abs() < 1e-6, "{}: t {} vs {wt}", t.id, p.t);
            assert!((p.pose.x - x).abs() < 1e-9 && (p.pose.y - y).abs() < 1e-9, "{}: {:?} vs ({x}, {y})", t.id, p.pose);
            assert!(angle_difference(p.pose.theta, theta).abs() < 1e-9, "{}: θ {} vs {theta}", t.id, p.pose.theta);
        }
    }
    // What is in no walk: each person's detection at their first interaction, and those
    // after their last one; nothing else.
    let s = &walks.skipped;
    assert_eq!((s.detections_before_first_interaction, s.detections_after_last_interaction), (people, after_last));
    assert_eq!(walks.poses() + people + after_last, detections, "{s:?}");

    // `eval --from` prints what `eval DIR` prints on the same walks as trajectories.csv.
    let same = dir.path().join("same");
    std::fs::create_dir(&same).unwrap();
    foresight_testkit::write_room(&same);
    std::fs::write(same.join("trajectories.csv"), trajectories_csv(&scenario, &walks.trajectories())).unwrap();
    let from = foresight(&["eval", "--from", &path_str(&file), "--quick"]);
    assert!(from.status.success(), "{}", stderr(&from));
    let from_text = stdout(&from);
    let first = from_text.lines().next().unwrap();
    let n = walks.walks.len();
    assert!(
        first.starts_with(&format!(
            "walks from {}: {n} walks ({} poses) of {people} people",
            file.display(),
            walks.poses()
        )),
        "{first}"
    );
    assert!(first.contains(&format!("{people} detections before the person's first interaction")), "{first}");
    let dir_run = foresight(&["eval", &path_str(&same), "--quick"]);
    assert!(dir_run.status.success(), "{}", stderr(&dir_run));
    assert!(from_text.contains(&format!("1 floors, {n} test trajectories")), "{from_text}");
    assert_eq!(comparable(&from_text), comparable(&stdout(&dir_run)));

    // `eval --from F --train-from G` trains as `eval DIR` does on G's walks as
    // train_trajectories.csv (here G is F: the walks train and test).
    let trained = dir.path().join("trained");
    std::fs::create_dir(&trained).unwrap();
    foresight_testkit::write_room(&trained);
    let csv = trajectories_csv(&scenario, &walks.trajectories());
    std::fs::write(trained.join("trajectories.csv"), &csv).unwrap();
    std::fs::write(trained.join("train_trajectories.csv"), &csv).unwrap();
    let train_from = foresight(&["eval", "--from", &path_str(&file), "--train-from", &path_str(&file), "--quick"]);
    assert!(train_from.status.success(), "{}", stderr(&train_from));
    let train_text = stdout(&train_from);
    let note = format!("{n} walks of {} train the interaction model of every row", file.display());
    assert!(train_text.contains(&note), "{train_text}");
    let trained_dir = foresight(&["eval", &path_str(&trained), "--quick"]);
    assert!(trained_dir.status.success(), "{}", stderr(&trained_dir));
    let without_notes = |out: &str| -> Vec<String> {
        comparable(out).into_iter().filter(|l| !l.contains(" train the interaction model")).map(str::to_owned).collect()
    };
    assert_eq!(without_notes(&train_text), without_notes(&stdout(&trained_dir)));
    assert_ne!(comparable(&train_text), comparable(&from_text), "training on the walks changes the rows");
    let alone = foresight(&["eval", "--train-from", &path_str(&file), "--quick"]);
    assert_eq!(alone.status.code(), Some(2), "--train-from without --from: {}", stderr(&alone));

    // `model fit --from` fits what `model fit DIR` fits on them.
    let fit_from = foresight(&["model", "fit", "--from", &path_str(&file)]);
    assert!(fit_from.status.success(), "{}", stderr(&fit_from));
    let fit_dir = foresight(&["model", "fit", &path_str(&same)]);
    assert!(fit_dir.status.success(), "{}", stderr(&fit_dir));
    let fit_text = stdout(&fit_from);
    assert!(fit_text.contains(&format!("walks = {n}\n")), "{fit_text}");
    assert!(fit_text.contains(&format!("source = \"{}\"", file.display())), "{fit_text}");
    assert_eq!(comparable(&fit_text), comparable(&stdout(&fit_dir)));
    // The fit is TOML, the walks' summary among its comments.
    let table: toml::Table = toml::from_str(&fit_text).unwrap();
    assert!(table.contains_key("likelihood") && table.contains_key("filter"), "{fit_text}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_day_fed_through_an_adapter_is_recorded_as_zenoh_inputs_and_replays_to_identical_rounds() {
    // What a ROS 2 or LCM site records: every input an adapter fed the node is in the
    // recording, on the key a native sender would have used, with the one receive time the
    // engine admitted it with, and the robots' leases, so the recording replays exactly.
    let dir = tempfile::tempdir().unwrap();
    foresight_testkit::write_room(dir.path());
    let (header, files) = room_header(dir.path());
    let day = short_day_in(build_scenario(files, &LoadOptions::default()).unwrap().scenario);
    let people = day.people.len() as u64;
    let detections = people * ((day.settings.duration_s / day.settings.step_s).round() as u64 + 1);
    let robots = day.settings.robots as u64;
    let file = dir.path().join("adapter_day.mcap");
    let mut params = record_day(day, &file, header, Route::Adapter).await;

    let recording = Recording::open(&file).unwrap();
    let count = |k: InputKind, key_part: &str| {
        let of_kind = |e: &&Event| matches!(e, Event::Input { kind, key, .. } if *kind == k && key.contains(key_part));
        recording.events.iter().filter(of_kind).count() as u64
    };
    assert_eq!(count(InputKind::Detection, &format!("foresight/{SITE}/detections/")), detections);
    assert!(count(InputKind::Interaction, &format!("foresight/{SITE}/interactions/")) >= people);
    assert!(count(InputKind::RobotState, "/state") >= robots);
    let leases = recording.events.iter().filter(|e| matches!(e, Event::RobotLease { lease_s: 30.0, .. })).count();
    assert_eq!(leases as u64, robots);

    // Replayed through an engine with the node's settings (the day's virtual time needs
    // the stamp window the node ran with): every round byte-identical.
    params.tracker.stamp_window_s = f64::INFINITY;
    let scenario = std::sync::Arc::new(recorded_scenario(&recording.header));
    let mut engine = foresight::engine::Engine::new(scenario, params.engine());
    let stats =
        replay(&recording.events, &mut engine, &Default::default(), Pacing::AsFastAsPossible, true, |_, _, _| {});
    assert_eq!(stats.rejected, 0);
    assert!(stats.rounds >= 10 && stats.placements > 0, "{stats:?}");
    assert_eq!((stats.rounds_compared, stats.rounds_identical), (stats.rounds, stats.rounds), "{stats:?}");
}

#[test]
fn a_recording_without_walks_or_no_recording_at_all_is_an_error_naming_the_file() {
    use foresight::proto;
    use foresight::wire::stamp_to_proto;
    use prost::Message as _;
    let (dir, site) = room_site();
    let (header, _) = room_header(&site);
    // One person who interacts once and walks on: no walk ends.
    let file = dir.path().join("once.mcap");
    let mut sink = foresight::record::McapSink::create(&file, &header, 1 << 16).unwrap();
    let t0 = 1_000.0;
    let interaction = proto::Interaction {
        stamp: Some(stamp_to_proto(t0)),
        sensor_id: "cam".into(),
        person_id: "p".into(),
        object_id: "bed_1".into(),
        object_class: String::new(),
        position: None,
        level: String::new(),
    };
    sink.input("foresight/test/interactions/cam", "foresight.v1.Interaction", &interaction.encode_to_vec(), t0)
        .unwrap();
    for k in 1..=3 {
        let d = crate::node::harness::detection(
            "p",
            t0 + k as f64,
            foresight::core::geometry::Pose::new(2.0 + k as f64, 6.0, 0.0),
        );
        sink.input("foresight/test/detections/cam", "foresight.v1.PersonDetection", &d.encode_to_vec(), t0 + k as f64)
            .unwrap();
    }
    sink.finish(0, None).unwrap();
    for args in [vec!["eval", "--from"], vec!["model", "fit", "--from"]] {
        let out = foresight(&[&args[..], &[path_str(&file).as_str()]].concat());
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stdout(&out));
        let err = stderr(&out);
        assert!(err.contains("once.mcap: no walk to reconstruct"), "{args:?}: {err}");
        assert!(err.contains("3 detections after the person's last interaction (unfinished walk)"), "{err}");
        assert!(err.contains("1 people with one interaction"), "{err}");
    }

    let not_mcap = dir.path().join("notes.mcap");
    std::fs::write(&not_mcap, "hello").unwrap();
    let out = foresight(&["eval", "--from", &path_str(&not_mcap)]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("notes.mcap"), "{}", stderr(&out));
    // `model fit` needs walks from somewhere.
    let out = foresight(&["model", "fit"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("--from"), "{}", stderr(&out));
}

/// A recording of one walk, bed → sofa, in the room of `dir`.
fn one_walk_recording(dir: &Path, file: &Path) {
    one_walk_recording_with(dir, file, None);
}

/// [`one_walk_recording`], its recorded configuration `config_toml` when given.
fn one_walk_recording_with(dir: &Path, file: &Path, config_toml: Option<&str>) {
    use foresight::proto;
    use foresight::wire::stamp_to_proto;
    use prost::Message as _;
    let (mut header, _) = room_header(dir);
    if let Some(text) = config_toml {
        header.config_toml = text.into();
    }
    let mut sink = foresight::record::McapSink::create(file, &header, 1 << 16).unwrap();
    let interaction = |t: f64, object: &str| proto::Interaction {
        stamp: Some(stamp_to_proto(t)),
        sensor_id: "cam".into(),
        person_id: "p".into(),
        object_id: object.into(),
        object_class: String::new(),
        position: None,
        level: String::new(),
    };
    let t0 = 1_000.0;
    let put = |sink: &mut foresight::record::McapSink, m: proto::Interaction| {
        let t = m.stamp.unwrap().seconds as f64 + f64::from(m.stamp.unwrap().nanos) * 1e-9;
        sink.input("foresight/test/interactions/cam", "foresight.v1.Interaction", &m.encode_to_vec(), t).unwrap();
    };
    put(&mut sink, interaction(t0, "bed_1"));
    for k in 1..=8 {
        let t = t0 + k as f64;
        let pose = foresight::core::geometry::Pose::new(1.5 + k as f64, 6.5, 0.0);
        let d = crate::node::harness::detection("p", t, pose);
        sink.input("foresight/test/detections/cam", "foresight.v1.PersonDetection", &d.encode_to_vec(), t).unwrap();
    }
    put(&mut sink, interaction(t0 + 9.0, "sofa_1"));
    sink.finish(0, None).unwrap();
}

#[test]
fn training_on_another_buildings_recording_is_an_error_naming_both_files() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    for d in [&a, &b] {
        std::fs::create_dir(d).unwrap();
        foresight_testkit::write_room(d);
    }
    // Building b: the same room with its table moved.
    let objects =
        std::fs::read_to_string(b.join("objects.yaml")).unwrap().replace("x: 10.5\n    y: 1.5", "x: 9.5\n    y: 1.5");
    std::fs::write(b.join("objects.yaml"), objects).unwrap();
    let (file_a, file_b) = (dir.path().join("monday.mcap"), dir.path().join("elsewhere.mcap"));
    one_walk_recording(&a, &file_a);
    one_walk_recording(&b, &file_b);
    // The same building trains; another one is refused, naming both recordings.
    let ok = foresight(&["eval", "--from", &path_str(&file_a), "--train-from", &path_str(&file_a), "--quick"]);
    assert!(ok.status.success(), "{}", stderr(&ok));
    let out = foresight(&["eval", "--from", &path_str(&file_a), "--train-from", &path_str(&file_b), "--quick"]);
    assert_eq!(out.status.code(), Some(2), "{}", stdout(&out));
    let err = stderr(&out);
    assert!(err.contains("elsewhere.mcap: recorded in another building") && err.contains("monday.mcap"), "{err}");
}

#[test]
fn the_rooms_directory_loads_as_the_room() {
    let dir = tempfile::tempdir().unwrap();
    foresight_testkit::write_room(dir.path());
    let loaded = build_scenario(Files::read_dir_or_builtin(dir.path()).unwrap(), &LoadOptions::default()).unwrap();
    let (read, room) = (loaded.scenario, foresight_testkit::room());
    let cells = |s: &Scenario| {
        let g = &s.grid;
        (0..g.width() * g.height()).map(|c| g.is_free(c)).collect::<Vec<_>>()
    };
    assert_eq!(cells(&read), cells(&room), "the same free cells");
    let objects =
        |s: &Scenario| s.objects.iter().map(|o| (o.id.clone(), o.class.clone(), o.footprint)).collect::<Vec<_>>();
    assert_eq!(objects(&read), objects(&room));
    for pose in [Pose::new(6.0, 4.0, 0.3), Pose::new(2.5, 5.0, 2.0)] {
        assert_eq!(read.belief(&pose, None), room.belief(&pose, None), "the same belief at {pose:?}");
    }
}

#[test]
fn a_recording_of_a_site_with_transports_replays_without_their_files_or_their_keys() {
    let (dir, site) = room_site();
    // The RMF waypoints file stayed on the site's machine, and `[ros2]` holds a key this
    // build does not know (a recording of another release).
    let config = format!(
        "site = \"{SITE}\"\n[rmf]\nwaypoints = \"waypoints.csv\"\n[ros2]\nrobots = [\"r1\"]\nkey_of_another_release = 1\n"
    );
    let file = dir.path().join("rmf_site.mcap");
    one_walk_recording_with(&site, &file, Some(&config));
    let (f, frames) = (path_str(&file), path_str(&dir.path().join("frames")));
    let render = vec!["render", "--from", &f, "--every", "1s", "--out", &frames];
    for args in [vec!["replay", &f], vec!["eval", "--from", &f, "--quick"], render] {
        let out = foresight(&args);
        assert!(out.status.success(), "{args:?}: {}", stderr(&out));
    }
    // The same configuration is refused where transports start: its waypoints are missing.
    let toml = dir.path().join("foresight.toml");
    std::fs::write(&toml, &config).unwrap();
    let out = foresight(&["run", "--config", &path_str(&toml)]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("foresight.toml"), "{}", stderr(&out));
}
