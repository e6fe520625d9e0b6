//! Placing furniture groups of the paper's object classes in rooms. The groups themselves
//! (what each is made of, how its sizes are drawn) are in `furniture_groups`.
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

use super::furniture_groups::END_GAP;
pub(crate) use super::furniture_groups::{
    bathtub, bed, counter, cupboard, desk, desk_pair, dining, meeting, sofa, toilet, wardrobe, Template,
};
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
    pub(crate) fn place_random(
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
    pub(crate) fn place_at(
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
    pub(crate) fn into_floor(self, plan: &Plan) -> GeneratedFloor {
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
    for room in furnishing_order(plan) {
        // Every room is furnished even after one came out incomplete: the draws it makes
        // are part of the random stream the next plan attempt continues from.
        complete &= furnish_room(&mut f, plan, room, kind, rng);
    }
    complete.then_some(f)
}

/// Room indices in the order they are furnished: rooms with big groups first, so that the
/// small ones fill the gaps; the corridor last. The sort is stable, so rooms of one rank
/// keep their plan order.
fn furnishing_order(plan: &Plan) -> Vec<usize> {
    let mut order: Vec<usize> = (0..plan.rooms.len()).collect();
    order.sort_by_key(|&i| match plan.rooms[i].room.kind {
        RoomKind::Living | RoomKind::OpenOffice | RoomKind::Meeting | RoomKind::Kitchen => 0,
        RoomKind::Corridor => 2,
        _ => 1,
    });
    order
}

/// Furnishes room `room` according to its kind. Returns whether the room got the group that
/// defines it (always true for kinds without one).
///
/// Each entry is tried once at random positions and left out if it does not fit, so small
/// rooms simply end up with fewer groups.
fn furnish_room(f: &mut Furnisher, plan: &Plan, room: usize, kind: FloorKind, rng: &mut ChaCha8Rng) -> bool {
    match plan.rooms[room].room.kind {
        RoomKind::Office => furnish_office(f, plan, room, rng),
        RoomKind::OpenOffice => furnish_open_office(f, plan, room, rng),
        RoomKind::Meeting => furnish_meeting(f, plan, room, rng),
        RoomKind::Kitchen => furnish_kitchen(f, plan, room, kind, rng),
        RoomKind::Restroom | RoomKind::Wc => f.place_random(plan, room, &toilet(rng, "handbasin"), None, rng).is_some(),
        RoomKind::Bathroom => furnish_bathroom(f, plan, room, rng),
        RoomKind::Storage => {
            let c = f.place_random(plan, room, &cupboard(rng), None, rng);
            f.place_random(plan, room, &cupboard(rng), c, rng);
            true
        }
        RoomKind::Bedroom => furnish_bedroom(f, plan, room, rng),
        RoomKind::Study => furnish_study(f, plan, room, rng),
        RoomKind::Living => furnish_living(f, plan, room, rng),
        RoomKind::Corridor => furnish_corridor(f, plan, room, kind, rng),
    }
}

/// A single office: up to three desks (the first defines the room), one or two cupboards.
fn furnish_office(f: &mut Furnisher, plan: &Plan, room: usize, rng: &mut ChaCha8Rng) -> bool {
    let complete = f.place_random(plan, room, &desk(rng), None, rng).is_some();
    for _ in 0..2 {
        f.place_random(plan, room, &desk(rng), None, rng);
    }
    for prob in [1.0, 0.6] {
        if rng.random_bool(prob) {
            f.place_random(plan, room, &cupboard(rng), None, rng);
        }
    }
    complete
}

/// An open-plan office: desk islands, single desks along the walls, cupboards. Nothing in
/// it is required.
fn furnish_open_office(f: &mut Furnisher, plan: &Plan, room: usize, rng: &mut ChaCha8Rng) -> bool {
    for _ in 0..2 {
        f.place_random(plan, room, &desk_pair(rng), None, rng);
    }
    for _ in 0..8 {
        f.place_random(plan, room, &desk(rng), None, rng);
    }
    for _ in 0..3 {
        f.place_random(plan, room, &cupboard(rng), None, rng);
    }
    true
}

/// A meeting room: the meeting table (required) and maybe a cupboard.
fn furnish_meeting(f: &mut Furnisher, plan: &Plan, room: usize, rng: &mut ChaCha8Rng) -> bool {
    let complete = f.place_random(plan, room, &meeting(rng), None, rng).is_some();
    if rng.random_bool(0.8) {
        f.place_random(plan, room, &cupboard(rng), None, rng);
    }
    complete
}

/// A kitchen: the counter (required), a dining table, two cupboards. Home kitchens get a
/// cup more on the table.
fn furnish_kitchen(f: &mut Furnisher, plan: &Plan, room: usize, kind: FloorKind, rng: &mut ChaCha8Rng) -> bool {
    let complete = f.place_random(plan, room, &counter(rng), None, rng).is_some();
    let (chairs, cups, bottles) = match kind {
        FloorKind::Office => (4, rng.random_range(1..=3), rng.random_range(1..=2)),
        FloorKind::Home => (4, rng.random_range(2..=3), rng.random_range(1..=2)),
    };
    let gap = rng.random_bool(0.5);
    let t = dining(rng, chairs, cups, bottles, gap);
    f.place_random(plan, room, &t, None, rng);
    for _ in 0..2 {
        f.place_random(plan, room, &cupboard(rng), None, rng);
    }
    complete
}

/// A bathroom: toilet with washbasin, and the bathtub in the same cluster (one region);
/// both are required. The bathtub is only drawn if the toilet was placed. Maybe a cupboard.
fn furnish_bathroom(f: &mut Furnisher, plan: &Plan, room: usize, rng: &mut ChaCha8Rng) -> bool {
    let c = f.place_random(plan, room, &toilet(rng, "washbasin"), None, rng);
    let complete = c.is_some() && f.place_random(plan, room, &bathtub(rng), c, rng).is_some();
    if rng.random_bool(0.8) {
        f.place_random(plan, room, &cupboard(rng), None, rng);
    }
    complete
}

/// A bedroom: the bed (required; single or double), a wardrobe, maybe a desk, a cupboard.
fn furnish_bedroom(f: &mut Furnisher, plan: &Plan, room: usize, rng: &mut ChaCha8Rng) -> bool {
    let double = rng.random_bool(0.5);
    let complete = f.place_random(plan, room, &bed(rng, double), None, rng).is_some();
    f.place_random(plan, room, &wardrobe(rng), None, rng);
    if rng.random_bool(0.9) {
        f.place_random(plan, room, &desk(rng), None, rng);
    }
    f.place_random(plan, room, &cupboard(rng), None, rng);
    complete
}

/// A study: a desk (required), a cupboard, maybe a second desk.
fn furnish_study(f: &mut Furnisher, plan: &Plan, room: usize, rng: &mut ChaCha8Rng) -> bool {
    let complete = f.place_random(plan, room, &desk(rng), None, rng).is_some();
    f.place_random(plan, room, &cupboard(rng), None, rng);
    if rng.random_bool(0.5) {
        f.place_random(plan, room, &desk(rng), None, rng);
    }
    complete
}

/// A living room: the sofa (required), a dining table, one or two desks, cupboards.
fn furnish_living(f: &mut Furnisher, plan: &Plan, room: usize, rng: &mut ChaCha8Rng) -> bool {
    let complete = f.place_random(plan, room, &sofa(rng), None, rng).is_some();
    let (cups, bottles, gap) = (rng.random_range(2..=3), rng.random_range(1..=2), rng.random_bool(0.7));
    let t = dining(rng, 4, cups, bottles, gap);
    f.place_random(plan, room, &t, None, rng);
    for prob in [1.0, 0.6] {
        if rng.random_bool(prob) {
            f.place_random(plan, room, &desk(rng), None, rng);
        }
    }
    for _ in 0..4 {
        f.place_random(plan, room, &cupboard(rng), None, rng);
    }
    complete
}

/// A corridor or hallway: maybe a wardrobe (homes only), cupboards. Nothing is required.
fn furnish_corridor(f: &mut Furnisher, plan: &Plan, room: usize, kind: FloorKind, rng: &mut ChaCha8Rng) -> bool {
    if kind == FloorKind::Home && rng.random_bool(0.6) {
        f.place_random(plan, room, &wardrobe(rng), None, rng);
    }
    for _ in 0..4 {
        f.place_random(plan, room, &cupboard(rng), None, rng);
    }
    true
}
