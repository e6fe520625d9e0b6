//! The predictor node (`foresight run`): one building-wide service.
//!
//! Zenoh callbacks only forward samples and queries into bounded channels (a full
//! channel drops the sample *and counts it*; the input callback is `intake`'s);
//! everything else happens in one loop over a closed `Event` enum. The node is an
//! adapter: every decision is the sans-IO [`Engine`]'s. The data path per event is a
//! chain of functions: payload → `intake::decode` → observation → [`Engine::observe`];
//! on the belief tick [`Engine::round`] → [`round_messages`] → put.
//!
//! Who publishes: the site's only predictor, or, with `[failover]`, the one the site's
//! predictors elect by liveliness (`Leadership`: a standby takes every input and keeps
//! its engine warm, and publishes nothing). Every belief and placement carries the
//! publisher's epoch. The latest belief per person and placement per robot are kept and
//! answered to a `get` (the late joiners' queryables), by the active predictor only.

mod declare;
mod peers;
mod persist;

use super::codec::{self, DecodeError};
use super::config::{NodeParams, Rounds};
use super::input_keys::{InputKeys, KeySightings};
use super::intake::{self, Input, INPUT_QUEUE};
use super::leader::{Latest, Lead};
use super::stats::{NodeStats, PerTopic, StatsHandle, Topic, TopicStats};
use declare::{Declarations, Wiring};
use foresight_adapter::{Adapter, AdapterInput, AdapterInputs, InputMessage, InputTap, PublishedRound, ADAPTER_QUEUE};
use foresight_core::building::Building;
use foresight_core::tracking::Stamp;
use foresight_engine::{Engine, EngineCounters};
use foresight_wire::keys::{BadSite, Keys};
use foresight_wire::{proto, region_map, round_messages, SiteLevels};
use persist::restore_people;
use std::future::Future;
use std::sync::Arc;
use std::time::{Duration, Instant};
use tokio::sync::mpsc;
use tracing::{debug, info, warn};
use zenoh::query::Query;
use zenoh::sample::{Sample, SampleKind};

/// Everything the node needs, validated.
pub struct NodeSettings {
    pub site: String,
    /// The site's map ([`crate::Config::load_site`]): one level, or several of a building.
    /// Inputs name their level by the levels' names (an input on another level is refused,
    /// `other_level`), and every output names its level.
    pub building: Arc<Building>,
    pub zenoh: zenoh::Config,
    pub params: NodeParams,
}

/// Why the node could not start or stopped.
#[derive(Debug, thiserror::Error)]
pub enum NodeError {
    #[error(transparent)]
    Site(#[from] BadSite),
    #[error("zenoh: {what}: {reason}")]
    Zenoh { what: String, reason: String },
    #[error(transparent)]
    Learning(#[from] super::learning_state::StateError),
    #[error(transparent)]
    People(#[from] super::people_state::PeopleStateError),
    /// A building split over several predictors that cannot be completed.
    #[error("partitioned building: {why}")]
    Partition { why: String },
}

fn zenoh_error(what: impl Into<String>) -> impl FnOnce(zenoh::Error) -> NodeError {
    let what = what.into();
    move |e| NodeError::Zenoh { what, reason: e.to_string() }
}

/// Inputs handled per wake-up of the loop before timers and queries are looked at again.
const INPUT_BATCH: usize = 256;

/// Everything that can happen to the node.
enum Event {
    /// Samples on the input topics, as the subscription callback queued them (sorted to
    /// their topics, encodings checked: `intake`), taken into the loop's batch; the loop
    /// decodes them.
    Inputs,
    /// A robot's liveliness token appeared (Put) or disappeared (Delete).
    RobotLiveliness(Sample),
    /// An input from an adapter.
    Adapter(AdapterInput),
    /// A `get` on `foresight/SITE/regions`.
    RegionsQuery(Query),
    /// A `get` on `foresight/SITE/stats/predictor/ZID`.
    StatsQuery(Query),
    /// A `get` on beliefs or placements (a late joiner asking for the latest).
    LatestQuery(Query),
    /// A predictor's liveliness token (with `[failover]`).
    PredictorLiveliness(Sample),
    /// A leader token `leader/ZID/EPOCH` (with `[failover]`).
    LeaderLiveliness(Sample),
    /// Another partition's round, on a building split over several predictors (`peers`).
    PeerRound(Sample),
    /// Time to apply the election rules (with `[failover]`).
    LeadershipTick,
    /// Time for a belief round.
    BeliefTick,
    /// Time for the stats line.
    StatsTick,
    /// The shutdown future resolved.
    Stop,
}

/// Logs at most one warning per period per topic, with the number suppressed meanwhile.
#[derive(Default)]
struct RateLimited {
    last: Option<Instant>,
    suppressed: u64,
}

const LOG_PERIOD: Duration = Duration::from_secs(5);

impl RateLimited {
    fn warn(&mut self, topic: Topic, key: &str, error: &DecodeError) {
        let now = Instant::now();
        if self.last.is_some_and(|t| now.duration_since(t) < LOG_PERIOD) {
            self.suppressed += 1;
            return;
        }
        let suppressed = std::mem::take(&mut self.suppressed);
        self.last = Some(now);
        warn!(topic = topic.name(), key, suppressed, "dropped a payload: {error}");
    }
}

/// The running node: its Zenoh session and declarations, and the loop's state.
pub struct Predictor {
    keys: Keys,
    params: NodeParams,
    session: zenoh::Session,
    declarations: Declarations,
    /// Inputs only, so that a batch can be drained without a `select!`.
    data_rx: mpsc::Receiver<Input>,
    /// Inputs from the adapters (ROS 2, LCM, ...).
    adapter_rx: mpsc::Receiver<AdapterInput>,
    adapter_tx: AdapterInputs,
    adapters: Vec<Box<dyn Adapter>>,
    /// Told every input before the engine ([`InputTap`]: a recorder, a live view).
    input_taps: Vec<Box<dyn InputTap>>,
    control_rx: mpsc::Receiver<Event>,
    stats: StatsHandle,
    /// The site's building levels: what inputs are admitted on and outputs name.
    levels: SiteLevels,
    region_map: zenoh::bytes::ZBytes,
    engine: Engine,
    /// The engine's counters when the stats were last synced (they are published as
    /// differences, so that the node's own counts stay its own).
    synced: EngineCounters,
    logs: PerTopic<RateLimited>,
    /// Every input key numbered, the steady ones declared so that Zenoh caches their routes.
    input_keys: InputKeys,
    /// Per topic (`Topic as usize`), the samples that reached the loop since the last
    /// [`Self::sync_stats`] and those of them rejected: counted here, not under the stats
    /// lock per sample, and published together so that a reader never sees more
    /// rejected than received.
    unsynced: PerTopic<TopicStats>,
    /// What the state files hold: the counts and the prior choice.
    saved: (foresight_core::model::TransitionCounts, Option<super::learning_state::ChoiceState>),
    /// Who publishes, and with which epoch.
    lead: Lead,
    /// What the late joiners' queryables answer.
    latest: Latest,
    /// Large payloads in the input queue (`intake::MAX_LARGE_QUEUED`).
    large_queued: intake::LargeQueued,
    /// People's last interactions as last written to `people_state_file`, and when they were
    /// last looked at (at most once a second).
    people_saved: (Instant, Vec<foresight_engine::PersonMemory>),
    /// On a building split over several predictors: this one's partition (`peers`).
    partition: Option<peers::Partition>,
}

const CONTROL_QUEUE: usize = 1024;

impl Predictor {
    /// Opens the Zenoh session and declares subscribers, the regions queryable, the
    /// liveliness token `alive/predictor/ZID` and the watch on `alive/robot/*`.
    pub async fn start(mut settings: NodeSettings) -> Result<Predictor, NodeError> {
        let site_keys = Keys::new(&settings.site)?;
        let partition = peers::partition_name(&settings.building);
        // A partition's election is its own (an active/standby pair per partition).
        let keys = partition.as_ref().map_or_else(|| site_keys.clone(), |name| site_keys.in_partition(name));
        // The learned counts first: a corrupt state file stops the start with its name and line.
        let learning = match &settings.params.learning {
            Some(l) => {
                let site = super::learning_state::open(l)?;
                info!(
                    state_file = %l.state_file.display(),
                    transitions = site.observed().total(),
                    "learned interaction counts loaded"
                );
                Some(site)
            }
            None => None,
        };
        let session = zenoh::open(settings.zenoh).await.map_err(zenoh_error("opening the session"))?;
        let stats = StatsHandle::default();
        let (data_tx, data_rx) = mpsc::channel(INPUT_QUEUE);
        let (control_tx, control_rx) = mpsc::channel(CONTROL_QUEUE);
        let (adapter_tx, adapter_rx) = mpsc::channel(ADAPTER_QUEUE);
        // A partition serves its tables and takes the others' before its engine starts:
        // every belief is over the whole building from the first.
        let partition = match partition {
            None => None,
            Some(name) => {
                let building = Arc::get_mut(&mut settings.building).ok_or_else(|| NodeError::Partition {
                    why: "its building is shared before the other levels' tables came".into(),
                })?;
                let declared = peers::declare(&session, &keys, building, name, &control_tx, &stats).await?;
                peers::complete_tables(&session, &keys, building).await?;
                Some(declared)
            }
        };
        let mut engine = match learning {
            Some(site) => Engine::with_learning(settings.building.clone(), settings.params.engine(), site),
            None => Engine::on_building(settings.building.clone(), settings.params.engine()),
        };
        let saved = engine
            .learning()
            .map(|l| (l.observed().clone(), super::learning_state::ChoiceState::of(l)))
            .unwrap_or_default();
        if let Some(path) = &settings.params.people_state_file {
            restore_people(&mut engine, path, &settings.site)?;
        }

        let sightings = KeySightings::new(settings.params.max_input_keys);
        let large_queued = intake::LargeQueued::default();
        let max_declared_keys = settings.params.max_declared_keys;
        let zid = session.zid().to_string();
        let wiring =
            Wiring { data_tx, control_tx, stats: stats.clone(), sightings, large_queued: large_queued.clone() };
        let (declarations, lead) =
            Declarations::declare(&session, &keys, settings.params.failover.as_ref(), wiring).await?;
        let levels = SiteLevels::of_building(&settings.building).with_senders(&settings.params.sender_levels);
        let region_map = codec::encode(&region_map(&settings.site, &settings.building, &levels));
        info!(
            site = settings.site,
            levels = %levels,
            zid,
            regions = settings.building.regions().len(),
            "predictor started"
        );
        Ok(Predictor {
            keys,
            engine,
            saved,
            synced: EngineCounters::default(),
            params: settings.params,
            session,
            declarations,
            lead,
            latest: Latest::default(),
            people_saved: (Instant::now(), Vec::new()),
            partition,
            large_queued,
            data_rx,
            adapter_rx,
            adapter_tx,
            adapters: Vec::new(),
            input_taps: Vec::new(),
            control_rx,
            stats,
            levels,
            region_map,
            logs: Default::default(),
            input_keys: InputKeys::new(max_declared_keys),
            unsynced: Default::default(),
        })
    }

    /// The site's levels, by name: what inputs are admitted on and outputs name.
    pub fn levels(&self) -> &SiteLevels {
        &self.levels
    }

    /// The node's counters, readable while it runs.
    pub fn stats(&self) -> StatsHandle {
        self.stats.clone()
    }

    /// Adds a transport around the engine: it is told every round's outputs.
    pub fn add_adapter(&mut self, adapter: Box<dyn Adapter>) {
        info!(adapter = adapter.name(), "adapter added");
        self.adapters.push(adapter);
    }

    /// Lets `tap` see every input the loop takes, before the engine does (taps are told
    /// in the order they were added).
    pub fn add_input_tap(&mut self, tap: Box<dyn InputTap>) {
        self.input_taps.push(tap);
    }

    /// Where adapters send the inputs they decode.
    pub fn adapter_inputs(&self) -> AdapterInputs {
        self.adapter_tx.clone()
    }

    /// The node's Zenoh session (adapters that speak Zenoh themselves share it).
    pub fn session(&self) -> &zenoh::Session {
        &self.session
    }

    /// The Zenoh id of the node's session.
    pub fn zid(&self) -> String {
        self.session.zid().to_string()
    }

    /// Runs until `shutdown` resolves, then undeclares everything and closes the session.
    pub async fn run(mut self, shutdown: impl Future) -> Result<NodeStats, NodeError> {
        tokio::pin!(shutdown);
        let immediate = self.params.rounds == Rounds::Immediate;
        let period = match self.params.rounds {
            Rounds::Every(s) => Some(Duration::from_secs_f64(s)),
            Rounds::Immediate | Rounds::OnRequest => None,
        };
        // Without a period the timer never fires (it is polled but disabled below).
        let mut belief_timer = tokio::time::interval(period.unwrap_or(Duration::from_secs(3600)));
        belief_timer.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
        let stats_period = Duration::from_secs_f64(self.params.stats_interval_s);
        let mut stats_timer = tokio::time::interval_at(tokio::time::Instant::now() + stats_period, stats_period);
        let mut last_stats = (Instant::now(), self.stats.snapshot());
        // With `[failover]`, the election rules are applied four times per lease (and
        // before every round's publication).
        let lead_period = self.params.failover.as_ref().map(|f| Duration::from_secs_f64(f.lease_s / 4.0));
        let mut lead_timer = tokio::time::interval(lead_period.unwrap_or(Duration::from_secs(3600)));
        lead_timer.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
        // Inputs are taken from the queue a batch at a time (one wake-up, one select and one
        // release of queue slots per batch instead of per sample); with immediate beliefs
        // one at a time, since each gets its belief round.
        let batch_size = if immediate { 1 } else { INPUT_BATCH };
        let mut batch: Vec<Input> = Vec::with_capacity(batch_size);
        loop {
            let event = tokio::select! {
                biased;
                _ = &mut shutdown => Event::Stop,
                Some(e) = self.control_rx.recv() => e,
                Some(input) = self.adapter_rx.recv() => Event::Adapter(input),
                _ = belief_timer.tick(), if period.is_some() => Event::BeliefTick,
                _ = stats_timer.tick() => Event::StatsTick,
                _ = lead_timer.tick(), if lead_period.is_some() => Event::LeadershipTick,
                1.. = self.data_rx.recv_many(&mut batch, batch_size) => Event::Inputs,
            };
            match event {
                Event::Inputs => {
                    for input in batch.drain(..) {
                        self.on_input(input);
                    }
                    if immediate {
                        // The belief round publishes the loop's counters too.
                        self.belief_round(super::now()).await;
                    } else {
                        self.sync_stats();
                    }
                }
                Event::RobotLiveliness(sample) => self.on_robot_liveliness(&sample),
                Event::Adapter(AdapterInput::Round { now }) => self.belief_round(now).await,
                Event::Adapter(input) => {
                    self.on_adapter_input(input);
                    if immediate {
                        self.belief_round(super::now()).await;
                    }
                }
                Event::RegionsQuery(query) => self.on_regions_query(&query).await,
                Event::StatsQuery(query) => self.on_stats_query(&query).await,
                Event::LatestQuery(query) => {
                    if self.lead.epoch().is_some() {
                        self.latest.answer(&query, &self.stats).await;
                    }
                }
                Event::PredictorLiveliness(sample) => self.lead.on_predictor(&self.keys, &sample),
                Event::LeaderLiveliness(sample) => self.lead.on_leader(&self.keys, &sample),
                Event::PeerRound(sample) => self.on_peer_round(&sample, super::now()),
                Event::LeadershipTick => {
                    self.lead.tick(&self.session, &self.keys, &self.stats, super::now()).await;
                }
                Event::BeliefTick => self.belief_round(super::now()).await,
                Event::StatsTick => last_stats = self.log_stats(last_stats),
                Event::Stop => break,
            }
        }
        info!("predictor stopping");
        self.save_learning();
        self.save_people(true);
        let stats = self.stats.snapshot();
        drop(self.declarations);
        self.session.close().await.map_err(zenoh_error("closing the session"))?;
        Ok(stats)
    }

    fn on_input(&mut self, input: Input) {
        input.taken(&self.large_queued);
        let Input { topic, key, payload } = input;
        // One receive time per sample: the one its recording stores is the one the engine
        // admitted it with.
        let received = super::now();
        self.input_keys.take(&self.session, &key, Instant::now());
        if let (false, Ok(payload)) = (self.input_taps.is_empty(), &payload) {
            let bytes = payload.to_bytes();
            for tap in &mut self.input_taps {
                tap.input(self.input_keys.name(&key), intake::message_name(topic), &bytes, received);
            }
        }
        let counts = &mut self.unsynced[topic];
        counts.received += 1;
        let (level, observation) = match payload.and_then(|p| intake::decode(topic, &p, &self.levels)) {
            Ok(o) => o,
            Err(e) if e.is_other_level() => {
                counts.other_level += 1;
                debug!(topic = topic.name(), key = self.input_keys.name(&key), "not admitted: {e}");
                return;
            }
            Err(e) => {
                if e.is_invalid() {
                    counts.invalid += 1;
                } else {
                    counts.decode_failed += 1;
                }
                self.logs[topic].warn(topic, self.input_keys.name(&key), &e);
                return;
            }
        };
        self.engine.observe_received_on(level, observation, received);
    }

    /// Brings the published stats up to date with the loop's own counts (samples
    /// received and rejected, the tracker's counters, input keys): once per batch of inputs
    /// (and in every belief round), not once per sample under the stats lock. Every other
    /// event finds them synced.
    fn sync_stats(&mut self) {
        let engine = self.engine.counters();
        let before = std::mem::replace(&mut self.synced, engine.clone());
        let (unsynced, keys) = (std::mem::take(&mut self.unsynced), self.input_keys.counts());
        self.stats.update(|s| {
            for topic in Topic::ALL {
                s.topic_mut(topic).add(&unsynced[topic]);
            }
            s.tracker = engine.tracker;
            s.people = engine.people;
            s.robots_live = engine.robots_live;
            s.robots_available = engine.robots_available;
            s.learning = engine.learning.clone();
            s.robots_refused += engine.robots_refused - before.robots_refused;
            s.robot_states_stale += engine.robot_states_stale - before.robot_states_stale;
            s.robots_timed_out += engine.robots_timed_out - before.robots_timed_out;
            s.beliefs_unreachable += engine.beliefs_unreachable - before.beliefs_unreachable;
            s.placements_unassigned += engine.placements_unassigned - before.placements_unassigned;
            s.handoffs_taken += engine.handoffs_taken - before.handoffs_taken;
            s.handoffs_refused += engine.handoffs_refused - before.handoffs_refused;
            s.people_released += engine.released - before.released;
            s.input_keys_numbered = keys.numbered;
            s.input_keys_declared = keys.declared;
            s.input_keys_undeclared = keys.undeclared;
            s.input_samples_unnumbered = keys.unnumbered_samples;
        });
    }

    fn on_adapter_input(&mut self, input: AdapterInput) {
        match input {
            AdapterInput::Message(message) => self.on_adapter_message(message),
            AdapterInput::RobotAlive { robot_id, alive } => self.robot_alive(&robot_id, alive),
            AdapterInput::RobotLease { robot_id, lease_s } => {
                let at = super::now();
                for tap in &mut self.input_taps {
                    tap.robot_lease(&robot_id, lease_s, at);
                }
                if !self.engine.robot_lease(&robot_id, lease_s) {
                    warn!(robot = robot_id, "robot refused: max_robots robots are present");
                }
            }
            AdapterInput::Round { .. } => unreachable!("rounds are run by the loop"),
        }
        self.sync_stats();
    }

    /// An adapter's input message: told to the taps as the sample a native sender would
    /// have published (so a recording replays it), then validated and admitted as one,
    /// with one receive time; one on another level is counted under its topic's
    /// `other_level`, as a sample would be.
    fn on_adapter_message(&mut self, message: InputMessage) {
        let received = super::now();
        if !self.input_taps.is_empty() {
            let (key, schema, bytes) = (message.key(&self.keys), message.kind().schema(), message.encode());
            for tap in &mut self.input_taps {
                tap.input(&key, schema, &bytes, received);
            }
        }
        let topic = Topic::of_kind(message.kind());
        match message.admit(&self.levels) {
            // The same admission as Zenoh's inputs: id bounds and the stamp window around
            // the receive time.
            Ok((level, observation)) => {
                self.engine.observe_received_on(level, observation, received);
            }
            Err(e) if e.is_other_level() => {
                self.unsynced[topic].other_level += 1;
                debug!(topic = topic.name(), "an adapter's input message is not admitted: {e}");
            }
            Err(e) => {
                self.stats.update(|s| s.adapter_messages_invalid += 1);
                warn!("an adapter's input message is invalid (dropped): {e}");
            }
        }
    }

    fn on_robot_liveliness(&mut self, sample: &Sample) {
        let key = sample.key_expr().as_str();
        let Some(id) = self.keys.robot_of_alive_key(key).map(str::to_owned) else {
            debug!(key, "ignoring a liveliness token that is not a robot id");
            return;
        };
        self.robot_alive(&id, sample.kind() == SampleKind::Put);
        self.sync_stats();
    }

    /// A robot's liveliness token (or an adapter's word for it) came or went: told to the
    /// taps, then to the engine.
    fn robot_alive(&mut self, id: &str, alive: bool) {
        let at = super::now();
        for tap in &mut self.input_taps {
            tap.robot_alive(id, alive, at);
        }
        if self.engine.robot_alive(id, alive) {
            info!(robot = id, "{}", if alive { "robot appeared" } else { "robot gone" });
        }
    }

    async fn on_regions_query(&self, query: &Query) {
        self.stats.update(|s| s.regions_queries += 1);
        let reply = query
            .reply(self.keys.regions(), self.region_map.clone())
            .encoding(codec::encoding::<proto::RegionMap>())
            .await;
        if let Err(e) = reply {
            self.stats.update(|s| s.publish_failed += 1);
            warn!("could not answer a regions query: {e}");
        }
    }

    async fn on_stats_query(&self, query: &Query) {
        let json = serde_json::to_vec(&self.stats.snapshot()).unwrap_or_default();
        let reply = query
            .reply(self.keys.stats(&self.session.zid().to_string()), json)
            .encoding(zenoh::bytes::Encoding::APPLICATION_JSON)
            .await;
        if let Err(e) = reply {
            self.stats.update(|s| s.publish_failed += 1);
            warn!("could not answer a stats query: {e}");
        }
    }

    /// Expires people, then publishes the beliefs that changed (each person at most once
    /// per round, i.e. per `belief_interval_s`) and one placement per available live robot.
    async fn belief_round(&mut self, now: Stamp) {
        // The election first: a predictor that stalled steps down before it publishes.
        let epoch = self.lead.tick(&self.session, &self.keys, &self.stats, now).await;
        let mut round = self.engine.round(now);
        let peer_round = std::mem::take(&mut round.peers);
        for gone in &round.expired {
            info!(person = gone, "person dropped (unseen for person_ttl_s)");
            self.latest.forget_person(gone);
        }
        for (from, to) in &round.handed_over {
            info!(person = to, from, "person came by a lift or stairs: their track is handed over");
            self.latest.forget_person(from);
        }
        for gone in &round.robots_timed_out {
            info!(robot = gone, "robot gone (no state within its adapter's robot_timeout_s)");
        }
        // A standby computes the round (its engine stays warm) and publishes nothing.
        let (belief_messages, placement_messages) = match epoch {
            Some(epoch) => round_messages(&round, epoch, &self.levels),
            None => (Vec::new(), Vec::new()),
        };
        let (mut beliefs, mut placements) = (0, 0);
        let encoding = codec::encoding::<proto::GoalBelief>();
        for m in &belief_messages {
            let (key, payload) = (self.keys.belief(&m.person_id), codec::encode(m));
            beliefs += u64::from(put(&self.session, &self.stats, &key, payload.clone(), &encoding).await);
            self.latest.keep_belief(&m.person_id, key, payload);
        }
        let encoding = codec::encoding::<proto::Placement>();
        for m in &placement_messages {
            let (key, payload) = (self.keys.placement(&m.robot_id), codec::encode(m));
            placements += u64::from(put(&self.session, &self.stats, &key, payload.clone(), &encoding).await);
            self.latest.keep_placement(&m.robot_id, key, payload);
        }
        let robots = self.engine.robots();
        self.latest.retain_robots(|id| robots.get(id).is_some());
        let published = PublishedRound {
            now,
            epoch: epoch.unwrap_or(0),
            beliefs: &belief_messages,
            placements: &placement_messages,
        };
        for adapter in &mut self.adapters {
            adapter.publish(&published);
        }
        self.stats.update(|s| {
            s.beliefs_published += beliefs;
            s.placements_published += placements;
        });
        if let Some(epoch) = epoch {
            self.publish_peer_round(&peer_round, epoch, now).await;
        }
        self.save_learning();
        self.save_people(false);
        self.sync_stats();
    }

    /// The periodic stats line ([`NodeStats::line`]).
    fn log_stats(&self, (since, before): (Instant, NodeStats)) -> (Instant, NodeStats) {
        let now = Instant::now();
        let stats = self.stats.snapshot();
        info!("stats: {}", stats.line(&before, now.duration_since(since).as_secs_f64()));
        (now, stats)
    }
}

/// Puts one message's payload; a failure is counted and logged, never fatal.
async fn put(
    session: &zenoh::Session,
    stats: &StatsHandle,
    key: &str,
    payload: zenoh::bytes::ZBytes,
    encoding: &zenoh::bytes::Encoding,
) -> bool {
    match session.put(key, payload).encoding(encoding.clone()).await {
        Ok(()) => true,
        Err(e) => {
            stats.update(|s| s.publish_failed += 1);
            warn!(key, "put failed: {e}");
            false
        }
    }
}

/// Starts the node and runs it until `shutdown` resolves (mini-redis `server::run` style).
pub async fn run(settings: NodeSettings, shutdown: impl Future) -> Result<NodeStats, NodeError> {
    Predictor::start(settings).await?.run(shutdown).await
}
