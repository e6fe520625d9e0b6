//! The one module that touches the file system: loaders that turn files into validated
//! core types, with errors that name the file and the line, field or object; and the
//! scenario writer for generated floors.
pub mod building;
pub mod building_yaml;
pub mod csv_tables;
mod error;
pub mod map;
pub mod objects;
pub mod rmf_building;
pub mod scenario;
pub mod trajectories;
pub mod writer;

pub use error::LoadError;
pub use scenario::{load_scenario, LoadOptions, Loaded, ModelSource};
