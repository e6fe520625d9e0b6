//! Walks from a recording: what lets a site score or fit its predictor on its own people
//! (`foresight eval --from`, `foresight model fit --from`) without writing a
//! trajectories file.
//!
//! A walk is one person's placed detections between two of their interactions with
//! different objects: the first interaction is its start object, the second its goal.
//! Detections are placed and given a heading by a [`Tracker`] fed the recorded inputs in
//! the order the node's loop took them (and expired at the recorded rounds), so a walk's
//! poses are the fixes the engine predicted from, not a second reading of the sensors.
//! Interactions are the ones the tracker accepted, resolved to objects as it resolves
//! them to regions.
//!
//! A detection stamped at an interaction's instant is where the person arrived: it ends
//! the walk before the interaction and is not part of the walk after it (a walk's poses
//! are stamped in `(start, goal]`). Times are seconds from the start interaction. Nothing
//! is dropped silently: every detection and interaction that is in no walk is counted in
//! [`Skipped`], by reason.

use crate::reader::{Event, InputKind, Recording};
use crate::replay::decode;
use foresight_core::geometry::Pose;
use foresight_core::scenario::Scenario;
use foresight_core::tracking::{InteractionTarget, Observation, Outcome, Stamp, Tracker, TrackerSettings};
use foresight_core::trajectory::{TimedPose, Trajectory};
use std::collections::BTreeMap;
use std::fmt;

/// Why no walk could be reconstructed from a recording.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WalkError {
    /// The recordings hold no two interactions of one person with different objects with
    /// a detection between them; `skipped` says what they hold instead.
    #[error("{files}: no walk to reconstruct (a walk is a person's detections between two interactions with different objects): {skipped}")]
    NoWalks { files: String, skipped: Box<Skipped> },
}

/// One reconstructed walk.
#[derive(Debug, Clone, PartialEq)]
pub struct Walk {
    pub person_id: String,
    /// The stamp of the start interaction (the walk's time 0).
    pub start_stamp: Stamp,
    /// The stamp of the goal interaction.
    pub goal_stamp: Stamp,
    /// Id `PERSON/N` (the person's N-th walk, from 1), start and goal objects, poses.
    pub trajectory: Trajectory,
}

/// What a recording held that is in no walk, by reason (all counts).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Skipped {
    /// Input samples that did not decode or validate (the node drops them too).
    pub inputs_rejected: u64,
    /// The first of them: file, position among the file's events, key and error.
    pub first_rejected: Option<String>,
    /// Detections without depth and without a laser reading within the tracker's window.
    pub detections_unplaced: u64,
    /// Detections older than the person's newest placed one (the tracker ignores them).
    pub detections_stale: u64,
    /// Detections of a new person while the tracker was full.
    pub detections_refused: u64,
    /// Placed detections of a person before their first interaction.
    pub detections_before_first_interaction: u64,
    /// Placed detections of a person after their last interaction (a walk the recording
    /// does not see end).
    pub detections_after_last_interaction: u64,
    /// Placed detections between two interactions with the same object (the person stayed).
    pub detections_at_repeated_object: u64,
    /// Placed detections of people who never interacted.
    pub detections_without_interaction: u64,
    /// Placed detections in a walk but without a heading (no body orientation and no
    /// motion yet), which a walk's pose needs.
    pub detections_without_heading: u64,
    /// Poses of walks with fewer than two (no prediction could be scored on them).
    pub detections_in_short_walks: u64,
    /// Walks with fewer than two poses.
    pub short_walks: u64,
    /// Interactions the tracker could not resolve to an object of the scenario.
    pub interactions_unresolved: u64,
    /// Interactions older than the person's last one, or of a new person while the tracker was full.
    pub interactions_stale_or_refused: u64,
    /// Interactions with the object of the person's previous interaction (no walk begins).
    pub interactions_repeated: u64,
    /// People placed but never interacting, and people who interacted only once.
    pub people_without_interaction: u64,
    pub people_with_one_interaction: u64,
}

impl fmt::Display for Skipped {
    /// The non-zero counts, each with its reason; "nothing skipped" when all are zero.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parts: Vec<String> = [
            (self.inputs_rejected, "inputs that did not decode or validate"),
            (self.detections_unplaced, "detections without depth or laser range"),
            (self.detections_stale, "stale detections"),
            (self.detections_refused, "detections refused (tracker full)"),
            (self.detections_before_first_interaction, "detections before the person's first interaction"),
            (
                self.detections_after_last_interaction,
                "detections after the person's last interaction (unfinished walk)",
            ),
            (self.detections_at_repeated_object, "detections between interactions with the same object"),
            (self.detections_without_interaction, "detections of people who never interacted"),
            (self.detections_without_heading, "detections without a heading yet"),
            (self.detections_in_short_walks, "detections in walks of fewer than two poses"),
            (self.short_walks, "walks of fewer than two poses"),
            (self.interactions_unresolved, "interactions with no object of the scenario"),
            (self.interactions_stale_or_refused, "stale or refused interactions"),
            (self.interactions_repeated, "repeated interactions with the same object"),
            (self.people_without_interaction, "people who never interacted"),
            (self.people_with_one_interaction, "people with one interaction"),
        ]
        .into_iter()
        .filter(|(n, _)| *n > 0)
        .map(|(n, what)| format!("{n} {what}"))
        .collect();
        if parts.is_empty() {
            f.write_str("nothing skipped")?;
        } else {
            f.write_str(&parts.join(", "))?;
        }
        if let Some(first) = &self.first_rejected {
            write!(f, " (first rejected: {first})")?;
        }
        Ok(())
    }
}

/// The walks of one or more recordings, and what was left out.
#[derive(Debug, Clone, PartialEq)]
pub struct Walks {
    /// In the order they began (ties by person id).
    pub walks: Vec<Walk>,
    /// Distinct people detected or interacting.
    pub people: usize,
    /// Detection and interaction samples read.
    pub detections: u64,
    pub interactions: u64,
    pub skipped: Skipped,
}

impl Walks {
    /// The walks' trajectories, for `eval` and `model fit`.
    pub fn trajectories(&self) -> Vec<Trajectory> {
        self.walks.iter().map(|w| w.trajectory.clone()).collect()
    }

    /// Poses in the walks.
    pub fn poses(&self) -> u64 {
        self.walks.iter().map(|w| w.trajectory.poses.len() as u64).sum()
    }
}

/// A placed detection: stamp, position and heading (θ_h, when known).
#[derive(Debug, Clone, Copy)]
struct Fix {
    stamp: Stamp,
    x: f64,
    y: f64,
    heading: Option<f64>,
}

/// The walks of `recordings` (in order: one recording's rotated files, or several) on
/// `scenario` (the recorded one), placed with `tracker` (the recorded configuration's
/// `[tracker]`). An error only when there is no walk at all.
pub fn reconstruct(
    recordings: &[Recording],
    scenario: &Scenario,
    tracker: TrackerSettings,
) -> Result<Walks, WalkError> {
    let events = recordings.iter().flat_map(|r| {
        let file = r.path.display().to_string();
        r.events.iter().enumerate().map(move |(i, e)| (file.clone(), i, e))
    });
    let walks = reconstruct_events(events, scenario, tracker);
    if walks.walks.is_empty() {
        let files: Vec<String> = recordings.iter().map(|r| r.path.display().to_string()).collect();
        return Err(WalkError::NoWalks { files: files.join(", "), skipped: Box::new(walks.skipped) });
    }
    Ok(walks)
}

/// [`reconstruct`] on events named by (file, position in the file, event); never fails
/// (no walk is an empty [`Walks::walks`]).
pub fn reconstruct_events<'a>(
    events: impl IntoIterator<Item = (String, usize, &'a Event)>,
    scenario: &Scenario,
    settings: TrackerSettings,
) -> Walks {
    let radius = settings.interaction_radius_m;
    let mut tracker: Tracker = Tracker::new(settings);
    let mut skipped = Skipped::default();
    let (mut detections, mut interactions) = (0u64, 0u64);
    // Detections that decoded, and those the tracker placed (by depth or a later laser reading).
    let (mut decoded, mut placed) = (0u64, 0u64);
    let mut fixes: BTreeMap<String, Vec<Fix>> = BTreeMap::new();
    let mut touched: BTreeMap<String, Vec<(Stamp, usize)>> = BTreeMap::new();
    let mut people: std::collections::BTreeSet<String> = Default::default();
    for (file, index, event) in events {
        match event {
            Event::Round { now, .. } => {
                tracker.expire(*now);
            }
            Event::Input { key, kind, payload, .. } => {
                if *kind == InputKind::RobotState {
                    continue;
                }
                let observation = match decode(*kind, payload) {
                    Ok(o) => o,
                    Err(e) => {
                        skipped.inputs_rejected += 1;
                        if *kind == InputKind::Detection {
                            detections += 1;
                        } else if *kind == InputKind::Interaction {
                            interactions += 1;
                        }
                        skipped.first_rejected.get_or_insert_with(|| format!("{file}: event {index} on `{key}`: {e}"));
                        continue;
                    }
                };
                let mut take_fix = |tracker: &Tracker, person: &str, fixes: &mut BTreeMap<String, Vec<Fix>>| {
                    let fix = tracker.get(person).and_then(|t| t.fix).expect("an updated track has a fix");
                    let f = Fix { stamp: fix.stamp, x: fix.position.x, y: fix.position.y, heading: fix.heading };
                    fixes.entry(person.to_owned()).or_default().push(f);
                    placed += 1;
                };
                match observation {
                    Observation::Detection(d) => {
                        detections += 1;
                        decoded += 1;
                        let person = d.person_id.clone();
                        people.insert(person.clone());
                        match tracker.observe_detection(d) {
                            Outcome::Updated => take_fix(&tracker, &person, &mut fixes),
                            Outcome::Stale => skipped.detections_stale += 1,
                            Outcome::Refused => skipped.detections_refused += 1,
                            // Waiting for a laser reading: placed by one later, or unplaced.
                            _ => {}
                        }
                    }
                    Observation::Range(r) => {
                        let person = r.person_id.clone();
                        match tracker.observe_range(r) {
                            // A waiting detection placed by this reading.
                            Outcome::Updated => take_fix(&tracker, &person, &mut fixes),
                            Outcome::Stale => skipped.detections_stale += 1,
                            _ => {}
                        }
                    }
                    Observation::Interaction(i) => {
                        interactions += 1;
                        people.insert(i.person_id.clone());
                        let object = match &i.target {
                            InteractionTarget::Object(id) => scenario.object(id).map(|(o, _)| o),
                            InteractionTarget::Class { class, position } => scenario
                                .nearest_object_of_class(class, *position, radius)
                                .and_then(|o| scenario.object(&o.id))
                                .map(|(o, _)| o),
                        };
                        let (person, stamp) = (i.person_id.clone(), i.stamp);
                        match (tracker.observe_interaction(i, scenario), object) {
                            (Outcome::Updated, Some(o)) => touched.entry(person).or_default().push((stamp, o)),
                            (Outcome::Unresolved, _) | (_, None) => skipped.interactions_unresolved += 1,
                            _ => skipped.interactions_stale_or_refused += 1,
                        }
                    }
                    Observation::Robot(_) => {}
                }
            }
            Event::RobotAlive { .. } | Event::Belief { .. } | Event::Placement { .. } => {}
        }
    }
    // Every decoded detection was placed, stale, refused, or never placed.
    skipped.detections_unplaced =
        decoded.saturating_sub(placed + skipped.detections_stale + skipped.detections_refused);

    let mut walks = Vec::new();
    for person in &people {
        let mut fixes = fixes.remove(person).unwrap_or_default();
        let mut touched = touched.remove(person).unwrap_or_default();
        // The tracker takes nothing older than what it has of a person, but forgets that
        // with the person's track (expired, unseen for `person_ttl_s`): sorted again.
        fixes.sort_by(|a, b| a.stamp.total_cmp(&b.stamp));
        touched.sort_by(|a, b| a.0.total_cmp(&b.0));
        split_person(person, &fixes, &touched, &mut walks, &mut skipped);
    }
    walks.sort_by(|a: &Walk, b: &Walk| a.start_stamp.total_cmp(&b.start_stamp).then(a.person_id.cmp(&b.person_id)));
    Walks { walks, people: people.len(), detections, interactions, skipped }
}

/// One person's fixes cut at their accepted interactions into walks (both in stamp order).
fn split_person(person: &str, fixes: &[Fix], touched: &[(Stamp, usize)], walks: &mut Vec<Walk>, s: &mut Skipped) {
    match touched.len() {
        0 => {
            s.people_without_interaction += u64::from(!fixes.is_empty());
            s.detections_without_interaction += fixes.len() as u64;
            return;
        }
        1 => s.people_with_one_interaction += 1,
        _ => {}
    }
    let (first, last) = (touched[0].0, touched[touched.len() - 1].0);
    s.detections_before_first_interaction += fixes.iter().filter(|f| f.stamp <= first).count() as u64;
    s.detections_after_last_interaction += fixes.iter().filter(|f| f.stamp > last).count() as u64;
    let mut n = 0;
    for pair in touched.windows(2) {
        let ((t0, a), (t1, b)) = (pair[0], pair[1]);
        let between = fixes.iter().filter(|f| t0 < f.stamp && f.stamp <= t1);
        if a == b {
            s.interactions_repeated += 1;
            s.detections_at_repeated_object += between.count() as u64;
            continue;
        }
        let mut poses = Vec::new();
        for f in between {
            match f.heading {
                Some(theta) => poses.push(TimedPose { t: f.stamp - t0, pose: Pose::new(f.x, f.y, theta) }),
                None => s.detections_without_heading += 1,
            }
        }
        if poses.len() < 2 {
            s.short_walks += 1;
            s.detections_in_short_walks += poses.len() as u64;
            continue;
        }
        n += 1;
        walks.push(Walk {
            person_id: person.to_owned(),
            start_stamp: t0,
            goal_stamp: t1,
            trajectory: Trajectory { id: format!("{person}/{n}"), start_object: Some(a), goal_object: b, poses },
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use foresight_core::geometry::Footprint;
    use foresight_core::grid::{CellState, OccupancyGrid};
    use foresight_core::model::{InteractionModel, TransitionCounts};
    use foresight_core::objects::SemanticObject;
    use foresight_core::scenario::Settings;
    use foresight_wire::{proto, stamp_to_proto};
    use nalgebra::Point2;
    use prost::Message as _;

    /// A 12 m × 8 m walled room with four objects far apart (one region each).
    fn room() -> Scenario {
        let (w, h) = (120usize, 80usize);
        let states: Vec<CellState> = (0..w * h)
            .map(|i| {
                let (c, r) = (i % w, i / w);
                if c == 0 || r == 0 || c == w - 1 || r == h - 1 {
                    CellState::Occupied
                } else {
                    CellState::Free
                }
            })
            .collect();
        let grid = OccupancyGrid::new(w, h, 0.1, Point2::new(0.0, 0.0), &states, 0.3).unwrap();
        let object = |id: &str, class: &str, x: f64, y: f64| SemanticObject {
            id: id.into(),
            class: class.into(),
            footprint: Footprint { center: Point2::new(x, y), yaw: 0.0, width: 0.6, depth: 0.6 },
            z_range: None,
        };
        let objects = vec![
            object("bed_1", "bed", 1.5, 6.5),
            object("fridge_1", "refrigerator", 1.5, 1.5),
            object("sofa_1", "sofa", 10.5, 6.5),
            object("table_1", "table", 10.5, 1.5),
        ];
        let mut counts = TransitionCounts::new();
        counts.add("bed", "sofa", 1);
        let model = InteractionModel::new(&counts, 1.0, objects.iter().map(|o| o.class.as_str())).unwrap();
        Scenario::build(grid, objects, model, Settings::default()).unwrap()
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
        };
        input(InputKind::Interaction, m.encode_to_vec(), t)
    }

    fn run(events: &[Event]) -> Walks {
        let scenario = room();
        reconstruct_events(
            events.iter().enumerate().map(|(i, e)| ("rec.mcap".to_string(), i, e)),
            &scenario,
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
                },
            },
            events: vec![touch("p", T0, "bed_1"), det("p", T0 + 1.0, 2.0, 6.0, 0.0)],
            has_outputs: false,
            dropped: None,
            ignored: 0,
        };
        let e = reconstruct(&[recording], &room(), TrackerSettings::default()).unwrap_err();
        let text = e.to_string();
        assert!(text.starts_with("day.mcap: no walk to reconstruct"), "{text}");
        assert!(text.contains("1 people with one interaction"), "{text}");
    }
}
