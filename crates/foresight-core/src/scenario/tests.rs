use super::*;
use crate::geometry::Footprint;
use crate::grid::CellState;
use crate::model::TransitionCounts;
use std::f64::consts::PI;

/// A free 10.5 m × 1.5 m corridor (0.5 m cells, no inflation) with three point-like
/// objects on its centre line: a bed at x = 0.25, a table at 5.25, a toilet at 10.25.
/// Model (α = 0): bed → toilet 1, bed → table 3; toilet → bed 1; table → bed 1, table → toilet 1.
fn corridor() -> Scenario {
    corridor_with(Settings::default())
}

fn corridor_with(settings: Settings) -> Scenario {
    let states = vec![CellState::Free; 21 * 3];
    let grid = OccupancyGrid::new(21, 3, 0.5, Point2::new(0.0, 0.0), &states, 0.0).unwrap();
    let obj = |id: &str, class: &str, x: f64| SemanticObject {
        id: id.into(),
        class: class.into(),
        footprint: Footprint { center: Point2::new(x, 0.75), yaw: 0.0, width: 0.1, depth: 0.1 },
        z_range: None,
    };
    let objects = vec![obj("a_bed", "bed", 0.25), obj("b_toilet", "toilet", 10.25), obj("c_table", "table", 5.25)];
    let mut c = TransitionCounts::new();
    c.add("bed", "toilet", 1);
    c.add("bed", "table", 3);
    c.add("toilet", "bed", 1);
    c.add("table", "bed", 1);
    c.add("table", "toilet", 1);
    let model = InteractionModel::new(&c, 0.0, []).unwrap();
    Scenario::build(grid, objects, model, settings).unwrap()
}

/// A 10 × 5 room (1 m cells) whose middle holds a ring of furniture around one free
/// cell: a region centred there must take its goal outside the ring, where people
/// walk, and no placement candidate may lie in the pocket.
#[test]
fn a_goal_and_candidates_stay_out_of_a_pocket_people_cannot_reach() {
    let art = [
        "..........", //
        "...###....",
        "...#.#....",
        "...###....",
        "..........",
    ];
    let states: Vec<CellState> = art
        .iter()
        .rev()
        .flat_map(|l| l.chars().map(|c| if c == '#' { CellState::Occupied } else { CellState::Free }))
        .collect();
    let grid = OccupancyGrid::new(10, 5, 1.0, Point2::new(0.0, 0.0), &states, 0.0).unwrap();
    let obj = |id: &str, class: &str, x: f64, y: f64| SemanticObject {
        id: id.into(),
        class: class.into(),
        footprint: Footprint { center: Point2::new(x, y), yaw: 0.0, width: 0.1, depth: 0.1 },
        z_range: None,
    };
    // The plant is in the pocket's cell; the two others in the open.
    let objects = vec![obj("plant", "plant", 4.5, 2.5), obj("bed", "bed", 0.5, 0.5), obj("desk", "desk", 9.5, 4.5)];
    let mut c = TransitionCounts::new();
    c.add("bed", "plant", 1);
    c.add("plant", "desk", 1);
    c.add("desk", "bed", 1);
    let model = InteractionModel::new(&c, 0.0, []).unwrap();
    let settings = Settings {
        placement: PlacementSettings { grid_step_m: 1.0, ..PlacementSettings::default() },
        ..Settings::default()
    };
    let s = Scenario::build(grid, objects, model, settings).unwrap();
    let plant = s.region_of_object_index(0);
    let pocket = s.grid.cell(4, 2);
    let goal = s.goal_cell(plant).unwrap();
    assert_ne!(goal, pocket, "the nearest free cell is the pocket, which nobody reaches");
    // The nearest cells of the open floor to the centre (4.5, 2.5) are the four 2 m
    // straight out of the ring; ties go to the lowest index (row-major from the bottom).
    assert_eq!(s.grid.col_row(goal), (4, 0));
    let bed_cell = s.grid.cell(0, 0);
    assert!(s.field(plant).unwrap().distance(s.free_index(), bed_cell).is_some(), "people reach the goal");
    assert!(s.placement_candidates().iter().all(|&p| s.grid.cell_at(p) != Some(pocket)));
    assert_eq!(s.placement_candidates().len(), 50 - 9, "every free cell of the open floor");
}

#[test]
fn fields_built_on_first_use_give_the_same_answers() {
    let upfront = corridor();
    let lazy = corridor_with(Settings { fields: FieldBuild::OnFirstUse, ..Settings::default() });
    assert_eq!((upfront.fields_built(), lazy.fields_built()), (3, 0));
    // Regions and priors need no field.
    assert_eq!(lazy.regions, upfront.regions);
    assert_eq!(lazy.prior(None), upfront.prior(None));
    assert_eq!(lazy.fields_built(), 0);
    // One region's observation builds that region's field only.
    let pose = Pose::new(2.75, 0.75, 0.0);
    let start = lazy.start_cell(pose.position());
    assert_eq!(lazy.observe_region(&pose, start, RegionId(1)), upfront.observe_region(&pose, start, RegionId(1)));
    assert_eq!(lazy.fields_built(), 1);
    // A belief needs them all: built by several threads asking at once, each once.
    let beliefs: Vec<Belief> = std::thread::scope(|scope| {
        let asks: Vec<_> = (0..4).map(|_| scope.spawn(|| lazy.belief(&pose, None))).collect();
        asks.into_iter().map(|a| a.join().unwrap()).collect()
    });
    assert_eq!(lazy.fields_built(), 3);
    for b in beliefs {
        assert_eq!(b, upfront.belief(&pose, None));
    }
    assert_eq!(lazy.field_tolerance_m(), upfront.field_tolerance_m());
}

#[test]
fn three_regions_by_hand() {
    let s = corridor();
    assert_eq!(s.regions.len(), 3);
    let (bed, toilet, table) = (RegionId(0), RegionId(1), RegionId(2));
    // Person at x = 2.75 (column 5) facing +x. Goal cells: columns 0, 20, 10.
    // L: bed 5 cells = 2.5 m, toilet 15 cells = 7.5 m, table 5 cells = 2.5 m.
    // θ_opt 1 m ahead: bed lies behind (Δa = π), toilet and table ahead (Δa = 0).
    let pose = Pose::new(2.75, 0.75, 0.0);
    let obs = s.observe(&pose);
    let l: Vec<f64> = obs.iter().map(|o| o.unwrap().length_m).collect();
    assert!((l[0] - 2.5).abs() < 1e-6 && (l[1] - 7.5).abs() < 1e-6 && (l[2] - 2.5).abs() < 1e-6);
    assert!((obs[0].unwrap().heading_error_rad - PI).abs() < 1e-9);
    assert!(obs[1].unwrap().heading_error_rad.abs() < 1e-9);
    // Eq. 6: bed 1/3.5 · 1/(π+1), toilet 1/8.5, table 1/3.5.
    let lik = [1.0 / 3.5 / (PI + 1.0), 1.0 / 8.5, 1.0 / 3.5];

    // Eq. 7, last = bed: prior toilet 1/4, table 3/4 (bed excluded).
    // Posterior ∝ (1/4)/8.5 = 1/34 and (3/4)/3.5 = 3/14 → 14/116 = 7/58 and 51/58.
    let b = s.belief(&pose, Some(bed));
    assert_eq!(b.regions[0].probability, 0.0);
    assert!((b.regions[toilet.index()].probability - 7.0 / 58.0).abs() < 1e-6);
    assert!((b.regions[table.index()].probability - 51.0 / 58.0).abs() < 1e-6);
    assert_eq!(b.most_likely(), Some(table));

    // Eq. 4: from bed [0, 1/4, 3/4], from toilet [1, 0, 0], from table [1/2, 1/2, 0]
    // → sum [1.5, 0.75, 0.75] / 3 = [1/2, 1/4, 1/4].
    let prior = s.prior(None);
    assert!((prior[0] - 0.5).abs() < 1e-12 && (prior[1] - 0.25).abs() < 1e-12 && (prior[2] - 0.25).abs() < 1e-12);
    // Eq. 8: posterior ∝ prior · likelihood.
    let raw = [0.5 * lik[0], 0.25 * lik[1], 0.25 * lik[2]];
    let eta: f64 = raw.iter().sum();
    let b = s.belief(&pose, None);
    for i in 0..3 {
        assert!((b.regions[i].probability - raw[i] / eta).abs() < 1e-6, "region {i}");
        assert!((b.regions[i].likelihood - lik[i]).abs() < 1e-6);
    }
}

#[test]
fn placement_goes_to_the_belief_weighted_optimum() {
    let s = corridor();
    let pose = Pose::new(2.75, 0.75, 0.0);
    let b = s.belief(&pose, Some(RegionId(0)));
    // P(table at 5.25) = 51/58, P(toilet at 10.25) = 7/58: the weighted median is the
    // table; candidates sit at 0.375 + 0.75k. x = 4.875 and 5.625 are both 0.375 m from
    // the table but 5.625 is nearer the toilet; y = 0.375 and 1.125 tie: lower first.
    let t = s.place(&[(pose.position(), &b)], &[Point2::new(0.375, 0.375)]);
    let t = t[0].as_ref().unwrap();
    assert!((t.target - Point2::new(5.625, 0.375)).norm() < 1e-9, "{:?}", t.target);
    // Nobody inside 1.5 m of the person even if the belief sits on the person.
    let near = s.belief(&Pose::new(5.25, 0.75, 0.0), Some(RegionId(0)));
    let t = s.place(&[(Point2::new(5.25, 0.75), &near)], &[Point2::origin()]);
    assert!(nalgebra::distance(&t[0].as_ref().unwrap().target, &Point2::new(5.25, 0.75)) >= 1.5);
}

#[test]
fn person_inside_a_wall_is_unreachable() {
    // A 3×1 map whose middle is a wall: the person on the left end reaches no region on the right.
    let states = [CellState::Free, CellState::Occupied, CellState::Free];
    let grid = OccupancyGrid::new(3, 1, 1.0, Point2::origin(), &states, 0.0).unwrap();
    let o = SemanticObject {
        id: "t".into(),
        class: "table".into(),
        footprint: Footprint { center: Point2::new(2.5, 0.5), yaw: 0.0, width: 0.1, depth: 0.1 },
        z_range: None,
    };
    let model = InteractionModel::new(&TransitionCounts::new(), 1.0, ["table"]).unwrap();
    let s = Scenario::build(grid, vec![o], model, Settings::default()).unwrap();
    let b = s.belief(&Pose::new(0.5, 0.5, 0.0), None);
    assert!(!b.reachable);
    assert_eq!(b.regions[0].path_length_m, None);
}

/// The corridor's model with the table's row turned around: table → toilet 5, table → bed 0.
fn other_counts() -> TransitionCounts {
    let mut c = TransitionCounts::new();
    c.add("bed", "toilet", 1);
    c.add("bed", "table", 3);
    c.add("toilet", "bed", 1);
    c.add("table", "toilet", 5);
    c
}

#[test]
fn prior_tables_of_another_model_match_a_scenario_built_with_it() {
    let s = corridor();
    let other = InteractionModel::new(&other_counts(), 0.5, []).unwrap();
    let rebuilt = {
        let c = corridor();
        Scenario::build(c.grid.clone(), c.objects.clone(), other.clone(), Settings::default()).unwrap()
    };
    let priors = s.priors_for(&other);
    assert_eq!(&priors, rebuilt.priors());
    assert_ne!(&priors, s.priors());
    assert_eq!(
        priors.prior(None),
        crate::model::regional_prior_unobserved(&other, &s.regions, s.settings.prior).as_slice()
    );
    let pose = Pose::new(2.75, 0.75, 0.0);
    for last in [None, Some(RegionId(0)), Some(RegionId(2))] {
        assert_eq!(s.belief_with(&priors, &pose, last), rebuilt.belief(&pose, last));
    }
    // The goal filter started from those priors follows the rebuilt scenario's filter.
    let params = crate::filter::FilterParams::default();
    let mut a =
        crate::filter::GoalFilter::with_prior(Some(RegionId(2)), priors.prior(Some(RegionId(2))).to_vec(), params);
    let mut b = crate::filter::GoalFilter::new(&rebuilt, Some(RegionId(2)), params);
    for (k, x) in [3.25, 4.25, 5.25, 6.25].into_iter().enumerate() {
        let pose = Pose::new(x, 0.75, 0.0);
        a.update(&s, &pose, k as f64);
        b.update(&rebuilt, &pose, k as f64);
        assert_eq!(a.probabilities(), b.probabilities());
    }
    a.set_last_region_with_prior(None, priors.prior(None).to_vec());
    b.set_last_region(&rebuilt, None);
    assert_eq!(a.belief(), b.belief());
    // set_model swaps the model and its priors, keeping the fields.
    let mut swapped = corridor();
    let fields = swapped.fields_built();
    swapped.set_model(other);
    assert_eq!(swapped.priors(), rebuilt.priors());
    assert_eq!(swapped.fields_built(), fields);
}
