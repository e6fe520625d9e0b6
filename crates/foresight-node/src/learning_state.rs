//! The site's learned interaction counts on disk: the observed transitions only (the
//! configured model stays in its own file), in the `from,to,count` format of
//! `interaction_model.csv`, human-readable. Written atomically (a temporary file beside
//! it, then a rename), reloaded at start; a missing file is an empty state.

use foresight_core::model::{ModelError, TransitionCounts};
use foresight_engine::{LearningSettings, SiteLearning};
use foresight_files::csv_tables::{format_counts, parse_counts};
use foresight_files::LoadError;
use std::path::{Path, PathBuf};

/// What the node learns with (`[learning]`, with the configured model's counts).
#[derive(Debug, Clone, PartialEq)]
pub struct NodeLearning {
    pub state_file: PathBuf,
    /// The configured model's counts (the posterior's pseudo-counts).
    pub configured: TransitionCounts,
    /// Smoothing α, as for the configured model.
    pub alpha: f64,
    pub settings: LearningSettings,
}

/// Why the state could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum StateError {
    #[error("learning state: {0}")]
    Load(#[from] LoadError),
    #[error("learning state {}: cannot write: {source}", path.display())]
    Write { path: PathBuf, source: std::io::Error },
    #[error("learning state {}: cannot read: {source}", path.display())]
    Read { path: PathBuf, source: std::io::Error },
    #[error("learning: {0}")]
    Model(#[from] ModelError),
}

/// The counts in `path`; empty when the file does not exist yet.
pub fn load_state(path: &Path) -> Result<TransitionCounts, StateError> {
    match std::fs::read_to_string(path) {
        Ok(text) => Ok(parse_counts(path, &text)?),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(TransitionCounts::new()),
        Err(source) => Err(StateError::Read { path: path.into(), source }),
    }
}

/// Writes `counts` to `path` atomically: a reader sees the old file or the new one.
pub fn save_state(path: &Path, counts: &TransitionCounts) -> Result<(), StateError> {
    super::atomic_file::write(path, format_counts(counts).as_bytes())
        .map_err(|source| StateError::Write { path: path.into(), source })
}

/// The site's learning, with the state file's counts loaded.
pub fn open(learning: &NodeLearning) -> Result<SiteLearning, StateError> {
    let mut site = SiteLearning::new(learning.configured.clone(), learning.alpha, learning.settings.clone())?;
    site.set_observed(load_state(&learning.state_file)?);
    Ok(site)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn state_round_trips_atomically_and_bad_files_name_the_line() {
        let dir = std::env::temp_dir().join(format!("foresight-learning-{}", std::process::id()));
        let path = dir.join("site").join("learned.csv");
        assert_eq!(load_state(&path).unwrap(), TransitionCounts::new(), "no file yet: nothing learned");
        let mut c = TransitionCounts::new();
        c.add("cup", "table", 3);
        c.add("bed", "toilet", 1);
        save_state(&path, &c).unwrap();
        assert_eq!(load_state(&path).unwrap(), c);
        assert!(!dir.join("site").join("learned.csv.tmp").exists());
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "from,to,count\nbed,toilet,1\ncup,table,3\n");
        std::fs::write(&path, "from,to,count\ncup,table,3\nbed,toilet,many\n").unwrap();
        let e = load_state(&path).unwrap_err().to_string();
        assert!(e.contains("learned.csv") && e.contains('3') && e.contains("many"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
