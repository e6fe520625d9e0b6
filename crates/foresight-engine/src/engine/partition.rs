//! The engine as one predictor of a building split over several ([`Building::partition`]):
//! it tracks, believes and places on the levels it owns, and tells the other predictors,
//! each round ([`PeerRound`]), what they need of its people:
//!
//! - **hand-offs** ([`PersonHandoff`]): a person whose newest fix is by a portal that also
//!   stops on another predictor's level, with their fix, last interaction and whether they
//!   await a robot, sent again whenever their track changed, and once more when they walk
//!   away from it. The other predictor keeps them
//!   as a track on the sender's level (no belief, no placement there: the level is not its
//!   own), so that when they are seen on its level, by the same id or a new one at the
//!   portal's exit ([`super::Handover`]), it continues their track as one predictor of the
//!   whole building would;
//! - **claims** ([`Claim`]): such a person taken over on a level of the receiver: the
//!   sender drops its track of them ([`Engine::release`]);
//! - **people** ([`PeerPerson`]): every person with a belief, their probabilities over the
//!   other predictors' levels and their next arrival, for the others' placements: a robot
//!   is placed for everyone who may come to its level, as on the whole building. A
//!   predictor serves the arrivals on its own levels only (the others' robots serve
//!   theirs), so a robot that may ride lifts rides between the levels of its predictor.
//!
//! With every level's tables added, a predictor's beliefs are those of one predictor of the
//! whole building, bit for bit; its placements are too once the others' people of the same
//! round have come (in a running service, the round after), because with no robot riding
//! between predictors the placement problem is a sum over levels.

use super::{Engine, PersonState};
use crate::placing::PlacementGoal;
use foresight_core::building::Building;
use foresight_core::placement::ArrivalForecast;
use foresight_core::regions::RegionId;
use foresight_core::tracking::{Fix, Stamp, Track};
use nalgebra::Point2;
use std::collections::BTreeMap;

/// A person by a portal to another predictor's level, as the predictor of their level
/// last saw them.
#[derive(Debug, Clone, PartialEq)]
pub struct PersonHandoff {
    pub person_id: String,
    /// The level the fix is on (the sender's).
    pub level: usize,
    pub fix: Fix,
    pub last_seen: Stamp,
    /// The last interaction: building-wide region, stamp, and the object's class.
    pub last_region: Option<RegionId>,
    pub last_interaction: Option<Stamp>,
    pub last_class: Option<String>,
    /// The region where they arrived and wait for a robot (serving arrivals).
    pub awaiting: Option<RegionId>,
}

/// A person handed off by another predictor and now seen on a level of this one: the
/// id they had there, the level, and the stamp of the fix that took them over here.
#[derive(Debug, Clone, PartialEq)]
pub struct Claim {
    pub person_id: String,
    pub level: usize,
    pub stamp: Stamp,
}

/// A person with a belief, for the other predictors' placements.
#[derive(Debug, Clone, PartialEq)]
pub struct PeerPerson {
    pub person_id: String,
    pub level: usize,
    pub position: Point2<f64>,
    /// The probability of each region (building-wide id) of the levels the sender does not
    /// own, where it is above zero: what Eq. (9) weighs a robot there with.
    pub shares: Vec<(RegionId, f64)>,
    /// Their next arrival, with the latency objective.
    pub forecast: Option<ArrivalForecast>,
}

/// What a predictor of some levels tells the others after a round.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PeerRound {
    pub handoffs: Vec<PersonHandoff>,
    pub claims: Vec<Claim>,
    pub people: Vec<PeerPerson>,
}

impl PeerRound {
    pub fn is_empty(&self) -> bool {
        self.handoffs.is_empty() && self.claims.is_empty() && self.people.is_empty()
    }
}

/// The engine's side of the exchange.
#[derive(Debug, Default)]
pub(super) struct Peers {
    /// Per person, the revision of their track last handed off.
    sent: BTreeMap<String, u64>,
    claims: Vec<Claim>,
    /// Per other predictor, its newest people and when they came.
    people: BTreeMap<String, (Stamp, Vec<PeerPerson>)>,
    /// The people this engine claimed, and the first round after: the others' rounds may
    /// count them until the claim has reached them, for a TTL of rounds.
    claimed: BTreeMap<String, Option<Stamp>>,
}

impl Peers {
    /// The others' people who count for a round at `now`: the peers' whose newest came no
    /// more than `ttl_s` ago (the others are dropped), in the peers' name order.
    pub(super) fn current(&mut self, now: Stamp, ttl_s: f64) -> Vec<&PeerPerson> {
        self.people.retain(|_, (at, _)| now - *at <= ttl_s);
        self.claimed.retain(|_, at| now - *at.get_or_insert(now) <= ttl_s);
        self.people.values().flat_map(|(_, people)| people).collect()
    }
}

impl Engine {
    /// Takes another predictor's hand-off of a person on its level. Returns whether it was
    /// taken: not for a level this engine owns, nor when this engine has a newer fix of
    /// the person, nor when the tracker is full.
    pub fn take_handoff(&mut self, h: PersonHandoff) -> bool {
        if h.level >= self.building.levels().len() || self.building.owns(h.level) {
            self.counters.handoffs_refused += 1;
            return false;
        }
        let last = h.last_region.zip(h.last_interaction).filter(|(r, _)| r.index() < self.building.regions().len());
        let Some(track) = self.tracker.hand_in(&h.person_id, h.fix, last, h.last_seen) else {
            self.counters.handoffs_refused += 1;
            return false;
        };
        let theirs = track.last_interaction() == h.last_interaction;
        let arrival = track.last_region;
        let state = &mut track.state;
        if theirs && h.last_class.is_some() {
            state.last_class = h.last_class;
        }
        state.level = h.level;
        state.computed = None;
        state.filter = None;
        state.arrival = arrival;
        state.awaiting = h.awaiting.filter(|r| r.index() < self.building.regions().len());
        self.peers.sent.remove(&h.person_id);
        self.counters.handoffs_taken += 1;
        true
    }

    /// Another predictor took over a person this engine handed off: their track is
    /// dropped, unless it is on another level or has a fix newer than the one that took
    /// them over there.
    /// Returns whether it was dropped.
    pub fn release(&mut self, claim: &Claim) -> bool {
        let Some(track) = self.tracker.get(&claim.person_id) else { return false };
        let handed = track.state.level == claim.level && track.fix.is_none_or(|f| f.stamp <= claim.stamp);
        if !(handed && self.building.owns(claim.level)) {
            return false;
        }
        self.tracker.remove(&claim.person_id);
        self.peers.sent.remove(&claim.person_id);
        self.counters.released += 1;
        true
    }

    /// The people of another predictor (`peer`, its name) as its newest round gave them,
    /// received at `received`: they replace that predictor's earlier ones, and count for
    /// placement until [`super::EngineSettings::peer_ttl_s`] after `received`. A person
    /// this engine claimed is left out for that TTL (the other's round may have been made
    /// before the claim reached it).
    pub fn set_peer_people(&mut self, peer: &str, mut people: Vec<PeerPerson>, received: Stamp) {
        people.retain(|p| !self.peers.claimed.contains_key(&p.person_id));
        self.peers.people.insert(peer.to_owned(), (received, people));
    }

    /// Claims a person taken over on this engine's level (sent with the next round): they
    /// are no longer among the others' people, whose newest may still count them.
    pub(super) fn claim(&mut self, claim: Option<Claim>) {
        let Some(claim) = claim else { return };
        for (_, people) in self.peers.people.values_mut() {
            people.retain(|p| p.person_id != claim.person_id);
        }
        self.peers.claimed.insert(claim.person_id.clone(), None);
        self.peers.claims.push(claim);
    }

    /// This round's hand-offs and claims (a partition's; empty otherwise).
    pub(super) fn handoffs(&mut self) -> (Vec<PersonHandoff>, Vec<Claim>) {
        let claims = std::mem::take(&mut self.peers.claims);
        if !self.building.is_partition() {
            return (Vec::new(), claims);
        }
        let radius = self.settings.handover.map_or(super::Handover::default().radius_m, |h| h.radius_m);
        let building = &self.building;
        let mut out = Vec::new();
        let sent = &mut self.peers.sent;
        sent.retain(|person, _| self.tracker.get(person).is_some());
        for t in self.tracker.tracks() {
            let Some(fix) = t.fix.filter(|_| building.owns(t.state.level)) else { continue };
            // By a way out, whenever the track changed; and once more when they walk away
            // from it (the others then know they did not take it).
            let near = by_a_way_out(building, t.state.level, fix.position, radius);
            let before = sent.get(&t.person_id).copied();
            if near && before != Some(t.revision) {
                sent.insert(t.person_id.clone(), t.revision);
            } else if !near && before.is_some() {
                sent.remove(&t.person_id);
            } else {
                continue;
            }
            out.push(PersonHandoff {
                person_id: t.person_id.clone(),
                level: t.state.level,
                fix,
                last_seen: t.last_seen,
                last_region: t.last_region,
                last_interaction: t.last_interaction(),
                last_class: t.state.last_class.clone(),
                awaiting: t.state.awaiting,
            });
        }
        (out, claims)
    }
}

/// The claim of a person taken over from `track` by a fix stamped `stamp`, when the
/// track's fix is on another predictor's level (a hand-off).
pub(super) fn claim_of(building: &Building, track: Option<&Track<PersonState>>, stamp: Stamp) -> Option<Claim> {
    // A track without a fix (an interaction alone) is on no level yet.
    let t = track.filter(|t| t.fix.is_some() && !building.owns(t.state.level))?;
    Some(Claim { person_id: t.person_id.clone(), level: t.state.level, stamp })
}

/// Whether `p` on `level` is within `radius_m` of a stop of a portal that also stops on a
/// level of another predictor.
fn by_a_way_out(building: &Building, level: usize, p: Point2<f64>, radius_m: f64) -> bool {
    building.portals().iter().any(|portal| {
        let here = portal.stops.iter().any(|s| s.level == level && nalgebra::distance(&s.position, &p) <= radius_m);
        here && portal.stops.iter().any(|s| !building.owns(s.level))
    })
}

/// The probabilities of `probabilities` (building-wide) on the levels `building` does not
/// own, where above zero.
pub(super) fn shares_elsewhere(building: &Building, probabilities: &[f64]) -> Vec<(RegionId, f64)> {
    (0..building.levels().len())
        .filter(|&l| !building.owns(l))
        .flat_map(|l| building.level_regions(l))
        .filter(|&g| probabilities[g] > 0.0)
        .map(|g| (RegionId(g as u32), probabilities[g]))
        .collect()
}

/// A forecast's goals on the levels `building` owns: the arrivals its robots serve.
fn own_goals(building: &Building, mut forecast: ArrivalForecast) -> Option<ArrivalForecast> {
    if !building.is_partition() {
        return Some(forecast);
    }
    let keep: Vec<bool> =
        forecast.goals.iter().map(|&(g, _, _)| building.owns(building.region_level(RegionId(g as u32)).0)).collect();
    let mut k = keep.iter();
    forecast.goals.retain(|_| *k.next().unwrap_or(&false));
    let mut k = keep.iter();
    forecast.path_m.retain(|_| *k.next().unwrap_or(&false));
    (!forecast.goals.is_empty()).then_some(forecast)
}

/// What the other predictors need of this one's people (`own`, with their `forecasts`
/// when the latency objective places): on a partitioned building, everyone with a belief;
/// nobody otherwise.
pub(super) fn people_for_peers(
    building: &Building,
    own: &[PlacementGoal<'_>],
    forecasts: Option<&[(&str, ArrivalForecast)]>,
) -> Vec<PeerPerson> {
    if !building.is_partition() {
        return Vec::new();
    }
    let forecast_of = |id: &str| forecasts?.iter().find(|(p, _)| *p == id).map(|(_, f)| f.clone());
    own.iter()
        .map(|p| PeerPerson {
            person_id: p.person_id.to_owned(),
            level: p.level,
            position: p.position,
            shares: shares_elsewhere(building, &p.probabilities),
            forecast: forecast_of(p.person_id),
        })
        .collect()
}

/// This predictor's people and the others' (a person this one has a belief of is its
/// own), in person-id order as one predictor of the whole building has them.
pub(super) fn with_peers<'a>(
    mut own: Vec<PlacementGoal<'a>>,
    others: &[&'a PeerPerson],
    building: &Building,
) -> Vec<PlacementGoal<'a>> {
    if others.is_empty() {
        return own; // every round of a whole building's predictor: nothing to merge
    }
    let n = building.regions().len();
    let mine: Vec<&str> = own.iter().map(|p| p.person_id).collect();
    let theirs: Vec<PlacementGoal<'a>> = others
        .iter()
        .filter(|p| !mine.contains(&p.person_id.as_str()))
        .map(|p| {
            let mut probabilities = vec![0.0; n];
            for &(g, q) in p.shares.iter().filter(|(g, _)| g.index() < n) {
                probabilities[g.index()] = q;
            }
            PlacementGoal { person_id: &p.person_id, level: p.level, position: p.position, probabilities }
        })
        .collect();
    if theirs.is_empty() {
        return own;
    }
    own.extend(theirs);
    own.sort_by(|a, b| a.person_id.cmp(b.person_id));
    own
}

/// [`with_peers`] for the latency objective's forecasts, each with its goals on this
/// predictor's levels only ([`own_goals`]).
pub(super) fn forecasts_with_peers<'a>(
    own: Vec<(&'a str, ArrivalForecast)>,
    others: &[&'a PeerPerson],
    building: &Building,
) -> Vec<(&'a str, ArrivalForecast)> {
    if !building.is_partition() {
        return own;
    }
    let mine: Vec<&str> = own.iter().map(|(p, _)| *p).collect();
    let theirs = others
        .iter()
        .filter(|p| !mine.contains(&p.person_id.as_str()))
        .filter_map(|p| Some((p.person_id.as_str(), p.forecast.clone()?)));
    let mut all: Vec<(&'a str, ArrivalForecast)> =
        own.into_iter().chain(theirs).filter_map(|(p, f)| Some((p, own_goals(building, f)?))).collect();
    all.sort_by(|a, b| a.0.cmp(b.0));
    all
}
