//! The tests' room: 12 m × 8 m at 0.1 m cells, walled, with four objects far apart (one
//! activity region each): `fridge_1` (1.5, 1.5), `sofa_1` (10.5, 6.5), `table_1`
//! (10.5, 1.5), `bed_1` (1.5, 6.5). Small enough that a test's scenario builds in
//! milliseconds, with goals far enough apart that a walk's belief has a clear answer.
//! One home for the room as a [`Scenario`] ([`room`], [`room_with`]) and as a scenario
//! directory ([`write_room`]), so the node's, the recorder's and the walks' tests stand in
//! the same room.

use foresight_core::building::{BuildingLevel, Portal, PortalKind, PortalStop};
use foresight_core::geometry::Footprint;
use foresight_core::grid::OccupancyGrid;
use foresight_core::model::{InteractionModel, TransitionCounts};
use foresight_core::objects::SemanticObject;
use foresight_core::scenario::{Scenario, Settings};
use nalgebra::Point2;
use std::path::Path;
use std::sync::Arc;

/// Cells across and up.
const CELLS: (usize, usize) = (120, 80);
/// Metres per cell.
const RESOLUTION: f64 = 0.1;
/// Obstacles are inflated by this radius (metres), as the files' default does.
const INFLATION_M: f64 = 0.3;
/// Each object's width and depth (metres; yaw 0).
const SIZE_M: f64 = 0.6;
/// `(id, class, x, y)` of the four objects.
const OBJECTS: [(&str, &str, f64, f64); 4] = [
    ("bed_1", "bed", 1.5, 6.5),
    ("fridge_1", "refrigerator", 1.5, 1.5),
    ("sofa_1", "sofa", 10.5, 6.5),
    ("table_1", "table", 10.5, 1.5),
];

/// The room's objects.
pub fn room_objects() -> Vec<SemanticObject> {
    OBJECTS
        .iter()
        .map(|&(id, class, x, y)| SemanticObject {
            id: id.into(),
            class: class.into(),
            footprint: Footprint { center: Point2::new(x, y), yaw: 0.0, width: SIZE_M, depth: SIZE_M },
            z_range: None,
        })
        .collect()
}

/// Every ordered pair of the room's classes, twice: no next goal is favoured.
pub fn every_pair_twice() -> TransitionCounts {
    let mut counts = TransitionCounts::new();
    for (a, b) in class_pairs() {
        counts.add(a, b, 2);
    }
    counts
}

/// Every ordered pair of two different classes of the room, in the objects' order.
fn class_pairs() -> impl Iterator<Item = (&'static str, &'static str)> {
    OBJECTS.iter().flat_map(|a| OBJECTS.iter().filter(move |b| b.1 != a.1).map(move |b| (a.1, b.1)))
}

/// The room with the model of `counts` (α = 1).
pub fn room_with(counts: &TransitionCounts) -> Scenario {
    let grid = OccupancyGrid::walled(CELLS.0, CELLS.1, RESOLUTION, INFLATION_M).expect("the room's grid is valid");
    let objects = room_objects();
    let model = InteractionModel::new(counts, 1.0, objects.iter().map(|o| o.class.as_str())).expect("a valid model");
    Scenario::build(grid, objects, model, Settings::default()).expect("the room builds")
}

/// The room with [`every_pair_twice`].
pub fn room() -> Scenario {
    room_with(&every_pair_twice())
}

/// The room as a scenario directory in `dir`: `map.pgm` (the border cells occupied),
/// `map.yaml`, `objects.yaml` and `interaction_model.csv` of [`every_pair_twice`]; loaded
/// with the files' default inflation it is [`room`] (the workspace's `tests/walks.rs`
/// checks it, as this crate reads no scenario files).
pub fn write_room(dir: &Path) {
    let (w, h) = CELLS;
    let mut pgm = format!("P5\n{w} {h}\n255\n").into_bytes();
    pgm.extend((0..w * h).map(|i| {
        let (c, r) = (i % w, i / w);
        if c == 0 || r == 0 || c == w - 1 || r == h - 1 {
            0u8
        } else {
            254
        }
    }));
    std::fs::write(dir.join("map.pgm"), pgm).unwrap();
    std::fs::write(
        dir.join("map.yaml"),
        format!("image: map.pgm\nresolution: {RESOLUTION}\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"),
    )
    .unwrap();
    let objects: String = OBJECTS
        .iter()
        .map(|(id, class, x, y)| {
            format!("  - id: {id}\n    class: {class}\n    x: {x}\n    y: {y}\n    yaw: 0.0\n    size: {{width: {SIZE_M}, depth: {SIZE_M}}}\n")
        })
        .collect();
    std::fs::write(dir.join("objects.yaml"), format!("objects:\n{objects}")).unwrap();
    let mut model = String::from("from,to,count\n");
    for (a, b) in class_pairs() {
        model.push_str(&format!("{a},{b},2\n"));
    }
    std::fs::write(dir.join("interaction_model.csv"), model).unwrap();
}

/// A building of the room on each of `levels` (name, elevation), a lift at `lift` on every
/// level (a ride costing `costs_m`: boarding, and per level travelled, metres of walking),
/// and the room's model of [`every_pair_twice`] over its classes: the parts
/// `Building::new` and `Building::partition` take. The room is shared by every level.
pub fn room_building(
    levels: &[(&str, f64)],
    lift: Point2<f64>,
    costs_m: (f64, f64),
) -> (Vec<BuildingLevel>, Vec<Portal>, InteractionModel) {
    let scenario = Arc::new(room());
    let stops = (0..levels.len()).map(|level| PortalStop { level, position: lift }).collect();
    let lift = Portal {
        name: "lift".into(),
        kind: PortalKind::Lift,
        stops,
        board_cost_m: costs_m.0,
        per_level_cost_m: costs_m.1,
    };
    let classes = scenario.objects.iter().map(|o| o.class.as_str());
    let model = InteractionModel::new(&every_pair_twice(), 1.0, classes).expect("the room's classes");
    let levels = levels
        .iter()
        .map(|&(name, elevation)| BuildingLevel { name: name.into(), elevation, scenario: scenario.clone() })
        .collect();
    (levels, vec![lift], model)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_room_and_its_directory_are_one_room() {
        let s = room();
        assert_eq!(s.regions.len(), 4, "one region per object");
        let dir = std::env::temp_dir().join(format!("foresight-room-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        write_room(&dir);
        let yaml = std::fs::read_to_string(dir.join("objects.yaml")).unwrap();
        for o in room_objects() {
            assert!(yaml.contains(&format!(
                "id: {}\n    class: {}\n    x: {}\n    y: {}",
                o.id, o.class, o.footprint.center.x, o.footprint.center.y
            )));
        }
        let csv = std::fs::read_to_string(dir.join("interaction_model.csv")).unwrap();
        assert_eq!(csv.lines().count(), 1 + 12, "header and the 12 ordered pairs");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
