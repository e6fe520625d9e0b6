//! What the predictor keeps on disk across restarts: the people's last interactions
//! (`[node] people_state_file`, `crate::people_state`) and the learned counts with the
//! prior choice (`[learning]`, `crate::learning_state`). Written atomically, at most once a
//! second for the people; a failed write is logged, counted and retried.

use super::{NodeError, Predictor};
use foresight_engine::Engine;
use std::time::{Duration, Instant};
use tracing::{info, warn};

impl Predictor {
    /// Writes people's last interactions to `people_state_file` when they changed, at
    /// most once a second (`now`: at once), atomically; a failure is logged and counted.
    pub(super) fn save_people(&mut self, now: bool) {
        let Some(path) = &self.params.people_state_file else { return };
        if !now && self.people_saved.0.elapsed() < Duration::from_secs(1) {
            return;
        }
        let people = self.engine.people_memory();
        if people == self.people_saved.1 {
            // Looked at: the next look is a second from now.
            self.people_saved.0 = Instant::now();
            return;
        }
        let state = crate::people_state::PeopleState {
            site: self.keys.site().to_owned(),
            regions: self.engine.building().regions().len(),
            people,
        };
        match crate::people_state::save(path, &state) {
            Ok(()) => self.people_saved = (Instant::now(), state.people),
            Err(e) => {
                warn!("{e}");
                self.stats.update(|s| s.people_saves_failed += 1);
            }
        }
    }

    /// Writes the learned counts to the state file when they changed since the last write
    /// (atomically; a failure is logged and counted, and retried after the next round).
    pub(super) fn save_learning(&mut self) {
        use crate::learning_state::{choice_file, save_choice, save_state, ChoiceState};
        let (Some(l), Some(site)) = (&self.params.learning, self.engine.learning()) else { return };
        let mut failed = None;
        if site.observed() != &self.saved.0 {
            match save_state(&l.state_file, site.observed()) {
                Ok(()) => self.saved.0 = site.observed().clone(),
                Err(e) => failed = Some(e),
            }
        }
        // Compared in place: the choice changes at most once per finished walk, and this
        // runs every round.
        let choice_saved = match (site.choice(), &self.saved.1) {
            (Some(c), Some(saved)) => c.totals() == saved.totals.as_slice() && c.walks() == saved.walks,
            (c, saved) => c.is_none() && saved.is_none(),
        };
        if !choice_saved {
            let choice = ChoiceState::of(site);
            match choice.as_ref().map(|c| save_choice(&choice_file(&l.state_file), c)).transpose() {
                Ok(_) => self.saved.1 = choice,
                Err(e) => failed = Some(e),
            }
        }
        if let Some(e) = failed {
            warn!("{e}");
            self.stats.update(|s| s.learning_saves_failed += 1);
        }
    }
}

/// Restores people's last interactions from `path` into `engine` (those last seen within
/// the person TTL); a snapshot of another site or building is left alone, with a warning.
pub(super) fn restore_people(engine: &mut Engine, path: &std::path::Path, site: &str) -> Result<(), NodeError> {
    let Some(state) = crate::people_state::load(path)? else { return Ok(()) };
    let regions = engine.building().regions().len();
    if state.site != site || state.regions != regions {
        warn!(
            file = %path.display(),
            "people state of site {} with {} regions, not of this one ({site}, {regions}): not restored",
            state.site,
            state.regions
        );
        return Ok(());
    }
    let restored = engine.remember(&state.people, crate::now());
    info!(file = %path.display(), restored, of = state.people.len(), "people's last interactions restored");
    Ok(())
}
