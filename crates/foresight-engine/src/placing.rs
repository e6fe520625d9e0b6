//! A round's placement: who may be placed, Eq. (9) level by level or the latency objective
//! building-wide, and serving arrivals.
//!
//! With Eq. (9) a robot is placed on the map of the level it is on (the level of its newest
//! state), among that level's candidates, for the share of every belief on that level's
//! regions: a person on another level who may come up or down to this one counts with that
//! share and excludes no place near them (they are not on this map). With the latency
//! objective the round is one problem over the whole building: every person's next arrival
//! over every level's regions, a robot driving on its own level, and a robot that may ride
//! lifts reaching the others through them (so it is sent to another level when that serves
//! best), while one that may not serves its own level only. A level with people on it keeps
//! one robot of its own: of its available robots, the one of lowest id does not ride this
//! round (a floor left without a robot waits a lift trip and back for its next arrival,
//! which the objective's horizon does not see; measured in EVALUATION.md). On a one-level site either is
//! the scenario's own placement, unchanged.

use crate::engine::{EngineCounters, PersonState, PlacementOut};
use crate::latency::LatencyObjective;
use crate::robots::{LiftRobots, Robots};
use foresight_core::building::{Building, BuildingDrives, BuildingLevel};
use foresight_core::placement::{place_for_latency_on, ArrivalForecast, RobotStart, NOWHERE};
use foresight_core::tracking::{Stamp, Tracker};
use nalgebra::Point2;

/// One person as placement sees them: id, level, position, and the probability of each
/// region of the building (building-wide ids) being where they need a robot next.
pub struct PlacementGoal<'a> {
    pub person_id: &'a str,
    pub level: usize,
    pub position: Point2<f64>,
    pub probabilities: Vec<f64>,
}

/// What placement is given per person: the newest belief, or, for a person awaiting a
/// robot where they arrived (serving arrivals), that region for certain.
pub fn placement_goals<'a>(building: &Building, tracker: &'a Tracker<PersonState>) -> Vec<PlacementGoal<'a>> {
    tracker
        .tracks()
        .filter_map(|t| {
            let belief = t.state.belief()?;
            let (level, position) = t.state.computed_at()?;
            let probabilities = match t.state.awaiting() {
                Some(region) => {
                    let mut q = vec![0.0; building.regions().len()];
                    q[region.index()] = 1.0;
                    q
                }
                None => belief.probabilities(),
            };
            Some(PlacementGoal { person_id: t.person_id.as_str(), level, position, probabilities })
        })
        .collect()
}

/// Coordinated placement (Eq. 9) of every available live robot, level by level, for
/// `people` (the engine's own and, on a partitioned building, the other predictors').
pub(crate) fn place<'a>(
    building: &Building,
    people: Vec<PlacementGoal<'a>>,
    robots: &'a Robots,
    counters: &mut EngineCounters,
    now: Stamp,
) -> Vec<PlacementOut<'a>> {
    if people.is_empty() {
        return Vec::new();
    }
    level_by_level(building, robots, counters, |at, counters| {
        let range = building.level_regions(at.level);
        // People on this level, and those elsewhere with some chance of coming here.
        let inputs: Vec<(usize, Point2<f64>, &[f64])> = people
            .iter()
            .enumerate()
            .filter_map(|(i, p)| {
                let q = &p.probabilities[range.clone()];
                if p.level == at.level {
                    Some((i, p.position, q))
                } else {
                    // Not on this map: they exclude no candidate.
                    q.iter().any(|&v| v > 0.0).then_some((i, NOWHERE, q))
                }
            })
            .collect();
        if inputs.is_empty() {
            return Vec::new();
        }
        let goals: Vec<(Point2<f64>, &[f64])> = inputs.iter().map(|&(_, p, q)| (p, q)).collect();
        let targets = at.floor.scenario.place_probabilities(&goals, at.positions);
        let mut out = Vec::with_capacity(at.ids.len());
        for (robot_id, target) in at.ids.iter().zip(targets) {
            match target {
                Some(t) => out.push(PlacementOut {
                    robot_id,
                    stamp: now,
                    level: at.level,
                    target: t.target,
                    expected_distance_m: t.expected_distance_m,
                    expected_latency_s: None,
                    people: served(t.people.iter().map(|&j| &people[inputs[j].0]), at.level),
                }),
                None => counters.placements_unassigned += 1,
            }
        }
        out
    })
}

/// Placement by the latency objective (docs/method.md §5b) of every available live robot,
/// building-wide: the next arrivals `forecasts` gives ([`LatencyObjective`]'s forecasts of
/// the engine's people, and on a partitioned building the other predictors' people's, each
/// with the arrivals on this predictor's levels) over every level's regions, each robot driving on its level, and one that may ride lifts
/// (`lift_robots`) through them to the others ([`BuildingDrives`]), so it is sent to
/// another level when that serves best; a level with people keeps one robot (module docs).
/// On a one-level site, the scenario's own placement.
pub(crate) fn place_for_latency<'a>(
    objective: &LatencyObjective,
    building: &Building,
    forecasts: Vec<(&'a str, ArrivalForecast)>,
    robots: &'a Robots,
    lift_robots: &LiftRobots,
    counters: &mut EngineCounters,
    now: Stamp,
) -> Vec<PlacementOut<'a>> {
    let v = objective.placement.robot_speed_mps;
    let (people, forecasts): (Vec<&str>, Vec<_>) = forecasts.into_iter().unzip();
    // A level with people on it (those placement serves: a forecast from their newest fix)
    // keeps one robot of its own (its available robot of lowest id): only the others may
    // ride away.
    let mut people_on = vec![false; building.levels().len()];
    for f in &forecasts {
        people_on[f.level] = true;
    }
    let mut kept = vec![false; building.levels().len()];
    let (ids, starts): (Vec<&str>, Vec<RobotStart>) = robots
        .iter()
        .filter_map(|(id, r)| {
            let (position, level) = (r.eligible()?, r.level());
            let keeper = people_on[level] && !std::mem::replace(&mut kept[level], true);
            Some((id, RobotStart { position, level, rides_lifts: lift_robots.admits(id) && !keeper }))
        })
        .unzip();
    if ids.is_empty() || forecasts.is_empty() {
        return Vec::new();
    }
    let drives = BuildingDrives::new(building, v);
    let targets = place_for_latency_on(&forecasts, &starts, &drives, &objective.placement);
    let out: Vec<PlacementOut<'a>> = ids
        .iter()
        .zip(targets)
        .map(|(robot_id, t)| PlacementOut {
            robot_id,
            stamp: now,
            level: t.level,
            target: t.target,
            // The lateness in metres of driving: what Eq. (9)'s field holds, in its unit.
            expected_distance_m: t.expected_latency_s * v,
            expected_latency_s: Some(t.expected_latency_s),
            people: t.people.iter().map(|&i| (people[i], forecasts[i].position)).collect(),
        })
        .collect();
    counters.placements += out.len() as u64;
    out
}

/// One level with available robots on it, as a placement round sees it.
struct LevelRobots<'l, 'a> {
    level: usize,
    floor: &'l BuildingLevel,
    /// The robots on it: ids, and positions in the same order.
    ids: &'l [&'a str],
    positions: &'l [Point2<f64>],
}

/// A round's placements: `place_level` of every level that has available robots, in
/// robot-id order, counted.
fn level_by_level<'a>(
    building: &Building,
    robots: &'a Robots,
    counters: &mut EngineCounters,
    mut place_level: impl FnMut(&LevelRobots<'_, 'a>, &mut EngineCounters) -> Vec<PlacementOut<'a>>,
) -> Vec<PlacementOut<'a>> {
    let robots: Vec<(&str, usize, Point2<f64>)> =
        robots.iter().filter_map(|(id, r)| Some((id, r.level(), r.eligible()?))).collect();
    let mut out = Vec::with_capacity(robots.len());
    for (level, floor) in building.levels().iter().enumerate() {
        let (ids, positions): (Vec<&str>, Vec<Point2<f64>>) =
            robots.iter().filter(|r| r.1 == level).map(|r| (r.0, r.2)).unzip();
        if !ids.is_empty() {
            out.extend(place_level(&LevelRobots { level, floor, ids: &ids, positions: &positions }, counters));
        }
    }
    // Levels were placed one after another.
    out.sort_by(|a, b| a.robot_id.cmp(b.robot_id));
    counters.placements += out.len() as u64;
    out
}

/// The people a robot on `level` serves, as (id, position): those on its level first.
fn served<'a, 'b>(people: impl Iterator<Item = &'b PlacementGoal<'a>>, level: usize) -> Vec<(&'a str, Point2<f64>)>
where
    'a: 'b,
{
    let (mut here, elsewhere): (Vec<_>, Vec<_>) = people.partition(|p| p.level == level);
    here.extend(elsewhere);
    here.into_iter().map(|p| (p.person_id, p.position)).collect()
}

/// Serving arrivals: a person whose last region changed has arrived there and awaits a
/// robot unless one is within `zone_m` of the region already (on its level); they stop
/// awaiting when one comes that near, or when their newest fix is farther than `zone_m`
/// from the region or on another level (they walked on).
pub(crate) fn update_arrivals(building: &Building, tracker: &mut Tracker<PersonState>, robots: &Robots, zone_m: f64) {
    let positions: Vec<(usize, Point2<f64>)> =
        robots.iter().filter_map(|(_, r)| Some((r.level(), r.eligible()?))).collect();
    for track in tracker.tracks_mut() {
        let Some(fix) = track.fix else { continue };
        let on = track.state.level();
        let state = &mut track.state;
        if state.arrival != track.last_region {
            state.arrival = track.last_region;
            state.awaiting = track.last_region;
        }
        let Some(region) = state.awaiting else { continue };
        let (level, local) = building.region_level(region);
        let zone = &building.levels()[level].scenario.region(local).bbox;
        let left = on != level || zone.distance_to(fix.position) > zone_m;
        if left || positions.iter().any(|&(l, p)| l == level && zone.distance_to(p) <= zone_m) {
            state.awaiting = None;
        }
    }
}
