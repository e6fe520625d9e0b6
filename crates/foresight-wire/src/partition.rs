//! The messages between the predictors of one building split over several
//! (`proto/foresight/v1/partition.proto`): a level's tables ([`LevelTables`]) and each
//! round's hand-offs, claims and people ([`PeerRound`]), both ways. Levels go by name and
//! regions by building-wide id; stamps travel as doubles, bit for bit.

use crate::proto;
use foresight_core::building::{Building, LevelTables, StopTable};
use foresight_core::placement::ArrivalForecast;
use foresight_core::regions::RegionId;
use foresight_core::tracking::{Fix, RangeSource, Stamp};
use foresight_engine::{Claim, PeerPerson, PeerRound, PersonHandoff};
use nalgebra::Point2;

/// Why another predictor's message does not fit this building.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}: {why}")]
pub struct PeerMessageError {
    pub message: &'static str,
    pub why: String,
}

/// A level's tables as the message its predictor answers with.
pub fn tables_message(t: &LevelTables) -> proto::LevelTables {
    let stop = |s: &StopTable| proto::StopTable {
        portal: s.portal.clone(),
        walks: s
            .walks
            .iter()
            .map(|(portal, length_m)| proto::StopWalk { portal: portal.clone(), length_m: *length_m })
            .collect(),
        to_region: s.to_region.iter().map(|&length_m| proto::RegionWalk { length_m }).collect(),
    };
    proto::LevelTables { level: t.level.clone(), regions: t.regions as u32, stops: t.stops.iter().map(stop).collect() }
}

/// The tables of a message (what they mean for this building is checked when they are
/// added: [`Building::add_tables`]).
pub fn tables_from_message(m: proto::LevelTables) -> LevelTables {
    let stop = |s: proto::StopTable| StopTable {
        portal: s.portal,
        walks: s.walks.into_iter().map(|w| (w.portal, w.length_m)).collect(),
        to_region: s.to_region.into_iter().map(|r| r.length_m).collect(),
    };
    LevelTables { level: m.level, regions: m.regions as usize, stops: m.stops.into_iter().map(stop).collect() }
}

/// One round's [`PeerRound`] of the predictor named `partition` (its first level), at
/// `now` with `epoch`.
pub fn peer_round_message(
    building: &Building,
    partition: &str,
    epoch: u64,
    now: Stamp,
    round: &PeerRound,
) -> proto::PartitionRound {
    let level = |l: usize| building.levels()[l].name.clone();
    let handoff = |h: &PersonHandoff| proto::PersonHandoff {
        person_id: h.person_id.clone(),
        level: level(h.level),
        fix_stamp_s: h.fix.stamp,
        x: h.fix.position.x,
        y: h.fix.position.y,
        heading: h.fix.heading,
        moving: h.fix.moving,
        laser: h.fix.source == RangeSource::Laser,
        last_seen_s: h.last_seen,
        last_region_id: h.last_region.zip(h.last_interaction).map(|(r, _)| r.0),
        last_interaction_s: h.last_interaction.unwrap_or(0.0),
        last_class: h.last_class.clone().unwrap_or_default(),
        awaiting_region_id: h.awaiting.map(|r| r.0),
    };
    let claim =
        |c: &Claim| proto::PersonClaim { person_id: c.person_id.clone(), level: level(c.level), fix_stamp_s: c.stamp };
    let person = |p: &PeerPerson| proto::PeerPerson {
        person_id: p.person_id.clone(),
        level: level(p.level),
        x: p.position.x,
        y: p.position.y,
        shares: p
            .shares
            .iter()
            .map(|&(r, probability)| proto::RegionProbability { region_id: r.0, probability })
            .collect(),
        forecast: p.forecast.as_ref().map(|f| proto::ArrivalForecast {
            goals: f
                .goals
                .iter()
                .zip(&f.path_m)
                .map(|(&(g, probability, arrival_s), &path_m)| proto::ArrivalGoal {
                    region_id: g as u32,
                    probability,
                    arrival_s,
                    path_m,
                })
                .collect(),
            followable: f.followable,
            walking: f.walking,
            dwell_s: f.dwell_s,
        }),
    };
    proto::PartitionRound {
        partition: partition.to_owned(),
        epoch,
        stamp_s: now,
        handoffs: round.handoffs.iter().map(handoff).collect(),
        claims: round.claims.iter().map(claim).collect(),
        people: round.people.iter().map(person).collect(),
    }
}

/// A message's [`PeerRound`] on this building: every level named one of its levels,
/// every region one of its regions, every number finite, every id a key chunk.
pub fn peer_round_from_message(building: &Building, m: proto::PartitionRound) -> Result<PeerRound, PeerMessageError> {
    let check = Checks { building };
    let handoffs = m.handoffs.into_iter().map(|h| check.handoff(h)).collect::<Result<_, _>>()?;
    let claims = m
        .claims
        .into_iter()
        .map(|c| {
            const M: &str = "PersonClaim";
            let person_id = check.id(M, "person_id", c.person_id)?;
            Ok(Claim {
                person_id,
                level: check.level(M, &c.level)?,
                stamp: check.number(M, "fix_stamp_s", c.fix_stamp_s)?,
            })
        })
        .collect::<Result<_, _>>()?;
    let people = m.people.into_iter().map(|p| check.person(p)).collect::<Result<_, _>>()?;
    Ok(PeerRound { handoffs, claims, people })
}

/// The checks of a peer's message against this building.
struct Checks<'b> {
    building: &'b Building,
}

impl Checks<'_> {
    fn error(message: &'static str, why: String) -> PeerMessageError {
        PeerMessageError { message, why }
    }

    fn level(&self, message: &'static str, name: &str) -> Result<usize, PeerMessageError> {
        self.building
            .level_named(name)
            .ok_or_else(|| Self::error(message, format!("level `{name}` is not one of the building's")))
    }

    fn region(&self, message: &'static str, field: &str, id: u32) -> Result<RegionId, PeerMessageError> {
        let n = self.building.regions().len();
        (id < n as u32)
            .then_some(RegionId(id))
            .ok_or_else(|| Self::error(message, format!("{field} {id}: the building has {n} regions")))
    }

    fn number(&self, message: &'static str, field: &str, v: f64) -> Result<f64, PeerMessageError> {
        v.is_finite().then_some(v).ok_or_else(|| Self::error(message, format!("{field} is not a finite number")))
    }

    /// An id as an input's (`Check::id`): one key chunk, not `@...`, at most
    /// [`foresight_core::tracking::MAX_ID_BYTES`].
    fn id(&self, message: &'static str, field: &str, id: String) -> Result<String, PeerMessageError> {
        let ok = foresight_core::tracking::is_key_chunk(&id)
            && !id.starts_with('@')
            && id.len() <= foresight_core::tracking::MAX_ID_BYTES;
        ok.then_some(id).ok_or_else(|| Self::error(message, format!("{field} is not an id (one key chunk)")))
    }

    fn handoff(&self, h: proto::PersonHandoff) -> Result<PersonHandoff, PeerMessageError> {
        const M: &str = "PersonHandoff";
        let heading = h.heading.map(|v| self.number(M, "heading", v)).transpose()?;
        let position = Point2::new(self.number(M, "x", h.x)?, self.number(M, "y", h.y)?);
        let source = if h.laser { RangeSource::Laser } else { RangeSource::Depth };
        let fix =
            Fix { stamp: self.number(M, "fix_stamp_s", h.fix_stamp_s)?, position, heading, moving: h.moving, source };
        let last_region = h.last_region_id.map(|r| self.region(M, "last_region_id", r)).transpose()?;
        let last_interaction =
            last_region.map(|_| self.number(M, "last_interaction_s", h.last_interaction_s)).transpose()?;
        Ok(PersonHandoff {
            person_id: self.id(M, "person_id", h.person_id)?,
            level: self.level(M, &h.level)?,
            fix,
            last_seen: self.number(M, "last_seen_s", h.last_seen_s)?,
            last_region,
            last_interaction,
            last_class: Some(h.last_class).filter(|c| !c.is_empty()),
            awaiting: h.awaiting_region_id.map(|r| self.region(M, "awaiting_region_id", r)).transpose()?,
        })
    }

    fn person(&self, p: proto::PeerPerson) -> Result<PeerPerson, PeerMessageError> {
        const M: &str = "PeerPerson";
        let shares = p
            .shares
            .iter()
            .map(|s| {
                Ok((
                    self.region(M, "shares.region_id", s.region_id)?,
                    self.number(M, "shares.probability", s.probability)?,
                ))
            })
            .collect::<Result<_, _>>()?;
        let level = self.level(M, &p.level)?;
        let position = Point2::new(self.number(M, "x", p.x)?, self.number(M, "y", p.y)?);
        let forecast = match p.forecast {
            None => None,
            Some(f) => {
                let mut goals = Vec::with_capacity(f.goals.len());
                let mut path_m = Vec::with_capacity(f.goals.len());
                for g in &f.goals {
                    let region = self.region(M, "forecast.goals.region_id", g.region_id)?;
                    let probability = self.number(M, "forecast.goals.probability", g.probability)?;
                    goals.push((region.index(), probability, self.number(M, "forecast.goals.arrival_s", g.arrival_s)?));
                    path_m.push(self.number(M, "forecast.goals.path_m", g.path_m)?);
                }
                let dwell_s = self.number(M, "forecast.dwell_s", f.dwell_s)?;
                Some(ArrivalForecast {
                    position,
                    level,
                    goals,
                    path_m,
                    followable: f.followable,
                    walking: f.walking,
                    dwell_s,
                })
            }
        };
        Ok(PeerPerson { person_id: self.id(M, "person_id", p.person_id)?, level, position, shares, forecast })
    }
}

#[cfg(test)]
mod tests;
