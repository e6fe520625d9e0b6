//! One benchmark environment: the scenario plus what the evaluation needs on top of it,
//! computed once — a distance field per object (the object-based baseline's goals and the
//! trajectories' destinations) and the A* distances between goal centres (the distance
//! metric).

use foresight_core::belief::PathObservation;
use foresight_core::field::DistanceField;
use foresight_core::geometry::Pose;
use foresight_core::grid::Cell;
use foresight_core::regions::RegionId;
use foresight_core::scenario::Scenario;
use std::collections::HashMap;

/// What kind of goal a method predicts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GoalKind {
    /// Activity regions (the paper's method, the trajectory baseline).
    Regions,
    /// Single objects (the object-based baseline, reference 7).
    Objects,
}

/// A scenario prepared for evaluation.
pub struct Floor {
    pub name: String,
    pub scenario: Scenario,
    /// Per object: the free cell nearest its centre (§8 goal-cell rule), `None` if none
    /// lies within the goal search radius.
    object_cells: Vec<Option<Cell>>,
    /// Per object: index into `fields` (objects sharing a goal cell share a field).
    object_field: Vec<Option<usize>>,
    fields: Vec<DistanceField>,
    /// `[predicted][true]` A* distance between region goal cells, metres (∞: unreachable).
    region_dist: Vec<Vec<f64>>,
    /// `[predicted][true]` A* distance between object goal cells, metres.
    object_dist: Vec<Vec<f64>>,
    free_cells: Vec<Cell>,
}

impl Floor {
    /// Builds the per-object fields and the distance tables.
    pub fn new(name: impl Into<String>, scenario: Scenario) -> Self {
        let radius = scenario.settings.goal_search_radius_m;
        let object_cells: Vec<Option<Cell>> =
            scenario.objects.iter().map(|o| scenario.grid.nearest_free(o.center(), radius)).collect();
        let mut by_cell: HashMap<Cell, usize> = HashMap::new();
        let mut fields = Vec::new();
        let object_field = object_cells
            .iter()
            .map(|c| {
                c.map(|c| {
                    *by_cell.entry(c).or_insert_with(|| {
                        fields.push(DistanceField::compute(&scenario.grid, scenario.free_index(), c));
                        fields.len() - 1
                    })
                })
            })
            .collect::<Vec<_>>();
        let index = scenario.free_index();
        let region_cells: Vec<Option<Cell>> = scenario.regions.iter().map(|r| scenario.goal_cell(r.id)).collect();
        let region_dist = table(&region_cells, |truth, cell| {
            scenario.field(RegionId(truth as u32)).and_then(|f| f.distance(index, cell))
        });
        let object_dist =
            table(&object_cells, |truth, cell| object_field[truth].and_then(|f| fields[f].distance(index, cell)));
        let free_cells = scenario.grid.free_cells().collect();
        Self { name: name.into(), scenario, object_cells, object_field, fields, region_dist, object_dist, free_cells }
    }

    pub(crate) fn goal_count(&self, kind: GoalKind) -> usize {
        match kind {
            GoalKind::Regions => self.scenario.regions.len(),
            GoalKind::Objects => self.scenario.objects.len(),
        }
    }

    /// The true goal of a trajectory ending at `goal_object`, in the method's terms.
    pub fn truth(&self, kind: GoalKind, goal_object: usize) -> usize {
        match kind {
            GoalKind::Regions => self.scenario.region_of_object_index(goal_object).index(),
            GoalKind::Objects => goal_object,
        }
    }

    /// A* distance from the predicted goal's centre to the true goal's centre (their goal
    /// cells), metres; ∞ when one cannot reach the other.
    pub(crate) fn goal_distance(&self, kind: GoalKind, predicted: usize, truth: usize) -> f64 {
        match kind {
            GoalKind::Regions => self.region_dist[predicted][truth],
            GoalKind::Objects => self.object_dist[predicted][truth],
        }
    }

    pub fn object_cell(&self, object: usize) -> Option<Cell> {
        self.object_cells[object]
    }

    /// The distance field towards one object's goal cell.
    pub fn object_field(&self, object: usize) -> Option<&DistanceField> {
        self.object_field[object].map(|f| &self.fields[f])
    }

    /// L and Δa towards every object (indexed like the objects), computed exactly as
    /// [`Scenario::observe`] does for the regions, so that objects and regions differ only
    /// in their goals (§4, §8). Objects that share a goal cell share one walk.
    pub(crate) fn observe_objects(&self, pose: &Pose) -> Vec<Option<PathObservation>> {
        let fields: Vec<Option<&DistanceField>> = self.fields.iter().map(Some).collect();
        let per_field = self.scenario.observe_fields(pose, &fields);
        self.object_field.iter().map(|f| f.and_then(|i| per_field[i])).collect()
    }

    /// Every free cell of the inflated map (where false observations and robots start).
    pub fn free_cells(&self) -> &[Cell] {
        &self.free_cells
    }
}

/// `out[p][t]` = `dist(t, cell of p)`, ∞ where either is missing.
fn table(cells: &[Option<Cell>], dist: impl Fn(usize, Cell) -> Option<f64>) -> Vec<Vec<f64>> {
    cells
        .iter()
        .map(|pc| (0..cells.len()).map(|t| pc.and_then(|c| dist(t, c)).unwrap_or(f64::INFINITY)).collect())
        .collect()
}
