//! The node's counters: every input sample is either used or counted here, per topic,
//! and answered as JSON on `foresight/SITE/stats/predictor/ZID`.

use foresight_core::tracking::TrackerCounters;
use foresight_wire::keys::Keys;
use std::sync::{Arc, Mutex};

/// Counters of one input topic.
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize)]
pub struct TopicStats {
    /// Samples that reached the loop.
    pub received: u64,
    /// Payloads that are not the topic's protobuf message (or carry another encoding).
    pub decode_failed: u64,
    /// Messages that decoded but make no sense (non-finite numbers, empty ids...).
    pub invalid: u64,
    /// Samples dropped because the node's input queue was full.
    pub queue_full: u64,
    /// Valid messages whose `level` names another building level than the site's: not
    /// admitted (`foresight_wire::SiteLevels::admits`). Samples and the adapters' messages
    /// alike (`received` counts samples only).
    pub other_level: u64,
}

impl TopicStats {
    /// Adds `other`'s counts to these.
    pub fn add(&mut self, other: &TopicStats) {
        self.received += other.received;
        self.decode_failed += other.decode_failed;
        self.invalid += other.invalid;
        self.queue_full += other.queue_full;
        self.other_level += other.other_level;
    }

    /// Every sample that did not get through decoding (those on other levels did, and
    /// are counted apart: `other_level`).
    pub fn rejected(&self) -> u64 {
        self.decode_failed + self.invalid + self.queue_full
    }
}

/// Everything the node counted. Nothing is dropped without a counter here. Answered as
/// JSON on `foresight/SITE/stats/predictor/ZID`.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct NodeStats {
    /// Online learning of the interaction model: transitions learned and over the caps.
    pub learning: foresight_engine::LearningCounters,
    /// Writes of the learning state file that failed (retried after the next round).
    pub learning_saves_failed: u64,
    pub detections: TopicStats,
    pub ranges: TopicStats,
    pub interactions: TopicStats,
    pub robot_states: TopicStats,
    /// Robot states older than the robot's last (ignored).
    pub robot_states_stale: u64,
    /// Remote samples on keys of the site that are no input topic (another node's
    /// outputs, a misspelt topic such as `detection/cam1`): ignored, and counted here so
    /// that a publisher on a wrong key shows up.
    pub other_keys: u64,
    /// Input keys numbered (the node's private `input_keys`; at most `[node] max_input_keys`).
    pub input_keys_numbered: usize,
    /// Steady input keys declared now in the node's session so that Zenoh caches their
    /// routes (the node's private `input_keys`; at most `[node] max_declared_keys`).
    pub input_keys_declared: usize,
    /// Declarations given up (undeclared) for a newer steady key.
    pub input_keys_undeclared: u64,
    /// Samples on keys beyond `max_input_keys`: taken like any other (they are in the
    /// topics' `received`), their keys spelt out instead of numbered.
    pub input_samples_unnumbered: u64,
    /// Liveliness changes and queries dropped because the control queue was full.
    pub control_queue_full: u64,
    pub tracker: TrackerCounters,
    pub people: usize,
    pub robots_live: usize,
    pub robots_available: usize,
    /// Robots beyond `max_robots` (ignored).
    pub robots_refused: u64,
    /// Robots of the ROS 2, LCM and Open-RMF adapters no longer present: no state within
    /// their `robot_timeout_s`.
    pub robots_timed_out: u64,
    pub beliefs_published: u64,
    /// Beliefs not published because no region is reachable from the person.
    pub beliefs_unreachable: u64,
    pub placements_published: u64,
    /// Robots that got no placement because no admissible target was left.
    pub placements_unassigned: u64,
    pub regions_queries: u64,
    /// `get`s answered with the latest beliefs and placements (late joiners).
    pub latest_queries: u64,
    /// Times this predictor became the site's active one (`[failover]`).
    pub leadership_claims: u64,
    /// Times it stepped down (superseded, or stalled beyond the lease).
    pub leadership_step_downs: u64,
    /// Writes of `people_state_file` that failed (retried a second later).
    pub people_saves_failed: u64,
    /// Puts and replies that Zenoh refused.
    pub publish_failed: u64,
    /// Adapters' input messages that did not validate (dropped; an adapter validates what
    /// it translates, so this counts adapter bugs).
    pub adapter_messages_invalid: u64,
    /// On a building split over several predictors: the other partitions' rounds taken,
    /// those that were no valid round of this building (dropped), and those of an epoch
    /// below the newest seen of their partition (a superseded predictor's; dropped).
    pub partition_rounds_received: u64,
    pub partition_rounds_invalid: u64,
    pub partition_rounds_superseded: u64,
    /// The engine's hand-offs from other partitions taken and refused, and its people
    /// released because another partition claimed them.
    pub handoffs_taken: u64,
    pub handoffs_refused: u64,
    pub people_released: u64,
    /// The adapters' own counters (ROS 2, LCM, ...), by adapter name, as each reports them.
    pub adapters: std::collections::BTreeMap<String, serde_json::Value>,
}

impl NodeStats {
    /// The periodic stats line (after `stats: `): messages/s per topic over the `secs`
    /// since `before`, drops, people, robots, outputs.
    pub(super) fn line(&self, before: &NodeStats, secs: f64) -> String {
        let secs = secs.max(1e-9);
        let rates: Vec<String> = Topic::ALL
            .iter()
            .map(|&t| {
                let (a, b) = (self.topic(t), before.topic(t));
                let rate = (a.received - b.received) as f64 / secs;
                format!("{} {rate:.1}/s ({} rejected, {} on other levels)", t.name(), a.rejected(), a.other_level)
            })
            .collect();
        let tr = &self.tracker;
        format!(
            "{}; people {} (unplaceable {}, stale {}, refused {}, expired {}, handed over {}, unresolved interactions {}); \
             robots {} live / {} available; beliefs {} (+{}), placements {} (+{}); publish failures {}",
            rates.join(", "),
            self.people,
            tr.unplaceable,
            tr.stale,
            tr.refused,
            tr.expired,
            tr.handed_over,
            tr.unresolved,
            self.robots_live,
            self.robots_available,
            self.beliefs_published,
            self.beliefs_published - before.beliefs_published,
            self.placements_published,
            self.placements_published - before.placements_published,
            self.publish_failed,
        ) + &self.partition_line()
    }

    /// The stats line's part for a predictor of part of a building (empty otherwise: no
    /// other partition's round came).
    fn partition_line(&self) -> String {
        if self.partition_rounds_received + self.partition_rounds_invalid == 0 {
            return String::new();
        }
        format!(
            "; other partitions' rounds {} ({} invalid, {} superseded), hand-offs taken {} (refused {}), people released {}",
            self.partition_rounds_received,
            self.partition_rounds_invalid,
            self.partition_rounds_superseded,
            self.handoffs_taken,
            self.handoffs_refused,
            self.people_released
        )
    }

    pub(super) fn topic_mut(&mut self, topic: Topic) -> &mut TopicStats {
        match topic {
            Topic::Detections => &mut self.detections,
            Topic::Ranges => &mut self.ranges,
            Topic::Interactions => &mut self.interactions,
            Topic::RobotStates => &mut self.robot_states,
        }
    }
    pub(super) fn topic(&self, topic: Topic) -> &TopicStats {
        match topic {
            Topic::Detections => &self.detections,
            Topic::Ranges => &self.ranges,
            Topic::Interactions => &self.interactions,
            Topic::RobotStates => &self.robot_states,
        }
    }
}

/// A shared view of the node's counters (for tests, the demo and the stats line).
#[derive(Debug, Clone, Default)]
pub struct StatsHandle(Arc<Mutex<NodeStats>>);

impl StatsHandle {
    pub fn snapshot(&self) -> NodeStats {
        self.0.lock().expect("stats lock").clone()
    }
    /// Where adapters report their counters (`adapters.NAME` of these stats).
    pub fn reports(&self) -> foresight_adapter::ReportSink {
        std::sync::Arc::new(self.clone())
    }

    pub(super) fn update(&self, f: impl FnOnce(&mut NodeStats)) {
        f(&mut self.0.lock().expect("stats lock"));
    }
}

impl foresight_adapter::Reports for StatsHandle {
    fn report(&self, name: &str, counters: serde_json::Value) {
        self.update(|s| {
            s.adapters.insert(name.to_owned(), counters);
        });
    }
}

/// The input topics.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Topic {
    Detections,
    Ranges,
    Interactions,
    RobotStates,
}

/// One `T` per input topic, indexed by [`Topic`].
#[derive(Debug, Clone, Default, PartialEq)]
pub(super) struct PerTopic<T>([T; 4]);

impl<T> PerTopic<T> {
    /// A value per topic, made by `f`.
    pub(super) fn from_fn(f: impl FnMut(Topic) -> T) -> Self {
        PerTopic(Topic::ALL.map(f))
    }
}

impl<T> std::ops::Index<Topic> for PerTopic<T> {
    type Output = T;
    fn index(&self, topic: Topic) -> &T {
        &self.0[topic as usize]
    }
}

impl<T> std::ops::IndexMut<Topic> for PerTopic<T> {
    fn index_mut(&mut self, topic: Topic) -> &mut T {
        &mut self.0[topic as usize]
    }
}

impl Topic {
    pub(super) const ALL: [Topic; 4] = [Topic::Detections, Topic::Ranges, Topic::Interactions, Topic::RobotStates];
    /// The topic of a message kind.
    pub(super) fn of_kind(kind: foresight_wire::InputKind) -> Topic {
        use foresight_wire::InputKind;
        match kind {
            InputKind::Detection => Topic::Detections,
            InputKind::Range => Topic::Ranges,
            InputKind::Interaction => Topic::Interactions,
            InputKind::RobotState => Topic::RobotStates,
        }
    }
    /// The message the topic carries.
    pub(super) fn kind(self) -> foresight_wire::InputKind {
        use foresight_wire::InputKind;
        match self {
            Topic::Detections => InputKind::Detection,
            Topic::Ranges => InputKind::Range,
            Topic::Interactions => InputKind::Interaction,
            Topic::RobotStates => InputKind::RobotState,
        }
    }
    pub(super) fn name(self) -> &'static str {
        match self {
            Topic::Detections => "detections",
            Topic::Ranges => "ranges",
            Topic::Interactions => "interactions",
            Topic::RobotStates => "robot states",
        }
    }
    /// The input topic of a sample's key: exactly the keys that [`Self::key`]'s key
    /// expressions match (one chunk for the sensor or robot id), `None` for any other
    /// key of the site (the node's outputs, a key one chunk too long) or of another site.
    /// The node subscribes once to the whole site and sorts samples with this: one
    /// subscription costs Zenoh less per sample than four (BENCHMARKS.md, part 4).
    pub(super) fn of_key(keys: &Keys, key: &str) -> Option<Topic> {
        let mut chunks = keys.relative(key)?.split('/');
        let (kind, id, rest) = (chunks.next()?, chunks.next()?, chunks.next());
        let topic = match (kind, rest) {
            ("detections", None) => Topic::Detections,
            ("ranges", None) => Topic::Ranges,
            ("interactions", None) => Topic::Interactions,
            ("robots", Some("state")) => Topic::RobotStates,
            _ => return None,
        };
        (chunks.next().is_none() && foresight_core::tracking::is_key_chunk(id)).then_some(topic)
    }

    /// The key expression of the topic's inputs (docs/interfaces.md): what [`Self::of_key`]
    /// recognises.
    #[cfg(test)]
    fn key(self, keys: &Keys) -> String {
        match self {
            Topic::Detections => keys.detections("*"),
            Topic::Ranges => keys.ranges("*"),
            Topic::Interactions => keys.interactions("*"),
            Topic::RobotStates => keys.robot_state("*"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use zenoh::key_expr::KeyExpr;

    #[test]
    fn the_stats_line_shows_each_topics_rate_rejections_and_other_levels() {
        let before = NodeStats::default();
        let detections = TopicStats { received: 20, invalid: 1, queue_full: 2, other_level: 3, ..Default::default() };
        let now = NodeStats { detections, ..Default::default() };
        let line = now.line(&before, 2.0);
        assert!(line.starts_with("detections 10.0/s (3 rejected, 3 on other levels), ranges 0.0/s"), "{line}");
        assert!(!line.contains("partitions"), "{line}");
        let partition = NodeStats { partition_rounds_received: 7, handoffs_taken: 2, people_released: 1, ..now };
        let line = partition.line(&before, 2.0);
        assert!(
            line.ends_with("; other partitions' rounds 7 (0 invalid, 0 superseded), hand-offs taken 2 (refused 0), people released 1"),
            "{line}"
        );
    }

    #[test]
    fn a_key_is_sorted_to_the_topic_whose_key_expression_matches_it() {
        // The reference is Zenoh's own matching of each topic's key expression.
        let keys = Keys::new("hq").unwrap();
        let samples = [
            "foresight/hq/detections/cam1",
            "foresight/hq/ranges/lidar_2",
            "foresight/hq/interactions/kitchen",
            "foresight/hq/robots/r1/state",
            "foresight/hq/robots/r1/placement",
            "foresight/hq/beliefs/person_3",
            "foresight/hq/detections/cam1/extra",
            "foresight/hq/detections",
            "foresight/hq/robots/r1/state/x",
            "foresight/hq/regions",
            "foresight/hq/alive/robot/r1",
            "foresight/other/detections/cam1",
            "foresight/hqx/detections/cam1",
            "elsewhere/hq/detections/cam1",
        ];
        for sample in samples {
            let k = KeyExpr::try_from(sample).unwrap();
            let expected: Vec<Topic> =
                Topic::ALL.into_iter().filter(|t| KeyExpr::try_from(t.key(&keys)).unwrap().intersects(&k)).collect();
            assert!(expected.len() <= 1, "{sample}: topics overlap");
            assert_eq!(Topic::of_key(&keys, sample), expected.first().copied(), "{sample}");
        }
        assert_eq!(Topic::of_key(&keys, "foresight/hq/detections/cam1"), Some(Topic::Detections));
        assert_eq!(Topic::of_key(&keys, "foresight/hq/robots/r1/state"), Some(Topic::RobotStates));
    }
}
