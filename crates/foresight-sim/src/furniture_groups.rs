//! The catalogue of furniture groups: one builder per group of the paper's object classes
//! (a desk with chair, laptop and cup; a kitchen counter with refrigerator and
//! microwave...), each returning a [`Template`] in the group's local frame.
//!
//! Kept apart from the placement code in `furniture` because the two change for different
//! reasons: this file decides what a group is made of and how its sizes are drawn, that one
//! where groups go. Every builder draws from the random stream in a fixed order; the
//! generated floors depend on that order, so reordering the draws changes every floor.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{FRAC_PI_2, PI};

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
pub(crate) const END_GAP: f64 = 0.8;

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
