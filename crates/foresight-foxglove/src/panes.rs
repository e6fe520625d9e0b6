//! What each shown level draws: a pane is one level's scene (its map, objects, regions,
//! people and robots), with its own topics and frame when the view shows every level of a
//! building side by side. The routing of the node's messages to the panes is pure (no
//! channel, no clock), so it is tested without a server.

use crate::level::ViewedLevel;
use crate::scene;
use foresight_core::scenario::Scenario;
use foresight_wire::proto;
use foxglove::messages::{FrameTransform, FrameTransforms, Grid, Quaternion, SceneUpdate, Vector3};
use std::collections::BTreeMap;
use std::sync::Arc;

/// The gap between two levels drawn side by side, metres.
pub const SIDE_BY_SIDE_GAP_M: f64 = 5.0;

/// One shown level: which (`None`: the site's only one), its scenario, the prefix of its
/// topics (empty: the view's plain topics) and its frame.
pub(crate) struct PaneSpec {
    pub level: Option<ViewedLevel>,
    pub scenario: Arc<Scenario>,
    pub prefix: String,
    pub frame: String,
}

/// What a pane knows between frames.
#[derive(Default)]
pub(crate) struct PaneState {
    /// Latest belief per person on the level (its regions renumbered as the level's), and
    /// when it came (its round's time).
    pub people: BTreeMap<String, (proto::GoalBelief, f64)>,
    /// Per robot on the level: latest pose and placement.
    pub robots: BTreeMap<String, (Option<proto::Pose2D>, Option<proto::Placement>)>,
}

/// A round's scene updates for one pane (`None`: nothing to send).
#[derive(Debug, Default, PartialEq)]
pub(crate) struct PaneRound {
    pub people: Option<SceneUpdate>,
    pub regions: SceneUpdate,
    pub robots: Option<SceneUpdate>,
}

impl PaneSpec {
    /// The belief as this pane draws it; `None` for a person on another level.
    fn shown(&self, b: &proto::GoalBelief) -> Option<proto::GoalBelief> {
        match &self.level {
            None => Some(b.clone()),
            Some(level) => level.belief(b),
        }
    }

    /// Whether a robot state is one this pane draws.
    pub fn has_state(&self, s: &proto::RobotState) -> bool {
        self.level.as_ref().is_none_or(|l| l.has_state(s))
    }

    /// A topic of this pane (`/map` → `/L2/map`).
    pub fn topic(&self, topic: &str) -> String {
        format!("{}{topic}", self.prefix)
    }

    /// The map, in this pane's frame.
    pub fn map(&self, at: f64) -> Grid {
        Grid { frame_id: self.frame.clone(), ..scene::map_grid(&self.scenario, at) }
    }

    /// A scene update of this pane, its entities put in this pane's frame.
    pub fn framed(&self, mut update: SceneUpdate) -> SceneUpdate {
        for e in &mut update.entities {
            e.frame_id.clone_from(&self.frame);
        }
        update
    }

    /// The objects, in this pane's frame.
    pub fn objects(&self, at: f64) -> SceneUpdate {
        self.framed(scene::objects_scene(&self.scenario, at))
    }

    /// The regions coloured by the people's summed probability, in this pane's frame.
    pub fn regions(&self, state: &PaneState, at: f64) -> SceneUpdate {
        let mass = scene::region_mass(self.scenario.regions.len(), state.people.values().map(|(b, _)| b));
        self.framed(scene::regions_scene(&self.scenario, &mass, at))
    }

    /// One round: the people on this level, who left it or whose last belief is older than
    /// `person_lifetime_s`, the regions, the robots on it placed this round.
    pub fn round(
        &self,
        state: &mut PaneState,
        lifetimes: (f64, f64),
        now: f64,
        beliefs: &[proto::GoalBelief],
        placements: &[proto::Placement],
    ) -> PaneRound {
        let (person_lifetime_s, robot_lifetime_s) = lifetimes;
        let mut people = SceneUpdate::default();
        let mut left = Vec::new();
        for b in beliefs {
            let Some(b) = self.shown(b) else {
                if state.people.remove(&b.person_id).is_some() {
                    left.push(format!("person/{}", b.person_id));
                }
                continue;
            };
            if let Some(e) = scene::person_entity(&self.scenario, &b, person_lifetime_s) {
                people.entities.push(e);
            }
            state.people.insert(b.person_id.clone(), (b, now));
        }
        let gone: Vec<String> =
            state.people.iter().filter(|(_, (_, t))| now - t > person_lifetime_s).map(|(id, _)| id.clone()).collect();
        for id in &gone {
            state.people.remove(id);
        }
        let gone = gone.into_iter().map(|id| format!("person/{id}")).chain(left);
        people.deletions = scene::deletions(gone, now).deletions;
        let mut robots = SceneUpdate::default();
        for p in placements {
            if self.level.as_ref().is_some_and(|l| !l.has_placement(p)) {
                continue;
            }
            let r = state.robots.entry(p.robot_id.clone()).or_default();
            r.1 = Some(p.clone());
            robots.entities.push(scene::robot_entity(&p.robot_id, r.0.as_ref(), r.1.as_ref(), now, robot_lifetime_s));
        }
        let some = |u: SceneUpdate| (!u.entities.is_empty() || !u.deletions.is_empty()).then(|| self.framed(u));
        PaneRound { people: some(people), regions: self.regions(state, now), robots: some(robots) }
    }
}

/// Every level of a building side by side, left to right in the building's order: each
/// level's frame (its name) placed in `map` so that its map begins
/// [`SIDE_BY_SIDE_GAP_M`] to the right of the previous one's end.
pub(crate) fn side_by_side<'a>(panes: impl IntoIterator<Item = &'a PaneSpec>, at: f64) -> FrameTransforms {
    let mut x = 0.0;
    let mut previous_end: Option<f64> = None;
    let mut transforms = Vec::new();
    for pane in panes {
        let (lo, hi) = pane.scenario.grid.bounds();
        if let Some(end) = previous_end {
            x = end + SIDE_BY_SIDE_GAP_M - lo.x;
        }
        previous_end = Some(hi.x + x);
        transforms.push(FrameTransform {
            timestamp: Some(scene::timestamp(at)),
            parent_frame_id: scene::FRAME.into(),
            child_frame_id: pane.frame.clone(),
            translation: Some(Vector3 { x, y: 0.0, z: 0.0 }),
            rotation: Some(Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.0 }),
        });
    }
    FrameTransforms { transforms }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The built-in demo building.
    fn room() -> Arc<Scenario> {
        let files = foresight_files::scenario::ScenarioFiles::builtin_demo();
        let loaded = foresight_files::scenario::build_scenario(files, &foresight_files::LoadOptions::default());
        Arc::new(loaded.unwrap().scenario)
    }

    /// Two levels of the demo building, each of its regions (the second level's numbered on).
    fn two_levels() -> Vec<PaneSpec> {
        let s = room();
        let n = s.regions.len() as u32;
        ["L1", "L2"]
            .into_iter()
            .enumerate()
            .map(|(i, name)| PaneSpec {
                level: Some(ViewedLevel {
                    name: name.into(),
                    first: i == 0,
                    regions: i as u32 * n..(i as u32 + 1) * n,
                }),
                scenario: s.clone(),
                prefix: format!("/{name}"),
                frame: name.into(),
            })
            .collect()
    }

    fn belief(person: &str, level: &str, region: u32) -> proto::GoalBelief {
        proto::GoalBelief {
            person_id: person.into(),
            level: level.into(),
            person_pose: Some(proto::Pose2D { x: 2.0, y: 2.0, theta: 0.0 }),
            regions: vec![proto::RegionProbability { region_id: region, probability: 1.0 }],
            ..Default::default()
        }
    }

    #[test]
    fn a_person_is_drawn_on_their_levels_pane_in_its_frame_and_leaves_the_other() {
        let panes = two_levels();
        let n = panes[0].scenario.regions.len() as u32;
        let mut states = [PaneState::default(), PaneState::default()];
        let lifetimes = (3.0, 10.0);
        // `p` on L2, heading for L2's second region (building-wide n + 1).
        let rounds: Vec<PaneRound> = panes
            .iter()
            .zip(&mut states)
            .map(|(pane, state)| pane.round(state, lifetimes, 1.0, &[belief("p", "L2", n + 1)], &[]))
            .collect();
        assert_eq!(rounds[0].people, None, "nobody on L1");
        let people = rounds[1].people.as_ref().expect("p on L2");
        assert_eq!(people.entities.len(), 1);
        assert_eq!((people.entities[0].id.as_str(), people.entities[0].frame_id.as_str()), ("person/p", "L2"));
        assert!(rounds[1].regions.entities.iter().all(|e| e.frame_id == "L2"));
        assert_eq!(states[1].people["p"].0.regions[0].region_id, 1, "renumbered as L2's own");
        // `p` rides down: drawn on L1, deleted from L2.
        let rounds: Vec<PaneRound> = panes
            .iter()
            .zip(&mut states)
            .map(|(pane, state)| pane.round(state, lifetimes, 2.0, &[belief("p", "L1", 0)], &[]))
            .collect();
        assert_eq!(rounds[0].people.as_ref().unwrap().entities[0].frame_id, "L1");
        let deleted: Vec<&str> = rounds[1].people.as_ref().unwrap().deletions.iter().map(|d| d.id.as_str()).collect();
        assert_eq!(deleted, ["person/p"]);
        assert!(states[1].people.is_empty() && states[0].people.contains_key("p"));
    }

    #[test]
    fn levels_side_by_side_begin_a_gap_after_the_previous_one_ends() {
        let panes = two_levels();
        let (lo, hi) = panes[0].scenario.grid.bounds();
        let tf = side_by_side(&panes, 1.0);
        let t: Vec<(&str, &str, f64)> = tf
            .transforms
            .iter()
            .map(|t| (t.parent_frame_id.as_str(), t.child_frame_id.as_str(), t.translation.as_ref().unwrap().x))
            .collect();
        assert_eq!(t[0], ("map", "L1", 0.0));
        assert_eq!((t[1].0, t[1].1), ("map", "L2"));
        // L2's left edge (lo.x in its frame) lands the gap right of L1's right edge.
        assert!((lo.x + t[1].2 - (hi.x + SIDE_BY_SIDE_GAP_M)).abs() < 1e-9, "{t:?}");
    }

    #[test]
    fn one_level_keeps_the_plain_topics_and_the_map_frame() {
        let pane = PaneSpec { level: None, scenario: room(), prefix: String::new(), frame: scene::FRAME.into() };
        assert_eq!(pane.topic(crate::topics::MAP), "/map");
        assert_eq!(pane.map(1.0), scene::map_grid(&pane.scenario, 1.0));
        assert_eq!(pane.objects(1.0), scene::objects_scene(&pane.scenario, 1.0));
    }
}
