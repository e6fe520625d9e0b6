//! Rasterising a level onto the one grid of the building, and mapping its models to
//! semantic objects: [`RmfBuilding::grid_frame`] and [`RmfBuilding::level_floor`], with the
//! rules of the parent module's docs.
//!
//! Kept apart from the reading of the yaml (the parent module) because it works on the
//! already validated, already registered [`RmfBuilding`] and never on the file.

use super::{invalid, LevelFloor, ModelClasses, RmfBuilding, LIFT_LANDING_M, RESOLUTION_M};
use crate::error::LoadError;
use foresight_core::geometry::Footprint;
use foresight_core::objects::SemanticObject;
use foresight_sim::{GeneratedFloor, PIXEL_FREE, PIXEL_OCCUPIED, PIXEL_UNKNOWN};
use nalgebra::Point2;
use std::collections::BTreeMap;

const MARGIN_M: f64 = 0.5;
const WALL_HALF_THICKNESS_M: f64 = 0.05;
const WALL_EXTENSION_M: f64 = 0.05;

impl RmfBuilding {
    /// The one grid frame of every level: origin and size in cells.
    pub(crate) fn grid_frame(&self) -> ([f64; 2], usize, usize) {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        let mut grow = |p: [f64; 2]| {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        };
        for level in &self.levels {
            level.walls.iter().flatten().chain(level.floors.iter().flatten()).for_each(|p| grow(*p));
        }
        for lift in &self.lifts {
            let r = lift.width.hypot(lift.depth) / 2.0;
            grow([lift.center[0] - r, lift.center[1] - r]);
            grow([lift.center[0] + r, lift.center[1] + r]);
        }
        let origin = [
            ((lo[0] - MARGIN_M) / RESOLUTION_M).floor() * RESOLUTION_M,
            ((lo[1] - MARGIN_M) / RESOLUTION_M).floor() * RESOLUTION_M,
        ];
        let cells = |k: usize| ((hi[k] + MARGIN_M - origin[k]) / RESOLUTION_M).ceil().max(1.0) as usize;
        (origin, cells(0), cells(1))
    }

    /// Level `name` rasterised (see the [module docs](super)) with its objects mapped through `classes`.
    pub fn level_floor(&self, name: &str, classes: &ModelClasses) -> Result<LevelFloor, LoadError> {
        let level = self.level(name).ok_or_else(|| {
            let names: Vec<&str> = self.levels.iter().map(|l| l.name.as_str()).collect();
            invalid(&self.path, format!("no level `{name}` (levels: {})", names.join(", ")))
        })?;
        let (origin, width, height) = self.grid_frame();
        let mut pixels = vec![PIXEL_UNKNOWN; width * height];
        let center = |col: usize, row: usize| {
            [
                origin[0] + (col as f64 + 0.5) * RESOLUTION_M,
                origin[1] + ((height - 1 - row) as f64 + 0.5) * RESOLUTION_M,
            ]
        };
        let cell_range = |lo: [f64; 2], hi: [f64; 2]| {
            let col = |x: f64| (((x - origin[0]) / RESOLUTION_M).floor().max(0.0) as usize).min(width - 1);
            let row_of_y = |y: f64| {
                let from_bottom = (((y - origin[1]) / RESOLUTION_M).floor().max(0.0) as usize).min(height - 1);
                height - 1 - from_bottom
            };
            (col(lo[0])..=col(hi[0]), row_of_y(hi[1])..=row_of_y(lo[1]))
        };
        let mut fill = |lo: [f64; 2], hi: [f64; 2], value: u8, inside: &dyn Fn([f64; 2]) -> bool| {
            let (cols, rows) = cell_range(lo, hi);
            for row in rows {
                for col in cols.clone() {
                    if inside(center(col, row)) {
                        pixels[row * width + col] = value;
                    }
                }
            }
        };
        for polygon in &level.floors {
            let (lo, hi) = bbox(polygon);
            fill(lo, hi, PIXEL_FREE, &|p| point_in_polygon(p, polygon));
        }
        for lift in self.lifts.iter().filter(|l| l.levels.iter().any(|n| n == name)) {
            let r = lift.width.hypot(lift.depth) / 2.0 + LIFT_LANDING_M;
            let (lo, hi) = ([lift.center[0] - r, lift.center[1] - r], [lift.center[0] + r, lift.center[1] + r]);
            fill(lo, hi, PIXEL_FREE, &|p| lift.contains(p[0], p[1]) || lift.opening_contains(name, p[0], p[1]));
        }
        let reach = WALL_HALF_THICKNESS_M + RESOLUTION_M / 2.0;
        for wall in &level.walls {
            let (a, b) = (wall[0], wall[1]);
            let len = (b[0] - a[0]).hypot(b[1] - a[1]);
            if len == 0.0 {
                continue;
            }
            let pad = reach + WALL_EXTENSION_M;
            let (lo, hi) = bbox(wall);
            let (lo, hi) = ([lo[0] - pad, lo[1] - pad], [hi[0] + pad, hi[1] + pad]);
            let dir = [(b[0] - a[0]) / len, (b[1] - a[1]) / len];
            fill(lo, hi, PIXEL_OCCUPIED, &|p| {
                let (dx, dy) = (p[0] - a[0], p[1] - a[1]);
                let along = dx * dir[0] + dy * dir[1];
                let across = (dx * dir[1] - dy * dir[0]).abs();
                // The Gazebo box, widened by half a cell on every side.
                along >= -WALL_EXTENSION_M - RESOLUTION_M / 2.0
                    && along <= len + WALL_EXTENSION_M + RESOLUTION_M / 2.0
                    && across <= reach
            });
        }
        let mut objects = Vec::new();
        let mut unmapped: BTreeMap<String, usize> = BTreeMap::new();
        let mut counts: BTreeMap<String, usize> = BTreeMap::new();
        for model in &level.models {
            let Some(entry) = classes.0.get(&model.model_name).filter(|m| m.class.is_some()) else {
                *unmapped.entry(model.model_name.clone()).or_default() += 1;
                continue;
            };
            let n = counts.entry(entry.label.clone()).or_default();
            *n += 1;
            let (s, c) = model.yaw.sin_cos();
            let (ox, oy) = (entry.offset[0], entry.offset[1]);
            objects.push(SemanticObject {
                id: format!("{}_{}_{}", level.name, entry.label, n),
                class: entry.class.clone().expect("filtered"),
                footprint: Footprint {
                    center: Point2::new(model.x + c * ox - s * oy, model.y + s * ox + c * oy),
                    yaw: model.yaw,
                    width: entry.size[0],
                    depth: entry.size[1],
                },
                z_range: None,
            });
        }
        for (model, n) in &unmapped {
            tracing::debug!(building = %self.path.display(), level = name, model, n, "model without a class: left out");
        }
        Ok(LevelFloor {
            floor: GeneratedFloor { resolution: RESOLUTION_M, origin, width, height, pixels, objects, rooms: vec![] },
            unmapped,
        })
    }
}

fn bbox(points: &[[f64; 2]]) -> ([f64; 2], [f64; 2]) {
    points.iter().fold(([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]), |(lo, hi), p| {
        ([lo[0].min(p[0]), lo[1].min(p[1])], [hi[0].max(p[0]), hi[1].max(p[1])])
    })
}

/// Even-odd rule.
pub(super) fn point_in_polygon(p: [f64; 2], polygon: &[[f64; 2]]) -> bool {
    let mut inside = false;
    let n = polygon.len();
    for i in 0..n {
        let (a, b) = (polygon[i], polygon[(i + n - 1) % n]);
        if (a[1] > p[1]) != (b[1] > p[1]) && p[0] < (b[0] - a[0]) * (p[1] - a[1]) / (b[1] - a[1]) + a[0] {
            inside = !inside;
        }
    }
    inside
}
