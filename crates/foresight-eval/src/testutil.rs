//! Hand-made floors for the eval tests.

use super::floor::Floor;
use foresight_core::geometry::Footprint;
use foresight_core::grid::{CellState, OccupancyGrid};
use foresight_core::model::{InteractionModel, TransitionCounts};
use foresight_core::objects::SemanticObject;
use foresight_core::scenario::{Scenario, Settings};
use nalgebra::Point2;

/// A free 30 m × 2 m corridor at 0.1 m (no inflation) with small objects on its centre
/// line at the given x, ids `o0`, `o1`, ... in that order.
pub fn corridor(objects: &[(&str, f64)]) -> Floor {
    Floor::new("corridor", corridor_scenario(objects))
}

/// The scenario of [`corridor`], every class to every class once in its model.
pub fn corridor_scenario(objects: &[(&str, f64)]) -> Scenario {
    let mut c = TransitionCounts::new();
    for (a, _) in objects {
        for (b, _) in objects {
            c.add(a, b, 1);
        }
    }
    corridor_with_model(objects, InteractionModel::new(&c, 1.0, []).unwrap())
}

/// The scenario of [`corridor`] with another interaction model.
pub fn corridor_with_model(objects: &[(&str, f64)], model: InteractionModel) -> Scenario {
    let (w, h) = (300, 20);
    let grid = OccupancyGrid::new(w, h, 0.1, Point2::new(0.0, 0.0), &vec![CellState::Free; w * h], 0.0).unwrap();
    let objects: Vec<SemanticObject> = objects
        .iter()
        .enumerate()
        .map(|(i, &(class, x))| SemanticObject {
            id: format!("o{i}"),
            class: class.into(),
            footprint: Footprint { center: Point2::new(x, 1.0), yaw: 0.0, width: 0.2, depth: 0.2 },
            z_range: None,
        })
        .collect();
    Scenario::build(grid, objects, model, Settings::default()).unwrap()
}
