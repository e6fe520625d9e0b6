//! Who publishes for the site, and what late joiners are answered: the node's side of
//! [`Leadership`] (its tokens) and the latest belief per person and placement per robot.

use super::codec;
use super::stats::StatsHandle;
use foresight_core::tracking::Stamp;
use foresight_engine::{Leadership, Transition};
use foresight_wire::keys::Keys;
use foresight_wire::proto;
use std::collections::BTreeMap;
use tracing::{info, warn};
use zenoh::bytes::ZBytes;
use zenoh::key_expr::KeyExpr;
use zenoh::query::Query;
use zenoh::sample::{Sample, SampleKind};

/// Whether this predictor publishes, and with which epoch.
pub(crate) enum Lead {
    /// The site's only predictor: active from the start.
    Single { epoch: u64 },
    /// One of the site's predictors, elected by liveliness; `token` is the leader token
    /// while active.
    Elected { state: Leadership, token: Option<zenoh::liveliness::LivelinessToken> },
}

impl Lead {
    /// The site's only predictor, started at `now`: its epoch is the clock in milliseconds,
    /// so that a restarted predictor's is higher than its previous life's.
    pub(crate) fn single(now: Stamp) -> Lead {
        Lead::Single { epoch: (now * 1e3) as u64 }
    }

    /// One of the site's predictors, a standby until it is elected.
    pub(crate) fn elected(state: Leadership) -> Lead {
        Lead::Elected { state, token: None }
    }

    /// The epoch this predictor publishes with now; `None`: a standby.
    pub(crate) fn epoch(&self) -> Option<u64> {
        match self {
            Lead::Single { epoch } => Some(*epoch),
            Lead::Elected { state, .. } => state.epoch(),
        }
    }

    /// A predictor's liveliness token `alive/predictor/ZID` came or went.
    pub(crate) fn on_predictor(&mut self, keys: &Keys, sample: &Sample) {
        let Lead::Elected { state, .. } = self else { return };
        if let Some(id) = keys.predictor_of_alive_key(sample.key_expr().as_str()) {
            state.peer(id, sample.kind() == SampleKind::Put);
        }
    }

    /// A leader token `leader/ZID/EPOCH` came or went.
    pub(crate) fn on_leader(&mut self, keys: &Keys, sample: &Sample) {
        let Lead::Elected { state, .. } = self else { return };
        if let Some((id, epoch)) = keys.leader_of_key(sample.key_expr().as_str()) {
            state.leader(id, epoch, sample.kind() == SampleKind::Put);
        }
    }

    /// Applies the election rules at `now` (a claim declares the leader token, a step-down
    /// undeclares it). Returns the epoch to publish with, `None` for a standby.
    pub(crate) async fn tick(
        &mut self,
        session: &zenoh::Session,
        keys: &Keys,
        stats: &StatsHandle,
        now: Stamp,
    ) -> Option<u64> {
        let Lead::Elected { state, token } = self else { return self.epoch() };
        match state.tick(now) {
            Some(Transition::Claimed { epoch }) => {
                let key = keys.leader(&session.zid().to_string(), &epoch.to_string());
                match session.liveliness().declare_token(&key).await {
                    Ok(t) => *token = Some(t),
                    Err(e) => warn!(key, "could not declare the leader token: {e}"),
                }
                stats.update(|s| s.leadership_claims += 1);
                info!(epoch, "active: this predictor publishes the site's beliefs and placements");
            }
            Some(Transition::SteppedDown { epoch, why }) => {
                *token = None;
                stats.update(|s| s.leadership_step_downs += 1);
                warn!(epoch, ?why, "standby: stepped down, publishing nothing");
            }
            None => {}
        }
        state.epoch()
    }
}

/// The latest belief per person and placement per robot, as published (bounded by the
/// tracker's and the robots' bounds: entries go with their person or robot). Keeping one
/// costs a map lookup and two reference-counted clones per message; the keys are parsed as
/// key expressions only when a query comes, which is rare.
#[derive(Default)]
pub(crate) struct Latest {
    beliefs: BTreeMap<String, (String, ZBytes)>,
    placements: BTreeMap<String, (String, ZBytes)>,
}

impl Latest {
    pub(crate) fn keep_belief(&mut self, person_id: &str, key: String, payload: ZBytes) {
        keep(&mut self.beliefs, person_id, key, payload);
    }

    pub(crate) fn keep_placement(&mut self, robot_id: &str, key: String, payload: ZBytes) {
        keep(&mut self.placements, robot_id, key, payload);
    }

    /// The person expired: no belief of theirs is answered any more.
    pub(crate) fn forget_person(&mut self, person_id: &str) {
        self.beliefs.remove(person_id);
    }

    /// Keeps the placements of the robots for which `known` holds.
    pub(crate) fn retain_robots(&mut self, known: impl Fn(&str) -> bool) {
        self.placements.retain(|id, _| known(id));
    }

    /// Answers a late joiner with the latest belief of every person and placement of
    /// every robot its key expression matches.
    pub(crate) async fn answer(&self, query: &Query, stats: &StatsHandle) {
        let asked = query.key_expr();
        let (beliefs, placements) = (codec::encoding::<proto::GoalBelief>(), codec::encoding::<proto::Placement>());
        let latest = self.beliefs.values().map(|e| (e, &beliefs));
        for ((key, payload), encoding) in latest.chain(self.placements.values().map(|e| (e, &placements))) {
            // Validation keeps ids to key chunks, so every key parses.
            let Ok(key) = KeyExpr::try_from(key.as_str()) else { continue };
            if !asked.intersects(&key) {
                continue;
            }
            if let Err(e) = query.reply(key.clone(), payload.clone()).encoding(encoding.clone()).await {
                stats.update(|s| s.publish_failed += 1);
                warn!(key = key.as_str(), "could not answer a query for the latest: {e}");
            }
        }
        stats.update(|s| s.latest_queries += 1);
    }
}

/// Keeps `payload` (put on `key`) as the latest under `id`.
fn keep(latest: &mut BTreeMap<String, (String, ZBytes)>, id: &str, key: String, payload: ZBytes) {
    match latest.get_mut(id) {
        Some(entry) => *entry = (key, payload),
        None => {
            latest.insert(id.to_owned(), (key, payload));
        }
    }
}
