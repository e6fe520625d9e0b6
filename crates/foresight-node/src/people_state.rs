//! What the node remembers of people across a restart (`[node] people_state_file`): each
//! tracked person's last interaction region and class, and when they were last seen
//! ([`PersonMemory`]), as JSON. Written atomically (a temporary file beside it, then a
//! rename) at most once a second while it changes, and at shutdown; read at start, where
//! people last seen longer ago than the person TTL are left out ([`Engine::remember`]).
//!
//! [`Engine::remember`]: foresight_engine::Engine::remember

use foresight_engine::PersonMemory;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The file's content: the site and its number of regions (a snapshot of another building
/// is not restored), and the people.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct PeopleState {
    pub site: String,
    pub regions: usize,
    pub people: Vec<PersonMemory>,
}

/// Why the people's state could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum PeopleStateError {
    #[error("people state {}: cannot read: {source}", path.display())]
    Read { path: PathBuf, source: std::io::Error },
    #[error("people state {}: line {line}, column {column}: {reason}", path.display())]
    Parse { path: PathBuf, line: usize, column: usize, reason: String },
    #[error("people state {}: cannot write: {source}", path.display())]
    Write { path: PathBuf, source: std::io::Error },
}

/// The largest state file read (256 people at the default bounds take about 40 KB).
const MAX_BYTES: u64 = 64 << 20;

/// The state in `path`; `None` when the file does not exist yet.
pub fn load(path: &Path) -> Result<Option<PeopleState>, PeopleStateError> {
    let read = |source| PeopleStateError::Read { path: path.into(), source };
    match std::fs::metadata(path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(read(e)),
        Ok(m) if m.len() > MAX_BYTES => {
            return Err(read(std::io::Error::other(format!("{} bytes, more than {MAX_BYTES}", m.len()))))
        }
        Ok(_) => {}
    }
    let text = std::fs::read_to_string(path).map_err(read)?;
    serde_json::from_str(&text).map(Some).map_err(|e| PeopleStateError::Parse {
        path: path.into(),
        line: e.line(),
        column: e.column(),
        reason: e.to_string(),
    })
}

/// Writes `state` to `path` atomically: a reader sees the old file or the new one.
pub fn save(path: &Path, state: &PeopleState) -> Result<(), PeopleStateError> {
    let text = serde_json::to_string_pretty(state).expect("the state serializes");
    super::atomic_file::write(path, text.as_bytes())
        .map_err(|source| PeopleStateError::Write { path: path.into(), source })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_state_round_trips_and_a_bad_file_names_its_line() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("state").join("people.json");
        assert_eq!(load(&path).unwrap(), None, "no file yet");
        let state = PeopleState {
            site: "ward3".into(),
            regions: 7,
            people: vec![PersonMemory {
                person_id: "p1".into(),
                last_region: 3,
                last_class: Some("bed".into()),
                last_interaction: 1_800_000_000.5,
                last_seen: 1_800_000_004.25,
            }],
        };
        save(&path, &state).unwrap();
        assert_eq!(load(&path).unwrap(), Some(state));
        assert!(!path.with_extension("json.tmp").exists());
        std::fs::write(&path, "{\n  \"site\": \"ward3\",\n  \"regions\": \"seven\"\n}").unwrap();
        let e = load(&path).unwrap_err().to_string();
        assert!(e.contains("people.json") && e.contains("line 3"), "{e}");
    }
}
