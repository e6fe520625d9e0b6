//! Every stored length against exact arithmetic: a textbook Dijkstra over path lengths
//! `straight + diagonal·√2` compared without floats, rounded as the storage must round
//! them, on random, irregular and long maps, in each of the three storages.
use super::index::*;
use super::storage::*;
use super::tests::{random_grid, reference_next_step};
use super::*;
use crate::grid::CellState;

/// A path length `straight + diagonal·√2` in cells, compared exactly: no float anywhere.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Exact {
    straight: u64,
    diagonal: u64,
}

impl Exact {
    /// The sign of `a + b·√2` for integers `a`, `b`, decided on squares.
    fn sign(a: i128, b: i128) -> std::cmp::Ordering {
        use std::cmp::Ordering::*;
        match (a.cmp(&0), b.cmp(&0)) {
            (Equal, o) | (o, Equal) => o,
            (Greater, Greater) => Greater,
            (Less, Less) => Less,
            // Opposite signs: |a| against |b|·√2.
            (Greater, Less) => (a * a).cmp(&(2 * b * b)),
            (Less, Greater) => (2 * b * b).cmp(&(a * a)),
        }
    }

    /// The length in units of `1 / 2^bits` cells, rounded to the nearest (halves up, as
    /// [`rounded`]; a half is never hit, √2 being irrational): `k·s + round(k·d·√2)`,
    /// where `round(x) = ⌊(⌊2x⌋ + 1) / 2⌋` and `⌊2x⌋ = isqrt(8·k²·d²)`.
    fn units(self, bits: u32) -> u64 {
        let k = 1u128 << bits;
        let d = u128::from(self.diagonal);
        let twice = (8 * k * k * d * d).isqrt();
        (k * u128::from(self.straight) + twice.div_ceil(2)) as u64
    }
}

impl Ord for Exact {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        Exact::sign(self.straight as i128 - other.straight as i128, self.diagonal as i128 - other.diagonal as i128)
    }
}

impl PartialOrd for Exact {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

/// Every free cell's exact shortest length to the nearest of `sources` (by free index),
/// from a textbook Dijkstra with a binary heap over the grid's own moves
/// ([`OccupancyGrid::neighbors`]), in exact arithmetic.
fn exact_lengths(grid: &OccupancyGrid, index: &FreeIndex, sources: &[Cell]) -> Vec<Option<Exact>> {
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;
    let mut best: Vec<Option<Exact>> = vec![None; grid.len()];
    let mut heap = BinaryHeap::new();
    for &g in sources {
        best[g] = Some(Exact { straight: 0, diagonal: 0 });
        heap.push(Reverse((Exact { straight: 0, diagonal: 0 }, g)));
    }
    while let Some(Reverse((e, c))) = heap.pop() {
        if best[c] != Some(e) {
            continue;
        }
        for (n, cost) in grid.neighbors(c) {
            let diagonal = cost > grid.resolution() * 1.2;
            let next = if diagonal {
                Exact { diagonal: e.diagonal + 1, ..e }
            } else {
                Exact { straight: e.straight + 1, ..e }
            };
            if best[n].is_none_or(|b| next < b) {
                best[n] = Some(next);
                heap.push(Reverse((next, n)));
            }
        }
    }
    index.cells.iter().map(|&c| best[c as usize]).collect()
}

/// The stored field a search must give, from exact lengths: the finest `2^bits` of
/// [`MIN_SCALE_BITS`]..=[`MAX_SCALE_BITS`] at which the longest rounds below
/// `u16::MAX` (else 32-bit storage), and each length rounded in those units.
fn expected_units(lengths: &[Option<Exact>]) -> (bool, u32, Vec<Option<u64>>) {
    let longest = lengths.iter().flatten().max().copied().unwrap_or(Exact { straight: 0, diagonal: 0 });
    let narrow = (MIN_SCALE_BITS..=MAX_SCALE_BITS).rev().find(|&b| longest.units(b) < u64::from(NARROW_UNREACHABLE));
    let (wide, bits) = match narrow {
        Some(b) => (false, b),
        None => (true, (0..=MAX_SCALE_BITS).rev().find(|&b| longest.units(b) < u64::from(WIDE_UNREACHABLE)).unwrap()),
    };
    (wide, bits, lengths.iter().map(|l| l.map(|l| l.units(bits))).collect())
}

/// Asserts that the field of `sources` stores exactly [`expected_units`] of the exact
/// lengths: the same storage, the same unit, every value digit for digit; bytes only where
/// the unit is `resolution / 16` or coarser, and then unless they would take more room
/// than 16 bits. Returns the field.
fn assert_field_is_exact(grid: &OccupancyGrid, index: &FreeIndex, sources: &[Cell]) -> DistanceField {
    let field = DistanceField::compute_from(grid, index, sources);
    let (wide, bits, expected) = expected_units(&exact_lengths(grid, index, sources));
    assert_eq!(field.is_wide(), wide, "storage, sources {sources:?}");
    assert!(!field.is_byte() || (!wide && bits <= 4), "byte storage, sources {sources:?}");
    assert!(field.heap_bytes() <= if wide { 4 } else { 2 } * index.free_count(), "sources {sources:?}");
    assert_eq!(field.unit_m, grid.resolution() / f64::from(1u32 << bits), "unit, sources {sources:?}");
    for (i, e) in expected.iter().enumerate() {
        assert_eq!(field.units(index, i).map(u64::from), *e, "free cell {i} ({}), sources {sources:?}", index.cells[i]);
    }
    field
}

#[test]
fn exact_units_round_to_the_nearest() {
    // 3 + 2·√2 = 5.828427…; ·16 = 93.2548…; ·4096 = 23873.24…
    let e = Exact { straight: 3, diagonal: 2 };
    assert_eq!(e.units(0), 6);
    assert_eq!(e.units(4), 93);
    assert_eq!(e.units(12), (5.828_427_124_746_19_f64 * 4096.0).round() as u64);
    assert_eq!(Exact { straight: 7, diagonal: 0 }.units(3), 56);
    assert!(Exact { straight: 3, diagonal: 0 } > Exact { straight: 0, diagonal: 2 });
    assert!(Exact { straight: 1, diagonal: 2 } < Exact { straight: 4, diagonal: 0 });
}

/// A map with what the random ones lack: rooms with doorways one and two cells wide, a
/// wall at 45° and one at a shallow slope (staircases of corner cuts), round pillars, a
/// free border ring, and an enclosed pocket that no goal reaches.
fn irregular_grid(w: usize, h: usize) -> OccupancyGrid {
    let wall = |x: usize, y: usize| -> bool {
        let (fx, fy) = (x as f64, y as f64);
        let room_walls = (x.is_multiple_of(37) && y % 23 > 2) || (y.is_multiple_of(29) && x % 41 > 3 && x % 41 < 39);
        let diagonal = x + 5 == y + w / 3 && y % 31 > 4;
        let shallow = (fy - 0.37 * fx - h as f64 / 2.0).abs() < 0.6 && x % 17 > 2;
        let pillar = ((fx - 0.7 * w as f64).powi(2) + (fy - 0.3 * h as f64).powi(2)).sqrt() < 6.5
            || ((fx - 0.25 * w as f64).powi(2) + (fy - 0.75 * h as f64).powi(2)).sqrt() < 3.2;
        let pocket_ring = {
            let r = ((fx - 0.5 * w as f64).powi(2) + (fy - 0.5 * h as f64).powi(2)).sqrt();
            (4.0..5.5).contains(&r)
        };
        let border = x == 0 || y == 0 || x == w - 1 || y == h - 1;
        !border && (room_walls || diagonal || shallow || pillar || pocket_ring)
    };
    let state = |x, y| if wall(x, y) { CellState::Occupied } else { CellState::Free };
    OccupancyGrid::from_fn(w, h, 0.05, Point2::new(-1.0, 2.0), 0.0, state).unwrap()
}

#[test]
fn fields_store_the_exactly_rounded_lengths_on_irregular_maps() {
    for (w, h) in [(211, 157), (64, 300)] {
        let grid = irregular_grid(w, h);
        let index = FreeIndex::new(&grid);
        let free: Vec<Cell> = grid.free_cells().collect();
        let pocket = grid.cell_at(grid.center(h / 2 * w + w / 2)).unwrap();
        assert!(grid.is_free(pocket), "the pocket's centre is free");
        for sources in
            [vec![free[0]], vec![free[free.len() / 2]], vec![free[7], free[free.len() - 3], free[999]], vec![pocket]]
        {
            assert_field_is_exact(&grid, &index, &sources);
        }
    }
}

/// The irregular map stretched to 2,400 cells (120 m at 0.05 m), with a sealed room: its
/// fields' unit is `resolution / 16`, so they are stored in bytes; its one-cell walls and
/// the rims of the pocket and the room give blocks that must be listed in full (cells on
/// either side of a wall whose paths part far back, cells of which only some are
/// reachable), and the room blocks no cell of which is reachable.
#[test]
fn byte_fields_store_the_exactly_rounded_lengths_and_walk_as_the_lengths_say() {
    let (w, h) = (2400, 64);
    let irregular = irregular_grid(w, h);
    let room = |x: usize, y: usize| (1000..1040).contains(&x) && (20..50).contains(&y);
    let rim = |x: usize, y: usize| room(x, y) && !room(x - 1, y - 1) || room(x, y) && !room(x + 1, y + 1);
    let grid = OccupancyGrid::from_fn(w, h, 0.05, Point2::new(-1.0, 2.0), 0.0, |x, y| {
        if irregular.is_free(y * w + x) && !rim(x, y) {
            CellState::Free
        } else {
            CellState::Occupied
        }
    })
    .unwrap();
    let index = FreeIndex::new(&grid);
    let free: Vec<Cell> = grid.free_cells().collect();
    let fields: Vec<DistanceField> = [vec![free[0]], vec![free[free.len() - 5]]]
        .iter()
        .map(|sources| assert_field_is_exact(&grid, &index, sources))
        .collect();
    let (mut listed, mut unreachable) = (0, 0);
    for field in &fields {
        let Storage::Byte(bytes) = &field.storage else { panic!("a byte field expected") };
        listed = bytes.listed_blocks();
        assert!(listed > 0, "thin walls and rims make listed blocks");
        unreachable = (0..free.len()).filter(|&i| field.units(&index, i).is_none()).count();
        assert!(unreachable > 900, "the sealed room (38 × 28 cells inside) is unreachable: {unreachable} cells");
        // A byte a free cell, two a block, and a listed block's 64 high bytes and number.
        assert_eq!(field.heap_bytes(), free.len() + 2 * index.blocks + 68 * listed);
        assert!(field.heap_bytes() < 2 * free.len(), "less than the 16-bit storage");
    }
    eprintln!("{} free cells, {} blocks, {listed} listed, {unreachable} unreachable", free.len(), index.blocks);
    // Every step against the neighbours' lengths read in full (`reference_next_step`).
    for field in &fields {
        for &c in &free {
            assert_eq!(field.next_step(&index, c), reference_next_step(&grid, &index, field, c), "cell {c}");
        }
    }
    // Lockstep walks against following the path.
    let walks: Vec<(&DistanceField, Cell)> = (0..60)
        .flat_map(|k| fields.iter().map(move |f| (f, k * 997)))
        .map(|(f, k)| (f, free[k % free.len()]))
        .collect();
    for lookahead in [0.4, 2.0, 30.0] {
        let batch = DistanceField::lookahead_cells(&walks, &grid, &index, lookahead);
        for (&(f, start), cell) in walks.iter().zip(batch) {
            let expected = f.path(&grid, &index, start).map(|path| lookahead_along(&grid, &path, lookahead));
            assert_eq!(cell, expected, "start {start}, goal {}", f.goal());
        }
    }
}

/// A serpentine of one-cell walls two cells apart, each open at alternate ends: the cells
/// either side of a wall are twenty cells apart along the path, so nearly every block spans
/// more than 256 units and would be listed. The bytes would take more room than 16 bits,
/// so the field keeps 16 bits, with the same values.
#[test]
fn a_map_of_thin_walls_keeps_16_bits_when_bytes_would_take_more() {
    let (w, h) = (800, 10);
    let wall = |x: usize, y: usize| x % 2 == 1 && y != if x % 4 == 1 { 0 } else { h - 1 };
    let grid = OccupancyGrid::from_fn(w, h, 0.05, Point2::new(0.0, 0.0), 0.0, |x, y| {
        if wall(x, y) {
            CellState::Occupied
        } else {
            CellState::Free
        }
    })
    .unwrap();
    let index = FreeIndex::new(&grid);
    let field = assert_field_is_exact(&grid, &index, &[0]);
    assert!(field.tolerance_m() >= 0.05 / 32.0, "a unit of resolution/16 or coarser: bytes were possible");
    assert!(!field.is_byte() && !field.is_wide());
    assert_eq!(field.heap_bytes(), 2 * index.free_count());
}

#[test]
fn blocks_are_eight_cells_square_numbered_in_free_order() {
    let (w, h) = (37, 21);
    let walls: Vec<bool> = (0..w * h).map(|c| c % 7 == 3).collect();
    let grid = random_grid(w, h, &walls);
    let index = FreeIndex::new(&grid);
    let block = |c: usize| (c / w / BLOCK, c % w / BLOCK);
    let mut first_seen = Vec::new();
    for (i, &c) in index.cells.iter().enumerate() {
        let b = index.block_of_free[i] as usize;
        if b == first_seen.len() {
            first_seen.push(block(c as usize));
        }
        assert_eq!(first_seen[b], block(c as usize), "free cell {i}");
    }
    assert_eq!(index.blocks, first_seen.len());
    assert_eq!(index.blocks, 5 * 3, "37 × 21 cells: 5 × 3 blocks, each with a free cell");
}

#[test]
fn fields_store_the_exactly_rounded_lengths_on_random_maps() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    for (w, h, p) in [(3, 3, 0.2), (37, 21, 0.3), (120, 80, 0.1), (200, 200, 0.35), (60, 60, 0.02), (500, 4, 0.2)] {
        let walls: Vec<bool> = (0..w * h).map(|_| rng.random_bool(p)).collect();
        let grid = random_grid(w, h, &walls);
        let index = FreeIndex::new(&grid);
        let free: Vec<Cell> = grid.free_cells().collect();
        for n in [1, 1, 3] {
            let sources: Vec<Cell> = (0..n).map(|_| free[rng.random_range(0..free.len())]).collect();
            assert_field_is_exact(&grid, &index, &sources);
        }
    }
}

#[test]
fn fields_store_the_exactly_rounded_lengths_at_the_coarsest_units() {
    // Long maps whose longest path is close to where 16 bits stop sufficing at K = 8
    // (65534.5 / 8 = 8191.81 cells): straight, staircase (diagonal moves) and a
    // diagonal band; and corridors just past it (32-bit storage).
    for n in [8190, 8192, 8193, 8194, 9000] {
        let grid = random_grid(n, 1, &vec![false; n]);
        let index = FreeIndex::new(&grid);
        // A longest path of up to 8,191 cells fits 16 bits at K = 8, and so bytes (a
        // corridor lists no block).
        assert_eq!(assert_field_is_exact(&grid, &index, &[0]).is_byte(), n <= 8192);
        assert!(assert_field_is_exact(&grid, &index, &[n / 3]).is_byte());
    }
    // A band three cells wide along a triangle wave of slope 1, `w` columns: a path of
    // about `w` diagonal moves, ≈ 8192 cells for `w` ≈ 5792.
    for w in [5786usize, 5790, 5792, 5794, 5800] {
        let h = 46;
        let wave = |x: usize| 2 + 40 - (x % 80).abs_diff(40);
        let walls: Vec<bool> = (0..w * h).map(|c| (c / w).abs_diff(wave(c % w)) > 1).collect();
        let grid = random_grid(w, h, &walls);
        let index = FreeIndex::new(&grid);
        assert_field_is_exact(&grid, &index, &[grid.free_cells().next().unwrap()]);
    }
    // The coarse test map: three rows, the middle one free.
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let walls: Vec<bool> = (0..4200 * 3).map(|i| rng.random_bool(0.3) && i / 4200 != 1).collect();
    let grid = random_grid(4200, 3, &walls);
    let index = FreeIndex::new(&grid);
    assert_field_is_exact(&grid, &index, &[grid.free_cells().next().unwrap()]);
}
