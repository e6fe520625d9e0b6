//! The site's learned interaction counts on disk: the observed transitions only (the
//! configured model stays in its own file), in the `from,to,count` format of
//! `interaction_model.csv`, human-readable. Written atomically (a temporary file beside
//! it, then a rename), reloaded at start; a missing file is an empty state.
//!
//! Beside it, `NAME.choice.json` keeps the prior choice's totals (how well the configured
//! model and the posterior predicted the site's finished walks, `foresight_engine`'s
//! learning), so that a restarted node predicts with the same prior.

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
    #[error("prior choice {}: {source}", path.display())]
    Choice { path: PathBuf, source: serde_json::Error },
    #[error("prior choice {}: {what}", path.display())]
    ChoiceInvalid { path: PathBuf, what: String },
    #[error("site fit {}: {what}", path.display())]
    FitInvalid { path: PathBuf, what: String },
}

/// The prior choice's state: per candidate (`configured`, `learned`), the total of its
/// walk scores, and how many walks were scored.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChoiceState {
    pub candidates: Vec<String>,
    pub totals: Vec<f64>,
    pub walks: u64,
}

/// The candidates' names, in the engine's order.
pub(crate) const CANDIDATES: [&str; 2] = ["configured", "learned"];

impl ChoiceState {
    pub fn of(site: &SiteLearning) -> Option<Self> {
        site.choice().map(|c| Self {
            candidates: CANDIDATES.map(String::from).to_vec(),
            totals: c.totals().to_vec(),
            walks: c.walks(),
        })
    }
}

/// Where a site's fit (`foresight model fit DIR --install`) is kept beside `state_file`:
/// `learned/SITE.csv` → `learned/SITE.fit.toml`.
pub fn fit_file(state_file: &Path) -> PathBuf {
    state_file.with_extension("fit.toml")
}

/// The two tables of a site fit the node uses (docs/interfaces.md, "Site fit"); the
/// file's `[fit]` table (provenance) is for people and is not read.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
pub struct SiteFit {
    pub likelihood: foresight_core::belief::LikelihoodParams,
    pub filter: foresight_core::filter::FilterParams,
}

/// The fit in `path`, validated; `None` when the file does not exist.
pub(crate) fn load_fit(path: &Path) -> Result<Option<SiteFit>, StateError> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(source) => return Err(StateError::Read { path: path.into(), source }),
    };
    let invalid = |what: String| StateError::FitInvalid { path: path.into(), what };
    let fit: SiteFit = toml::from_str(&text).map_err(|e| invalid(e.message().to_string()))?;
    fit.likelihood.validate().map_err(|e| invalid(format!("likelihood.{e}")))?;
    fit.filter.validate().map_err(|e| invalid(format!("filter.{e}")))?;
    Ok(Some(fit))
}

/// Where the choice of `state_file` is kept: `learned/SITE.csv` → `learned/SITE.choice.json`.
pub fn choice_file(state_file: &Path) -> PathBuf {
    state_file.with_extension("choice.json")
}

/// The choice in `path`; `None` when the file does not exist yet.
pub fn load_choice(path: &Path) -> Result<Option<ChoiceState>, StateError> {
    let text = match std::fs::read_to_string(path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(source) => return Err(StateError::Read { path: path.into(), source }),
    };
    let state: ChoiceState =
        serde_json::from_str(&text).map_err(|source| StateError::Choice { path: path.into(), source })?;
    let invalid = |what: String| StateError::ChoiceInvalid { path: path.into(), what };
    if state.candidates != CANDIDATES {
        return Err(invalid(format!("candidates must be {CANDIDATES:?}, not {:?}", state.candidates)));
    }
    if state.totals.len() != CANDIDATES.len() || !state.totals.iter().all(|t| t.is_finite() && *t <= 0.0) {
        return Err(invalid(format!("totals must be two finite numbers ≤ 0, not {:?}", state.totals)));
    }
    Ok(Some(state))
}

/// Writes the choice atomically.
pub(crate) fn save_choice(path: &Path, state: &ChoiceState) -> Result<(), StateError> {
    let text = serde_json::to_string_pretty(state).expect("plain data") + "\n";
    super::atomic_file::write(path, text.as_bytes()).map_err(|source| StateError::Write { path: path.into(), source })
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
    if let Some(c) = load_choice(&choice_file(&learning.state_file))? {
        site.set_choice_totals(c.totals, c.walks);
    }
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

    #[test]
    fn the_choice_round_trips_and_bad_files_are_named() {
        let dir = std::env::temp_dir().join(format!("foresight-choice-{}", std::process::id()));
        let path = choice_file(&dir.join("ward.csv"));
        assert_eq!(path, dir.join("ward.choice.json"));
        assert_eq!(load_choice(&path).unwrap(), None);
        let state =
            ChoiceState { candidates: CANDIDATES.map(String::from).to_vec(), totals: vec![-12.5, -10.0], walks: 7 };
        save_choice(&path, &state).unwrap();
        assert_eq!(load_choice(&path).unwrap(), Some(state));
        // The restored choice is the engine's: the posterior is 2.5 nats ahead.
        let mut site = SiteLearning::new(TransitionCounts::new(), 1.0, LearningSettings::default()).unwrap();
        site.set_choice_totals(vec![-12.5, -10.0], 7);
        assert_eq!(site.prior_in_use(), foresight_engine::PriorInUse::Learned);
        std::fs::write(&path, "{\"candidates\": [\"configured\", \"learned\"], \"totals\": [1.0, -2.0], \"walks\": 1}")
            .unwrap();
        let e = load_choice(&path).unwrap_err().to_string();
        assert!(e.contains("ward.choice.json") && e.contains("≤ 0"), "{e}");
        std::fs::write(&path, "{\"candidates\": [\"configured\"],\n \"totals\": oops}").unwrap();
        let e = load_choice(&path).unwrap_err().to_string();
        assert!(e.contains("ward.choice.json") && e.contains("line 2"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
