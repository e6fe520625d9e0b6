//! Sensor fusion for one person (docs/method.md §3): where the person is and where they face.

use super::observation::{Detection, RangeObs, Stamp};
use crate::geometry::wrap_angle;
use nalgebra::Point2;

/// Where a detection's range came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RangeSource {
    /// A `RangeReading` of the same person close in time (the paper's laser).
    Laser,
    /// The camera's own depth measurement.
    Depth,
}

/// A detection placed on the map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placed {
    pub position: Point2<f64>,
    pub source: RangeSource,
}

/// X_h = sensor pose ⊕ (range along bearing) (docs/method.md §3, Sec. 4.3 of the paper).
///
/// With a laser reading, the person is placed by the reading itself (its sensor pose and
/// bearing, which are the laser's: the same as the camera's when both sit on one robot);
/// else by the detection's depth; with neither the detection cannot be placed (`None`).
pub(crate) fn place_detection(d: &Detection, laser: Option<&RangeObs>) -> Option<Placed> {
    match (laser, d.range) {
        (Some(l), _) => {
            Some(Placed { position: l.sensor_pose.project(l.bearing, l.range), source: RangeSource::Laser })
        }
        (None, Some(r)) => Some(Placed { position: d.sensor_pose.project(d.bearing, r), source: RangeSource::Depth }),
        (None, None) => None,
    }
}

/// θ_h = sensor yaw + body yaw in the sensor frame (docs/method.md §3), when the camera saw it.
pub(crate) fn heading_from_body(d: &Detection) -> Option<f64> {
    d.body_yaw.map(|yaw| wrap_angle(d.sensor_pose.theta + yaw))
}

/// The heading of recent motion: from the oldest position of `history` (time-ordered,
/// already limited to the motion window) to `now`, when the person moved at least
/// `min_motion_m`; `None` when they stood (nearly) still.
pub(crate) fn heading_of_motion(history: &[(Stamp, Point2<f64>)], now: Point2<f64>, min_motion_m: f64) -> Option<f64> {
    let (_, from) = history.first()?;
    let d = now - from;
    (d.norm() >= min_motion_m).then(|| d.y.atan2(d.x))
}

/// The laser reading closest in time to `t`, within `window_s` seconds.
pub(crate) fn match_range<'a>(
    readings: impl IntoIterator<Item = &'a RangeObs>,
    t: Stamp,
    window_s: f64,
) -> Option<&'a RangeObs> {
    readings
        .into_iter()
        .filter(|r| (r.stamp - t).abs() <= window_s)
        .min_by(|a, b| (a.stamp - t).abs().total_cmp(&(b.stamp - t).abs()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Pose;
    use std::f64::consts::{FRAC_PI_2, PI};

    fn detection(range: Option<f64>, body_yaw: Option<f64>) -> Detection {
        Detection {
            stamp: 10.0,
            sensor_id: "cam".into(),
            sensor_pose: Pose::new(1.0, 1.0, FRAC_PI_2),
            person_id: "p".into(),
            bearing: -FRAC_PI_2,
            range,
            body_yaw,
            confidence: 1.0,
        }
    }
    fn laser(stamp: Stamp, range: f64) -> RangeObs {
        RangeObs {
            stamp,
            sensor_id: "laser".into(),
            sensor_pose: Pose::new(0.0, 0.0, 0.0),
            person_id: "p".into(),
            bearing: FRAC_PI_2,
            range,
        }
    }
    fn close(a: Point2<f64>, x: f64, y: f64) -> bool {
        (a.x - x).abs() < 1e-9 && (a.y - y).abs() < 1e-9
    }

    #[test]
    fn depth_places_along_the_bearing() {
        // Sensor at (1,1) facing +y, person at bearing -90°: along +x.
        let p = place_detection(&detection(Some(2.0), None), None).unwrap();
        assert_eq!(p.source, RangeSource::Depth);
        assert!(close(p.position, 3.0, 1.0), "{:?}", p.position);
    }

    #[test]
    fn laser_wins_over_depth() {
        let l = laser(10.1, 3.0);
        let p = place_detection(&detection(Some(2.0), None), Some(&l)).unwrap();
        assert_eq!(p.source, RangeSource::Laser);
        assert!(close(p.position, 0.0, 3.0), "{:?}", p.position);
    }

    #[test]
    fn no_range_cannot_be_placed() {
        assert_eq!(place_detection(&detection(None, None), None), None);
    }

    #[test]
    fn body_yaw_is_relative_to_the_sensor() {
        assert_eq!(heading_from_body(&detection(None, None)), None);
        let h = heading_from_body(&detection(None, Some(PI))).unwrap();
        assert!((h - (-FRAC_PI_2)).abs() < 1e-12, "{h}");
    }

    #[test]
    fn motion_heading_needs_enough_motion() {
        let hist = [(0.0, Point2::new(0.0, 0.0)), (0.5, Point2::new(0.1, 0.1))];
        let h = heading_of_motion(&hist, Point2::new(1.0, 1.0), 0.3).unwrap();
        assert!((h - PI / 4.0).abs() < 1e-12);
        assert_eq!(heading_of_motion(&hist, Point2::new(0.1, 0.1), 0.3), None);
        assert_eq!(heading_of_motion(&[], Point2::new(1.0, 1.0), 0.3), None);
    }

    #[test]
    fn range_matching_takes_the_closest_within_the_window() {
        let rs = [laser(9.7, 1.0), laser(9.9, 2.0), laser(10.15, 3.0), laser(10.5, 4.0)];
        assert_eq!(match_range(&rs, 10.0, 0.2).unwrap().range, 2.0);
        assert_eq!(match_range(&rs, 10.1, 0.2).unwrap().range, 3.0);
        assert!(match_range(&rs, 11.0, 0.2).is_none());
    }
}
