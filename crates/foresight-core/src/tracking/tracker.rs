//! One track per person: fused position and heading, last interaction's region, TTL.

use super::fusion::{heading_from_body, heading_of_motion, match_range, place_detection, RangeSource};
use super::observation::{Detection, InteractionObs, InteractionTarget, Observation, RangeObs, Stamp};
use crate::geometry::Pose;
use crate::regions::RegionId;
use foldhash::HashMap;
use nalgebra::Point2;
use std::collections::VecDeque;

/// What the tracker needs to know about the semantic map: which region an object is in.
pub trait Semantics {
    /// The region of the object with this id, if the map has it.
    fn region_of_object(&self, object_id: &str) -> Option<RegionId>;
    /// The region of the nearest object of `class` within `within_m` of `p`.
    fn region_of_class_near(&self, class: &str, p: Point2<f64>, within_m: f64) -> Option<RegionId>;
}

impl Semantics for crate::scenario::Scenario {
    fn region_of_object(&self, object_id: &str) -> Option<RegionId> {
        crate::scenario::Scenario::region_of_object(self, object_id)
    }
    fn region_of_class_near(&self, class: &str, p: Point2<f64>, within_m: f64) -> Option<RegionId> {
        let object = self.nearest_object_of_class(class, p, within_m)?;
        crate::scenario::Scenario::region_of_object(self, &object.id)
    }
}

/// Tracking parameters (validated by the caller: all finite and positive).
#[derive(Debug, Clone, PartialEq)]
pub struct TrackerSettings {
    /// At most this many people are tracked; observations of more are refused and counted.
    pub max_people: usize,
    /// A person unseen for this long (stamps vs `now`) is dropped.
    pub person_ttl_s: f64,
    /// A laser reading fuses with a detection of the same person within this time (0.2 s).
    pub range_window_s: f64,
    /// The heading of recent motion is taken over this window.
    pub motion_window_s: f64,
    /// Less displacement than this over the motion window is standing still.
    pub min_motion_m: f64,
    /// An interaction given by class resolves to the nearest such object within this (1.5 m).
    pub interaction_radius_m: f64,
    /// A detection without range waits this long for a laser reading, then is unplaceable.
    pub pending_timeout_s: f64,
    /// Ids longer than this (bytes) are rejected by [`Tracker::admit`] (128).
    pub max_id_bytes: usize,
    /// Observations stamped further than this from their receive time, either way, are
    /// rejected by [`Tracker::admit`], seconds (10): a stamp far in the future would
    /// otherwise hold a track, and its TTL, for as long.
    pub stamp_window_s: f64,
}

impl Default for TrackerSettings {
    fn default() -> Self {
        Self {
            max_people: 256,
            person_ttl_s: 30.0,
            range_window_s: 0.2,
            motion_window_s: 2.0,
            min_motion_m: 0.2,
            interaction_radius_m: 1.5,
            pending_timeout_s: 1.0,
            max_id_bytes: 128,
            stamp_window_s: 10.0,
        }
    }
}

/// Everything the tracker did not use, and how it used the rest. Nothing is dropped unseen.
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize)]
pub struct TrackerCounters {
    /// Detections placed with a laser reading.
    pub placed_laser: u64,
    /// Detections placed with the camera's depth.
    pub placed_depth: u64,
    /// Detections with neither laser nor depth range.
    pub unplaceable: u64,
    /// Observations older than the track's last (ignored).
    pub stale: u64,
    /// Observations of a new person while `max_people` are tracked (ignored).
    pub refused: u64,
    /// People dropped after `person_ttl_s` unseen.
    pub expired: u64,
    /// Tracks handed over to another id (the same person, seen next under another id:
    /// [`Tracker::hand_over`]).
    pub handed_over: u64,
    /// Interactions whose region was resolved.
    pub interactions: u64,
    /// Interactions with an unknown object, or no object of the class nearby (ignored).
    pub unresolved: u64,
    /// Laser readings that aged out without meeting a detection.
    pub ranges_unused: u64,
    /// Observations with an id longer than `max_id_bytes` (ignored).
    pub ids_too_long: u64,
    /// Observations stamped more than `stamp_window_s` from their receive time (ignored).
    pub stamps_out_of_window: u64,
    /// Detections without range of a new person while `max_people` wait (ignored).
    pub pending_refused: u64,
}

/// Where one person was last placed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fix {
    pub stamp: Stamp,
    pub position: Point2<f64>,
    /// θ_h: from the body orientation when seen, else from recent motion, else the last known.
    pub heading: Option<f64>,
    /// Whether the person moved at least `min_motion_m` over the motion window.
    pub moving: bool,
    pub source: RangeSource,
}

/// One person. `S` is what the tracker's owner keeps per person (the engine: the person's
/// belief or goal filter), so that it lives and expires with the track.
#[derive(Debug, Clone, PartialEq)]
pub struct Track<S = ()> {
    pub person_id: String,
    /// `None` until a detection could be placed (an interaction alone creates a track).
    pub fix: Option<Fix>,
    /// R_L, the region of the last observed interaction.
    pub last_region: Option<RegionId>,
    /// Newest stamp of any observation used.
    pub last_seen: Stamp,
    /// Increases with every observation used: a belief is stale when this changed.
    pub revision: u64,
    /// The owner's per-person state.
    pub state: S,
    last_interaction: Option<Stamp>,
    history: VecDeque<(Stamp, Point2<f64>)>,
}

impl<S: Default> Track<S> {
    fn new(person_id: &str, stamp: Stamp) -> Self {
        Self {
            state: S::default(),
            person_id: person_id.to_owned(),
            fix: None,
            last_region: None,
            last_seen: stamp,
            revision: 0,
            last_interaction: None,
            history: VecDeque::new(),
        }
    }
}

impl<S> Track<S> {
    /// The stamp of the interaction that set [`Track::last_region`].
    pub fn last_interaction(&self) -> Option<Stamp> {
        self.last_interaction
    }

    /// S = (X_h, θ_h), when both are known.
    pub fn pose(&self) -> Option<Pose> {
        let f = self.fix?;
        Some(Pose::new(f.position.x, f.position.y, f.heading?))
    }

    /// Walking speed over the motion window: the distance between its first and newest
    /// fix over the time between them, m/s (`None` with fewer than two fixes, or no time).
    pub fn speed_mps(&self) -> Option<f64> {
        let (&(t0, p0), &(t1, p1)) = (self.history.front()?, self.history.back()?);
        (t1 > t0).then(|| nalgebra::distance(&p0, &p1) / (t1 - t0))
    }

    fn touch(&mut self, stamp: Stamp) {
        self.last_seen = self.last_seen.max(stamp);
        self.revision += 1;
    }
}

/// What became of one observation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Used: the person's track changed.
    Updated,
    /// A laser reading kept for detections to come.
    Buffered,
    /// A detection without range, waiting for a laser reading.
    Pending,
    /// Older than the track's last observation of the same kind: ignored.
    Stale,
    /// A new person while the tracker is full: ignored.
    Refused,
    /// An interaction whose region could not be found: ignored.
    Unresolved,
}

/// The laser readings kept per person.
const RANGES_PER_PERSON: usize = 8;

/// All people of a site. Time comes only from stamps and the `now` given to [`Tracker::expire`].
///
/// The maps are keyed by person id and hashed (foldhash): every detection looks its
/// person up a few times, and with 1000 people the ordered maps' string comparisons were
/// most of the tracker's time (BENCHMARKS.md, part 4). Order is restored where it is
/// seen: [`Tracker::tracks`] and [`Tracker::expire`] sort by id.
#[derive(Debug)]
pub struct Tracker<S = ()> {
    settings: TrackerSettings,
    tracks: HashMap<String, Track<S>>,
    ranges: HashMap<String, VecDeque<(RangeObs, bool)>>,
    pending: HashMap<String, Detection>,
    counters: TrackerCounters,
}

impl<S: Default> Default for Tracker<S> {
    fn default() -> Self {
        Self::new(TrackerSettings::default())
    }
}

impl<S: Default> Tracker<S> {
    pub fn new(settings: TrackerSettings) -> Self {
        Self {
            settings,
            tracks: HashMap::default(),
            ranges: HashMap::default(),
            pending: HashMap::default(),
            counters: TrackerCounters::default(),
        }
    }

    pub fn settings(&self) -> &TrackerSettings {
        &self.settings
    }
    pub fn counters(&self) -> &TrackerCounters {
        &self.counters
    }
    pub fn len(&self) -> usize {
        self.tracks.len()
    }
    pub fn is_empty(&self) -> bool {
        self.tracks.is_empty()
    }
    pub fn get(&self, person_id: &str) -> Option<&Track<S>> {
        self.tracks.get(person_id)
    }
    /// The person's track, to update the owner's state.
    pub fn get_mut(&mut self, person_id: &str) -> Option<&mut Track<S>> {
        self.tracks.get_mut(person_id)
    }
    /// Tracks in person-id order.
    pub fn tracks(&self) -> impl Iterator<Item = &Track<S>> {
        let mut tracks: Vec<&Track<S>> = self.tracks.values().collect();
        tracks.sort_unstable_by(|a, b| a.person_id.cmp(&b.person_id));
        tracks.into_iter()
    }
    /// Tracks in person-id order, to update the owner's state.
    pub fn tracks_mut(&mut self) -> impl Iterator<Item = &mut Track<S>> {
        let mut tracks: Vec<&mut Track<S>> = self.tracks.values_mut().collect();
        tracks.sort_unstable_by(|a, b| a.person_id.cmp(&b.person_id));
        tracks.into_iter()
    }

    /// Whether an observation received at `received` (the receiver's clock) may be
    /// observed: its ids within `max_id_bytes`, its stamp within `stamp_window_s` of
    /// `received`. What is refused is counted.
    pub fn admit(&mut self, observation: &Observation, received: Stamp) -> bool {
        let stamp = observation.stamp();
        let ids: [&str; 2] = match observation {
            Observation::Detection(d) => [&d.person_id, &d.sensor_id],
            Observation::Range(r) => [&r.person_id, &r.sensor_id],
            Observation::Interaction(i) => [&i.person_id, &i.sensor_id],
            Observation::Robot(r) => [&r.robot_id, ""],
        };
        if ids.iter().any(|id| id.len() > self.settings.max_id_bytes) {
            self.counters.ids_too_long += 1;
            return false;
        }
        // NaN compares false: not within.
        let within = (stamp - received).abs() <= self.settings.stamp_window_s;
        if !within {
            self.counters.stamps_out_of_window += 1;
            return false;
        }
        true
    }

    /// A laser range to a person: fuses with a waiting detection, else is kept for one.
    pub fn observe_range(&mut self, r: RangeObs) -> Outcome {
        let window = self.settings.range_window_s;
        if let Some(d) = self.pending.get(&r.person_id) {
            if (d.stamp - r.stamp).abs() <= window {
                let d = self.pending.remove(&r.person_id).expect("pending detection");
                return self.place(&d, Some(&r));
            }
        }
        if !self.ranges.contains_key(&r.person_id) && self.ranges.len() >= self.settings.max_people {
            self.counters.refused += 1;
            return Outcome::Refused;
        }
        let buf = self.ranges.entry(r.person_id.clone()).or_default();
        if buf.len() == RANGES_PER_PERSON {
            if let Some((_, false)) = buf.pop_front() {
                self.counters.ranges_unused += 1;
            }
        }
        buf.push_back((r, false));
        Outcome::Buffered
    }

    /// A person detection: placed with a laser reading within the window, else with its
    /// depth, else it waits for a laser reading (and is unplaceable if none comes).
    pub fn observe_detection(&mut self, d: Detection) -> Outcome {
        if self.is_stale_fix(&d.person_id, d.stamp) {
            self.counters.stale += 1;
            return Outcome::Stale;
        }
        let window = self.settings.range_window_s;
        let laser = self.ranges.get_mut(&d.person_id).and_then(|buf| {
            let best = match_range(buf.iter().map(|(r, _)| r), d.stamp, window)?.stamp;
            let entry = buf.iter_mut().find(|(r, _)| r.stamp == best)?;
            entry.1 = true;
            Some(entry.0.clone())
        });
        if laser.is_none() && d.range.is_none() {
            if !self.pending.contains_key(&d.person_id) && self.pending.len() >= self.settings.max_people {
                self.counters.pending_refused += 1;
                return Outcome::Refused;
            }
            if self.pending.insert(d.person_id.clone(), d).is_some() {
                self.counters.unplaceable += 1;
            }
            return Outcome::Pending;
        }
        self.place(&d, laser.as_ref())
    }

    /// An interaction: the person's last region R_L becomes the object's region.
    pub fn observe_interaction(&mut self, i: InteractionObs, semantics: &impl Semantics) -> Outcome {
        let region = match &i.target {
            InteractionTarget::Object(id) => semantics.region_of_object(id),
            InteractionTarget::Class { class, position } => {
                semantics.region_of_class_near(class, *position, self.settings.interaction_radius_m)
            }
        };
        let Some(region) = region else {
            self.counters.unresolved += 1;
            return Outcome::Unresolved;
        };
        let Some(track) = self.track_mut(&i.person_id, i.stamp) else {
            return Outcome::Refused;
        };
        if track.last_interaction.is_some_and(|t| i.stamp < t) {
            self.counters.stale += 1;
            return Outcome::Stale;
        }
        track.last_interaction = Some(i.stamp);
        track.last_region = Some(region);
        track.touch(i.stamp);
        self.counters.interactions += 1;
        Outcome::Updated
    }

    /// Brings back a person's last interaction after a restart of the tracker's owner
    /// (what `Engine::remember` restores from a state snapshot): a track without a fix,
    /// last seen at `last_seen`, so that it expires on the same schedule as before unless
    /// it is seen again. `None` when the person is tracked already (what the tracker
    /// knows is newer) or the tracker is full (counted as refused).
    pub fn restore(
        &mut self,
        person_id: &str,
        last_region: RegionId,
        last_interaction: Stamp,
        last_seen: Stamp,
    ) -> Option<&mut Track<S>> {
        if self.tracks.contains_key(person_id) {
            return None;
        }
        let track = self.track_mut(person_id, last_seen)?;
        track.last_region = Some(last_region);
        track.last_interaction = Some(last_interaction);
        Some(track)
    }

    /// Hands the track of `from` over to `to`, the same person seen next under another id
    /// (a camera host on another building level that numbers its people itself): `to`
    /// takes `from`'s last interaction, unless its own is newer, and the owner's state; it
    /// keeps its own fix and motion; `from` is dropped. Returns whether both were tracked
    /// (nothing changes otherwise).
    pub fn hand_over(&mut self, from: &str, to: &str) -> bool {
        if from == to || !self.tracks.contains_key(to) {
            return false;
        }
        let Some(old) = self.tracks.remove(from) else { return false };
        let new = self.tracks.get_mut(to).expect("checked above");
        if old.last_interaction.is_some_and(|o| new.last_interaction.is_none_or(|n| o > n)) {
            new.last_interaction = old.last_interaction;
            new.last_region = old.last_region;
        }
        new.state = old.state;
        new.last_seen = new.last_seen.max(old.last_seen);
        new.revision += 1;
        self.counters.handed_over += 1;
        true
    }

    /// Takes a person from another predictor of the building (the levels it owns): their
    /// newest fix there, last interaction and last seen. A person tracked here already
    /// takes them when the fix is not older than their own (their motion starts afresh,
    /// the fix being on another map; the newer last interaction is kept); a new person is
    /// tracked from them. `None`: the person's own fix is newer, or the tracker is full
    /// (counted as refused).
    pub fn hand_in(
        &mut self,
        person_id: &str,
        fix: Fix,
        last: Option<(RegionId, Stamp)>,
        last_seen: Stamp,
    ) -> Option<&mut Track<S>> {
        if self.tracks.get(person_id).and_then(|t| t.fix).is_some_and(|f| f.stamp > fix.stamp) {
            return None;
        }
        let track = self.track_mut(person_id, last_seen)?;
        track.fix = Some(fix);
        track.history.clear();
        if let Some((region, at)) = last {
            if track.last_interaction.is_none_or(|t| at > t) {
                track.last_region = Some(region);
                track.last_interaction = Some(at);
            }
        }
        track.touch(last_seen);
        Some(track)
    }

    /// Drops the person's track (taken by another predictor of the building).
    pub fn remove(&mut self, person_id: &str) -> Option<Track<S>> {
        self.tracks.remove(person_id)
    }

    /// Forgets the person's motion (the fixes of the motion window; the heading last
    /// known stays): what their next fix is compared with starts afresh. For a person
    /// seen next on another building level, whose positions are on another map.
    pub fn restart_motion(&mut self, person_id: &str) {
        if let Some(track) = self.tracks.get_mut(person_id) {
            track.history.clear();
        }
    }

    /// Drops people unseen for `person_ttl_s` at `now`, detections that waited too long
    /// for a laser reading, and old laser readings. Returns the ids of the people dropped,
    /// in id order.
    pub fn expire(&mut self, now: Stamp) -> Vec<String> {
        let ttl = self.settings.person_ttl_s;
        let mut gone: Vec<String> =
            self.tracks.values().filter(|t| now - t.last_seen > ttl).map(|t| t.person_id.clone()).collect();
        gone.sort_unstable();
        for id in &gone {
            self.tracks.remove(id);
        }
        self.counters.expired += gone.len() as u64;

        let wait = self.settings.pending_timeout_s;
        let before = self.pending.len();
        self.pending.retain(|_, d| now - d.stamp <= wait);
        self.counters.unplaceable += (before - self.pending.len()) as u64;

        let mut unused = 0;
        self.ranges.retain(|_, buf| {
            buf.retain(|(r, used)| {
                let keep = now - r.stamp <= wait;
                unused += u64::from(!keep && !used);
                keep
            });
            !buf.is_empty()
        });
        self.counters.ranges_unused += unused;
        gone
    }

    fn is_stale_fix(&self, person_id: &str, stamp: Stamp) -> bool {
        self.tracks.get(person_id).and_then(|t| t.fix).is_some_and(|f| stamp < f.stamp)
    }

    /// The person's track, created if there is room (else counted as refused).
    fn track_mut(&mut self, person_id: &str, stamp: Stamp) -> Option<&mut Track<S>> {
        if !self.tracks.contains_key(person_id) {
            if self.tracks.len() >= self.settings.max_people {
                self.counters.refused += 1;
                return None;
            }
            self.tracks.insert(person_id.to_owned(), Track::new(person_id, stamp));
        }
        self.tracks.get_mut(person_id)
    }

    fn place(&mut self, d: &Detection, laser: Option<&RangeObs>) -> Outcome {
        let Some(placed) = place_detection(d, laser) else {
            self.counters.unplaceable += 1;
            return Outcome::Pending;
        };
        if self.is_stale_fix(&d.person_id, d.stamp) {
            self.counters.stale += 1;
            return Outcome::Stale;
        }
        let s = self.settings.clone();
        let Some(track) = self.track_mut(&d.person_id, d.stamp) else {
            return Outcome::Refused;
        };
        while track.history.front().is_some_and(|(t, _)| d.stamp - t > s.motion_window_s) {
            track.history.pop_front();
        }
        let motion = heading_of_motion(track.history.make_contiguous(), placed.position, s.min_motion_m);
        let heading = heading_from_body(d).or(motion).or(track.fix.and_then(|f| f.heading));
        track.history.push_back((d.stamp, placed.position));
        track.fix = Some(Fix {
            stamp: d.stamp,
            position: placed.position,
            heading,
            moving: motion.is_some(),
            source: placed.source,
        });
        track.touch(d.stamp);
        match placed.source {
            RangeSource::Laser => self.counters.placed_laser += 1,
            RangeSource::Depth => self.counters.placed_depth += 1,
        }
        Outcome::Updated
    }
}

#[cfg(test)]
mod tests;
