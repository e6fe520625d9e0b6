//! What the predictor declares on its Zenoh session at start, kept alive while it runs
//! (dropping a declaration undeclares it): the site-wide input subscription, the control
//! watches and queryables (each only queues its event for the loop: [`forward`]), the
//! liveliness token and, with `[failover]`, the election's watches.

use super::{zenoh_error, Event, NodeError};
use crate::input_keys::KeySightings;
use crate::intake::{self, Input};
use crate::leader::Lead;
use crate::stats::StatsHandle;
use foresight_engine::{Leadership, LeadershipSettings};
use foresight_wire::keys::Keys;
use tokio::sync::mpsc;
use zenoh::pubsub::Subscriber;
use zenoh::query::{Query, Queryable};
use zenoh::sample::Sample;

/// Kept alive for as long as the node runs (dropping undeclares).
pub(super) struct Declarations {
    _inputs: Subscriber<()>,
    _robots_alive: Subscriber<()>,
    _regions: Queryable<()>,
    _stats: Queryable<()>,
    _latest: [Queryable<()>; 2],
    _token: zenoh::liveliness::LivelinessToken,
    /// With `[failover]`: the watches on the site's predictors and leader tokens.
    _election: Option<[Subscriber<()>; 2]>,
}

/// The channels and shared counters the callbacks feed.
pub(super) struct Wiring {
    pub data_tx: mpsc::Sender<Input>,
    pub control_tx: mpsc::Sender<Event>,
    pub stats: StatsHandle,
    pub sightings: KeySightings,
    pub large_queued: intake::LargeQueued,
}

impl Declarations {
    /// Declares everything on `session` for the site of `keys`; returns the declarations
    /// and who publishes (the only predictor, or the election's state with `failover`).
    pub(super) async fn declare(
        session: &zenoh::Session,
        keys: &Keys,
        failover: Option<&LeadershipSettings>,
        w: Wiring,
    ) -> Result<(Declarations, Lead), NodeError> {
        let (control_tx, stats) = (&w.control_tx, &w.stats);
        let zid = session.zid().to_string();
        // One subscription to the whole site, sorted by key in the callback (`Topic::of_key`),
        // instead of one per input topic: Zenoh's per-sample cost on the receiving side grows
        // with the subscriptions a key is matched against. Local samples are the node's own
        // outputs (left out); other keys of the site are not inputs (counted, ignored). The
        // callback is `intake`'s: it also numbers the keys, whose steady ones the loop
        // declares (`input_keys`).
        let site_wide = keys.site_wide();
        let inputs = session
            .declare_subscriber(&site_wide)
            .allowed_origin(zenoh::sample::Locality::Remote)
            .callback(intake::callback(keys.clone(), w.data_tx, stats.clone(), w.sightings, w.large_queued))
            .await
            .map_err(zenoh_error(format!("subscribing to {site_wide}")))?;
        // The control callbacks only queue their event for the loop (`forward`).
        let c = Control { session, tx: control_tx, stats };
        let robots_alive =
            c.watch(keys.robot_alive("*"), Event::RobotLiveliness, "watching robots' liveliness").await?;
        let regions = c.queryable(keys.regions(), Event::RegionsQuery, "declaring the regions queryable").await?;
        let stats_queryable = c.queryable(keys.stats(&zid), Event::StatsQuery, "declaring the stats queryable").await?;
        let latest_beliefs =
            c.queryable(keys.all_beliefs(), Event::LatestQuery, "declaring the latest beliefs' queryable").await?;
        let latest_placements = c
            .queryable(keys.all_placements(), Event::LatestQuery, "declaring the latest placements' queryable")
            .await?;
        let (lead, election) = match failover {
            None => (Lead::single(crate::now()), None),
            Some(f) => {
                let what = "watching the predictors' liveliness";
                let predictors = c.watch(keys.predictor_alive("*"), Event::PredictorLiveliness, what).await?;
                let what = "watching the leader tokens";
                let leaders = c.watch(keys.leader("*", "*"), Event::LeaderLiveliness, what).await?;
                let state = Leadership::new(zid.clone(), f.clone(), crate::now());
                (Lead::elected(state), Some([predictors, leaders]))
            }
        };
        let token = session
            .liveliness()
            .declare_token(keys.predictor_alive(&zid))
            .await
            .map_err(zenoh_error("declaring the liveliness token"))?;
        let declarations = Declarations {
            _inputs: inputs,
            _robots_alive: robots_alive,
            _regions: regions,
            _stats: stats_queryable,
            _latest: [latest_beliefs, latest_placements],
            _token: token,
            _election: election,
        };
        Ok((declarations, lead))
    }
}

/// Declares the control callbacks: each queues its event for the loop ([`forward`]).
struct Control<'a> {
    session: &'a zenoh::Session,
    tx: &'a mpsc::Sender<Event>,
    stats: &'a StatsHandle,
}

impl Control<'_> {
    /// A queryable on `key` whose queries become `event`.
    async fn queryable(
        &self,
        key: String,
        event: fn(Query) -> Event,
        what: &'static str,
    ) -> Result<Queryable<()>, NodeError> {
        self.session
            .declare_queryable(key)
            .callback(forward(self.tx, self.stats, event))
            .await
            .map_err(zenoh_error(what))
    }

    /// A watch on the liveliness tokens matching `key` (those alive now included), whose
    /// samples become `event`.
    async fn watch(
        &self,
        key: String,
        event: fn(Sample) -> Event,
        what: &'static str,
    ) -> Result<Subscriber<()>, NodeError> {
        self.session
            .liveliness()
            .declare_subscriber(key)
            .history(true)
            .callback(forward(self.tx, self.stats, event))
            .await
            .map_err(zenoh_error(what))
    }
}

/// A callback that queues `event(item)` for the loop; a full control queue drops it and
/// counts it (`control_queue_full`).
pub(super) fn forward<T: 'static>(
    tx: &mpsc::Sender<Event>,
    stats: &StatsHandle,
    event: fn(T) -> Event,
) -> impl Fn(T) + Send + Sync + 'static {
    let (tx, stats) = (tx.clone(), stats.clone());
    move |item| {
        if tx.try_send(event(item)).is_err() {
            stats.update(|s| s.control_queue_full += 1);
        }
    }
}
