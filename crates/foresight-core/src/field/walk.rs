//! Following a field: the best move from a cell (integer keys, open cells without lookups),
//! prefetching, and the look-ahead walks for θ_opt, many of them in lockstep ([`Walker`]).

use super::index::{FreeIndex, Tables, NOT_FREE, OPEN_OFFSETS, TILE};
use super::storage::Stored;
use super::{DistanceField, LOCKSTEP};
use crate::grid::{Cell, OccupancyGrid};

/// cell, or its last cell if that comes first: the target of θ_opt (§8) on any path, e.g. a
/// forward A* path, the reference that [`DistanceField::lookahead_point`] is compared to.
pub fn lookahead_along(grid: &OccupancyGrid, path: &[Cell], lookahead: f64) -> Cell {
    let (mut walked, mut k) = (0.0, 0);
    while walked + 1e-9 < lookahead && k + 1 < path.len() {
        walked += nalgebra::distance(&grid.center(path[k]), &grid.center(path[k + 1]));
        k += 1;
    }
    path[k]
}

/// Hints the CPU to load the line holding entry `i` of `values` (nothing on other
/// architectures). `i` need not be in range (e.g. `NOT_FREE`): the pointer is only formed
/// and handed to the prefetch, never dereferenced, so no bounds check is spent on it.
#[inline]
pub(super) fn prefetch<T>(values: &[T], i: usize) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: a prefetch is only a hint: it has no architectural effect and cannot fault,
    // whatever the address; `wrapping_add` forms the pointer without dereferencing it.
    unsafe {
        std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(values.as_ptr().wrapping_add(i).cast())
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (values, i);
}

/// Prefetches the values of grid cell `c`'s 3 × 3 neighbourhood: the two ends of each of
/// its three rows, since the three cells of a row may straddle two cache lines or two
/// tiles, and the middle one is in the line of one of the ends. An open cell's neighbours
/// are at fixed offsets from its own number ([`OPEN_OFFSETS`]): one lookup of a number,
/// not six (walls are skipped).
#[inline]
pub(super) fn prefetch_around<T>(values: &[T], tables: Tables, width: usize, c: Cell) {
    if tables.is_open(c) {
        let own = tables.compact[c] as usize;
        for end in [-(TILE as isize) - 1, 1 - TILE as isize, -1, 1, TILE as isize - 1, TILE as isize + 1] {
            prefetch(values, own.wrapping_add_signed(end));
        }
        return;
    }
    for row in [c.wrapping_sub(width), c, c + width] {
        for end in [row.wrapping_sub(1), row.wrapping_add(1)] {
            if let Some(&j) = tables.compact.get(end).filter(|&&j| j != NOT_FREE) {
                prefetch(values, j as usize);
            }
        }
    }
}

/// [`DistanceField::best_move`] on the values of one field (`costs`: its
/// [`DistanceField::move_costs`]) from cell `c` of `here` units.
///
/// Each candidate is one integer key, `((value << KEY_FRACTION_BITS) + move cost) << 3 |
/// move index` (the value is the neighbour's [`Stored::relative`] one, which orders the
/// neighbours as their units do), and the best is their minimum: no float conversion, and
/// the running best is a conditional move, not a branch on the data (which neighbour wins
/// changes from step to step, so the float form's `total < best` was hard to predict). The smallest key is
/// the smallest total, then the first move in order, as the float comparison gave: see
/// [`move_costs`] for why the order of totals is the same.
///
/// On an open cell the eight values are read at fixed offsets from its own number, from
/// one bounds-checked slice, and none is tested for "unreachable": all eight moves are
/// legal, and a legal move from a reachable cell (the only kind a walk stands on) reaches
/// a reachable one, as the search relaxed it.
#[inline]
pub(super) fn best_move_in<T: Stored>(
    values: &[T],
    costs: [u64; 2],
    tables: Tables,
    c: Cell,
    here: u32,
) -> Option<(Cell, usize, u32)> {
    let key = |u: u32, i: usize| (((u64::from(u) << KEY_FRACTION_BITS) + costs[usize::from(i >= 4)]) << 3) | i as u64;
    let anchor = T::anchor(here);
    let mut best = u64::MAX;
    if tables.is_open(c) {
        const REACH: usize = TILE + 1;
        let own = tables.compact[c] as usize;
        let around = &values[own - REACH..=own + REACH];
        for (i, offset) in OPEN_OFFSETS.iter().enumerate() {
            let u = around[REACH.wrapping_add_signed(*offset)].relative(anchor);
            debug_assert_ne!(u, T::UNREACHABLE, "a legal move from a reachable cell");
            best = best.min(key(u, i));
        }
    } else {
        let mut mask = tables.moves[c];
        while mask != 0 {
            let i = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            let u = values[tables.compact[(c as isize + tables.deltas[i]) as usize] as usize].relative(anchor);
            if u != T::UNREACHABLE {
                best = best.min(key(u, i));
            }
        }
    }
    (best != u64::MAX).then(|| {
        let i = (best & 7) as usize;
        let relative = ((best >> 3) - costs[usize::from(i >= 4)]) >> KEY_FRACTION_BITS;
        ((c as isize + tables.deltas[i]) as Cell, i, T::absolute(relative as u32, here))
    })
}

/// Fraction bits of a move's cost in the keys of [`DistanceField::best_move`].
pub(super) const KEY_FRACTION_BITS: u32 = 20;

/// A straight and a diagonal move in stored units `2^bits` and `2^bits·√2`, as integers
/// with [`KEY_FRACTION_BITS`] fraction bits (the straight one exact, the diagonal one
/// rounded to the nearest).
///
/// Why comparing keys orders moves as the exact totals: two candidates' totals differ by
/// an integer number of units `d` (same kind of move: keys differ by `d·2^20` exactly),
/// or by `d ± 2^bits·(√2 − 1)`, which is never an integer and stays at least 0.019 unit
/// away from every integer for `bits` ≤ 12 (`bits` = 7 comes closest), while the rounded
/// cost is off by at most 2^-21 unit. So no two totals are equal unless they are
/// exactly equal, and none swap order (tested for every `bits` against the float sums).
pub(super) fn move_costs(bits: u32) -> [u64; 2] {
    let straight = 1u64 << (bits + KEY_FRACTION_BITS);
    [straight, (straight as f64 * std::f64::consts::SQRT_2).round() as u64]
}

/// The look-ahead walks of one [`DistanceField::lookahead_cells`] call.
pub(super) struct Walker<'a> {
    pub(super) tables: Tables<'a>,
    pub(super) index: &'a FreeIndex,
    pub(super) width: usize,
    /// Metres of a straight and of a diagonal move.
    pub(super) steps: [f64; 2],
    pub(super) lookahead: f64,
}

impl Walker<'_> {
    /// The walks numbered `which` (all on fields stored as `T`), [`LOCKSTEP`] at a time;
    /// each reached cell goes to `out` at the walk's number.
    pub(super) fn run<T: Stored>(&self, walks: &[(&DistanceField, Cell)], which: &[usize], out: &mut [Option<Cell>]) {
        /// One look-ahead walk in progress.
        #[derive(Clone, Copy)]
        struct Walk<'a, T> {
            number: usize,
            values: &'a [T],
            costs: [u64; 2],
            goal: Cell,
            cell: Cell,
            units: u32,
            walked_m: f64,
            reachable: bool,
            walking: bool,
        }
        let idle = Walk {
            number: 0,
            values: &[],
            costs: [0; 2],
            goal: 0,
            cell: 0,
            units: 0,
            walked_m: 0.0,
            reachable: false,
            walking: false,
        };
        let values_of = |number: usize| T::slice(&walks[number].0.storage).expect("walks are partitioned by storage");
        let groups: Vec<&[usize]> = which.chunks(LOCKSTEP).collect();
        for (g, numbers) in groups.iter().enumerate() {
            // The next group's first neighbourhoods, on their way while this group walks.
            for &number in groups.get(g + 1).copied().unwrap_or_default() {
                prefetch_around(values_of(number), self.tables, self.width, walks[number].1);
            }
            // On the stack: this runs tens of thousands of times a second.
            let mut group = [idle; LOCKSTEP];
            let len = numbers.len();
            for (w, &number) in group.iter_mut().zip(*numbers) {
                let (f, start) = walks[number];
                let values = values_of(number);
                *w = Walk { number, values, costs: f.move_costs, goal: f.goal, cell: start, ..idle };
                if let Some(units) = self.index.get(start).and_then(|i| f.units(self.index, i)) {
                    *w = Walk { units, reachable: true, walking: true, ..*w };
                }
            }
            let group = &mut group[..len];
            loop {
                let mut any = false;
                for w in group.iter_mut().filter(|w| w.walking) {
                    let step = (w.walked_m + 1e-9 < self.lookahead && w.cell != w.goal && w.units != 0)
                        .then(|| best_move_in(w.values, w.costs, self.tables, w.cell, w.units))
                        .flatten();
                    let Some((n, i, units)) = step else {
                        w.walking = false;
                        continue;
                    };
                    (w.cell, w.units) = (n, units);
                    w.walked_m += self.steps[usize::from(i >= 4)];
                    prefetch_around(w.values, self.tables, self.width, n);
                    any = true;
                }
                if !any {
                    break;
                }
            }
            for w in group.iter() {
                out[w.number] = w.reachable.then_some(w.cell);
            }
        }
    }
}
