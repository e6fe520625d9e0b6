//! The demo building: a hand-designed floor of 15 m × 10 m (150 m² outside the walls) that
//! mixes an office wing and a small flat, the way a care facility puts staff offices next
//! to a resident's home. `foresight demo` and the example scenario in `config/demo/` use it.
//!
//! ```text
//!  y=10 +-----------+------+--------+------+-----------------+
//!       | meeting   | rest | bath-  | study|    bedroom      |
//!       | room      | room | room   |      |                 |
//!       +--  -------+-  ---+-  -----+-  ---+---------  ------+
//!       | corridor                               living room |
//!       +-------  --+-------  --+---------  -+               |
//!       | office 1  | office 2  | kitchen                    |
//!       |           |           |            |               |
//!  y=0  +-----------+------------+-------------+-------------+
//!      x=0                                                   x=15
//! ```
//!
//! Room and door positions are fixed by hand; each furniture group has a hand-picked wall
//! position, and falls back to a seeded random position in the same room if its drawn size
//! does not fit there, so the building is still the same on every run.

use super::furniture::{self, Furnisher, Side, Template};
use super::layout::{Plan, Rect, DOOR_WIDTH, END_DOOR_WIDTH, INTERIOR_WALL};
use super::{GeneratedFloor, RoomKind};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Seed of the furniture sizes (desk widths, chair angles...) of the demo building.
const DEMO_SEED: u64 = 7;

/// The demo building. Deterministic; `config/demo/` holds exactly this floor, written out
/// (a test keeps the two identical).
pub fn demo_building() -> GeneratedFloor {
    let (plan, rooms) = demo_plan();
    let mut rng = ChaCha8Rng::seed_from_u64(DEMO_SEED);
    let mut fallback = ChaCha8Rng::seed_from_u64(DEMO_SEED + 1);
    let mut f = Furnisher::default();
    let r = &rooms;
    let mut put = |f: &mut Furnisher, room: usize, t: Template, at: Option<(Side, f64)>, join: Option<usize>| {
        let placed = at.and_then(|(side, along)| {
            let i = plan.rooms[room].interior;
            let anchor = match side {
                Side::South => [along, i.y0],
                Side::North => [along, i.y1],
                Side::West => [i.x0, along],
                Side::East => [i.x1, along],
            };
            f.place_at(&plan, room, &t, side, anchor, join)
        });
        placed.or_else(|| f.place_random(&plan, room, &t, join, &mut fallback))
    };
    // Each call draws its sizes from `rng` first, in a fixed order. Positions keep the
    // groups' centres more than 2 m apart (across walls too), so each is its own region.
    let t = furniture::desk(&mut rng);
    put(&mut f, r.office_1, t, Some((Side::South, 1.0)), None);
    let t = furniture::desk(&mut rng);
    put(&mut f, r.office_1, t, Some((Side::West, 3.2)), None);
    let t = furniture::desk(&mut rng);
    put(&mut f, r.office_2, t, Some((Side::South, 4.3)), None);
    let t = furniture::desk(&mut rng);
    put(&mut f, r.office_2, t, Some((Side::East, 1.6)), None);
    let t = furniture::cupboard(&mut rng);
    put(&mut f, r.office_2, t, Some((Side::West, 2.8)), None);
    let t = furniture::counter(&mut rng);
    put(&mut f, r.kitchen, t, Some((Side::South, 8.9)), None);
    let t = furniture::dining(&mut rng, 4, 2, 1, true);
    put(&mut f, r.kitchen, t, Some((Side::North, 8.3)), None);
    let t = furniture::cupboard(&mut rng);
    put(&mut f, r.corridor, t, Some((Side::North, 8.25)), None);
    // Flush with the west wall, so that the walkway behind the chairs opens to the east.
    let t = furniture::meeting(&mut rng);
    let at = 0.15 + t.half_len;
    put(&mut f, r.meeting, t, Some((Side::North, at)), None);
    let t = furniture::cupboard(&mut rng);
    put(&mut f, r.meeting, t, Some((Side::West, 6.6)), None);
    let t = furniture::toilet(&mut rng, "handbasin");
    put(&mut f, r.restroom, t, Some((Side::North, 5.4)), None);
    let t = furniture::bathtub(&mut rng);
    let at = 6.4 + t.half_len;
    let bath = put(&mut f, r.bathroom, t, Some((Side::North, at)), None);
    let t = furniture::toilet(&mut rng, "washbasin");
    put(&mut f, r.bathroom, t, Some((Side::East, 7.6)), bath);
    let t = furniture::desk(&mut rng);
    put(&mut f, r.study, t, Some((Side::North, 9.6)), None);
    let t = furniture::bed(&mut rng, true);
    put(&mut f, r.bedroom, t, Some((Side::North, 12.0)), None);
    let t = furniture::wardrobe(&mut rng);
    put(&mut f, r.bedroom, t, Some((Side::East, 7.8)), None);
    let t = furniture::sofa(&mut rng);
    put(&mut f, r.living, t, Some((Side::East, 2.7)), None);
    let t = furniture::dining(&mut rng, 4, 2, 1, false);
    put(&mut f, r.living, t, Some((Side::South, 11.75)), None);
    let t = furniture::cupboard(&mut rng);
    put(&mut f, r.living, t, Some((Side::North, 12.2)), None);
    f.into_floor(&plan)
}

/// Room indices of the demo plan.
struct DemoRooms {
    corridor: usize,
    office_1: usize,
    office_2: usize,
    kitchen: usize,
    meeting: usize,
    restroom: usize,
    bathroom: usize,
    study: usize,
    living: usize,
    bedroom: usize,
}

/// The walls, doors and rooms of the demo building (see the module's sketch).
fn demo_plan() -> (Plan, DemoRooms) {
    let ti = INTERIOR_WALL;
    let mut p = Plan::with_outline(15.0, 10.0);
    // Horizontal bands: bottom row 0.15–4.15, corridor 4.25–5.85, top row 5.95–9.85. The
    // west part (x < 10.5) has the corridor; the east part is the flat's living room and
    // bedroom.
    let (yb, yc0, yc1, yt) = (4.15, 4.25, 5.85, 5.95);
    let xe = 10.5;
    p.walls.push(Rect::new(0.15, yb, xe, yc0));
    p.walls.push(Rect::new(0.15, yc1, 14.85, yt));
    p.walls.push(Rect::new(xe, 0.15, xe + ti, 9.85));
    for x in [3.5, 6.9] {
        p.walls.push(Rect::new(x, 0.15, x + ti, yb));
    }
    for x in [4.4, 6.3, 8.6] {
        p.walls.push(Rect::new(x, yt, x + ti, 9.85));
    }
    let corridor = p.add_room("corridor", RoomKind::Corridor, Rect::new(0.15, yc0, xe, yc1));
    let office_1 = p.add_room("office_1", RoomKind::Office, Rect::new(0.15, 0.15, 3.5, yb));
    let office_2 = p.add_room("office_2", RoomKind::Office, Rect::new(3.6, 0.15, 6.9, yb));
    let kitchen = p.add_room("kitchen", RoomKind::Kitchen, Rect::new(7.0, 0.15, xe, yb));
    let meeting = p.add_room("meeting_room", RoomKind::Meeting, Rect::new(0.15, yt, 4.4, 9.85));
    let restroom = p.add_room("restroom", RoomKind::Restroom, Rect::new(4.5, yt, 6.3, 9.85));
    let bathroom = p.add_room("bathroom", RoomKind::Bathroom, Rect::new(6.4, yt, 8.6, 9.85));
    let study = p.add_room("study", RoomKind::Study, Rect::new(8.7, yt, xe, 9.85));
    let living = p.add_room("living_room", RoomKind::Living, Rect::new(xe + ti, 0.15, 14.85, yc1));
    let bedroom = p.add_room("bedroom", RoomKind::Bedroom, Rect::new(xe + ti, yt, 14.85, 9.85));
    for (x, room) in [(2.3, office_1), (5.7, office_2), (9.3, kitchen)] {
        p.add_door_horizontal(x, DOOR_WIDTH, yb, yc0, room, corridor);
    }
    for (x, room) in [(3.2, meeting), (4.9, restroom), (6.6, bathroom), (9.3, study)] {
        p.add_door_horizontal(x, DOOR_WIDTH, yc1, yt, corridor, room);
    }
    p.add_door_horizontal(13.0, DOOR_WIDTH, yc1, yt, living, bedroom);
    p.add_door_vertical(4.45, END_DOOR_WIDTH, xe, xe + ti, corridor, living);
    // The flat's kitchen opens onto its living room as well.
    p.add_door_vertical(2.2, DOOR_WIDTH, xe, xe + ti, kitchen, living);
    p.narrow_corridor_keep_outs(corridor);
    let rooms =
        DemoRooms { corridor, office_1, office_2, kitchen, meeting, restroom, bathroom, study, living, bedroom };
    (p, rooms)
}
