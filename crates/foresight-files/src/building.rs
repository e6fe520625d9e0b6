//! An Open-RMF building as a foresight [`Building`]: each level a scenario
//! (`ScenarioFiles::from_building`), each lift a portal that stops at its cabin on every
//! level it serves, with ride costs from [`PortalCosts`].

use super::error::LoadError;
use super::rmf_building::RmfBuilding;
use super::scenario::{build_scenario, LoadOptions, ScenarioFiles};
use foresight_core::building::{Building, BuildingLevel, Portal, PortalKind, PortalStop};
use foresight_core::model::{InteractionModel, TransitionCounts};
use nalgebra::Point2;
use std::path::Path;

/// What a lift ride costs, as metres of walking: (wait + seconds per level × levels) ×
/// walking speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PortalCosts {
    /// Mean wait for a lift, seconds.
    pub lift_wait_s: f64,
    /// Ride time per level, seconds (doors included).
    pub lift_s_per_level: f64,
    pub walking_speed_mps: f64,
}

impl Default for PortalCosts {
    /// A 20 s wait, 5 s per level, 1.2 m/s: a ride of one level weighs as 30 m of walking.
    fn default() -> Self {
        PortalCosts { lift_wait_s: 20.0, lift_s_per_level: 5.0, walking_speed_mps: 1.2 }
    }
}

/// A building loaded: the predictor's building, the file's contents, the model's counts.
#[derive(Debug)]
pub struct LoadedBuilding {
    pub building: Building,
    pub rmf: RmfBuilding,
    pub counts: TransitionCounts,
}

/// Loads every level of the `.building.yaml` at `file` as a scenario (with `options`, as
/// `load_scenario` loads a directory) and joins them by its lifts.
pub fn load_building(file: &Path, options: &LoadOptions, costs: PortalCosts) -> Result<LoadedBuilding, LoadError> {
    let rmf = RmfBuilding::load(file)?;
    let mut levels = Vec::new();
    let mut counts = None;
    for level in &rmf.levels {
        let loaded = build_scenario(ScenarioFiles::from_building_level(&rmf, &level.name)?, options)?;
        counts.get_or_insert(loaded.counts);
        levels.push(BuildingLevel { name: level.name.clone(), elevation: level.elevation, scenario: loaded.scenario });
    }
    let counts = counts.expect("a building has levels");
    let classes: Vec<String> = levels.iter().flat_map(|l| l.scenario.objects.iter().map(|o| o.class.clone())).collect();
    let model = InteractionModel::new(&counts, options.alpha, classes.iter().map(String::as_str))
        .map_err(|e| LoadError::invalid(file, e.to_string()))?;
    let portals = rmf
        .lifts
        .iter()
        .map(|lift| Portal {
            name: lift.name.clone(),
            kind: PortalKind::Lift,
            stops: lift
                .levels
                .iter()
                .filter_map(|name| rmf.levels.iter().position(|l| l.name == *name))
                .map(|level| PortalStop { level, position: Point2::new(lift.center[0], lift.center[1]) })
                .collect(),
            board_cost_m: costs.lift_wait_s * costs.walking_speed_mps,
            per_level_cost_m: costs.lift_s_per_level * costs.walking_speed_mps,
        })
        .collect();
    let building = Building::new(levels, portals, &model).map_err(|e| LoadError::invalid(file, e.to_string()))?;
    Ok(LoadedBuilding { building, rmf, counts })
}
