//! foresight's own building file, `building.yaml`: a building whose levels are scenario
//! directories (a map_server map and `objects.yaml` each), joined by lifts and stairs.
//! For sites that have no Open-RMF map ([`super::rmf_building`] reads those), or whose
//! levels were mapped with a robot's SLAM as single floors.
//!
//! ```yaml
//! levels:                          # in any order; rides count levels by elevation
//!   - {name: L1, elevation: 0.0, dir: ground}   # dir: relative to this file
//!   - {name: L2, elevation: 4.0, dir: first}
//! portals:
//!   - name: lift_a
//!     kind: lift
//!     stops:                       # where people board, in each level's map frame
//!       - {level: L1, x: 2.0, y: 3.0}
//!       - {level: L2, x: 2.0, y: 3.0}
//!     wait_s: 20                   # optional: the command's lift costs otherwise
//!     s_per_level: 5               # optional
//!   - name: east_stairs
//!     kind: stairs
//!     stops: [{level: L1, x: 9.0, y: 1.0}, {level: L2, x: 9.0, y: 1.0}]
//!     m_per_level: 12              # the walk up or down one level, metres
//! ```
//!
//! The building's interaction model is `interaction_model.csv` beside this file (else the
//! default): the prior is one distribution over every level's regions, so a level
//! directory holding a model of its own is refused rather than silently ignored. Every
//! error names this file and the field (`portals[1].stops[0].level`); malformed YAML,
//! unknown keys included, names the line.

use super::building::PortalCosts;
use super::error::{read_text, LoadError};
use super::map::check_nesting;
use foresight_core::building::{Portal, PortalKind, PortalStop};
use nalgebra::Point2;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The file name of foresight's own building file.
pub const BUILDING_YAML: &str = "building.yaml";

/// The model file of a building, beside its building file.
const MODEL_FILE: &str = "interaction_model.csv";

/// At most this many levels (the tallest buildings have about 160 floors) and portals:
/// each level is a scenario loaded in full and each portal stop a distance field, so a
/// file naming more would exhaust memory before saying what is wrong.
pub const MAX_LEVELS: usize = 256;
pub const MAX_PORTALS: usize = 1024;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    levels: Vec<RawLevel>,
    #[serde(default)]
    portals: Vec<RawPortal>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLevel {
    name: String,
    #[serde(default)]
    elevation: f64,
    dir: PathBuf,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPortal {
    name: String,
    kind: RawKind,
    stops: Vec<RawStop>,
    wait_s: Option<f64>,
    s_per_level: Option<f64>,
    m_per_level: Option<f64>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "lowercase")]
enum RawKind {
    Lift,
    Stairs,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawStop {
    level: String,
    x: f64,
    y: f64,
}

/// One level: its name, elevation and scenario directory (resolved against the file).
#[derive(Debug, Clone, PartialEq)]
pub struct LevelEntry {
    pub name: String,
    pub elevation: f64,
    pub dir: PathBuf,
}

/// What a ride on a portal costs, as the file gives it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RideCost {
    /// A lift: its mean wait and ride time per level, seconds; `None` takes the command's.
    Lift { wait_s: Option<f64>, s_per_level: Option<f64> },
    /// Stairs: the walk up or down one level, metres.
    Stairs { m_per_level: f64 },
}

/// One portal: its name, stops (level index, position) and cost.
#[derive(Debug, Clone, PartialEq)]
pub struct PortalEntry {
    pub name: String,
    pub stops: Vec<(usize, Point2<f64>)>,
    pub cost: RideCost,
}

impl PortalEntry {
    /// The core's portal, a lift's unset costs taken from `costs`, and seconds turned into
    /// metres of walking at its walking speed.
    pub fn portal(&self, costs: &PortalCosts) -> Portal {
        let (kind, board_cost_m, per_level_cost_m) = match self.cost {
            RideCost::Lift { wait_s, s_per_level } => (
                PortalKind::Lift,
                wait_s.unwrap_or(costs.lift_wait_s) * costs.walking_speed_mps,
                s_per_level.unwrap_or(costs.lift_s_per_level) * costs.walking_speed_mps,
            ),
            RideCost::Stairs { m_per_level } => (PortalKind::Stairs, 0.0, m_per_level),
        };
        Portal {
            name: self.name.clone(),
            kind,
            stops: self.stops.iter().map(|&(level, position)| PortalStop { level, position }).collect(),
            board_cost_m,
            per_level_cost_m,
        }
    }
}

/// A `building.yaml` read and checked: every level directory exists and holds no model
/// of its own, every portal stops on at least two of the file's levels.
#[derive(Debug, Clone, PartialEq)]
pub struct BuildingYaml {
    pub path: PathBuf,
    pub levels: Vec<LevelEntry>,
    pub portals: Vec<PortalEntry>,
    /// The building's interaction model (`interaction_model.csv` beside the file), if any.
    pub model: Option<PathBuf>,
}

impl BuildingYaml {
    /// Reads and checks the building file at `path`.
    pub fn load(path: &Path) -> Result<Self, LoadError> {
        let text = read_text(path)?;
        let base = path.parent().unwrap_or(Path::new("."));
        let building = Self::parse(path, &text, base)?;
        for (i, level) in building.levels.iter().enumerate() {
            if !level.dir.is_dir() {
                return Err(LoadError::invalid(
                    path,
                    format!("levels[{i}].dir: {} is not a scenario directory", level.dir.display()),
                ));
            }
            let own_model = level.dir.join(MODEL_FILE);
            if own_model.exists() {
                return Err(LoadError::invalid(
                    path,
                    format!(
                        "levels[{i}].dir: {} has a model of its own; a building has one, {MODEL_FILE} beside {BUILDING_YAML}",
                        own_model.display()
                    ),
                ));
            }
        }
        Ok(building)
    }

    /// Parses and checks `text` (the file at `path`), level directories relative to `base`;
    /// the file system is not touched.
    pub fn parse(path: &Path, text: &str, base: &Path) -> Result<Self, LoadError> {
        check_nesting(path, text, super::map::FileLimits::default().max_nesting)?;
        let raw: RawFile = serde_norway::from_str(text)
            .map_err(|e| LoadError::invalid(path, format!("malformed building file: {e}")))?;
        let bad = |field: String, message: &str| LoadError::invalid(path, format!("{field}: {message}"));
        if raw.levels.is_empty() {
            return Err(bad("levels".into(), "a building needs at least one level"));
        }
        if raw.levels.len() > MAX_LEVELS {
            return Err(bad(
                "levels".into(),
                &format!("{} levels is more than the limit of {MAX_LEVELS}", raw.levels.len()),
            ));
        }
        if raw.portals.len() > MAX_PORTALS {
            let message = format!("{} portals is more than the limit of {MAX_PORTALS}", raw.portals.len());
            return Err(bad("portals".into(), &message));
        }
        let mut levels: Vec<LevelEntry> = Vec::new();
        for (i, l) in raw.levels.into_iter().enumerate() {
            check_name(&l.name).map_err(|m| bad(format!("levels[{i}].name"), m))?;
            if levels.iter().any(|o| o.name == l.name) {
                return Err(bad(format!("levels[{i}].name"), &format!("level `{}` is named twice", l.name)));
            }
            if !l.elevation.is_finite() {
                return Err(bad(format!("levels[{i}].elevation"), "must be a finite number of metres"));
            }
            levels.push(LevelEntry { name: l.name, elevation: l.elevation, dir: base.join(l.dir) });
        }
        let mut portals: Vec<PortalEntry> = Vec::new();
        for (p, raw) in raw.portals.into_iter().enumerate() {
            let field = |rest: &str| format!("portals[{p}].{rest}");
            check_name(&raw.name).map_err(|m| bad(field("name"), m))?;
            if portals.iter().any(|o| o.name == raw.name) {
                return Err(bad(field("name"), &format!("portal `{}` is named twice", raw.name)));
            }
            let mut stops: Vec<(usize, Point2<f64>)> = Vec::new();
            for (s, stop) in raw.stops.iter().enumerate() {
                let level = levels.iter().position(|l| l.name == stop.level).ok_or_else(|| {
                    bad(field(&format!("stops[{s}].level")), &format!("no level `{}` in levels", stop.level))
                })?;
                if stops.iter().any(|&(l, _)| l == level) {
                    return Err(bad(field(&format!("stops[{s}].level")), "a portal stops once per level"));
                }
                if !(stop.x.is_finite() && stop.y.is_finite()) {
                    return Err(bad(field(&format!("stops[{s}]")), "x and y must be finite metres"));
                }
                stops.push((level, Point2::new(stop.x, stop.y)));
            }
            if stops.len() < 2 {
                return Err(bad(field("stops"), "a portal joins at least two levels"));
            }
            let cost = ride_cost(&raw).map_err(|(key, m)| bad(field(key), m))?;
            portals.push(PortalEntry { name: raw.name, stops, cost });
        }
        let model = Some(base.join(MODEL_FILE)).filter(|p| p.exists());
        Ok(Self { path: path.to_owned(), levels, portals, model })
    }

    /// The level named `name`, if the building has it.
    pub fn level(&self, name: &str) -> Option<&LevelEntry> {
        self.levels.iter().find(|l| l.name == name)
    }
}

/// A level's or portal's name: not empty, and without `@` (which separates a building
/// from its level in `DIR@LEVEL`) or surrounding space.
fn check_name(name: &str) -> Result<(), &'static str> {
    if name.trim().is_empty() {
        Err("must not be empty")
    } else if name.contains('@') || name.trim() != name {
        Err("must not contain `@` or surrounding spaces")
    } else {
        Ok(())
    }
}

/// A portal's cost from its keys: a lift's optional wait and ride time, a stair's walk;
/// the other kind's keys are errors. On error, the key and why.
fn ride_cost(raw: &RawPortal) -> Result<RideCost, (&'static str, &'static str)> {
    let non_negative = |key: &'static str, v: Option<f64>| match v {
        Some(x) if !(x.is_finite() && x >= 0.0) => Err((key, "must be a finite number >= 0")),
        _ => Ok(v),
    };
    match raw.kind {
        RawKind::Lift => {
            if raw.m_per_level.is_some() {
                return Err(("m_per_level", "is a stair's walk; a lift takes wait_s and s_per_level"));
            }
            Ok(RideCost::Lift {
                wait_s: non_negative("wait_s", raw.wait_s)?,
                s_per_level: non_negative("s_per_level", raw.s_per_level)?,
            })
        }
        RawKind::Stairs => {
            if raw.wait_s.is_some() || raw.s_per_level.is_some() {
                return Err(("kind", "stairs take m_per_level, not a lift's wait_s or s_per_level"));
            }
            match non_negative("m_per_level", raw.m_per_level)? {
                Some(m_per_level) => Ok(RideCost::Stairs { m_per_level }),
                None => Err(("m_per_level", "stairs need the walk up or down one level, metres")),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<BuildingYaml, String> {
        BuildingYaml::parse(Path::new("site/building.yaml"), text, Path::new("site")).map_err(|e| e.to_string())
    }

    const TWO_LEVELS: &str =
        "levels:\n  - {name: L1, elevation: 0, dir: ground}\n  - {name: L2, elevation: 4, dir: first}\n";

    #[test]
    fn a_building_with_a_lift_and_stairs_reads_into_the_cores_portals() {
        let text = format!(
            "{TWO_LEVELS}portals:\n  - name: lift\n    kind: lift\n    stops: [{{level: L2, x: 1, y: 2}}, {{level: L1, x: 1.5, y: 2}}]\n    wait_s: 10\n  - name: stairs\n    kind: stairs\n    stops: [{{level: L1, x: 9, y: 1}}, {{level: L2, x: 9, y: 1}}]\n    m_per_level: 12\n"
        );
        let b = parse(&text).unwrap();
        assert_eq!(
            b.levels,
            vec![
                LevelEntry { name: "L1".into(), elevation: 0.0, dir: "site/ground".into() },
                LevelEntry { name: "L2".into(), elevation: 4.0, dir: "site/first".into() },
            ]
        );
        // The lift's wait from the file (10 s), its ride time from the command (5 s), at
        // 1.2 m/s: 12 m to board, 6 m per level.
        let costs = PortalCosts { lift_wait_s: 20.0, lift_s_per_level: 5.0, walking_speed_mps: 1.2 };
        let lift = b.portals[0].portal(&costs);
        assert_eq!((lift.kind, lift.board_cost_m, lift.per_level_cost_m), (PortalKind::Lift, 12.0, 6.0));
        assert_eq!(
            lift.stops,
            vec![
                PortalStop { level: 1, position: Point2::new(1.0, 2.0) },
                PortalStop { level: 0, position: Point2::new(1.5, 2.0) }
            ]
        );
        let stairs = b.portals[1].portal(&costs);
        assert_eq!((stairs.kind, stairs.board_cost_m, stairs.per_level_cost_m), (PortalKind::Stairs, 0.0, 12.0));
    }

    #[test]
    fn each_mistake_names_the_field_or_the_line() {
        let portal = |body: &str| format!("{TWO_LEVELS}portals:\n  - {body}\n");
        let cases = [
            ("levels: []\n".to_owned(), "levels: a building needs at least one level"),
            (
                "levels:\n  - {name: L1, dir: a}\n  - {name: L1, dir: b}\n".to_owned(),
                "levels[1].name: level `L1` is named twice",
            ),
            ("levels:\n  - {name: 'L@1', dir: a}\n".to_owned(), "levels[0].name: must not contain `@`"),
            ("levels:\n  - {name: L1, dir: a, floor: 2}\n".to_owned(), "line 2"),
            ("levels:\n  - {name: L1}\n".to_owned(), "missing field `dir`"),
            (
                portal("{name: p, kind: lift, stops: [{level: L1, x: 0, y: 0}, {level: L3, x: 0, y: 0}]}"),
                "portals[0].stops[1].level: no level `L3` in levels",
            ),
            (
                portal("{name: p, kind: lift, stops: [{level: L1, x: 0, y: 0}, {level: L1, x: 1, y: 0}]}"),
                "portals[0].stops[1].level: a portal stops once per level",
            ),
            (
                portal("{name: p, kind: lift, stops: [{level: L1, x: 0, y: 0}]}"),
                "portals[0].stops: a portal joins at least two levels",
            ),
            (
                portal("{name: p, kind: stairs, stops: [{level: L1, x: 0, y: 0}, {level: L2, x: 0, y: 0}]}"),
                "portals[0].m_per_level: stairs need the walk",
            ),
            (
                portal("{name: p, kind: lift, wait_s: -1, stops: [{level: L1, x: 0, y: 0}, {level: L2, x: 0, y: 0}]}"),
                "portals[0].wait_s: must be a finite number >= 0",
            ),
            (
                portal(
                    "{name: p, kind: lift, m_per_level: 3, stops: [{level: L1, x: 0, y: 0}, {level: L2, x: 0, y: 0}]}",
                ),
                "portals[0].m_per_level: is a stair's walk",
            ),
            (portal("{name: p, kind: escalator, stops: []}"), "unknown variant `escalator`"),
            (
                format!("levels:\n{}", "  - {name: L, dir: a}\n".repeat(MAX_LEVELS + 1)),
                "levels: 257 levels is more than the limit of 256",
            ),
        ];
        for (text, expected) in cases {
            let error = parse(&text).expect_err(&text);
            assert!(error.starts_with("site/building.yaml: "), "{error}");
            assert!(error.contains(expected), "{text}\n→ {error}\nexpected: {expected}");
        }
    }

    #[test]
    fn a_level_directory_with_a_model_of_its_own_is_refused_naming_it() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir_all(dir.path().join("ground")).unwrap();
        std::fs::create_dir_all(dir.path().join("first")).unwrap();
        let file = dir.path().join(BUILDING_YAML);
        std::fs::write(&file, TWO_LEVELS).unwrap();
        assert_eq!(BuildingYaml::load(&file).unwrap().model, None);
        std::fs::write(dir.path().join("first").join(MODEL_FILE), "from,to,count\n").unwrap();
        let error = BuildingYaml::load(&file).unwrap_err().to_string();
        assert!(error.contains("levels[1].dir: ") && error.contains("has a model of its own"), "{error}");
        std::fs::remove_dir_all(dir.path().join("ground")).unwrap();
        let error = BuildingYaml::load(&file).unwrap_err().to_string();
        assert!(error.contains("levels[0].dir: ") && error.contains("is not a scenario directory"), "{error}");
    }
}
