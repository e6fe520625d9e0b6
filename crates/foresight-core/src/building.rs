//! Buildings of several levels joined by portals (lifts and stairs): one belief over the
//! activity regions of every level, the path length to a region on another level going
//! through the portals (docs/method.md §4 across levels).
//!
//! Each level is a [`Scenario`] of its own (its grid, regions and distance fields). A portal
//! stops on some levels at a point of each; riding it from one level to another costs
//! `board_cost_m + per_level_cost_m · (levels travelled)`, in metres of walking (a lift's
//! wait and ride times multiplied by a walking speed; a stair's climb). The path from a
//! person on level `a` to region `r` on level `b` is the shortest combination of walks and
//! rides, **exact with respect to the per-level distance fields plus the portal costs**:
//!
//! - one distance field per portal stop, built with the level's ([`DistanceField`]);
//! - at build, two small tables: the walk between every two stops of a level (one lookup
//!   in a stop's field each) and the walk from every stop to every region of its level (one
//!   lookup in the region's field each);
//! - per update: one lookup per stop of the person's level, a Dijkstra over the stops
//!   (rides and walks between stops, a graph of at most portals × levels nodes), then per
//!   region on another level the minimum over its level's stops of stop distance + table.
//!
//! Per-update work depends on the numbers of portals and regions, not on the map's size,
//! and memory is what the levels hold plus one field per stop: no field per region pair.
//! θ_opt towards a region on another level is the heading along the path to the first
//! portal of that shortest combination (its stop field's look-ahead). A region of the
//! person's own level keeps its direct path (a detour through other levels is taken when it
//! is strictly shorter, which a positive boarding cost makes rare).

use super::belief::{Belief, LikelihoodParams, PathObservation};
use super::field::DistanceField;
use super::geometry::Pose;
use super::grid::Cell;
use super::model::InteractionModel;
use super::regions::{ActivityRegion, RegionId};
use super::scenario::{PriorTables, Scenario};
use nalgebra::Point2;
use std::ops::Range;
use std::sync::Arc;

mod drives;
mod partition;
pub use drives::BuildingDrives;
pub use partition::{LevelTables, StopTable, TablesError};

/// The walking speed a portal's times become metres at, by default (building files:
/// a lift's wait and ride), m/s.
pub const WALKING_SPEED_MPS: f64 = 1.2;

/// What a portal is: a lift (board, wait, ride) or stairs (walk).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PortalKind {
    Lift,
    Stairs,
}

/// One level a portal stops at, and where (the point people enter and leave it).
#[derive(Debug, Clone, PartialEq)]
pub struct PortalStop {
    pub level: usize,
    pub position: Point2<f64>,
}

/// A lift or a stair between levels.
#[derive(Debug, Clone, PartialEq)]
pub struct Portal {
    pub name: String,
    pub kind: PortalKind,
    pub stops: Vec<PortalStop>,
    /// Cost of one ride, in metres of walking: a lift's mean wait, a stair's landing.
    pub board_cost_m: f64,
    /// Cost per level travelled, in metres of walking.
    pub per_level_cost_m: f64,
}

/// One level of a building. The scenario is shared: a service on one level of a building
/// and its engine hold the same one.
#[derive(Debug)]
pub struct BuildingLevel {
    pub name: String,
    pub elevation: f64,
    pub scenario: Arc<Scenario>,
}

/// Why a building cannot be assembled.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BuildingError {
    #[error("a building needs at least one level")]
    NoLevels,
    #[error("portal `{portal}`: stop on level {level}, which the building does not have")]
    NoSuchLevel { portal: String, level: usize },
    #[error("portal `{portal}`: no free cell near its stop on level `{level}` ({x:.2}, {y:.2})")]
    StopBlocked { portal: String, level: String, x: f64, y: f64 },
    #[error("portal `{portal}`: costs must be finite and >= 0")]
    BadCost { portal: String },
    #[error("a partition of the building owns level {level}, which the building does not have")]
    NotOwnable { level: usize },
    #[error("a partition of the building must own at least one level")]
    OwnsNoLevel,
}

/// A stop as the search sees it: portal, level, its cell and field (`None` on a level
/// another predictor owns: [`Building::partition`]).
#[derive(Debug)]
struct Stop {
    portal: usize,
    level: usize,
    cell: Cell,
    field: Option<DistanceField>,
}

/// A building: its levels, portals, and the tables that make cross-level paths lookups.
#[derive(Debug)]
pub struct Building {
    levels: Vec<BuildingLevel>,
    portals: Vec<Portal>,
    stops: Vec<Stop>,
    /// Per stop, the stops of its level with the walk between them.
    walks: Vec<Vec<(usize, f64)>>,
    /// Per stop, the stops of the same portal on other levels with the ride's cost.
    rides: Vec<Vec<(usize, f64)>>,
    /// Per stop, the walk from it to each region of its level (by local region index).
    to_region: Vec<Vec<Option<f64>>>,
    /// Global region index → (level, local region).
    regions: Vec<(usize, RegionId)>,
    /// Per level, its first global region index.
    offsets: Vec<usize>,
    /// The interaction model over every level's classes, the priors' source.
    model: InteractionModel,
    priors: PriorTables,
    all_regions: Vec<ActivityRegion>,
    /// Per level: whether this building holds its fields (every level but in a
    /// [`Building::partition`]), and whether its stops' tables are known (its own, or
    /// another predictor's given by [`Building::add_tables`]).
    owned: Vec<bool>,
    tabled: Vec<bool>,
}

impl Building {
    /// Assembles a building; `model` must hold every level's classes (the prior is over
    /// the regions of all levels, Eq. 1 on the concatenated regions).
    pub fn new(
        levels: Vec<BuildingLevel>,
        portals: Vec<Portal>,
        model: &InteractionModel,
    ) -> Result<Building, BuildingError> {
        let every = vec![true; levels.len()];
        Building::assemble(levels, portals, model, every)
    }

    fn assemble(
        levels: Vec<BuildingLevel>,
        portals: Vec<Portal>,
        model: &InteractionModel,
        owned: Vec<bool>,
    ) -> Result<Building, BuildingError> {
        if levels.is_empty() {
            return Err(BuildingError::NoLevels);
        }
        let stops = stops_of(&levels, &portals, &owned)?;
        // Levels in the order of their elevations: a ride's length in levels.
        let mut order: Vec<usize> = (0..levels.len()).collect();
        order.sort_by(|&a, &b| levels[a].elevation.total_cmp(&levels[b].elevation));
        let rank: Vec<usize> = (0..levels.len()).map(|l| order.iter().position(|&o| o == l).unwrap_or(0)).collect();
        let cell_of = |s: &Stop| s.cell;
        let mut walks = vec![Vec::new(); stops.len()];
        let mut rides = vec![Vec::new(); stops.len()];
        for (i, a) in stops.iter().enumerate() {
            let index = levels[a.level].scenario.free_index();
            for (j, b) in stops.iter().enumerate() {
                if i == j {
                    continue;
                }
                if a.level == b.level {
                    if let Some(d) = a.field.as_ref().and_then(|f| f.distance(index, cell_of(b))) {
                        walks[i].push((j, d));
                    }
                } else if a.portal == b.portal {
                    let portal = &portals[a.portal];
                    let travelled = rank[a.level].abs_diff(rank[b.level]) as f64;
                    rides[i].push((j, portal.board_cost_m + portal.per_level_cost_m * travelled));
                }
            }
        }
        let to_region = stops
            .iter()
            .map(|s| {
                let scenario = &levels[s.level].scenario;
                if !owned[s.level] {
                    return Vec::new(); // another predictor's table (`add_tables`)
                }
                (0..scenario.regions.len())
                    .map(|r| {
                        scenario.field(RegionId(r as u32)).and_then(|f| f.distance(scenario.free_index(), cell_of(s)))
                    })
                    .collect()
            })
            .collect();
        let mut regions = Vec::new();
        let mut offsets = Vec::new();
        let mut all_regions = Vec::new();
        for (l, level) in levels.iter().enumerate() {
            offsets.push(regions.len());
            for r in &level.scenario.regions {
                let mut global = r.clone();
                global.id = RegionId(regions.len() as u32);
                all_regions.push(global);
                regions.push((l, r.id));
            }
        }
        let settings = levels[0].scenario.settings.prior;
        let priors = PriorTables::new(model, &all_regions, settings);
        Ok(Building {
            levels,
            portals,
            stops,
            walks,
            rides,
            to_region,
            regions,
            offsets,
            model: model.clone(),
            priors,
            all_regions,
            tabled: owned.clone(),
            owned,
        })
    }

    /// A plain map as a building of one unnamed level and no portals: every region,
    /// path and belief is the scenario's own (the same values, bit for bit).
    pub fn single(scenario: Arc<Scenario>) -> Building {
        Building::single_named(scenario, "")
    }

    /// [`Self::single`] of a level named `name` (one level of a building served alone).
    pub fn single_named(scenario: Arc<Scenario>, name: impl Into<String>) -> Building {
        let level = BuildingLevel { name: name.into(), elevation: 0.0, scenario };
        let priors = level.scenario.priors().clone();
        let model = level.scenario.model.clone();
        let all_regions = level.scenario.regions.clone();
        let regions = all_regions.iter().map(|r| (0, r.id)).collect();
        Building {
            levels: vec![level],
            portals: Vec::new(),
            stops: Vec::new(),
            walks: Vec::new(),
            rides: Vec::new(),
            to_region: Vec::new(),
            regions,
            offsets: vec![0],
            model,
            priors,
            all_regions,
            owned: vec![true],
            tabled: vec![true],
        }
    }

    pub fn levels(&self) -> &[BuildingLevel] {
        &self.levels
    }

    /// The index of the level named `name`.
    pub fn level_named(&self, name: &str) -> Option<usize> {
        self.levels.iter().position(|l| l.name == name)
    }

    /// The building-wide ids of a level's regions (a contiguous range).
    pub fn level_regions(&self, level: usize) -> Range<usize> {
        let start = self.offsets[level];
        start..start + self.levels[level].scenario.regions.len()
    }

    /// The building-wide region of the object `object_id` on `level`.
    pub fn region_of_object(&self, level: usize, object_id: &str) -> Option<RegionId> {
        let local = self.levels.get(level)?.scenario.region_of_object(object_id)?;
        Some(self.global_region(level, local))
    }

    /// The building-wide region of the nearest object of `class` on `level` within
    /// `within_m` of `p`.
    pub fn region_of_class_near(&self, level: usize, class: &str, p: Point2<f64>, within_m: f64) -> Option<RegionId> {
        let scenario = &self.levels.get(level)?.scenario;
        let object = scenario.nearest_object_of_class(class, p, within_m)?;
        Some(self.global_region(level, scenario.region_of_object(&object.id)?))
    }

    /// Every level's objects' classes, level by level (what a learned model must cover).
    pub fn object_classes(&self) -> impl Iterator<Item = &str> {
        self.levels.iter().flat_map(|l| l.scenario.objects.iter().map(|o| o.class.as_str()))
    }

    pub fn portals(&self) -> &[Portal] {
        &self.portals
    }

    /// The interaction model over every level's classes (the priors' source).
    pub fn model(&self) -> &InteractionModel {
        &self.model
    }

    /// Every region of every level, numbered across the building.
    pub fn regions(&self) -> &[ActivityRegion] {
        &self.all_regions
    }

    /// The level and level-local id of a building-wide region.
    pub fn region_level(&self, region: RegionId) -> (usize, RegionId) {
        self.regions[region.index()]
    }

    /// The building-wide id of a level's region.
    pub fn global_region(&self, level: usize, region: RegionId) -> RegionId {
        RegionId((self.offsets[level] + region.index()) as u32)
    }

    pub fn priors(&self) -> &PriorTables {
        &self.priors
    }

    /// The prior tables of another interaction model (a learned one) over every level's
    /// regions, by the first level's prior settings as [`Self::new`] uses.
    pub fn priors_for(&self, model: &InteractionModel) -> PriorTables {
        PriorTables::new(model, &self.all_regions, self.levels[0].scenario.settings.prior)
    }

    /// The distance field to `portal`'s stop on `level`, if it stops there.
    pub fn stop_field(&self, portal: usize, level: usize) -> Option<&DistanceField> {
        self.stops.iter().find(|s| s.portal == portal && s.level == level)?.field.as_ref()
    }

    /// The cost of riding `portal` from `from` to `to` (metres of walking), if it serves both.
    pub fn ride_cost_m(&self, portal: usize, from: usize, to: usize) -> Option<f64> {
        let i = self.stops.iter().position(|s| s.portal == portal && s.level == from)?;
        let j = self.stops.iter().position(|s| s.portal == portal && s.level == to)?;
        self.rides[i].iter().find(|(k, _)| *k == j).map(|(_, c)| *c)
    }

    /// The shortest time a ride of `portal` from `from` to `to` takes, seconds: its
    /// per-level cost (a lift's ride, a stair's walk, without a lift's wait) at
    /// [`WALKING_SPEED_MPS`]. `None` if it does not serve both.
    pub fn shortest_ride_s(&self, portal: usize, from: usize, to: usize) -> Option<f64> {
        let p = self.portals.get(portal)?;
        Some((self.ride_cost_m(portal, from, to)? - p.board_cost_m).max(0.0) / WALKING_SPEED_MPS)
    }

    /// Shortest distance from the person's cell on `level` to every stop, through at least
    /// one ride; and for each stop, the stop of `level` it was left from.
    fn stop_distances(&self, level: usize, start: Cell) -> Vec<(f64, usize)> {
        self.stop_distances_by(level, start, |_, cost| Some(cost))
    }

    /// [`Self::stop_distances`] with each ride's cost given by `ride(portal, cost)`
    /// (`None`: that portal is not taken): a robot rides lifts only, at its own speed.
    fn stop_distances_by(
        &self,
        level: usize,
        start: Cell,
        ride: impl Fn(usize, f64) -> Option<f64>,
    ) -> Vec<(f64, usize)> {
        let index = self.levels[level].scenario.free_index();
        let n = self.stops.len();
        let ride = &ride;
        let rides =
            |i: usize| self.rides[i].iter().filter_map(move |&(j, c)| Some((j, ride(self.stops[i].portal, c)?)));
        // dist[i]: best with ≥ 1 ride; `first`: the stop of the person's level walked to first.
        let mut dist = vec![(f64::INFINITY, usize::MAX); n];
        let mut done = vec![false; n];
        for (i, s) in self.stops.iter().enumerate().filter(|(_, s)| s.level == level) {
            if let Some(d) = s.field.as_ref().and_then(|f| f.distance(index, start)) {
                for (j, cost) in rides(i) {
                    if d + cost < dist[j].0 {
                        dist[j] = (d + cost, i);
                    }
                }
            }
        }
        // Dijkstra over at most portals × levels nodes: a linear scan beats a heap here.
        loop {
            let next =
                (0..n).filter(|&i| !done[i] && dist[i].0.is_finite()).min_by(|&a, &b| dist[a].0.total_cmp(&dist[b].0));
            let Some(i) = next else { break };
            done[i] = true;
            let (d, first) = dist[i];
            for (j, cost) in self.walks[i].iter().copied().chain(rides(i)) {
                if d + cost < dist[j].0 {
                    dist[j] = (d + cost, first);
                }
            }
        }
        dist
    }

    /// L and Δa for every region of the building (building-wide ids) from `pose` on `level`.
    /// On a level of another predictor ([`Self::partition`]) nothing is reachable.
    pub fn observe(&self, level: usize, pose: &Pose) -> Vec<Option<PathObservation>> {
        if !self.owned[level] {
            return vec![None; self.regions.len()];
        }
        let here = self.levels[level].scenario.observe(pose);
        if self.levels.len() == 1 {
            return here;
        }
        self.through_portals(
            level,
            pose,
            self.regions.len(),
            |g| {
                let (l, r) = self.regions[g];
                (l == level).then(|| here[r.index()]).flatten()
            },
            |g| self.regions[g].0,
            |stop, g| self.to_region[stop].get(self.regions[g].1.index()).copied().flatten(),
        )
    }

    /// L and Δa from `pose` on `level` towards any goals of the building, each a level and
    /// the distance field towards its cell on that level: [`Self::observe`]'s computation
    /// for goals other than the regions (single objects in the benchmark's object
    /// baseline). A goal on another level is reached through the portals, each stop's
    /// walk to the goal read from the goal's field (one lookup per stop).
    pub fn observe_goals(
        &self,
        level: usize,
        pose: &Pose,
        goals: &[(usize, &DistanceField)],
    ) -> Vec<Option<PathObservation>> {
        let scenario = &self.levels[level].scenario;
        let on_level: Vec<usize> = (0..goals.len()).filter(|&g| goals[g].0 == level).collect();
        let fields: Vec<Option<&DistanceField>> = on_level.iter().map(|&g| Some(goals[g].1)).collect();
        let mut here = vec![None; goals.len()];
        for (&g, o) in on_level.iter().zip(scenario.observe_fields(pose, &fields)) {
            here[g] = o;
        }
        if self.levels.len() == 1 {
            return here;
        }
        self.through_portals(
            level,
            pose,
            goals.len(),
            |g| here[g],
            |g| goals[g].0,
            |stop, g| {
                let (l, field) = goals[g];
                field.distance(self.levels[l].scenario.free_index(), self.stops[stop].cell)
            },
        )
    }

    /// The shorter of the direct walk (`direct(goal)`, on the person's level) and the best
    /// way through the stops of the goal's level (`goal_level(goal)`), whose walk from a
    /// stop to the goal is `from_stop(stop, goal)`; Δa along the path to the first stop
    /// walked to when the way through a portal is shorter.
    fn through_portals(
        &self,
        level: usize,
        pose: &Pose,
        goals: usize,
        direct: impl Fn(usize) -> Option<PathObservation>,
        goal_level: impl Fn(usize) -> usize,
        from_stop: impl Fn(usize, usize) -> Option<f64>,
    ) -> Vec<Option<PathObservation>> {
        let scenario = &self.levels[level].scenario;
        let Some(start) = scenario.start_cell(pose.position()) else { return vec![None; goals] };
        let dist = self.stop_distances(level, start);
        // Δa towards a goal on another level: along the path to the first stop walked
        // to, computed once per such stop (there are a handful), not per goal.
        let mut headings: Vec<Option<f64>> = vec![None; self.stops.len()];
        let mut heading_to = |first: usize| {
            *headings[first].get_or_insert_with(|| {
                let Some(field) = &self.stops[first].field else { return 0.0 };
                if field.distance(scenario.free_index(), start) == Some(0.0) {
                    return 0.0;
                }
                let ends = DistanceField::lookahead_cells(
                    &[(field, start)],
                    &scenario.grid,
                    scenario.free_index(),
                    scenario.settings.lookahead_m,
                );
                ends.first().copied().flatten().map_or(0.0, |c| pose.heading_error_to(scenario.grid.center(c)))
            })
        };
        (0..goals)
            .map(|g| {
                let l = goal_level(g);
                // The best way through the stops of the goal's level.
                let via = self
                    .stops
                    .iter()
                    .enumerate()
                    .filter(|(i, s)| s.level == l && dist[*i].0.is_finite())
                    .filter_map(|(i, _)| from_stop(i, g).map(|d| (dist[i].0 + d, dist[i].1)))
                    .min_by(|a, b| a.0.total_cmp(&b.0));
                match (direct(g), via) {
                    (Some(d), Some((v, _))) if d.length_m <= v => Some(d),
                    (Some(d), None) => Some(d),
                    (_, Some((length_m, first))) => {
                        Some(PathObservation { length_m, heading_error_rad: heading_to(first) })
                    }
                    (None, None) => None,
                }
            })
            .collect()
    }

    /// The belief over every region of the building for a person at `pose` on `level` whose
    /// last region (building-wide id) is `last`: Eq. (7)/(8) over all levels' regions.
    pub fn belief(&self, params: &LikelihoodParams, level: usize, pose: &Pose, last: Option<RegionId>) -> Belief {
        self.belief_from(params, &self.priors, pose, last, self.observe(level, pose))
    }

    /// [`Self::belief`] with other prior tables ([`Self::priors_for`]) and the likelihood
    /// parameters of the person's level, from observations already made ([`Self::observe`]
    /// at `pose`): for a one-level building, exactly [`Scenario::belief_with`].
    pub fn belief_observed(
        &self,
        priors: &PriorTables,
        level: usize,
        pose: &Pose,
        last: Option<RegionId>,
        observations: Vec<Option<PathObservation>>,
    ) -> Belief {
        self.belief_with_prior(level, pose, priors.prior(last), observations)
    }

    /// [`Self::belief_observed`] from a prior row as it is: a person's prior given the
    /// class of the object they used last ([`PriorTables::prior_given_class`]).
    pub fn belief_with_prior(
        &self,
        level: usize,
        pose: &Pose,
        prior: &[f64],
        observations: Vec<Option<PathObservation>>,
    ) -> Belief {
        let params = &self.levels[level].scenario.settings.likelihood;
        Belief::from_parts_centred(params, prior, &observations, &self.centre_headings(params, pose))
    }

    /// The angle from the person's heading to every region's centre (the centred heading
    /// term), when `params` use it; empty otherwise.
    pub fn centre_headings(&self, params: &LikelihoodParams, pose: &Pose) -> Vec<f64> {
        if params.centre_heading_exponent == 0.0 {
            Vec::new()
        } else {
            super::belief::centre_heading_errors(pose, &self.all_regions)
        }
    }

    fn belief_from(
        &self,
        params: &LikelihoodParams,
        priors: &PriorTables,
        pose: &Pose,
        last: Option<RegionId>,
        observations: Vec<Option<PathObservation>>,
    ) -> Belief {
        Belief::from_parts_centred(params, priors.prior(last), &observations, &self.centre_headings(params, pose))
    }
}

/// Every portal's stops, checked (costs, levels, a free cell near each), each with its
/// distance field on the levels `owned` holds.
fn stops_of(levels: &[BuildingLevel], portals: &[Portal], owned: &[bool]) -> Result<Vec<Stop>, BuildingError> {
    let mut stops = Vec::new();
    for (p, portal) in portals.iter().enumerate() {
        if !(portal.board_cost_m.is_finite()
            && portal.board_cost_m >= 0.0
            && portal.per_level_cost_m.is_finite()
            && portal.per_level_cost_m >= 0.0)
        {
            return Err(BuildingError::BadCost { portal: portal.name.clone() });
        }
        for stop in &portal.stops {
            let level = levels
                .get(stop.level)
                .ok_or(BuildingError::NoSuchLevel { portal: portal.name.clone(), level: stop.level })?;
            let s = &level.scenario;
            let cell = s.start_cell(stop.position).ok_or_else(|| BuildingError::StopBlocked {
                portal: portal.name.clone(),
                level: level.name.clone(),
                x: stop.position.x,
                y: stop.position.y,
            })?;
            let field = owned[stop.level].then(|| DistanceField::compute(&s.grid, s.free_index(), cell));
            stops.push(Stop { portal: p, level: stop.level, cell, field });
        }
    }
    Ok(stops)
}

#[cfg(test)]
mod tests;
