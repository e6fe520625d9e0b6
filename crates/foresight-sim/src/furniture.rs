//! Furniture groups of the paper's object classes, and placing them in rooms.
//!
//! A group (a desk with chair, laptop and cup; a kitchen counter with refrigerator and
//! microwave...) is one activity region by construction: its objects overlap, so the first
//! stage of region identification (docs/method.md §1) merges them. Groups are placed against a
//! wall, facing into the room, with clearance in front so that the region's goal cell (the
//! free cell nearest its centre, docs/method.md §8) lies right in front of it.
//!
//! The paper's floors have about 19 regions for 64 objects. Region identification merges
//! regions whose centres are less than 2.0 m apart, so distinct groups keep their centres
//! [`MIN_GROUP_SPACING`] apart, across walls too (the merge is Euclidean). Groups that are
//! meant to be one region (bathtub, toilet and washbasin of one bathroom) share a cluster;
//! the spacing then applies to the cluster's bounding-box centre.

use super::layout::{Plan, Rect};
use super::raster;
use super::{FloorKind, GeneratedFloor, RoomKind, MAX_OBJECTS};
use foresight_core::geometry::Footprint;
use foresight_core::objects::SemanticObject;
use nalgebra::Point2;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{FRAC_PI_2, PI};

/// Minimum distance between the centres of two clusters, metres. Above the 2.0 m merge
/// distance with a margin, so that two groups stay two regions.
pub(crate) const MIN_GROUP_SPACING: f64 = 2.05;
/// Random positions tried per group before the group is left out.
const PLACEMENT_ATTEMPTS: usize = 80;

/// One object of a group template, in the group's local frame: x along the wall, y into
/// the room, origin on the wall surface at the middle of the group.
#[derive(Debug, Clone)]
pub(crate) struct Item {
    /// Id suffix; empty for the group's main object.
    pub suffix: String,
    pub class: &'static str,
    pub x: f64,
    pub y: f64,
    pub yaw: f64,
    pub width: f64,
    pub depth: f64,
    pub z: (f64, f64),
    /// Drawn as occupied into the map.
    pub solid: bool,
}

/// A furniture group ready to be placed.
#[derive(Debug, Clone)]
pub(crate) struct Template {
    /// Base of the ids: `{room}_{name}_{n}{suffix}`.
    pub name: &'static str,
    pub items: Vec<Item>,
    /// Half the group's extent along the wall.
    pub half_len: f64,
    /// The group's extent into the room (chairs included).
    pub depth: f64,
    /// Free space kept in front of the group.
    pub clear: f64,
    /// The group stands [`WALKWAY`] from its wall. The 0.3 m channel that inflation leaves
    /// behind it must open into the room at one end, or it is a pocket nobody can reach;
    /// so one end keeps [`END_GAP`] free.
    pub open_end: bool,
}

/// Free space beside one end of a free-standing group: 0.6 m closes under inflation.
const END_GAP: f64 = 0.8;

/// An axis-aligned item at local `(x, y)` of size `(width, depth)`.
fn item(suffix: &str, class: &'static str, at: (f64, f64), size: (f64, f64), z: (f64, f64), solid: bool) -> Item {
    Item { suffix: suffix.to_string(), class, x: at.0, y: at.1, yaw: 0.0, width: size.0, depth: size.1, z, solid }
}

/// Heights (metres) of the surfaces small objects stand on; a cup's z-range starts where
/// its support ends, so the optional z test of region identification merges them.
const TABLE_H: f64 = 0.75;
const COUNTER_H: f64 = 0.9;

fn cup(suffix: &str, x: f64, y: f64, base: f64, rng: &mut ChaCha8Rng) -> Item {
    let mut it = item(suffix, "cup", (x, y), (0.08, 0.08), (base, base + 0.1), false);
    it.yaw = rng.random_range(-PI..PI);
    it
}
fn bottle(suffix: &str, x: f64, y: f64, base: f64) -> Item {
    item(suffix, "bottle", (x, y), (0.07, 0.07), (base, base + 0.25), false)
}
fn laptop(suffix: &str, x: f64, y: f64, base: f64, rng: &mut ChaCha8Rng) -> Item {
    let mut it = item(suffix, "laptop", (x, y), (0.34, 0.24), (base, base + 0.02), false);
    it.yaw = rng.random_range(-0.3..0.3);
    it
}
/// A chair pushed 0.1 m under the edge of its table, so that their footprints overlap.
fn chair(suffix: &str, x: f64, y: f64, facing: f64, rng: &mut ChaCha8Rng) -> Item {
    let mut it = item(suffix, "chair", (x, y), (0.48, 0.48), (0.0, 0.9), false);
    it.yaw = facing + rng.random_range(-0.25..0.25);
    it
}

/// A desk (class `table`, as in the paper's class list) with chair, laptop and cup.
pub(crate) fn desk(rng: &mut ChaCha8Rng) -> Template {
    let w = rng.random_range(1.2..1.6);
    let d = rng.random_range(0.65..0.8);
    let mut items = vec![
        item("", "table", (0.0, d / 2.0), (w, d), (0.0, TABLE_H), true),
        chair("_chair", rng.random_range(-0.2..0.2), d + 0.14, -FRAC_PI_2, rng),
        laptop("_laptop", rng.random_range(-0.3..0.1), d * 0.45, TABLE_H, rng),
        cup("_cup", w / 2.0 - 0.15, 0.18, TABLE_H, rng),
    ];
    if rng.random_bool(0.35) {
        items.push(bottle("_bottle", -(w / 2.0 - 0.12), 0.15, TABLE_H));
    }
    mirror_randomly(&mut items, rng);
    Template { name: "desk", items, half_len: w / 2.0, depth: d + 0.4, clear: 0.45, open_end: false }
}

/// Two desks face to face, free-standing [`WALKWAY`] from the wall: the desk islands of
/// open-plan offices. One region (the desks touch), eight or nine objects.
pub(crate) fn desk_pair(rng: &mut ChaCha8Rng) -> Template {
    let w = rng.random_range(1.2..1.6);
    let d = rng.random_range(0.7..0.8);
    let g = WALKWAY;
    let mut items = Vec::new();
    for (k, (cy, chair_y, facing)) in
        [(g + d / 2.0, g - 0.14, FRAC_PI_2), (g + 1.5 * d - 0.01, g + 2.0 * d + 0.13, -FRAC_PI_2)]
            .into_iter()
            .enumerate()
    {
        let n = k + 1;
        let suffix = if n == 1 { String::new() } else { format!("_{n}") };
        items.push(item(&suffix, "table", (0.0, cy), (w, d), (0.0, TABLE_H), true));
        items.push(chair(&format!("_chair_{n}"), rng.random_range(-0.2..0.2), chair_y, facing, rng));
        items.push(laptop(&format!("_laptop_{n}"), rng.random_range(-0.3..0.3), cy, TABLE_H, rng));
        items.push(cup(&format!("_cup_{n}"), (w / 2.0 - 0.15) * if n == 1 { 1.0 } else { -1.0 }, cy, TABLE_H, rng));
    }
    if rng.random_bool(0.5) {
        items.push(bottle("_bottle", 0.0, g + d - 0.1, TABLE_H));
    }
    Template { name: "desk", items, half_len: w / 2.0, depth: g + 2.0 * d + 0.38, clear: 0.45, open_end: true }
}

/// A kitchen counter (class `cupboard`) with refrigerator at one end and microwave on top.
pub(crate) fn counter(rng: &mut ChaCha8Rng) -> Template {
    let len = rng.random_range(1.6..2.4);
    let fridge = 0.7;
    // Counter from x = 0 to len, refrigerator overlapping its end by 1 cm so that the two
    // footprints touch (one region by overlap).
    let total = len + fridge - 0.01;
    let ox = -total / 2.0;
    let mut items = vec![
        item("", "cupboard", (ox + len / 2.0, 0.3), (len, 0.6), (0.0, COUNTER_H), true),
        item(
            "_refrigerator",
            "refrigerator",
            (ox + len - 0.01 + fridge / 2.0, 0.35),
            (fridge, fridge),
            (0.0, 1.8),
            true,
        ),
        item(
            "_microwave",
            "microwave",
            (ox + rng.random_range(0.35..len * 0.5), 0.25),
            (0.5, 0.36),
            (COUNTER_H, 1.2),
            false,
        ),
    ];
    if rng.random_bool(0.9) {
        items.push(cup("_cup_1", ox + len - 0.25, 0.3, COUNTER_H, rng));
    }
    if rng.random_bool(0.4) {
        items.push(cup("_cup_2", ox + len - 0.12, 0.4, COUNTER_H, rng));
    }
    if rng.random_bool(0.5) {
        items.push(bottle("_bottle", ox + len - 0.45, 0.2, COUNTER_H));
    }
    mirror_randomly(&mut items, rng);
    Template { name: "counter", items, half_len: total / 2.0, depth: 0.7, clear: 0.7, open_end: false }
}

/// A table with chairs, cups and bottles. With `gap` the table stands [`WALKWAY`] from the
/// wall with chairs on both long sides, otherwise against the wall with chairs on three.
pub(crate) fn dining(rng: &mut ChaCha8Rng, chairs: usize, cups: usize, bottles: usize, gap: bool) -> Template {
    let w = rng.random_range(1.2..1.6);
    let d = rng.random_range(0.8..0.9);
    let g = if gap { WALKWAY } else { 0.0 };
    let mut items = vec![item("", "table", (0.0, g + d / 2.0), (w, d), (0.0, TABLE_H), true)];
    let mut spots: Vec<(f64, f64, f64)> =
        vec![(-w / 4.0, g + d + 0.14, -FRAC_PI_2), (w / 4.0, g + d + 0.14, -FRAC_PI_2)];
    if gap {
        spots.push((-w / 4.0, g - 0.14, FRAC_PI_2));
        spots.push((w / 4.0, g - 0.14, FRAC_PI_2));
    } else {
        spots.push((-(w / 2.0 + 0.14), d / 2.0, 0.0));
        spots.push((w / 2.0 + 0.14, d / 2.0, PI));
    }
    for (i, &(x, y, f)) in spots.iter().take(chairs).enumerate() {
        items.push(chair(&format!("_chair_{}", i + 1), x, y, f, rng));
    }
    let table_spots = [(-0.3, 0.25), (0.3, -0.2), (0.0, 0.1), (-0.45, -0.25), (0.45, 0.25)];
    let mut k = 0;
    for i in 0..cups {
        let (sx, sy) = table_spots[k % table_spots.len()];
        k += 1;
        items.push(cup(&format!("_cup_{}", i + 1), sx * w / 1.4, g + d / 2.0 + sy * d / 0.9, TABLE_H, rng));
    }
    for i in 0..bottles {
        let (sx, sy) = table_spots[k % table_spots.len()];
        k += 1;
        items.push(bottle(&format!("_bottle_{}", i + 1), sx * w / 1.4, g + d / 2.0 + sy * d / 0.9, TABLE_H));
    }
    let half_len = if !gap && chairs > 2 { w / 2.0 + 0.38 } else { w / 2.0 };
    Template { name: "table", items, half_len, depth: g + d + 0.38, clear: 0.6, open_end: gap }
}

/// Distance of a free-standing table from the wall behind it. A narrower gap (say 0.6 m,
/// just the chairs) is closed by the 0.30 m inflation on both sides, and where it meets a
/// perpendicular wall it leaves a pocket of free cells that nobody can reach; at 0.9 m a
/// 0.3 m channel stays open behind the chairs.
const WALKWAY: f64 = 0.9;

/// A meeting table with chairs along both long sides, laptops, cups and bottles.
pub(crate) fn meeting(rng: &mut ChaCha8Rng) -> Template {
    let w = rng.random_range(2.0..2.6);
    let d = rng.random_range(1.0..1.2);
    let g = WALKWAY;
    let cy = g + d / 2.0;
    let mut items = vec![item("", "table", (0.0, cy), (w, d), (0.0, TABLE_H), true)];
    let mut n = 0;
    for &x in &[-w / 3.0, 0.0, w / 3.0] {
        for &(y, f) in &[(g + d + 0.14, -FRAC_PI_2), (g - 0.14, FRAC_PI_2)] {
            n += 1;
            items.push(chair(&format!("_chair_{n}"), x, y, f, rng));
        }
    }
    let end_chair = rng.random_bool(0.5);
    if end_chair {
        n += 1;
        items.push(chair(&format!("_chair_{n}"), w / 2.0 + 0.14, cy, PI, rng));
    }
    let spots = [(-w / 3.0, 0.25), (w / 3.0, -0.25), (0.0, 0.25), (-w / 3.0, -0.25), (w / 3.0, 0.25), (0.0, -0.25)];
    let laptops = rng.random_range(1..=3);
    let cups = rng.random_range(1..=3);
    let bottles = rng.random_range(1..=2);
    let mut k = 0;
    for i in 0..laptops {
        let (x, y) = spots[k];
        k += 1;
        items.push(laptop(&format!("_laptop_{}", i + 1), x, cy + y, TABLE_H, rng));
    }
    for i in 0..cups {
        let (x, y) = spots[k];
        k += 1;
        items.push(cup(&format!("_cup_{}", i + 1), x + 0.25, cy + y, TABLE_H, rng));
    }
    for (i, &(x, y)) in spots.iter().take(bottles).enumerate() {
        items.push(bottle(&format!("_bottle_{}", i + 1), x - 0.25, cy + y * 0.5, TABLE_H));
    }
    let half_len = if end_chair { w / 2.0 + 0.38 } else { w / 2.0 };
    Template { name: "table", items, half_len, depth: g + d + 0.38, clear: 0.6, open_end: true }
}

/// A bed, head against the wall, with one or two nightstands (class `cupboard`).
pub(crate) fn bed(rng: &mut ChaCha8Rng, double: bool) -> Template {
    let bw = if double { rng.random_range(1.4..1.8) } else { rng.random_range(0.9..1.0) };
    let len = 2.0;
    let ns = 0.45;
    let mut items = vec![item("", "bed", (0.0, len / 2.0), (bw, len), (0.0, 0.55), true)];
    let sides: &[f64] = if double { &[-1.0, 1.0] } else { &[1.0] };
    for (i, s) in sides.iter().enumerate() {
        // Nightstands overlap the bed's side by 1 cm: one region by overlap.
        let x = s * (bw / 2.0 + ns / 2.0 - 0.01);
        items.push(item(&format!("_nightstand_{}", i + 1), "cupboard", (x, 0.2), (ns, 0.4), (0.0, 0.55), true));
        if i == 0 && rng.random_bool(0.7) {
            items.push(cup("_cup", x, 0.2, 0.55, rng));
        }
        if i == 1 && rng.random_bool(0.4) {
            items.push(bottle("_bottle", x, 0.25, 0.55));
        }
    }
    let half_len = bw / 2.0 + ns - 0.01;
    let mut t = Template { name: "bed", items, half_len, depth: len, clear: 0.5, open_end: false };
    if !double {
        mirror_randomly(&mut t.items, rng);
    }
    t
}

pub(crate) fn wardrobe(rng: &mut ChaCha8Rng) -> Template {
    let w = rng.random_range(1.0..1.8);
    Template {
        name: "wardrobe",
        items: vec![item("", "wardrobe", (0.0, 0.3), (w, 0.6), (0.0, 2.0), true)],
        half_len: w / 2.0,
        depth: 0.6,
        clear: 0.6,
        open_end: false,
    }
}

pub(crate) fn cupboard(rng: &mut ChaCha8Rng) -> Template {
    let w = rng.random_range(0.8..1.2);
    Template {
        name: "cupboard",
        items: vec![item("", "cupboard", (0.0, 0.225), (w, 0.45), (0.0, 1.1), true)],
        half_len: w / 2.0,
        depth: 0.45,
        clear: 0.55,
        open_end: false,
    }
}

/// A sofa with a coffee table in front (one region: their centres are < 2 m apart).
pub(crate) fn sofa(rng: &mut ChaCha8Rng) -> Template {
    let w = rng.random_range(1.8..2.4);
    let tw = rng.random_range(1.0..1.2);
    let ty = 0.9 + 0.45 + 0.275;
    let mut items = vec![
        item("", "sofa", (0.0, 0.45), (w, 0.9), (0.0, 0.85), true),
        item("_table", "table", (0.0, ty), (tw, 0.55), (0.0, 0.45), true),
    ];
    if rng.random_bool(0.8) {
        items.push(cup("_cup", 0.25, ty, 0.45, rng));
    }
    if rng.random_bool(0.4) {
        items.push(bottle("_bottle", -0.3, ty + 0.1, 0.45));
    }
    if rng.random_bool(0.3) {
        items.push(laptop("_laptop", -0.1, ty - 0.05, 0.45, rng));
    }
    Template { name: "sofa", items, half_len: w / 2.0, depth: 0.9 + 0.45 + 0.55, clear: 0.6, open_end: false }
}

/// A toilet with a wall-mounted basin beside it (`handbasin` in WCs, `washbasin` in
/// bathrooms, the paper's two basin classes).
pub(crate) fn toilet(rng: &mut ChaCha8Rng, basin: &'static str) -> Template {
    let bx = rng.random_range(0.75..0.9);
    // Toilet at x = 0, basin at bx, centred together; the basin overlaps nothing, but its
    // centre is < 2 m from the toilet's, so the two merge into one region.
    let ox = -bx / 2.0;
    let (bw, bd) = if basin == "washbasin" { (0.6, 0.45) } else { (0.45, 0.35) };
    let mut items = vec![
        item("", "toilet", (ox, 0.33), (0.4, 0.65), (0.0, 0.45), true),
        item(&format!("_{basin}"), basin, (ox + bx, bd / 2.0), (bw, bd), (0.7, 0.9), false),
    ];
    if rng.random_bool(0.5) {
        // A toothbrush cup on the basin's rim.
        items.push(cup("_cup", ox + bx + bw / 2.0 - 0.06, 0.06, 0.9, rng));
    }
    mirror_randomly(&mut items, rng);
    Template { name: "toilet", items, half_len: bx / 2.0 + 0.3, depth: 0.65, clear: 0.6, open_end: false }
}

pub(crate) fn bathtub(rng: &mut ChaCha8Rng) -> Template {
    let w = rng.random_range(1.6..1.8);
    Template {
        name: "bathtub",
        items: vec![item("", "bathtub", (0.0, 0.375), (w, 0.75), (0.0, 0.6), true)],
        half_len: w / 2.0,
        depth: 0.75,
        clear: 0.6,
        open_end: false,
    }
}

/// Left-right mirror of a group (refrigerator left or right of the counter...), for variety.
fn mirror_randomly(items: &mut [Item], rng: &mut ChaCha8Rng) {
    if rng.random_bool(0.5) {
        for it in items {
            it.x = -it.x;
            // A rectangle rotated by π is the same footprint, so axis-aligned items keep 0.
            if it.yaw != 0.0 {
                it.yaw = PI - it.yaw;
            }
        }
    }
}

/// The wall a group stands against, seen from inside the room.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Side {
    South,
    North,
    West,
    East,
}

impl Side {
    pub const ALL: [Side; 4] = [Side::South, Side::North, Side::West, Side::East];
    /// (cos φ, sin φ, φ) of the rotation taking the local frame (y into the room) to the map
    /// frame; exact, so that axis-aligned furniture stays exactly axis-aligned.
    fn rotation(self) -> (f64, f64, f64) {
        match self {
            Side::South => (1.0, 0.0, 0.0),
            Side::North => (-1.0, 0.0, PI),
            Side::West => (0.0, -1.0, -FRAC_PI_2),
            Side::East => (0.0, 1.0, FRAC_PI_2),
        }
    }
}

/// A placed group.
#[derive(Debug, Clone)]
struct Placed {
    solid: Rect,
    /// Free space the group needs: in front, and the open end of a free-standing group.
    clear: Vec<Rect>,
}

/// Places groups into a plan's rooms and collects the objects and obstacles.
#[derive(Debug, Default)]
pub(crate) struct Furnisher {
    placed: Vec<Placed>,
    /// Bounding box of each cluster's footprints (what region identification measures).
    clusters: Vec<Rect>,
    pub objects: Vec<SemanticObject>,
    /// Occupied rectangles to draw into the map.
    pub obstacles: Vec<Rect>,
    /// Groups placed so far per `(room, template name)`, for the ids.
    counts: std::collections::HashMap<(usize, &'static str), usize>,
}

/// One object of a posed group: id suffix, class, footprint, z-range, solid, map-frame box.
type PosedObject = (String, &'static str, Footprint, (f64, f64), bool, Rect);

/// A group's objects and rectangles in the map frame.
struct Posed {
    objects: Vec<PosedObject>,
    solid: Rect,
    clear: Rect,
    /// The strips beside the two ends, for [`Template::open_end`].
    ends: [Rect; 2],
    bbox: Rect,
}

fn pose(t: &Template, side: Side, anchor: [f64; 2]) -> Posed {
    let (c, s, phi) = side.rotation();
    let tf = |x: f64, y: f64| [anchor[0] + c * x - s * y, anchor[1] + s * x + c * y];
    let rect = |x0: f64, y0: f64, x1: f64, y1: f64| {
        let a = tf(x0, y0);
        let b = tf(x1, y1);
        Rect::new(a[0], a[1], b[0], b[1])
    };
    let mut bbox: Option<Rect> = None;
    let mut objects = Vec::new();
    for it in &t.items {
        let p = tf(it.x, it.y);
        let yaw = foresight_core::geometry::wrap_angle(phi + it.yaw);
        let fp = Footprint { center: Point2::new(p[0], p[1]), yaw, width: it.width, depth: it.depth };
        // Solid items are axis-aligned in the local frame (yaw 0), so their map-frame box is
        // exact; small items use the footprint's bounding box.
        let r = if it.solid && it.yaw == 0.0 {
            rect(it.x - it.width / 2.0, it.y - it.depth / 2.0, it.x + it.width / 2.0, it.y + it.depth / 2.0)
        } else {
            let a = fp.aabb();
            Rect::new(a.min.x, a.min.y, a.max.x, a.max.y)
        };
        bbox = Some(bbox.map_or(r, |b| b.union(&r)));
        objects.push((it.suffix.clone(), it.class, fp, it.z, it.solid, r));
    }
    Posed {
        objects,
        solid: rect(-t.half_len, 0.0, t.half_len, t.depth),
        clear: rect(-t.half_len, t.depth, t.half_len, t.depth + t.clear),
        ends: [
            rect(-t.half_len - END_GAP, 0.0, -t.half_len, t.depth),
            rect(t.half_len, 0.0, t.half_len + END_GAP, t.depth),
        ],
        bbox: bbox.unwrap_or(Rect::new(anchor[0], anchor[1], anchor[0], anchor[1])),
    }
}

impl Furnisher {
    /// Tries random wall positions in room `room` until the group fits; joins cluster
    /// `join` if given (one region with an earlier group), else starts a new cluster.
    /// Returns the cluster, or `None` when the group did not fit and was left out.
    pub fn place_random(
        &mut self,
        plan: &Plan,
        room: usize,
        t: &Template,
        join: Option<usize>,
        rng: &mut ChaCha8Rng,
    ) -> Option<usize> {
        if self.objects.len() + t.items.len() > MAX_OBJECTS {
            return None;
        }
        let r = plan.rooms[room].interior;
        for _ in 0..PLACEMENT_ATTEMPTS {
            let side = Side::ALL[rng.random_range(0..4)];
            let (lo, hi, fixed) = match side {
                Side::South => (r.x0, r.x1, r.y0),
                Side::North => (r.x0, r.x1, r.y1),
                Side::West => (r.y0, r.y1, r.x0),
                Side::East => (r.y0, r.y1, r.x1),
            };
            if hi - lo <= 2.0 * t.half_len {
                continue;
            }
            let along = rng.random_range(lo + t.half_len..hi - t.half_len);
            let anchor = match side {
                Side::South | Side::North => [along, fixed],
                Side::West | Side::East => [fixed, along],
            };
            if let Some(c) = self.place_at(plan, room, t, side, anchor, join) {
                return Some(c);
            }
        }
        None
    }

    /// Places the group with its wall-side middle at `anchor` against wall `side` of room
    /// `room`, if it fits there; see [`Furnisher::place_random`].
    pub fn place_at(
        &mut self,
        plan: &Plan,
        room: usize,
        t: &Template,
        side: Side,
        anchor: [f64; 2],
        join: Option<usize>,
    ) -> Option<usize> {
        let pr = &plan.rooms[room];
        let p = pose(t, side, anchor);
        if !pr.interior.contains(&p.solid) || !pr.interior.contains(&p.clear) {
            return None;
        }
        if pr.keep_out.iter().any(|k| k.intersects(&p.solid)) {
            return None;
        }
        let free_of_solids = |r: &Rect| self.placed.iter().all(|o| !o.solid.intersects(r));
        if !free_of_solids(&p.solid)
            || !free_of_solids(&p.clear)
            || self.placed.iter().any(|o| o.clear.iter().any(|c| c.intersects(&p.solid)))
        {
            return None;
        }
        let mut clear = vec![p.clear];
        if t.open_end {
            let end = p.ends.iter().find(|e| pr.interior.contains(e) && free_of_solids(e))?;
            clear.push(*end);
        }
        let cluster_box = match join {
            Some(c) => self.clusters[c].union(&p.bbox),
            None => p.bbox,
        };
        let cc = cluster_box.center();
        for (i, b) in self.clusters.iter().enumerate() {
            if Some(i) == join {
                continue;
            }
            let oc = b.center();
            if (cc[0] - oc[0]).hypot(cc[1] - oc[1]) < MIN_GROUP_SPACING {
                return None;
            }
        }
        let cluster = match join {
            Some(c) => {
                self.clusters[c] = cluster_box;
                c
            }
            None => {
                self.clusters.push(cluster_box);
                self.clusters.len() - 1
            }
        };
        let n = self.counts.entry((room, t.name)).or_insert(0);
        *n += 1;
        let base = format!("{}_{}_{}", pr.room.name, t.name, n);
        for (suffix, class, fp, z, solid, r) in p.objects {
            if solid {
                self.obstacles.push(r);
            }
            self.objects.push(SemanticObject {
                id: format!("{base}{suffix}"),
                class: class.to_string(),
                footprint: fp,
                z_range: Some(z),
            });
        }
        self.placed.push(Placed { solid: p.solid, clear });
        Some(cluster)
    }

    /// Draws the plan and the furniture into a floor.
    pub fn into_floor(self, plan: &Plan) -> GeneratedFloor {
        let mut floor = raster::draw_plan(plan, &self.obstacles);
        floor.objects = self.objects;
        floor
    }
}

/// Furnishes every room of a random plan according to its kind; `None` when a room did not
/// get the group that defines it (a bedroom without a bed), so the caller draws a new plan.
pub(crate) fn furnish_random(plan: &Plan, kind: FloorKind, rng: &mut ChaCha8Rng) -> Option<Furnisher> {
    let mut f = Furnisher::default();
    let mut complete = true;
    // Rooms with big groups first, so that the small ones fill the gaps; the corridor last.
    let mut order: Vec<usize> = (0..plan.rooms.len()).collect();
    order.sort_by_key(|&i| match plan.rooms[i].room.kind {
        RoomKind::Living | RoomKind::OpenOffice | RoomKind::Meeting | RoomKind::Kitchen => 0,
        RoomKind::Corridor => 2,
        _ => 1,
    });
    for room in order {
        // Each entry is tried once at random positions and left out if it does not fit, so
        // small rooms simply end up with fewer groups.
        let p = |rng: &mut ChaCha8Rng, prob: f64| rng.random_bool(prob);
        match plan.rooms[room].room.kind {
            RoomKind::Office => {
                complete &= f.place_random(plan, room, &desk(rng), None, rng).is_some();
                for _ in 0..2 {
                    f.place_random(plan, room, &desk(rng), None, rng);
                }
                for prob in [1.0, 0.6] {
                    if p(rng, prob) {
                        f.place_random(plan, room, &cupboard(rng), None, rng);
                    }
                }
            }
            RoomKind::OpenOffice => {
                for _ in 0..2 {
                    f.place_random(plan, room, &desk_pair(rng), None, rng);
                }
                for _ in 0..8 {
                    f.place_random(plan, room, &desk(rng), None, rng);
                }
                for _ in 0..3 {
                    f.place_random(plan, room, &cupboard(rng), None, rng);
                }
            }
            RoomKind::Meeting => {
                complete &= f.place_random(plan, room, &meeting(rng), None, rng).is_some();
                if p(rng, 0.8) {
                    f.place_random(plan, room, &cupboard(rng), None, rng);
                }
            }
            RoomKind::Kitchen => {
                complete &= f.place_random(plan, room, &counter(rng), None, rng).is_some();
                let (chairs, cups, bottles) = match kind {
                    FloorKind::Office => (4, rng.random_range(1..=3), rng.random_range(1..=2)),
                    FloorKind::Home => (4, rng.random_range(2..=3), rng.random_range(1..=2)),
                };
                let gap = p(rng, 0.5);
                let t = dining(rng, chairs, cups, bottles, gap);
                f.place_random(plan, room, &t, None, rng);
                for _ in 0..2 {
                    f.place_random(plan, room, &cupboard(rng), None, rng);
                }
            }
            RoomKind::Restroom | RoomKind::Wc => {
                complete &= f.place_random(plan, room, &toilet(rng, "handbasin"), None, rng).is_some();
            }
            RoomKind::Bathroom => {
                let c = f.place_random(plan, room, &toilet(rng, "washbasin"), None, rng);
                complete &= c.is_some() && f.place_random(plan, room, &bathtub(rng), c, rng).is_some();
                if p(rng, 0.8) {
                    f.place_random(plan, room, &cupboard(rng), None, rng);
                }
            }
            RoomKind::Storage => {
                let c = f.place_random(plan, room, &cupboard(rng), None, rng);
                f.place_random(plan, room, &cupboard(rng), c, rng);
            }
            RoomKind::Bedroom => {
                let double = p(rng, 0.5);
                complete &= f.place_random(plan, room, &bed(rng, double), None, rng).is_some();
                f.place_random(plan, room, &wardrobe(rng), None, rng);
                if p(rng, 0.9) {
                    f.place_random(plan, room, &desk(rng), None, rng);
                }
                f.place_random(plan, room, &cupboard(rng), None, rng);
            }
            RoomKind::Study => {
                complete &= f.place_random(plan, room, &desk(rng), None, rng).is_some();
                f.place_random(plan, room, &cupboard(rng), None, rng);
                if p(rng, 0.5) {
                    f.place_random(plan, room, &desk(rng), None, rng);
                }
            }
            RoomKind::Living => {
                complete &= f.place_random(plan, room, &sofa(rng), None, rng).is_some();
                let (cups, bottles, gap) = (rng.random_range(2..=3), rng.random_range(1..=2), p(rng, 0.7));
                let t = dining(rng, 4, cups, bottles, gap);
                f.place_random(plan, room, &t, None, rng);
                for prob in [1.0, 0.6] {
                    if p(rng, prob) {
                        f.place_random(plan, room, &desk(rng), None, rng);
                    }
                }
                for _ in 0..4 {
                    f.place_random(plan, room, &cupboard(rng), None, rng);
                }
            }
            RoomKind::Corridor => {
                if kind == FloorKind::Home && p(rng, 0.6) {
                    f.place_random(plan, room, &wardrobe(rng), None, rng);
                }
                for _ in 0..4 {
                    f.place_random(plan, room, &cupboard(rng), None, rng);
                }
            }
        }
    }
    complete.then_some(f)
}
