//! Synthetic office and home floors for the benchmark (docs/method.md §6) and the demo
//! building.
//!
//! The paper evaluates on 10 hand-modelled V-REP environments of 100–150 m² with up to 110
//! objects (about 64 objects in 19 activity regions on average). We cannot have those, so
//! this module generates floors with the same statistics: a plan of rooms, walls and doors
//! (`layout`), furniture groups of the paper's object classes placed against the walls
//! (`furniture`), drawn into a map_server occupancy image (`raster`) and checked for
//! reachability ([`check`]). The hand-designed demo building lives in `demo`.
//!
//! Measured (tests keep them in band): the 10 built-in floors average 65 objects in 19.3
//! regions; over 40 seeds per kind, office floors average 77 objects in 18.6 regions and
//! home floors 58 objects in 18.7 regions. The paper's floors: 64 objects, 19 regions.
//!
//! Pure: no files, no network, no clocks. The same `(kind, seed)` always yields the same
//! floor, bit for bit, because all randomness comes from one `ChaCha8Rng` seeded from it.
//!
//! What is an obstacle: walls and large furniture (tables, desks, beds, sofas, wardrobes,
//! cupboards, bathtubs, refrigerators, toilets) are drawn as occupied. Small objects standing
//! on furniture (cups, bottles, laptops, microwaves) are not — they sit on something that
//! already blocks. Chairs are not obstacles either: people pull them out and sit on them,
//! and a chair drawn as occupied would, after inflation, wall the person off from the desk
//! the chair belongs to. Hand basins and wash basins are wall-mounted, so one stands under
//! them; they are not obstacles.

pub mod check;
mod demo;
mod furniture;
mod furniture_groups;
mod layout;
mod raster;

use foresight_core::objects::SemanticObject;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

pub use check::{validate_floor, FloorProblem};
pub use demo::demo_building;

/// Map resolution of every generated floor, metres per cell.
pub const RESOLUTION: f64 = 0.05;
/// Unknown space (map_server's 205) around the building, metres.
pub const MARGIN: f64 = 1.0;
/// Most objects a generated floor holds (the paper's "up to 110 objects").
pub const MAX_OBJECTS: usize = 110;

/// PGM value of a free cell (map_server writes 254 for free).
pub const PIXEL_FREE: u8 = 254;
/// PGM value of an occupied cell.
pub const PIXEL_OCCUPIED: u8 = 0;
/// PGM value of an unknown cell (map_server writes 205; with the default thresholds it is
/// neither free nor occupied, so it is never traversable).
pub const PIXEL_UNKNOWN: u8 = 205;

/// Which kind of floor to generate; they differ in their room programme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FloorKind {
    /// Offices with desks, a kitchen, a meeting room, restrooms.
    Office,
    /// A flat: living room, kitchen, bedrooms, bathroom, WC.
    Home,
}

/// What a room is used for; decides which furniture groups it gets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RoomKind {
    Corridor,
    Office,
    OpenOffice,
    Meeting,
    Kitchen,
    Restroom,
    Storage,
    Living,
    Bedroom,
    Study,
    Bathroom,
    Wc,
}

/// One room of a floor: its interior (inside the walls) as an axis-aligned rectangle.
#[derive(Debug, Clone, PartialEq)]
pub struct Room {
    /// Unique within the floor; object ids start with it (`office_2_desk_1`).
    pub name: String,
    pub kind: RoomKind,
    /// Lower-left interior corner, map frame, metres.
    pub min: [f64; 2],
    /// Upper-right interior corner, map frame, metres.
    pub max: [f64; 2],
}

impl Room {
    /// Floor area inside the walls, m².
    pub fn area(&self) -> f64 {
        (self.max[0] - self.min[0]) * (self.max[1] - self.min[1])
    }
}

/// A complete scenario: occupancy image in map_server layout plus the semantic objects.
#[derive(Debug, Clone, PartialEq)]
pub struct GeneratedFloor {
    /// Metres per cell.
    pub resolution: f64,
    /// Map-frame position of the lower-left corner of the lower-left pixel (map_server origin).
    pub origin: [f64; 2],
    pub width: usize,
    pub height: usize,
    /// `width * height` PGM values, row-major, FIRST ROW = TOP (largest y) as map_server
    /// stores images: [`PIXEL_FREE`], [`PIXEL_OCCUPIED`], [`PIXEL_UNKNOWN`] outside the building.
    pub pixels: Vec<u8>,
    pub objects: Vec<SemanticObject>,
    pub rooms: Vec<Room>,
}

impl GeneratedFloor {
    /// Pixel value at column `col`, row `row` (row 0 = top).
    pub fn pixel(&self, col: usize, row: usize) -> u8 {
        self.pixels[row * self.width + col]
    }
    /// Map-frame centre of the pixel at column `col`, row `row` (row 0 = top).
    pub fn cell_center(&self, col: usize, row: usize) -> [f64; 2] {
        [
            self.origin[0] + (col as f64 + 0.5) * self.resolution,
            self.origin[1] + ((self.height - 1 - row) as f64 + 0.5) * self.resolution,
        ]
    }
    /// Sum of the room interiors (corridors included), m²: the usable floor area.
    pub fn floor_area(&self) -> f64 {
        self.rooms.iter().map(Room::area).sum()
    }
}

/// How many plans the generator tries before giving up on a seed. An attempt is rejected
/// when the drawn room widths do not fit, a room misses its defining group (a bedroom
/// without a bed), or validation fails; the next plan from the same random stream is as
/// good, and retrying keeps the output deterministic.
const MAX_ATTEMPTS: usize = 64;

/// Generates one floor. Deterministic: the same `(kind, seed)` gives the same floor.
///
/// Every returned floor passes [`validate_floor`] (one connected free space after 0.30 m
/// inflation, every object reachable within 1.5 m of its footprint) — except if every one
/// of `MAX_ATTEMPTS` plans failed, which no seed tried so far does; then the last plan is
/// returned anyway so that callers still get a floor, and `validate_floor` tells them why.
pub fn generate_floor(kind: FloorKind, seed: u64) -> GeneratedFloor {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut last = None;
    for _ in 0..MAX_ATTEMPTS {
        let Some(plan) = layout::random_plan(kind, &mut rng) else { continue };
        let Some(furnished) = furniture::furnish_random(&plan, kind, &mut rng) else { continue };
        let floor = furnished.into_floor(&plan);
        if validate_floor(&floor).is_ok() {
            return floor;
        }
        last = Some(floor);
    }
    match last {
        Some(floor) => floor,
        // Only reachable if every attempt was rejected before drawing; most are accepted, so
        // this is a bug, not bad input. An empty floor keeps the function total.
        None => raster::empty_floor(),
    }
}

/// The 10 benchmark floors (5 office, 5 home) from fixed seeds: `(name, kind, seed)`.
/// Names are stable; the benchmark reports per-floor results under them.
pub fn builtin_floors() -> Vec<(String, FloorKind, u64)> {
    let mut floors = Vec::new();
    for i in 0..5u64 {
        floors.push((format!("office_{}", i + 1), FloorKind::Office, 1000 + i));
    }
    for i in 0..5u64 {
        floors.push((format!("home_{}", i + 1), FloorKind::Home, 2000 + i));
    }
    floors
}
