//! The performance benchmarks (BENCHMARKS.md): what the distance fields buy over the paper's per-update A*,
//! what they cost to build and hold at building scale, and how long placement takes.
//!
//! Measuring code only: no files, no printing (parts 3–5 open Zenoh sessions on loopback). The CLI (`foresight bench`) chooses the
//! sizes, reads the machine description and resident memory (`/proc`), and writes JSON.
//! Every ratio is measured within one run, on the same maps and poses, so that the noise
//! of a shared machine cancels as far as it can; every time is a median over repetitions.

pub mod belief;
pub mod build;
pub mod floor;
pub mod levels;
pub mod load;
pub mod pages;
pub mod placement;
pub mod service;

use serde::Serialize;

/// Why a benchmark could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    #[error("the floor has room for {capacity} regions, {regions} were asked for")]
    FloorTooSmall { regions: usize, capacity: usize },
    #[error(transparent)]
    Grid(#[from] foresight_core::grid::GridError),
    #[error(transparent)]
    Scenario(#[from] foresight_core::scenario::ScenarioError),
    #[error(transparent)]
    Model(#[from] foresight_core::model::ModelError),
    #[error("zenoh: {0}")]
    Zenoh(String),
    #[error(transparent)]
    View(#[from] foresight_foxglove::LiveViewError),
    #[error("foxglove viewer: {0}")]
    Viewer(String),
}

/// Median of `v` (sorted in place); NaN when empty.
pub fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

/// One line of part 1.
#[derive(Debug, Clone, Serialize)]
pub struct BeliefUpdateReport {
    pub map: String,
    pub cells: usize,
    pub free_cells: usize,
    pub regions: usize,
    /// Poses (updates) both methods ran on, and compared.
    pub poses: usize,
    /// Poses (a) ran on, each once (the first `poses` of them are those of (b)).
    pub field_poses: usize,
    /// Median ns per belief update (all regions) by distance-field lookups.
    pub field_ns: f64,
    /// Median ns per belief update by one forward A* per region.
    pub astar_ns: f64,
    /// astar_ns / field_ns.
    pub ratio: f64,
    /// Every path length L of (a) equals (b) within `length_tolerance_m`, and both agree
    /// on which regions are unreachable.
    pub lengths_agree: bool,
    pub paths_compared: usize,
    pub max_length_diff_m: f64,
    pub length_tolerance_m: f64,
    /// Share of (person, region) pairs whose Δa differs: equal-length paths that bend
    /// differently (tie-breaking), not an error.
    pub heading_differs_fraction: f64,
}

/// Part 2.
#[derive(Debug, Clone, Serialize)]
pub struct FieldBuildReport {
    pub map: String,
    pub cells: usize,
    pub free_cells: usize,
    pub regions: usize,
    pub threads: usize,
    /// Median wall-clock seconds of building the scenario (all fields, eagerly, on
    /// `threads` threads; region identification and priors are milliseconds of it).
    pub seconds: f64,
    /// Median CPU seconds (all threads) of one build: on a shared machine, `cpu_seconds /
    /// threads` is what the build takes with the cores to itself.
    pub cpu_seconds: Option<f64>,
    pub runs: usize,
    /// Bytes the fields hold / (free cells × regions).
    pub bytes_per_free_cell_per_region: f64,
    /// Fields stored in a byte per free cell (their unit is `resolution / 16` or coarser).
    pub byte_fields: usize,
    /// Fields that needed the wide (u32) storage.
    pub wide_fields: usize,
    /// Resident set size growth over building, bytes / (free cells × regions); `None`
    /// when the harness cannot read it.
    pub rss_bytes_per_free_cell_per_region: Option<f64>,
    pub rss_mb_after: Option<f64>,
}

/// What the harness can read about this process that the library cannot (it does no
/// I/O): resident set size in bytes and CPU time (user + system) in seconds.
pub struct Probes {
    pub rss_bytes: Box<dyn Fn() -> Option<u64>>,
    pub cpu_seconds: Box<dyn Fn() -> Option<f64>>,
}

/// Part 6, one line.
#[derive(Debug, Clone, Serialize)]
pub struct PlacementReport {
    /// `eq9` or `latency`.
    pub objective: &'static str,
    pub map: String,
    pub regions: usize,
    pub people: usize,
    pub robots: usize,
    pub candidates: usize,
    /// Median milliseconds per coordinated placement round.
    pub ms: f64,
    pub runs: usize,
}

/// Builds a scenario on a generated floor with the built-in interaction model (parsed
/// from the embedded text, no file read).
pub fn scenario_for(
    spec: &floor::FloorSpec,
    settings: foresight_core::scenario::Settings,
) -> Result<foresight_core::scenario::Scenario, BenchError> {
    let floor = floor::generate(spec)?;
    scenario_from_floor(floor, settings)
}

/// The bytes the region fields of `scenario` hold (those built).
pub(crate) fn region_field_bytes(scenario: &foresight_core::scenario::Scenario) -> usize {
    region_fields(scenario).iter().map(|f| f.heap_bytes()).sum()
}

/// The region fields of `scenario` that are built, in region order.
pub(crate) fn region_fields(
    scenario: &foresight_core::scenario::Scenario,
) -> Vec<&foresight_core::field::DistanceField> {
    (0..scenario.regions.len()).filter_map(|r| scenario.field(foresight_core::regions::RegionId(r as u32))).collect()
}

pub fn scenario_from_floor(
    floor: floor::SiteFloor,
    settings: foresight_core::scenario::Settings,
) -> Result<foresight_core::scenario::Scenario, BenchError> {
    let counts = foresight_files::scenario::default_model_counts().clone();
    let model =
        foresight_core::model::InteractionModel::new(&counts, 1.0, floor.objects.iter().map(|o| o.class.as_str()))?;
    Ok(foresight_core::scenario::Scenario::build(floor.grid, floor.objects, model, settings)?)
}
