//! `objects.yaml`: the semantic layer (docs/interfaces.md). Unknown keys are ignored, since
//! files from other tools carry more; every value we use is checked.

use super::error::LoadError;
use super::map::{check_nesting, FileLimits};
use foresight_core::geometry::Footprint;
use foresight_core::objects::SemanticObject;
use nalgebra::Point2;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

#[derive(Debug, Deserialize)]
struct RawFile {
    objects: Vec<RawObject>,
}

#[derive(Debug, Deserialize)]
struct RawObject {
    id: String,
    class: String,
    x: f64,
    y: f64,
    /// Optional: an axis-aligned footprint when absent.
    #[serde(default)]
    yaw: f64,
    size: RawSize,
    z_range: Option<[f64; 2]>,
}

#[derive(Debug, Deserialize)]
struct RawSize {
    width: f64,
    depth: f64,
}

/// Parses `objects.yaml`; `aliases` maps classes onto the model's vocabulary
/// (`dining_table: table`). Numbers are validated later, against the map.
pub fn parse_objects(
    path: &Path,
    text: &str,
    aliases: &BTreeMap<String, String>,
) -> Result<Vec<SemanticObject>, LoadError> {
    parse_objects_within(path, text, aliases, &FileLimits::default())
}

/// [`parse_objects`] within `limits` (nesting before parsing, then the object count).
pub fn parse_objects_within(
    path: &Path,
    text: &str,
    aliases: &BTreeMap<String, String>,
    limits: &FileLimits,
) -> Result<Vec<SemanticObject>, LoadError> {
    check_nesting(path, text, limits.max_nesting)?;
    let raw: RawFile =
        serde_norway::from_str(text).map_err(|e| LoadError::invalid(path, format!("malformed objects file: {e}")))?;
    if raw.objects.len() > limits.max_objects {
        return Err(LoadError::invalid(
            path,
            format!(
                "{} objects is more than the limit of {} (`scenario.max_objects`)",
                raw.objects.len(),
                limits.max_objects
            ),
        ));
    }
    Ok(raw
        .objects
        .into_iter()
        .map(|o| SemanticObject {
            class: aliases.get(&o.class).cloned().unwrap_or(o.class),
            id: o.id,
            footprint: Footprint {
                center: Point2::new(o.x, o.y),
                yaw: o.yaw,
                width: o.size.width,
                depth: o.size.depth,
            },
            z_range: o.z_range.map(|[a, b]| (a, b)),
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_interfaces_example_and_ignores_unknown_keys() {
        let text = "objects:\n  - id: kitchen_table_1\n    class: dining_table\n    label: whatever\n    x: 1.20\n    y: 3.40\n    yaw: 0.5\n    size: {width: 1.6, depth: 0.9}\n    z_range: [0.0, 0.75]\n";
        let aliases = BTreeMap::from([("dining_table".to_string(), "table".to_string())]);
        let o = parse_objects(Path::new("objects.yaml"), text, &aliases).unwrap();
        assert_eq!(o.len(), 1);
        assert_eq!(o[0].class, "table");
        assert_eq!(o[0].footprint.width, 1.6);
        assert_eq!(o[0].z_range, Some((0.0, 0.75)));
    }

    #[test]
    fn objects_are_bounded_in_count_nesting_and_alias_expansion() {
        let one = "  - {id: o, class: cup, x: 1, y: 1, yaw: 0, size: {width: 1, depth: 1}}\n";
        let many = format!("objects:\n{}", one.repeat(11));
        let limits = FileLimits { max_objects: 10, ..FileLimits::default() };
        let e = parse_objects_within(Path::new("o.yaml"), &many, &BTreeMap::new(), &limits).unwrap_err();
        assert!(e.to_string().contains("11 objects is more than the limit of 10"), "{e}");
        let deep = format!("objects: {}{}", "[".repeat(100_000), "]".repeat(100_000));
        let e = parse_objects(Path::new("o.yaml"), &deep, &BTreeMap::new()).unwrap_err().to_string();
        assert!(e.contains("o.yaml: nested 100001 levels deep"), "{e}");
        // A billion laughs: nine levels of ten aliases each would expand to 10^9 strings.
        let mut bomb = String::from("a0: &a0 [\"lol\"]\n");
        for i in 1..10 {
            let prev = format!("*a{}", i - 1);
            bomb.push_str(&format!("a{i}: &a{i} [{}]\n", vec![prev; 10].join(", ")));
        }
        bomb.push_str("objects: *a9\n");
        let e = parse_objects(Path::new("o.yaml"), &bomb, &BTreeMap::new()).unwrap_err().to_string();
        assert!(e.contains("o.yaml: malformed objects file"), "{e}");
    }

    #[test]
    fn malformed_yaml_names_file_and_line() {
        let text = "objects:\n  - id: a\n    class: cup\n    x: 1\n    size: {width: 1, depth: 1}\n";
        let e = parse_objects(Path::new("s/objects.yaml"), text, &BTreeMap::new()).unwrap_err().to_string();
        assert!(e.contains("s/objects.yaml") && e.contains("missing field `y`") && e.contains("line"), "{e}");
        let e = parse_objects(Path::new("objects.yaml"), "objects: [", &BTreeMap::new()).unwrap_err().to_string();
        assert!(e.contains("objects.yaml"), "{e}");
    }
}
