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
//! Declared keys are siblings in Zenoh's resource tree, and that has a price: the route
//! of a sample on a key that is *not* declared is computed by walking the tree, and that
//! walk visits every declared sibling (`Resource::get_matches`). With every new key
//! declared, a flood of one-shot keys made each sample on a new key, and each
//! declaration, slower than the last (RELIABILITY.md, "Input-key bookkeeping"). So a key is
//! declared only once it is steady (its second sample), at most `max_declared` are
//! declared at a time, and when they are all taken the least recently used is undeclared
//! for the new one, if it has been idle for [`IDLE_BEFORE_UNDECLARE`]. A flood of
//! distinct keys then costs what an undeclared key costs, whatever its size, and the
//! memory of the bookkeeping is bounded by the caps.
//!
//! Two halves: [`KeySightings`], on Zenoh's receive thread, numbers the keys (a map
//! lookup per sample) up to `max_numbered`, and tells which sample is the first on its
//! key; [`InputKeys`], in the loop, keeps the names, declares the steady keys and counts
//! what was not numbered.

use super::stats::Topic;
use std::cell::RefCell;
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};
use thread_local::ThreadLocal;
use tracing::{info, warn};
use zenoh::key_expr::KeyExpr;
use zenoh::Wait;

/// At most this many input keys are numbered by default (`[node] max_input_keys`);
/// samples on further keys are still taken, their keys spelt out.
pub(crate) const MAX_NUMBERED_INPUT_KEYS: usize = 4096;

/// At most this many input keys are declared at a time by default
/// (`[node] max_declared_keys`): every sample on a key that is not declared costs Zenoh a
/// visit per declared key.
pub(crate) const MAX_DECLARED_INPUT_KEYS: usize = 256;

/// A declared key unused for this long may be undeclared for a new steady key.
pub(crate) const IDLE_BEFORE_UNDECLARE: Duration = Duration::from_secs(10);

/// Which key a sample came on.
#[derive(Debug, PartialEq, Eq)]
pub(crate) enum KeyRef {
    /// Seen before, under this number.
    Known(u32),
    /// Seen for the first time: the loop names it under this number.
    New(u32, String),
    /// Beyond the cap of numbered keys: spelt out every time.
    Unnumbered(String),
}

/// Input keys with their topics and numbers.
type Numbers = HashMap<String, (Topic, u32), foldhash::fast::RandomState>;

/// The input keys seen so far, with their topics and numbers, up to a cap (the
/// callback's half). A known key's topic is looked up, not parsed again.
pub(crate) struct KeySightings {
    numbers: Mutex<Numbers>,
    /// Each receive thread's copy of the keys it has looked up, so that a known key costs
    /// no lock (every sample of the site passes here). Entries are never removed from
    /// `numbers`, so a copy never goes stale; each copy holds at most `cap` entries.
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
                info!(cap = self.cap, key, "input keys beyond the cap are taken with their keys spelt out");
            }
            return KeyRef::Unnumbered(key.to_owned());
        }
        let n = numbers.len() as u32;
        numbers.insert(key.to_owned(), (topic, n));
        KeyRef::New(n, key.to_owned())
    }
}

/// One numbered key, as the loop knows it.
struct Entry {
    name: String,
    /// When the loop last took a sample on it.
    used: Instant,
    /// Its declaration in the node's session, while it has one.
    declared: Option<KeyExpr<'static>>,
}

/// What [`InputKeys`] counted.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct KeyCounts {
    /// Keys numbered (at most `max_numbered`).
    pub numbered: usize,
    /// Keys declared now (at most `max_declared`).
    pub declared: usize,
    /// Declarations given up for a newer steady key.
    pub undeclared: u64,
    /// Samples on keys beyond `max_numbered` (taken, their keys spelt out).
    pub unnumbered_samples: u64,
}

/// The input keys by number, with the declarations of the steady ones (the loop's half).
pub(crate) struct InputKeys {
    /// Entries by number (`None`: a number not handed over yet).
    entries: Vec<Option<Entry>>,
    /// Numbers of the declared keys.
    declared: Vec<u32>,
    max_declared: usize,
    /// No declared key can have been idle for [`IDLE_BEFORE_UNDECLARE`] before this: the
    /// least recently used one was last used `IDLE_BEFORE_UNDECLARE` earlier (uses only
    /// move forward), so the declarations are not searched for one to give up before.
    no_idle_before: Option<Instant>,
    counts: KeyCounts,
}

impl InputKeys {
    pub fn new(max_declared: usize) -> InputKeys {
        InputKeys {
            entries: Vec::new(),
            declared: Vec::new(),
            max_declared,
            no_idle_before: None,
            counts: KeyCounts::default(),
        }
    }

    /// Takes in the key of a sample taken at `now`: a new key is named, a known one that
    /// is not declared yet is declared (it is steady: this is at least its second sample)
    /// if a declaration is free or one has been idle long enough to be given up. (Two
    /// receive threads may hand new keys over out of order, so numbers may arrive with
    /// gaps.)
    pub fn take(&mut self, session: &zenoh::Session, key: &KeyRef, now: Instant) {
        let n = match key {
            KeyRef::Unnumbered(_) => {
                self.counts.unnumbered_samples += 1;
                return;
            }
            KeyRef::New(n, name) => {
                let i = *n as usize;
                if self.entries.len() <= i {
                    self.entries.resize_with(i + 1, || None);
                }
                self.entries[i] = Some(Entry { name: name.clone(), used: now, declared: None });
                self.counts.numbered += 1;
                return;
            }
            KeyRef::Known(n) => *n,
        };
        let Some(Some(entry)) = self.entries.get_mut(n as usize) else { return };
        entry.used = now;
        if entry.declared.is_some() || self.max_declared == 0 {
            return;
        }
        if self.declared.len() >= self.max_declared && !self.undeclare_idle(session, now) {
            return;
        }
        let Some(Some(entry)) = self.entries.get_mut(n as usize) else { return };
        match session.declare_keyexpr(entry.name.clone()).wait() {
            Ok(k) => {
                entry.declared = Some(k);
                self.declared.push(n);
            }
            Err(e) => warn!(key = entry.name, "could not declare an input key (its samples are still taken): {e}"),
        }
    }

    /// Undeclares the least recently used declared key if it has been idle for
    /// [`IDLE_BEFORE_UNDECLARE`] at `now`; whether one was.
    fn undeclare_idle(&mut self, session: &zenoh::Session, now: Instant) -> bool {
        if self.no_idle_before.is_some_and(|t| now < t) {
            return false;
        }
        let entries = &self.entries;
        let lru = self.declared.iter().enumerate().filter_map(|(slot, &n)| {
            let used = entries.get(n as usize)?.as_ref()?.used;
            Some((slot, used))
        });
        let Some((slot, last_used)) = lru.min_by_key(|&(_, used)| used) else { return true };
        if now.saturating_duration_since(last_used) < IDLE_BEFORE_UNDECLARE {
            self.no_idle_before = Some(last_used + IDLE_BEFORE_UNDECLARE);
            return false;
        }
        let n = self.declared.swap_remove(slot);
        if let Some(entry) = self.entries.get_mut(n as usize).and_then(Option::as_mut) {
            if let Some(Err(e)) = entry.declared.take().map(|k| session.undeclare(k).wait()) {
                warn!(key = entry.name, "could not undeclare an input key: {e}");
            }
        }
        self.counts.undeclared += 1;
        true
    }

    /// The key's name, for the log.
    pub fn name<'a>(&'a self, key: &'a KeyRef) -> &'a str {
        match key {
            KeyRef::New(_, name) | KeyRef::Unnumbered(name) => name,
            KeyRef::Known(n) => self.entries.get(*n as usize).and_then(Option::as_ref).map_or("?", |e| e.name.as_str()),
        }
    }

    /// What was counted so far.
    pub fn counts(&self) -> KeyCounts {
        KeyCounts { declared: self.declared.len(), ..self.counts }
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
    fn new_keys_are_named_even_out_of_order_and_declared_from_their_second_sample() {
        let s = session();
        let mut keys = InputKeys::new(8);
        let t = Instant::now();
        keys.take(&s, &KeyRef::New(1, "foresight/hq/ranges/lidar".into()), t);
        keys.take(&s, &KeyRef::New(0, "foresight/hq/detections/cam1".into()), t);
        assert_eq!(keys.counts(), KeyCounts { numbered: 2, ..KeyCounts::default() }, "one sample each: not declared");
        keys.take(&s, &KeyRef::Known(1), t);
        keys.take(&s, &KeyRef::Known(1), t);
        assert_eq!(keys.counts().declared, 1, "the second sample declares, the third finds it declared");
        keys.take(&s, &KeyRef::Unnumbered("foresight/hq/detections/x".into()), t);
        assert_eq!(keys.counts(), KeyCounts { numbered: 2, declared: 1, undeclared: 0, unnumbered_samples: 1 });
        assert_eq!(keys.name(&KeyRef::Known(0)), "foresight/hq/detections/cam1");
        assert_eq!(keys.name(&KeyRef::Known(1)), "foresight/hq/ranges/lidar");
        assert_eq!(keys.name(&KeyRef::Unnumbered("x/y".into())), "x/y");
        assert_eq!(keys.name(&KeyRef::Known(7)), "?");
        s.close().wait().unwrap();
    }

    #[test]
    fn only_a_key_idle_long_enough_gives_up_its_declaration_the_least_recently_used_first() {
        let s = session();
        let mut keys = InputKeys::new(2);
        let t0 = Instant::now();
        let at = |secs: u64| t0 + Duration::from_secs(secs);
        for n in 0..4u32 {
            keys.take(&s, &KeyRef::New(n, format!("foresight/hq/detections/cam{n}")), t0);
        }
        // cam0 and cam1 take both declarations; cam2 finds none idle and stays undeclared.
        keys.take(&s, &KeyRef::Known(0), at(0));
        keys.take(&s, &KeyRef::Known(1), at(1));
        keys.take(&s, &KeyRef::Known(2), at(2));
        assert_eq!((keys.counts().declared, keys.counts().undeclared), (2, 0));
        assert!(keys.entries[2].as_ref().unwrap().declared.is_none());
        // cam0 used again at 5 s: cam1 is now the least recently used.
        keys.take(&s, &KeyRef::Known(0), at(5));
        let idle = IDLE_BEFORE_UNDECLARE.as_secs();
        // Just before cam1 has been idle long enough: still nothing given up.
        keys.take(&s, &KeyRef::Known(2), at(1 + idle) - Duration::from_millis(1));
        assert_eq!(keys.counts().undeclared, 0);
        // Then cam1 (idle), not cam0, gives its declaration to cam2.
        keys.take(&s, &KeyRef::Known(2), at(1 + idle));
        assert_eq!((keys.counts().declared, keys.counts().undeclared), (2, 1));
        let declared: Vec<bool> = keys.entries.iter().map(|e| e.as_ref().unwrap().declared.is_some()).collect();
        assert_eq!(declared, [true, false, true, false]);
        // cam3 finds cam0 idle only 10 s after its last use at 5 s.
        keys.take(&s, &KeyRef::Known(3), at(4 + idle));
        assert_eq!(keys.counts().undeclared, 1);
        keys.take(&s, &KeyRef::Known(3), at(5 + idle));
        assert_eq!((keys.counts().declared, keys.counts().undeclared), (2, 2));
        assert!(keys.entries[0].as_ref().unwrap().declared.is_none());
        s.close().wait().unwrap();
    }

    #[test]
    fn no_key_is_declared_when_the_cap_is_zero() {
        let s = session();
        let mut keys = InputKeys::new(0);
        let t = Instant::now();
        keys.take(&s, &KeyRef::New(0, "foresight/hq/detections/cam1".into()), t);
        keys.take(&s, &KeyRef::Known(0), t);
        assert_eq!(keys.counts(), KeyCounts { numbered: 1, ..KeyCounts::default() });
        s.close().wait().unwrap();
    }
}
