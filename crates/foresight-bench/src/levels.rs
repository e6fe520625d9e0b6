//! Part 8: a building of three levels, each the 10,000 m² floor of part 2 with its regions,
//! joined by two lifts: time from nothing to the first building-wide belief, memory the
//! building holds beyond its levels, a belief update across levels against one on a
//! single level, on the same poses; and the predictor of one of its levels alone
//! (`Building::partition`): its start-up, its fields' memory, its beliefs against the whole
//! building's.

use super::floor::{generate, FloorSpec};
use super::{median, scenario_from_floor, BenchError, Probes};
use foresight_core::belief::LikelihoodParams;
use foresight_core::building::{Building, BuildingLevel, Portal, PortalKind, PortalStop};
use foresight_core::geometry::Pose;
use foresight_core::model::InteractionModel;
use foresight_core::scenario::{FieldBuild, Settings};
use nalgebra::Point2;
use rand::{Rng, SeedableRng};
use serde::Serialize;
use std::time::Instant;

#[derive(Debug, Clone, Serialize)]
pub struct LevelsReport {
    pub levels: usize,
    pub regions: usize,
    pub free_cells_per_level: usize,
    pub portals: usize,
    /// Wall time from nothing to the first building-wide belief (three levels' fields,
    /// the stops' fields and tables).
    pub first_belief_s: f64,
    /// Of which the portals (stop fields and tables) took.
    pub building_s: f64,
    /// Heap bytes of every level's region fields.
    pub level_field_bytes: usize,
    /// Heap bytes the building adds: the stops' fields (the tables are a few kB).
    pub stop_field_bytes: usize,
    pub rss_mb_after: Option<f64>,
    /// Median µs of one building-wide belief (every level's regions) and of one belief over
    /// the person's level alone, on the same poses.
    pub building_belief_us: f64,
    pub level_belief_us: f64,
    pub poses: usize,
    /// The same building's predictor of L1 alone (`Building::partition`), the other two
    /// levels' tables taken from the whole building as their predictors would send them:
    /// wall time from nothing to its first building-wide belief, and the heap bytes of the
    /// fields it holds (its level's regions' and stops').
    pub partition_first_belief_s: f64,
    pub partition_field_bytes: usize,
    /// Whether its beliefs on L1 equal the whole building's, bit for bit, on the same poses.
    pub partition_same_beliefs: bool,
    /// Region fields the partition built of the levels it does not own (after its beliefs).
    pub partition_other_fields_built: usize,
}

pub fn bench_levels(
    side_m: f64,
    regions_per_level: usize,
    poses: usize,
    probes: &Probes,
) -> Result<LevelsReport, BenchError> {
    let t0 = Instant::now();
    let spec = FloorSpec::building(side_m, regions_per_level);
    let mut levels = Vec::new();
    for (i, elevation) in [0.0, 4.0, 8.0].into_iter().enumerate() {
        let scenario = scenario_from_floor(generate(&spec)?, Settings::default())?;
        levels.push(BuildingLevel { name: format!("L{}", i + 1), elevation, scenario: std::sync::Arc::new(scenario) });
    }
    let classes: Vec<String> = levels.iter().flat_map(|l| l.scenario.objects.iter().map(|o| o.class.clone())).collect();
    let counts = foresight_files::scenario::default_model_counts().clone();
    let model = InteractionModel::new(&counts, 1.0, classes.iter().map(String::as_str))?;
    let t1 = Instant::now();
    let building = Building::new(levels, two_lifts(side_m), &model).map_err(|e| BenchError::Zenoh(e.to_string()))?;
    let building_s = t1.elapsed().as_secs_f64();
    let first = building.levels()[0].scenario.placement_candidates()[0];
    let _ = building.belief(&LikelihoodParams::default(), 0, &Pose::new(first.x, first.y, 0.0), None);
    let first_belief_s = t0.elapsed().as_secs_f64();
    let rss_mb_after = (probes.rss_bytes)().map(|b| b as f64 / 1e6);
    let level_field_bytes: usize = building.levels().iter().map(|l| super::region_field_bytes(&l.scenario)).sum();
    let stop_field_bytes: usize = (0..building.portals().len())
        .flat_map(|p| (0..3).map(move |l| (p, l)))
        .filter_map(|(p, l)| building.stop_field(p, l))
        .map(|f| f.heap_bytes())
        .sum();
    let candidates = building.levels()[0].scenario.placement_candidates();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
    let sample: Vec<Pose> = (0..poses)
        .map(|_| {
            let c = candidates[rng.random_range(0..candidates.len())];
            Pose::new(c.x, c.y, rng.random_range(-3.1..3.1))
        })
        .collect();
    let params = LikelihoodParams::default();
    let (mut whole, mut alone) = (Vec::new(), Vec::new());
    for pose in &sample {
        let t = Instant::now();
        std::hint::black_box(building.belief(&params, 0, pose, None));
        whole.push(t.elapsed().as_secs_f64() * 1e6);
        let t = Instant::now();
        std::hint::black_box(building.levels()[0].scenario.belief(pose, None));
        alone.push(t.elapsed().as_secs_f64() * 1e6);
    }
    let tables: Vec<_> = (1..3).filter_map(|l| building.level_tables(l)).collect();
    let whole_beliefs: Vec<Vec<f64>> =
        sample.iter().map(|p| building.belief(&params, 0, p, None).probabilities()).collect();
    let (regions, portals) = (building.regions().len(), building.portals().len());
    let free_cells_per_level = building.levels()[0].scenario.free_index().free_count();
    drop(building); // the partition is built alone, as its own process would
    let (partition_first_belief_s, partition_field_bytes, partition) = partition_of_l1(&spec, side_m, &model, &tables)?;
    let partition_same_beliefs = sample
        .iter()
        .zip(&whole_beliefs)
        .all(|(p, want)| partition.belief(&params, 0, p, None).probabilities() == *want);
    let partition_other_fields_built = partition.levels()[1..].iter().map(|l| l.scenario.fields_built()).sum();
    Ok(LevelsReport {
        levels: 3,
        regions,
        free_cells_per_level,
        portals,
        first_belief_s,
        building_s,
        level_field_bytes,
        stop_field_bytes,
        rss_mb_after,
        building_belief_us: median(&mut whole),
        level_belief_us: median(&mut alone),
        poses,
        partition_first_belief_s,
        partition_field_bytes,
        partition_same_beliefs,
        partition_other_fields_built,
    })
}

/// The predictor of L1 of part 8's building: its own level built upfront, the others'
/// regions only (no field), `tables` of the others added. Returns the time to its first
/// belief, the heap bytes of its fields, and the partition.
fn partition_of_l1(
    spec: &FloorSpec,
    side_m: f64,
    model: &InteractionModel,
    tables: &[foresight_core::building::LevelTables],
) -> Result<(f64, usize, Building), BenchError> {
    let t0 = Instant::now();
    let mut levels = Vec::new();
    for (i, elevation) in [0.0, 4.0, 8.0].into_iter().enumerate() {
        let fields = if i == 0 { FieldBuild::Upfront } else { FieldBuild::OnFirstUse };
        let scenario = scenario_from_floor(generate(spec)?, Settings { fields, ..Settings::default() })?;
        levels.push(BuildingLevel { name: format!("L{}", i + 1), elevation, scenario: std::sync::Arc::new(scenario) });
    }
    let mut partition =
        Building::partition(levels, two_lifts(side_m), model, &[0]).map_err(|e| BenchError::Zenoh(e.to_string()))?;
    for t in tables {
        partition.add_tables(t).map_err(|e| BenchError::Zenoh(e.to_string()))?;
    }
    let first = partition.levels()[0].scenario.placement_candidates()[0];
    let _ = partition.belief(&LikelihoodParams::default(), 0, &Pose::new(first.x, first.y, 0.0), None);
    let seconds = t0.elapsed().as_secs_f64();
    // Its own level's fields: asking another level's for its bytes would build them.
    let regions = super::region_field_bytes(&partition.levels()[0].scenario);
    let stops: usize =
        (0..partition.portals().len()).filter_map(|p| partition.stop_field(p, 0)).map(|f| f.heap_bytes()).sum();
    Ok((seconds, regions + stops, partition))
}

/// Two lifts in corridors at opposite corners of every level of three.
fn two_lifts(side_m: f64) -> Vec<Portal> {
    let lift = |name: &str, x: f64, y: f64| Portal {
        name: name.into(),
        kind: PortalKind::Lift,
        stops: (0..3).map(|level| PortalStop { level, position: Point2::new(x, y) }).collect(),
        board_cost_m: 24.0,
        per_level_cost_m: 6.0,
    };
    vec![lift("west", 1.0, 1.0), lift("east", side_m - 1.0, side_m - 1.0)]
}
