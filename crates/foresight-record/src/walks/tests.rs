use super::*;
use foresight_core::model::TransitionCounts;
use foresight_wire::{proto, stamp_to_proto};
use prost::Message as _;

/// The tests' four-object room, its model knowing only bed → sofa.
fn room() -> Scenario {
    let mut counts = TransitionCounts::new();
    counts.add("bed", "sofa", 1);
    foresight_testkit::room_with(&counts)
}

fn input(kind: InputKind, payload: Vec<u8>, received: f64) -> Event {
    Event::Input { key: format!("foresight/t/{kind:?}"), kind, payload, received }
}

/// A detection by a camera at `sensor` (x, y, θ) of `person` at (x, y) facing `theta`
/// (`None`: no body orientation), with depth unless `range` is false.
fn seen(person: &str, t: f64, sensor: (f64, f64, f64), at: (f64, f64), theta: Option<f64>, range: bool) -> Event {
    let (dx, dy) = (at.0 - sensor.0, at.1 - sensor.1);
    let m = proto::PersonDetection {
        stamp: Some(stamp_to_proto(t)),
        sensor_id: "cam".into(),
        sensor_pose: Some(proto::Pose2D { x: sensor.0, y: sensor.1, theta: sensor.2 }),
        person_id: person.into(),
        bearing: dy.atan2(dx) - sensor.2,
        range: range.then(|| dx.hypot(dy)),
        body_yaw: theta.map(|th| th - sensor.2),
        confidence: 1.0,
        level: String::new(),
    };
    input(InputKind::Detection, m.encode_to_vec(), t)
}

fn det(person: &str, t: f64, x: f64, y: f64, theta: f64) -> Event {
    seen(person, t, (0.0, 0.0, 0.0), (x, y), Some(theta), true)
}

fn touch(person: &str, t: f64, object: &str) -> Event {
    let m = proto::Interaction {
        stamp: Some(stamp_to_proto(t)),
        sensor_id: "cam".into(),
        person_id: person.into(),
        object_id: object.into(),
        object_class: String::new(),
        position: None,
        level: String::new(),
    };
    input(InputKind::Interaction, m.encode_to_vec(), t)
}

fn run(events: &[Event]) -> Walks {
    let scenario = room();
    reconstruct_events(
        events.iter().enumerate().map(|(i, e)| ("rec.mcap".to_string(), i, e)),
        &scenario,
        &SiteLevels::unnamed(),
        TrackerSettings::default(),
    )
}

fn index(id: &str) -> usize {
    room().object(id).unwrap().0
}

/// Every placed detection is in a walk or counted once.
fn accounted(w: &Walks) -> u64 {
    let s = &w.skipped;
    w.poses()
        + s.detections_unplaced
        + s.detections_stale
        + s.detections_refused
        + s.detections_before_first_interaction
        + s.detections_after_last_interaction
        + s.detections_at_repeated_object
        + s.detections_without_interaction
        + s.detections_without_heading
        + s.detections_in_short_walks
}

const T0: f64 = 1_000.0;

#[test]
fn a_walk_is_the_detections_between_two_interactions() {
    let mut events = vec![det("p", T0 - 1.0, 1.6, 6.0, 0.0), touch("p", T0, "bed_1"), det("p", T0, 1.6, 6.0, 0.0)];
    for k in 1..=4 {
        events.push(det("p", T0 + k as f64, 1.6 + 2.0 * k as f64, 6.0, 0.1 * k as f64));
    }
    events.push(touch("p", T0 + 4.0, "sofa_1"));
    events.push(det("p", T0 + 5.0, 9.6, 6.0, 0.0));
    let w = run(&events);
    assert_eq!(w.walks.len(), 1, "{:?}", w.skipped);
    let walk = &w.walks[0];
    assert_eq!((walk.person_id.as_str(), walk.start_stamp, walk.goal_stamp), ("p", T0, T0 + 4.0));
    let t = &walk.trajectory;
    assert_eq!((t.id.as_str(), t.start_object, t.goal_object), ("p/1", Some(index("bed_1")), index("sofa_1")));
    // (start, goal]: the detection at the start interaction's instant belongs before it.
    assert_eq!(t.poses.iter().map(|p| p.t).collect::<Vec<_>>(), vec![1.0, 2.0, 3.0, 4.0]);
    for (k, p) in t.poses.iter().enumerate() {
        let k = (k + 1) as f64;
        assert!((p.pose.x - (1.6 + 2.0 * k)).abs() < 1e-9 && (p.pose.y - 6.0).abs() < 1e-9, "{p:?}");
        assert!((p.pose.theta - 0.1 * k).abs() < 1e-9, "{p:?}");
    }
    assert_eq!(w.skipped.detections_before_first_interaction, 2);
    assert_eq!(w.skipped.detections_after_last_interaction, 1);
    assert_eq!((w.people, w.detections, w.interactions), (1, 7, 2));
    assert_eq!(accounted(&w), w.detections);
}

#[test]
fn positions_and_headings_are_the_trackers_from_the_sensor_pose() {
    // A camera at (6, 4) turned by 90°: the walk's poses are in the map frame.
    let cam = (6.0, 4.0, std::f64::consts::FRAC_PI_2);
    let events = vec![
        touch("p", T0, "fridge_1"),
        seen("p", T0 + 1.0, cam, (3.0, 1.5), Some(0.0), true),
        // No body orientation: the heading of motion (east).
        seen("p", T0 + 2.0, cam, (5.0, 1.5), None, true),
        seen("p", T0 + 3.0, cam, (7.0, 1.5), Some(0.5), true),
        touch("p", T0 + 3.0, "table_1"),
    ];
    let w = run(&events);
    let poses: Vec<(f64, f64, f64)> =
        w.walks[0].trajectory.poses.iter().map(|p| (p.pose.x, p.pose.y, p.pose.theta)).collect();
    let expected = [(3.0, 1.5, 0.0), (5.0, 1.5, 0.0), (7.0, 1.5, 0.5)];
    assert_eq!(poses.len(), 3);
    for (p, e) in poses.iter().zip(expected) {
        assert!((p.0 - e.0).abs() < 1e-9 && (p.1 - e.1).abs() < 1e-9 && (p.2 - e.2).abs() < 1e-9, "{p:?} vs {e:?}");
    }
}

#[test]
fn a_detection_without_depth_is_placed_by_a_laser_reading_as_the_tracker_places_it() {
    let laser = |t: f64, x: f64, y: f64| {
        let m = proto::RangeReading {
            stamp: Some(stamp_to_proto(t)),
            sensor_id: "lidar".into(),
            sensor_pose: Some(proto::Pose2D { x: 0.0, y: 0.0, theta: 0.0 }),
            person_id: "p".into(),
            bearing: y.atan2(x),
            range: x.hypot(y),
            level: String::new(),
        };
        input(InputKind::Range, m.encode_to_vec(), t)
    };
    let no_depth = |t: f64, x: f64| seen("p", t, (0.0, 0.0, 0.0), (x, 1.5), Some(0.0), false);
    let events = vec![
        touch("p", T0, "fridge_1"),
        det("p", T0 + 1.0, 3.0, 1.5, 0.0),
        // The reading comes after the detection, within the window: the camera's
        // bearing, the laser's range.
        no_depth(T0 + 2.0, 5.0),
        laser(T0 + 2.05, 5.0, 1.5),
        // No reading at all: never placed.
        no_depth(T0 + 3.0, 6.0),
        det("p", T0 + 4.0, 9.0, 1.5, 0.0),
        touch("p", T0 + 4.0, "table_1"),
    ];
    let w = run(&events);
    let poses: Vec<(f64, f64)> = w.walks[0].trajectory.poses.iter().map(|p| (p.t, p.pose.x)).collect();
    assert_eq!(poses.len(), 3, "{poses:?}");
    assert_eq!((poses[0].0, poses[1].0, poses[2].0), (1.0, 2.0, 4.0));
    assert!((poses[1].1 - 5.0).abs() < 1e-9, "{poses:?}");
    assert_eq!(w.skipped.detections_unplaced, 1);
    assert_eq!(accounted(&w), w.detections);
}

#[test]
fn interleaved_people_get_their_own_walks_in_the_order_they_began() {
    let mut events = vec![touch("b", T0, "table_1"), touch("a", T0 + 0.5, "bed_1")];
    for k in 1..=3 {
        let t = T0 + k as f64;
        events.push(det("a", t, 1.5 + k as f64, 6.0, 0.0));
        events.push(det("b", t, 10.0, 1.5 + k as f64, 1.5));
    }
    events.push(touch("a", T0 + 3.0, "sofa_1"));
    events.push(touch("b", T0 + 3.0, "sofa_1"));
    let w = run(&events);
    let ids: Vec<(&str, usize, usize)> = w
        .walks
        .iter()
        .map(|w| (w.trajectory.id.as_str(), w.trajectory.start_object.unwrap(), w.trajectory.goal_object))
        .collect();
    assert_eq!(ids, vec![("b/1", index("table_1"), index("sofa_1")), ("a/1", index("bed_1"), index("sofa_1"))]);
    for walk in &w.walks {
        assert_eq!(walk.trajectory.poses.len(), 3);
        let x0 = if walk.person_id == "a" { 2.5 } else { 10.0 };
        assert!((walk.trajectory.poses[0].pose.x - x0).abs() < 1e-9);
    }
    // Person a's first pose is 0.5 s after its interaction.
    assert_eq!(w.walks[1].trajectory.poses[0].t, 0.5);
    assert_eq!(w.skipped, Skipped::default());
}

#[test]
fn what_makes_no_walk_is_counted_by_reason() {
    let mut events = vec![
        // Never interacts.
        det("lurker", T0, 5.0, 5.0, 0.0),
        det("lurker", T0 + 1.0, 6.0, 5.0, 0.0),
        // One interaction only.
        touch("once", T0, "bed_1"),
        det("once", T0 + 1.0, 2.0, 6.0, 0.0),
        // An unknown object, a repeat, and a walk with one pose.
        touch("p", T0, "piano_9"),
        touch("p", T0, "fridge_1"),
        det("p", T0 + 1.0, 1.6, 1.6, 0.0),
        touch("p", T0 + 2.0, "fridge_1"),
        det("p", T0 + 3.0, 4.0, 1.6, 0.0),
        touch("p", T0 + 4.0, "table_1"),
        // No range: never placed.
        seen("p", T0 + 5.0, (0.0, 0.0, 0.0), (5.0, 2.0), Some(0.0), false),
        // Older than the newest fix: stale.
        det("p", T0 + 0.5, 1.0, 1.0, 0.0),
        input(InputKind::Detection, vec![0xff, 0xff], T0),
    ];
    events.push(input(InputKind::Interaction, proto::Interaction::default().encode_to_vec(), T0));
    let w = run(&events);
    assert!(w.walks.is_empty());
    let s = &w.skipped;
    assert_eq!((s.people_without_interaction, s.detections_without_interaction), (1, 2));
    assert_eq!((s.people_with_one_interaction, s.detections_after_last_interaction), (1, 1));
    assert_eq!(s.interactions_unresolved, 1);
    assert_eq!((s.interactions_repeated, s.detections_at_repeated_object), (1, 1));
    assert_eq!((s.short_walks, s.detections_in_short_walks), (1, 1));
    assert_eq!((s.detections_unplaced, s.detections_stale), (1, 1));
    assert_eq!(s.inputs_rejected, 2);
    let first = s.first_rejected.as_deref().unwrap();
    assert!(first.starts_with("rec.mcap: event 12 on `foresight/t/Detection`"), "{first}");
    assert_eq!(accounted(&w) + 1, w.detections, "all but the undecodable detection: {s:?}");
    let text = s.to_string();
    assert!(text.contains("2 detections of people who never interacted"), "{text}");
    assert!(text.contains("1 people with one interaction"), "{text}");
}

#[test]
fn a_recording_without_walks_is_an_error_naming_it() {
    let recording = Recording {
        path: "day.mcap".into(),
        header: crate::RecordingHeader {
            site: "t".into(),
            source: "test".into(),
            config_toml: String::new(),
            scenario: crate::ScenarioFiles {
                map_yaml: String::new(),
                image_name: "map.pgm".into(),
                image: Vec::new(),
                objects_yaml: String::new(),
                model_csv: String::new(),
                level: None,
            },
            building: None,
        },
        events: vec![touch("p", T0, "bed_1"), det("p", T0 + 1.0, 2.0, 6.0, 0.0)],
        has_outputs: false,
        dropped: None,
        ignored: 0,
    };
    let e = reconstruct(&[recording], &room(), &SiteLevels::unnamed(), TrackerSettings::default()).unwrap_err();
    let text = e.to_string();
    assert!(text.starts_with("day.mcap: no walk to reconstruct"), "{text}");
    assert!(text.contains("1 people with one interaction"), "{text}");
}

/// `event`, an input, with its message's `level` set.
fn with_level(event: Event, level: &str) -> Event {
    let Event::Input { key, kind, payload, received } = event else { panic!("an input") };
    let mut m = kind.decode_message(&payload).unwrap();
    match &mut m {
        foresight_wire::InputMessage::Detection(d) => d.level = level.into(),
        foresight_wire::InputMessage::Interaction(i) => i.level = level.into(),
        _ => unreachable!(),
    }
    Event::Input { key, kind, payload: m.encode(), received }
}

#[test]
fn inputs_on_another_level_are_in_no_walk_and_counted() {
    // The first test's walk on a site of level L1, one detection naming L1, and a
    // detection and an interaction of the same id naming L2 (a camera of another floor).
    let mut events = vec![touch("p", T0, "bed_1")];
    for k in 1..=4 {
        let level = if k == 2 { "L1" } else { "" };
        events.push(with_level(det("p", T0 + k as f64, 1.6 + 2.0 * k as f64, 6.0, 0.0), level));
    }
    events.push(with_level(det("p", T0 + 2.5, 9.0, 1.0, 0.0), "L2"));
    events.push(with_level(touch("p", T0 + 3.5, "table_1"), "L2"));
    events.push(touch("p", T0 + 4.0, "sofa_1"));
    let scenario = room();
    let walks = |level: &SiteLevels| {
        let named = events.iter().enumerate().map(|(i, e)| ("rec.mcap".to_string(), i, e));
        reconstruct_events(named, &scenario, level, TrackerSettings::default())
    };
    let w = walks(&SiteLevels::named("L1"));
    assert_eq!(w.walks.len(), 1, "{:?}", w.skipped);
    assert_eq!(w.walks[0].trajectory.poses.len(), 4, "the L2 detection is in no walk");
    assert_eq!(w.walks[0].trajectory.goal_object, index("sofa_1"), "the L2 interaction ends no walk");
    assert_eq!((w.skipped.inputs_other_level, w.skipped.inputs_rejected), (2, 0));
    assert_eq!((w.detections, w.interactions), (5, 3), "read, whatever their level");
    assert!(w.skipped.to_string().contains("2 inputs on another level"), "{}", w.skipped);
    // On an unnamed level, L1 is another level too.
    assert_eq!(walks(&SiteLevels::unnamed()).skipped.inputs_other_level, 3);
}
