//! Replay: a recording's inputs through an [`Engine`], each decoded and validated as the
//! node's intake does it, robots appearing and leaving as recorded, and a belief round at
//! each recorded round's time. Each round's beliefs and placements are the messages the
//! node builds ([`foresight_wire::round_messages`]) and, when the recording holds
//! the node's outputs, are compared with them byte for byte.

use super::reader::Event;
use foresight_engine::Engine;
use foresight_wire::{proto, round_messages, SiteLevels};
use prost::Message as _;
use std::time::{Duration, Instant};

/// How fast to replay.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Pacing {
    AsFastAsPossible,
    /// This many times the recording's own pace (1: real time).
    Speed(f64),
}

/// One replayed round: its time and outputs.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayRound {
    pub now: f64,
    pub beliefs: Vec<proto::GoalBelief>,
    pub placements: Vec<proto::Placement>,
}

/// What a replay did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReplayStats {
    /// Input samples given to the engine, and those of them that did not decode or validate
    /// (dropped, as the node drops them).
    pub inputs: u64,
    pub rejected: u64,
    /// Input samples on another building level than the site's (not admitted, as the node
    /// does not admit them; not in `rejected`).
    pub other_level: u64,
    pub robot_events: u64,
    pub rounds: u64,
    pub beliefs: u64,
    pub placements: u64,
    /// Rounds whose outputs were compared with recorded ones, and those of them whose
    /// messages were all byte-identical.
    pub rounds_compared: u64,
    pub rounds_identical: u64,
    /// Recorded and replayed placements compared (matched by robot), and those with the
    /// same target.
    pub placements_compared: u64,
    pub placements_same_target: u64,
    /// From the first to the last event of the recording, seconds of recorded time.
    pub recorded_span_s: f64,
    /// Wall time the replay took.
    pub wall_s: f64,
}

impl ReplayStats {
    /// Recorded time per wall time.
    pub fn speed_up(&self) -> f64 {
        self.recorded_span_s / self.wall_s.max(1e-9)
    }
}

/// One round of `engine` at `now`, as the node's messages on the site's `level`, published
/// with `epoch` (the recorded round's: it names the publisher, it is not computed).
pub fn round(engine: &mut Engine, now: f64, epoch: u64, level: &SiteLevels) -> ReplayRound {
    let (beliefs, placements) = round_messages(&engine.round(now), epoch, level);
    ReplayRound { now, beliefs, placements }
}

/// Replays `events` (one recording's, or several in order) through `engine` on the site's
/// `level` (inputs admitted by its rule, as the node admits them: [`SiteLevels`]), calling
/// `on_round` after each round with its outputs, the replay's counts so far (that round
/// included; `wall_s` is set at the end) and the engine (its counters). `compare`: the
/// recording holds the node's outputs, so compare each round's with them.
pub fn replay(
    events: &[Event],
    engine: &mut Engine,
    level: &SiteLevels,
    pacing: Pacing,
    compare: bool,
    mut on_round: impl FnMut(&ReplayRound, &ReplayStats, &Engine),
) -> ReplayStats {
    let mut stats = ReplayStats::default();
    let started = Instant::now();
    let first = events.iter().find_map(Event::time);
    let last = events.iter().rev().find_map(Event::time);
    stats.recorded_span_s = match (first, last) {
        (Some(a), Some(b)) => (b - a).max(0.0),
        _ => 0.0,
    };
    let mut i = 0;
    while i < events.len() {
        let event = &events[i];
        i += 1;
        if let (Pacing::Speed(speed), Some(t0), Some(t)) = (pacing, first, event.time()) {
            let due = Duration::from_secs_f64(((t - t0) / speed).max(0.0));
            if let Some(wait) = due.checked_sub(started.elapsed()) {
                std::thread::sleep(wait);
            }
        }
        match event {
            Event::Input { kind, payload, received, .. } => {
                stats.inputs += 1;
                match kind.decode(payload, level) {
                    // Admitted as the node admitted it: with the receive time it recorded.
                    Ok((level, o)) => {
                        engine.observe_received_on(level, o, *received);
                    }
                    Err(e) if e.is_other_level() => stats.other_level += 1,
                    Err(_) => stats.rejected += 1,
                }
            }
            Event::RobotAlive { robot_id, alive, .. } => {
                stats.robot_events += 1;
                engine.robot_alive(robot_id, *alive);
            }
            Event::RobotLease { robot_id, lease_s, .. } => {
                stats.robot_events += 1;
                engine.robot_lease(robot_id, *lease_s);
            }
            Event::Round { now, epoch } => {
                let out = round(engine, *now, *epoch, level);
                stats.rounds += 1;
                stats.beliefs += out.beliefs.len() as u64;
                stats.placements += out.placements.len() as u64;
                // The recorded outputs of this round follow it.
                let recorded_end = events[i..]
                    .iter()
                    .position(|e| !matches!(e, Event::Belief { .. } | Event::Placement { .. }))
                    .map_or(events.len(), |n| i + n);
                if compare {
                    compare_round(&out, &events[i..recorded_end], &mut stats);
                }
                i = recorded_end;
                on_round(&out, &stats, engine);
            }
            Event::Belief { .. } | Event::Placement { .. } => {}
        }
    }
    stats.wall_s = started.elapsed().as_secs_f64();
    stats
}

fn compare_round(out: &ReplayRound, recorded: &[Event], stats: &mut ReplayStats) {
    stats.rounds_compared += 1;
    let mine: Vec<Vec<u8>> =
        out.beliefs.iter().map(|b| b.encode_to_vec()).chain(out.placements.iter().map(|p| p.encode_to_vec())).collect();
    let theirs: Vec<&[u8]> = recorded
        .iter()
        .filter_map(|e| match e {
            Event::Belief { payload, .. } | Event::Placement { payload, .. } => Some(&payload[..]),
            _ => None,
        })
        .collect();
    if mine.len() == theirs.len() && mine.iter().zip(&theirs).all(|(a, b)| a[..] == **b) {
        stats.rounds_identical += 1;
    }
    for e in recorded {
        let Event::Placement { payload, .. } = e else { continue };
        let Ok(recorded) = proto::Placement::decode(&payload[..]) else { continue };
        stats.placements_compared += 1;
        if out.placements.iter().any(|p| p.robot_id == recorded.robot_id && p.target == recorded.target) {
            stats.placements_same_target += 1;
        }
    }
}
