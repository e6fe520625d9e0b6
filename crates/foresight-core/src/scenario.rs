//! A scenario: map, objects, regions, model and distance fields, validated and built once.
//! After [`Scenario::build`] no query can fail; every query is lookups, but for the first
//! that needs a field when the fields are built on first use ([`FieldBuild`]).

use super::belief::{Belief, LikelihoodParams, PathObservation};
use super::components::Components;
use super::field::{DistanceField, FreeIndex};
use super::geometry::{angle_difference, Pose};
use super::grid::{Cell, OccupancyGrid};
pub use super::heading::HeadingTerm;
use super::heading::{ring_direction, sight_ring};
#[cfg(doc)]
use super::model::regional_prior_unobserved;
use super::model::{
    normalized, regional_prior_given_class, regional_prior_given_last, InteractionModel, PriorSettings,
};
use super::objects::{validate_objects, ObjectError, SemanticObject};
use super::placement::{place_robots_with, DistanceTable, PersonGoals, PlacementSettings, RobotTarget};
use super::regions::{identify_regions, ActivityRegion, RegionId, RegionSettings};
use nalgebra::Point2;
use std::borrow::Cow;
use std::collections::HashMap;
use std::sync::{Arc, OnceLock};

/// How distances for placement are measured (Eq. 9).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PlacementMetric {
    #[default]
    Euclidean,
    /// Through free space, using the regions' distance fields.
    Geodesic,
}

/// When a scenario builds its regions' distance fields.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FieldBuild {
    /// All of them in [`Scenario::build`], on all cores: every query after it is a lookup.
    #[default]
    Upfront,
    /// Each when a query first needs it (a belief needs all of them, and builds the ones
    /// missing on all cores): start-up does none of the work, and a query that needs no
    /// field (regions, priors, a Euclidean placement) never pays for them.
    OnFirstUse,
}

/// Every tunable of the method, with the paper's values as defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    pub regions: RegionSettings,
    pub prior: PriorSettings,
    pub placement: PlacementSettings,
    pub placement_metric: PlacementMetric,
    /// θ_opt looks this far along the path (1.0 m; one cell reproduces the paper literally).
    pub lookahead_m: f64,
    /// Where θ_opt points: along the walked path (the paper) or by the sight ring.
    pub heading: HeadingTerm,
    /// A person inside an inflated cell is moved to the nearest free cell within this.
    pub start_search_radius_m: f64,
    /// A region's goal cell is the free cell nearest its centre within this.
    pub goal_search_radius_m: f64,
    /// Eq. (6)'s exponents and the prior's weight (the paper's 1, 1, 1, or a site's fit).
    pub likelihood: LikelihoodParams,
    /// When the distance fields are built.
    pub fields: FieldBuild,
    /// How many threads build distance fields: the host program owns its threads
    /// (`None`: one per available core).
    pub build_threads: Option<std::num::NonZeroUsize>,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            regions: RegionSettings::default(),
            prior: PriorSettings::default(),
            placement: PlacementSettings::default(),
            placement_metric: PlacementMetric::Euclidean,
            lookahead_m: 1.0,
            heading: HeadingTerm::PathLookahead,
            start_search_radius_m: 1.0,
            goal_search_radius_m: 5.0,
            likelihood: LikelihoodParams::default(),
            fields: FieldBuild::Upfront,
            build_threads: None,
        }
    }
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ScenarioError {
    #[error(transparent)]
    Object(#[from] ObjectError),
    #[error("the map has no objects: there is nothing to predict")]
    NoObjects,
}

/// The regional priors of one interaction model on one scenario's regions: Eq. (1) for
/// every last region and Eq. (4). Cheap to rebuild when the model changes (|R|² sums over
/// the regions' classes), independent of the distance fields.
#[derive(Debug, Clone, PartialEq)]
pub struct PriorTables {
    unobserved: Vec<f64>,
    given_last: Vec<Vec<f64>>,
    /// With [`Self::with_class_rows`]: Eq. (1) given the last object's class.
    given_class: Option<Arc<ClassRows>>,
}

/// Per class of a model, the regional prior given that class as the last object's
/// ([`regional_prior_given_class`]) before the last region is excluded: Σ_{x∈T_b} I(x | c)
/// over every region, normalised.
#[derive(Debug, Clone, PartialEq)]
struct ClassRows {
    rows: HashMap<String, Vec<f64>>,
    exclude_last_region: bool,
}

impl PriorTables {
    /// Eq. (1) per last region, and Eq. (4) as the normalised sum of those rows (what
    /// [`regional_prior_unobserved`] computes, without computing the rows twice).
    pub fn new(model: &InteractionModel, regions: &[ActivityRegion], settings: PriorSettings) -> Self {
        Self::from_rows(regions.iter().map(|r| regional_prior_given_last(model, regions, r.id, settings)).collect())
    }

    /// The tables of given rows (one per last region, each normalised over the goals),
    /// with Eq. (4) as their normalised sum.
    pub fn from_rows(given_last: Vec<Vec<f64>>) -> Self {
        let mut sum = vec![0.0; given_last.len()];
        for row in &given_last {
            for (s, p) in sum.iter_mut().zip(row) {
                *s += p;
            }
        }
        Self { unobserved: normalized(sum), given_last, given_class: None }
    }

    /// These tables (of `model` on `regions`) with the rows given the class of the object
    /// used last, for [`Self::prior_given_class`]: beyond the paper, where a region mixes
    /// classes ([`regional_prior_given_class`]).
    pub fn with_class_rows(
        mut self,
        model: &InteractionModel,
        regions: &[ActivityRegion],
        settings: PriorSettings,
    ) -> Self {
        let all = PriorSettings { exclude_last_region: false };
        let rows = model
            .vocabulary()
            .iter()
            .map(|c| (c.clone(), regional_prior_given_class(model, regions, c, RegionId(0), all)))
            .collect();
        self.given_class = Some(Arc::new(ClassRows { rows, exclude_last_region: settings.exclude_last_region }));
        self
    }

    /// `self` with `other`'s class rows (tables derived from `other`'s given-region rows).
    pub(crate) fn with_class_rows_of(mut self, other: &PriorTables) -> Self {
        self.given_class.clone_from(&other.given_class);
        self
    }

    /// Whether the tables hold the rows given the last object's class.
    pub fn has_class_rows(&self) -> bool {
        self.given_class.is_some()
    }

    /// The prior of a person whose last interaction was with an object of `class` in
    /// `last`: with class rows ([`Self::with_class_rows`]) and a class of the model, Eq. (1)
    /// given that class ([`regional_prior_given_class`]); otherwise, or when that gives no
    /// region any mass, [`Self::prior`].
    pub fn prior_given_class(&self, last: Option<RegionId>, class: Option<&str>) -> Cow<'_, [f64]> {
        let (Some(rows), Some(last), Some(class)) = (&self.given_class, last, class) else {
            return Cow::Borrowed(self.prior(last));
        };
        let Some(row) = rows.rows.get(class) else { return Cow::Borrowed(self.prior(Some(last))) };
        let mut row = row.clone();
        if rows.exclude_last_region {
            if let Some(p) = row.get_mut(last.index()) {
                *p = 0.0;
            }
        }
        let row = normalized(row);
        if row.iter().all(|&p| p == 0.0) {
            return Cow::Borrowed(self.prior(Some(last)));
        }
        Cow::Owned(row)
    }

    /// How many regions the tables are over.
    pub fn regions(&self) -> usize {
        self.given_last.len()
    }

    /// Eq. (1) given the last region, Eq. (4) without one.
    pub fn prior(&self, last: Option<RegionId>) -> &[f64] {
        match last {
            Some(r) => &self.given_last[r.index()],
            None => &self.unobserved,
        }
    }
}

/// The static world the predictor reasons about.
#[derive(Debug)]
pub struct Scenario {
    pub grid: OccupancyGrid,
    pub objects: Vec<SemanticObject>,
    pub regions: Vec<ActivityRegion>,
    pub model: InteractionModel,
    pub settings: Settings,
    index: FreeIndex,
    /// Per region: the free cell nearest X_R, the goal of its field (`None`: none near).
    goals: Vec<Option<Cell>>,
    /// Per region: its goal cell's distance field once built (`None` without a goal).
    fields: Vec<OnceLock<Option<DistanceField>>>,
    /// Region of each object.
    object_region: Vec<RegionId>,
    /// Object index by id.
    object_index: std::collections::HashMap<String, usize>,
    /// Eq. (4) prior, and Eq. (1) prior per last region, computed once.
    priors: PriorTables,
    candidates: Vec<Point2<f64>>,
    /// Distances from every candidate to every region, by the placement metric: computed
    /// at the first placement (a scenario that never places never pays for it).
    placement_table: OnceLock<DistanceTable>,
    /// Path lengths between the regions' goal cells (the latency objective's), at first use.
    region_distances: OnceLock<Vec<f64>>,
    /// The free space's connected components (where goals and candidates may lie).
    components: Components,
}

impl Scenario {
    /// Validates the objects, identifies regions and builds one distance field per region
    /// (in parallel; none with [`FieldBuild::OnFirstUse`]). `model` must already hold the
    /// scenario's classes in its vocabulary.
    pub fn build(
        grid: OccupancyGrid,
        objects: Vec<SemanticObject>,
        model: InteractionModel,
        settings: Settings,
    ) -> Result<Self, ScenarioError> {
        validate_objects(&objects, |p| grid.contains(p))?;
        if objects.is_empty() {
            return Err(ScenarioError::NoObjects);
        }
        let index = FreeIndex::new(&grid);
        let geodesic = |a: Point2<f64>, b: Point2<f64>| {
            let ca = grid.nearest_free(a, settings.goal_search_radius_m)?;
            let cb = grid.nearest_free(b, settings.goal_search_radius_m)?;
            super::astar::astar(&grid, ca, cb).map(|(d, _)| d)
        };
        let regions = identify_regions(&objects, &settings.regions, geodesic);
        // Goals and candidates in the free space people walk in, where it is within reach
        // (the region's nearest free cell may be a pocket enclosed by furniture).
        let components = Components::new(&grid);
        let access = objects.iter().filter_map(|o| grid.nearest_free(o.center(), settings.goal_search_radius_m));
        let walkable = components.walkable(access);
        let in_walkable = |c: Cell| walkable.is_none() || components.of(c) == walkable;
        let goals: Vec<Option<Cell>> = regions
            .iter()
            .map(|r| {
                grid.nearest_free_where(r.center, settings.goal_search_radius_m, in_walkable)
                    .or_else(|| grid.nearest_free(r.center, settings.goal_search_radius_m))
            })
            .collect();
        let fields: Vec<OnceLock<Option<DistanceField>>> = goals.iter().map(|_| OnceLock::new()).collect();
        if settings.fields == FieldBuild::Upfront {
            build_fields(&grid, &index, &goals, &fields, &(0..goals.len()).collect::<Vec<_>>(), settings.build_threads);
        }
        let mut object_region = vec![RegionId(0); objects.len()];
        for r in &regions {
            for &o in &r.objects {
                object_region[o] = r.id;
            }
        }
        let object_index = objects.iter().enumerate().map(|(i, o)| (o.id.clone(), i)).collect();
        let priors = PriorTables::new(&model, &regions, settings.prior);
        let candidates = placement_candidates(&grid, settings.placement.grid_step_m, in_walkable);
        Ok(Self {
            grid,
            objects,
            regions,
            model,
            settings,
            index,
            goals,
            fields,
            object_region,
            object_index,
            priors,
            candidates,
            placement_table: OnceLock::new(),
            region_distances: OnceLock::new(),
            components,
        })
    }

    /// Region `i`'s distance field, built now if it was not yet.
    fn field_at(&self, i: usize) -> Option<&DistanceField> {
        self.fields[i].get_or_init(|| goal_field(&self.grid, &self.index, self.goals[i])).as_ref()
    }

    /// Every region's distance field, the missing ones built first, on all cores.
    fn all_fields(&self) -> Vec<Option<&DistanceField>> {
        let missing: Vec<usize> = (0..self.fields.len()).filter(|&i| self.fields[i].get().is_none()).collect();
        if !missing.is_empty() {
            build_fields(&self.grid, &self.index, &self.goals, &self.fields, &missing, self.settings.build_threads);
        }
        (0..self.fields.len()).map(|i| self.field_at(i)).collect()
    }

    /// The goal cell of a region's distance field: the free cell nearest its centre
    /// (`None` when none is near, and the region then has no field). Needs no field.
    pub fn goal_cell(&self, region: RegionId) -> Option<Cell> {
        self.goals[region.index()]
    }

    /// Path length from region `h`'s goal cell to region `g`'s at `h * regions + g`
    /// (∞ where either has no goal or no path), computed once: `crate::travel`.
    pub fn region_distances(&self) -> &[f64] {
        self.region_distances.get_or_init(|| crate::travel::region_distances(self))
    }

    /// The connected components of the free space, found once at build.
    pub fn components(&self) -> &Components {
        &self.components
    }

    /// How many regions' distance fields are built (all of them after [`Scenario::build`]
    /// with [`FieldBuild::Upfront`]).
    pub fn fields_built(&self) -> usize {
        self.fields.iter().filter(|f| f.get().is_some()).count()
    }

    pub fn region(&self, id: RegionId) -> &ActivityRegion {
        &self.regions[id.index()]
    }

    pub fn object(&self, id: &str) -> Option<(usize, &SemanticObject)> {
        self.object_index.get(id).map(|&i| (i, &self.objects[i]))
    }

    pub fn region_of_object(&self, object_id: &str) -> Option<RegionId> {
        self.object(object_id).map(|(i, _)| self.object_region[i])
    }

    pub fn region_of_object_index(&self, object: usize) -> RegionId {
        self.object_region[object]
    }

    /// The nearest object of `class` whose centre is within `within_m` of `p`.
    pub fn nearest_object_of_class(&self, class: &str, p: Point2<f64>, within_m: f64) -> Option<&SemanticObject> {
        self.objects
            .iter()
            .filter(|o| o.class == class)
            .map(|o| (nalgebra::distance(&o.center(), &p), o))
            .filter(|(d, _)| *d <= within_m)
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, o)| o)
    }

    /// The prior over regions: Eq. (1) given the last region, Eq. (4) without one.
    pub fn prior(&self, last: Option<RegionId>) -> &[f64] {
        self.priors.prior(last)
    }

    /// The prior tables of the scenario's own model.
    pub fn priors(&self) -> &PriorTables {
        &self.priors
    }

    /// The prior tables another interaction model gives on this scenario's regions (a
    /// learned one): products of the model's rows, no distance field is touched.
    pub fn priors_for(&self, model: &InteractionModel) -> PriorTables {
        PriorTables::new(model, &self.regions, self.settings.prior)
    }

    /// Replaces the interaction model and its prior tables; regions and fields stay.
    pub fn set_model(&mut self, model: InteractionModel) {
        self.priors = self.priors_for(&model);
        self.model = model;
    }

    /// The cell a person at `p` is planned from: the cell containing `p`, or the nearest
    /// free cell within the start search radius (§8).
    pub fn start_cell(&self, p: Point2<f64>) -> Option<Cell> {
        self.grid.nearest_free(p, self.settings.start_search_radius_m)
    }

    /// L and Δa for one region: lookups in its distance field (§4, §8).
    pub fn observe_region(&self, pose: &Pose, start: Option<Cell>, region: RegionId) -> Option<PathObservation> {
        let field = self.field_at(region.index())?;
        self.observe_from(pose, start?, &[Some(field)])[0]
    }

    /// L and Δa for every region, as [`Self::observe_region`] gives them.
    pub fn observe(&self, pose: &Pose) -> Vec<Option<PathObservation>> {
        self.observe_fields(pose, &self.all_fields())
    }

    /// L and Δa towards the goal of each of `fields` (`None`: no goal) from the cell of
    /// `pose`: the same computation for any set of goals (the regions here, single objects
    /// in the benchmark's object baseline).
    pub fn observe_fields(&self, pose: &Pose, fields: &[Option<&DistanceField>]) -> Vec<Option<PathObservation>> {
        match self.start_cell(pose.position()) {
            Some(start) => self.observe_from(pose, start, fields),
            None => vec![None; fields.len()],
        }
    }

    /// [`Self::observe_fields`] from a known start cell, in two passes: every L first,
    /// then the look-ahead walks, in lockstep ([`DistanceField::lookahead_cells`]). On a
    /// large site each field's first read is a cache miss (hundreds of fields of megabytes
    /// each); a loop of prefetches, then one of independent loads, keeps many of them in
    /// flight at once, where reading L at the start of each walk would wait for them one
    /// after another. Δa is 0 at the goal (L = 0).
    fn observe_from(
        &self,
        pose: &Pose,
        start: Cell,
        fields: &[Option<&DistanceField>],
    ) -> Vec<Option<PathObservation>> {
        let free = self.index.get(start);
        if let Some(i) = free {
            fields.iter().flatten().for_each(|f| f.prefetch_at(&self.index, i));
        }
        let lengths: Vec<Option<f64>> =
            fields.iter().map(|f| f.as_ref()?.distance_of_free(&self.index, free?)).collect();
        if self.settings.heading == HeadingTerm::SightRing {
            return self.observe_by_ring(pose, start, fields, &lengths);
        }
        // The walks that are needed (reachable, not at the goal), all in one lockstep batch.
        let walks: Vec<(&DistanceField, Cell)> = fields
            .iter()
            .zip(&lengths)
            .filter_map(|(f, l)| l.is_some_and(|l| l > 0.0).then_some(((*f)?, start)))
            .collect();
        let mut ends =
            DistanceField::lookahead_cells(&walks, &self.grid, &self.index, self.settings.lookahead_m).into_iter();
        lengths
            .iter()
            .map(|&length| {
                let length_m = length?;
                let heading_error_rad =
                    if length_m == 0.0 { 0.0 } else { pose.heading_error_to(self.grid.center(ends.next().flatten()?)) };
                Some(PathObservation { length_m, heading_error_rad })
            })
            .collect()
    }

    /// [`Self::observe_from`] with θ_opt by the sight ring ([`HeadingTerm::SightRing`]):
    /// towards the goal cell itself when it is nearer than the look-ahead.
    fn observe_by_ring(
        &self,
        pose: &Pose,
        start: Cell,
        fields: &[Option<&DistanceField>],
        lengths: &[Option<f64>],
    ) -> Vec<Option<PathObservation>> {
        let ring = sight_ring(&self.grid, start, self.settings.lookahead_m);
        fields
            .iter()
            .zip(lengths)
            .map(|(field, &length)| {
                let length_m = length?;
                let field = (*field)?;
                let heading_error_rad = if length_m == 0.0 {
                    0.0
                } else if length_m <= self.settings.lookahead_m {
                    pose.heading_error_to(self.grid.center(field.goal()))
                } else {
                    angle_difference(pose.theta, ring_direction(field, &self.index, &ring)?)
                };
                Some(PathObservation { length_m, heading_error_rad })
            })
            .collect()
    }

    /// The belief over the next navigation goal: Eq. (7) with the last region, Eq. (8) without.
    pub fn belief(&self, pose: &Pose, last_region: Option<RegionId>) -> Belief {
        self.belief_with(&self.priors, pose, last_region)
    }

    /// [`Self::belief`] with other prior tables (a learned model's, [`Self::priors_for`]).
    pub fn belief_with(&self, priors: &PriorTables, pose: &Pose, last_region: Option<RegionId>) -> Belief {
        self.belief_with_params(&self.settings.likelihood, priors, pose, last_region)
    }

    /// [`Self::belief_with`] with other likelihood parameters than the scenario's.
    pub fn belief_with_params(
        &self,
        params: &LikelihoodParams,
        priors: &PriorTables,
        pose: &Pose,
        last_region: Option<RegionId>,
    ) -> Belief {
        let centre = if params.centre_heading_exponent == 0.0 {
            Vec::new()
        } else {
            super::belief::centre_heading_errors(pose, &self.regions)
        };
        Belief::from_parts_centred(params, priors.prior(last_region), &self.observe(pose), &centre)
    }

    /// The distance field of a region, if its goal cell exists (built now if it was not).
    pub fn field(&self, region: RegionId) -> Option<&DistanceField> {
        self.field_at(region.index())
    }

    /// The largest error of any field's lengths against the exact path cost, metres
    /// (see [`DistanceField::tolerance_m`]).
    pub fn field_tolerance_m(&self) -> f64 {
        self.all_fields().into_iter().flatten().map(DistanceField::tolerance_m).fold(0.0, f64::max)
    }

    pub fn free_index(&self) -> &FreeIndex {
        &self.index
    }

    /// Candidate robot positions: free cells of the placement grid (§5).
    pub fn placement_candidates(&self) -> &[Point2<f64>] {
        &self.candidates
    }

    /// Distance from a point to a region's centre, by the configured placement metric.
    pub(crate) fn placement_distance(&self, x: Point2<f64>, region: usize) -> f64 {
        let r = &self.regions[region];
        match self.settings.placement_metric {
            PlacementMetric::Euclidean => nalgebra::distance(&x, &r.center),
            PlacementMetric::Geodesic => self
                .grid
                .cell_at(x)
                .and_then(|c| self.field_at(region)?.distance(&self.index, c))
                .unwrap_or(f64::INFINITY),
        }
    }

    /// Coordinated placement of `robots` for the people whose beliefs are given (§5).
    pub fn place(&self, people: &[(Point2<f64>, &Belief)], robots: &[Point2<f64>]) -> Vec<Option<RobotTarget>> {
        let probabilities: Vec<Vec<f64>> = people.iter().map(|(_, b)| b.probabilities()).collect();
        let people: Vec<(Point2<f64>, &[f64])> =
            people.iter().zip(&probabilities).map(|((p, _), q)| (*p, q.as_slice())).collect();
        self.place_probabilities(&people, robots)
    }

    /// [`Scenario::place`] for beliefs given as probabilities indexed by region id.
    pub fn place_probabilities(
        &self,
        people: &[(Point2<f64>, &[f64])],
        robots: &[Point2<f64>],
    ) -> Vec<Option<RobotTarget>> {
        let goals: Vec<PersonGoals> = people
            .iter()
            .map(|(p, probabilities)| PersonGoals {
                position: *p,
                goals: probabilities.iter().enumerate().filter(|(_, &q)| q > 0.0).map(|(i, &q)| (i, q)).collect(),
            })
            .collect();
        let table = self.placement_table.get_or_init(|| {
            DistanceTable::new(&self.candidates, self.regions.len(), |x, g| self.placement_distance(x, g))
        });
        place_robots_with(&self.candidates, table, &goals, robots, &self.settings.placement)
    }
}

/// A region's distance field, if it has a goal cell.
fn goal_field(grid: &OccupancyGrid, index: &FreeIndex, goal: Option<Cell>) -> Option<DistanceField> {
    goal.map(|g| DistanceField::compute(grid, index, g))
}

/// The distance fields of the regions numbered in `which` (into `out`, by region), built
/// on `threads` threads (default: all cores): the fields are independent. Threads take the next unbuilt field from a
/// shared counter rather than a fixed share, so a thread slowed down by other load on a
/// shared machine does not hold up the rest. A field another caller is building already
/// is waited for, not built twice.
fn build_fields(
    grid: &OccupancyGrid,
    index: &FreeIndex,
    goals: &[Option<Cell>],
    out: &[OnceLock<Option<DistanceField>>],
    which: &[usize],
    threads: Option<std::num::NonZeroUsize>,
) {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let threads =
        threads.or_else(|| std::thread::available_parallelism().ok()).map_or(1, |n| n.get()).min(which.len().max(1));
    let next = AtomicUsize::new(0);
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| {
                while let Some(&i) = which.get(next.fetch_add(1, Ordering::Relaxed)) {
                    out[i].get_or_init(|| goal_field(grid, index, goals[i]));
                }
            });
        }
    });
}

/// Centres of the cells of a `step`-metre grid laid over the map whose fine cell is free.
/// Points `step` apart on free cells that `keep` accepts (the walkable free space: a robot
/// sent to a pocket or outside the building could never get there).
fn placement_candidates(grid: &OccupancyGrid, step: f64, keep: impl Fn(Cell) -> bool) -> Vec<Point2<f64>> {
    let (lo, hi) = grid.bounds();
    let mut out = Vec::new();
    let mut y = lo.y + step / 2.0;
    while y < hi.y {
        let mut x = lo.x + step / 2.0;
        while x < hi.x {
            let p = Point2::new(x, y);
            if grid.cell_at(p).is_some_and(|c| grid.is_free(c) && keep(c)) {
                out.push(p);
            }
            x += step;
        }
        y += step;
    }
    out
}

#[cfg(test)]
mod tests;
