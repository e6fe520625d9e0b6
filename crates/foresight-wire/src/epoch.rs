//! The leadership epoch of beliefs and placements, on the reader's side.
//!
//! Every `GoalBelief` and `Placement` carries the epoch of the predictor that published
//! it (`foresight_engine::Leadership` on the publisher's side). When an active predictor
//! is replaced, the new one's epoch is higher; a paused old leader that resumes may put a
//! few more messages before it notices, and those carry its old epoch. A reader keeps
//! the highest epoch seen and ignores what comes below it.

/// The highest epoch seen by one reader of one site.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct EpochGate {
    highest: u64,
}

impl EpochGate {
    /// Whether a message of `epoch` is current: at least the highest seen (which it then
    /// becomes). A message below it is from a superseded predictor.
    pub fn admit(&mut self, epoch: u64) -> bool {
        if epoch < self.highest {
            return false;
        }
        self.highest = epoch;
        true
    }

    /// The highest epoch seen (0 before any message).
    pub fn highest(&self) -> u64 {
        self.highest
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_below_the_highest_epoch_seen_are_ignored() {
        let mut gate = EpochGate::default();
        assert!(gate.admit(500), "the first leader");
        assert!(gate.admit(500), "the same leader again");
        assert!(gate.admit(2_000), "a new leader");
        assert!(!gate.admit(500), "the old leader resumed");
        assert!(gate.admit(2_000));
        assert_eq!(gate.highest(), 2_000);
    }
}
