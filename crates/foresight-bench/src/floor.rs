//! Deterministic building-scale floors for the benchmarks: a room-and-corridor tile
//! repeated over the floor, one table-and-chair cluster per activity region.
//!
//! Why generated and not loaded: the issue asks for 10,000 m² at 0.05 m with an exact
//! number of regions (100, 200, 500), and the same floor on every machine. No RNG is
//! involved in the layout; only the benchmark poses are drawn, from a fixed seed.
//!
//! One tile (`tile_m` square): a walled room in the lower-left `tile_m − corridor_m`
//! square with a door in its top and right walls, and corridors along the tile's top and
//! right edges. The corridors of all tiles join into one grid network, so every room is
//! reachable from every other one, through two doors and along corridors: paths are long
//! and bend, as in a real building, not straight lines over an empty floor.

use super::BenchError;
use foresight_core::geometry::Footprint;
use foresight_core::grid::{CellState, OccupancyGrid, DEFAULT_INFLATION_RADIUS};
use foresight_core::objects::SemanticObject;
use nalgebra::Point2;

/// Classes cycled through for the clusters' main objects (all in the default model).
const CLASSES: [&str; 14] = [
    "table",
    "bed",
    "toilet",
    "sofa",
    "refrigerator",
    "microwave",
    "cupboard",
    "wardrobe",
    "handbasin",
    "bathtub",
    "washbasin",
    "laptop",
    "bottle",
    "cup",
];

/// The shape of a generated floor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FloorSpec {
    pub width_m: f64,
    pub height_m: f64,
    pub resolution: f64,
    pub tile_m: f64,
    pub corridor_m: f64,
    pub wall_m: f64,
    pub door_m: f64,
    /// Distance of the first cluster from the room's walls.
    pub margin_m: f64,
    /// Spacing of clusters in a room: above the 2.0 m merge distance, so that each
    /// cluster stays its own region.
    pub slot_spacing_m: f64,
    pub regions: usize,
}

impl FloorSpec {
    /// `side_m` × `side_m` at 0.05 m, 10 m tiles (8 m rooms, 2 m corridors): 100 rooms
    /// on 10,000 m², 9 cluster slots per room.
    pub fn building(side_m: f64, regions: usize) -> Self {
        Self {
            width_m: side_m,
            height_m: side_m,
            resolution: 0.05,
            tile_m: 10.0,
            corridor_m: 2.0,
            wall_m: 0.1,
            door_m: 1.2,
            margin_m: 1.0,
            slot_spacing_m: 2.5,
            regions,
        }
    }

    /// A ~150 m² flat (15 m × 10 m, six 3.5 m rooms) with 19 regions, like the paper's
    /// environments (100–150 m², 19 regions on average).
    pub fn demo_like() -> Self {
        Self {
            width_m: 15.0,
            height_m: 10.0,
            resolution: 0.05,
            tile_m: 5.0,
            corridor_m: 1.5,
            wall_m: 0.1,
            door_m: 1.0,
            margin_m: 0.6,
            slot_spacing_m: 2.05,
            regions: 19,
        }
    }

    fn room_m(&self) -> f64 {
        self.tile_m - self.corridor_m
    }

    /// Cluster positions inside one room, relative to the room's lower-left corner.
    fn slots(&self) -> Vec<Point2<f64>> {
        let lo = self.wall_m + self.margin_m;
        let hi = self.room_m() - self.wall_m - self.margin_m;
        let mut axis = Vec::new();
        let mut v = lo;
        while v <= hi + 1e-9 {
            axis.push(v);
            v += self.slot_spacing_m;
        }
        axis.iter().flat_map(|&y| axis.iter().map(move |&x| Point2::new(x, y))).collect()
    }

    fn tiles(&self) -> (usize, usize) {
        ((self.width_m / self.tile_m).floor() as usize, (self.height_m / self.tile_m).floor() as usize)
    }
}

/// A generated floor: the inflated grid and the objects.
#[derive(Debug, Clone)]
pub struct SiteFloor {
    pub spec: FloorSpec,
    pub grid: OccupancyGrid,
    pub objects: Vec<SemanticObject>,
}

/// Builds the floor of `spec`: walls and doors rasterised at the spec's resolution,
/// inflated by the default 0.30 m, and `spec.regions` clusters spread round-robin over
/// the rooms (region `i` in room `i mod rooms`), so regions cover the whole floor.
pub fn generate(spec: &FloorSpec) -> Result<SiteFloor, BenchError> {
    let (tx, ty) = spec.tiles();
    let slots = spec.slots();
    let rooms = tx * ty;
    if rooms == 0 || slots.len() * rooms < spec.regions {
        return Err(BenchError::FloorTooSmall { regions: spec.regions, capacity: slots.len() * rooms });
    }
    let w = (spec.width_m / spec.resolution).round() as usize;
    let h = (spec.height_m / spec.resolution).round() as usize;
    let room = spec.room_m();
    let mut states = vec![CellState::Free; w * h];
    for row in 0..h {
        let y = (row as f64 + 0.5) * spec.resolution;
        let ly = y % spec.tile_m;
        for col in 0..w {
            let x = (col as f64 + 0.5) * spec.resolution;
            let lx = x % spec.tile_m;
            if is_wall(spec, room, lx, ly) {
                states[row * w + col] = CellState::Occupied;
            }
        }
    }
    let grid = OccupancyGrid::new(w, h, spec.resolution, Point2::origin(), &states, DEFAULT_INFLATION_RADIUS)?;
    let mut objects = Vec::with_capacity(2 * spec.regions);
    for i in 0..spec.regions {
        let (r, s) = (i % rooms, i / rooms);
        let corner = Point2::new((r % tx) as f64 * spec.tile_m, (r / tx) as f64 * spec.tile_m);
        let c = corner + slots[s].coords;
        let fp = |dx: f64, dy: f64, width: f64, depth: f64| Footprint {
            center: Point2::new(c.x + dx, c.y + dy),
            yaw: 0.0,
            width,
            depth,
        };
        // Ids sort in cluster order, so region i is cluster i.
        objects.push(SemanticObject {
            id: format!("o{i:05}a"),
            class: CLASSES[i % CLASSES.len()].into(),
            footprint: fp(0.0, 0.0, 1.0, 0.6),
            z_range: None,
        });
        // A chair overlapping the table's edge: merged with it in stage 1, and centred
        // symmetrically in every cluster, so cluster spacing = region spacing.
        objects.push(SemanticObject {
            id: format!("o{i:05}b"),
            class: "chair".into(),
            footprint: fp(0.0, 0.4, 0.45, 0.45),
            z_range: None,
        });
    }
    Ok(SiteFloor { spec: *spec, grid, objects })
}

/// Whether the point at tile-local (`lx`, `ly`) is wall: the room's four walls, minus a
/// door in the middle of the top and of the right wall.
fn is_wall(spec: &FloorSpec, room: f64, lx: f64, ly: f64) -> bool {
    if lx >= room || ly >= room {
        return false; // corridor
    }
    let t = spec.wall_m;
    let in_door = |v: f64| (v - room / 2.0).abs() < spec.door_m / 2.0;
    let left_or_bottom = lx < t || ly < t;
    let top = ly >= room - t && !in_door(lx);
    let right = lx >= room - t && !in_door(ly);
    left_or_bottom || top || right
}

#[cfg(test)]
mod tests {
    use super::*;
    use foresight_core::regions::{identify_regions, RegionSettings};

    #[test]
    fn clusters_are_regions_and_rooms_are_connected() {
        let floor = generate(&FloorSpec::demo_like()).unwrap();
        let regions = identify_regions(&floor.objects, &RegionSettings::default(), |_, _| None);
        assert_eq!(regions.len(), 19);
        // Every region's goal cell reaches every other one through the doors.
        let cells: Vec<_> = regions.iter().map(|r| floor.grid.nearest_free(r.center, 5.0).unwrap()).collect();
        for &c in &cells[1..] {
            assert!(foresight_core::astar::astar(&floor.grid, cells[0], c).is_some());
        }
    }

    #[test]
    fn too_many_regions_is_an_error() {
        let spec = FloorSpec { regions: 1000, ..FloorSpec::demo_like() };
        assert!(matches!(generate(&spec), Err(BenchError::FloorTooSmall { .. })));
    }
}
