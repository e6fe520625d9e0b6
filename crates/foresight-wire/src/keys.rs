//! The key expressions of one site (docs/interfaces.md, "Zenoh key expressions"): the one
//! home of the `foresight/SITE/...` layout, for the node, its recordings and any client.

use foresight_core::tracking::is_key_chunk;

/// The site name is not a single key-expression chunk.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("site `{0}` is not usable in a key expression (empty, or holds `/`, `*`, `$`, `?` or `#`)")]
pub struct BadSite(pub String);

/// Every key expression of a site: `foresight/SITE/...`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Keys {
    prefix: String,
    /// Where the predictors' election runs: the site (`foresight/SITE`), or one
    /// partition's predictors (`foresight/SITE/partition/NAME`, [`Keys::in_partition`]).
    election: String,
}

impl Keys {
    pub fn new(site: &str) -> Result<Self, BadSite> {
        if !is_key_chunk(site) {
            return Err(BadSite(site.to_owned()));
        }
        let prefix = format!("foresight/{site}");
        Ok(Self { election: prefix.clone(), prefix })
    }

    /// The keys of the predictor of the partition `name` of a building split over several
    /// (a key chunk: the first of its levels): the same site keys, and its failover
    /// election among that partition's predictors only (`predictor_alive`, `leader`
    /// under `foresight/SITE/partition/NAME`).
    pub fn in_partition(&self, name: &str) -> Keys {
        Keys { prefix: self.prefix.clone(), election: format!("{}/partition/{name}", self.prefix) }
    }

    /// `foresight/SITE/partition/tables/LEVEL`: the queryable of a level's tables, by the
    /// predictor that owns the level.
    pub fn partition_tables(&self, level: &str) -> String {
        format!("{}/partition/tables/{level}", self.prefix)
    }
    /// `foresight/SITE/partition/rounds/NAME` (`*`: every partition's): what a partition's
    /// predictor tells the others after a round.
    pub fn partition_rounds(&self, name: &str) -> String {
        format!("{}/partition/rounds/{name}", self.prefix)
    }

    /// `foresight/SITE/detections/SENSOR_ID` (`*` for all sensors).
    pub fn detections(&self, sensor_id: &str) -> String {
        format!("{}/detections/{sensor_id}", self.prefix)
    }
    /// `foresight/SITE/ranges/SENSOR_ID`.
    pub fn ranges(&self, sensor_id: &str) -> String {
        format!("{}/ranges/{sensor_id}", self.prefix)
    }
    /// `foresight/SITE/interactions/SENSOR_ID`.
    pub fn interactions(&self, sensor_id: &str) -> String {
        format!("{}/interactions/{sensor_id}", self.prefix)
    }
    /// `foresight/SITE/robots/ROBOT_ID/state`.
    pub fn robot_state(&self, robot_id: &str) -> String {
        format!("{}/robots/{robot_id}/state", self.prefix)
    }
    /// `foresight/SITE/robots/ROBOT_ID/placement`.
    pub fn placement(&self, robot_id: &str) -> String {
        format!("{}/robots/{robot_id}/placement", self.prefix)
    }
    /// `foresight/SITE/beliefs/PERSON_ID`.
    pub fn belief(&self, person_id: &str) -> String {
        format!("{}/beliefs/{person_id}", self.prefix)
    }
    /// `foresight/SITE/rounds`: a recording's channel of the node's rounds.
    pub fn rounds(&self) -> String {
        format!("{}/rounds", self.prefix)
    }
    /// `foresight/SITE/regions`: the queryable answering RegionMap.
    pub fn regions(&self) -> String {
        format!("{}/regions", self.prefix)
    }
    /// `foresight/SITE/stats/predictor/ZID`: a predictor's counters as JSON (queryable).
    pub fn stats(&self, zid: &str) -> String {
        format!("{}/stats/predictor/{zid}", self.prefix)
    }
    /// `foresight/SITE/alive/predictor/ZID` (in a partition, under its election prefix).
    pub fn predictor_alive(&self, zid: &str) -> String {
        format!("{}/alive/predictor/{zid}", self.election)
    }
    /// `foresight/SITE/alive/robot/ROBOT_ID`.
    pub fn robot_alive(&self, robot_id: &str) -> String {
        format!("{}/alive/robot/{robot_id}", self.prefix)
    }
    /// `foresight/SITE/leader/ZID/EPOCH`: the liveliness token of the active predictor
    /// (with `[failover]`), which publishes with that epoch.
    pub fn leader(&self, zid: &str, epoch: &str) -> String {
        format!("{}/leader/{zid}/{epoch}", self.election)
    }
    /// `foresight/SITE/beliefs/**`: every person's belief (the late joiners' queryable).
    pub fn all_beliefs(&self) -> String {
        self.belief("**")
    }
    /// `foresight/SITE/robots/*/placement`: every robot's placement (the late joiners' queryable).
    pub fn all_placements(&self) -> String {
        self.placement("*")
    }

    /// The site.
    pub fn site(&self) -> &str {
        self.prefix.strip_prefix("foresight/").unwrap_or(&self.prefix)
    }

    /// `foresight/SITE/**`: every key of the site.
    pub fn site_wide(&self) -> String {
        format!("{}/**", self.prefix)
    }

    /// The part of `key` after `foresight/SITE/`; `None` for another site's key.
    pub fn relative<'k>(&self, key: &'k str) -> Option<&'k str> {
        key.strip_prefix(&self.prefix)?.strip_prefix('/')
    }

    /// The robot id of a key `foresight/SITE/alive/robot/ROBOT_ID`.
    pub fn robot_of_alive_key<'k>(&self, key: &'k str) -> Option<&'k str> {
        chunk_after(key, &self.robot_alive(""))
    }
    /// The predictor id of a key `foresight/SITE/alive/predictor/ZID`.
    pub fn predictor_of_alive_key<'k>(&self, key: &'k str) -> Option<&'k str> {
        chunk_after(key, &self.predictor_alive(""))
    }
    /// The predictor id and epoch of a leader token `foresight/SITE/leader/ZID/EPOCH`.
    pub fn leader_of_key<'k>(&self, key: &'k str) -> Option<(&'k str, u64)> {
        let rest = key.strip_prefix(&self.election)?.strip_prefix("/leader/")?;
        let (zid, epoch) = rest.split_once('/')?;
        Some((zid, epoch.parse().ok()?)).filter(|(zid, _)| is_key_chunk(zid))
    }
}

fn chunk_after<'k>(key: &'k str, prefix: &str) -> Option<&'k str> {
    key.strip_prefix(prefix).filter(|id| is_key_chunk(id))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_follow_the_contract() {
        let k = Keys::new("demo").unwrap();
        assert_eq!(k.detections("*"), "foresight/demo/detections/*");
        assert_eq!(k.ranges("laser"), "foresight/demo/ranges/laser");
        assert_eq!(k.interactions("cam"), "foresight/demo/interactions/cam");
        assert_eq!(k.robot_state("*"), "foresight/demo/robots/*/state");
        assert_eq!(k.placement("r1"), "foresight/demo/robots/r1/placement");
        assert_eq!(k.belief("p1"), "foresight/demo/beliefs/p1");
        assert_eq!(k.regions(), "foresight/demo/regions");
        assert_eq!(k.rounds(), "foresight/demo/rounds");
        assert_eq!(k.predictor_alive("abc"), "foresight/demo/alive/predictor/abc");
        assert_eq!(k.robot_alive("*"), "foresight/demo/alive/robot/*");
        assert_eq!(k.stats("*"), "foresight/demo/stats/predictor/*");
        assert_eq!(k.leader("*", "*"), "foresight/demo/leader/*/*");
        assert_eq!(k.all_beliefs(), "foresight/demo/beliefs/**");
        assert_eq!(k.all_placements(), "foresight/demo/robots/*/placement");
    }

    #[test]
    fn ids_come_back_out_of_keys() {
        let k = Keys::new("lab").unwrap();
        assert_eq!(k.robot_of_alive_key("foresight/lab/alive/robot/r7"), Some("r7"));
        assert_eq!(k.robot_of_alive_key("foresight/lab/alive/robot/a/b"), None);
        assert_eq!(k.robot_of_alive_key("foresight/demo/alive/robot/r7"), None);
        assert_eq!(k.predictor_of_alive_key("foresight/lab/alive/predictor/ab12"), Some("ab12"));
        assert_eq!(k.leader_of_key(&k.leader("ab12", "1700000000123")), Some(("ab12", 1_700_000_000_123)));
        assert_eq!(k.leader_of_key("foresight/lab/leader/ab12/x"), None);
        assert_eq!(k.leader_of_key("foresight/lab/leader/ab12"), None);
    }

    #[test]
    fn a_partitions_election_is_its_own_and_its_other_keys_the_sites() {
        let site = Keys::new("lab").unwrap();
        let k = site.in_partition("L2");
        assert_eq!(k.predictor_alive("ab"), "foresight/lab/partition/L2/alive/predictor/ab");
        assert_eq!(k.leader("ab", "7"), "foresight/lab/partition/L2/leader/ab/7");
        assert_eq!(k.leader_of_key(&k.leader("ab", "7")), Some(("ab", 7)));
        assert_eq!(k.leader_of_key(&site.leader("ab", "7")), None, "another election's leader");
        assert_eq!(site.leader_of_key(&k.leader("ab", "7")), None);
        assert_eq!(k.predictor_of_alive_key(&site.predictor_alive("ab")), None);
        assert_eq!(k.belief("p"), site.belief("p"));
        assert_eq!(k.partition_tables("L1"), "foresight/lab/partition/tables/L1");
        assert_eq!(k.partition_rounds("*"), "foresight/lab/partition/rounds/*");
    }

    #[test]
    fn sites_must_be_one_chunk() {
        for bad in ["", "a/b", "*", "$x", "a?", "#"] {
            assert!(Keys::new(bad).is_err(), "{bad:?}");
        }
    }
}
