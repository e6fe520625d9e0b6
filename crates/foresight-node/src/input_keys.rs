//! The input keys the node has seen, declared in its own Zenoh session so that Zenoh
//! routes their samples from a cache.
//!
//! Zenoh's router caches a data route per *resource* of its tables. A camera's key
//! (`foresight/SITE/detections/cam1`) has none in the node's session: the node only
//! declared `foresight/SITE/**`, so the route of every sample on it was recomputed (the
//! key rebuilt as a string, parsed and matched against every declaration). On this
//! machine that was most of the node session's receive thread, and capped the node at
//! about a third of what a subscriber with a cached route takes (BENCHMARKS.md, part 4).
//! Declaring the key once (`Session::declare_keyexpr`) gives it a resource, and every
//! later sample on it is routed from the cache. The declaration stays local to the
//! session: no other peer sees it.
//!
//! Two halves: [`KeySightings`], on Zenoh's receive thread, numbers the keys (a map
//! lookup per sample) and tells which sample is the first on its key; [`InputKeys`], in
//! the loop, declares that key and keeps its name for the log.

use super::stats::Topic;
use std::cell::RefCell;
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;
use thread_local::ThreadLocal;
use tracing::{info, warn};
use zenoh::key_expr::KeyExpr;
use zenoh::Wait;

/// At most this many input keys are numbered and declared (one per sensor and robot);
/// samples on further keys are still taken, only routed without the cache.
pub const MAX_CACHED_INPUT_KEYS: usize = 4096;

/// Which key a sample came on.
#[derive(Debug, PartialEq, Eq)]
pub enum KeyRef {
    /// Seen before, under this number.
    Known(u32),
    /// Seen for the first time: the loop declares it under this number.
    New(u32, String),
    /// Beyond the cap of numbered keys: spelt out every time.
    Unnumbered(String),
}

/// Input keys with their topics and numbers.
type Numbers = HashMap<String, (Topic, u32), foldhash::fast::RandomState>;

/// The input keys seen so far, with their topics and numbers, up to a cap (the
/// callback's half). A known key's topic is looked up, not parsed again.
pub struct KeySightings {
    numbers: Mutex<Numbers>,
    /// Each receive thread's copy of the keys it has looked up, so that a known key costs
    /// no lock (every sample of the site passes here). Entries are never removed from
    /// `numbers`, so a copy never goes stale.
    seen: ThreadLocal<RefCell<Numbers>>,
    cap: usize,
    /// Whether reaching the cap was logged.
    full_reported: AtomicBool,
}

impl KeySightings {
    pub fn new(cap: usize) -> KeySightings {
        KeySightings {
            numbers: Mutex::new(HashMap::default()),
            seen: ThreadLocal::new(),
            cap,
            full_reported: AtomicBool::new(false),
        }
    }

    /// The topic and number of a key seen before.
    pub(super) fn known(&self, key: &str) -> Option<(Topic, u32)> {
        let seen = self.seen.get_or_default();
        if let Some(&known) = seen.borrow().get(key) {
            return Some(known);
        }
        let known = self.numbers.lock().expect("key sightings lock").get(key).copied()?;
        seen.borrow_mut().insert(key.to_owned(), known);
        Some(known)
    }

    /// The sample's key (an input key of `topic`) as the loop gets it. Numbers are given
    /// in order of first sight; beyond the cap keys are spelt out (reported once).
    pub(super) fn number(&self, key: &str, topic: Topic) -> KeyRef {
        let mut numbers = self.numbers.lock().expect("key sightings lock");
        if let Some(&(_, n)) = numbers.get(key) {
            return KeyRef::Known(n);
        }
        if numbers.len() >= self.cap {
            if !self.full_reported.swap(true, Ordering::Relaxed) {
                info!(cap = self.cap, key, "input keys beyond the cap are routed without Zenoh's route cache");
            }
            return KeyRef::Unnumbered(key.to_owned());
        }
        let n = numbers.len() as u32;
        numbers.insert(key.to_owned(), (topic, n));
        KeyRef::New(n, key.to_owned())
    }
}

/// The input keys by number, declared in the node's session (the loop's half).
#[derive(Default)]
pub struct InputKeys {
    /// Names by number (`None`: a number not handed over yet).
    names: Vec<Option<String>>,
    /// The declarations, kept for as long as the node runs (the session undeclares them
    /// when it closes).
    declared: Vec<KeyExpr<'static>>,
}

impl InputKeys {
    /// Takes in the key of a sample: a new one is declared. (Two receive threads may
    /// hand new keys over out of order, so numbers may arrive with gaps.)
    pub fn take(&mut self, session: &zenoh::Session, key: &KeyRef) {
        let KeyRef::New(n, name) = key else { return };
        match session.declare_keyexpr(name.clone()).wait() {
            Ok(k) => self.declared.push(k),
            Err(e) => warn!(key = name, "could not declare an input key (its samples are still taken): {e}"),
        }
        let n = *n as usize;
        if self.names.len() <= n {
            self.names.resize(n + 1, None);
        }
        self.names[n] = Some(name.clone());
    }

    /// The key's name, for the log.
    pub fn name<'a>(&'a self, key: &'a KeyRef) -> &'a str {
        match key {
            KeyRef::New(_, name) | KeyRef::Unnumbered(name) => name,
            KeyRef::Known(n) => self.names.get(*n as usize).and_then(Option::as_deref).unwrap_or("?"),
        }
    }

    /// Keys declared (their routes are cached).
    pub fn declared(&self) -> usize {
        self.declared.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn session() -> zenoh::Session {
        // Listens and connects nowhere, no scouting: the declarations are local anyway.
        let settings = crate::ZenohSettings::loopback(crate::Mode::Peer, vec![], vec![]);
        zenoh::open(settings.to_zenoh().unwrap()).wait().unwrap()
    }

    #[test]
    fn keys_are_numbered_in_order_of_first_sight_up_to_the_cap() {
        let sightings = KeySightings::new(2);
        let (cam1, lidar, cam2) =
            ("foresight/hq/detections/cam1", "foresight/hq/ranges/lidar", "foresight/hq/detections/cam2");
        assert_eq!(sightings.number(cam1, Topic::Detections), KeyRef::New(0, cam1.into()));
        assert_eq!(sightings.number(cam1, Topic::Detections), KeyRef::Known(0));
        assert_eq!(sightings.number(lidar, Topic::Ranges), KeyRef::New(1, lidar.into()));
        assert_eq!(sightings.number(cam2, Topic::Detections), KeyRef::Unnumbered(cam2.into())); // beyond the cap
        assert_eq!(sightings.number(cam2, Topic::Detections), KeyRef::Unnumbered(cam2.into()));
        assert_eq!(sightings.number(lidar, Topic::Ranges), KeyRef::Known(1));
        assert!(sightings.full_reported.load(Ordering::Relaxed));
        assert_eq!(sightings.known(lidar), Some((Topic::Ranges, 1)));
        assert_eq!(sightings.known(cam2), None);
    }

    #[test]
    fn every_receive_thread_knows_what_any_of_them_numbered() {
        // Each thread keeps its own copy of the keys it looked up: a key numbered after a
        // thread's first lookup must still be found by that thread, and by the others.
        let sightings = KeySightings::new(8);
        let (cam1, cam2) = ("foresight/hq/detections/cam1", "foresight/hq/detections/cam2");
        assert_eq!(sightings.number(cam1, Topic::Detections), KeyRef::New(0, cam1.into()));
        std::thread::scope(|scope| {
            scope.spawn(|| {
                assert_eq!(sightings.known(cam1), Some((Topic::Detections, 0)));
                assert_eq!(sightings.known(cam2), None);
                assert_eq!(sightings.number(cam2, Topic::Detections), KeyRef::New(1, cam2.into()));
                assert_eq!(sightings.known(cam2), Some((Topic::Detections, 1)));
            });
        });
        assert_eq!(sightings.known(cam1), Some((Topic::Detections, 0)));
        assert_eq!(sightings.known(cam2), Some((Topic::Detections, 1)));
        std::thread::scope(|scope| {
            scope.spawn(|| assert_eq!(sightings.known(cam2), Some((Topic::Detections, 1))));
        });
    }

    #[test]
    fn new_keys_are_declared_and_named_even_out_of_order() {
        let s = session();
        let mut keys = InputKeys::default();
        keys.take(&s, &KeyRef::New(1, "foresight/hq/ranges/lidar".into()));
        keys.take(&s, &KeyRef::Known(1));
        keys.take(&s, &KeyRef::New(0, "foresight/hq/detections/cam1".into()));
        assert_eq!(keys.declared(), 2);
        assert_eq!(keys.name(&KeyRef::Known(0)), "foresight/hq/detections/cam1");
        assert_eq!(keys.name(&KeyRef::Known(1)), "foresight/hq/ranges/lidar");
        assert_eq!(keys.name(&KeyRef::Unnumbered("x/y".into())), "x/y");
        s.close().wait().unwrap();
    }
}
