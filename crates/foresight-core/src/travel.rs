//! Travel distances on a site for the latency objective ([`crate::placement::TravelDistances`]):
//! every one a lookup in a region's distance field, so a placement round searches nothing.

use crate::placement::TravelDistances;
use crate::regions::RegionId;
use crate::scenario::Scenario;
use nalgebra::Point2;

/// Path lengths between every pair of regions' goal cells, row-major (h, g): field g read
/// at h's goal cell. ∞ where either region has no goal cell or no path joins them.
pub(crate) fn region_distances(scenario: &Scenario) -> Vec<f64> {
    let n = scenario.regions.len();
    let mut out = vec![f64::INFINITY; n * n];
    for g in 0..n {
        let Some(field) = scenario.field(RegionId(g as u32)) else { continue };
        for h in 0..n {
            if let Some(cell) = scenario.goal_cell(RegionId(h as u32)) {
                out[h * n + g] = field.distance(scenario.free_index(), cell).unwrap_or(f64::INFINITY);
            }
        }
    }
    out
}

impl TravelDistances for Scenario {
    /// From the free cell of `from` (the start search of §8) along region `g`'s field.
    fn to_goal(&self, from: Point2<f64>, g: usize) -> f64 {
        let Some(start) = self.start_cell(from) else { return f64::INFINITY };
        self.field(RegionId(g as u32)).and_then(|f| f.distance(self.free_index(), start)).unwrap_or(f64::INFINITY)
    }

    /// The free cell of `from` found once for all of `goals`.
    fn to_goals(&self, from: Point2<f64>, goals: &[usize]) -> Vec<f64> {
        let Some(start) = self.start_cell(from) else { return vec![f64::INFINITY; goals.len()] };
        goals
            .iter()
            .map(|&g| {
                self.field(RegionId(g as u32))
                    .and_then(|f| f.distance(self.free_index(), start))
                    .unwrap_or(f64::INFINITY)
            })
            .collect()
    }

    fn goal_to_goal(&self, h: usize, g: usize) -> f64 {
        self.region_distances()[h * self.regions.len() + g]
    }

    fn goal_point(&self, g: usize) -> Option<Point2<f64>> {
        self.goal_cell(RegionId(g as u32)).map(|c| self.grid.center(c))
    }
}

#[cfg(test)]
mod tests {
    use crate::geometry::Footprint;
    use crate::grid::{CellState, OccupancyGrid};
    use crate::model::{InteractionModel, TransitionCounts};
    use crate::objects::SemanticObject;
    use crate::placement::TravelDistances;
    use crate::regions::RegionId;
    use crate::scenario::{Scenario, Settings};
    use nalgebra::Point2;

    /// 12 m × 6 m (0.5 m cells) with a wall at x = 6 open only at the top: the path
    /// between the two sides bends around the wall's end.
    fn walled() -> Scenario {
        let (w, h) = (24, 12);
        let states: Vec<CellState> =
            (0..w * h).map(|i| if i % w == 12 && i / w < 9 { CellState::Occupied } else { CellState::Free }).collect();
        let grid = OccupancyGrid::new(w, h, 0.5, Point2::new(0.0, 0.0), &states, 0.0).unwrap();
        let obj = |id: &str, class: &str, x: f64, y: f64| SemanticObject {
            id: id.into(),
            class: class.into(),
            footprint: Footprint { center: Point2::new(x, y), yaw: 0.0, width: 0.1, depth: 0.1 },
            z_range: None,
        };
        let objects = vec![obj("bed", "bed", 1.25, 1.25), obj("sofa", "sofa", 10.75, 1.25)];
        let mut c = TransitionCounts::new();
        c.add("bed", "sofa", 1);
        c.add("sofa", "bed", 1);
        let model = InteractionModel::new(&c, 0.0, []).unwrap();
        Scenario::build(grid, objects, model, Settings::default()).unwrap()
    }

    #[test]
    fn lookups_agree_with_a_star_between_goal_cells() {
        let s = walled();
        let n = s.regions.len();
        assert_eq!(n, 2);
        for h in 0..n {
            for g in 0..n {
                let a = s.goal_cell(RegionId(h as u32)).unwrap();
                let b = s.goal_cell(RegionId(g as u32)).unwrap();
                let exact = crate::astar::astar(&s.grid, a, b).map_or(f64::INFINITY, |(d, _)| d);
                let table = s.goal_to_goal(h, g);
                assert!((table - exact).abs() <= s.field_tolerance_m() + 1e-9, "{h}->{g}: {table} vs {exact}");
                assert!((s.to_goal(s.goal_point(h).unwrap(), g) - table).abs() < 1e-12);
                assert_eq!(s.to_goals(s.goal_point(h).unwrap(), &[g, h]), [s.goal_to_goal(h, g), 0.0]);
            }
        }
        // Around the wall's end: at least the two straight legs through the gap at
        // (6, 4.75), 2 × √(4.75² + 3.5²) = 11.8 m, against 9.5 m in a straight line.
        assert!(s.goal_to_goal(0, 1) > 11.7, "{}", s.goal_to_goal(0, 1));
        // Off the map: no start cell, unreachable.
        assert_eq!(s.to_goal(Point2::new(-50.0, -50.0), 0), f64::INFINITY);
    }
}
