//! The round's beliefs: each visible person whose track changed gets a new one (the
//! paper's, or the recursive goal filter's), and the walk since their last interaction is
//! scored for the prior choice on the way.

use super::{Computed, Engine, WALK_SCORE_INTERVAL_S};
use foresight_core::belief::PathObservation;
use foresight_core::building::Building;
use foresight_core::filter::{BeliefMethod, GoalFilter};
use foresight_core::geometry::Pose;
use foresight_core::prior_choice::WalkScore;
use foresight_core::regions::RegionId;
use foresight_core::scenario::PriorTables;
use foresight_core::tracking::Stamp;

impl Engine {
    /// Recomputes the beliefs of the visible people whose track changed since their last
    /// belief (moving, or a new last region). Returns their indices in id order.
    pub(super) fn update_beliefs(&mut self, now: Stamp) -> Vec<usize> {
        let (building, method, visible_s) = (&self.building, self.settings.method, self.settings.visible_s);
        let priors = self.priors.as_ref();
        let candidates = self.candidates.as_ref();
        let mut changed = Vec::new();
        let (mut computed, mut unreachable) = (0, 0);
        for (i, track) in self.tracker.tracks_mut().enumerate() {
            let (Some(fix), Some(pose)) = (track.fix, track.pose()) else { continue };
            if now - fix.stamp > visible_s || !building.owns(track.state.level) {
                continue;
            }
            let (revision, last_region) = (track.revision, track.last_region);
            let state = &mut track.state;
            let level = state.level;
            let last_class = if priors.has_class_rows() { state.last_class.clone() } else { None };
            // Due when the track changed by a move, a new last interaction, or a new level
            // (the first fix after a ride is still: its motion starts afresh).
            let moved = |c: &Computed| {
                fix.moving || c.last_region != last_region || c.last_class != last_class || c.level != level
            };
            let stale = state.computed.as_ref().is_none_or(|c| c.revision != revision && moved(c));
            if !stale {
                continue;
            }
            // The walk's score and the paper's belief share the pose's path observations.
            let class = last_class.as_deref();
            let observed = candidates.and_then(|[configured, learned]| {
                let last = (last_region, class);
                score_walk(&mut state.walk, building, level, [configured, learned], &pose, last, fix.stamp)
            });
            let belief = match method {
                BeliefMethod::Paper => {
                    let observations = observed.unwrap_or_else(|| building.observe(level, &pose));
                    let prior = priors.prior_given_class(last_region, class);
                    building.belief_with_prior(level, &pose, &prior, observations)
                }
                BeliefMethod::Filter(params) => {
                    let prior = || priors.prior_given_class(last_region, class).into_owned();
                    let filter =
                        state.filter.get_or_insert_with(|| GoalFilter::with_prior(last_region, prior(), params));
                    if filter.last_region() != last_region || state.filter_class != last_class {
                        filter.set_last_region_with_prior(last_region, prior());
                        state.filter_class.clone_from(&last_class);
                    }
                    filter.update_in_building(building, level, &pose, fix.stamp);
                    filter.belief()
                }
            };
            computed += 1;
            let belief = if belief.reachable {
                changed.push(i);
                Some(belief)
            } else {
                unreachable += 1;
                None
            };
            state.computed =
                Some(Computed { revision, last_region, last_class, level, position: fix.position, belief });
        }
        self.counters.beliefs += computed - unreachable;
        self.counters.beliefs_unreachable += unreachable;
        changed
    }
}

/// Adds the pose to the person's walk score, unless it scored a fix less than
/// [`WALK_SCORE_INTERVAL_S`] ago. Returns the pose's path observations when it computed
/// them (the paper's belief is made from the same).
fn score_walk(
    walk: &mut Option<(WalkScore, Stamp)>,
    building: &Building,
    level: usize,
    candidates: [&PriorTables; 2],
    pose: &Pose,
    (last_region, class): (Option<RegionId>, Option<&str>),
    stamp: Stamp,
) -> Option<Vec<Option<PathObservation>>> {
    if walk.as_ref().is_some_and(|(_, at)| stamp - at < WALK_SCORE_INTERVAL_S) {
        return None;
    }
    let (score, at) = walk.get_or_insert_with(|| (WalkScore::new(2, building.regions().len()), stamp));
    let priors = candidates.map(|c| c.prior_given_class(last_region, class));
    let observations = building.observe(level, pose);
    score.observe(&[&*priors[0], &*priors[1]], &observations);
    *at = stamp;
    Some(observations)
}
