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
use foresight_core::geometry::Pose;
use foresight_core::scenario::Scenario;
use foresight_core::tracking::{
    InteractionObs, InteractionTarget, Observation, Outcome, Stamp, Tracker, TrackerSettings,
};
use foresight_core::trajectory::{TimedPose, Trajectory};
use foresight_wire::SiteLevels;
use std::collections::{BTreeMap, BTreeSet};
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
    /// Valid input samples on another building level than the site's (not admitted, as the
    /// node does not admit them: `foresight_wire::SiteLevels::admits`).
    pub inputs_other_level: u64,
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
            (self.inputs_other_level, "inputs on another level"),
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
/// `scenario` (the recorded one, on the site's `level`), placed with `tracker` (the
/// recorded configuration's `[tracker]`). An error only when there is no walk at all.
pub fn reconstruct(
    recordings: &[Recording],
    scenario: &Scenario,
    level: &SiteLevels,
    tracker: TrackerSettings,
) -> Result<Walks, WalkError> {
    let events = recordings.iter().flat_map(|r| {
        let file = r.path.display().to_string();
        r.events.iter().enumerate().map(move |(i, e)| (file.clone(), i, e))
    });
    let walks = reconstruct_events(events, scenario, level, tracker);
    if walks.walks.is_empty() {
        let files: Vec<String> = recordings.iter().map(|r| r.path.display().to_string()).collect();
        return Err(WalkError::NoWalks { files: files.join(", "), skipped: Box::new(walks.skipped) });
    }
    Ok(walks)
}

/// [`reconstruct`] on events named by (file, position in the file, event); never fails
/// (no walk is an empty [`Walks::walks`]).
pub(crate) fn reconstruct_events<'a>(
    events: impl IntoIterator<Item = (String, usize, &'a Event)>,
    scenario: &Scenario,
    level: &SiteLevels,
    settings: TrackerSettings,
) -> Walks {
    let mut replay = Replay::new(scenario, level, settings);
    for (file, index, event) in events {
        match event {
            Event::Round { now, .. } => {
                replay.tracker.expire(*now);
            }
            Event::Input { key, kind, payload, .. } => replay.input(&file, index, key, *kind, payload),
            Event::RobotAlive { .. } | Event::RobotLease { .. } | Event::Belief { .. } | Event::Placement { .. } => {}
        }
    }
    replay.into_walks()
}

/// The recorded inputs fed through a tracker: what each person's walks are cut from (their
/// placed fixes and accepted interactions) and the counts of what was read and left out.
/// Walks can only be cut once every event is in, because a fix placed by a later laser
/// reading or an interaction may still arrive out of stamp order.
struct Replay<'s> {
    scenario: &'s Scenario,
    level: &'s SiteLevels,
    tracker: Tracker,
    skipped: Skipped,
    detections: u64,
    interactions: u64,
    /// Detections that decoded, and those the tracker placed (by depth or a later laser reading).
    decoded: u64,
    placed: u64,
    fixes: BTreeMap<String, Vec<Fix>>,
    touched: BTreeMap<String, Vec<(Stamp, usize)>>,
    people: BTreeSet<String>,
}

impl<'s> Replay<'s> {
    fn new(scenario: &'s Scenario, level: &'s SiteLevels, settings: TrackerSettings) -> Replay<'s> {
        Replay {
            scenario,
            level,
            tracker: Tracker::new(settings),
            skipped: Skipped::default(),
            detections: 0,
            interactions: 0,
            decoded: 0,
            placed: 0,
            fixes: BTreeMap::new(),
            touched: BTreeMap::new(),
            people: BTreeSet::new(),
        }
    }

    /// One recorded input sample (event `index` of `file`, on `key`): decoded and observed,
    /// or counted as rejected. Robot states play no part in walks and are passed over.
    fn input(&mut self, file: &str, index: usize, key: &str, kind: InputKind, payload: &[u8]) {
        if kind == InputKind::RobotState {
            return;
        }
        // A recording is of one level: every admitted input is on it.
        let observation = match kind.decode(payload, self.level) {
            Ok((_, o)) => o,
            Err(e) => {
                if kind == InputKind::Detection {
                    self.detections += 1;
                } else if kind == InputKind::Interaction {
                    self.interactions += 1;
                }
                if e.is_other_level() {
                    self.skipped.inputs_other_level += 1;
                    return;
                }
                self.skipped.inputs_rejected += 1;
                self.skipped.first_rejected.get_or_insert_with(|| format!("{file}: event {index} on `{key}`: {e}"));
                return;
            }
        };
        match observation {
            Observation::Detection(d) => {
                self.detections += 1;
                self.decoded += 1;
                let person = d.person_id.clone();
                self.people.insert(person.clone());
                match self.tracker.observe_detection(d) {
                    Outcome::Updated => self.take_fix(&person),
                    Outcome::Stale => self.skipped.detections_stale += 1,
                    Outcome::Refused => self.skipped.detections_refused += 1,
                    // Waiting for a laser reading: placed by one later, or unplaced.
                    _ => {}
                }
            }
            Observation::Range(r) => {
                let person = r.person_id.clone();
                match self.tracker.observe_range(r) {
                    // A waiting detection placed by this reading.
                    Outcome::Updated => self.take_fix(&person),
                    Outcome::Stale => self.skipped.detections_stale += 1,
                    _ => {}
                }
            }
            Observation::Interaction(i) => self.interaction(i),
            Observation::Robot(_) => {}
        }
    }

    /// Records the fix the tracker just placed for `person`.
    fn take_fix(&mut self, person: &str) {
        let fix = self.tracker.get(person).and_then(|t| t.fix).expect("an updated track has a fix");
        let f = Fix { stamp: fix.stamp, x: fix.position.x, y: fix.position.y, heading: fix.heading };
        self.fixes.entry(person.to_owned()).or_default().push(f);
        self.placed += 1;
    }

    /// An interaction: resolved to an object of the scenario (as the tracker resolves it to
    /// a region) and kept if the tracker accepts it.
    fn interaction(&mut self, i: InteractionObs) {
        let scenario = self.scenario;
        self.interactions += 1;
        self.people.insert(i.person_id.clone());
        let object = match &i.target {
            InteractionTarget::Object(id) => scenario.object(id).map(|(o, _)| o),
            InteractionTarget::Class { class, position } => scenario
                .nearest_object_of_class(class, *position, self.tracker.settings().interaction_radius_m)
                .and_then(|o| scenario.object(&o.id))
                .map(|(o, _)| o),
        };
        let (person, stamp) = (i.person_id.clone(), i.stamp);
        match (self.tracker.observe_interaction(i, scenario), object) {
            (Outcome::Updated, Some(o)) => self.touched.entry(person).or_default().push((stamp, o)),
            (Outcome::Unresolved, _) | (_, None) => self.skipped.interactions_unresolved += 1,
            _ => self.skipped.interactions_stale_or_refused += 1,
        }
    }

    /// Every person's fixes cut into walks, in the order they began (ties by person id).
    fn into_walks(self) -> Walks {
        let Replay { mut skipped, detections, interactions, decoded, placed, mut fixes, mut touched, people, .. } =
            self;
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
mod tests;
