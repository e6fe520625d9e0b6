//! Active/standby leadership of the predictors of one site, sans-IO.
//!
//! Several predictor processes may run per site; every one takes every input and keeps
//! its engine warm, but only the *active* one publishes beliefs and placements. The
//! decision is made here from what liveliness tells (which predictors are alive, which of
//! them hold a leader token and with which epoch) and from explicit time; the node only
//! declares and watches the tokens.
//!
//! The rules:
//! - **Claim.** A standby that has watched the site for `settle_s` (so that it has seen
//!   the existing tokens), sees no live leader, and has the smallest id among the live
//!   predictors, becomes active with an epoch above every epoch it has seen and no
//!   lower than the clock in milliseconds (so that a predictor restarted with no memory
//!   still gets a higher epoch than its previous life, on a clock that moves forward).
//! - **Yield.** An active predictor that sees another leader with a higher epoch (equal
//!   epochs: the smaller id) steps down.
//! - **Stall.** An active predictor whose clock jumped by more than `lease_s` between two
//!   ticks (the process was paused, or starved) steps down *before* it publishes again:
//!   its peers have expired its tokens meanwhile and may have elected another. It then
//!   waits `settle_s` like a new predictor before it may claim again.
//!
//! Every belief and placement carries the epoch of the predictor that published it;
//! readers keep the highest epoch seen and ignore messages below it (`EpochGate` in
//! `foresight-wire`), so a resumed old leader's last messages are recognisably stale.

use foresight_core::tracking::Stamp;
use std::collections::{BTreeMap, BTreeSet};

/// How the predictors of a site elect their active one.
#[derive(Debug, Clone, PartialEq)]
pub struct LeadershipSettings {
    /// A tick gap beyond this (seconds) means the process stalled: step down. Set it to
    /// the Zenoh lease, after which peers have expired this process's tokens.
    pub lease_s: f64,
    /// How long a predictor watches before it may claim (seconds): long enough for the
    /// existing tokens to arrive.
    pub settle_s: f64,
}

impl Default for LeadershipSettings {
    fn default() -> Self {
        Self { lease_s: 1.0, settle_s: 0.5 }
    }
}

/// This predictor's role.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    Standby,
    Active { epoch: u64 },
}

/// A change of role, for the node to act on (declare or undeclare the leader token).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Transition {
    /// Became active with this epoch.
    Claimed { epoch: u64 },
    /// Stepped down.
    SteppedDown { epoch: u64, why: StepDown },
}

/// Why an active predictor stepped down.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepDown {
    /// Another leader holds a higher epoch.
    Superseded { by_epoch: u64 },
    /// The clock jumped by more than the lease between two ticks.
    Stalled { gap_s: f64 },
}

/// The election state of one predictor.
#[derive(Debug, Clone)]
pub struct Leadership {
    me: String,
    settings: LeadershipSettings,
    /// Live predictors (their liveliness tokens), this one included.
    peers: BTreeSet<String>,
    /// Leader tokens seen live, by predictor id: their epochs.
    leaders: BTreeMap<String, u64>,
    /// The highest epoch ever seen (own included).
    max_epoch: u64,
    role: Role,
    /// When this predictor last started to watch (start, or a step-down).
    watching_since: Stamp,
    last_tick: Option<Stamp>,
}

impl Leadership {
    /// A standby predictor with id `me`, watching from `now`.
    pub fn new(me: impl Into<String>, settings: LeadershipSettings, now: Stamp) -> Self {
        let me = me.into();
        Self {
            peers: BTreeSet::from([me.clone()]),
            me,
            settings,
            leaders: BTreeMap::new(),
            max_epoch: 0,
            role: Role::Standby,
            watching_since: now,
            last_tick: None,
        }
    }

    pub fn role(&self) -> Role {
        self.role
    }

    /// The epoch to publish with, when active.
    pub fn epoch(&self) -> Option<u64> {
        match self.role {
            Role::Active { epoch } => Some(epoch),
            Role::Standby => None,
        }
    }

    /// A predictor's liveliness token appeared or disappeared.
    pub fn peer(&mut self, id: &str, alive: bool) {
        if alive {
            self.peers.insert(id.to_owned());
        } else if id != self.me {
            self.peers.remove(id);
        }
    }

    /// A leader token `(id, epoch)` appeared or disappeared. This predictor's own token
    /// is its own business and ignored here.
    pub fn leader(&mut self, id: &str, epoch: u64, alive: bool) {
        if id == self.me {
            return;
        }
        self.max_epoch = self.max_epoch.max(epoch);
        if alive {
            self.leaders.insert(id.to_owned(), epoch);
        } else if self.leaders.get(id) == Some(&epoch) {
            self.leaders.remove(id);
        }
    }

    /// The strongest other leader: highest epoch, then smallest id.
    fn strongest_other(&self) -> Option<(u64, &str)> {
        self.leaders.iter().map(|(id, &e)| (e, id.as_str())).max_by(|a, b| a.0.cmp(&b.0).then_with(|| b.1.cmp(a.1)))
    }

    /// Applies the rules at `now` (call it before every publication and periodically,
    /// at least every `lease_s / 2`). Returns the change of role, if any.
    pub fn tick(&mut self, now: Stamp) -> Option<Transition> {
        let gap = self.last_tick.map_or(0.0, |t| now - t);
        self.last_tick = Some(now);
        if let Role::Active { epoch } = self.role {
            let why = if gap > self.settings.lease_s {
                Some(StepDown::Stalled { gap_s: gap })
            } else {
                self.strongest_other()
                    .filter(|&(e, id)| e > epoch || (e == epoch && id < self.me.as_str()))
                    .map(|(by_epoch, _)| StepDown::Superseded { by_epoch })
            };
            let why = why?;
            self.role = Role::Standby;
            self.watching_since = now;
            return Some(Transition::SteppedDown { epoch, why });
        }
        let settled = now - self.watching_since >= self.settings.settle_s;
        let first = self.peers.iter().next().is_some_and(|p| *p == self.me);
        if !settled || !first || !self.leaders.is_empty() {
            return None;
        }
        let clock_ms = if now.is_finite() && now > 0.0 { (now * 1e3) as u64 } else { 0 };
        let epoch = (self.max_epoch + 1).max(clock_ms);
        self.max_epoch = epoch;
        self.role = Role::Active { epoch };
        Some(Transition::Claimed { epoch })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings() -> LeadershipSettings {
        LeadershipSettings { lease_s: 1.0, settle_s: 0.5 }
    }

    #[test]
    fn a_lone_predictor_claims_once_settled_with_the_clock_as_epoch() {
        let mut l = Leadership::new("b", settings(), 100.0);
        assert_eq!(l.tick(100.2), None, "still settling");
        assert_eq!(l.tick(100.5), Some(Transition::Claimed { epoch: 100_500 }));
        assert_eq!(l.epoch(), Some(100_500));
        assert_eq!(l.tick(100.6), None, "stays active");
    }

    #[test]
    fn the_smallest_live_id_claims_and_the_other_waits_for_its_token() {
        let (mut a, mut b) = (Leadership::new("a", settings(), 0.0), Leadership::new("b", settings(), 0.0));
        a.peer("b", true);
        b.peer("a", true);
        assert_eq!(b.tick(1.0), None, "b is not the smallest id");
        assert_eq!(a.tick(1.0), Some(Transition::Claimed { epoch: 1000 }));
        b.leader("a", 1000, true);
        // a dies: its peer and leader tokens go; b claims above a's epoch.
        b.leader("a", 1000, false);
        b.peer("a", false);
        assert_eq!(b.tick(1.1), Some(Transition::Claimed { epoch: 1100 }));
        // Epochs rise above the highest seen even when the clock is behind.
        let mut c = Leadership::new("c", settings(), 0.0);
        c.leader("x", 5_000, true);
        c.leader("x", 5_000, false);
        assert_eq!(c.tick(1.0), Some(Transition::Claimed { epoch: 5_001 }));
    }

    #[test]
    fn a_stalled_leader_steps_down_before_publishing_and_a_higher_epoch_wins() {
        let mut a = Leadership::new("a", settings(), 0.0);
        assert_eq!(a.tick(0.5), Some(Transition::Claimed { epoch: 500 }));
        assert_eq!(a.tick(0.9), None);
        // Paused for 3 s: the first tick after resuming steps down.
        let t = a.tick(3.9);
        assert!(
            matches!(t, Some(Transition::SteppedDown { epoch: 500, why: StepDown::Stalled { gap_s } }) if (gap_s - 3.0).abs() < 1e-9),
            "{t:?}"
        );
        assert_eq!(a.epoch(), None);
        // Meanwhile b took over with a higher epoch; a learns it and stays standby.
        a.leader("b", 2_000, true);
        assert_eq!(a.tick(5.0), None);
        // Two actives after a partition: the lower epoch yields, the higher stays.
        let mut c = Leadership::new("c", settings(), 0.0);
        assert_eq!(c.tick(0.5), Some(Transition::Claimed { epoch: 500 }));
        c.leader("b", 2_000, true);
        assert_eq!(
            c.tick(0.6),
            Some(Transition::SteppedDown { epoch: 500, why: StepDown::Superseded { by_epoch: 2_000 } })
        );
        let mut d = Leadership::new("d", settings(), 0.0);
        assert_eq!(d.tick(3.0), Some(Transition::Claimed { epoch: 3_000 }));
        d.leader("b", 2_000, true);
        assert_eq!(d.tick(3.1), None, "the higher epoch keeps leading");
        // Equal epochs: the smaller id wins.
        d.leader("a", 3_000, true);
        assert!(matches!(d.tick(3.2), Some(Transition::SteppedDown { .. })));
    }

    #[test]
    fn a_stepped_down_leader_settles_again_before_reclaiming() {
        let mut a = Leadership::new("a", settings(), 0.0);
        a.tick(0.5);
        assert!(matches!(a.tick(2.0), Some(Transition::SteppedDown { .. })));
        assert_eq!(a.tick(2.2), None, "watching again");
        assert_eq!(a.tick(2.5), Some(Transition::Claimed { epoch: 2_500 }), "no other leader appeared");
    }
}
