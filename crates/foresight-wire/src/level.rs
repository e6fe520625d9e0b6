//! The building levels of a site, and the rule by which an input's `level` is admitted.
//!
//! The level is a field of the wire messages, not of the core's observations: the engine
//! takes an observation with the index of its level in the site's building. So the rule is
//! applied here, where a message becomes an observation
//! ([`InputMessage::admit`](crate::InputMessage::admit), which
//! [`InputKind::decode`](crate::InputKind::decode) ends in), and the outputs are named
//! here too ([`crate::round_messages`]).

use foresight_core::building::Building;
use std::collections::BTreeMap;
use std::fmt;

/// The levels a site serves, by name as in the building file, in the building's order: one
/// level (a building level, `L1`, or a plain map's, which may be unnamed), or every level
/// of a building.
///
/// What a message's `level` field means against it: empty is the level its sender is on
/// by configuration ([`Self::with_senders`]: older camera hosts and robots that name no
/// level), else the site's first level (a one-level site's only one); a level's name is
/// that level; any other name is another level, whose poses are on no map of the site
/// ([`Self::index_of`], [`Self::index_for`]); so is a level of the building that another
/// predictor serves (a partition's, [`Self::of_building`]). Outputs carry
/// [`Self::wire_name`] of their level.
#[derive(Debug, Clone, Default, PartialEq, Eq, Hash)]
pub struct SiteLevels(Vec<String>, BTreeMap<String, (String, Option<usize>)>, Served);

/// Which of the levels this predictor serves: every one (empty), or per level.
type Served = Vec<bool>;

impl SiteLevels {
    /// A site of one level that names none (every non-empty `level` is another level).
    pub fn unnamed() -> SiteLevels {
        SiteLevels(Vec::new(), BTreeMap::new(), Served::new())
    }

    /// A site of the one level named `name`; an empty name names no level
    /// ([`Self::unnamed`]), since an empty `level` on the wire means the site's level
    /// whatever it is.
    pub fn named(name: impl Into<String>) -> SiteLevels {
        SiteLevels::building([name.into()])
    }

    /// [`Self::named`] when `name` is some, else [`Self::unnamed`].
    pub fn of(name: Option<&str>) -> SiteLevels {
        name.map_or_else(SiteLevels::unnamed, SiteLevels::named)
    }

    /// A site of the levels `names`, in the building's order (one empty name: unnamed).
    pub fn building(names: impl IntoIterator<Item = String>) -> SiteLevels {
        let names: Vec<String> = names.into_iter().collect();
        match names.as_slice() {
            [one] if one.is_empty() => SiteLevels::unnamed(),
            _ => SiteLevels(names, BTreeMap::new(), Served::new()),
        }
    }

    /// The site with each sender of `senders` (a sensor's or robot's id → a level's name)
    /// on that level when its messages name none: one of the site's, or another level
    /// (a floor another predictor serves), whose messages are not admitted.
    pub fn with_senders(mut self, senders: &BTreeMap<String, String>) -> SiteLevels {
        for (sender, level) in senders {
            let index = self.served(self.0.iter().position(|n| n == level));
            self.1.insert(sender.clone(), (level.clone(), index));
        }
        self
    }

    /// The level `sender` is configured on, by name, if it is ([`Self::with_senders`]).
    pub fn sender_level(&self, sender: &str) -> Option<&str> {
        self.1.get(sender).map(|(name, _)| name.as_str())
    }

    /// The levels of `building`, as its levels are named; of a partition
    /// ([`Building::partition`]), the levels other predictors serve are not admitted.
    pub fn of_building(building: &Building) -> SiteLevels {
        let site = SiteLevels::building(building.levels().iter().map(|l| l.name.clone()));
        match building.is_partition() {
            true => site.serving((0..building.levels().len()).map(|l| building.owns(l)).collect()),
            false => site,
        }
    }

    /// The site serving only the levels `served` marks (set before [`Self::with_senders`]).
    fn serving(mut self, served: Served) -> SiteLevels {
        self.2 = served;
        self
    }

    /// `index` if this predictor serves that level.
    fn served(&self, index: Option<usize>) -> Option<usize> {
        index.filter(|&i| self.2.get(i).copied().unwrap_or(true))
    }

    /// How many levels the site has (at least one).
    pub fn count(&self) -> usize {
        self.0.len().max(1)
    }

    /// The name of a one-level site's level, `None` when it is unnamed or the site has
    /// several levels.
    pub fn name(&self) -> Option<&str> {
        match self.0.as_slice() {
            [one] => Some(one),
            _ => None,
        }
    }

    /// The levels' names, in the building's order (none for an unnamed level).
    pub fn names(&self) -> &[String] {
        &self.0
    }

    /// The index of the level a message's `level` field names: empty is the first level;
    /// `None`: another level than the site's, or one another predictor serves. Names are
    /// compared exactly, as the building file spells them.
    pub fn index_of(&self, level: &str) -> Option<usize> {
        if level.is_empty() {
            return self.served(Some(0));
        }
        self.served(self.0.iter().position(|n| n == level))
    }

    /// [`Self::index_of`] for a message of `sender` (its sensor's or robot's id): an empty
    /// `level` is the sender's configured level, if it has one (`None` when that is
    /// another level than the site's).
    pub fn index_for(&self, level: &str, sender: &str) -> Option<usize> {
        match level {
            "" => self.1.get(sender).map_or(self.served(Some(0)), |(_, index)| *index),
            _ => self.index_of(level),
        }
    }

    /// Whether a message whose `level` field is `level` is on one of the site's levels.
    pub fn admits(&self, level: &str) -> bool {
        self.index_of(level).is_some()
    }

    /// What the outputs' `level` field carries for level `index`: its name, or empty when
    /// unnamed.
    pub fn wire_name(&self, index: usize) -> &str {
        self.0.get(index).map_or("", String::as_str)
    }
}

impl fmt::Display for SiteLevels {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0.as_slice() {
            [] => f.write_str("unnamed"),
            names => {
                let quoted: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
                f.write_str(&quoted.join(", "))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_empty_level_or_the_sites_name_is_the_sites_level_and_nothing_else_is() {
        let l1 = SiteLevels::named("L1");
        assert!(l1.admits(""));
        assert!(l1.admits("L1"));
        assert!(!l1.admits("L2"));
        assert!(!l1.admits("l1"), "names are compared exactly, as the building file spells them");
        assert!(!l1.admits("L1 "));
        let unnamed = SiteLevels::unnamed();
        assert!(unnamed.admits(""));
        assert!(!unnamed.admits("L1"), "an unnamed site has no level of that name");
        assert_eq!((l1.wire_name(0), unnamed.wire_name(0)), ("L1", ""));
        assert_eq!((l1.name(), unnamed.name()), (Some("L1"), None));
        assert_eq!(SiteLevels::named(""), unnamed, "an empty name names no level");
        assert_eq!(SiteLevels::of(Some("L1")), l1);
        assert_eq!(SiteLevels::of(None), SiteLevels::default());
        assert_eq!((l1.to_string(), unnamed.to_string()), ("`L1`".to_owned(), "unnamed".to_owned()));
        assert_eq!((l1.count(), unnamed.count()), (1, 1));
    }

    #[test]
    fn a_building_site_numbers_its_levels_in_order_and_an_empty_level_is_the_first() {
        let site = SiteLevels::building(["L1", "L2", "L3"].map(String::from));
        let cases = [("", Some(0)), ("L1", Some(0)), ("L2", Some(1)), ("L3", Some(2)), ("L4", None), ("l2", None)];
        for (level, index) in cases {
            assert_eq!(site.index_of(level), index, "{level:?}");
            assert_eq!(site.admits(level), index.is_some(), "{level:?}");
        }
        assert_eq!((site.wire_name(1), site.wire_name(7)), ("L2", ""));
        assert_eq!((site.count(), site.name()), (3, None));
        assert_eq!(site.to_string(), "`L1`, `L2`, `L3`");
        assert_eq!(SiteLevels::building([String::new()]), SiteLevels::unnamed());
    }

    #[test]
    fn a_sender_configured_on_a_level_is_there_when_its_messages_name_none() {
        let senders = BTreeMap::from([("cam-up".to_owned(), "L2".to_owned()), ("cam-3".to_owned(), "L3".to_owned())]);
        let site = SiteLevels::building(["L1", "L2"].map(String::from)).with_senders(&senders);
        assert_eq!(site.index_for("", "cam-up"), Some(1), "its configured level");
        assert_eq!(site.index_for("L1", "cam-up"), Some(0), "a level the message names wins");
        assert_eq!(site.index_for("", "cam-down"), Some(0), "others: the first level");
        assert_eq!(site.index_for("L3", "cam-up"), None);
        assert_eq!(site.index_for("", "cam-3"), None, "configured on a level the site does not serve");
        assert_eq!((site.sender_level("cam-3"), site.sender_level("cam-down")), (Some("L3"), None));
        // A partition of the building: the other predictor's level, named or by its
        // senders, is another level; its names stay the building's.
        let part =
            SiteLevels::building(["L1", "L2"].map(String::from)).serving(vec![false, true]).with_senders(&senders);
        assert_eq!((part.index_of("L2"), part.index_of("L1"), part.index_of("")), (Some(1), None, None));
        assert_eq!((part.index_for("", "cam-up"), part.index_for("", "cam-down")), (Some(1), None));
        assert_eq!((part.names().len(), part.wire_name(0)), (2, "L1"));
        // One floor served alone: another floor's old cameras are another level.
        let floor = SiteLevels::named("L1").with_senders(&senders);
        assert_eq!((floor.index_for("", "cam-up"), floor.index_for("", "cam-down")), (None, Some(0)));
    }
}
