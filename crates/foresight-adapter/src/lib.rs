//! The contract between the service's loop and the transports around it (ROS 2 over
//! rmw_zenoh, LCM, Open-RMF fleets, recorders, live views): a crate of its own so that a
//! transport depends on the contract, not on the Zenoh node (the LCM adapter links no Zenoh).
//!
//! An [`Adapter`] is told every round's outputs, as the protobuf messages the node put on
//! Zenoh ([`PublishedRound`]), and may feed inputs back through the node's
//! [`AdapterInputs`] sender: the input messages it translated from its own wire
//! ([`InputMessage`], validated by the node as a Zenoh sample is, and recorded as one), and
//! robots appearing or leaving. The node's loop stays the only place that mutates the
//! engine. `publish` runs on the loop: an adapter must not block there (queue to a task of
//! its own, and count what it drops).
//!
//! [`settings`]: the transports' sections of `foresight.toml` (`[ros2]`, `[rmf]`, `[lcm]`),
//! typed and validated here so that the node's config holds them checked.

pub mod settings;

use foresight_core::tracking::Stamp;
use foresight_wire::proto;
pub use foresight_wire::InputMessage;
use tokio::sync::mpsc;

/// What one belief round put out.
#[derive(Debug, Clone, Copy)]
pub struct PublishedRound<'a> {
    /// The round's time, seconds since the Unix epoch.
    pub now: Stamp,
    /// The epoch the outputs were published with (`GoalBelief.epoch`); 0 for a standby
    /// predictor's round, which publishes nothing.
    pub epoch: u64,
    /// The beliefs that changed, in person-id order.
    pub beliefs: &'a [proto::GoalBelief],
    /// One placement per available live robot, in robot-id order.
    pub placements: &'a [proto::Placement],
}

/// An input from an adapter, taken by the node's loop.
#[derive(Debug, Clone, PartialEq)]
pub enum AdapterInput {
    /// An input message translated from the adapter's wire (the adapter counted what it
    /// could not translate). The node validates it as it validates a Zenoh sample, with
    /// the one receive time it gives the engine and its recording.
    Message(InputMessage),
    /// A robot's presence, as the native liveliness token would say it.
    RobotAlive { robot_id: String, alive: bool },
    /// The robot is present while its states come at most `lease_s` apart (by their
    /// receive times; the engine decides, in explicit time): how robots without a
    /// liveliness token are announced, once, before their states. A `lease_s` that is not
    /// a positive, finite time ends the lease and the presence it gave, at once.
    RobotLease { robot_id: String, lease_s: f64 },
    /// Run a belief round now, at this time (seconds since the Unix epoch): how replay
    /// and simulations in virtual time drive the node (the node's `Rounds::OnRequest`).
    Round { now: Stamp },
}

/// Where adapters send their inputs (bounded: a full queue is the adapter's to count).
pub type AdapterInputs = mpsc::Sender<AdapterInput>;

/// A transport around the engine (module docs).
pub trait Adapter: Send + Sync {
    /// For logs and stats.
    fn name(&self) -> &str;
    /// Called on the loop after each round; must not block.
    fn publish(&mut self, round: &PublishedRound<'_>);
}

/// How many adapter inputs the loop's queue holds.
pub const ADAPTER_QUEUE: usize = 65_536;

/// Sees every input the node's loop takes, in the order it takes them, before the engine
/// does: the input samples (key, the message's full protobuf name, payload, the loop's time
/// of taking it; an adapter's [`InputMessage`] as the sample a native sender would have
/// published on [`InputMessage::key`]) and robots
/// appearing or leaving. With [`Adapter::publish`] (each round's time and outputs), what a
/// recorder needs to replay the node exactly. Called on the loop: must not block.
pub trait InputTap: Send + Sync {
    /// An input sample on `key` whose encoding names the message `schema`.
    fn input(&mut self, key: &str, schema: &'static str, payload: &[u8], received: Stamp);
    /// A robot's liveliness token appeared (`alive`) or went.
    fn robot_alive(&mut self, robot_id: &str, alive: bool, at: Stamp);
    /// A robot's adapter declared its lease ([`AdapterInput::RobotLease`]).
    fn robot_lease(&mut self, robot_id: &str, lease_s: f64, at: Stamp);
}

/// An adapter's counters, shared by its tasks and its handle: every task counts through
/// one lock, and a task that panicked while holding it does not stop the others counting.
#[derive(Debug, Default)]
pub struct Counters<T>(std::sync::Arc<std::sync::Mutex<T>>);

impl<T> Clone for Counters<T> {
    fn clone(&self) -> Self {
        Counters(std::sync::Arc::clone(&self.0))
    }
}

impl<T: Clone> Counters<T> {
    pub fn count(&self, f: impl FnOnce(&mut T)) {
        f(&mut self.0.lock().unwrap_or_else(|e| e.into_inner()));
    }

    pub fn snapshot(&self) -> T {
        self.0.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }
}

/// Where an adapter reports its counters: the node publishes them in its stats under
/// `adapters.NAME`.
pub trait Reports: Send + Sync {
    /// Replaces what the adapter `name` reported last.
    fn report(&self, name: &str, counters: serde_json::Value);
}

/// A shared [`Reports`].
pub type ReportSink = std::sync::Arc<dyn Reports>;

/// Seconds since the Unix epoch, from the system clock: the service's processing time
/// (observations carry their own time of validity, their stamps).
pub fn wall_clock() -> Stamp {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0.0, |d| d.as_secs_f64())
}
