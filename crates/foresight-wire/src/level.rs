//! The building level of a site, and the rule by which an input's `level` is admitted.
//!
//! The level is a field of the wire messages, not of the core's observations: a core
//! [`Scenario`](foresight_core::scenario::Scenario) is one level and names none. So the
//! rule is applied here, where a message becomes an observation
//! ([`InputMessage::admit`](crate::InputMessage::admit), which
//! [`InputKind::decode`](crate::InputKind::decode) ends in), and the outputs are named
//! here too ([`crate::round_messages`]).

use std::fmt;

/// The level the site's scenario is: a building level by name (`L1`, as in the building
/// file), or unnamed (a plain map that names no level).
///
/// What a message's `level` field means against it: empty is the site's level (what every
/// sender that names no level means); the site's name is the site's level; any other name
/// is another level, whose poses are not the site's map's ([`Self::admits`]). Outputs
/// carry [`Self::wire_name`].
#[derive(Debug, Clone, Default, PartialEq, Eq, Hash)]
pub struct SiteLevel(Option<String>);

impl SiteLevel {
    /// A site that names no level (every non-empty `level` is another level).
    pub fn unnamed() -> SiteLevel {
        SiteLevel(None)
    }

    /// The level named `name`; an empty name names no level ([`Self::unnamed`]), since an
    /// empty `level` on the wire means the site's level whatever it is.
    pub fn named(name: impl Into<String>) -> SiteLevel {
        SiteLevel(Some(name.into()).filter(|n| !n.is_empty()))
    }

    /// [`Self::named`] when `name` is some, else [`Self::unnamed`].
    pub fn of(name: Option<&str>) -> SiteLevel {
        name.map_or_else(SiteLevel::unnamed, SiteLevel::named)
    }

    /// The level's name, `None` when unnamed.
    pub fn name(&self) -> Option<&str> {
        self.0.as_deref()
    }

    /// What the outputs' `level` field carries: the name, or empty when unnamed.
    pub fn wire_name(&self) -> &str {
        self.0.as_deref().unwrap_or("")
    }

    /// Whether a message whose `level` field is `level` is on the site's level: an empty
    /// `level`, or the site's own name. With an unnamed site every non-empty `level` is
    /// another level.
    pub fn admits(&self, level: &str) -> bool {
        level.is_empty() || self.0.as_deref() == Some(level)
    }
}

impl fmt::Display for SiteLevel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.0 {
            Some(name) => write!(f, "`{name}`"),
            None => f.write_str("unnamed"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_empty_level_or_the_sites_name_is_the_sites_level_and_nothing_else_is() {
        let l1 = SiteLevel::named("L1");
        assert!(l1.admits(""));
        assert!(l1.admits("L1"));
        assert!(!l1.admits("L2"));
        assert!(!l1.admits("l1"), "names are compared exactly, as the building file spells them");
        assert!(!l1.admits("L1 "));
        let unnamed = SiteLevel::unnamed();
        assert!(unnamed.admits(""));
        assert!(!unnamed.admits("L1"), "an unnamed site has no level of that name");
        assert_eq!((l1.wire_name(), unnamed.wire_name()), ("L1", ""));
        assert_eq!((l1.name(), unnamed.name()), (Some("L1"), None));
        assert_eq!(SiteLevel::named(""), unnamed, "an empty name names no level");
        assert_eq!(SiteLevel::of(Some("L1")), l1);
        assert_eq!(SiteLevel::of(None), SiteLevel::default());
        assert_eq!((l1.to_string(), unnamed.to_string()), ("`L1`".to_owned(), "unnamed".to_owned()));
    }
}
