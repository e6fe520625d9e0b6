//! Rooms, walls and doors: the floor plan.
//!
//! One plan shape serves offices and homes: a corridor runs the length of the building with
//! a row of rooms on each side (the "double-loaded corridor" of most office floors and many
//! flats), optionally ending in a room that spans the full depth (an open-plan office or a
//! living room). Every room has one door onto the corridor, so the free space is connected
//! by construction. Doors are 1.0 m wide (1.2 m into the end room) so that after the
//! 0.30 m inflation (docs/method.md §8) a 0.4 m channel remains for the path planner.
//!
//! All wall and door coordinates are snapped to the 0.05 m grid so that walls rasterise to
//! the same number of cells everywhere.

use super::{FloorKind, Room, RoomKind, RESOLUTION};
use rand::seq::SliceRandom;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

pub(crate) const EXTERIOR_WALL: f64 = 0.15;
pub(crate) const INTERIOR_WALL: f64 = 0.10;
pub(crate) const DOOR_WIDTH: f64 = 1.0;
/// The end room's opening onto the corridor is wider: it is the main room of the floor.
pub(crate) const END_DOOR_WIDTH: f64 = 1.2;
/// How far into a room the swing area of a door reaches; no furniture goes there.
const DOOR_KEEP_OUT: f64 = 1.0;
/// The same on the corridor side of a door.
const CORRIDOR_KEEP_OUT: f64 = 0.8;

/// An axis-aligned rectangle in the map frame, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Rect {
    pub x0: f64,
    pub y0: f64,
    pub x1: f64,
    pub y1: f64,
}

impl Rect {
    pub fn new(x0: f64, y0: f64, x1: f64, y1: f64) -> Self {
        Self { x0: x0.min(x1), y0: y0.min(y1), x1: x0.max(x1), y1: y0.max(y1) }
    }
    pub fn width(&self) -> f64 {
        self.x1 - self.x0
    }
    pub fn height(&self) -> f64 {
        self.y1 - self.y0
    }
    pub fn center(&self) -> [f64; 2] {
        [(self.x0 + self.x1) / 2.0, (self.y0 + self.y1) / 2.0]
    }
    /// Whether the interiors overlap (touching edges do not count).
    pub fn intersects(&self, o: &Rect) -> bool {
        const EPS: f64 = 1e-9;
        self.x0 < o.x1 - EPS && o.x0 < self.x1 - EPS && self.y0 < o.y1 - EPS && o.y0 < self.y1 - EPS
    }
    pub fn contains(&self, o: &Rect) -> bool {
        const EPS: f64 = 1e-9;
        o.x0 >= self.x0 - EPS && o.x1 <= self.x1 + EPS && o.y0 >= self.y0 - EPS && o.y1 <= self.y1 + EPS
    }
    pub fn union(&self, o: &Rect) -> Rect {
        Rect { x0: self.x0.min(o.x0), y0: self.y0.min(o.y0), x1: self.x1.max(o.x1), y1: self.y1.max(o.y1) }
    }
    pub(crate) fn mirror_x(&self, w: f64) -> Rect {
        Rect::new(w - self.x1, self.y0, w - self.x0, self.y1)
    }
}

/// One room of the plan with what the furnisher must respect.
#[derive(Debug, Clone)]
pub(crate) struct PlannedRoom {
    pub room: Room,
    pub interior: Rect,
    /// Areas inside the room that stay free: door swing areas, passages.
    pub keep_out: Vec<Rect>,
}

/// A floor plan before furniture: the building outline, walls, door openings, rooms.
#[derive(Debug, Clone)]
pub(crate) struct Plan {
    /// The building's outer rectangle (walls included).
    pub outline: Rect,
    /// Solid wall rectangles; doors are cut out of them afterwards.
    pub walls: Vec<Rect>,
    /// Openings in the walls, drawn free over the walls.
    pub doors: Vec<Rect>,
    pub rooms: Vec<PlannedRoom>,
}

impl Plan {
    fn mirror_x(&mut self) {
        let w = self.outline.x1 + self.outline.x0;
        for r in self.walls.iter_mut().chain(self.doors.iter_mut()) {
            *r = r.mirror_x(w);
        }
        for pr in &mut self.rooms {
            pr.interior = pr.interior.mirror_x(w);
            pr.room.min = [pr.interior.x0, pr.interior.y0];
            pr.room.max = [pr.interior.x1, pr.interior.y1];
            for k in &mut pr.keep_out {
                *k = k.mirror_x(w);
            }
        }
    }

    /// Adds a room with the given interior, naming it; returns its index.
    pub(crate) fn add_room(&mut self, name: &str, kind: RoomKind, interior: Rect) -> usize {
        self.rooms.push(PlannedRoom {
            room: Room {
                name: name.to_string(),
                kind,
                min: [interior.x0, interior.y0],
                max: [interior.x1, interior.y1],
            },
            interior,
            keep_out: Vec::new(),
        });
        self.rooms.len() - 1
    }

    /// Cuts a door of `width` into the horizontal wall band `y0..y1` at `x0`, and keeps its
    /// swing areas free in the rooms `below` and `above` (indices into `rooms`).
    pub(crate) fn add_door_horizontal(&mut self, x0: f64, width: f64, y0: f64, y1: f64, below: usize, above: usize) {
        self.doors.push(Rect::new(x0, y0, x0 + width, y1));
        self.rooms[below].keep_out.push(Rect::new(x0 - 0.2, y0 - DOOR_KEEP_OUT, x0 + width + 0.2, y0));
        self.rooms[above].keep_out.push(Rect::new(x0 - 0.2, y1, x0 + width + 0.2, y1 + DOOR_KEEP_OUT));
    }

    /// Cuts a door of `width` into the vertical wall band `x0..x1` at `y0`, keeping its
    /// swing areas free in the rooms `left` and `right`.
    pub(crate) fn add_door_vertical(&mut self, y0: f64, width: f64, x0: f64, x1: f64, left: usize, right: usize) {
        self.doors.push(Rect::new(x0, y0, x1, y0 + width));
        self.rooms[left].keep_out.push(Rect::new(x0 - DOOR_KEEP_OUT, y0 - 0.2, x0, y0 + width + 0.2));
        self.rooms[right].keep_out.push(Rect::new(x1, y0 - 0.2, x1 + DOOR_KEEP_OUT, y0 + width + 0.2));
    }

    /// In a corridor a door needs less swing area than in a room (doors open into rooms), and
    /// a full 1.1 m keep-out would forbid a cupboard on the opposite wall of a 1.5 m corridor.
    /// 0.8 m keeps the door's front free; a cupboard opposite still leaves ≥ 1.05 m.
    pub(crate) fn narrow_corridor_keep_outs(&mut self, corridor: usize) {
        let c = self.rooms[corridor].interior;
        for k in &mut self.rooms[corridor].keep_out {
            *k = if (k.y0 - c.y0).abs() < 1e-6 {
                Rect::new(k.x0, k.y0, k.x1, k.y0 + CORRIDOR_KEEP_OUT)
            } else if (k.y1 - c.y1).abs() < 1e-6 {
                Rect::new(k.x0, k.y1 - CORRIDOR_KEEP_OUT, k.x1, k.y1)
            } else if (k.x0 - c.x0).abs() < 1e-6 {
                Rect::new(k.x0, k.y0, k.x0 + CORRIDOR_KEEP_OUT, k.y1)
            } else {
                Rect::new(k.x1 - CORRIDOR_KEEP_OUT, k.y0, k.x1, k.y1)
            };
        }
    }

    /// A plan of just the outline and its exterior walls.
    pub(crate) fn with_outline(width: f64, depth: f64) -> Plan {
        let t = EXTERIOR_WALL;
        Plan {
            outline: Rect::new(0.0, 0.0, width, depth),
            walls: vec![
                Rect::new(0.0, 0.0, width, t),
                Rect::new(0.0, depth - t, width, depth),
                Rect::new(0.0, 0.0, t, depth),
                Rect::new(width - t, 0.0, width, depth),
            ],
            doors: Vec::new(),
            rooms: Vec::new(),
        }
    }
}

/// Rounds to the map grid so that walls and doors cover whole cells.
pub(crate) fn snap(v: f64) -> f64 {
    (v / RESOLUTION).round() * RESOLUTION
}

/// Nominal interior width range of each room kind along the corridor, metres.
fn width_range(kind: RoomKind) -> (f64, f64) {
    match kind {
        RoomKind::Office => (3.0, 4.0),
        RoomKind::Kitchen => (3.6, 4.6),
        RoomKind::Meeting => (4.2, 5.2),
        RoomKind::Restroom => (2.2, 2.8),
        RoomKind::Storage => (2.2, 2.8),
        RoomKind::Bedroom => (3.4, 4.4),
        RoomKind::Study => (2.8, 3.4),
        RoomKind::Bathroom => (2.6, 3.2),
        RoomKind::Wc => (1.8, 2.2),
        RoomKind::Living => (5.0, 6.0),
        RoomKind::OpenOffice | RoomKind::Corridor => (4.0, 6.0),
    }
}

/// The narrowest interior a room may be squeezed to: a door plus its frame must fit.
const MIN_ROOM_WIDTH: f64 = 1.7;

/// Rooms that every floor of a kind gets, and the kind that fills the remaining length.
fn programme(kind: FloorKind, has_end_room: bool, rng: &mut ChaCha8Rng) -> (Vec<RoomKind>, Vec<RoomKind>) {
    match kind {
        FloorKind::Office => {
            let mut req = vec![RoomKind::Kitchen, RoomKind::Restroom];
            if !has_end_room || rng.random_bool(0.5) {
                req.push(RoomKind::Meeting);
            }
            if rng.random_bool(0.4) {
                req.push(RoomKind::Storage);
            }
            (req, vec![RoomKind::Office])
        }
        FloorKind::Home => {
            let mut req = vec![RoomKind::Kitchen, RoomKind::Bathroom, RoomKind::Bedroom, RoomKind::Bedroom];
            if rng.random_bool(0.9) {
                req.push(RoomKind::Wc);
            }
            if rng.random_bool(0.6) {
                req.push(RoomKind::Study);
            }
            if !has_end_room {
                req.push(RoomKind::Living);
            }
            (req, vec![RoomKind::Study, RoomKind::Bedroom])
        }
    }
}

/// The drawn dimensions of a plan, and the wall bands they put the rows and corridor in.
///
/// Kept together because every later phase (the end room, the rows, the doors) reads
/// them; they are drawn first, in a fixed order, and every floor depends on that order of
/// draws.
struct PlanDims {
    width: f64,
    depth: f64,
    has_end: bool,
    /// Where the two rows and the corridor start and end along x.
    row_x0: f64,
    row_x1: f64,
    /// The y bands (interior) of the bottom row, the corridor and the top row.
    y_bottom: (f64, f64),
    y_corr: (f64, f64),
    y_top: (f64, f64),
}

impl PlanDims {
    /// Draws the depths, the corridor width, the area and the end room, in this order.
    fn draw(kind: FloorKind, rng: &mut ChaCha8Rng) -> PlanDims {
        let (te, ti) = (EXTERIOR_WALL, INTERIOR_WALL);
        let depth_bottom = snap(rng.random_range(3.5..4.4));
        let depth_top = snap(rng.random_range(3.5..4.4));
        let corridor = snap(rng.random_range(1.5..1.9));
        let depth = te + depth_bottom + ti + corridor + ti + depth_top + te;
        let area = rng.random_range(130.0..148.0);
        let width = snap(area / depth);
        let has_end = match kind {
            FloorKind::Office => rng.random_bool(0.5),
            FloorKind::Home => rng.random_bool(0.8),
        };
        let end_width = if has_end { snap(rng.random_range(4.2..5.4)) } else { 0.0 };

        // The rows end at the end room's wall, or at the exterior wall.
        let row_x0 = te;
        let row_x1 = if has_end { width - te - end_width - ti } else { width - te };
        let y_bottom = (te, te + depth_bottom);
        let y_corr = (y_bottom.1 + ti, y_bottom.1 + ti + corridor);
        let y_top = (y_corr.1 + ti, depth - te);
        PlanDims { width, depth, has_end, row_x0, row_x1, y_bottom, y_corr, y_top }
    }
}

/// A row of rooms along the corridor: each room's kind and nominal (unscaled) width.
type Row = Vec<(RoomKind, f64)>;

/// Sum of the nominal widths of a row.
fn row_sum(r: &Row) -> f64 {
    r.iter().map(|(_, w)| w).sum::<f64>()
}

/// A random double-loaded-corridor plan of 130–148 m² (walls included), or `None` when the
/// drawn room widths do not fit the rows (the caller draws again).
pub(crate) fn random_plan(kind: FloorKind, rng: &mut ChaCha8Rng) -> Option<Plan> {
    let dims = PlanDims::draw(kind, rng);
    let mut plan = Plan::with_outline(dims.width, dims.depth);
    let corridor_idx = add_corridor_and_end_room(&mut plan, kind, &dims);
    let rows = draw_rows(kind, &dims, rng);
    lay_out_rows(&mut plan, &rows, &dims, corridor_idx, rng)?;
    plan.narrow_corridor_keep_outs(corridor_idx);
    if rng.random_bool(0.5) {
        plan.mirror_x();
    }
    Some(plan)
}

/// Adds the corridor with its two long walls and, if drawn, the end room with its wall and
/// its wide door onto the corridor. Draws nothing; returns the corridor's room index.
fn add_corridor_and_end_room(plan: &mut Plan, kind: FloorKind, dims: &PlanDims) -> usize {
    let (te, ti) = (EXTERIOR_WALL, INTERIOR_WALL);
    let PlanDims { width, depth, row_x0, row_x1, y_bottom, y_corr, y_top, .. } = *dims;
    let corridor_name = if kind == FloorKind::Home { "hallway" } else { "corridor" };
    let corridor_idx = plan.add_room(corridor_name, RoomKind::Corridor, Rect::new(row_x0, y_corr.0, row_x1, y_corr.1));
    plan.walls.push(Rect::new(row_x0, y_bottom.1, row_x1, y_corr.0));
    plan.walls.push(Rect::new(row_x0, y_corr.1, row_x1, y_top.0));
    if dims.has_end {
        plan.walls.push(Rect::new(row_x1, te, row_x1 + ti, depth - te));
        let name = if kind == FloorKind::Home { "living_room" } else { "open_office" };
        let end_kind = if kind == FloorKind::Home { RoomKind::Living } else { RoomKind::OpenOffice };
        let end_idx = plan.add_room(name, end_kind, Rect::new(row_x1 + ti, te, width - te, depth - te));
        let door_y = snap((y_corr.0 + y_corr.1 - END_DOOR_WIDTH) / 2.0);
        plan.add_door_vertical(door_y, END_DOOR_WIDTH, row_x1, row_x1 + ti, corridor_idx, end_idx);
    }
    corridor_idx
}

/// Room kinds and nominal widths for the two rows: required rooms go to the shorter row,
/// fillers top each row up until the next one would overhang it by more than 30 %.
fn draw_rows(kind: FloorKind, dims: &PlanDims, rng: &mut ChaCha8Rng) -> [Row; 2] {
    let (required, fillers) = programme(kind, dims.has_end, rng);
    let mut required = required;
    required.shuffle(rng);
    let row_len = dims.row_x1 - dims.row_x0;
    let mut rows: [Row; 2] = [Vec::new(), Vec::new()];
    for k in required {
        let (lo, hi) = width_range(k);
        let w = rng.random_range(lo..hi);
        let i = if row_sum(&rows[0]) <= row_sum(&rows[1]) { 0 } else { 1 };
        rows[i].push((k, w));
    }
    let mut filler_i = 0;
    for row in &mut rows {
        loop {
            let k = fillers[filler_i % fillers.len()];
            let (lo, hi) = width_range(k);
            let w = rng.random_range(lo..hi);
            if row_len - row_sum(row) < 0.7 * w {
                break;
            }
            row.push((k, w));
            filler_i += 1;
        }
        row.shuffle(rng);
    }
    rows
}

/// Scales each row to the corridor's length and adds its rooms, dividing walls and doors
/// (bottom row first, left to right). `None` when a row would be stretched or squeezed too
/// far or a room would be too narrow for its door; the draws made until then stay consumed.
fn lay_out_rows(
    plan: &mut Plan,
    rows: &[Row; 2],
    dims: &PlanDims,
    corridor_idx: usize,
    rng: &mut ChaCha8Rng,
) -> Option<()> {
    let ti = INTERIOR_WALL;
    let row_len = dims.row_x1 - dims.row_x0;
    // Name the rooms: kinds that occur more than once (or may) are numbered.
    let mut counts = std::collections::HashMap::new();
    for row in rows {
        for (k, _) in row {
            *counts.entry(*k).or_insert(0usize) += 1;
        }
    }
    let mut seen = std::collections::HashMap::new();
    for (ri, row) in rows.iter().enumerate() {
        let scale = row_len / row_sum(row);
        if !(0.8..=1.3).contains(&scale) {
            return None;
        }
        let (y0, y1) = if ri == 0 { dims.y_bottom } else { dims.y_top };
        let mut x = dims.row_x0;
        for (i, (k, w)) in row.iter().enumerate() {
            let last = i + 1 == row.len();
            // Dividers are centred on the boundary between two rooms.
            let right = if last { dims.row_x1 } else { snap(x + w * scale + ti / 2.0) - ti / 2.0 };
            let interior = Rect::new(x, y0, right, y1);
            if interior.width() < MIN_ROOM_WIDTH {
                return None;
            }
            if !last {
                plan.walls.push(Rect::new(right, y0, right + ti, y1));
            }
            let n = seen.entry(*k).or_insert(0usize);
            *n += 1;
            let numbered = counts[k] > 1 || matches!(k, RoomKind::Office | RoomKind::Bedroom);
            let base = room_base_name(*k);
            let name = if numbered { format!("{base}_{n}") } else { base.to_string() };
            let idx = plan.add_room(&name, *k, interior);
            add_row_door(plan, interior, ri == 0, idx, corridor_idx, rng);
            x = right + ti;
        }
    }
    Some(())
}

/// Draws where the door of a row room goes and cuts it into the wall between the room and
/// the corridor (above the room for the bottom row, below it for the top row).
fn add_row_door(
    plan: &mut Plan,
    interior: Rect,
    bottom_row: bool,
    idx: usize,
    corridor_idx: usize,
    rng: &mut ChaCha8Rng,
) {
    let ti = INTERIOR_WALL;
    let (y0, y1) = (interior.y0, interior.y1);
    // Doors sit near a corner, which leaves the long walls free for furniture.
    let slack = interior.width() - DOOR_WIDTH;
    let inset = snap(rng.random_range(0.15..0.5f64.min(slack - 0.15).max(0.16)));
    let door_x = if rng.random_bool(0.5) { interior.x0 + inset } else { interior.x1 - inset - DOOR_WIDTH };
    if bottom_row {
        plan.add_door_horizontal(door_x, DOOR_WIDTH, y1, y1 + ti, idx, corridor_idx);
    } else {
        plan.add_door_horizontal(door_x, DOOR_WIDTH, y0 - ti, y0, corridor_idx, idx);
    }
}

pub(crate) fn room_base_name(kind: RoomKind) -> &'static str {
    match kind {
        RoomKind::Corridor => "corridor",
        RoomKind::Office => "office",
        RoomKind::OpenOffice => "open_office",
        RoomKind::Meeting => "meeting_room",
        RoomKind::Kitchen => "kitchen",
        RoomKind::Restroom => "restroom",
        RoomKind::Storage => "storage",
        RoomKind::Living => "living_room",
        RoomKind::Bedroom => "bedroom",
        RoomKind::Study => "study",
        RoomKind::Bathroom => "bathroom",
        RoomKind::Wc => "wc",
    }
}
