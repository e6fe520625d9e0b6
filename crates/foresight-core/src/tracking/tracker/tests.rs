use super::*;
use std::f64::consts::FRAC_PI_2;

/// Two objects: `cup_1` (class cup) at (1,0) in region 0, `table_1` at (5,5) in region 1.
struct Map;
impl Semantics for Map {
    fn region_of_object(&self, id: &str) -> Option<RegionId> {
        match id {
            "cup_1" => Some(RegionId(0)),
            "table_1" => Some(RegionId(1)),
            _ => None,
        }
    }
    fn region_of_class_near(&self, class: &str, p: Point2<f64>, within: f64) -> Option<RegionId> {
        let objects = [("cup", Point2::new(1.0, 0.0), 0), ("table", Point2::new(5.0, 5.0), 1)];
        objects
            .iter()
            .filter(|(c, at, _)| *c == class && (at - p).norm() <= within)
            .map(|(_, _, r)| RegionId(*r))
            .next()
    }
}

/// A detection by a sensor at the origin facing +x, placing the person at (x, y).
fn seen(person: &str, t: Stamp, x: f64, y: f64) -> Detection {
    Detection {
        stamp: t,
        sensor_id: "cam".into(),
        sensor_pose: Pose::new(0.0, 0.0, 0.0),
        person_id: person.into(),
        bearing: y.atan2(x),
        range: Some(x.hypot(y)),
        body_yaw: None,
        confidence: 1.0,
    }
}
fn laser(person: &str, t: Stamp, x: f64, y: f64) -> RangeObs {
    RangeObs {
        stamp: t,
        sensor_id: "laser".into(),
        sensor_pose: Pose::new(0.0, 0.0, 0.0),
        person_id: person.into(),
        bearing: y.atan2(x),
        range: x.hypot(y),
    }
}
fn interaction(person: &str, t: Stamp, target: InteractionTarget) -> InteractionObs {
    InteractionObs { stamp: t, sensor_id: "cam".into(), person_id: person.into(), target }
}
fn position(tr: &Tracker, person: &str) -> Point2<f64> {
    tr.get(person).unwrap().fix.unwrap().position
}

#[test]
fn admission_bounds_ids_and_stamps_by_the_receive_time() {
    let mut tr = Tracker::<()>::new(TrackerSettings { max_id_bytes: 8, stamp_window_s: 5.0, ..Default::default() });
    let now = 1000.0;
    assert!(tr.admit(&Observation::Detection(seen("p", now - 4.9, 1.0, 0.0)), now));
    assert!(tr.admit(&Observation::Detection(seen("12345678", now + 4.9, 1.0, 0.0)), now));
    assert!(!tr.admit(&Observation::Detection(seen("123456789", now, 1.0, 0.0)), now));
    let ten_years = 10.0 * 365.25 * 86_400.0;
    assert!(!tr.admit(&Observation::Detection(seen("ghost", now + ten_years, 1.0, 0.0)), now));
    assert!(!tr.admit(&Observation::Range(laser("p", now - 5.1, 1.0, 0.0)), now));
    assert!(!tr.admit(&Observation::Detection(seen("p", f64::NAN, 1.0, 0.0)), now));
    let c = tr.counters();
    assert_eq!((c.ids_too_long, c.stamps_out_of_window), (1, 3));
}

#[test]
fn future_ghosts_cannot_lock_out_real_people() {
    // A receiver that admits before observing: 300 ghosts ten years ahead are all
    // refused, and real people are tracked and expire by the receiver's clock.
    let settings = TrackerSettings { max_people: 300, person_ttl_s: 30.0, ..Default::default() };
    let mut tr = Tracker::<()>::new(settings);
    let now = 1000.0;
    for i in 0..300 {
        let ghost = Observation::Detection(seen(&format!("g{i}"), now + 3.2e8, 1.0, 0.0));
        assert!(!tr.admit(&ghost, now));
    }
    let real = seen("real", now, 1.0, 0.0);
    assert!(tr.admit(&Observation::Detection(real.clone()), now));
    assert_eq!(tr.observe_detection(real), Outcome::Updated);
    assert_eq!(tr.expire(now + 31.0), vec!["real".to_string()]);
    assert_eq!(tr.counters().stamps_out_of_window, 300);
}

#[test]
fn pending_detections_are_bounded_and_expire() {
    let mut tr = Tracker::<()>::new(TrackerSettings { max_people: 3, ..Default::default() });
    let unranged = |p: &str, t| Detection { range: None, ..seen(p, t, 1.0, 0.0) };
    for i in 0..10 {
        let want = if i < 3 { Outcome::Pending } else { Outcome::Refused };
        assert_eq!(tr.observe_detection(unranged(&format!("p{i}"), 0.0)), want, "p{i}");
    }
    assert_eq!(tr.counters().pending_refused, 7);
    // A waiting person's newer detection still takes its slot.
    assert_eq!(tr.observe_detection(unranged("p0", 0.1)), Outcome::Pending);
    tr.expire(10.0);
    assert_eq!(tr.observe_detection(unranged("p9", 10.0)), Outcome::Pending);
    assert_eq!(tr.counters().unplaceable, 4);
}
fn near(a: Point2<f64>, x: f64, y: f64) -> bool {
    (a.x - x).abs() < 1e-9 && (a.y - y).abs() < 1e-9
}

#[test]
fn a_walk_gives_position_and_motion_heading() {
    let mut tr = Tracker::<()>::new(TrackerSettings::default());
    assert_eq!(tr.observe_detection(seen("p", 0.0, 1.0, 1.0)), Outcome::Updated);
    assert_eq!(tr.get("p").unwrap().pose(), None, "no heading from a single sighting");
    assert_eq!(tr.observe_detection(seen("p", 0.5, 1.0, 2.0)), Outcome::Updated);
    let pose = tr.get("p").unwrap().pose().unwrap();
    assert!(near(pose.position(), 1.0, 2.0));
    assert!((pose.theta - FRAC_PI_2).abs() < 1e-9, "walking +y: {}", pose.theta);
    assert!(tr.get("p").unwrap().fix.unwrap().moving);
    // Standing still keeps the last heading but is not moving.
    tr.observe_detection(seen("p", 3.0, 1.0, 2.0));
    let fix = tr.get("p").unwrap().fix.unwrap();
    assert!(!fix.moving);
    assert!((fix.heading.unwrap() - FRAC_PI_2).abs() < 1e-9);
    assert_eq!(tr.counters().placed_depth, 3);
}

#[test]
fn body_yaw_overrides_motion() {
    let mut tr = Tracker::<()>::new(TrackerSettings::default());
    tr.observe_detection(seen("p", 0.0, 1.0, 1.0));
    let mut d = seen("p", 0.5, 1.0, 2.0);
    d.body_yaw = Some(1.0);
    tr.observe_detection(d);
    assert!((tr.get("p").unwrap().pose().unwrap().theta - 1.0).abs() < 1e-12);
}

#[test]
fn laser_reading_within_the_window_gives_the_range() {
    let mut tr = Tracker::<()>::new(TrackerSettings::default());
    assert_eq!(tr.observe_range(laser("p", 10.0, 3.0, 0.0)), Outcome::Buffered);
    let mut d = seen("p", 10.15, 2.0, 0.0); // the camera's depth says 2 m, the laser 3 m
    d.bearing = 0.0;
    assert_eq!(tr.observe_detection(d), Outcome::Updated);
    assert!(near(position(&tr, "p"), 3.0, 0.0));
    // Outside the window the depth is used.
    assert_eq!(tr.observe_detection(seen("p", 10.5, 2.0, 0.0)), Outcome::Updated);
    assert!(near(position(&tr, "p"), 2.0, 0.0));
    assert_eq!((tr.counters().placed_laser, tr.counters().placed_depth), (1, 1));
}

#[test]
fn detection_without_range_waits_for_the_laser() {
    let mut tr = Tracker::<()>::new(TrackerSettings::default());
    let mut d = seen("p", 10.0, 2.0, 0.0);
    d.range = None;
    assert_eq!(tr.observe_detection(d.clone()), Outcome::Pending);
    assert!(tr.get("p").is_none());
    assert_eq!(tr.observe_range(laser("p", 10.1, 4.0, 0.0)), Outcome::Updated);
    assert!(near(position(&tr, "p"), 4.0, 0.0));
    // Neither laser nor depth: unplaceable, counted once it times out...
    d.stamp = 11.0;
    assert_eq!(tr.observe_detection(d.clone()), Outcome::Pending);
    tr.expire(11.5);
    assert_eq!(tr.counters().unplaceable, 0);
    tr.expire(12.5);
    assert_eq!(tr.counters().unplaceable, 1);
    // ...or when the next detection replaces it.
    d.stamp = 13.0;
    tr.observe_detection(d.clone());
    d.stamp = 13.5;
    tr.observe_detection(d);
    assert_eq!(tr.counters().unplaceable, 2);
}

#[test]
fn tracks_and_expired_people_come_in_id_order() {
    let mut tr = Tracker::<()>::new(TrackerSettings::default());
    let ids: Vec<String> = (0..50).map(|i| format!("person_{}", (i * 37) % 50)).collect();
    for (i, id) in ids.iter().enumerate() {
        tr.observe_detection(seen(id, i as f64 * 0.01, 1.0, 1.0));
    }
    let mut sorted = ids.clone();
    sorted.sort();
    assert_eq!(tr.tracks().map(|t| t.person_id.clone()).collect::<Vec<_>>(), sorted);
    assert_eq!(tr.expire(1e6), sorted);
    assert!(tr.is_empty());
}

#[test]
fn stale_observations_are_ignored_and_counted() {
    let mut tr = Tracker::<()>::new(TrackerSettings::default());
    tr.observe_detection(seen("p", 5.0, 1.0, 1.0));
    assert_eq!(tr.observe_detection(seen("p", 4.0, 9.0, 9.0)), Outcome::Stale);
    assert!(near(position(&tr, "p"), 1.0, 1.0));
    assert_eq!(
        tr.observe_interaction(interaction("p", 5.0, InteractionTarget::Object("cup_1".into())), &Map),
        Outcome::Updated
    );
    assert_eq!(
        tr.observe_interaction(interaction("p", 4.9, InteractionTarget::Object("table_1".into())), &Map),
        Outcome::Stale
    );
    assert_eq!(tr.get("p").unwrap().last_region, Some(RegionId(0)));
    assert_eq!(tr.counters().stale, 2);
}

#[test]
fn interactions_resolve_by_id_or_by_nearest_class() {
    let mut tr = Tracker::<()>::new(TrackerSettings::default());
    let class = |c: &str, x, y| InteractionTarget::Class { class: c.into(), position: Point2::new(x, y) };
    assert_eq!(
        tr.observe_interaction(interaction("p", 1.0, InteractionTarget::Object("table_1".into())), &Map),
        Outcome::Updated
    );
    assert_eq!(tr.get("p").unwrap().last_region, Some(RegionId(1)));
    assert_eq!(tr.observe_interaction(interaction("p", 2.0, class("cup", 1.0, 1.4)), &Map), Outcome::Updated);
    assert_eq!(tr.get("p").unwrap().last_region, Some(RegionId(0)));
    assert_eq!(tr.observe_interaction(interaction("p", 3.0, class("cup", 1.0, 1.6)), &Map), Outcome::Unresolved);
    assert_eq!(tr.observe_interaction(interaction("p", 3.0, class("sofa", 1.0, 0.0)), &Map), Outcome::Unresolved);
    assert_eq!(
        tr.observe_interaction(interaction("p", 3.0, InteractionTarget::Object("nope".into())), &Map),
        Outcome::Unresolved
    );
    assert_eq!(tr.get("p").unwrap().last_region, Some(RegionId(0)));
    assert_eq!((tr.counters().interactions, tr.counters().unresolved), (2, 3));
}

#[test]
fn people_unseen_for_the_ttl_are_dropped() {
    let mut tr = Tracker::<()>::new(TrackerSettings { person_ttl_s: 30.0, ..Default::default() });
    tr.observe_detection(seen("a", 0.0, 1.0, 1.0));
    tr.observe_detection(seen("b", 20.0, 1.0, 1.0));
    assert!(tr.expire(30.0).is_empty());
    assert_eq!(tr.expire(30.5), vec!["a".to_string()]);
    assert_eq!(tr.len(), 1);
    assert_eq!(tr.counters().expired, 1);
}

#[test]
fn the_number_of_people_is_bounded() {
    let mut tr = Tracker::<()>::new(TrackerSettings { max_people: 2, ..Default::default() });
    assert_eq!(tr.observe_detection(seen("a", 0.0, 1.0, 1.0)), Outcome::Updated);
    assert_eq!(tr.observe_detection(seen("b", 0.0, 1.0, 1.0)), Outcome::Updated);
    assert_eq!(tr.observe_detection(seen("c", 0.0, 1.0, 1.0)), Outcome::Refused);
    assert_eq!(tr.observe_detection(seen("a", 1.0, 1.0, 2.0)), Outcome::Updated);
    assert_eq!(tr.len(), 2);
    assert_eq!(tr.counters().refused, 1);
}

#[test]
fn unused_laser_readings_are_counted() {
    let mut tr = Tracker::<()>::new(TrackerSettings::default());
    for i in 0..10 {
        tr.observe_range(laser("p", f64::from(i) * 0.01, 1.0, 0.0));
    }
    assert_eq!(tr.counters().ranges_unused, 2, "buffer holds {RANGES_PER_PERSON}");
    tr.expire(5.0);
    assert_eq!(tr.counters().ranges_unused, 10);
}

#[test]
fn revisions_grow_with_every_used_observation() {
    let mut tr = Tracker::<()>::new(TrackerSettings::default());
    tr.observe_detection(seen("p", 0.0, 1.0, 1.0));
    let r0 = tr.get("p").unwrap().revision;
    tr.observe_detection(seen("p", 0.0, 1.0, 1.0)); // same stamp: accepted
    tr.observe_detection(seen("p", -1.0, 1.0, 1.0)); // stale: no change
    assert_eq!(tr.get("p").unwrap().revision, r0 + 1);
}

#[test]
fn a_hand_over_moves_the_last_interaction_and_state_and_drops_the_old_id() {
    let mut tr = Tracker::<u32>::new(TrackerSettings::default());
    tr.observe_interaction(interaction("a", 1.0, InteractionTarget::Object("cup_1".into())), &Map);
    tr.observe_detection(seen("a", 2.0, 3.0, 0.0));
    tr.get_mut("a").unwrap().state = 7;
    assert!(!tr.hand_over("a", "b"), "`b` is not tracked: nothing changes");
    tr.observe_detection(seen("b", 9.0, 4.0, 1.0));
    let revision = tr.get("b").unwrap().revision;
    assert!(tr.hand_over("a", "b"));
    assert!(tr.get("a").is_none());
    let b = tr.get("b").unwrap();
    assert_eq!((b.last_region, b.last_interaction(), b.state), (Some(RegionId(0)), Some(1.0), 7));
    assert!(near(b.fix.unwrap().position, 4.0, 1.0), "its own fix");
    assert!(b.revision > revision, "a belief is due");
    assert_eq!((tr.len(), tr.counters().handed_over), (1, 1));
    // A newer interaction of the new id is kept.
    tr.observe_detection(seen("c", 10.0, 2.0, 0.0));
    tr.observe_interaction(interaction("b", 11.0, InteractionTarget::Object("table_1".into())), &Map);
    tr.observe_interaction(interaction("c", 10.5, InteractionTarget::Object("cup_1".into())), &Map);
    assert!(tr.hand_over("b", "c"));
    assert_eq!(tr.get("c").unwrap().last_region, Some(RegionId(1)), "b's interaction at 11 beats c's at 10.5");
    assert!(!tr.hand_over("c", "c"));
}
