//! The semantic layer: objects with a class and a 2D footprint (docs/method.md §1).

use super::geometry::{Aabb, Footprint};
use nalgebra::Point2;

/// One object of the semantic map, validated: finite numbers, non-negative size.
#[derive(Debug, Clone, PartialEq)]
pub struct SemanticObject {
    /// Unique id in the semantic map.
    pub id: String,
    /// Object class (`table`, `cup`...), already mapped through the config's aliases.
    pub class: String,
    pub footprint: Footprint,
    /// Optional vertical extent `[bottom, top]` in metres.
    pub z_range: Option<(f64, f64)>,
}

impl SemanticObject {
    pub fn center(&self) -> Point2<f64> {
        self.footprint.center
    }
    pub fn aabb(&self) -> Aabb {
        self.footprint.aabb()
    }
}

/// What can be wrong with a set of objects. Every variant names the object.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ObjectError {
    #[error("object `{0}`: duplicate id")]
    DuplicateId(String),
    #[error("object `{id}`: field `{field}` is not a finite number")]
    NotFinite { id: String, field: &'static str },
    #[error("object `{id}`: field `{field}` is negative ({value})")]
    NegativeSize { id: String, field: &'static str, value: f64 },
    #[error("object `{id}`: z_range [{lo}, {hi}] has bottom above top")]
    InvertedZRange { id: String, lo: f64, hi: f64 },
    #[error("object `{id}`: centre ({x:.3}, {y:.3}) is outside the map")]
    OutsideMap { id: String, x: f64, y: f64 },
    #[error("object with an empty id (entry {0})")]
    EmptyId(usize),
    #[error("object `{0}`: empty class")]
    EmptyClass(String),
}

/// Checks ids, numbers and sizes; `inside` tells whether a point lies on the map.
pub fn validate_objects(objects: &[SemanticObject], inside: impl Fn(Point2<f64>) -> bool) -> Result<(), ObjectError> {
    let mut seen = std::collections::HashSet::new();
    for (i, o) in objects.iter().enumerate() {
        if o.id.is_empty() {
            return Err(ObjectError::EmptyId(i));
        }
        if !seen.insert(o.id.as_str()) {
            return Err(ObjectError::DuplicateId(o.id.clone()));
        }
        if o.class.is_empty() {
            return Err(ObjectError::EmptyClass(o.id.clone()));
        }
        let f = &o.footprint;
        let mut fields = vec![
            ("x", f.center.x),
            ("y", f.center.y),
            ("yaw", f.yaw),
            ("size.width", f.width),
            ("size.depth", f.depth),
        ];
        if let Some((lo, hi)) = o.z_range {
            fields.push(("z_range", lo));
            fields.push(("z_range", hi));
        }
        for (field, v) in fields {
            if !v.is_finite() {
                return Err(ObjectError::NotFinite { id: o.id.clone(), field });
            }
        }
        for (field, v) in [("size.width", f.width), ("size.depth", f.depth)] {
            if v < 0.0 {
                return Err(ObjectError::NegativeSize { id: o.id.clone(), field, value: v });
            }
        }
        if let Some((lo, hi)) = o.z_range {
            if lo > hi {
                return Err(ObjectError::InvertedZRange { id: o.id.clone(), lo, hi });
            }
        }
        if !inside(f.center) {
            return Err(ObjectError::OutsideMap { id: o.id.clone(), x: f.center.x, y: f.center.y });
        }
    }
    Ok(())
}
