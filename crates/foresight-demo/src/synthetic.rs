//! Synthetic people walking between the objects of a scenario, reported the way a camera
//! host (with a laser) would: PersonDetection, RangeReading and Interaction messages.
//!
//! The walking and the sensing are pure ([`SyntheticPeople::step`] takes the stamp); only
//! [`run_camera_host`] touches Zenoh. Shared by `foresight demo`, the examples and the tests.

use foresight_core::astar::astar;
use foresight_core::geometry::{wrap_angle, Pose};
use foresight_core::regions::RegionId;
use foresight_core::scenario::Scenario;
use foresight_core::tracking::Stamp;
use foresight_node::codec;
use foresight_node::Keys;
use foresight_wire::proto;
use foresight_wire::stamp_to_proto;
use nalgebra::Point2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::future::Future;
use std::sync::Arc;
use std::time::Duration;

/// How the synthetic people walk and how they are sensed.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticSettings {
    pub people: usize,
    pub seed: u64,
    /// Walking speed (the paper: 1 m/s).
    pub speed_mps: f64,
    /// Time spent at an object before walking on.
    pub dwell_s: f64,
    /// Standard deviations of the sensing noise.
    pub bearing_noise_rad: f64,
    pub range_noise_m: f64,
    pub body_yaw_noise_rad: f64,
    /// Report the range with a laser RangeReading (else as the camera's depth).
    pub laser: bool,
    /// Report the body orientation (else the predictor uses the heading of motion).
    pub body_yaw: bool,
    /// Probability that an interaction is not reported.
    pub drop_interactions: f64,
    /// Report interactions by class and position instead of object id.
    pub interactions_by_class: bool,
}

impl Default for SyntheticSettings {
    fn default() -> Self {
        Self {
            people: 2,
            seed: 1,
            speed_mps: 1.0,
            dwell_s: 2.0,
            bearing_noise_rad: 0.0,
            range_noise_m: 0.0,
            body_yaw_noise_rad: 0.0,
            laser: true,
            body_yaw: true,
            drop_interactions: 0.0,
            interactions_by_class: false,
        }
    }
}

/// The messages of one sensing step.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Frame {
    pub ranges: Vec<proto::RangeReading>,
    pub detections: Vec<proto::PersonDetection>,
    pub interactions: Vec<proto::Interaction>,
}

/// The shortest free path between two points of the map (cell centres, start to goal),
/// from the free cells nearest each point.
pub fn walk_path(scenario: &Scenario, from: Point2<f64>, to: Point2<f64>) -> Option<Vec<Point2<f64>>> {
    let radius = scenario.settings.goal_search_radius_m;
    let start = scenario.grid.nearest_free(from, radius)?;
    let goal = scenario.grid.nearest_free(to, radius)?;
    let (_, cells) = astar(&scenario.grid, start, goal)?;
    Some(cells.into_iter().map(|c| scenario.grid.center(c)).collect())
}

/// A polyline walked at constant speed.
#[derive(Debug, Clone, PartialEq)]
pub struct Walk {
    points: Vec<Point2<f64>>,
    /// Cumulative length at each point.
    along: Vec<f64>,
}

impl Walk {
    pub fn new(points: Vec<Point2<f64>>) -> Self {
        let mut along = Vec::with_capacity(points.len());
        let mut total = 0.0;
        for (i, p) in points.iter().enumerate() {
            if i > 0 {
                total += nalgebra::distance(&points[i - 1], p);
            }
            along.push(total);
        }
        Self { points, along }
    }
    pub fn length(&self) -> f64 {
        self.along.last().copied().unwrap_or(0.0)
    }
    /// Position and heading `s` metres along the walk (clamped to its ends).
    pub fn pose_at(&self, s: f64) -> Pose {
        let n = self.points.len();
        if n == 0 {
            return Pose::new(0.0, 0.0, 0.0);
        }
        if n == 1 {
            return Pose::new(self.points[0].x, self.points[0].y, 0.0);
        }
        let s = s.clamp(0.0, self.length());
        let i = self.along.partition_point(|&a| a <= s).clamp(1, n - 1);
        let (a, b) = (self.points[i - 1], self.points[i]);
        let seg = (self.along[i] - self.along[i - 1]).max(1e-12);
        let p = a + (b - a) * ((s - self.along[i - 1]) / seg).clamp(0.0, 1.0);
        // Heading toward a point a little ahead, so grid steps do not make it jitter.
        let ahead = self.position_at((s + 0.5).min(self.length()));
        let d = if nalgebra::distance(&ahead, &p) > 1e-6 { ahead - p } else { b - a };
        Pose::new(p.x, p.y, d.y.atan2(d.x))
    }
    fn position_at(&self, s: f64) -> Point2<f64> {
        let n = self.points.len();
        let i = self.along.partition_point(|&a| a <= s).clamp(1, n - 1);
        let (a, b) = (self.points[i - 1], self.points[i]);
        let seg = (self.along[i] - self.along[i - 1]).max(1e-12);
        a + (b - a) * ((s - self.along[i - 1]) / seg).clamp(0.0, 1.0)
    }
}

#[derive(Debug, Clone)]
struct Walker {
    id: String,
    /// Object index walked to.
    goal: usize,
    walk: Walk,
    walked_m: f64,
    /// Time left at the current object, while dwelling.
    dwell_left_s: f64,
    pose: Pose,
}

/// N people walking from object to object, each next goal in another region.
pub struct SyntheticPeople {
    scenario: Arc<Scenario>,
    settings: SyntheticSettings,
    rng: ChaCha8Rng,
    walkers: Vec<Walker>,
    /// The camera host's sensor pose: the middle of the map, facing +x.
    sensor: Pose,
}

/// Box–Muller: one standard normal sample.
fn gaussian(rng: &mut impl Rng) -> f64 {
    let u1: f64 = rng.random_range(f64::MIN_POSITIVE..1.0);
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

impl SyntheticPeople {
    pub fn new(scenario: Arc<Scenario>, settings: SyntheticSettings) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(settings.seed);
        let (lo, hi) = scenario.grid.bounds();
        let sensor = Pose::new((lo.x + hi.x) / 2.0, (lo.y + hi.y) / 2.0, 0.0);
        let mut walkers = Vec::new();
        for i in 0..settings.people {
            let start = rng.random_range(0..scenario.objects.len());
            let c = scenario.objects[start].center();
            let mut w = Walker {
                id: format!("person_{i}"),
                goal: start,
                walk: Walk::new(vec![c]),
                walked_m: 0.0,
                dwell_left_s: 0.0,
                pose: Pose::new(c.x, c.y, 0.0),
            };
            Self::next_goal(&scenario, &mut rng, &mut w);
            walkers.push(w);
        }
        Self { scenario, settings, rng, walkers, sensor }
    }

    /// Picks a reachable object in another region and the path to it.
    fn next_goal(scenario: &Scenario, rng: &mut ChaCha8Rng, w: &mut Walker) {
        let here = scenario.region_of_object_index(w.goal);
        for _ in 0..20 {
            let goal = rng.random_range(0..scenario.objects.len());
            if scenario.region_of_object_index(goal) == here && scenario.regions.len() > 1 {
                continue;
            }
            if let Some(path) = walk_path(scenario, w.pose.position(), scenario.objects[goal].center()) {
                if path.len() > 1 {
                    w.goal = goal;
                    w.walk = Walk::new(path);
                    w.walked_m = 0.0;
                    return;
                }
            }
        }
        w.dwell_left_s = 5.0; // nowhere to go from here right now: stand and try again later
    }

    /// Each person's id and true goal region.
    pub fn goals(&self) -> Vec<(String, RegionId)> {
        self.walkers.iter().map(|w| (w.id.clone(), self.scenario.region_of_object_index(w.goal))).collect()
    }

    /// Each person's id and true pose.
    pub fn poses(&self) -> Vec<(String, Pose)> {
        self.walkers.iter().map(|w| (w.id.clone(), w.pose)).collect()
    }

    /// Advances everyone by `dt_s` and reports what the camera host sees at `stamp`.
    pub fn step(&mut self, stamp: Stamp, dt_s: f64) -> Frame {
        let mut frame = Frame::default();
        for i in 0..self.walkers.len() {
            let w = &mut self.walkers[i];
            if w.dwell_left_s > 0.0 {
                // Standing at an object: still in view.
                w.dwell_left_s -= dt_s;
                let (id, pose) = (w.id.clone(), w.pose);
                if w.dwell_left_s <= 0.0 {
                    let scenario = self.scenario.clone();
                    Self::next_goal(&scenario, &mut self.rng, &mut self.walkers[i]);
                }
                self.sense(&mut frame, stamp, &id, pose);
                continue;
            }
            w.walked_m += self.settings.speed_mps * dt_s;
            w.pose = w.walk.pose_at(w.walked_m);
            let arrived = w.walked_m >= w.walk.length();
            let (id, pose, goal) = (w.id.clone(), w.pose, w.goal);
            if arrived {
                self.walkers[i].dwell_left_s = self.settings.dwell_s.max(dt_s);
            }
            self.sense(&mut frame, stamp, &id, pose);
            if arrived && !self.rng.random_bool(self.settings.drop_interactions.clamp(0.0, 1.0)) {
                frame.interactions.push(self.interaction(stamp, &id, goal, pose));
            }
        }
        frame
    }

    fn sense(&mut self, frame: &mut Frame, stamp: Stamp, person_id: &str, pose: Pose) {
        let s = &self.settings;
        let rel = pose.position() - self.sensor.position();
        let bearing =
            wrap_angle(rel.y.atan2(rel.x) - self.sensor.theta + s.bearing_noise_rad * gaussian(&mut self.rng));
        let range = (rel.norm() + s.range_noise_m * gaussian(&mut self.rng)).max(0.0);
        let body_yaw = wrap_angle(pose.theta - self.sensor.theta + s.body_yaw_noise_rad * gaussian(&mut self.rng));
        let sensor_pose = Some(self.sensor.into());
        if s.laser {
            frame.ranges.push(proto::RangeReading {
                stamp: Some(stamp_to_proto(stamp)),
                sensor_id: "laser_0".into(),
                sensor_pose,
                person_id: person_id.into(),
                bearing,
                range,
                level: String::new(),
            });
        }
        frame.detections.push(proto::PersonDetection {
            stamp: Some(stamp_to_proto(stamp)),
            sensor_id: "camera_0".into(),
            sensor_pose,
            person_id: person_id.into(),
            bearing,
            range: (!s.laser).then_some(range),
            body_yaw: s.body_yaw.then_some(body_yaw),
            confidence: 0.9,
            level: String::new(),
        });
    }

    fn interaction(&self, stamp: Stamp, person_id: &str, object: usize, pose: Pose) -> proto::Interaction {
        let o = &self.scenario.objects[object];
        let (object_id, object_class) = if self.settings.interactions_by_class {
            (String::new(), o.class.clone())
        } else {
            (o.id.clone(), String::new())
        };
        proto::Interaction {
            stamp: Some(stamp_to_proto(stamp)),
            sensor_id: "camera_0".into(),
            person_id: person_id.into(),
            object_id,
            object_class,
            position: Some(pose.into()),
            level: String::new(),
        }
    }
}

/// Publishes one frame: ranges first (so detections find their laser reading), then
/// detections, then interactions. Returns the number of messages that Zenoh refused.
pub async fn publish_frame(session: &zenoh::Session, keys: &Keys, frame: &Frame) -> usize {
    let mut failed = 0;
    for m in &frame.ranges {
        failed += usize::from(codec::put(session, &keys.ranges(&m.sensor_id), m).await.is_err());
    }
    for m in &frame.detections {
        failed += usize::from(codec::put(session, &keys.detections(&m.sensor_id), m).await.is_err());
    }
    for m in &frame.interactions {
        failed += usize::from(codec::put(session, &keys.interactions(&m.sensor_id), m).await.is_err());
    }
    failed
}

/// A camera host: steps the people every `period` and publishes what it sees, until
/// `shutdown` resolves. Returns the number of puts that failed.
pub async fn run_camera_host(
    session: &zenoh::Session,
    keys: &Keys,
    mut people: SyntheticPeople,
    period: Duration,
    shutdown: impl Future,
) -> usize {
    tokio::pin!(shutdown);
    let mut timer = tokio::time::interval(period);
    let mut failed = 0;
    loop {
        tokio::select! {
            _ = &mut shutdown => return failed,
            _ = timer.tick() => {
                let frame = people.step(foresight_node::now(), period.as_secs_f64());
                failed += publish_frame(session, keys, &frame).await;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn walks_interpolate_and_face_forward() {
        let w = Walk::new(vec![Point2::new(0.0, 0.0), Point2::new(2.0, 0.0), Point2::new(2.0, 2.0)]);
        assert_eq!(w.length(), 4.0);
        let p = w.pose_at(1.0);
        assert!((p.x - 1.0).abs() < 1e-12 && p.y.abs() < 1e-12 && p.theta.abs() < 1e-12);
        let p = w.pose_at(3.0);
        assert!((p.x - 2.0).abs() < 1e-12 && (p.y - 1.0).abs() < 1e-12);
        assert!((p.theta - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        let end = w.pose_at(10.0);
        assert!((end.y - 2.0).abs() < 1e-12);
    }

    #[test]
    fn gaussian_has_unit_spread() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let xs: Vec<f64> = (0..20_000).map(|_| gaussian(&mut rng)).collect();
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64;
        assert!(mean.abs() < 0.03 && (var - 1.0).abs() < 0.05, "{mean} {var}");
    }
}
