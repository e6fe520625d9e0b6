//! Writes a generated floor as a scenario directory (docs/interfaces.md): `map.yaml` and
//! `map.pgm` in ROS map_server format, and `objects.yaml`.
//!
//! Output is byte-identical for identical floors: the YAML is written by hand with every
//! number at a fixed precision, so that committed scenarios (`config/demo/`) can be
//! compared with freshly generated ones and `foresight sim` is reproducible per seed.

use foresight_sim::GeneratedFloor;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A scenario could not be written. Every variant names the path.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    #[error("cannot create directory {path}: {source}")]
    CreateDir { path: PathBuf, source: std::io::Error },
    #[error("cannot write {path}: {source}")]
    Write { path: PathBuf, source: std::io::Error },
    #[error("cannot write {path}: the floor has {got} pixels but is {width} × {height}")]
    BadImage { path: PathBuf, got: usize, width: usize, height: usize },
}

/// File name of the occupancy image inside a scenario directory.
pub(crate) const MAP_IMAGE: &str = "map.pgm";
pub const MAP_YAML: &str = "map.yaml";
pub const OBJECTS_YAML: &str = "objects.yaml";

/// Writes `map.yaml`, `map.pgm` and `objects.yaml` into `dir`, creating it if needed.
pub fn write_scenario(dir: &Path, floor: &GeneratedFloor) -> Result<(), WriteError> {
    std::fs::create_dir_all(dir).map_err(|source| WriteError::CreateDir { path: dir.to_path_buf(), source })?;
    let pgm_path = dir.join(MAP_IMAGE);
    let pgm = map_pgm(floor).ok_or_else(|| WriteError::BadImage {
        path: pgm_path.clone(),
        got: floor.pixels.len(),
        width: floor.width,
        height: floor.height,
    })?;
    write(&pgm_path, &pgm)?;
    write(&dir.join(MAP_YAML), map_yaml(floor).as_bytes())?;
    write(&dir.join(OBJECTS_YAML), objects_yaml(floor).as_bytes())?;
    Ok(())
}

fn write(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    std::fs::write(path, bytes).map_err(|source| WriteError::Write { path: path.to_path_buf(), source })
}

/// The binary PGM (P5) image; `None` when the pixel buffer does not match the size.
pub(crate) fn map_pgm(floor: &GeneratedFloor) -> Option<Vec<u8>> {
    if floor.pixels.len() != floor.width * floor.height {
        return None;
    }
    let mut out = format!("P5\n{} {}\n255\n", floor.width, floor.height).into_bytes();
    out.extend_from_slice(&floor.pixels);
    Some(out)
}

/// The map_server YAML. The thresholds are the ROS defaults; with them 254 reads as free,
/// 0 as occupied and 205 as unknown.
pub fn map_yaml(floor: &GeneratedFloor) -> String {
    format!(
        "image: {MAP_IMAGE}\nresolution: {}\norigin: [{}, {}, 0.0]\nnegate: 0\noccupied_thresh: 0.65\n\
         free_thresh: 0.196\nmode: trinary\n",
        num(floor.resolution),
        num(floor.origin[0]),
        num(floor.origin[1]),
    )
}

/// `objects.yaml` in the shape of docs/interfaces.md.
pub fn objects_yaml(floor: &GeneratedFloor) -> String {
    let mut s = String::from("objects:\n");
    if floor.objects.is_empty() {
        s = String::from("objects: []\n");
    }
    for o in &floor.objects {
        let f = &o.footprint;
        // Writing to a String cannot fail.
        let _ = write!(
            s,
            "  - id: {}\n    class: {}\n    x: {}\n    y: {}\n    yaw: {}\n    size: {{width: {}, depth: {}}}\n",
            scalar(&o.id),
            scalar(&o.class),
            num(f.center.x),
            num(f.center.y),
            num(f.yaw),
            num(f.width),
            num(f.depth),
        );
        if let Some((lo, hi)) = o.z_range {
            let _ = writeln!(s, "    z_range: [{}, {}]", num(lo), num(hi));
        }
    }
    s
}

/// A number with three decimals (millimetres, milliradians), never `-0.000`.
fn num(v: f64) -> String {
    let r = (v * 1000.0).round() / 1000.0;
    let r = if r == 0.0 { 0.0 } else { r };
    format!("{r:.3}")
}

/// A YAML string scalar: plain when it is an identifier-like word YAML reads back as the
/// same string, otherwise double-quoted (a JSON string is a valid YAML double-quoted scalar).
fn scalar(s: &str) -> String {
    let plain = !s.is_empty()
        && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        && s.chars().next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && !matches!(
            s.to_ascii_lowercase().as_str(),
            "true" | "false" | "yes" | "no" | "on" | "off" | "null" | "y" | "n" | "nan" | "inf"
        );
    if plain {
        s.to_string()
    } else {
        serde_json::to_string(s).unwrap_or_else(|_| format!("\"{}\"", s.escape_default()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_have_fixed_precision_and_no_negative_zero() {
        assert_eq!(num(-0.0001), "0.000");
        assert_eq!(num(1.23456), "1.235");
        assert_eq!(num(-2.0), "-2.000");
    }

    #[test]
    fn odd_strings_are_quoted() {
        assert_eq!(scalar("kitchen_table_1"), "kitchen_table_1");
        assert_eq!(scalar("yes"), "\"yes\"");
        assert_eq!(scalar("1e3"), "\"1e3\"");
        assert_eq!(scalar("a: b"), "\"a: b\"");
    }

    #[test]
    fn written_yaml_parses_back() {
        let floor = foresight_sim::demo_building();
        let v: serde_norway::Value = serde_norway::from_str(&objects_yaml(&floor)).unwrap();
        let list = v["objects"].as_sequence().unwrap();
        assert_eq!(list.len(), floor.objects.len());
        assert_eq!(list[0]["id"].as_str(), Some(floor.objects[0].id.as_str()));
        let m: serde_norway::Value = serde_norway::from_str(&map_yaml(&floor)).unwrap();
        assert_eq!(m["image"].as_str(), Some("map.pgm"));
        assert_eq!(m["mode"].as_str(), Some("trinary"));
    }
}
