//! The latency objective's inputs: each person's next arrival forecast from the tracker
//! and the beliefs (docs/method.md §5b), and the objective's settings.
//!
//! For a walking person, the time to each goal is the remaining path length (the belief's
//! own L) over their walking speed (measured over the tracker's motion window). For a
//! person standing still, the remaining dwell comes first: the mean dwell less the dwell
//! so far (since their last interaction), never less than a quarter of the mean (a person
//! who has stayed long may still stay a while). A person who has arrived and waits for a
//! robot (serving arrivals) is one certain goal with T = 0.

use crate::engine::PersonState;
use foresight_core::belief::Belief;
use foresight_core::building::{Building, BuildingDrives};
use foresight_core::placement::{ArrivalForecast, InvalidLatencySetting, LatencySettings, SiteTravel, TravelDistances};
use foresight_core::regions::RegionId;
use foresight_core::tracking::{Stamp, Track, Tracker};
use nalgebra::Point2;

/// Which objective places the robots.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlacementObjective {
    /// The paper's Eq. (9): belief-weighted distance, E[min over robots] summed over people.
    Eq9,
    /// The expected assistance latency of the people's next arrivals.
    Latency(LatencyObjective),
}

impl PlacementObjective {
    /// The objective a site places with when `[placement] objective` is not given: the
    /// latency objective, which serves people faster than Eq. 9 and than following them in
    /// every cell of EVALUATION.md's day grid but one (one person, ten robots).
    pub const DEFAULT_NAME: &'static str = "latency";

    /// The objective [`PlacementObjective::DEFAULT_NAME`] names, with its default settings.
    pub fn site_default() -> Self {
        PlacementObjective::Latency(LatencyObjective::default())
    }
}

/// The latency objective's settings: the placement's own and the forecast's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatencyObjective {
    pub placement: LatencySettings,
    /// A person's walking speed when it cannot be measured (standing, one fix), m/s.
    pub walking_speed_mps: f64,
    /// How long people stay at an object on average, seconds.
    pub mean_dwell_s: f64,
}

impl Default for LatencyObjective {
    fn default() -> Self {
        Self { placement: LatencySettings::default(), walking_speed_mps: 1.0, mean_dwell_s: 120.0 }
    }
}

/// The slowest walking speed a measurement is taken for, m/s: below it the person is
/// standing, and the default speed is used for the walk ahead.
const MIN_WALKING_MPS: f64 = 0.3;

impl LatencyObjective {
    /// Every parameter in range, the first one that is not named.
    pub fn validate(&self) -> Result<(), InvalidLatencySetting> {
        self.placement.validate()?;
        for (name, value) in [("walking_speed_mps", self.walking_speed_mps), ("mean_dwell_s", self.mean_dwell_s)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(InvalidLatencySetting { name, what: "positive and finite", value });
            }
        }
        Ok(())
    }

    /// Each person with a belief (as [`crate::placement_goals`] has them): id and next
    /// arrival over every level's regions (building-wide ids), on the level and at the
    /// position the belief was computed at. The times to goals on other levels are along
    /// the paths through the portals (the belief's L).
    pub(crate) fn forecasts<'a>(
        &self,
        building: &Building,
        tracker: &'a Tracker<PersonState>,
        now: Stamp,
    ) -> Vec<(&'a str, ArrivalForecast)> {
        let of = |track: &'a Track<PersonState>| {
            let (belief, (level, position)) = (track.state.belief()?, track.state.computed_at()?);
            let walks = LevelWalks { building, level };
            let forecast = self.forecast(&walks, track, belief, track.state.awaiting(), position, now);
            Some((track.person_id.as_str(), ArrivalForecast { level, ..forecast }))
        };
        tracker.tracks().filter_map(of).collect()
    }

    fn forecast(
        &self,
        walks: &LevelWalks<'_>,
        track: &Track<PersonState>,
        belief: &Belief,
        awaiting: Option<RegionId>,
        position: Point2<f64>,
        now: Stamp,
    ) -> ArrivalForecast {
        if let Some(region) = awaiting {
            return ArrivalForecast::arrived(position, region.index());
        }
        let moving = track.fix.is_some_and(|f| f.moving);
        let speed = track.speed_mps().filter(|&v| moving && v >= MIN_WALKING_MPS).unwrap_or(self.walking_speed_mps);
        let dwell_left = if moving {
            0.0
        } else {
            let so_far = track.last_interaction().map_or(0.0, |t| (now - t).max(0.0));
            (self.mean_dwell_s - so_far).max(self.mean_dwell_s / 4.0)
        };
        ArrivalForecast::toward(position, belief, dwell_left, speed, moving, walks)
    }
}

/// A person's walks on `level` of a building, for the goals their belief has no path length
/// to (building-wide ids): the level's own fields for its regions; no walk to another
/// level's region is known without the belief's path.
struct LevelWalks<'b> {
    building: &'b Building,
    level: usize,
}

impl TravelDistances for LevelWalks<'_> {
    fn to_goal(&self, from: Point2<f64>, g: usize) -> f64 {
        match self.building.region_level(RegionId(g as u32)) {
            (l, local) if l == self.level => self.building.levels()[l].scenario.to_goal(from, local.index()),
            _ => f64::INFINITY,
        }
    }
    fn goal_to_goal(&self, h: usize, g: usize) -> f64 {
        BuildingDrives::new(self.building, 1.0).goal_drive_m(h, g)
    }
    fn goal_point(&self, g: usize) -> Option<Point2<f64>> {
        BuildingDrives::new(self.building, 1.0).wait_point(g)
    }
}
