//! The node's input subscription callback, on Zenoh's receive thread: each sample of the
//! site is sorted by key (a key seen before by lookup), its encoding checked, and its
//! payload handed to the loop as an [`Input`]; the loop decodes it ([`decode`]).
//!
//! The receive thread is one per link and every sample passes it, so it does as little
//! as possible: decoding there made it the bottleneck of a paced stream (measured,
//! BENCHMARKS.md part 4), while decoding in the loop keeps two stages on two cores. What
//! crosses to the loop is only the payload: the sample's key and encoding are reference
//! counted, and dropping them on the loop's core made cache lines bounce between the
//! two cores for every sample. The key is passed as a small number ([`KeyRef`]).

use super::codec::{self, DecodeError};
use super::input_keys::{KeyRef, KeySightings};
use super::stats::{PerTopic, StatsHandle, Topic};
use foresight_core::tracking::Observation;
use foresight_wire::keys::Keys;
use foresight_wire::SiteLevels;
use tokio::sync::mpsc;
use tracing::debug;
use zenoh::bytes::{Encoding, ZBytes};
use zenoh::sample::{Sample, SampleFields};

/// Inputs the loop's queue holds: enough for the inputs that arrive during one belief
/// round of 1000 people (milliseconds) at the highest paced rate of the ingest
/// benchmark (2.4 M/s: about 20,000).
pub(crate) const INPUT_QUEUE: usize = 65_536;

/// A payload above this many bytes is large (an input message takes 100–300 bytes).
pub(crate) const LARGE_INPUT_BYTES: usize = 1024;

/// At most this many large payloads wait in the queue at once (more are counted as
/// `queue_full`), so that the queue holds at most `INPUT_QUEUE` × `LARGE_INPUT_BYTES` +
/// `MAX_LARGE_QUEUED` × `MAX_INPUT_BYTES` = 128 MiB of payloads, whatever is sent. Only large
/// payloads touch the shared counter: the usual ones cost nothing more.
pub(crate) const MAX_LARGE_QUEUED: usize = 1024;

/// Large payloads in the queue (the callback adds, the loop takes away: [`Input::taken`]).
pub(crate) type LargeQueued = std::sync::Arc<std::sync::atomic::AtomicUsize>;

/// What the loop gets for one input sample.
pub struct Input {
    pub topic: Topic,
    pub key: KeyRef,
    /// The payload, or why it is not the topic's message (its encoding says otherwise, or
    /// it is larger than any input: then its bytes are not queued).
    pub payload: Result<ZBytes, DecodeError>,
}

impl Input {
    /// The loop took this input off the queue: a large payload leaves the count.
    pub fn taken(&self, large: &LargeQueued) {
        if self.payload.as_ref().is_ok_and(|p| p.len() > LARGE_INPUT_BYTES) {
            large.fetch_sub(1, std::sync::atomic::Ordering::Relaxed);
        }
    }
}

/// The full protobuf name of a topic's message.
pub(crate) fn message_name(topic: Topic) -> &'static str {
    topic.kind().schema()
}

/// Payload → validated observation of the topic's message, admitted on the site's `level`
/// ([`foresight_wire::InputMessage::admit`]).
pub fn decode(topic: Topic, payload: &ZBytes, level: &SiteLevels) -> Result<(usize, Observation), DecodeError> {
    topic.kind().decode(&payload.to_bytes(), level)
}

/// Each topic's encoding (`application/protobuf;foresight.v1.NAME`), built once.
struct Expected(PerTopic<Encoding>);

impl Expected {
    fn new() -> Expected {
        Expected(PerTopic::from_fn(|topic| Encoding::APPLICATION_PROTOBUF.with_schema(message_name(topic))))
    }

    fn check(&self, topic: Topic, encoding: &Encoding) -> Result<(), DecodeError> {
        codec::check_encoding(encoding, &self.0[topic])
    }
}

/// Whether a payload of `len` bytes may wait in the queue: always when it is not large;
/// a large one only while fewer than [`MAX_LARGE_QUEUED`] are queued (it is counted in
/// `large` then, until [`Input::taken`]).
fn admit_large(len: usize, large: &LargeQueued) -> bool {
    use std::sync::atomic::Ordering::Relaxed;
    if len > LARGE_INPUT_BYTES && large.fetch_add(1, Relaxed) >= MAX_LARGE_QUEUED {
        large.fetch_sub(1, Relaxed);
        return false;
    }
    true
}

/// The callback of the site-wide subscription. A sample that finds the queue full (or,
/// large, finds `MAX_LARGE_QUEUED` large ones queued) is counted and dropped; a payload
/// over `MAX_INPUT_BYTES` is queued as its error, without its bytes.
pub fn callback(
    keys: Keys,
    tx: mpsc::Sender<Input>,
    stats: StatsHandle,
    sightings: KeySightings,
    large: LargeQueued,
) -> impl Fn(Sample) + Send + Sync + 'static {
    let expected = Expected::new();
    move |sample| {
        let SampleFields { key_expr, payload, encoding, .. } = sample.into();
        let key = key_expr.as_str();
        let known = sightings.known(key);
        let Some(topic) = known.map(|(topic, _)| topic).or_else(|| Topic::of_key(&keys, key)) else {
            if keys.relative(key).is_some_and(|k| k.starts_with("partition/")) {
                return; // the predictors' own exchange, which a subscription of its own takes
            }
            debug!(key, "not an input key: ignored");
            stats.update(|s| s.other_keys += 1);
            return;
        };
        let Ok(slot) = tx.try_reserve() else {
            stats.update(|s| s.topic_mut(topic).queue_full += 1);
            return;
        };
        let len = payload.len();
        let payload = if len > foresight_wire::MAX_INPUT_BYTES {
            Err(DecodeError::TooLarge { message: message_name(topic), len, max: foresight_wire::MAX_INPUT_BYTES })
        } else {
            if !admit_large(len, &large) {
                stats.update(|s| s.topic_mut(topic).queue_full += 1);
                return;
            }
            expected.check(topic, &encoding).map(|()| payload)
        };
        // Numbered only once the sample has its place, so that a new key is never lost
        // to a full queue before the loop names it.
        let key = known.map_or_else(|| sightings.number(key, topic), |(_, n)| KeyRef::Known(n));
        slot.send(Input { topic, key, payload });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn at_most_max_large_queued_large_payloads_wait_and_taking_one_frees_its_place() {
        let large = LargeQueued::default();
        for _ in 0..MAX_LARGE_QUEUED {
            assert!(admit_large(LARGE_INPUT_BYTES + 1, &large));
        }
        assert!(!admit_large(LARGE_INPUT_BYTES + 1, &large), "one over the cap");
        assert!(!admit_large(foresight_wire::MAX_INPUT_BYTES, &large));
        assert_eq!(large.load(std::sync::atomic::Ordering::Relaxed), MAX_LARGE_QUEUED, "refusals leave no trace");
        assert!(admit_large(LARGE_INPUT_BYTES, &large), "a payload of the threshold is not large");
        // The loop takes a large one: its place is free again; a small one frees nothing.
        let input = |n: usize| Input {
            topic: Topic::Detections,
            key: KeyRef::Known(0),
            payload: Ok(ZBytes::from(vec![0u8; n])),
        };
        input(10).taken(&large);
        assert_eq!(large.load(std::sync::atomic::Ordering::Relaxed), MAX_LARGE_QUEUED);
        input(LARGE_INPUT_BYTES + 1).taken(&large);
        assert!(admit_large(LARGE_INPUT_BYTES + 1, &large));
        assert!(!admit_large(LARGE_INPUT_BYTES + 1, &large));
        // The bound the queue's doc states: 128 MiB of payloads.
        assert_eq!(INPUT_QUEUE * LARGE_INPUT_BYTES + MAX_LARGE_QUEUED * foresight_wire::MAX_INPUT_BYTES, 128 << 20);
    }

    #[test]
    fn each_topic_takes_its_own_encoding_the_plain_ones_and_no_other() {
        let expected = Expected::new();
        for topic in Topic::ALL {
            assert!(expected.check(topic, &expected.0[topic]).is_ok());
            assert!(expected.check(topic, &Encoding::default()).is_ok());
            assert!(expected.check(topic, &Encoding::APPLICATION_PROTOBUF).is_ok());
            assert!(expected.check(topic, &Encoding::TEXT_PLAIN).is_err());
            let other = Topic::ALL.into_iter().find(|&t| t != topic).unwrap();
            let e = expected.check(topic, &expected.0[other]).unwrap_err();
            assert!(e.to_string().contains("is not `application/protobuf;foresight.v1."), "{e}");
        }
        // The text form of the expected encoding is accepted too (built separately).
        let text = Encoding::from("application/protobuf;foresight.v1.PersonDetection");
        assert!(expected.check(Topic::Detections, &text).is_ok());
    }
}
