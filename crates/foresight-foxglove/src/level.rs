//! One level of a whole building in the view: the scene draws that level's map, and the
//! people, regions and robots on it; foresight's own channels still carry every message
//! as the node put it on Zenoh.

use foresight_wire::proto;
use std::ops::Range;

/// The level the view shows, of a site that serves several (`[foxglove] level`).
#[derive(Debug, Clone, PartialEq)]
pub struct ViewedLevel {
    /// Its name, as the messages' `level` carries it.
    pub name: String,
    /// Whether it is the building's first level (where a robot state that names no level is).
    pub first: bool,
    /// Its regions' building-wide ids (the scenario the view draws numbers them from 0).
    pub regions: Range<u32>,
}

impl ViewedLevel {
    /// The belief as the level's scene draws it: a person on this level, their regions on
    /// it renumbered as the level's (the rest of their probability is on other levels);
    /// `None` for a person on another level.
    pub(crate) fn belief(&self, b: &proto::GoalBelief) -> Option<proto::GoalBelief> {
        if b.level != self.name {
            return None;
        }
        let local = |id: u32| self.regions.contains(&id).then(|| id - self.regions.start);
        let regions = b
            .regions
            .iter()
            .filter_map(|r| {
                Some(proto::RegionProbability { region_id: local(r.region_id)?, probability: r.probability })
            })
            .collect();
        Some(proto::GoalBelief { regions, last_region_id: b.last_region_id.and_then(local), ..b.clone() })
    }

    /// Whether a placement is of a robot on this level.
    pub(crate) fn has_placement(&self, p: &proto::Placement) -> bool {
        p.level == self.name
    }

    /// Whether a robot state is on this level.
    pub(crate) fn has_state(&self, s: &proto::RobotState) -> bool {
        s.level == self.name || (s.level.is_empty() && self.first)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_belief_on_the_level_is_renumbered_and_others_are_not_drawn() {
        let up = ViewedLevel { name: "L2".into(), first: false, regions: 4..8 };
        let b = proto::GoalBelief {
            person_id: "p".into(),
            level: "L2".into(),
            last_region_id: Some(2),
            regions: [(5, 0.5), (1, 0.3), (7, 0.2)]
                .map(|(region_id, probability)| proto::RegionProbability { region_id, probability })
                .to_vec(),
            ..Default::default()
        };
        let shown = up.belief(&b).unwrap();
        let ids: Vec<(u32, f64)> = shown.regions.iter().map(|r| (r.region_id, r.probability)).collect();
        assert_eq!(ids, [(1, 0.5), (3, 0.2)], "L2's regions 5 and 7 are its 1 and 3; region 1 is on L1");
        assert_eq!(shown.last_region_id, None, "the last region is on L1");
        assert!(up.belief(&proto::GoalBelief { level: "L1".into(), ..b.clone() }).is_none());
        let state = |level: &str| proto::RobotState { level: level.into(), ..Default::default() };
        assert!(up.has_state(&state("L2")) && !up.has_state(&state("L1")) && !up.has_state(&state("")));
        let ground = ViewedLevel { name: "L1".into(), first: true, regions: 0..4 };
        assert!(ground.has_state(&state("")), "a state that names no level is on the first");
        assert!(up.has_placement(&proto::Placement { level: "L2".into(), ..Default::default() }));
    }
}
