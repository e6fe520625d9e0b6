//! Drawing a plan and its obstacles into a map_server occupancy image.
//!
//! A cell belongs to a rectangle when the cell's centre lies in the half-open rectangle
//! `[x0, x1) × [y0, y1)`; since plan coordinates are snapped to the grid and cell centres lie
//! between grid lines, a 0.10 m wall is exactly two cells everywhere.

use super::layout::{Plan, Rect};
use super::{GeneratedFloor, MARGIN, PIXEL_FREE, PIXEL_OCCUPIED, PIXEL_UNKNOWN, RESOLUTION};

/// A floor with no building at all; the generator's last resort (never reached in practice).
pub(crate) fn empty_floor() -> GeneratedFloor {
    GeneratedFloor {
        resolution: RESOLUTION,
        origin: [-MARGIN, -MARGIN],
        width: 1,
        height: 1,
        pixels: vec![PIXEL_UNKNOWN],
        objects: Vec::new(),
        rooms: Vec::new(),
    }
}

/// Draws the plan: unknown outside, free inside the outline, walls occupied, door openings
/// free again, then the furniture obstacles occupied. The image covers the outline plus
/// [`MARGIN`] on every side. Objects are left empty for the caller.
pub(crate) fn draw_plan(plan: &Plan, obstacles: &[Rect]) -> GeneratedFloor {
    let o = plan.outline;
    let origin = [o.x0 - MARGIN, o.y0 - MARGIN];
    let width = ((o.width() + 2.0 * MARGIN) / RESOLUTION).round() as usize;
    let height = ((o.height() + 2.0 * MARGIN) / RESOLUTION).round() as usize;
    let mut floor = GeneratedFloor {
        resolution: RESOLUTION,
        origin,
        width,
        height,
        pixels: vec![PIXEL_UNKNOWN; width * height],
        objects: Vec::new(),
        rooms: plan.rooms.iter().map(|r| r.room.clone()).collect(),
    };
    fill(&mut floor, &o, PIXEL_FREE);
    for w in &plan.walls {
        fill(&mut floor, w, PIXEL_OCCUPIED);
    }
    for d in &plan.doors {
        fill(&mut floor, d, PIXEL_FREE);
    }
    for r in obstacles {
        fill(&mut floor, r, PIXEL_OCCUPIED);
    }
    floor
}

/// Sets every cell whose centre lies in `r` to `value`.
fn fill(floor: &mut GeneratedFloor, r: &Rect, value: u8) {
    let res = floor.resolution;
    // Column c has its centre at origin + (c + 0.5)·res; the first centre ≥ x0 is c = ⌈(x0 -
    // origin)/res - 0.5⌉, the last one < x1 is ⌈(x1 - origin)/res - 0.5⌉ - 1.
    let span = |lo: f64, hi: f64, o: f64, n: usize| {
        let a = ((lo - o) / res - 0.5 - 1e-9).ceil().max(0.0) as usize;
        let b = (((hi - o) / res - 0.5 - 1e-9).ceil().max(0.0) as usize).min(n);
        (a, b)
    };
    let (c0, c1) = span(r.x0, r.x1, floor.origin[0], floor.width);
    let (b0, b1) = span(r.y0, r.y1, floor.origin[1], floor.height);
    for b in b0..b1 {
        // `b` counts rows from the bottom; the image stores the top row first.
        let row = floor.height - 1 - b;
        for c in c0..c1 {
            floor.pixels[row * floor.width + c] = value;
        }
    }
}
