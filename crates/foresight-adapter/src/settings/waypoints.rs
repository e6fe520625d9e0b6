//! The named waypoints of an RMF nav graph, where an RMF task may send a robot: RMF's
//! `go_to_place` takes a waypoint name, not a pose, so a placement becomes the nearest
//! named waypoint of the map's level.
//!
//! File (`[rmf] waypoints`): the building's own RMF map (a `.building.yaml`, whose named
//! nav-graph vertices are the waypoints, each on its level), or CSV with a header, columns
//! `name,x,y` and optionally `level` (metres, in the RMF map frame, which must be
//! foresight's map frame); a row without a level belongs to every level. Comment lines start
//! with `#`.

use std::path::Path;

/// One named waypoint.
#[derive(Debug, Clone, PartialEq)]
pub struct Waypoint {
    pub name: String,
    pub x: f64,
    pub y: f64,
    /// `None`: on every level.
    pub level: Option<String>,
}

/// Why a waypoints file is unusable: each names the file and, where there is one, the line.
#[derive(Debug, thiserror::Error)]
pub enum WaypointsError {
    #[error("{file}: {reason}")]
    File { file: String, reason: String },
    #[error("{file}:{line}: {reason}")]
    Row { file: String, line: u64, reason: String },
}

#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Row {
    name: String,
    x: f64,
    y: f64,
    #[serde(default)]
    level: Option<String>,
}

/// The waypoints of one nav graph.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Waypoints {
    all: Vec<Waypoint>,
}

impl Waypoints {
    pub fn new(all: Vec<Waypoint>) -> Waypoints {
        Waypoints { all }
    }

    /// A waypoints CSV, or the named places (nav-graph vertices with a name) of every
    /// level of an Open-RMF `.building.yaml` (the file, or a directory holding one).
    pub fn load(path: &Path) -> Result<Waypoints, WaypointsError> {
        let file = path.display().to_string();
        if let Some(building) = foresight_files::rmf_building::building_file(path) {
            let b = foresight_files::rmf_building::RmfBuilding::load(&building)
                .map_err(|e| WaypointsError::File { file: file.clone(), reason: e.to_string() })?;
            let all: Vec<Waypoint> = b
                .levels
                .iter()
                .flat_map(|l| {
                    l.places.iter().map(move |p| Waypoint {
                        name: p.name.clone(),
                        x: p.x,
                        y: p.y,
                        level: Some(l.name.clone()),
                    })
                })
                .collect();
            if all.is_empty() {
                return Err(WaypointsError::File { file, reason: "the building has no named places".into() });
            }
            return Ok(Waypoints { all });
        }
        let text = std::fs::read_to_string(path)
            .map_err(|e| WaypointsError::File { file: file.clone(), reason: e.to_string() })?;
        Self::parse(&text, &file)
    }

    /// Parses the CSV text of `file` (named in errors).
    pub fn parse(text: &str, file: &str) -> Result<Waypoints, WaypointsError> {
        let mut reader =
            csv::ReaderBuilder::new().comment(Some(b'#')).trim(csv::Trim::All).from_reader(text.as_bytes());
        let mut all: Vec<Waypoint> = Vec::new();
        let row_error = |line: u64, reason: String| WaypointsError::Row { file: file.into(), line, reason };
        let csv_error = |e: csv::Error| row_error(e.position().map_or(1, |p| p.line()), e.to_string());
        let headers = reader.headers().map_err(csv_error)?.clone();
        let mut record = csv::StringRecord::new();
        while reader.read_record(&mut record).map_err(csv_error)? {
            let line = record.position().map_or(0, |p| p.line());
            let row: Row = record.deserialize(Some(&headers)).map_err(|e| row_error(line, e.to_string()))?;
            if row.name.is_empty() {
                return Err(row_error(line, "empty waypoint name".into()));
            }
            if !(row.x.is_finite() && row.y.is_finite()) {
                return Err(row_error(line, format!("`{}`: x and y must be finite", row.name)));
            }
            let level = row.level.filter(|l| !l.is_empty());
            if all.iter().any(|w| w.name == row.name && w.level == level) {
                return Err(row_error(line, format!("waypoint `{}` is listed twice on one level", row.name)));
            }
            all.push(Waypoint { name: row.name, x: row.x, y: row.y, level });
        }
        if all.is_empty() {
            return Err(WaypointsError::File { file: file.into(), reason: "no waypoints".into() });
        }
        Ok(Waypoints { all })
    }

    pub fn all(&self) -> &[Waypoint] {
        &self.all
    }

    /// The waypoint of `level` (or of every level) nearest to (x, y), in straight-line
    /// distance; ties go to the one listed first. `None` when the level has none.
    pub fn nearest(&self, level: Option<&str>, x: f64, y: f64) -> Option<&Waypoint> {
        let on_level = |w: &&Waypoint| w.level.is_none() || level.is_none() || w.level.as_deref() == level;
        let d2 = |w: &Waypoint| (w.x - x).powi(2) + (w.y - y).powi(2);
        self.all.iter().filter(on_level).fold(None, |best: Option<&Waypoint>, w| match best {
            Some(b) if d2(b) <= d2(w) => Some(b),
            _ => Some(w),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FILE: &str =
        "name,x,y,level\n# the lobby\nlobby,1.0,1.0,L1\nkitchen, 8.0, 2.0 ,L1\nlift,5,5,\nroof,1.0,1.0,L3\n";

    #[test]
    fn the_nearest_waypoint_is_of_the_level_or_of_every_level() {
        let w = Waypoints::parse(FILE, "w.csv").unwrap();
        assert_eq!(w.all().len(), 4);
        assert_eq!(w.all()[2].level, None);
        assert_eq!(w.nearest(Some("L1"), 2.0, 1.5).unwrap().name, "lobby");
        assert_eq!(w.nearest(Some("L1"), 7.0, 3.0).unwrap().name, "kitchen");
        // (3, 3): lobby at √8 ≈ 2.83, lift at √8 too: the first listed wins.
        assert_eq!(w.nearest(Some("L1"), 3.0, 3.0).unwrap().name, "lobby");
        assert_eq!(w.nearest(Some("L3"), 2.0, 1.5).unwrap().name, "roof");
        assert_eq!(w.nearest(Some("L2"), 0.0, 0.0).unwrap().name, "lift");
    }

    #[test]
    fn bad_files_name_the_line() {
        let e = |t: &str| Waypoints::parse(t, "w.csv").unwrap_err().to_string();
        assert!(e("name,x,y\na,1,zz\n").starts_with("w.csv:2:"), "{}", e("name,x,y\na,1,zz\n"));
        assert!(e("name,x,y\na,1,1\nb,2,2\na,3,3\n").contains("w.csv:4: waypoint `a` is listed twice"));
        assert!(e("name,x,y\n,1,1\n").contains("w.csv:2: empty waypoint name"));
        assert!(e("name,x,y\na,inf,1\n").contains("w.csv:2: `a`: x and y must be finite"));
        assert!(e("name,x,y,colour\na,1,1,red\n").starts_with("w.csv:"));
        assert_eq!(e("name,x,y\n"), "w.csv: no waypoints");
    }
}

#[cfg(test)]
mod building_tests {
    use super::*;
    use std::path::Path;

    /// The hotel's named places (../shared/maps/rmf_hotel/NOTES.md lists them per level).
    #[test]
    fn a_buildings_named_places_are_its_waypoints() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/maps/rmf_hotel");
        if !dir.is_dir() {
            eprintln!("skipping: {} is absent", dir.display());
            return;
        }
        let w = Waypoints::load(&dir).unwrap();
        let lobby = w.all().iter().find(|w| w.name == "lobby").unwrap();
        assert_eq!(lobby.level.as_deref(), Some("L1"));
        assert!((lobby.x - 19.49).abs() < 0.01 && (lobby.y + 29.55).abs() < 0.01, "{lobby:?}");
        assert_eq!(w.nearest(Some("L3"), 30.0, -33.0).unwrap().name, "L3_room15");
        assert_eq!(w.all().iter().filter(|w| w.level.as_deref() == Some("L2")).count(), 3);
    }
}
