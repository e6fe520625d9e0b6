//! Is a floor usable for the benchmark? One connected free space after inflation, and every
//! object reachable.
//!
//! This is the generator's own check, written against the grid conventions of docs/method.md §8
//! (map_server thresholds, 0.30 m inflation, 8-connected moves without corner cutting), not
//! against the core's grid code: it keeps the generator independent of the code it feeds,
//! and so also cross-checks it.

use super::GeneratedFloor;

/// Inflation radius of docs/method.md §8.
pub const INFLATION_RADIUS: f64 = 0.30;
/// An object counts as reachable when a free cell lies within this distance of its
/// footprint's edge (a person reaches a cup on a table from the table's side).
pub const REACH: f64 = 1.5;

/// Why a floor is not usable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FloorProblem {
    #[error("the map has no free cell after inflation")]
    NoFreeSpace,
    #[error("free space falls apart into {parts} disconnected parts after inflation; the smallest, {cells} cells, is at ({x:.2}, {y:.2})")]
    Disconnected { parts: usize, cells: usize, x: f64, y: f64 },
    #[error("object `{0}` has no free cell within {REACH} m of its footprint")]
    Unreachable(String),
    #[error("pixel buffer holds {got} values, width × height = {want}")]
    BadSize { got: usize, want: usize },
}

/// Checks a floor: free space connected after [`INFLATION_RADIUS`] inflation, and every
/// object within [`REACH`] of a free cell.
pub fn validate_floor(floor: &GeneratedFloor) -> Result<(), FloorProblem> {
    if floor.pixels.len() != floor.width * floor.height {
        return Err(FloorProblem::BadSize { got: floor.pixels.len(), want: floor.width * floor.height });
    }
    let free = inflated_free(floor, INFLATION_RADIUS);
    let (labels, parts) = components(&free, floor.width, floor.height);
    match parts {
        0 => return Err(FloorProblem::NoFreeSpace),
        1 => {}
        parts => {
            let mut size = vec![0usize; parts];
            for &l in labels.iter().filter(|&&l| l != u32::MAX) {
                size[l as usize] += 1;
            }
            let (small, &cells) = size.iter().enumerate().min_by_key(|(_, &n)| n).unwrap_or((0, &0));
            let first = labels.iter().position(|&l| l == small as u32).unwrap_or(0);
            let [x, y] = floor.cell_center(first % floor.width, first / floor.width);
            return Err(FloorProblem::Disconnected { parts, cells, x, y });
        }
    }
    for o in &floor.objects {
        if !has_free_cell_near(floor, &free, &o.footprint, REACH) {
            return Err(FloorProblem::Unreachable(o.id.clone()));
        }
    }
    Ok(())
}

/// Whether a PGM value is free under map_server's trinary reading with the thresholds the
/// writer puts into map.yaml (negate 0, free_thresh 0.196): p = (255 - v) / 255 < 0.196.
pub(crate) fn is_free_value(v: u8) -> bool {
    (255.0 - v as f64) / 255.0 < 0.196
}

/// Free mask (row-major, row 0 = top) after blocking every cell whose centre lies within
/// `radius` of a blocked (occupied or unknown) cell's centre.
pub fn inflated_free(floor: &GeneratedFloor, radius: f64) -> Vec<bool> {
    let (w, h) = (floor.width, floor.height);
    let raw: Vec<bool> = floor.pixels.iter().map(|&v| is_free_value(v)).collect();
    let mut free = raw.clone();
    let r = (radius / floor.resolution + 1e-9).floor() as i64;
    let r2 = (radius / floor.resolution) * (radius / floor.resolution) + 1e-9;
    let disc: Vec<(i64, i64)> = (-r..=r)
        .flat_map(|dy| (-r..=r).map(move |dx| (dx, dy)))
        .filter(|&(dx, dy)| (dx * dx + dy * dy) as f64 <= r2)
        .collect();
    for y in 0..h as i64 {
        for x in 0..w as i64 {
            if raw[(y as usize) * w + x as usize] {
                continue;
            }
            // Only blocked cells at the edge of free space can block anything new.
            let edge = [(1, 0), (-1, 0), (0, 1), (0, -1)].iter().any(|&(dx, dy)| {
                let (nx, ny) = (x + dx, y + dy);
                nx >= 0 && ny >= 0 && nx < w as i64 && ny < h as i64 && raw[ny as usize * w + nx as usize]
            });
            if !edge {
                continue;
            }
            for &(dx, dy) in &disc {
                let (nx, ny) = (x + dx, y + dy);
                if nx >= 0 && ny >= 0 && nx < w as i64 && ny < h as i64 {
                    free[ny as usize * w + nx as usize] = false;
                }
            }
        }
    }
    free
}

/// Connected components of the free mask. 8-connected moves without corner cutting connect
/// exactly the 4-connected cells, so a 4-neighbour flood fill is the same relation.
/// Returns a label per cell (`u32::MAX` for blocked cells) and the number of components.
pub fn components(free: &[bool], w: usize, h: usize) -> (Vec<u32>, usize) {
    let mut label = vec![u32::MAX; free.len()];
    let mut n = 0u32;
    let mut stack = Vec::new();
    for start in 0..free.len() {
        if !free[start] || label[start] != u32::MAX {
            continue;
        }
        label[start] = n;
        stack.push(start);
        while let Some(i) = stack.pop() {
            let (x, y) = (i % w, i / w);
            let mut visit = |j: usize| {
                if free[j] && label[j] == u32::MAX {
                    label[j] = n;
                    stack.push(j);
                }
            };
            if x > 0 {
                visit(i - 1);
            }
            if x + 1 < w {
                visit(i + 1);
            }
            if y > 0 {
                visit(i - w);
            }
            if y + 1 < h {
                visit(i + w);
            }
        }
        n += 1;
    }
    (label, n as usize)
}

/// Distance from a point to an oriented rectangle (0 inside).
pub(crate) fn distance_to_footprint(fp: &foresight_core::geometry::Footprint, p: [f64; 2]) -> f64 {
    let (s, c) = fp.yaw.sin_cos();
    let (dx, dy) = (p[0] - fp.center.x, p[1] - fp.center.y);
    let lx = c * dx + s * dy;
    let ly = -s * dx + c * dy;
    let ex = (lx.abs() - fp.width / 2.0).max(0.0);
    let ey = (ly.abs() - fp.depth / 2.0).max(0.0);
    ex.hypot(ey)
}

fn has_free_cell_near(
    floor: &GeneratedFloor,
    free: &[bool],
    fp: &foresight_core::geometry::Footprint,
    reach: f64,
) -> bool {
    let b = fp.aabb();
    let res = floor.resolution;
    let col = |x: f64| ((x - floor.origin[0]) / res).floor().clamp(0.0, (floor.width - 1) as f64) as usize;
    let brow = |y: f64| ((y - floor.origin[1]) / res).floor().clamp(0.0, (floor.height - 1) as f64) as usize;
    let (c0, c1) = (col(b.min.x - reach), col(b.max.x + reach));
    let (r0, r1) = (brow(b.min.y - reach), brow(b.max.y + reach));
    for rb in r0..=r1 {
        let row = floor.height - 1 - rb;
        for c in c0..=c1 {
            if free[row * floor.width + c] && distance_to_footprint(fp, floor.cell_center(c, row)) <= reach {
                return true;
            }
        }
    }
    false
}
