//! The predictor node (`foresight run`): one building-wide service.
//!
//! Zenoh callbacks only forward samples and queries into bounded channels (a full
//! channel drops the sample *and counts it*; the input callback is [`intake`]'s);
//! everything else happens in one loop over a closed [`Event`] enum. The data path per
//! event is a chain of functions: payload → [`intake::decode`] → observation →
//! [`Tracker`] → (on the belief tick) [`Scenario::belief`] → [`belief_message`] → put,
//! then [`Scenario::place`] → [`placement_message`] → put.

use super::codec::{self, DecodeError};
use super::config::NodeParams;
use super::input_keys::{InputKeys, KeySightings, MAX_CACHED_INPUT_KEYS};
use super::intake::{self, Input, Observation, INPUT_QUEUE};
use super::keys::{BadSite, Keys};
use super::stats::{NodeStats, StatsHandle, Topic, TopicStats};
use crate::core::belief::Belief;
use crate::core::filter::{BeliefMethod, GoalFilter};
use crate::core::geometry::Pose;
use crate::core::regions::RegionId;
use crate::core::scenario::Scenario;
use crate::proto;
use crate::tracking::{stamp_to_proto, RobotObs, Stamp, Tracker};
use nalgebra::Point2;
use std::collections::BTreeMap;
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
    pub scenario: Arc<Scenario>,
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
    /// A `get` on `foresight/SITE/regions`.
    RegionsQuery(Query),
    /// A `get` on `foresight/SITE/stats/predictor/ZID`.
    StatsQuery(Query),
    /// Time for a belief round.
    BeliefTick,
    /// Time for the stats line.
    StatsTick,
    /// The shutdown future resolved.
    Stop,
}

/// The RegionMap answered on `foresight/SITE/regions`: every region of the scenario.
pub fn region_map(site: &str, scenario: &Scenario) -> proto::RegionMap {
    let regions = scenario
        .regions
        .iter()
        .map(|r| proto::Region {
            id: r.id.0,
            center_x: r.center.x,
            center_y: r.center.y,
            min_x: r.bbox.min.x,
            min_y: r.bbox.min.y,
            max_x: r.bbox.max.x,
            max_y: r.bbox.max.y,
            object_ids: r.objects.iter().map(|&o| scenario.objects[o].id.clone()).collect(),
            classes: r.classes.clone(),
        })
        .collect();
    proto::RegionMap { site: site.to_owned(), regions }
}

/// GoalBelief for one person: regions sorted by probability, descending.
pub fn belief_message(
    person_id: &str,
    stamp: Stamp,
    pose: &Pose,
    last: Option<RegionId>,
    b: &Belief,
) -> proto::GoalBelief {
    proto::GoalBelief {
        stamp: Some(stamp_to_proto(stamp)),
        person_id: person_id.to_owned(),
        person_pose: Some((*pose).into()),
        last_region_id: last.map(|r| r.0),
        regions: b
            .ranked()
            .into_iter()
            .map(|r| proto::RegionProbability { region_id: r.region.0, probability: r.probability })
            .collect(),
    }
}

/// Placement for one robot; the target faces the first person it serves.
pub fn placement_message(
    robot_id: &str,
    stamp: Stamp,
    target: Point2<f64>,
    expected_distance_m: f64,
    people: &[(&str, Point2<f64>)],
) -> proto::Placement {
    let theta = people.first().map_or(0.0, |(_, p)| (p.y - target.y).atan2(p.x - target.x));
    proto::Placement {
        stamp: Some(stamp_to_proto(stamp)),
        robot_id: robot_id.to_owned(),
        target: Some(Pose::new(target.x, target.y, theta).into()),
        expected_distance_m,
        person_ids: people.iter().map(|(id, _)| (*id).to_owned()).collect(),
    }
}

/// The last belief computed for a person.
struct Cached {
    revision: u64,
    last_region: Option<RegionId>,
    position: Point2<f64>,
    /// `None`: no region reachable.
    belief: Option<Belief>,
}

/// What the node knows about one robot.
#[derive(Default)]
struct Robot {
    alive: bool,
    state: Option<RobotObs>,
}

impl Robot {
    fn eligible(&self) -> Option<Point2<f64>> {
        let s = self.state.as_ref()?;
        (self.alive && s.available).then(|| s.pose.position())
    }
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
    scenario: Arc<Scenario>,
    params: NodeParams,
    session: zenoh::Session,
    declarations: Declarations,
    /// Inputs only, so that a batch can be drained without a `select!`.
    data_rx: mpsc::Receiver<Input>,
    control_rx: mpsc::Receiver<Event>,
    stats: StatsHandle,
    region_map: zenoh::bytes::ZBytes,
    tracker: Tracker,
    beliefs: BTreeMap<String, Cached>,
    /// Per person, the recursive goal filter (only with `predictor = "filter"`).
    filters: BTreeMap<String, GoalFilter>,
    robots: BTreeMap<String, Robot>,
    logs: [RateLimited; 4],
    /// Every input key seen, declared so that Zenoh caches its route.
    input_keys: InputKeys,
    /// Per topic (`Topic as usize`), the samples that reached the loop since the last
    /// [`Self::sync_stats`] and those of them rejected: counted here, not under the stats
    /// lock per sample, and published together so that a reader never sees more
    /// rejected than received.
    unsynced: [TopicStats; 4],
}

/// Kept alive for as long as the node runs (dropping undeclares).
struct Declarations {
    _inputs: zenoh::pubsub::Subscriber<()>,
    _robots_alive: zenoh::pubsub::Subscriber<()>,
    _regions: zenoh::query::Queryable<()>,
    _stats: zenoh::query::Queryable<()>,
    _token: zenoh::liveliness::LivelinessToken,
}

const CONTROL_QUEUE: usize = 1024;

impl Predictor {
    /// Opens the Zenoh session and declares subscribers, the regions queryable, the
    /// liveliness token `alive/predictor/ZID` and the watch on `alive/robot/*`.
    pub async fn start(settings: NodeSettings) -> Result<Predictor, NodeError> {
        let keys = Keys::new(&settings.site)?;
        let session = zenoh::open(settings.zenoh).await.map_err(zenoh_error("opening the session"))?;
        let stats = StatsHandle::default();
        let (data_tx, data_rx) = mpsc::channel(INPUT_QUEUE);
        let (control_tx, control_rx) = mpsc::channel(CONTROL_QUEUE);

        // One subscription to the whole site, sorted by key in the callback (`Topic::of_key`),
        // instead of one per input topic: Zenoh's per-sample cost on the receiving side grows
        // with the subscriptions a key is matched against. Local samples are the node's own
        // outputs (left out); other keys of the site are not inputs (counted, ignored). The
        // callback is `intake`'s: it also numbers the keys, whose first sightings the loop
        // declares (`input_keys`).
        let sightings = KeySightings::new(MAX_CACHED_INPUT_KEYS);
        let site_wide = keys.site_wide();
        let inputs = session
            .declare_subscriber(&site_wide)
            .allowed_origin(zenoh::sample::Locality::Remote)
            .callback(intake::callback(keys.clone(), data_tx, stats.clone(), sightings))
            .await
            .map_err(zenoh_error(format!("subscribing to {site_wide}")))?;
        let (tx, st) = (control_tx.clone(), stats.clone());
        let robots_alive = session
            .liveliness()
            .declare_subscriber(keys.robot_alive("*"))
            .history(true)
            .callback(move |sample| {
                if tx.try_send(Event::RobotLiveliness(sample)).is_err() {
                    st.update(|s| s.control_queue_full += 1);
                }
            })
            .await
            .map_err(zenoh_error("watching robots' liveliness"))?;
        let (tx, st) = (control_tx.clone(), stats.clone());
        let regions = session
            .declare_queryable(keys.regions())
            .callback(move |query| {
                if tx.try_send(Event::RegionsQuery(query)).is_err() {
                    st.update(|s| s.control_queue_full += 1);
                }
            })
            .await
            .map_err(zenoh_error("declaring the regions queryable"))?;
        let zid = session.zid().to_string();
        let (tx, st) = (control_tx, stats.clone());
        let stats_queryable = session
            .declare_queryable(keys.stats(&zid))
            .callback(move |query| {
                if tx.try_send(Event::StatsQuery(query)).is_err() {
                    st.update(|s| s.control_queue_full += 1);
                }
            })
            .await
            .map_err(zenoh_error("declaring the stats queryable"))?;
        let token = session
            .liveliness()
            .declare_token(keys.predictor_alive(&zid))
            .await
            .map_err(zenoh_error("declaring the liveliness token"))?;
        let region_map = codec::encode(&region_map(&settings.site, &settings.scenario));
        info!(site = settings.site, zid, regions = settings.scenario.regions.len(), "predictor started");
        Ok(Predictor {
            keys,
            tracker: Tracker::new(settings.params.tracker.clone()),
            scenario: settings.scenario,
            params: settings.params,
            session,
            declarations: Declarations {
                _inputs: inputs,
                _robots_alive: robots_alive,
                _regions: regions,
                _stats: stats_queryable,
                _token: token,
            },
            data_rx,
            control_rx,
            stats,
            region_map,
            beliefs: BTreeMap::new(),
            filters: BTreeMap::new(),
            robots: BTreeMap::new(),
            logs: Default::default(),
            input_keys: InputKeys::default(),
            unsynced: Default::default(),
        })
    }

    /// The node's counters, readable while it runs.
    pub fn stats(&self) -> StatsHandle {
        self.stats.clone()
    }

    /// The Zenoh id of the node's session.
    pub fn zid(&self) -> String {
        self.session.zid().to_string()
    }

    /// Runs until `shutdown` resolves, then undeclares everything and closes the session.
    pub async fn run(mut self, shutdown: impl Future) -> Result<NodeStats, NodeError> {
        tokio::pin!(shutdown);
        // belief_interval_s = 0: a belief round right after every input instead of on a
        // timer (what the end-to-end latency benchmark measures, BENCHMARKS.md).
        let immediate = self.params.belief_interval_s == 0.0;
        let period =
            if immediate { Duration::from_secs(3600) } else { Duration::from_secs_f64(self.params.belief_interval_s) };
        let mut belief_timer = tokio::time::interval(period);
        belief_timer.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
        let stats_period = Duration::from_secs_f64(self.params.stats_interval_s);
        let mut stats_timer = tokio::time::interval_at(tokio::time::Instant::now() + stats_period, stats_period);
        let mut last_stats = (Instant::now(), self.stats.snapshot());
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
                _ = belief_timer.tick() => Event::BeliefTick,
                _ = stats_timer.tick() => Event::StatsTick,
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
                Event::RegionsQuery(query) => self.on_regions_query(&query).await,
                Event::StatsQuery(query) => self.on_stats_query(&query).await,
                Event::BeliefTick => self.belief_round(super::now()).await,
                Event::StatsTick => last_stats = self.log_stats(last_stats),
                Event::Stop => break,
            }
        }
        info!("predictor stopping");
        let stats = self.stats.snapshot();
        drop(self.declarations);
        self.session.close().await.map_err(zenoh_error("closing the session"))?;
        Ok(stats)
    }

    fn on_input(&mut self, Input { topic, key, payload }: Input) {
        self.input_keys.take(&self.session, &key);
        let counts = &mut self.unsynced[topic as usize];
        counts.received += 1;
        let observation = match payload.and_then(|p| intake::decode(topic, &p)) {
            Ok(o) => o,
            Err(e) => {
                if e.is_invalid() {
                    counts.invalid += 1;
                } else {
                    counts.decode_failed += 1;
                }
                self.logs[topic as usize].warn(topic, self.input_keys.name(&key), &e);
                return;
            }
        };
        match observation {
            Observation::Detection(d) => {
                self.tracker.observe_detection(d);
            }
            Observation::Range(r) => {
                self.tracker.observe_range(r);
            }
            Observation::Interaction(i) => {
                self.tracker.observe_interaction(i, self.scenario.as_ref());
            }
            Observation::Robot(r) => self.on_robot_state(r),
        }
    }

    /// Brings the published stats up to date with the loop's own counts (samples
    /// received and rejected, the tracker's counters, input keys declared): once per batch of inputs
    /// (and in every belief round), not once per sample under the stats lock. Every other
    /// event finds them synced.
    fn sync_stats(&mut self) {
        let (counters, people) = (self.tracker.counters().clone(), self.tracker.len());
        let (unsynced, keys) = (std::mem::take(&mut self.unsynced), self.input_keys.declared());
        self.stats.update(|s| {
            for topic in Topic::ALL {
                s.topic_mut(topic).add(&unsynced[topic as usize]);
            }
            s.tracker = counters;
            s.people = people;
            s.input_keys_declared = keys;
        });
    }

    fn robot_entry(&mut self, id: &str) -> Option<&mut Robot> {
        if !self.robots.contains_key(id) {
            if self.robots.len() >= self.params.max_robots {
                self.stats.update(|s| s.robots_refused += 1);
                return None;
            }
            self.robots.insert(id.to_owned(), Robot::default());
        }
        self.robots.get_mut(id)
    }

    fn on_robot_state(&mut self, r: RobotObs) {
        let Some(robot) = self.robot_entry(&r.robot_id) else { return };
        if robot.state.as_ref().is_some_and(|s| r.stamp < s.stamp) {
            self.stats.update(|s| s.robot_states_stale += 1);
            return;
        }
        robot.state = Some(r);
        self.update_robot_counts();
    }

    fn on_robot_liveliness(&mut self, sample: &Sample) {
        let key = sample.key_expr().as_str();
        let Some(id) = self.keys.robot_of_alive_key(key).map(str::to_owned) else {
            debug!(key, "ignoring a liveliness token that is not a robot id");
            return;
        };
        match sample.kind() {
            SampleKind::Put => {
                if let Some(robot) = self.robot_entry(&id) {
                    robot.alive = true;
                    info!(robot = id, "robot appeared");
                }
            }
            SampleKind::Delete => {
                if self.robots.remove(&id).is_some() {
                    info!(robot = id, "robot gone");
                }
            }
        }
        self.update_robot_counts();
    }

    fn update_robot_counts(&self) {
        let live = self.robots.values().filter(|r| r.alive).count();
        let available = self.robots.values().filter(|r| r.eligible().is_some()).count();
        self.stats.update(|s| {
            s.robots_live = live;
            s.robots_available = available;
        });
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

    async fn put<M: codec::Schema>(&self, key: String, message: &M) -> bool {
        match codec::put(&self.session, &key, message).await {
            Ok(()) => true,
            Err(e) => {
                self.stats.update(|s| s.publish_failed += 1);
                warn!(key, "put failed: {e}");
                false
            }
        }
    }

    /// Expires people, publishes the beliefs that changed (each person at most once per
    /// round, i.e. per `belief_interval_s`), then one placement per available live robot.
    async fn belief_round(&mut self, now: Stamp) {
        for gone in self.tracker.expire(now) {
            self.beliefs.remove(&gone);
            self.filters.remove(&gone);
            info!(person = gone, "person dropped (unseen for person_ttl_s)");
        }
        let mut messages = Vec::new();
        let mut unreachable = 0;
        for track in self.tracker.tracks() {
            let (Some(fix), Some(pose)) = (track.fix, track.pose()) else { continue };
            if now - fix.stamp > self.params.visible_s {
                continue;
            }
            let changed = self
                .beliefs
                .get(&track.person_id)
                .is_none_or(|c| c.revision != track.revision && (fix.moving || c.last_region != track.last_region));
            if !changed {
                continue;
            }
            let belief = match self.params.method {
                BeliefMethod::Paper => self.scenario.belief(&pose, track.last_region),
                BeliefMethod::Filter(params) => {
                    let scenario = &self.scenario;
                    let filter = self
                        .filters
                        .entry(track.person_id.clone())
                        .or_insert_with(|| GoalFilter::new(scenario, track.last_region, params));
                    if filter.last_region() != track.last_region {
                        filter.set_last_region(scenario, track.last_region);
                    }
                    filter.update(scenario, &pose, fix.stamp);
                    filter.belief(scenario)
                }
            };
            let belief = if belief.reachable {
                messages.push(belief_message(&track.person_id, fix.stamp, &pose, track.last_region, &belief));
                Some(belief)
            } else {
                unreachable += 1;
                None
            };
            let cached =
                Cached { revision: track.revision, last_region: track.last_region, position: fix.position, belief };
            self.beliefs.insert(track.person_id.clone(), cached);
        }
        let mut published = 0;
        for m in &messages {
            published += u64::from(self.put(self.keys.belief(&m.person_id), m).await);
        }
        self.stats.update(|s| {
            s.beliefs_published += published;
            s.beliefs_unreachable += unreachable;
        });
        self.sync_stats();
        self.placement_round(now).await;
    }

    /// Coordinated placement (§5) of every available live robot for everyone's belief.
    async fn placement_round(&mut self, now: Stamp) {
        let people: Vec<(&str, Point2<f64>, &Belief)> =
            self.beliefs.iter().filter_map(|(id, c)| Some((id.as_str(), c.position, c.belief.as_ref()?))).collect();
        let robots: Vec<(&str, Point2<f64>)> =
            self.robots.iter().filter_map(|(id, r)| Some((id.as_str(), r.eligible()?))).collect();
        if people.is_empty() || robots.is_empty() {
            return;
        }
        let inputs: Vec<(Point2<f64>, &Belief)> = people.iter().map(|(_, p, b)| (*p, *b)).collect();
        let positions: Vec<Point2<f64>> = robots.iter().map(|(_, p)| *p).collect();
        let targets = self.scenario.place(&inputs, &positions);
        let mut messages = Vec::new();
        let mut unassigned = 0;
        for ((robot_id, _), target) in robots.iter().zip(targets) {
            match target {
                Some(t) => {
                    let served: Vec<(&str, Point2<f64>)> =
                        t.people.iter().map(|&i| (people[i].0, people[i].1)).collect();
                    messages.push(placement_message(robot_id, now, t.target, t.expected_distance_m, &served));
                }
                None => unassigned += 1,
            }
        }
        let mut published = 0;
        for m in &messages {
            published += u64::from(self.put(self.keys.placement(&m.robot_id), m).await);
        }
        self.stats.update(|s| {
            s.placements_published += published;
            s.placements_unassigned += unassigned;
        });
    }

    /// The periodic stats line: messages/s per topic, drops, people, robots.
    fn log_stats(&self, (since, before): (Instant, NodeStats)) -> (Instant, NodeStats) {
        let now = Instant::now();
        let stats = self.stats.snapshot();
        let secs = now.duration_since(since).as_secs_f64().max(1e-9);
        let rates: Vec<String> = Topic::ALL
            .iter()
            .map(|&t| {
                let (a, b) = (stats.topic(t), before.topic(t));
                format!("{} {:.1}/s ({} rejected)", t.name(), (a.received - b.received) as f64 / secs, a.rejected())
            })
            .collect();
        let tr = &stats.tracker;
        info!(
            "stats: {}; people {} (unplaceable {}, stale {}, refused {}, expired {}, unresolved interactions {}); \
             robots {} live / {} available; beliefs {} (+{}), placements {} (+{}); publish failures {}",
            rates.join(", "),
            stats.people,
            tr.unplaceable,
            tr.stale,
            tr.refused,
            tr.expired,
            tr.unresolved,
            stats.robots_live,
            stats.robots_available,
            stats.beliefs_published,
            stats.beliefs_published - before.beliefs_published,
            stats.placements_published,
            stats.placements_published - before.placements_published,
            stats.publish_failed,
        );
        (now, stats)
    }
}

/// Starts the node and runs it until `shutdown` resolves (mini-redis `server::run` style).
pub async fn run(settings: NodeSettings, shutdown: impl Future) -> Result<NodeStats, NodeError> {
    Predictor::start(settings).await?.run(shutdown).await
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::belief::PathObservation;

    #[test]
    fn beliefs_go_out_sorted_with_their_stamp_and_last_region() {
        let obs = |l| Some(PathObservation { length_m: l, heading_error_rad: 0.0 });
        let b = Belief::from_parts(&[0.2, 0.3, 0.5], &[obs(1.0), obs(9.0), None]);
        let m = belief_message("p1", 12.5, &Pose::new(1.0, 2.0, 0.5), Some(RegionId(2)), &b);
        assert_eq!(m.person_id, "p1");
        assert_eq!(m.stamp, Some(prost_types::Timestamp { seconds: 12, nanos: 500_000_000 }));
        assert_eq!(m.person_pose, Some(proto::Pose2D { x: 1.0, y: 2.0, theta: 0.5 }));
        assert_eq!(m.last_region_id, Some(2));
        let ids: Vec<u32> = m.regions.iter().map(|r| r.region_id).collect();
        assert_eq!(ids, [0, 1, 2], "0.2/2 > 0.3/10 > unreachable");
        assert_eq!(m.regions[2].probability, 0.0);
        let total: f64 = m.regions.iter().map(|r| r.probability).sum();
        assert!((total - 1.0).abs() < 1e-12);
        assert_eq!(belief_message("p", 0.0, &Pose::new(0.0, 0.0, 0.0), None, &b).last_region_id, None);
    }

    #[test]
    fn placements_face_the_first_person_served() {
        let m = placement_message("r1", 3.0, Point2::new(1.0, 1.0), 4.5, &[("p", Point2::new(1.0, 3.0))]);
        assert_eq!(m.robot_id, "r1");
        assert_eq!(m.person_ids, ["p"]);
        assert_eq!(m.expected_distance_m, 4.5);
        let t = m.target.unwrap();
        assert_eq!((t.x, t.y), (1.0, 1.0));
        assert!((t.theta - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert_eq!(placement_message("r1", 3.0, Point2::new(1.0, 1.0), 0.0, &[]).target.unwrap().theta, 0.0);
    }
}
