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

use std::collections::HashMap;
use tracing::{info, warn};
use zenoh::key_expr::KeyExpr;
use zenoh::Wait;

/// At most this many input keys are declared (one per sensor and robot); samples on
/// further keys are still taken, only routed without the cache.
pub const MAX_CACHED_INPUT_KEYS: usize = 4096;

/// The input keys seen so far: declared, or `None` when Zenoh refused the declaration
/// (not asked again).
pub struct InputKeys {
    seen: HashMap<String, Option<KeyExpr<'static>>>,
    declared: usize,
    cap: usize,
    /// Whether the cap was reported.
    full_reported: bool,
}

impl InputKeys {
    pub fn new(cap: usize) -> InputKeys {
        InputKeys { seen: HashMap::new(), declared: 0, cap, full_reported: false }
    }

    /// Called for every input sample: declares `key` the first time it is seen, while
    /// there is room. A lookup otherwise.
    pub fn note(&mut self, session: &zenoh::Session, key: &str) {
        if self.seen.contains_key(key) {
            return;
        }
        if self.seen.len() >= self.cap {
            if !self.full_reported {
                self.full_reported = true;
                info!(cap = self.cap, key, "input keys beyond the cap are routed without Zenoh's route cache");
            }
            return;
        }
        let declared = match session.declare_keyexpr(key.to_owned()).wait() {
            Ok(k) => {
                self.declared += 1;
                Some(k)
            }
            Err(e) => {
                warn!(key, "could not declare the input key (its samples are still taken): {e}");
                None
            }
        };
        self.seen.insert(key.to_owned(), declared);
    }

    /// Keys declared (their routes are cached).
    pub fn declared(&self) -> usize {
        self.declared
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn session() -> zenoh::Session {
        // Listens and connects nowhere, no scouting: the declarations are local anyway.
        let settings = crate::node::ZenohSettings::loopback(crate::node::Mode::Peer, vec![], vec![]);
        zenoh::open(settings.to_zenoh().unwrap()).wait().unwrap()
    }

    #[test]
    fn each_key_is_declared_once_and_the_cap_holds() {
        let s = session();
        let mut keys = InputKeys::new(2);
        keys.note(&s, "foresight/hq/detections/cam1");
        keys.note(&s, "foresight/hq/detections/cam1");
        assert_eq!(keys.declared(), 1);
        keys.note(&s, "foresight/hq/ranges/lidar");
        keys.note(&s, "foresight/hq/detections/cam2"); // beyond the cap: not declared
        assert_eq!(keys.declared(), 2);
        assert!(!keys.seen.contains_key("foresight/hq/detections/cam2"));
        assert!(keys.full_reported);
        s.close().wait().unwrap();
    }
}
