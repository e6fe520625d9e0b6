//! The one module that touches the file system: loaders that turn files into validated
//! core types, with errors that name the file and the line, field or object; and the
//! scenario writer for generated floors.
pub mod csv_tables;
pub mod error;
pub mod map;
pub mod objects;
pub mod scenario;
pub mod trajectories;
pub mod writer;

pub use error::LoadError;
pub use scenario::{load_scenario, LoadOptions, Loaded, ModelSource};

/// The true behaviour of the simulated people (`config/behaviour.csv`, raw weights in the
/// `from,to,count` format), embedded. Only the benchmark reads it; the predictor never does.
pub const BEHAVIOUR_CSV: &str = include_str!("../../config/behaviour.csv");

/// The embedded behaviour table, parsed.
pub fn default_behaviour() -> crate::eval::behaviour::Behaviour {
    let counts = csv_tables::parse_counts(std::path::Path::new("<built-in config/behaviour.csv>"), BEHAVIOUR_CSV)
        .expect("the embedded behaviour table is valid (tested)");
    crate::eval::behaviour::Behaviour::new(&counts)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `config/interaction_model.csv` is exactly what the deterministic generator makes
    /// from `config/behaviour.csv` (regenerate: `foresight eval --write-training-model FILE`).
    #[test]
    fn default_model_is_the_generated_one() {
        let generated = csv_tables::format_counts(&crate::eval::behaviour::training_counts(&default_behaviour()));
        assert_eq!(scenario::DEFAULT_MODEL_CSV, generated);
        let total: u64 = csv_tables::parse_counts(std::path::Path::new("m"), &generated).unwrap().total();
        assert_eq!(total, crate::eval::behaviour::TRAINING_TRANSITIONS as u64);
    }
}
