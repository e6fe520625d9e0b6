//! The building's paths and beliefs against a search of the stacked levels.

use super::*;
use crate::geometry::Footprint;
use crate::grid::{CellState, OccupancyGrid};
use crate::model::TransitionCounts;
use crate::objects::SemanticObject;
use crate::scenario::Settings;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// A 10 m × 6 m level with a wall across x = 5 m that has a gap at y ∈ [0.5, 1.5] only
/// on level 0: level 1's halves are joined only through level 0 (its objects are in its
/// east half, which is therefore where its goals are).
pub(super) fn level(name: &str, gap: bool, objects: &[(&str, &str, f64, f64)]) -> BuildingLevel {
    let (w, h) = (100usize, 60usize);
    let grid = OccupancyGrid::from_fn(w, h, 0.1, Point2::new(0.0, 0.0), 0.0, |c, r| {
        let border = c == 0 || r == 0 || c == w - 1 || r == h - 1;
        let wall = c == 50 && !(gap && (5..15).contains(&r));
        if border || wall {
            CellState::Occupied
        } else {
            CellState::Free
        }
    })
    .unwrap();
    let objects: Vec<SemanticObject> = objects
        .iter()
        .map(|&(id, class, x, y)| SemanticObject {
            id: id.into(),
            class: class.into(),
            footprint: Footprint { center: Point2::new(x, y), yaw: 0.0, width: 0.4, depth: 0.4 },
            z_range: None,
        })
        .collect();
    let scenario = Scenario::build(grid, objects, model(), Settings::default()).unwrap();
    BuildingLevel { name: name.into(), elevation: 0.0, scenario: Arc::new(scenario) }
}

pub(super) fn model() -> InteractionModel {
    let mut counts = TransitionCounts::new();
    counts.add("bed", "sofa", 3);
    counts.add("sofa", "bed", 1);
    counts.add("bed", "table", 1);
    InteractionModel::new(&counts, 1.0, ["bed", "sofa", "table"]).unwrap()
}

pub(super) fn building() -> Building {
    let mut l0 = level("L0", true, &[("bed_0", "bed", 2.0, 4.0)]);
    l0.elevation = 0.0;
    let mut l1 = level("L1", false, &[("sofa_1", "sofa", 8.0, 4.0), ("table_1", "table", 7.0, 2.0)]);
    l1.elevation = 4.0;
    let lift = |name: &str, x: f64, y: f64| Portal {
        name: name.into(),
        kind: PortalKind::Lift,
        stops: vec![
            PortalStop { level: 0, position: Point2::new(x, y) },
            PortalStop { level: 1, position: Point2::new(x, y) },
        ],
        board_cost_m: 7.0,
        per_level_cost_m: 2.0,
    };
    Building::new(vec![l0, l1], vec![lift("west", 1.0, 1.0), lift("east", 9.0, 1.0)], &model()).unwrap()
}

/// Dijkstra on the levels' grids stacked, joined by the lifts' edges: the reference.
pub(super) fn reference(b: &Building, level: usize, from: Cell, to_level: usize, to: Cell) -> f64 {
    let sizes: Vec<usize> = b.levels.iter().map(|l| l.scenario.grid.len()).collect();
    let base: Vec<usize> = sizes
        .iter()
        .scan(0, |acc, s| {
            let v = *acc;
            *acc += s;
            Some(v)
        })
        .collect();
    let mut dist = vec![f64::INFINITY; sizes.iter().sum()];
    let mut heap = BinaryHeap::new();
    dist[base[level] + from] = 0.0;
    heap.push((Reverse(0f64.to_bits()), level, from));
    while let Some((Reverse(d), l, c)) = heap.pop() {
        let d = f64::from_bits(d);
        if d > dist[base[l] + c] {
            continue;
        }
        let grid = &b.levels[l].scenario.grid;
        let mut next: Vec<(usize, Cell, f64)> = grid.neighbors(c).map(|(n, cost)| (l, n, cost)).collect();
        for portal in &b.portals {
            for s in &portal.stops {
                if s.level == l && b.levels[l].scenario.start_cell(s.position) == Some(c) {
                    for t in portal.stops.iter().filter(|t| t.level != l) {
                        let cell = b.levels[t.level].scenario.start_cell(t.position).unwrap();
                        next.push((t.level, cell, portal.board_cost_m + portal.per_level_cost_m));
                    }
                }
            }
        }
        for (nl, n, cost) in next {
            if d + cost < dist[base[nl] + n] {
                dist[base[nl] + n] = d + cost;
                heap.push((Reverse((d + cost).to_bits()), nl, n));
            }
        }
    }
    dist[base[to_level] + to]
}

#[test]
fn cross_level_paths_equal_a_search_of_the_stacked_levels() {
    let b = building();
    assert_eq!(b.regions().len(), 3);
    for (level, x, y) in [(0usize, 3.0, 5.0), (0, 7.0, 2.0), (1, 3.0, 5.0), (1, 7.5, 5.5)] {
        let pose = Pose::new(x, y, 0.0);
        let obs = b.observe(level, &pose);
        let start = b.levels[level].scenario.start_cell(pose.position()).unwrap();
        for (g, o) in obs.iter().enumerate() {
            let (l, r) = b.region_level(RegionId(g as u32));
            let goal = b.levels[l].scenario.goal_cell(r).unwrap();
            let want = reference(&b, level, start, l, goal);
            let got = o.expect("every region is reachable").length_m;
            let tol = 4.0 * b.levels.iter().map(|l| l.scenario.field_tolerance_m()).fold(0.0, f64::max) + 1e-9;
            assert!((got - want).abs() <= tol, "level {level} ({x}, {y}) → region {g}: {got} vs {want}");
        }
    }
    // From L1's west half, L1's own regions (east half) are two rides away: down the
    // west lift, through L0's gap, up the east lift (2 × 9 m of rides alone).
    let obs = b.observe(1, &Pose::new(3.0, 5.0, 0.0));
    assert!(obs[1].unwrap().length_m > 2.0 * 9.0 + 8.0, "{:?}", obs[1]);
    // On L1's west half, the sofa (east half of L1) is reached only down the west lift,
    // through L0's gap, and up the east lift: two rides.
    let obs = b.observe(1, &Pose::new(3.0, 5.0, 0.0));
    let sofa = b.global_region(1, b.levels[1].scenario.region_of_object("sofa_1").unwrap());
    assert!(obs[sofa.index()].unwrap().length_m > 2.0 * 9.0, "{:?}", obs[sofa.index()]);
}

#[test]
fn paths_to_any_goal_equal_the_regions_own_and_a_search_of_the_stacked_levels() {
    let b = building();
    // The regions' own fields as goals must give exactly `observe`; two more goals,
    // one in L1's closed-off west half, must give the stacked search's length.
    let mut goals: Vec<(usize, &DistanceField)> = (0..b.regions().len())
        .map(|g| {
            let (l, r) = b.region_level(RegionId(g as u32));
            (l, b.levels[l].scenario.field(r).unwrap())
        })
        .collect();
    let extra: Vec<(usize, Cell, DistanceField)> = [(0usize, 8.5, 5.0), (1, 2.0, 2.0)]
        .into_iter()
        .map(|(l, x, y)| {
            let s = &b.levels[l].scenario;
            let cell = s.start_cell(Point2::new(x, y)).unwrap();
            (l, cell, DistanceField::compute(&s.grid, s.free_index(), cell))
        })
        .collect();
    goals.extend(extra.iter().map(|(l, _, f)| (*l, f)));
    let tol = 4.0 * b.levels.iter().map(|l| l.scenario.field_tolerance_m()).fold(0.0, f64::max) + 1e-9;
    for (level, x, y) in [(0usize, 3.0, 5.0), (0, 7.0, 2.0), (1, 3.0, 5.0), (1, 7.5, 5.5)] {
        let pose = Pose::new(x, y, 0.3);
        let got = b.observe_goals(level, &pose, &goals);
        assert_eq!(got[..b.regions().len()], b.observe(level, &pose)[..], "level {level} ({x}, {y})");
        let start = b.levels[level].scenario.start_cell(pose.position()).unwrap();
        for (i, (l, cell, _)) in extra.iter().enumerate() {
            let want = reference(&b, level, start, *l, *cell);
            let length = got[b.regions().len() + i].expect("reachable").length_m;
            assert!((length - want).abs() <= tol, "level {level} ({x}, {y}) → goal {i}: {length} vs {want}");
        }
    }
}

#[test]
fn the_belief_spans_every_level_and_heads_for_the_lift() {
    let b = building();
    let bed = b.global_region(0, RegionId(0));
    // Someone on L0 by the west lift after the bed: L1's regions (its east half) are
    // reached by the east lift (the west one leads to L1's closed-off west half), so
    // the heading term looks east, along the path to the east lift.
    let east = Pose::new(2.0, 1.0, 0.0);
    let west = Pose::new(2.0, 1.0, std::f64::consts::PI);
    let belief = b.belief(&LikelihoodParams::default(), 0, &east, Some(bed));
    let total: f64 = belief.regions.iter().map(|r| r.probability).sum();
    assert!((total - 1.0).abs() < 1e-12);
    let (to_east, to_west) = (b.observe(0, &east), b.observe(0, &west));
    for g in 1..3 {
        assert!(to_east[g].unwrap().heading_error_rad < 0.5, "region {g}: {:?}", to_east[g]);
        assert!(to_west[g].unwrap().heading_error_rad > 2.5, "region {g}: {:?}", to_west[g]);
        let facing_west = b.belief(&LikelihoodParams::default(), 0, &west, Some(bed));
        assert!(belief.regions[g].likelihood > 2.0 * facing_west.regions[g].likelihood);
    }
    assert_eq!(belief.regions[bed.index()].prior, 0.0, "Eq. 1 gives the last region no mass");
}

/// The test building's levels and portals, its scenarios shared: `building()` taken apart.
fn parts() -> (Vec<BuildingLevel>, Vec<Portal>) {
    let b = building();
    let levels = b
        .levels
        .iter()
        .map(|l| BuildingLevel { name: l.name.clone(), elevation: l.elevation, scenario: Arc::clone(&l.scenario) })
        .collect();
    (levels, b.portals.clone())
}

/// Each level's partition, with the other's tables added.
fn partitions() -> Vec<Building> {
    let owner = |l: usize| {
        let (levels, portals) = parts();
        Building::partition(levels, portals, &model(), &[l]).unwrap()
    };
    let mut split: Vec<Building> = (0..2).map(owner).collect();
    for (l, other) in [(0, 1), (1, 0)] {
        let tables = split[other].level_tables(other).unwrap();
        split[l].add_tables(&tables).unwrap();
        assert!(split[l].levels_without_tables().is_empty());
    }
    split
}

#[test]
fn a_partition_with_the_others_tables_observes_what_the_whole_building_does_bit_for_bit() {
    let whole = building();
    let split = partitions();
    for (level, part) in split.iter().enumerate() {
        assert!(part.owns(level) && !part.owns(1 - level) && part.is_partition());
        assert!(part.stop_field(0, 1 - level).is_none(), "no field of another's level");
        for x in (1..10).map(|i| i as f64 + 0.3) {
            for y in [1.2, 3.1, 5.4] {
                for yaw in [0.0, 2.0, -2.5] {
                    let pose = Pose::new(x, y, yaw);
                    let (got, want) = (part.observe(level, &pose), whole.observe(level, &pose));
                    assert_eq!(got, want, "level {level} at {x}, {y}, {yaw}");
                    let params = LikelihoodParams::default();
                    let (a, b) = (part.belief(&params, level, &pose, None), whole.belief(&params, level, &pose, None));
                    assert_eq!(a.probabilities(), b.probabilities());
                }
            }
        }
        // L1's west half is reached only through L0: its tables carry that walk.
        assert!(part.observe(level, &Pose::new(2.0, 4.0, 0.0)).iter().all(Option::is_some));
    }
}

#[test]
fn without_the_others_tables_a_partition_reaches_its_own_levels_only_and_refuses_tables_that_do_not_fit() {
    let (levels, portals) = parts();
    let mut part = Building::partition(levels, portals, &model(), &[0]).unwrap();
    assert_eq!(part.levels_without_tables(), vec![1]);
    let obs = part.observe(0, &Pose::new(3.0, 5.0, 0.0));
    assert!(obs[part.level_regions(0)].iter().all(Option::is_some));
    assert!(obs[part.level_regions(1)].iter().all(Option::is_none));
    assert!(part.observe(1, &Pose::new(8.0, 3.0, 0.0)).iter().all(Option::is_none), "not its level");
    assert!(part.level_tables(1).is_none());

    let good = partitions().remove(1).level_tables(1).unwrap();
    let own = part.level_tables(0).unwrap();
    assert_eq!(part.add_tables(&own), Err(TablesError::Owned("L0".into())));
    let mut t = good.clone();
    t.level = "L9".into();
    assert_eq!(part.add_tables(&t), Err(TablesError::NoSuchLevel("L9".into())));
    let mut t = good.clone();
    t.regions = 5;
    assert_eq!(part.add_tables(&t), Err(TablesError::Regions { level: "L1".into(), regions: 5, expected: 2 }));
    let mut t = good.clone();
    t.stops[0].portal = "north".into();
    assert_eq!(part.add_tables(&t), Err(TablesError::NoSuchStop { level: "L1".into(), portal: "north".into() }));
    let mut t = good.clone();
    assert!(t.stops[0].walks.is_empty(), "L1's halves are joined through L0 only");
    t.stops[0].walks.push(("east".into(), f64::NAN));
    assert!(matches!(part.add_tables(&t), Err(TablesError::Stop { .. })));
    let mut t = good.clone();
    t.stops[0].to_region.pop();
    assert!(matches!(part.add_tables(&t), Err(TablesError::Stop { .. })));
    assert_eq!(part.levels_without_tables(), vec![1], "nothing taken from tables that do not fit");
    part.add_tables(&good).unwrap();
    assert!(part.levels_without_tables().is_empty());
    let (levels, portals) = parts();
    assert_eq!(
        Building::partition(levels, portals, &model(), &[2]).err(),
        Some(BuildingError::NotOwnable { level: 2 })
    );
}

#[test]
fn a_partition_builds_no_field_of_a_level_it_does_not_own() {
    let (mut levels, portals) = parts();
    let lazy = Settings { fields: crate::scenario::FieldBuild::OnFirstUse, ..Settings::default() };
    let s = &levels[1].scenario;
    let other = Scenario::build(s.grid.clone(), s.objects.clone(), model(), lazy).unwrap();
    levels[1].scenario = Arc::new(other);
    let mut part = Building::partition(levels, portals, &model(), &[0]).unwrap();
    part.add_tables(&partitions().remove(1).level_tables(1).unwrap()).unwrap();
    let _ = part.observe(0, &Pose::new(3.0, 5.0, 0.0));
    assert_eq!(part.levels()[1].scenario.fields_built(), 0);
}
