//! A building split over several predictors, each owning some of its levels
//! ([`Building::partition`]): a partition builds the fields of its own levels only (their
//! regions' and their portal stops'), and learns what a cross-level path needs of the
//! others' from a small table per level ([`LevelTables`]: the walk between every two stops
//! of the level and from every stop to every region of it), which the level's owner makes
//! ([`Building::level_tables`]) and the others take ([`Building::add_tables`]).
//!
//! A path from a person on an owned level to any region of the building reads the
//! person's level's stop fields and then only tables, so a partition with every other
//! level's tables gives the same path lengths, headings and beliefs as the whole building,
//! bit for bit: the tables hold the very lookups the whole building makes.

use super::{Building, BuildingError, BuildingLevel, Portal};
use crate::model::InteractionModel;

/// What a level's owner tells the other predictors of a building: per portal stop of the
/// level, the walks to the level's other stops and to each of its regions.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LevelTables {
    /// The level's name, as the building names it.
    pub level: String,
    /// How many regions the level has (a check that both sides read the same building).
    pub regions: usize,
    pub stops: Vec<StopTable>,
}

/// One stop of a level: its portal, the walk from it to the level's other stops (by
/// portal name; none where no path leads) and to each region (`None`: no path).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StopTable {
    pub portal: String,
    pub walks: Vec<(String, f64)>,
    pub to_region: Vec<Option<f64>>,
}

/// Why another predictor's tables do not fit this building.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TablesError {
    #[error("tables of level `{0}`, which the building does not have")]
    NoSuchLevel(String),
    #[error("tables of level `{0}`, which this predictor owns")]
    Owned(String),
    #[error(
        "tables of level `{level}`: {regions} regions, but the level has {expected} here (another building file?)"
    )]
    Regions { level: String, regions: usize, expected: usize },
    #[error("tables of level `{level}`: portal `{portal}` does not stop there")]
    NoSuchStop { level: String, portal: String },
    #[error("tables of level `{level}`: stop of portal `{portal}`: {why}")]
    Stop { level: String, portal: String, why: String },
}

impl Building {
    /// A building whose fields are built for the levels `owned` only (indices into
    /// `levels`): the predictor of those levels, the others served by other predictors.
    /// The other levels' scenarios are still needed for their regions (the belief is over
    /// every level's) and should be built with [`crate::scenario::FieldBuild::OnFirstUse`]: this building
    /// never asks them for a field. A path to another level's region is known once that
    /// level's [`LevelTables`] are added.
    pub fn partition(
        levels: Vec<BuildingLevel>,
        portals: Vec<Portal>,
        model: &InteractionModel,
        owned: &[usize],
    ) -> Result<Building, BuildingError> {
        let mut own = vec![false; levels.len()];
        for &l in owned {
            *own.get_mut(l).ok_or(BuildingError::NotOwnable { level: l })? = true;
        }
        if !own.iter().any(|&o| o) {
            return Err(BuildingError::OwnsNoLevel);
        }
        Building::assemble(levels, portals, model, own)
    }

    /// Whether this building holds `level`'s fields (every level, unless a partition).
    pub fn owns(&self, level: usize) -> bool {
        self.owned.get(level).copied().unwrap_or(false)
    }

    /// Whether some levels are other predictors' ([`Self::partition`]).
    pub fn is_partition(&self) -> bool {
        self.owned.iter().any(|&o| !o)
    }

    /// The levels (of other predictors) whose tables have not been added.
    pub fn levels_without_tables(&self) -> Vec<usize> {
        (0..self.levels.len()).filter(|&l| !self.tabled[l]).collect()
    }

    /// The tables of an owned level, for the other predictors; `None` for a level this
    /// building does not own.
    pub fn level_tables(&self, level: usize) -> Option<LevelTables> {
        if !self.owns(level) {
            return None;
        }
        let stops = (0..self.stops.len())
            .filter(|&i| self.stops[i].level == level)
            .map(|i| StopTable {
                portal: self.portals[self.stops[i].portal].name.clone(),
                walks: self.walks[i]
                    .iter()
                    .map(|&(j, d)| (self.portals[self.stops[j].portal].name.clone(), d))
                    .collect(),
                to_region: self.to_region[i].clone(),
            })
            .collect();
        let regions = self.levels[level].scenario.regions.len();
        Some(LevelTables { level: self.levels[level].name.clone(), regions, stops })
    }

    /// Takes another predictor's tables of a level this building does not own. Nothing
    /// changes when they do not fit (the error says why).
    pub fn add_tables(&mut self, tables: &LevelTables) -> Result<(), TablesError> {
        let name = || tables.level.clone();
        let level = self.level_named(&tables.level).ok_or_else(|| TablesError::NoSuchLevel(name()))?;
        if self.owns(level) {
            return Err(TablesError::Owned(name()));
        }
        let expected = self.levels[level].scenario.regions.len();
        if tables.regions != expected {
            return Err(TablesError::Regions { level: name(), regions: tables.regions, expected });
        }
        let stop_of = |portal: &str| {
            (0..self.stops.len())
                .find(|&i| self.stops[i].level == level && self.portals[self.stops[i].portal].name == portal)
        };
        let mut found = Vec::with_capacity(tables.stops.len());
        for t in &tables.stops {
            let bad = |why: String| TablesError::Stop { level: name(), portal: t.portal.clone(), why };
            let i = stop_of(&t.portal)
                .ok_or_else(|| TablesError::NoSuchStop { level: name(), portal: t.portal.clone() })?;
            if t.to_region.len() != expected {
                return Err(bad(format!("{} walks to regions, but the level has {expected}", t.to_region.len())));
            }
            let finite = |d: f64| d.is_finite() && d >= 0.0;
            if !t.to_region.iter().flatten().all(|&d| finite(d)) {
                return Err(bad("a walk to a region is not a finite length >= 0".into()));
            }
            let mut walks = Vec::with_capacity(t.walks.len());
            for (portal, d) in &t.walks {
                let j = stop_of(portal)
                    .filter(|&j| j != i)
                    .ok_or_else(|| bad(format!("walk to `{portal}`, no other stop of the level")))?;
                if !finite(*d) {
                    return Err(bad(format!("walk to `{portal}` is not a finite length >= 0")));
                }
                walks.push((j, *d));
            }
            found.push((i, walks, t.to_region.clone()));
        }
        for (i, walks, to_region) in found {
            self.walks[i] = walks;
            self.to_region[i] = to_region;
        }
        self.tabled[level] = true;
        Ok(())
    }
}
