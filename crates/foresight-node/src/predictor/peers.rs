//! The node as one predictor of a building split over several (`[scenario] levels =
//! ["L2", "L3"]`, [`Building::partition`]), each on its own machine behind Zenoh routers:
//!
//! - at start-up, it answers its levels' tables on `partition/tables/LEVEL` (from a task
//!   of its own, since the other predictors ask before any of the loops runs) and asks the
//!   other predictors for theirs until every level's have come ([`complete_tables`]): a
//!   path to another level's region is then exactly the whole building's;
//! - after every round it publishes in, it tells the others its hand-offs, claims and
//!   people ([`foresight_engine::PeerRound`]) on `partition/rounds/NAME`;
//! - it takes theirs from `partition/rounds/*` in its loop (the newest epoch of each
//!   partition only, as a reader of beliefs does), standby or active: a standby keeps the
//!   same people as its active twin.
//!
//! Its failover election is its partition's (`Keys::in_partition`): an active/standby pair
//! per partition.

use super::declare::forward;
use super::{zenoh_error, Event, NodeError, Predictor};
use crate::codec;
use crate::stats::StatsHandle;
use foresight_core::building::{Building, LevelTables};
use foresight_core::tracking::Stamp;
use foresight_engine::PeerRound;
use foresight_wire::keys::Keys;
use foresight_wire::partition::{peer_round_from_message, peer_round_message, tables_from_message, tables_message};
use foresight_wire::{proto, EpochGate};
use std::collections::BTreeMap;
use std::time::{Duration, Instant};
use tokio::sync::mpsc;
use tracing::{debug, info, warn};
use zenoh::sample::Sample;

/// A partition's name: the first of its levels (each level has one owner, so names are
/// unique).
pub(super) fn partition_name(building: &Building) -> Option<String> {
    if !building.is_partition() {
        return None;
    }
    let first = (0..building.levels().len()).find(|&l| building.owns(l))?;
    Some(building.levels()[first].name.clone())
}

/// What a partition's predictor keeps declared, and its readers' epochs.
pub(super) struct Partition {
    pub(super) name: String,
    /// Per other partition, the newest epoch seen.
    gates: BTreeMap<String, EpochGate>,
    _tables: Vec<AbortOnDrop>,
    _rounds: zenoh::pubsub::Subscriber<()>,
}

/// A task aborted when this is dropped (the tables' queryables live in tasks).
struct AbortOnDrop(tokio::task::JoinHandle<()>);

impl Drop for AbortOnDrop {
    fn drop(&mut self) {
        self.0.abort();
    }
}

/// Declares the queryables of the partition's levels' tables (each answered by a task:
/// the fixed bytes of [`Building::level_tables`]) and the subscription to the other
/// partitions' rounds (queued for the loop as [`Event::PeerRound`]).
pub(super) async fn declare(
    session: &zenoh::Session,
    keys: &Keys,
    building: &Building,
    name: String,
    control_tx: &mpsc::Sender<Event>,
    stats: &StatsHandle,
) -> Result<Partition, NodeError> {
    let mut tables = Vec::new();
    for level in (0..building.levels().len()).filter(|&l| building.owns(l)) {
        let Some(t) = building.level_tables(level) else { continue };
        let key = keys.partition_tables(&t.level);
        let bytes = codec::encode(&tables_message(&t));
        let queryable =
            session.declare_queryable(&key).await.map_err(zenoh_error(format!("declaring the queryable {key}")))?;
        let stats = stats.clone();
        tables.push(AbortOnDrop(tokio::spawn(async move {
            while let Ok(query) = queryable.recv_async().await {
                let reply = query.reply(&key, bytes.clone()).encoding(codec::encoding::<proto::LevelTables>()).await;
                if let Err(e) = reply {
                    stats.update(|s| s.publish_failed += 1);
                    warn!(key, "could not answer a tables query: {e}");
                }
            }
        })));
    }
    let key = keys.partition_rounds("*");
    let rounds = session
        .declare_subscriber(&key)
        .allowed_origin(zenoh::sample::Locality::Remote)
        .callback(forward(control_tx, stats, Event::PeerRound))
        .await
        .map_err(zenoh_error(format!("subscribing to {key}")))?;
    Ok(Partition { name, gates: BTreeMap::new(), _tables: tables, _rounds: rounds })
}

/// Asks the other partitions' predictors for the tables of every level this building
/// lacks, until all have come (logging which it waits for every few seconds). Tables that
/// do not fit the building (another building file) stop the start with the reason.
pub(super) async fn complete_tables(
    session: &zenoh::Session,
    keys: &Keys,
    building: &mut Building,
) -> Result<(), NodeError> {
    const LOG_EVERY: Duration = Duration::from_secs(5);
    let started = Instant::now();
    let mut logged: Option<Instant> = None;
    loop {
        let missing = building.levels_without_tables();
        if missing.is_empty() {
            info!(after_s = started.elapsed().as_secs_f64(), "every level's tables have come");
            return Ok(());
        }
        for level in missing {
            let name = building.levels()[level].name.clone();
            // Bounded here as well as by the query's own timeout: a start never waits on
            // one query.
            let asked = tokio::time::timeout(2 * ASK_EVERY, ask_tables(session, keys, &name)).await;
            if let Some(tables) = asked.unwrap_or(Ok(None))? {
                building.add_tables(&tables).map_err(|e| NodeError::Partition {
                    why: format!("the tables of level `{name}` from its predictor do not fit this building: {e}"),
                })?;
            }
        }
        let waiting: Vec<String> =
            building.levels_without_tables().iter().map(|&l| building.levels()[l].name.clone()).collect();
        if !waiting.is_empty() {
            if logged.is_none_or(|t| t.elapsed() >= LOG_EVERY) {
                info!(levels = waiting.join(", "), "waiting for the tables of the levels other predictors serve");
                logged = Some(Instant::now());
            }
            tokio::time::sleep(ASK_EVERY / 5).await;
        }
    }
}

/// How long a query for a level's tables waits for an answer.
const ASK_EVERY: Duration = Duration::from_millis(500);

/// One query for the tables of the level `name`: the first reply that is a `LevelTables`
/// (`None`: no predictor answered).
async fn ask_tables(session: &zenoh::Session, keys: &Keys, name: &str) -> Result<Option<LevelTables>, NodeError> {
    let key = keys.partition_tables(name);
    let replies = session.get(&key).timeout(ASK_EVERY).await.map_err(zenoh_error(format!("asking for {key}")))?;
    while let Ok(reply) = replies.recv_async().await {
        let Ok(sample) = reply.result() else { continue };
        match codec::decode_bytes::<proto::LevelTables>(&sample.payload().to_bytes()) {
            Ok(m) => return Ok(Some(tables_from_message(m))),
            Err(e) => warn!(key, "a tables reply is not a LevelTables: {e}"),
        }
    }
    Ok(None)
}

impl Predictor {
    /// Another partition's round: its claims, hand-offs and people, to the engine.
    pub(super) fn on_peer_round(&mut self, sample: &Sample, now: Stamp) {
        let Some(partition) = self.partition.as_mut() else { return };
        let refused = |why: String| {
            debug!(key = sample.key_expr().as_str(), "a partition round is refused: {why}");
        };
        let message: proto::PartitionRound = match codec::decode_bytes(&sample.payload().to_bytes()) {
            Ok(m) => m,
            Err(e) => {
                self.stats.update(|s| s.partition_rounds_invalid += 1);
                return refused(e.to_string());
            }
        };
        if message.partition == partition.name {
            return; // its twin's (a standby and its active one share the name)
        }
        // A partition is named after its first level: another predictor's level, so that
        // what is kept per partition is bounded by the building's levels.
        let building = self.engine.building();
        if building.level_named(&message.partition).is_none_or(|l| building.owns(l)) {
            self.stats.update(|s| s.partition_rounds_invalid += 1);
            return refused(format!("partition `{}` is not another predictor's level", message.partition));
        }
        let (peer, epoch) = (message.partition.clone(), message.epoch);
        // Checked whole before its epoch counts: a round that is refused supersedes nothing.
        let round = match peer_round_from_message(building, message) {
            Ok(r) => r,
            Err(e) => {
                self.stats.update(|s| s.partition_rounds_invalid += 1);
                return refused(e.to_string());
            }
        };
        if !partition.gates.entry(peer.clone()).or_default().admit(epoch) {
            self.stats.update(|s| s.partition_rounds_superseded += 1);
            return;
        }
        let PeerRound { handoffs, claims, people } = round;
        for claim in &claims {
            if self.engine.release(claim) {
                info!(person = claim.person_id, partition = peer, "person taken over by another level's predictor");
                self.latest.forget_person(&claim.person_id);
            }
        }
        for h in handoffs {
            self.engine.take_handoff(h);
        }
        self.engine.set_peer_people(&peer, people, now);
        self.stats.update(|s| s.partition_rounds_received += 1);
        self.sync_stats();
    }

    /// Tells the other partitions what this round gave them (the active predictor only).
    pub(super) async fn publish_peer_round(&self, round: &PeerRound, epoch: u64, now: Stamp) {
        let Some(partition) = &self.partition else { return };
        let message = peer_round_message(self.engine.building(), &partition.name, epoch, now, round);
        let key = self.keys.partition_rounds(&partition.name);
        if let Err(e) = codec::put(&self.session, &key, &message).await {
            self.stats.update(|s| s.publish_failed += 1);
            warn!(key, "put failed: {e}");
        }
    }
}
