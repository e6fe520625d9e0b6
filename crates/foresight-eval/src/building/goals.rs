//! The goals of the benchmark across levels: every object of the building as a goal (the
//! object baseline's, and where walks end), the building path lengths between goals (the
//! distance metric), and the plane the trajectory baseline's chains run on.

use foresight_core::belief::PathObservation;
use foresight_core::building::Building;
use foresight_core::field::DistanceField;
use foresight_core::geometry::Pose;
use foresight_core::grid::Cell;
use foresight_core::regions::RegionId;
use nalgebra::{Point2, Vector2};
use std::collections::HashMap;

/// One object of the building.
#[derive(Debug, Clone)]
pub(crate) struct BuildingObject {
    pub level: usize,
    pub class: String,
    /// Its region, building-wide.
    pub region: RegionId,
    /// The free cell nearest its centre (§8's goal-cell rule), `None` when none lies
    /// within the goal search radius.
    pub cell: Option<Cell>,
    /// Index into [`BuildingObjects::fields`] (objects sharing a cell share a field).
    field: Option<usize>,
}

/// Every object of the building with a distance field towards its cell, as the one-level
/// benchmark's [`crate::Floor`] has for one floor.
pub(crate) struct BuildingObjects {
    pub objects: Vec<BuildingObject>,
    /// Per field: its level and the field.
    fields: Vec<(usize, DistanceField)>,
}

impl BuildingObjects {
    pub fn new(b: &Building) -> Self {
        let mut objects = Vec::new();
        let mut fields = Vec::new();
        let mut by_cell: HashMap<(usize, Cell), usize> = HashMap::new();
        for (l, level) in b.levels().iter().enumerate() {
            let s = &level.scenario;
            let radius = s.settings.goal_search_radius_m;
            for (o, object) in s.objects.iter().enumerate() {
                let cell = s.grid.nearest_free(object.center(), radius);
                let field = cell.map(|c| {
                    *by_cell.entry((l, c)).or_insert_with(|| {
                        fields.push((l, DistanceField::compute(&s.grid, s.free_index(), c)));
                        fields.len() - 1
                    })
                });
                let region = b.global_region(l, s.region_of_object_index(o));
                objects.push(BuildingObject { level: l, class: object.class.clone(), region, cell, field });
            }
        }
        Self { objects, fields }
    }

    /// The field towards object `o`'s cell, with its level.
    pub fn field(&self, o: usize) -> Option<(usize, &DistanceField)> {
        self.objects[o].field.map(|f| (self.fields[f].0, &self.fields[f].1))
    }

    /// L and Δa from `pose` on `level` to every object (by global index), through the
    /// portals when the object is on another level ([`Building::observe_goals`]).
    pub fn observe(&self, b: &Building, level: usize, pose: &Pose) -> Vec<Option<PathObservation>> {
        let goals: Vec<(usize, &DistanceField)> = self.fields.iter().map(|(l, f)| (*l, f)).collect();
        let per_field = b.observe_goals(level, pose, &goals);
        self.objects.iter().map(|o| o.field.and_then(|f| per_field[f])).collect()
    }

    /// `[predicted][true]` building path length between every two objects' cells, metres
    /// (∞: unreachable).
    pub fn distances(&self, b: &Building) -> Vec<Vec<f64>> {
        goal_distances(self.objects.len(), |o| {
            let o = &self.objects[o];
            let lengths = self.observe(b, o.level, &at(b, o.level, o.cell?));
            Some(lengths.iter().map(|l| l.map_or(f64::INFINITY, |l| l.length_m)).collect())
        })
    }
}

/// `[predicted][true]` building path length between every two regions' goal cells.
pub(crate) fn region_distances(b: &Building) -> Vec<Vec<f64>> {
    goal_distances(b.regions().len(), |r| {
        let (level, local) = b.region_level(RegionId(r as u32));
        let cell = b.levels()[level].scenario.goal_cell(local)?;
        let lengths = b.observe(level, &at(b, level, cell));
        Some(lengths.iter().map(|l| l.map_or(f64::INFINITY, |l| l.length_m)).collect())
    })
}

/// Rows `from(goal)` (lengths from that goal to every goal), a row of ∞ where it is `None`.
fn goal_distances(n: usize, from: impl Fn(usize) -> Option<Vec<f64>>) -> Vec<Vec<f64>> {
    (0..n).map(|g| from(g).unwrap_or_else(|| vec![f64::INFINITY; n])).collect()
}

/// A pose at `cell`'s centre on `level`.
pub(crate) fn at(b: &Building, level: usize, cell: Cell) -> Pose {
    let p = b.levels()[level].scenario.grid.center(cell);
    Pose::new(p.x, p.y, 0.0)
}

/// The levels laid side by side in one plane, for the trajectory baseline: a position on
/// level `l` moves by `l` times the widest level's width plus a margin along x, so the
/// coarse cells of two levels never meet and a ride is one long jump (clamped, as every
/// move is, to the chains' reach; the same jump in training and test walks). One level is
/// its own plane, as the one-level baseline has it.
pub(crate) struct SideBySide {
    pub lo: Point2<f64>,
    pub hi: Point2<f64>,
    step_m: f64,
}

impl SideBySide {
    /// The margin between two levels, metres.
    const MARGIN_M: f64 = 10.0;

    pub fn new(b: &Building) -> Self {
        let bounds: Vec<(Point2<f64>, Point2<f64>)> = b.levels().iter().map(|l| l.scenario.grid.bounds()).collect();
        let lo = bounds.iter().fold(Point2::new(f64::INFINITY, f64::INFINITY), |a, (l, _)| a.inf(l));
        let hi = bounds.iter().fold(Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY), |a, (_, h)| a.sup(h));
        let step_m = hi.x - lo.x + Self::MARGIN_M;
        let others = b.levels().len().saturating_sub(1) as f64;
        Self { lo, hi: Point2::new(hi.x + step_m * others, hi.y), step_m }
    }

    /// Where a position on `level` lies in the plane.
    pub fn place(&self, level: usize, p: Point2<f64>) -> Point2<f64> {
        p + Vector2::new(self.step_m * level as f64, 0.0)
    }
}
