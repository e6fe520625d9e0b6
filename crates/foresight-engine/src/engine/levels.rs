//! The engine across building levels: a person seen on another level than their last
//! (their motion starts afresh), a new person who came by a lift or stairs ([`Handover`]),
//! and the objects an interaction on a level resolves to.

use super::partition::{claim_of, Claim};
use super::{Engine, Outcome, Stamp};
use foresight_core::building::Building;
use foresight_core::regions::RegionId;
use foresight_core::tracking::Semantics;
use nalgebra::Point2;

/// A person who takes a lift or stairs and is next seen on another level under another id
/// (camera hosts that number their people themselves) keeps their track: a person id first
/// placed within `radius_m` of a portal's stop is handed the track of the person whose
/// newest fix was within `radius_m` of the same portal's stop on another level, at least
/// the ride's shortest time earlier ([`Building::shortest_ride_s`]: nobody rides a lift in
/// no time, so someone just seen by the lift upstairs is not who steps out downstairs)
/// and at most `window_s`, and who has not been seen since (the latest to leave, when
/// several did). Their last interaction and belief state go to the new id; the old id is
/// dropped ([`super::Round::handed_over`]). A person who waits unseen by a lift for a
/// ride's time can be taken for someone else: the rule knows positions and times, not faces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Handover {
    pub radius_m: f64,
    pub window_s: f64,
}

impl Default for Handover {
    /// 2 m around a stop (a lift's landing), two minutes (a wait and a ride of several levels).
    fn default() -> Self {
        Handover { radius_m: 2.0, window_s: 120.0 }
    }
}

/// A person seen on a level they were not tracked on: their id, and whether they are new.
pub(super) struct Arrival {
    person: String,
    new: bool,
    /// The track was another predictor's hand-off: claimed once the fix is placed.
    claim: Option<Claim>,
}

impl Engine {
    /// Before a detection or range of `person` on `level` stamped `stamp`: when the person
    /// is tracked on another level and the fix is not stale, their motion starts afresh
    /// (positions on two levels are not comparable). Returns the person's id when the
    /// level they are on has to be set once the fix is placed (a change of level, or a new
    /// person on a level other than the first or who may have come by a portal), `None`
    /// otherwise: the common case of a person seen again on their level costs no
    /// allocation, and a one-level site no lookup.
    pub(super) fn arrives_on(&mut self, person: &str, level: usize, stamp: Stamp) -> Option<Arrival> {
        if self.building.levels().len() == 1 {
            return None; // one level, no portals: nobody changes level
        }
        match self.tracker.get(person) {
            Some(track) if track.state.level == level => None,
            Some(track) => {
                let claim = claim_of(&self.building, Some(track), stamp);
                if track.fix.is_none_or(|f| f.stamp <= stamp) {
                    self.tracker.restart_motion(person);
                }
                Some(Arrival { person: person.to_owned(), new: false, claim })
            }
            None => {
                let handover = self.settings.handover.is_some() && !self.building.portals().is_empty();
                (level != 0 || handover).then(|| Arrival { person: person.to_owned(), new: true, claim: None })
            }
        }
    }

    /// After a detection or range: a placed fix puts the person on `level`, and a new
    /// person there may be someone who came by a portal ([`Handover`]).
    pub(super) fn placed_on(&mut self, arrival: Option<Arrival>, level: usize, outcome: Outcome) -> Outcome {
        let (Outcome::Updated, Some(arrival)) = (outcome, arrival) else { return outcome };
        self.claim(arrival.claim);
        if arrival.new {
            if let Some(from) = self.came_by_portal(&arrival.person, level) {
                let stamp = self.tracker.get(&arrival.person).and_then(|t| t.fix).map(|f| f.stamp);
                self.claim(stamp.and_then(|s| claim_of(&self.building, self.tracker.get(&from), s)));
                self.tracker.hand_over(&from, &arrival.person);
                self.handed_over.push((from, arrival.person.clone()));
            }
        }
        if let Some(track) = self.tracker.get_mut(&arrival.person) {
            track.state.level = level;
        }
        outcome
    }

    /// The person whose track a new person on `level` takes over ([`Handover`]), if any.
    fn came_by_portal(&self, person: &str, level: usize) -> Option<String> {
        let h = self.settings.handover?;
        let fix = self.tracker.get(person)?.fix?;
        let portals = |on: usize, at: Point2<f64>| {
            self.building.portals().iter().enumerate().filter(move |(_, p)| {
                p.stops.iter().any(|s| s.level == on && nalgebra::distance(&s.position, &at) <= h.radius_m)
            })
        };
        let here: Vec<usize> = portals(level, fix.position).map(|(i, _)| i).collect();
        if here.is_empty() {
            return None;
        }
        let rode = |i: usize, from: usize, left: Stamp| {
            let taken = fix.stamp - left;
            here.contains(&i)
                && taken <= h.window_s
                && self.building.shortest_ride_s(i, from, level).is_some_and(|s| taken >= s)
        };
        self.tracker
            .tracks()
            .filter(|t| t.person_id != person && t.state.level != level && t.last_seen <= fix.stamp)
            .filter_map(|t| Some((t, t.fix?)))
            .filter(|(t, f)| portals(t.state.level, f.position).any(|(i, _)| rode(i, t.state.level, f.stamp)))
            .max_by(|a, b| a.1.stamp.total_cmp(&b.1.stamp))
            .map(|(t, _)| t.person_id.clone())
    }
}

/// The objects of one level, as an interaction on it resolves them (building-wide regions).
pub(super) struct LevelObjects<'a> {
    pub(super) building: &'a Building,
    pub(super) level: usize,
}

impl Semantics for LevelObjects<'_> {
    fn region_of_object(&self, object_id: &str) -> Option<RegionId> {
        self.building.region_of_object(self.level, object_id)
    }
    fn region_of_class_near(&self, class: &str, p: Point2<f64>, within_m: f64) -> Option<RegionId> {
        self.building.region_of_class_near(self.level, class, p, within_m)
    }
}
