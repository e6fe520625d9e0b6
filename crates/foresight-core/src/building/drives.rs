//! How robots drive through a building, for the latency objective ([`SiteTravel`]): a
//! robot drives on its own level, and one that may ride lifts reaches the other levels
//! through them (never by stairs).
//!
//! A robot's path to a region on another level is the shortest combination of drives and
//! lift rides, as a person's is ([`Building::observe`]), from the same tables: one lookup
//! per stop of the robot's level, the Dijkstra over the stops, then per region the minimum
//! over its level's stops of stop distance + the stop's walk to the region (on the robot's
//! own level, the smaller of that and the direct path). A ride costs its
//! time (the portal's cost over [`WALKING_SPEED_MPS`], a lift's wait included) at the
//! robot's speed, so every length is in metres of driving. A person on another level is
//! reached through the stop field of each lift stop of their level: exact, one lookup per
//! stop. A building of one level has no stops, so every length is its scenario's own and
//! it places exactly as its scenario does.
//!
//! A robot waiting at one goal for a person who walks to a goal on another level is not
//! counted as driving after them (the drive between two goals is ∞ across levels): it is
//! sent ahead, to a goal of the level the person goes to, or it follows them.

use super::{Building, PortalKind, WALKING_SPEED_MPS};
use crate::placement::{ArrivalForecast, PersonReach, RobotStart, SiteTravel, TravelDistances};
use crate::regions::RegionId;
use nalgebra::Point2;

/// A building as the latency objective's robots drive it, at `speed_mps`.
#[derive(Debug, Clone, Copy)]
pub struct BuildingDrives<'b> {
    building: &'b Building,
    speed_mps: f64,
}

impl<'b> BuildingDrives<'b> {
    /// Robots of `speed_mps` (the latency objective's `robot_speed_mps`) in `building`.
    pub fn new(building: &'b Building, speed_mps: f64) -> Self {
        Self { building, speed_mps }
    }

    /// Shortest drive from `robot` to every stop of the building through at least one lift
    /// ride (∞ where none leads, and everywhere for a robot that may not ride).
    fn stop_distances(&self, robot: &RobotStart) -> Vec<f64> {
        let b = self.building;
        let scenario = &b.levels[robot.level].scenario;
        let start = scenario.start_cell(robot.position);
        match start.filter(|_| robot.rides_lifts) {
            None => vec![f64::INFINITY; b.stops.len()],
            Some(start) => {
                let lift = |portal: usize, cost_m: f64| {
                    (b.portals[portal].kind == PortalKind::Lift).then(|| cost_m / WALKING_SPEED_MPS * self.speed_mps)
                };
                b.stop_distances_by(robot.level, start, lift).into_iter().map(|(d, _)| d).collect()
            }
        }
    }
}

impl SiteTravel for BuildingDrives<'_> {
    fn robot_to_goals(&self, robot: &RobotStart, goals: &[usize]) -> Vec<f64> {
        let b = self.building;
        let own = &b.levels[robot.level].scenario;
        let here: Vec<usize> = goals.iter().filter_map(|&g| local_on(b, g, robot.level)).collect();
        let mut direct = own.to_goals(robot.position, &here).into_iter();
        let stops = self.stop_distances(robot);
        goals
            .iter()
            .map(|&g| {
                let (level, local) = b.region_level(RegionId(g as u32));
                let direct = if level == robot.level { direct.next().unwrap_or(f64::INFINITY) } else { f64::INFINITY };
                // Through the lifts: the level's stops reached, then the stop's walk there.
                b.stops
                    .iter()
                    .enumerate()
                    .filter(|(i, s)| s.level == level && stops[*i].is_finite())
                    .filter_map(|(i, _)| b.to_region[i][local.index()].map(|walk| stops[i] + walk))
                    .fold(direct, f64::min)
            })
            .collect()
    }

    fn robot_to_person(&self, robot: &RobotStart, person: &ArrivalForecast) -> PersonReach {
        self.robot_to_people(robot, std::slice::from_ref(person)).pop().unwrap_or(PersonReach::Never)
    }

    /// The robot's drives to the stops found once for all of `people` (none when everyone is
    /// on its level).
    fn robot_to_people(&self, robot: &RobotStart, people: &[ArrivalForecast]) -> Vec<PersonReach> {
        let b = self.building;
        let elsewhere = people.iter().any(|p| p.level != robot.level);
        let dist = if elsewhere { self.stop_distances(robot) } else { Vec::new() };
        let reach = |person: &ArrivalForecast| {
            if person.level == robot.level {
                return PersonReach::SameMap;
            }
            let scenario = &b.levels[person.level].scenario;
            let Some(cell) = scenario.start_cell(person.position) else { return PersonReach::Never };
            let best = b
                .stops
                .iter()
                .enumerate()
                .filter(|(i, s)| s.level == person.level && dist[*i].is_finite())
                .filter_map(|(i, s)| Some((dist[i] + s.field.as_ref()?.distance(scenario.free_index(), cell)?, i)))
                .min_by(|a, c| a.0.total_cmp(&c.0));
            match best {
                Some((length_m, i)) => PersonReach::Via { length_m, landing: scenario.grid.center(b.stops[i].cell) },
                None => PersonReach::Never,
            }
        };
        people.iter().map(reach).collect()
    }

    fn goal_drive_m(&self, h: usize, g: usize) -> f64 {
        let b = self.building;
        let ((lh, h), (lg, g)) = (b.region_level(RegionId(h as u32)), b.region_level(RegionId(g as u32)));
        if lh != lg {
            return f64::INFINITY;
        }
        b.levels[lh].scenario.goal_to_goal(h.index(), g.index())
    }

    fn wait_point(&self, g: usize) -> Option<Point2<f64>> {
        let (level, local) = self.building.region_level(RegionId(g as u32));
        self.building.levels[level].scenario.goal_point(local.index())
    }

    fn goal_level(&self, g: usize) -> Option<usize> {
        Some(self.building.region_level(RegionId(g as u32)).0)
    }
}

/// Goal `g`'s level-local index when it is on `level`.
fn local_on(b: &Building, g: usize, level: usize) -> Option<usize> {
    let (l, local) = b.region_level(RegionId(g as u32));
    (l == level).then_some(local.index())
}

#[cfg(test)]
mod tests {
    use super::super::tests::{building, level, model, reference};
    use super::super::{Portal, PortalStop};
    use super::*;
    use crate::placement::{place_for_latency_on, LatencySettings, Waypoint};

    /// A robot at (x, y) on `level`.
    fn at(level: usize, x: f64, y: f64, rides_lifts: bool) -> RobotStart {
        RobotStart { position: Point2::new(x, y), level, rides_lifts }
    }

    /// The building's fields' agreement with the exact search, metres (as the paths' test).
    fn tolerance(b: &Building) -> f64 {
        4.0 * b.levels.iter().map(|l| l.scenario.field_tolerance_m()).fold(0.0, f64::max) + 1e-9
    }

    #[test]
    fn a_riders_drives_equal_a_search_of_the_stacked_levels() {
        // At walking speed a ride costs what it costs a person: the stacked search's edges.
        let b = building();
        let drives = BuildingDrives::new(&b, WALKING_SPEED_MPS);
        let goals: Vec<usize> = (0..b.regions().len()).collect();
        for (level, x, y) in [(0usize, 3.0, 5.0), (0, 7.0, 2.0), (1, 3.0, 5.0), (1, 7.5, 5.5)] {
            let robot = at(level, x, y, true);
            let start = b.levels[level].scenario.start_cell(robot.position).unwrap();
            let got = drives.robot_to_goals(&robot, &goals);
            for (g, got) in got.into_iter().enumerate() {
                let (l, r) = b.region_level(RegionId(g as u32));
                let want = reference(&b, level, start, l, b.levels[l].scenario.goal_cell(r).unwrap());
                assert!((got - want).abs() <= tolerance(&b), "level {level} ({x}, {y}) → {g}: {got} vs {want}");
            }
        }
        // A person on L0 seen from L1's east half: through the east lift, out at its stop.
        let person = ArrivalForecast::arrived(Point2::new(7.0, 2.0), 0);
        let person = ArrivalForecast { level: 0, ..person };
        let robot = at(1, 7.5, 5.5, true);
        let PersonReach::Via { length_m, landing } = drives.robot_to_person(&robot, &person) else { panic!() };
        let (from, to) =
            (b.levels[1].scenario.start_cell(robot.position), b.levels[0].scenario.start_cell(person.position));
        let want = reference(&b, 1, from.unwrap(), 0, to.unwrap());
        assert!((length_m - want).abs() <= tolerance(&b), "{length_m} vs {want}");
        assert!(nalgebra::distance(&landing, &Point2::new(9.0, 1.0)) < 0.1, "{landing:?}");
        assert_eq!(drives.robot_to_person(&at(0, 1.0, 1.0, false), &person), PersonReach::SameMap);
    }

    #[test]
    fn a_ride_takes_its_time_at_the_robots_speed_and_only_riders_ride_lifts_not_stairs() {
        let b = building();
        let sofa = b.global_region(1, b.levels[1].scenario.region_of_object("sofa_1").unwrap()).index();
        let bed = b.global_region(0, RegionId(0)).index();
        // From L0 the sofa (L1's east half) is one ride of the east lift away (7 + 2 m of
        // walking): at half the walking speed the ride is half as long in metres of driving.
        let robot = at(0, 3.0, 5.0, true);
        let walking = BuildingDrives::new(&b, WALKING_SPEED_MPS).robot_to_goals(&robot, &[sofa])[0];
        let slow = BuildingDrives::new(&b, WALKING_SPEED_MPS / 2.0).robot_to_goals(&robot, &[sofa])[0];
        assert!((walking - slow - 9.0 / 2.0).abs() < 1e-9, "{walking} − {slow}");
        // A robot that may not ride: its own level's path, nothing on the other.
        let drives = BuildingDrives::new(&b, 1.0);
        let stays = drives.robot_to_goals(&at(0, 3.0, 5.0, false), &[bed, sofa]);
        let direct = TravelDistances::to_goal(b.levels[0].scenario.as_ref(), Point2::new(3.0, 5.0), 0);
        assert_eq!(stays, [direct, f64::INFINITY]);
        // L1's west half reaches its own east half only through L0: not without riding.
        assert_eq!(drives.robot_to_goals(&at(1, 3.0, 5.0, false), &[sofa]), [f64::INFINITY]);
        assert!(drives.robot_to_goals(&at(1, 3.0, 5.0, true), &[sofa])[0].is_finite());
        // The same building with stairs for lifts: robots take no stairs.
        let stairs = |name: &str, x: f64| Portal {
            name: name.into(),
            kind: PortalKind::Stairs,
            stops: (0..2).map(|level| PortalStop { level, position: Point2::new(x, 1.0) }).collect(),
            board_cost_m: 7.0,
            per_level_cost_m: 2.0,
        };
        let (l0, l1) = (
            level("L0", true, &[("bed_0", "bed", 2.0, 4.0)]),
            level("L1", false, &[("sofa_1", "sofa", 8.0, 4.0), ("table_1", "table", 7.0, 2.0)]),
        );
        let b = Building::new(vec![l0, l1], vec![stairs("west", 1.0), stairs("east", 9.0)], &model()).unwrap();
        let drives = BuildingDrives::new(&b, 1.0);
        assert_eq!(drives.robot_to_goals(&at(0, 3.0, 5.0, true), &[sofa]), [f64::INFINITY]);
        let person = ArrivalForecast { level: 1, ..ArrivalForecast::arrived(Point2::new(8.0, 3.0), sofa) };
        assert_eq!(drives.robot_to_person(&at(0, 3.0, 5.0, true), &person), PersonReach::Never);
    }

    #[test]
    fn a_robot_that_may_not_ride_follows_nobody_to_another_level() {
        // A person on L0 walks to the east lift, for L1's sofa and table (a belief's two goals
        // there, 60 % and 40 %); a robot of L0 stands by. One that may ride follows them or
        // goes up ahead; one that may not has nothing to serve and stays.
        let b = building();
        let drives = BuildingDrives::new(&b, 1.0);
        let (sofa, table) = (1, 2);
        let position = Point2::new(7.0, 2.0);
        let from = ArrivalForecast::arrived(position, sofa);
        let path: Vec<f64> = [sofa, table]
            .iter()
            .map(|&g| drives.robot_to_goals(&at(0, position.x, position.y, true), &[g])[0])
            .collect();
        let person = ArrivalForecast {
            goals: vec![(sofa, 0.6, path[0]), (table, 0.4, path[1])],
            path_m: path,
            followable: true,
            walking: true,
            ..from
        };
        let settings = LatencySettings::default();
        let place = |rides_lifts| {
            place_for_latency_on(std::slice::from_ref(&person), &[at(0, 6.0, 2.0, rides_lifts)], &drives, &settings)
        };
        let [stays] = &place(false)[..] else { panic!() };
        assert_eq!((stays.waypoint, stays.level, stays.target), (Waypoint::Stay, 0, Point2::new(6.0, 2.0)));
        assert!(stays.people.is_empty());
        let [rides] = &place(true)[..] else { panic!() };
        assert_ne!(rides.waypoint, Waypoint::Stay, "{rides:?}");
        assert_eq!(rides.people, [0]);
        match rides.waypoint {
            Waypoint::Goal(g) => assert_eq!((rides.level, rides.target), (1, drives.wait_point(g).unwrap())),
            _ => assert_eq!(rides.level, 0),
        }
    }
}
