//! The named waypoints of an RMF nav graph (`[rmf] waypoints`), where an RMF task may send
//! a robot: read and checked with the rest of `[rmf]` when the config is loaded
//! ([`foresight_adapter::settings::waypoints`], which documents the file).

pub use foresight_adapter::settings::waypoints::{Waypoint, Waypoints, WaypointsError};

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
