//! Distance fields against the forward A*, and the speed-ups against their plain forms.
use super::index::*;
use super::storage::*;
use super::walk::*;
use super::*;
use crate::astar::astar;
use crate::grid::CellState;
use proptest::prelude::*;

/// Random maps for the proptests: sides in `sides`, each cell a wall with probability
/// `walls`; build them with [`random_grid`].
fn walled(sides: std::ops::Range<usize>, walls: f64) -> impl Strategy<Value = (usize, usize, Vec<bool>)> {
    (sides.clone(), sides).prop_flat_map(move |(w, h)| {
        (Just(w), Just(h), proptest::collection::vec(proptest::bool::weighted(walls), w * h))
    })
}

pub(super) fn random_grid(w: usize, h: usize, walls: &[bool]) -> OccupancyGrid {
    let states: Vec<CellState> = walls.iter().map(|&b| if b { CellState::Occupied } else { CellState::Free }).collect();
    OccupancyGrid::new(w, h, 0.05, Point2::new(-1.0, 2.0), &states, 0.0).unwrap()
}

fn path_cost(grid: &OccupancyGrid, path: &[Cell]) -> f64 {
    path.windows(2)
        .map(|w| {
            let step = grid.neighbors(w[0]).find(|(n, _)| *n == w[1]);
            step.expect("consecutive path cells must be legal moves").1
        })
        .sum()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(100))]
    /// A field from several goals holds the distance to the nearest one (min of A*
    /// costs), and following it ends on one of them.
    #[test]
    fn multi_source_field_is_the_min_over_goals(
        (w, h, walls) in walled(3..20, 0.3),
        goals in proptest::collection::vec(0usize..10_000, 1..4),
        start in 0usize..10_000,
    ) {
        let grid = random_grid(w, h, &walls);
        let free: Vec<Cell> = grid.free_cells().collect();
        prop_assume!(free.len() >= 2);
        let index = FreeIndex::new(&grid);
        let goals: Vec<Cell> = goals.iter().map(|g| free[g % free.len()]).collect();
        let start = free[start % free.len()];
        let field = DistanceField::compute_from(&grid, &index, &goals);
        let reference = goals.iter().filter_map(|&g| astar(&grid, start, g).map(|r| r.0)).fold(None, |m: Option<f64>, d| Some(m.map_or(d, |m| m.min(d))));
        match (field.distance(&index, start), reference) {
            (None, None) => {}
            (Some(d), Some(r)) => {
                prop_assert!((d - r).abs() <= field.tolerance_m() + 1e-9, "field {d} vs min A* {r}");
                let path = field.path(&grid, &index, start).unwrap();
                prop_assert!(goals.contains(path.last().unwrap()));
            }
            (f, r) => prop_assert!(false, "field {:?} vs A* {:?}", f, r),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(100))]
    /// The lockstep walks of many fields end where each field's own walk ends, also
    /// for unreachable goals and more fields than one lockstep group.
    #[test]
    fn lockstep_walks_match_single_walks(
        (w, h, walls) in walled(3..40, 0.3),
        goals in proptest::collection::vec(0usize..10_000, 1..(2 * LOCKSTEP + 3)),
        starts in proptest::collection::vec(0usize..10_000, 1..4),
        lookahead in 0.0f64..1.5,
    ) {
        let grid = random_grid(w, h, &walls);
        let free: Vec<Cell> = grid.free_cells().collect();
        prop_assume!(!free.is_empty());
        let index = FreeIndex::new(&grid);
        let fields: Vec<DistanceField> =
            goals.iter().map(|g| DistanceField::compute(&grid, &index, free[g % free.len()])).collect();
        // Walks of several fields from one start and of one field from several starts.
        let walks: Vec<(&DistanceField, Cell)> = fields
            .iter()
            .enumerate()
            .map(|(k, f)| (f, free[starts[k % starts.len()] % free.len()]))
            .collect();
        let batch = DistanceField::lookahead_cells(&walks, &grid, &index, lookahead);
        for (&(f, start), cell) in walks.iter().zip(batch) {
            prop_assert_eq!(cell.map(|c| grid.center(c)), f.lookahead_point(&grid, &index, start, lookahead));
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    /// The look-ahead walk (its own tight loop) ends where following the field's
    /// shortest path ([`DistanceField::path`]) for the same distance ends, on walled
    /// maps and on nearly open ones (where most steps read an open cell), for fields of
    /// one goal and of several (where a walk must stop at whichever goal it reaches
    /// first, not only at the field's first).
    #[test]
    fn lookahead_point_follows_the_path(
        (w, h, walls) in prop_oneof![walled(3..40, 0.25), walled(20..60, 0.01)],
        picks in proptest::collection::vec((0usize..10_000, proptest::collection::vec(0usize..10_000, 1..4)), 4),
        lookahead in 0.0f64..3.0,
    ) {
        let grid = random_grid(w, h, &walls);
        let free: Vec<Cell> = grid.free_cells().collect();
        prop_assume!(!free.is_empty());
        let index = FreeIndex::new(&grid);
        for (s, goals) in picks {
            let start = free[s % free.len()];
            let goals: Vec<Cell> = goals.iter().map(|g| free[g % free.len()]).collect();
            let field = DistanceField::compute_from(&grid, &index, &goals);
            let expected =
                field.path(&grid, &index, start).map(|path| grid.center(lookahead_along(&grid, &path, lookahead)));
            prop_assert_eq!(field.lookahead_point(&grid, &index, start, lookahead), expected);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    /// Field value == A* cost for random start/goal pairs on random maps, and
    /// following the field reproduces a path of exactly that cost.
    #[test]
    fn field_matches_astar(
        (w, h, walls) in walled(3..24, 0.3),
        picks in proptest::collection::vec((0usize..10_000, 0usize..10_000), 4),
    ) {
        let grid = random_grid(w, h, &walls);
        let free: Vec<Cell> = grid.free_cells().collect();
        prop_assume!(free.len() >= 2);
        let index = FreeIndex::new(&grid);
        for (a, b) in picks {
            let (start, goal) = (free[a % free.len()], free[b % free.len()]);
            let field = DistanceField::compute(&grid, &index, goal);
            let reference = astar(&grid, start, goal);
            match (field.distance(&index, start), reference) {
                (None, None) => {}
                (Some(d), Some((cost, _))) => {
                    // Stored lengths are rounded to half a unit (module docs).
                    let tol = field.tolerance_m() + 1e-9;
                    prop_assert!(field.tolerance_m() <= grid.resolution() / 16.0);
                    prop_assert!((d - cost).abs() <= tol, "field {d} vs A* {cost}");
                    let path = field.path(&grid, &index, start).unwrap();
                    prop_assert_eq!(*path.first().unwrap(), start);
                    prop_assert_eq!(*path.last().unwrap(), goal);
                    // A followed path overshoots by at most 2·tolerance per step.
                    let followed = path_cost(&grid, &path);
                    let steps = (path.len() - 1) as f64;
                    prop_assert!(followed >= cost - 1e-9 && followed <= cost + 2.0 * steps * tol,
                        "followed {followed} vs A* {cost}");
                }
                (f, r) => prop_assert!(false, "field {:?} vs A* {:?}", f, r.map(|x| x.0)),
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]
    /// The same on long thin maps whose fields need the coarsest units (K = 8 or 16,
    /// 3.1 or 1.6 mm at 0.05 m), where rounding is largest: within half a unit of A*.
    #[test]
    fn coarse_fields_match_astar(
        walls in proptest::collection::vec(proptest::bool::weighted(0.3), 4200 * 3),
        picks in proptest::collection::vec((0usize..100_000, 0usize..100_000), 3),
    ) {
        // The middle row stays free: one connected map, longest path ≈ 4200 cells.
        let walls: Vec<bool> = walls.iter().enumerate().map(|(i, &w)| w && i / 4200 != 1).collect();
        let grid = random_grid(4200, 3, &walls);
        let free: Vec<Cell> = grid.free_cells().collect();
        let index = FreeIndex::new(&grid);
        for (a, b) in picks {
            let (start, goal) = (free[a % free.len()], free[b % free.len()]);
            let field = DistanceField::compute(&grid, &index, goal);
            prop_assert!(field.tolerance_m() >= 0.05 / 32.0, "coarse units expected");
            match (field.distance(&index, start), astar(&grid, start, goal)) {
                (None, None) => {}
                (Some(d), Some((cost, _))) => {
                    prop_assert!((d - cost).abs() <= field.tolerance_m() + 1e-9, "field {d} vs A* {cost}");
                }
                (f, r) => prop_assert!(false, "field {:?} vs A* {:?}", f, r.map(|x| x.0)),
            }
        }
    }
}

#[test]
fn free_cells_are_numbered_tile_by_tile_once_each() {
    // 37 × 21 cells: partial tiles on both edges. Every cell appears once, the first
    // tile's 16 × 16 cells come first, and the index is a bijection on the free cells.
    let (w, h) = (37, 21);
    let order: Vec<Cell> = tiled_order(w, h).collect();
    let mut seen = order.clone();
    seen.sort_unstable();
    assert_eq!(seen, (0..w * h).collect::<Vec<_>>());
    assert_eq!(order[16], w, "the 17th cell is the first tile's second row");
    assert_eq!(order[TILE * TILE], TILE, "then the second tile of the first tile row");
    let walls: Vec<bool> = (0..w * h).map(|c| c % 7 == 3).collect();
    let grid = random_grid(w, h, &walls);
    let index = FreeIndex::new(&grid);
    assert_eq!(index.free_count(), grid.free_cells().count());
    for (i, &c) in index.cells.iter().enumerate() {
        assert_eq!(index.get(c as usize), Some(i));
    }
    assert!(grid.free_cells().all(|c| index.get(c).is_some()));
    assert!((0..w * h).filter(|&c| !grid.is_free(c)).all(|c| index.get(c).is_none()));
}

/// The neighbour [`DistanceField::next_step`] must pick, computed independently: the
/// grid's own legal moves and [`DistanceField::distance`] in metres, compared as floats.
pub(super) fn reference_next_step(grid: &OccupancyGrid, index: &FreeIndex, f: &DistanceField, c: Cell) -> Option<Cell> {
    if f.distance(index, c)? == 0.0 {
        return None;
    }
    let mut best: Option<(f64, Cell)> = None;
    for (n, cost) in grid.neighbors(c) {
        let Some(d) = f.distance(index, n) else { continue };
        if best.is_none_or(|(b, _)| cost + d < b) {
            best = Some((cost + d, n));
        }
    }
    best.map(|(_, n)| n)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(40))]
    /// Every free cell's step, on maps with few walls (mostly open cells, which take
    /// the fixed-offset path) and many (which take the per-neighbour one).
    #[test]
    fn next_step_is_the_cheapest_neighbour_first_in_move_order(
        (w, h, walls) in prop_oneof![walled(20..60, 0.01), walled(3..30, 0.3)],
        goals in proptest::collection::vec(0usize..10_000, 1..3),
    ) {
        let grid = random_grid(w, h, &walls);
        let free: Vec<Cell> = grid.free_cells().collect();
        prop_assume!(!free.is_empty());
        let index = FreeIndex::new(&grid);
        for g in goals {
            let field = DistanceField::compute(&grid, &index, free[g % free.len()]);
            for &c in &free {
                prop_assert_eq!(field.next_step(&index, c), reference_next_step(&grid, &index, &field, c));
            }
        }
    }
}

#[test]
fn move_keys_order_moves_as_their_exact_totals() {
    // Totals u + 2^bits (straight) or u + 2^bits·√2 (diagonal), for stored units u
    // around every offset where a straight and a diagonal total come closest.
    for bits in 0..=MAX_SCALE_BITS {
        let costs = move_costs(bits);
        let k = f64::from(1u32 << bits);
        let key = |u: u64, diagonal: bool| (u << KEY_FRACTION_BITS) + costs[usize::from(diagonal)];
        let exact = |u: u64, diagonal: bool| u as f64 + if diagonal { k * std::f64::consts::SQRT_2 } else { k };
        let gap = (k * (std::f64::consts::SQRT_2 - 1.0)).floor() as u64;
        for base in [0u64, 1_000, 65_000, 4_000_000_000] {
            for ua in base..base + gap + 3 {
                for ub in base..base + gap + 3 {
                    for (da, db) in [(false, true), (true, false), (false, false), (true, true)] {
                        let (ka, kb) = (key(ua, da), key(ub, db));
                        let (ea, eb) = (exact(ua, da), exact(ub, db));
                        assert_eq!(ka < kb, ea < eb, "bits {bits}: {ua}/{da} vs {ub}/{db}");
                        assert_eq!(ka == kb, ua == ub && da == db, "bits {bits}: {ua}/{da} vs {ub}/{db}");
                    }
                }
            }
        }
    }
}

#[test]
fn open_cells_are_those_whose_neighbours_sit_at_fixed_offsets() {
    // 40 × 40, all free: inside a tile, away from its edges, a cell is open; on a
    // tile's edge its neighbour across is in another tile, on the map's edge it has
    // fewer than eight moves.
    let at = |col: usize, row: usize| row * 40 + col;
    let grid = random_grid(40, 40, &[false; 1600]);
    let index = FreeIndex::new(&grid);
    let open = |c| index.tables().is_open(c);
    assert!(open(at(5, 5)) && open(at(20, 20)) && open(at(1, 1)) && open(at(14, 14)));
    assert!(!open(at(15, 5)) && !open(at(16, 5)) && !open(at(5, 15)) && !open(at(0, 5)) && !open(at(5, 0)));
    // A wall at (7, 5) takes a number out of the first tile's row 5: from (5, 5) the
    // row above is one number nearer than 16 (not open); rows 8 to 10 are all shifted
    // alike, so (5, 9) still is.
    let mut walls = vec![false; 1600];
    walls[at(7, 5)] = true;
    let grid = random_grid(40, 40, &walls);
    let index = FreeIndex::new(&grid);
    let open = |c| index.tables().is_open(c);
    assert!(!open(at(5, 5)) && !open(at(6, 6)) && open(at(5, 9)) && open(at(5, 2)));
    assert!(!open(at(7, 5)), "a wall is never open");
}

#[test]
fn corridor_distance_and_lookahead() {
    // A 1-cell-high corridor of 10 cells at 1 m: distance is the cell count.
    let grid = random_grid(10, 1, &[false; 10]);
    let index = FreeIndex::new(&grid);
    let field = DistanceField::compute(&grid, &index, 9);
    assert!((field.distance(&index, 0).unwrap() - 9.0 * 0.05).abs() < 1e-6);
    let p = field.lookahead_point(&grid, &index, 0, 0.2).unwrap();
    assert!((p - grid.center(4)).norm() < 1e-9, "0.2 m = 4 cells of 0.05 m");
    let p = field.lookahead_point(&grid, &index, 7, 1.0).unwrap();
    assert!((p - grid.center(9)).norm() < 1e-9, "the goal comes first");
}

#[test]
fn storage_is_narrow_with_the_finest_unit_that_fits() {
    // A 10-cell corridor: longest path 9 cells fits u16 at the finest scale, 2^12.
    let grid = random_grid(10, 1, &[false; 10]);
    let index = FreeIndex::new(&grid);
    let field = DistanceField::compute(&grid, &index, 0);
    assert!(!field.is_wide());
    assert_eq!(field.heap_bytes(), 10 * 2);
    assert!((field.tolerance_m() - 0.05 / 4096.0 / 2.0).abs() < 1e-15);
}

#[test]
fn rounded_is_round_without_the_call() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
    let mut xs = vec![0.0, 0.5, 1.5, 2.5, 0.49999999999999994, 1.0 - f64::EPSILON / 2.0, 4_503_599_627_370_495.5];
    xs.extend((0..20_000).map(|i| f64::from(i) / 8.0));
    xs.extend((0..20_000).map(|_| rng.random_range(0.0..70_000.0)));
    xs.extend((0..2_000).map(|_| rng.random_range(0.0..4.0e15)));
    for x in xs {
        assert_eq!(rounded(x), x.round() as u64, "{x:e}");
    }
}

#[test]
fn one_batch_walks_wide_narrow_and_byte_fields_alike() {
    // A 9000 × 3 corridor: fields whose goal is at an end need 32 bits, the one in the
    // middle fits 16 at K = 8 (bytes), the one of goals every 1,500 cells at K = 64
    // (16 bits); the middle row is mostly open cells.
    let (w, h) = (9000, 3);
    let grid = random_grid(w, h, &vec![false; w * h]);
    let index = FreeIndex::new(&grid);
    let spread: Vec<Cell> = (0..6).map(|k| w + 750 + 1500 * k).collect();
    let mut fields: Vec<DistanceField> =
        [w, w + 4500, 2 * w - 1].iter().map(|&g| DistanceField::compute(&grid, &index, g)).collect();
    fields.push(DistanceField::compute_from(&grid, &index, &spread));
    assert_eq!(fields.iter().map(DistanceField::is_wide).collect::<Vec<_>>(), [true, false, true, false]);
    assert_eq!(fields.iter().map(DistanceField::is_byte).collect::<Vec<_>>(), [false, true, false, false]);
    let starts = [w + 10, 2 * w + 3000, 4499, w + 8990];
    let walks: Vec<(&DistanceField, Cell)> = starts.iter().flat_map(|&s| fields.iter().map(move |f| (f, s))).collect();
    for lookahead in [0.3, 1.0] {
        let batch = DistanceField::lookahead_cells(&walks, &grid, &index, lookahead);
        for (&(f, start), cell) in walks.iter().zip(batch) {
            let path = f.path(&grid, &index, start).expect("reachable");
            assert_eq!(cell, Some(lookahead_along(&grid, &path, lookahead)), "start {start}, goal {}", f.goal());
        }
    }
}

#[test]
fn long_fields_fall_back_to_wide_storage_instead_of_wrapping() {
    // 9000 cells in a row: 8999 cells > 65534 / 8, so u16 cannot hold it at K ≥ 8.
    let n = 9000;
    let grid = random_grid(n, 1, &vec![false; n]);
    let index = FreeIndex::new(&grid);
    let field = DistanceField::compute(&grid, &index, 0);
    assert!(field.is_wide());
    assert_eq!(field.heap_bytes(), n * 4);
    let far = field.distance(&index, n - 1).unwrap();
    assert!((far - (n - 1) as f64 * 0.05).abs() <= field.tolerance_m() + 1e-9);
    // 8000 cells fit u16 at K = 8.
    let grid = random_grid(8000, 1, &vec![false; 8000]);
    let index = FreeIndex::new(&grid);
    let field = DistanceField::compute(&grid, &index, 0);
    assert!(!field.is_wide());
    assert!((field.tolerance_m() - 0.05 / 16.0).abs() < 1e-12);
    assert!((field.distance(&index, 7999).unwrap() - 7999.0 * 0.05).abs() <= field.tolerance_m() + 1e-9);
}

#[test]
fn search_numbers_are_distinct_and_moves_land_on_the_neighbour() {
    // Odd sizes: partial blocks on the right and top edges.
    let (w, h) = (37, 21);
    let walls: Vec<bool> = (0..w * h).map(|c| c % 9 == 4).collect();
    let grid = random_grid(w, h, &walls);
    let index = FreeIndex::new(&grid);
    let layout = &index.search;
    let mut ids: Vec<usize> = (0..w * h).map(|c| layout.id(c)).collect();
    ids.sort_unstable();
    ids.dedup();
    assert_eq!(ids.len(), w * h);
    assert!(ids.iter().all(|&i| i < layout.len));
    for c in 0..w * h {
        let id = layout.id(c);
        assert_eq!(layout.moves[id], index.moves[c], "cell {c}");
        let legal = (0..8).filter(|i| index.moves[c] >> i & 1 == 1);
        for (n, i) in legal.map(|i| ((c as isize + index.deltas[i]) as usize, i)) {
            assert_eq!((id as isize + layout.deltas[id % 8][i]) as usize, layout.id(n), "cell {c} move {i}");
        }
    }
    for (i, &c) in index.cells.iter().enumerate() {
        assert_eq!(layout.of_free[i] as usize, layout.id(c as usize));
    }
}

#[test]
fn a_reused_search_memory_gives_what_a_fresh_one_gives() {
    // The search's memory is kept per thread and left at ∞ by each search: a second
    // grid of the same size, with walls where the first had free cells and the other
    // way round, must get the fields a fresh thread computes.
    let (w, h) = (23, 17);
    let walls_a: Vec<bool> = (0..w * h).map(|c| c % 5 == 1 || c % 11 == 4).collect();
    let walls_b: Vec<bool> = (0..w * h).map(|c| c % 7 == 2 || (c % 5 == 3 && c % 3 != 0)).collect();
    let (grid_a, grid_b) = (random_grid(w, h, &walls_a), random_grid(w, h, &walls_b));
    let (index_a, index_b) = (FreeIndex::new(&grid_a), FreeIndex::new(&grid_b));
    let goal_a = grid_a.free_cells().next().unwrap();
    let goals_b: Vec<Cell> = grid_b.free_cells().step_by(37).collect();
    let values = |f: &DistanceField, index: &FreeIndex, grid: &OccupancyGrid| -> Vec<Option<f64>> {
        grid.free_cells().map(|c| f.distance(index, c)).collect()
    };
    let fresh: Vec<Vec<Option<f64>>> = std::thread::scope(|s| {
        s.spawn(|| {
            goals_b.iter().map(|&g| values(&DistanceField::compute(&grid_b, &index_b, g), &index_b, &grid_b)).collect()
        })
        .join()
        .unwrap()
    });
    DistanceField::compute(&grid_a, &index_a, goal_a);
    for (&g, expected) in goals_b.iter().zip(&fresh) {
        assert_eq!(&values(&DistanceField::compute(&grid_b, &index_b, g), &index_b, &grid_b), expected);
    }
}

#[test]
fn walls_make_cells_unreachable() {
    let grid = random_grid(3, 1, &[false, true, false]);
    let index = FreeIndex::new(&grid);
    let field = DistanceField::compute(&grid, &index, 2);
    assert_eq!(field.distance(&index, 0), None);
    assert_eq!(field.distance(&index, 1), None);
}
