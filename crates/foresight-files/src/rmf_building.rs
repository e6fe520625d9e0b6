//! Open-RMF building maps (`*.building.yaml`, the format of open-rmf/rmf_traffic_editor),
//! read as the map generator of `rmf_building_map_tools/building_map/` reads them, so that
//! a building that already coordinates its fleets with RMF needs no second map for
//! foresight: levels, their walls, floors, doors and lifts, named places, nav-graph lanes
//! and furniture models.
//!
//! - **Coordinates.** `coordinate_system: reference_image` (the default): x, y are drawing
//!   pixels, y pointing down; the reference level (`reference_level_name`, else the first in
//!   the file) is scaled by the mean of its `measurements` (metres over pixel length), y
//!   negated. Every other level is registered to it by a similarity transform (scale,
//!   rotation, translation) fitted by least squares to the `fiducials` it shares by name with
//!   the reference level (`Transform.set_from_fiducials`); a level with fewer than two shared
//!   fiducials uses its own measurements' scale. `cartesian_meters`: x, y are metres already.
//!   All levels then share one x-y frame.
//! - **Rasterising a level** ([`RmfBuilding::level_floor`]): one grid for all levels (the
//!   bounding box of every level's vertices and lift cabins, 0.5 m margin), so a cell is the
//!   same place on every level. Cells start unknown; the level's floor polygons are free
//!   (cell centre inside, even-odd rule), then the cabins of the lifts that serve the level
//!   and their doors' openings out to the landing (a shaft often has no floor polygon); walls are occupied as Gazebo builds them, 0.10 m
//!   thick and running 0.05 m past each end, widened to every cell within half a cell of
//!   that box, so that diagonal and curved walls stay closed on the grid. Doors are left
//!   open (walls stop at their ends).
//! - **Models** become semantic objects through a mapping of model names to classes and
//!   footprints ([`ModelClasses`]; the built-in one is `config/rmf_models.csv`): the yaml
//!   has no sizes. Models without a class (vending machines, static people, trees) are left
//!   out and counted by name in [`LevelFloor::unmapped`].
//!
//! No crate reads this format (the upstream tools are Python), hence this module.

use crate::error::{read_text, LoadError};
use foresight_sim::GeneratedFloor;
use serde_norway::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Rasterising levels and mapping their models: `RmfBuilding::grid_frame` and
/// `RmfBuilding::level_floor`.
mod raster;

/// The built-in mapping of RMF model names to classes and footprints.
pub(crate) const DEFAULT_MODEL_CLASSES_CSV: &str = include_str!("../../../config/rmf_models.csv");
const DEFAULT_MODEL_CLASSES_NAME: &str = "<built-in config/rmf_models.csv>";

/// Metres per cell of the grids made from a building.
pub const RESOLUTION_M: f64 = 0.05;

/// A similarity transform from a level's file coordinates to the building's metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    pub scale: f64,
    pub rotation: f64,
    pub translation: [f64; 2],
    /// −1 for `reference_image` (pixel y points down), 1 for `cartesian_meters`.
    y_flip: f64,
}

impl Transform {
    pub fn apply(&self, x: f64, y: f64) -> [f64; 2] {
        let (s, c) = self.rotation.sin_cos();
        let (px, py) = (x * self.scale, y * self.y_flip * self.scale);
        [c * px - s * py + self.translation[0], s * px + c * py + self.translation[1]]
    }
}

/// A named place of a level: a nav-graph vertex with a name (RMF's `go_to_place` targets).
#[derive(Debug, Clone, PartialEq)]
pub struct Place {
    pub name: String,
    pub x: f64,
    pub y: f64,
    /// The nav graphs (`graph_idx`) whose lanes touch it.
    pub graphs: Vec<u32>,
}

/// A nav-graph lane of a level, in metres.
#[derive(Debug, Clone, PartialEq)]
pub struct Lane {
    pub graph: u32,
    pub from: [f64; 2],
    pub to: [f64; 2],
}

/// A lift: its cabin (centre, yaw, width along local x, depth along local y, metres) and
/// the levels it serves (those its `level_doors` name).
#[derive(Debug, Clone, PartialEq)]
pub struct Lift {
    pub name: String,
    pub center: [f64; 2],
    pub yaw: f64,
    pub width: f64,
    pub depth: f64,
    pub levels: Vec<String>,
    /// Its doors (cabin frame: centre x, y and width, metres) and the levels each opens on.
    pub doors: Vec<LiftDoor>,
}

/// A lift door, in the cabin's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct LiftDoor {
    pub name: String,
    pub x: f64,
    pub y: f64,
    pub width: f64,
    pub levels: Vec<String>,
}

/// How far beyond the cabin a shaft door's opening is cleared: the shaft's gap (0.05 m),
/// the shaft door, the wall around the shaft (0.10 m) and a margin, so the landing in front
/// of the door joins the floor where the shaft has no floor polygon.
pub(crate) const LIFT_LANDING_M: f64 = 0.4;

impl Lift {
    fn local(&self, x: f64, y: f64) -> (f64, f64) {
        let (s, c) = self.yaw.sin_cos();
        let (dx, dy) = (x - self.center[0], y - self.center[1]);
        (c * dx + s * dy, -s * dx + c * dy)
    }

    /// Whether (x, y) lies in the opening of one of its doors on `level`: the door's width
    /// on the cabin side nearest the door, from the cabin out by [`LIFT_LANDING_M`].
    pub(crate) fn opening_contains(&self, level: &str, x: f64, y: f64) -> bool {
        let (lx, ly) = self.local(x, y);
        self.doors.iter().filter(|d| d.levels.iter().any(|l| l == level)).any(|d| {
            let (hw, hd) = (self.width / 2.0, self.depth / 2.0);
            if (d.x.abs() - hw).abs() < (d.y.abs() - hd).abs() {
                let out = lx * d.x.signum();
                out >= hw - RESOLUTION_M && out <= hw + LIFT_LANDING_M && (ly - d.y).abs() <= d.width / 2.0
            } else {
                let out = ly * d.y.signum();
                out >= hd - RESOLUTION_M && out <= hd + LIFT_LANDING_M && (lx - d.x).abs() <= d.width / 2.0
            }
        })
    }

    /// Whether (x, y) lies inside the cabin rectangle.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        let (lx, ly) = self.local(x, y);
        lx.abs() <= self.width / 2.0 && ly.abs() <= self.depth / 2.0
    }
}

/// A model instance of a level, in metres (before the class mapping).
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    pub model_name: String,
    pub x: f64,
    pub y: f64,
    /// Metres above the level's elevation.
    pub z: f64,
    pub yaw: f64,
}

/// One level, in the building's metres.
#[derive(Debug, Clone, PartialEq)]
pub struct Level {
    pub name: String,
    pub elevation: f64,
    pub transform: Transform,
    pub walls: Vec<[[f64; 2]; 2]>,
    pub floors: Vec<Vec<[f64; 2]>>,
    pub doors: Vec<(String, [[f64; 2]; 2])>,
    pub places: Vec<Place>,
    pub lanes: Vec<Lane>,
    pub models: Vec<Model>,
}

/// A whole building.
#[derive(Debug, Clone, PartialEq)]
pub struct RmfBuilding {
    pub name: String,
    pub path: PathBuf,
    /// In file order.
    pub levels: Vec<Level>,
    pub lifts: Vec<Lift>,
}

/// One row of the model mapping.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelClass {
    /// `None`: not an activity object.
    pub class: Option<String>,
    pub label: String,
    pub size: [f64; 2],
    pub offset: [f64; 2],
}

/// RMF model names → classes and footprints (CSV `model_name,class,label,size_x,size_y,
/// offset_x,offset_y`, `#` comments).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModelClasses(pub BTreeMap<String, ModelClass>);

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct ModelRow {
    model_name: String,
    class: String,
    label: String,
    size_x: f64,
    size_y: f64,
    offset_x: f64,
    offset_y: f64,
}

impl ModelClasses {
    pub fn builtin() -> ModelClasses {
        Self::parse(Path::new(DEFAULT_MODEL_CLASSES_NAME), DEFAULT_MODEL_CLASSES_CSV)
            .expect("the built-in model mapping parses (tested)")
    }

    pub fn load(path: &Path) -> Result<ModelClasses, LoadError> {
        Self::parse(path, &read_text(path)?)
    }

    pub fn parse(path: &Path, text: &str) -> Result<ModelClasses, LoadError> {
        let mut reader = csv::ReaderBuilder::new().comment(Some(b'#')).from_reader(text.as_bytes());
        let headers = reader.headers().map_err(|e| LoadError::invalid(path, e.to_string()))?.clone();
        let mut out = BTreeMap::new();
        let mut record = csv::StringRecord::new();
        loop {
            match reader.read_record(&mut record) {
                Ok(false) => break,
                Ok(true) => {}
                Err(e) => return Err(LoadError::line(path, e.position().map_or(0, |p| p.line()), e.to_string())),
            }
            let line = record.position().map_or(0, |p| p.line());
            let row: ModelRow =
                record.deserialize(Some(&headers)).map_err(|e| LoadError::line(path, line, e.to_string()))?;
            let sizes = [row.size_x, row.size_y, row.offset_x, row.offset_y];
            if sizes.iter().any(|v| !v.is_finite()) || row.size_x <= 0.0 || row.size_y <= 0.0 {
                return Err(LoadError::line(path, line, format!("`{}`: sizes must be finite and > 0", row.model_name)));
            }
            let class = (!row.class.is_empty()).then_some(row.class);
            let entry = ModelClass {
                class,
                label: row.label,
                size: [row.size_x, row.size_y],
                offset: [row.offset_x, row.offset_y],
            };
            if out.insert(row.model_name.clone(), entry).is_some() {
                return Err(LoadError::line(path, line, format!("`{}` is listed twice", row.model_name)));
            }
        }
        Ok(ModelClasses(out))
    }
}

/// A level as a floor: the grid and objects of a scenario, and what was left out.
#[derive(Debug, Clone)]
pub struct LevelFloor {
    pub floor: GeneratedFloor,
    /// Model names without a class (or absent from the mapping), with how many instances.
    pub unmapped: BTreeMap<String, usize>,
}

fn invalid(path: &Path, message: impl Into<String>) -> LoadError {
    LoadError::invalid(path, message)
}

fn num(v: &Value) -> Option<f64> {
    v.as_f64().or_else(|| v.as_i64().map(|i| i as f64)).or_else(|| v.as_u64().map(|u| u as f64))
}

/// A `[type, value]` parameter of the format (`name: [1, L1_door1]`).
fn param<'a>(params: Option<&'a Value>, key: &str) -> Option<&'a Value> {
    params?.get(key)?.as_sequence()?.get(1)
}

/// The `.building.yaml` of `path`: the file itself, or the only one in the directory.
pub fn building_file(path: &Path) -> Option<PathBuf> {
    super::building::file_named(path, is_rmf_file_name)
}

/// Whether a file name is an Open-RMF building's (`*.building.yaml`).
pub(crate) fn is_rmf_file_name(name: &str) -> bool {
    name.ends_with(".building.yaml")
}

struct RawLevel<'a> {
    name: String,
    value: &'a Value,
    /// Vertices in file coordinates: x, y, name, params.
    vertices: Vec<(f64, f64, String, Option<&'a Value>)>,
}

fn raw_level<'a>(path: &Path, name: &str, value: &'a Value) -> Result<RawLevel<'a>, LoadError> {
    let mut vertices = Vec::new();
    for (i, v) in
        value.get("vertices").and_then(Value::as_sequence).map(Vec::as_slice).unwrap_or(&[]).iter().enumerate()
    {
        let s = v.as_sequence().ok_or_else(|| invalid(path, format!("levels.{name}.vertices[{i}]: not a list")))?;
        let (Some(x), Some(y)) = (s.first().and_then(num), s.get(1).and_then(num)) else {
            return Err(invalid(path, format!("levels.{name}.vertices[{i}]: x and y must be numbers")));
        };
        let vname = s.get(3).and_then(Value::as_str).unwrap_or("").to_owned();
        vertices.push((x, y, vname, s.get(4)));
    }
    Ok(RawLevel { name: name.to_owned(), value, vertices })
}

/// Pixel length of each `[a, b, {distance: [3, d]}]` measurement and its distance.
fn measurements_scale(path: &Path, level: &RawLevel<'_>) -> Result<Option<f64>, LoadError> {
    let list = level.value.get("measurements").and_then(Value::as_sequence).map(Vec::as_slice).unwrap_or(&[]);
    let mut scales = Vec::new();
    for (i, m) in list.iter().enumerate() {
        let s = m
            .as_sequence()
            .ok_or_else(|| invalid(path, format!("levels.{}.measurements[{i}]: not a list", level.name)))?;
        let vertex = |k: usize| s.get(k).and_then(Value::as_u64).and_then(|v| level.vertices.get(v as usize));
        let (Some(a), Some(b), Some(d)) = (vertex(0), vertex(1), param(s.get(2), "distance").and_then(num)) else {
            return Err(invalid(
                path,
                format!("levels.{}.measurements[{i}]: two vertex indices and a distance", level.name),
            ));
        };
        let px = (a.0 - b.0).hypot(a.1 - b.1);
        if px > 0.0 && d > 0.0 {
            scales.push(d / px);
        }
    }
    Ok((!scales.is_empty()).then(|| scales.iter().sum::<f64>() / scales.len() as f64))
}

fn fiducials(level: &RawLevel<'_>) -> BTreeMap<String, (f64, f64)> {
    let list = level.value.get("fiducials").and_then(Value::as_sequence).map(Vec::as_slice).unwrap_or(&[]);
    list.iter()
        .filter_map(|f| {
            let s = f.as_sequence()?;
            Some((s.get(2)?.as_str()?.to_owned(), (num(s.first()?)?, num(s.get(1)?)?)))
        })
        .filter(|(n, _)| !n.is_empty())
        .collect()
}

/// The similarity transform taking `from` (already y-flipped, unscaled) onto `to`, by least
/// squares (Umeyama without reflection).
fn fit_similarity(from: &[[f64; 2]], to: &[[f64; 2]]) -> (f64, f64, [f64; 2]) {
    let n = from.len() as f64;
    let mean = |p: &[[f64; 2]]| p.iter().fold([0.0, 0.0], |a, q| [a[0] + q[0] / n, a[1] + q[1] / n]);
    let (mf, mt) = (mean(from), mean(to));
    let (mut sxx, mut sxy, mut var) = (0.0, 0.0, 0.0);
    for (f, t) in from.iter().zip(to) {
        let (fx, fy, tx, ty) = (f[0] - mf[0], f[1] - mf[1], t[0] - mt[0], t[1] - mt[1]);
        sxx += fx * tx + fy * ty;
        sxy += fx * ty - fy * tx;
        var += fx * fx + fy * fy;
    }
    let rotation = sxy.atan2(sxx);
    let scale = sxx.hypot(sxy) / var;
    let (s, c) = rotation.sin_cos();
    let t = [mt[0] - scale * (c * mf[0] - s * mf[1]), mt[1] - scale * (s * mf[0] + c * mf[1])];
    (scale, rotation, t)
}

impl RmfBuilding {
    /// Reads and validates a `.building.yaml`; errors name the file and the field.
    pub fn load(path: &Path) -> Result<RmfBuilding, LoadError> {
        let text = read_text(path)?;
        let root: Value =
            serde_norway::from_str(&text).map_err(|e| invalid(path, format!("malformed building file: {e}")))?;
        let y_flip = match root.get("coordinate_system").and_then(Value::as_str).unwrap_or("reference_image") {
            "reference_image" => -1.0,
            "cartesian_meters" => 1.0,
            other => {
                return Err(invalid(
                    path,
                    format!("coordinate_system `{other}` is not reference_image or cartesian_meters"),
                ))
            }
        };
        let levels_map = root.get("levels").and_then(Value::as_mapping).ok_or_else(|| invalid(path, "no `levels`"))?;
        let mut raw = Vec::new();
        for (name, value) in levels_map {
            let name = name.as_str().ok_or_else(|| invalid(path, "a level name is not a string"))?;
            raw.push(raw_level(path, name, value)?);
        }
        if raw.is_empty() {
            return Err(invalid(path, "no levels"));
        }
        let reference = match root.get("reference_level_name").and_then(Value::as_str) {
            Some(r) => raw
                .iter()
                .position(|l| l.name == r)
                .ok_or_else(|| invalid(path, format!("reference_level_name `{r}` is no level")))?,
            None => 0,
        };
        let ref_scale = if y_flip > 0.0 {
            1.0
        } else {
            measurements_scale(path, &raw[reference])?.ok_or_else(|| {
                invalid(
                    path,
                    format!("levels.{}: the reference level has no measurements to scale it", raw[reference].name),
                )
            })?
        };
        let ref_transform = Transform { scale: ref_scale, rotation: 0.0, translation: [0.0, 0.0], y_flip };
        let ref_fiducials: BTreeMap<String, [f64; 2]> =
            fiducials(&raw[reference]).into_iter().map(|(n, (x, y))| (n, ref_transform.apply(x, y))).collect();
        let mut transforms = Vec::new();
        for (i, level) in raw.iter().enumerate() {
            if i == reference || y_flip > 0.0 {
                transforms.push(ref_transform);
                continue;
            }
            let shared: Vec<([f64; 2], [f64; 2])> = fiducials(level)
                .into_iter()
                .filter_map(|(n, (x, y))| ref_fiducials.get(&n).map(|t| ([x, y * y_flip], *t)))
                .collect();
            let t = if shared.len() >= 2 {
                let (from, to): (Vec<_>, Vec<_>) = shared.into_iter().unzip();
                let (scale, rotation, translation) = fit_similarity(&from, &to);
                Transform { scale, rotation, translation, y_flip }
            } else {
                let scale = measurements_scale(path, level)?.unwrap_or(ref_scale);
                Transform { scale, rotation: 0.0, translation: [0.0, 0.0], y_flip }
            };
            transforms.push(t);
        }
        let mut levels = Vec::new();
        for (level, t) in raw.iter().zip(&transforms) {
            levels.push(read_level(path, level, *t)?);
        }
        let mut lifts = Vec::new();
        for (name, lift) in root.get("lifts").and_then(Value::as_mapping).into_iter().flatten() {
            let name = name.as_str().unwrap_or_default();
            let floor = lift.get("reference_floor_name").and_then(Value::as_str);
            let t = floor.and_then(|f| raw.iter().position(|l| l.name == f)).map_or(ref_transform, |i| transforms[i]);
            lifts.push(read_lift(path, name, lift, t, &levels)?);
        }
        let name = root.get("name").and_then(Value::as_str).unwrap_or("building").to_owned();
        Ok(RmfBuilding { name, path: path.to_owned(), levels, lifts })
    }

    pub fn level(&self, name: &str) -> Option<&Level> {
        self.levels.iter().find(|l| l.name == name)
    }
}

/// A lift: its cabin in `t`'s frame (the level of `reference_floor_name`), the levels its
/// `level_doors` name, its doors in the cabin's frame.
fn read_lift(path: &Path, name: &str, lift: &Value, t: Transform, levels: &[Level]) -> Result<Lift, LoadError> {
    let field = |k: &str| {
        lift.get(k).and_then(num).ok_or_else(|| invalid(path, format!("lifts.{name}.{k}: a number is needed")))
    };
    let level_doors = lift.get("level_doors").and_then(Value::as_mapping);
    let served: Vec<String> =
        level_doors.map(|m| m.keys().filter_map(|k| k.as_str().map(str::to_owned)).collect()).unwrap_or_default();
    for l in &served {
        if !levels.iter().any(|x| x.name == *l) {
            return Err(invalid(path, format!("lifts.{name}.level_doors: `{l}` is no level")));
        }
    }
    let mut doors = Vec::new();
    for (door, d) in lift.get("doors").and_then(Value::as_mapping).into_iter().flatten() {
        let door = door.as_str().unwrap_or_default().to_owned();
        let f = |k: &str| {
            d.get(k)
                .and_then(num)
                .ok_or_else(|| invalid(path, format!("lifts.{name}.doors.{door}.{k}: a number is needed")))
        };
        let opens: Vec<String> = level_doors
            .into_iter()
            .flatten()
            .filter(|(_, ds)| ds.as_sequence().is_some_and(|ds| ds.iter().any(|x| x.as_str() == Some(door.as_str()))))
            .filter_map(|(l, _)| l.as_str().map(str::to_owned))
            .collect();
        doors.push(LiftDoor { x: f("x")?, y: f("y")?, width: f("width")?, levels: opens, name: door });
    }
    Ok(Lift {
        name: name.to_owned(),
        center: t.apply(field("x")?, field("y")?),
        yaw: field("yaw")? + t.rotation,
        width: field("width")?,
        depth: field("depth")?,
        levels: served,
        doors,
    })
}

fn read_level<'a>(path: &Path, raw: &RawLevel<'a>, t: Transform) -> Result<Level, LoadError> {
    let name = &raw.name;
    let world: Vec<[f64; 2]> = raw.vertices.iter().map(|v| t.apply(v.0, v.1)).collect();
    let list = |key: &str| -> &'a [Value] {
        raw.value.get(key).and_then(Value::as_sequence).map(Vec::as_slice).unwrap_or(&[])
    };
    // `[a, b, {params}]` edges with indices into the vertices.
    fn edge<'v>(
        path: &Path,
        name: &str,
        n: usize,
        key: &str,
        i: usize,
        e: &'v Value,
    ) -> Result<(usize, usize, Option<&'v Value>), LoadError> {
        let s = e.as_sequence().ok_or_else(|| invalid(path, format!("levels.{name}.{key}[{i}]: not a list")))?;
        let index = |k: usize| s.get(k).and_then(Value::as_u64).map(|v| v as usize).filter(|v| *v < n);
        match (index(0), index(1)) {
            (Some(a), Some(b)) => Ok((a, b, s.get(2))),
            _ => Err(invalid(path, format!("levels.{name}.{key}[{i}]: two indices of the level's {n} vertices"))),
        }
    }
    let edge = |key: &str, i: usize, e: &'a Value| edge(path, name, world.len(), key, i, e);
    let mut walls = Vec::new();
    for (i, e) in list("walls").iter().enumerate() {
        let (a, b, _) = edge("walls", i, e)?;
        walls.push([world[a], world[b]]);
    }
    let mut doors = Vec::new();
    for (i, e) in list("doors").iter().enumerate() {
        let (a, b, params) = edge("doors", i, e)?;
        let door = param(params, "name").and_then(Value::as_str).unwrap_or("").to_owned();
        doors.push((door, [world[a], world[b]]));
    }
    let mut lanes = Vec::new();
    let mut touching: BTreeMap<usize, Vec<u32>> = BTreeMap::new();
    for (i, e) in list("lanes").iter().enumerate() {
        let (a, b, params) = edge("lanes", i, e)?;
        let graph = param(params, "graph_idx").and_then(Value::as_u64).unwrap_or(0) as u32;
        for v in [a, b] {
            let g = touching.entry(v).or_default();
            if !g.contains(&graph) {
                g.push(graph);
            }
        }
        lanes.push(Lane { graph, from: world[a], to: world[b] });
    }
    let mut floors = Vec::new();
    for (i, f) in list("floors").iter().enumerate() {
        let indices = f
            .get("vertices")
            .and_then(Value::as_sequence)
            .ok_or_else(|| invalid(path, format!("levels.{name}.floors[{i}]: no vertices")))?;
        let polygon: Option<Vec<[f64; 2]>> =
            indices.iter().map(|v| v.as_u64().and_then(|v| world.get(v as usize).copied())).collect();
        let polygon = polygon
            .filter(|p| p.len() >= 3)
            .ok_or_else(|| invalid(path, format!("levels.{name}.floors[{i}]: three or more vertex indices")))?;
        floors.push(polygon);
    }
    let places = raw
        .vertices
        .iter()
        .enumerate()
        .filter(|(_, v)| !v.2.is_empty())
        .map(|(i, v)| Place {
            name: v.2.clone(),
            x: world[i][0],
            y: world[i][1],
            graphs: touching.get(&i).cloned().unwrap_or_default(),
        })
        .collect();
    let mut models = Vec::new();
    for (i, m) in list("models").iter().enumerate() {
        let field = |k: &str| m.get(k).and_then(num);
        let model_name = m.get("model_name").and_then(Value::as_str);
        let (Some(model_name), Some(x), Some(y)) = (model_name, field("x"), field("y")) else {
            return Err(invalid(path, format!("levels.{name}.models[{i}]: model_name, x and y are needed")));
        };
        let [x, y] = t.apply(x, y);
        models.push(Model {
            model_name: model_name.to_owned(),
            x,
            y,
            z: field("z").unwrap_or(0.0),
            yaw: field("yaw").unwrap_or(0.0) + t.rotation,
        });
    }
    let elevation = raw.value.get("elevation").and_then(num).unwrap_or(0.0);
    Ok(Level { name: name.clone(), elevation, transform: t, walls, floors, doors, places, lanes, models })
}

#[cfg(test)]
mod tests {
    use super::raster::point_in_polygon;
    use super::*;

    #[test]
    fn the_built_in_mapping_parses_and_a_fitted_similarity_is_exact_on_exact_points() {
        let m = ModelClasses::builtin();
        assert_eq!(m.0["OpenRobotics/NormalBed"].class.as_deref(), Some("bed"));
        assert_eq!(m.0["OpenRobotics/VendingMachine"].class, None);
        // to = 2 · R(0.3) · from + (1, −2)
        let from = [[0.0, 0.0], [1.0, 0.0], [0.0, 3.0], [5.0, -1.0]];
        let (s, c) = 0.3f64.sin_cos();
        let to: Vec<[f64; 2]> =
            from.iter().map(|p| [2.0 * (c * p[0] - s * p[1]) + 1.0, 2.0 * (s * p[0] + c * p[1]) - 2.0]).collect();
        let (scale, rotation, t) = fit_similarity(&from, &to);
        assert!((scale - 2.0).abs() < 1e-12 && (rotation - 0.3).abs() < 1e-12, "{scale} {rotation}");
        assert!((t[0] - 1.0).abs() < 1e-12 && (t[1] + 2.0).abs() < 1e-12, "{t:?}");
    }

    #[test]
    fn a_square_in_a_polygon_and_bad_files_name_the_field() {
        let square = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];
        assert!(point_in_polygon([1.0, 1.0], &square) && !point_in_polygon([2.5, 1.0], &square));
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("x.building.yaml");
        let e = |text: &str| {
            std::fs::write(&p, text).unwrap();
            RmfBuilding::load(&p).unwrap_err().to_string()
        };
        assert!(e("levels: {}\n").contains("no levels"));
        assert!(e("coordinate_system: wgs84\nlevels: {}\n").contains("coordinate_system `wgs84`"));
        assert!(e("levels:\n  L1:\n    vertices: [[0, 0, 0, \"\"]]\n")
            .contains("levels.L1: the reference level has no measurements"));
        let bad_wall = "levels:\n  L1:\n    vertices: [[0, 0, 0, \"\"], [10, 0, 0, \"\"]]\n    measurements: [[0, 1, {distance: [3, 1.0]}]]\n    walls: [[0, 7, {}]]\n";
        assert!(e(bad_wall).contains("levels.L1.walls[0]: two indices of the level's 2 vertices"), "{}", e(bad_wall));
    }
}
