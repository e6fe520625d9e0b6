//! Plane geometry used by the core: poses, angles and oriented rectangles.

use nalgebra::{Point2, Rotation2, Vector2};
use serde::{Deserialize, Serialize};

/// A position and heading in the map frame (metres, radians counter-clockwise from +x).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    pub x: f64,
    pub y: f64,
    pub theta: f64,
}

impl Pose {
    pub fn new(x: f64, y: f64, theta: f64) -> Self {
        Self { x, y, theta }
    }
    pub fn position(&self) -> Point2<f64> {
        Point2::new(self.x, self.y)
    }
    pub fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.theta.is_finite()
    }
    /// `self ⊕ (range along bearing)`: the point `range` metres away in direction
    /// `bearing`, measured in this pose's frame (how a camera places a person, §3).
    pub fn project(&self, bearing: f64, range: f64) -> Point2<f64> {
        let a = self.theta + bearing;
        Point2::new(self.x + range * a.cos(), self.y + range * a.sin())
    }
    /// Δa of Eq. 6: how far this pose's heading is from the direction to `target`, radians
    /// in [0, π].
    pub fn heading_error_to(&self, target: Point2<f64>) -> f64 {
        angle_difference(self.theta, (target.y - self.y).atan2(target.x - self.x))
    }
}

/// Wraps an angle to (-π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let mut r = a.rem_euclid(std::f64::consts::TAU);
    if r > std::f64::consts::PI {
        r -= std::f64::consts::TAU;
    }
    r
}

/// Absolute angle difference Δa(a, b) in radians, in [0, π] (Eq. 6).
pub fn angle_difference(a: f64, b: f64) -> f64 {
    wrap_angle(a - b).abs()
}

/// An axis-aligned bounding box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    pub min: Point2<f64>,
    pub max: Point2<f64>,
}

impl Aabb {
    pub fn empty() -> Self {
        Self { min: Point2::new(f64::INFINITY, f64::INFINITY), max: Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY) }
    }
    pub fn include(&mut self, p: Point2<f64>) {
        self.min = Point2::new(self.min.x.min(p.x), self.min.y.min(p.y));
        self.max = Point2::new(self.max.x.max(p.x), self.max.y.max(p.y));
    }
    pub fn union(&self, other: &Aabb) -> Aabb {
        let mut r = *self;
        r.include(other.min);
        r.include(other.max);
        r
    }
    pub fn center(&self) -> Point2<f64> {
        nalgebra::center(&self.min, &self.max)
    }
    /// Euclidean distance from `p` to the box (0 inside it).
    pub fn distance_to(&self, p: Point2<f64>) -> f64 {
        let dx = (self.min.x - p.x).max(0.0).max(p.x - self.max.x);
        let dy = (self.min.y - p.y).max(0.0).max(p.y - self.max.y);
        dx.hypot(dy)
    }
}

/// An oriented rectangle: an object's 2D footprint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Footprint {
    pub center: Point2<f64>,
    pub yaw: f64,
    /// Extent along the local x axis.
    pub width: f64,
    /// Extent along the local y axis.
    pub depth: f64,
}

impl Footprint {
    /// The four corners, counter-clockwise.
    pub fn corners(&self) -> [Point2<f64>; 4] {
        let r = Rotation2::new(self.yaw);
        let (hw, hd) = (self.width / 2.0, self.depth / 2.0);
        [(-hw, -hd), (hw, -hd), (hw, hd), (-hw, hd)].map(|(x, y)| self.center + r * Vector2::new(x, y))
    }

    pub fn aabb(&self) -> Aabb {
        let mut b = Aabb::empty();
        for c in self.corners() {
            b.include(c);
        }
        b
    }

    /// Whether two oriented rectangles overlap (touching counts), by the
    /// separating-axis theorem: convex shapes are disjoint iff some edge normal
    /// separates their projections.
    pub fn overlaps(&self, other: &Footprint) -> bool {
        let a = self.corners();
        let b = other.corners();
        let axes =
            [self.yaw, self.yaw + std::f64::consts::FRAC_PI_2, other.yaw, other.yaw + std::f64::consts::FRAC_PI_2];
        const EPS: f64 = 1e-9;
        axes.iter().all(|&t| {
            let axis = Vector2::new(t.cos(), t.sin());
            let (amin, amax) = project(&a, &axis);
            let (bmin, bmax) = project(&b, &axis);
            amax + EPS >= bmin && bmax + EPS >= amin
        })
    }
}

fn project(points: &[Point2<f64>; 4], axis: &Vector2<f64>) -> (f64, f64) {
    points
        .iter()
        .map(|p| p.coords.dot(axis))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)))
}

#[cfg(test)]
mod tests {

    #[test]
    fn distance_to_a_box_by_hand() {
        let b = Aabb { min: Point2::new(0.0, 0.0), max: Point2::new(2.0, 1.0) };
        assert_eq!(b.distance_to(Point2::new(1.0, 0.5)), 0.0);
        assert_eq!(b.distance_to(Point2::new(3.0, 0.5)), 1.0);
        assert_eq!(b.distance_to(Point2::new(-3.0, 5.0)), 5.0);
    }

    use super::*;
    use std::f64::consts::{FRAC_PI_4, PI};

    fn fp(x: f64, y: f64, yaw: f64, w: f64, d: f64) -> Footprint {
        Footprint { center: Point2::new(x, y), yaw, width: w, depth: d }
    }

    #[test]
    fn angle_difference_is_in_zero_pi() {
        assert!((angle_difference(0.1, -0.1) - 0.2).abs() < 1e-12);
        assert!((angle_difference(PI - 0.1, -PI + 0.1) - 0.2).abs() < 1e-12);
        assert!((angle_difference(0.0, PI) - PI).abs() < 1e-12);
        assert!((angle_difference(3.0 * PI, 0.0) - PI).abs() < 1e-9);
    }

    #[test]
    fn rotated_footprints_overlap_only_when_they_do() {
        // Two unit squares rotated 45°, centres 1.3 m apart on x: their diamonds
        // reach ±0.707 m, so they overlap (0.707 + 0.707 > 1.3).
        assert!(fp(0.0, 0.0, FRAC_PI_4, 1.0, 1.0).overlaps(&fp(1.3, 0.0, FRAC_PI_4, 1.0, 1.0)));
        // Their bounding boxes overlap at 1.3 m but the diamonds do not when offset
        // diagonally: centres (0,0) and (0.75,0.75): distance along the diagonal
        // 1.06 m, the edges facing each other are 0.5 m from each centre.
        let a = fp(0.0, 0.0, FRAC_PI_4, 1.0, 1.0);
        let b = fp(0.75, 0.75, FRAC_PI_4, 1.0, 1.0);
        assert!(a.aabb().max.x > b.aabb().min.x && a.aabb().max.y > b.aabb().min.y);
        assert!(!a.overlaps(&b));
        // A cup on a table.
        assert!(fp(0.0, 0.0, 0.0, 1.6, 0.9).overlaps(&fp(0.3, 0.2, 0.4, 0.08, 0.08)));
    }

    #[test]
    fn project_follows_bearing() {
        let p = Pose::new(1.0, 2.0, PI / 2.0).project(-PI / 2.0, 3.0);
        assert!((p.x - 4.0).abs() < 1e-12 && (p.y - 2.0).abs() < 1e-12);
    }
}
