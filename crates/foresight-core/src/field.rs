//! Distance fields: one reverse Dijkstra search per region goal cell, computed once on the
//! static map, so that path length L and heading θ_opt (Eq. 6) become lookups (§4, §8).
//!
//! The grid graph is undirected (every move costs the same both ways and the corner rule
//! is symmetric), so the distance *to* the goal from every cell equals the distance *from*
//! the goal: one Dijkstra from the goal answers every start cell. [`super::astar`] is the
//! per-query reference these fields are tested against.
//!
//! # Storage: 16-bit fixed point, checked, with a 32-bit fallback
//!
//! A building-scale site holds hundreds of fields over millions of free cells (10,000 m²
//! at 0.05 m ≈ 3.2 M free cells; 200 regions), so the bytes per free cell per field decide
//! whether the site fits in memory. A field stores, per free cell only, the path length in
//! units of `resolution / K`, `K = 2^k`, as a `u16`; `k` is chosen per field as the largest
//! in [`MIN_SCALE_BITS`]..=[`MAX_SCALE_BITS`] for which the field's longest finite path
//! fits below the `u16::MAX` "unreachable" marker. A field whose range does not fit even
//! at `K = 2^MIN_SCALE_BITS` (longer than 8191 cells, 409 m at 0.05 m) is stored as `u32`
//! instead: values are never wrapped or clamped.
//! The values are a [`PageBuffer`]: in transparent huge pages where the kernel gives them,
//! because a belief update reads a few lines from each of hundreds of such arrays.
//!
//! Why fixed point and not exact (straight, diagonal) move counts: an exact length
//! `s + d·√2` needs both counts, about `2·log2(L)` bits (≥ 24 bits for 5000-cell paths),
//! more than 16; and the quantisation error is bounded and tiny. Dijkstra itself runs in
//! `f64` (exact up to float rounding); only the stored value is rounded, to the nearest
//! unit, so `|distance − exact| ≤ resolution / (2K)` ([`DistanceField::tolerance_m`]):
//! at most `resolution / 16` (3.1 mm at 0.05 m), usually less (the benchmark's
//! 100 m × 100 m floor gets `K = 16`, 1.6 mm; the demo building `K = 128`). Against L in Eq. 6, `(L + 1)^-1`, that
//! is a relative error below 0.4 %; it never changes which cells are reachable.
//!
//! Following the field ([`DistanceField::next_step`]) picks the neighbour minimising move
//! cost + stored remainder. Each step can then overshoot the exact shortest path by at
//! most twice the tolerance (once for the chosen neighbour, once for the true successor),
//! so a followed path of `n` steps costs at most `L + 2·n·tolerance`; the stored values
//! still strictly decrease along it (the chosen `u(n) + move ≤ u(c) + 1` and a move is
//! at least `K ≥ 8` units), so it never loops.
//!
//! # Dijkstra with two FIFO queues
//!
//! There are only two move costs, 1 and √2 cells. Dijkstra settles cells in
//! non-decreasing distance, so the keys `d + 1` pushed after each settlement are
//! non-decreasing too, and so are the keys `d + √2`: one FIFO queue per move cost is
//! already sorted, and the next cell to settle is the smaller of the two queue fronts.
//! That replaces the binary heap's O(log n) pops (a third of the build time in the
//! profile, see BENCHMARKS.md) by O(1) ones, and the search is still exact Dijkstra.
//! Moves are precomputed once per scenario as an 8-bit mask per cell ([`FreeIndex`]),
//! so the inner loop does no division and no corner test.

use super::grid::{Cell, OccupancyGrid, MOVES};
use super::pages::PageBuffer;
use bytemuck::Pod;
use nalgebra::Point2;

/// Smallest and largest `k` of the fixed-point unit `resolution / 2^k` (see module docs).
pub const MIN_SCALE_BITS: u32 = 3;
pub const MAX_SCALE_BITS: u32 = 12;

/// How many look-ahead walks [`DistanceField::lookahead_cells`] advances in lockstep:
/// enough that a prefetched line arrives before its walk takes the next step.
pub const LOCKSTEP: usize = 16;

/// Maps grid cells to dense indices over the free cells only, so fields store nothing
/// for walls and furniture; and holds each free cell's legal moves (bit `i` = `MOVES[i]`,
/// corner rule applied) so that searches need no bounds or corner tests, and which cells
/// are open ([`OPEN_OFFSETS`]). Shared by all fields of a scenario: computed once, 6 bytes
/// and a bit per grid cell and 8 bytes per free cell (with the search's own numbering,
/// [`SearchLayout`]).
///
/// Free cells are numbered tile by tile ([`TILE`] × [`TILE`] cells, row-major inside a
/// tile and over the tiles), not row by row. A look-ahead walk (the hot loop of a belief
/// update) reads the 3 × 3 neighbourhood of 20 consecutive cells in one field: row-major,
/// a walk heading north or south touches a new cache line and a new memory page on every
/// step; tiled, the same 20 steps stay within a few tiles of 512 bytes. Which order the
/// free cells have changes no value, only where it is stored.
#[derive(Debug, Clone)]
pub struct FreeIndex {
    /// Per grid cell (read at every step of every walk and search, all over the grid:
    /// in huge pages, like the fields).
    compact: PageBuffer<u32>,
    /// The inverse of `compact`: the grid cell of each free index.
    cells: Vec<u32>,
    moves: PageBuffer<u8>,
    /// Grid-index offsets of the eight moves, in [`MOVES`] order.
    deltas: [isize; 8],
    /// One bit per grid cell: set where the cell is open ([`OPEN_OFFSETS`]).
    open: Vec<u64>,
    /// The field search's own numbering of the cells (see [`SearchLayout`]).
    search: SearchLayout,
}

/// The numbering of the grid that the field search works in: blocks of 4 × 2 cells, one
/// 64-byte cache line of `f64` distances each, row-major over the blocks.
///
/// Why: the search reads the 3 × 3 neighbourhood of every cell it settles, in wavefront
/// order, over a distance array far larger than the caches (32 MB at 4 M cells). Row by
/// row, a line holds 8 cells of one row, and the three rows of a neighbourhood are three
/// lines, each fetched again when the front passes the next row; in 4 × 2 blocks the same
/// neighbourhood spans two block rows. The order of the search (and so every value) does
/// not depend on where cells are stored.
#[derive(Debug, Clone)]
struct SearchLayout {
    width: usize,
    blocks_per_row: usize,
    /// Cells in this numbering (padded to whole blocks).
    len: usize,
    /// Legal moves of each cell, as in [`FreeIndex`], by search number (0 for padding).
    moves: PageBuffer<u8>,
    /// `deltas[id & 7][i]`: the search-number offset of move `i` from a cell at position
    /// `id & 7` of its block.
    deltas: [[isize; 8]; 8],
    /// The search number of each free cell, in free-index order.
    of_free: Vec<u32>,
}

/// Columns and rows of a [`SearchLayout`] block.
const BLOCK_COLS: usize = 4;
const BLOCK_ROWS: usize = 2;

impl SearchLayout {
    fn new(width: usize, height: usize, grid_moves: &[u8], free_cells: &[u32]) -> Self {
        let blocks_per_row = width.div_ceil(BLOCK_COLS);
        let len = blocks_per_row * height.div_ceil(BLOCK_ROWS) * BLOCK_COLS * BLOCK_ROWS;
        let mut layout = Self {
            width,
            blocks_per_row,
            len,
            moves: PageBuffer::filled(len, 0u8),
            deltas: [[0; 8]; 8],
            of_free: Vec::new(),
        };
        for (c, &mask) in grid_moves.iter().enumerate() {
            let id = layout.id(c);
            layout.moves[id] = mask;
        }
        for (slot, deltas) in layout.deltas.iter_mut().enumerate() {
            let (col, row) = ((slot % BLOCK_COLS) as i64, (slot / BLOCK_COLS) as i64);
            let (bc, br) = (BLOCK_COLS as i64, BLOCK_ROWS as i64);
            for (delta, &(dx, dy, _)) in deltas.iter_mut().zip(&MOVES) {
                let (x, y) = (col + dx, row + dy);
                let block_step = y.div_euclid(br) * blocks_per_row as i64 + x.div_euclid(bc);
                let within = y.rem_euclid(br) * bc + x.rem_euclid(bc);
                *delta = (block_step * bc * br + within - (row * bc + col)) as isize;
            }
        }
        layout.of_free = free_cells.iter().map(|&c| layout.id(c as usize) as u32).collect();
        layout
    }

    /// The search number of grid cell `c`.
    fn id(&self, c: Cell) -> usize {
        let (col, row) = (c % self.width, c / self.width);
        ((row / BLOCK_ROWS) * self.blocks_per_row + col / BLOCK_COLS) * BLOCK_COLS * BLOCK_ROWS
            + (row % BLOCK_ROWS) * BLOCK_COLS
            + col % BLOCK_COLS
    }
}

const NOT_FREE: u32 = u32::MAX;

/// Free-number offsets of the eight neighbours, in [`MOVES`] order, of a cell whose three
/// rows are free inside one [`TILE`]-wide tile: there the free cells are numbered
/// row-major without gaps, so a neighbour `(dx, dy)` away is `dx + dy·TILE` numbers away.
///
/// A cell is *open* when all eight moves are legal and its neighbours have exactly these
/// numbers (checked cell by cell when the index is built, not inferred). Most of a
/// building's floor is open; there a step of a look-ahead walk reads the eight values at
/// fixed offsets from the cell's own number, with no per-neighbour lookup of the number.
const OPEN_OFFSETS: [isize; 8] = {
    let mut offsets = [0isize; 8];
    let mut i = 0;
    while i < 8 {
        offsets[i] = MOVES[i].0 as isize + MOVES[i].1 as isize * TILE as isize;
        i += 1;
    }
    offsets
};

/// Side of the square tiles in which free cells are numbered (see [`FreeIndex`]): 16 × 16
/// cells of a 16-bit field are 512 bytes, eight tiles a 4 KiB page.
pub const TILE: usize = 16;

/// Every cell of a `width` × `height` grid once, tile by tile ([`TILE`] × [`TILE`]).
fn tiled_order(width: usize, height: usize) -> impl Iterator<Item = Cell> {
    (0..height.div_ceil(TILE)).flat_map(move |tr| {
        (0..width.div_ceil(TILE)).flat_map(move |tc| {
            (tr * TILE..((tr + 1) * TILE).min(height))
                .flat_map(move |row| (tc * TILE..((tc + 1) * TILE).min(width)).map(move |col| row * width + col))
        })
    })
}

impl FreeIndex {
    pub fn new(grid: &OccupancyGrid) -> Self {
        let mut compact = PageBuffer::filled(grid.len(), NOT_FREE);
        let mut cells = Vec::new();
        for c in tiled_order(grid.width(), grid.height()) {
            if grid.is_free(c) {
                compact[c] = cells.len() as u32;
                cells.push(c as u32);
            }
        }
        let (w, h) = (grid.width() as i64, grid.height() as i64);
        let free_at =
            |col: i64, row: i64| col >= 0 && row >= 0 && col < w && row < h && grid.is_free((row * w + col) as usize);
        let mut moves = PageBuffer::filled(grid.len(), 0u8);
        for row in 0..h {
            for col in 0..w {
                if !free_at(col, row) {
                    continue;
                }
                let mut mask = 0u8;
                for (i, &(dx, dy, diagonal)) in MOVES.iter().enumerate() {
                    // §8: a diagonal move needs both cells it cuts past to be free.
                    let legal = free_at(col + dx, row + dy)
                        && (!diagonal || (free_at(col + dx, row) && free_at(col, row + dy)));
                    mask |= u8::from(legal) << i;
                }
                moves[(row * w + col) as usize] = mask;
            }
        }
        let width = grid.width() as isize;
        let deltas = MOVES.map(|(dx, dy, _)| dx as isize + dy as isize * width);
        let mut open = vec![0u64; grid.len().div_ceil(64)];
        for (c, &mask) in moves.iter().enumerate() {
            let is_open = mask == u8::MAX
                && (0..8).all(|i| {
                    let n = (c as isize + deltas[i]) as usize;
                    i64::from(compact[n]) == i64::from(compact[c]) + OPEN_OFFSETS[i] as i64
                });
            open[c / 64] |= u64::from(is_open) << (c % 64);
        }
        let search = SearchLayout::new(grid.width(), grid.height(), &moves, &cells);
        Self { compact, cells, moves, deltas, open, search }
    }
    pub fn get(&self, c: Cell) -> Option<usize> {
        let i = self.compact[c];
        (i != NOT_FREE).then_some(i as usize)
    }
    pub fn free_count(&self) -> usize {
        self.cells.len()
    }

    /// The tables as plain slices, borrowed once per walk or search rather than per
    /// lookup (each borrow of a [`PageBuffer`] checks its backing).
    fn tables(&self) -> Tables<'_> {
        Tables { compact: &self.compact, moves: &self.moves, open: &self.open, deltas: self.deltas }
    }
}

/// [`FreeIndex`]'s per-cell tables, borrowed.
#[derive(Clone, Copy)]
struct Tables<'a> {
    compact: &'a [u32],
    moves: &'a [u8],
    open: &'a [u64],
    deltas: [isize; 8],
}

impl Tables<'_> {
    /// Whether grid cell `c` is open (see [`OPEN_OFFSETS`]).
    #[inline]
    fn is_open(self, c: Cell) -> bool {
        self.open[c / 64] >> (c % 64) & 1 == 1
    }
}

/// The cell of `path` reached after walking `lookahead` metres along it from its first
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

/// Per-free-cell lengths in fixed-point units (see the module docs).
#[derive(Debug, Clone)]
enum Storage {
    Narrow(PageBuffer<u16>),
    Wide(PageBuffer<u32>),
}

/// A stored value type of a field: `u16` (narrow) or `u32` (wide). The walk is compiled
/// once per type, so its inner loop reads plain integers instead of matching on the
/// storage at every read.
trait Stored: Copy {
    /// The stored value that marks an unreachable cell.
    const UNREACHABLE: u32;
    fn units(self) -> u32;
    /// The stored length in units; `None` when unreachable.
    #[inline]
    fn reachable(self) -> Option<u32> {
        Some(self.units()).filter(|&u| u != Self::UNREACHABLE)
    }
    /// The values of `storage`, if they are of this type.
    fn slice(storage: &Storage) -> Option<&[Self]>;
}

impl Stored for u16 {
    const UNREACHABLE: u32 = NARROW_UNREACHABLE as u32;
    #[inline]
    fn units(self) -> u32 {
        u32::from(self)
    }
    fn slice(storage: &Storage) -> Option<&[Self]> {
        match storage {
            Storage::Narrow(v) => Some(v),
            Storage::Wide(_) => None,
        }
    }
}

impl Stored for u32 {
    const UNREACHABLE: u32 = WIDE_UNREACHABLE;
    #[inline]
    fn units(self) -> u32 {
        self
    }
    fn slice(storage: &Storage) -> Option<&[Self]> {
        match storage {
            Storage::Wide(v) => Some(v),
            Storage::Narrow(_) => None,
        }
    }
}

/// Hints the CPU to load the line holding entry `i` of `values` (nothing on other
/// architectures). `i` need not be in range (e.g. `NOT_FREE`): the pointer is only formed
/// and handed to the prefetch, never dereferenced, so no bounds check is spent on it.
#[inline]
fn prefetch<T>(values: &[T], i: usize) {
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
fn prefetch_around<T>(values: &[T], tables: Tables, width: usize, c: Cell) {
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
/// [`DistanceField::move_costs`]).
///
/// Each candidate is one integer key, `((units << KEY_FRACTION_BITS) + move cost) << 3 |
/// move index`, and the best is their minimum: no float conversion, and the running best
/// is a conditional move, not a branch on the data (which neighbour wins changes from step
/// to step, so the float form's `total < best` was hard to predict). The smallest key is
/// the smallest total, then the first move in order, as the float comparison gave: see
/// [`move_costs`] for why the order of totals is the same.
///
/// On an open cell the eight values are read at fixed offsets from its own number, from
/// one bounds-checked slice, and none is tested for "unreachable": all eight moves are
/// legal, and a legal move from a reachable cell (the only kind a walk stands on) reaches
/// a reachable one, as the search relaxed it.
#[inline]
fn best_move_in<T: Stored>(values: &[T], costs: [u64; 2], tables: Tables, c: Cell) -> Option<(Cell, usize, u32)> {
    let key = |u: u32, i: usize| (((u64::from(u) << KEY_FRACTION_BITS) + costs[usize::from(i >= 4)]) << 3) | i as u64;
    let mut best = u64::MAX;
    if tables.is_open(c) {
        const REACH: usize = TILE + 1;
        let own = tables.compact[c] as usize;
        let around = &values[own - REACH..=own + REACH];
        for (i, offset) in OPEN_OFFSETS.iter().enumerate() {
            let u = around[REACH.wrapping_add_signed(*offset)].units();
            debug_assert_ne!(u, T::UNREACHABLE, "a legal move from a reachable cell");
            best = best.min(key(u, i));
        }
    } else {
        let mut mask = tables.moves[c];
        while mask != 0 {
            let i = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            let u = values[tables.compact[(c as isize + tables.deltas[i]) as usize] as usize].units();
            if u != T::UNREACHABLE {
                best = best.min(key(u, i));
            }
        }
    }
    (best != u64::MAX).then(|| {
        let i = (best & 7) as usize;
        let units = ((best >> 3) - costs[usize::from(i >= 4)]) >> KEY_FRACTION_BITS;
        ((c as isize + tables.deltas[i]) as Cell, i, units as u32)
    })
}

const NARROW_UNREACHABLE: u16 = u16::MAX;
const WIDE_UNREACHABLE: u32 = u32::MAX;

/// Fraction bits of a move's cost in the keys of [`DistanceField::best_move`].
const KEY_FRACTION_BITS: u32 = 20;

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
fn move_costs(bits: u32) -> [u64; 2] {
    let straight = 1u64 << (bits + KEY_FRACTION_BITS);
    [straight, (straight as f64 * std::f64::consts::SQRT_2).round() as u64]
}

/// Geodesic distance from every free cell to one goal cell.
#[derive(Debug, Clone)]
pub struct DistanceField {
    goal: Cell,
    /// Metres per stored unit: `resolution / 2^k`.
    unit_m: f64,
    /// A straight and a diagonal move in the keys of [`Self::best_move`] ([`move_costs`]).
    move_costs: [u64; 2],
    storage: Storage,
}

/// The search's working memory, kept per thread and reused from one field to the next:
/// allocating (and page-faulting) ~36 MB afresh per field on a 10,000 m² floor cost more
/// than clearing it.
#[derive(Default)]
struct Scratch {
    dist: PageBuffer<f64>,
    /// Every entry of `dist` is ∞: the gather that ends a search puts ∞ back into every
    /// free cell (the only cells a search writes), so the next search on this thread need
    /// not fill 32 MB first. False until a first fill, and while a search runs.
    clean: bool,
    straight: Vec<u32>,
    diagonal: Vec<u32>,
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::new(Scratch::default());
}

/// The two-FIFO-queue Dijkstra of the module docs, in cell units (moves cost 1 and √2),
/// over the cells' search numbers ([`SearchLayout`]); leaves the distance of every cell
/// in `scratch.dist` (∞ where unreachable, negated once settled) and returns the longest
/// finite one.
///
/// Queue entries are bare cell ids (4 bytes, not key + id): a queue front's priority is
/// its cell's current tentative distance, which is at most the key it was queued with and
/// at most every later key in that queue; so the smaller of the two fronts is the
/// smallest tentative distance of any unsettled cell, and settling it is a Dijkstra step.
/// A cell queued twice is skipped the second time (it is settled: its distance negated).
fn dijkstra_cells(index: &FreeIndex, sources: &[Cell], scratch: &mut Scratch) -> f64 {
    let layout = &index.search;
    let cells = layout.len;
    // A settled cell's distance is stored negated (−0.0 for a goal): no separate flag array,
    // and `nd < dist[n]` is false for it, so a settled cell is never lowered again.
    let Scratch { dist, clean, straight, diagonal } = scratch;
    if dist.len() != cells {
        *dist = PageBuffer::filled(cells, f64::INFINITY);
    } else if !*clean {
        dist.fill(f64::INFINITY);
    }
    *clean = false;
    let dist: &mut [f64] = dist;
    let moves: &[u8] = &layout.moves;
    // FIFO queues as vectors read from a moving head: every cell is queued at most 8
    // times, in practice about twice, and nothing is ever removed from the back.
    straight.clear();
    diagonal.clear();
    let deltas = &layout.deltas;
    let costs: [f64; 8] = MOVES.map(|(_, _, diagonal)| if diagonal { std::f64::consts::SQRT_2 } else { 1.0 });
    let (mut hs, mut hd) = (0usize, 0usize);
    let mut longest = 0.0;
    for &goal in sources {
        let goal = layout.id(goal);
        dist[goal] = 0.0;
        straight.push(goal as u32);
    }
    loop {
        // The smaller front of the two queues; ties to the straight queue.
        let c = match (straight.get(hs), diagonal.get(hd)) {
            (Some(&a), Some(&b)) if dist[a as usize] <= dist[b as usize] => {
                hs += 1;
                a
            }
            (_, Some(&b)) => {
                hd += 1;
                b
            }
            (Some(&a), None) => {
                hs += 1;
                a
            }
            (None, None) => break,
        } as usize;
        let d = dist[c];
        if d.is_sign_negative() {
            continue;
        }
        dist[c] = -d;
        longest = d; // settled in non-decreasing order: the last one is the farthest
        let mut mask = moves[c];
        let deltas = &deltas[c % (BLOCK_COLS * BLOCK_ROWS)];
        while mask != 0 {
            let i = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            let n = (c as isize + deltas[i]) as usize;
            let nd = d + costs[i];
            if nd < dist[n] {
                dist[n] = nd;
                if i < 4 {
                    straight.push(n as u32);
                } else {
                    diagonal.push(n as u32);
                }
            }
        }
    }
    longest
}

/// `x.round() as u64` (to the nearest, halves away from zero) for `0 ≤ x < 2^52`, without
/// a call: on baseline x86-64 (no SSE4.1 `roundsd`) `f64::round` is a call into libm,
/// and it was 4.6 % of a field build, once per free cell.
///
/// Exact: the conversion truncates, and `x − trunc(x)` is exact (both are in the same
/// binade, or `trunc(x)` is 0 or in the one below, which Sterbenz's lemma covers), so
/// comparing the fraction with 0.5 decides as `round` does; unlike `(x + 0.5) as u64`,
/// which rounds 0.49999999999999994 up.
#[inline]
fn rounded(x: f64) -> u64 {
    debug_assert!((0.0..4_503_599_627_370_496.0).contains(&x), "{x} out of range");
    let whole = x as u64;
    whole + u64::from(x - whole as f64 >= 0.5)
}

/// `values` (metres in cells, ∞ when unreachable; `len` of them) in units of `1 / k`
/// cells, rounded to the nearest ([`rounded`]); ∞ as `unreachable`. The caller has checked that every
/// finite value fits below `unreachable`.
fn quantised<T: Pod + TryFrom<u64>>(
    values: impl Iterator<Item = f64>,
    len: usize,
    k: f64,
    unreachable: T,
) -> PageBuffer<T> {
    let mut out = PageBuffer::filled(len, T::zeroed());
    for (slot, d) in out.iter_mut().zip(values) {
        *slot = if d.is_finite() {
            T::try_from(rounded(d * k)).unwrap_or_else(|_| unreachable!("checked to fit by the caller"))
        } else {
            unreachable
        };
    }
    out
}

impl DistanceField {
    /// Dijkstra from `goal` over the free cells of `grid`. `goal` must be free.
    pub fn compute(grid: &OccupancyGrid, index: &FreeIndex, goal: Cell) -> Self {
        Self::compute_from(grid, index, &[goal])
    }

    /// The distance to the nearest of several goal cells (a multi-source Dijkstra): e.g.
    /// every free cell from which a person can reach one of a region's objects. `sources`
    /// must be free and not empty; [`Self::goal`] is the first.
    pub fn compute_from(grid: &OccupancyGrid, index: &FreeIndex, sources: &[Cell]) -> Self {
        assert!(!sources.is_empty(), "a distance field needs a goal");
        assert!(sources.iter().all(|&g| grid.is_free(g)), "distance field goals must be free cells");
        SCRATCH.with_borrow_mut(|scratch| Self::from_search(grid, index, sources, scratch))
    }

    fn from_search(grid: &OccupancyGrid, index: &FreeIndex, sources: &[Cell], scratch: &mut Scratch) -> Self {
        let goal = sources[0];
        let longest = dijkstra_cells(index, sources, scratch);
        let dist: &mut [f64] = &mut scratch.dist;
        let fits = |bits: u32, limit: u32| (longest * f64::from(1u32 << bits)).round() < f64::from(limit);
        // Read once, and reset to ∞ on the way (see `Scratch::clean`).
        let free_values =
            index.search.of_free.iter().map(|&c| std::mem::replace(&mut dist[c as usize], f64::INFINITY).abs());
        let narrow_bits = (MIN_SCALE_BITS..=MAX_SCALE_BITS).rev().find(|&b| fits(b, u32::from(NARROW_UNREACHABLE)));
        let (bits, storage) = match narrow_bits {
            Some(bits) => {
                let k = f64::from(1u32 << bits);
                (bits, Storage::Narrow(quantised(free_values, index.cells.len(), k, NARROW_UNREACHABLE)))
            }
            None => {
                let bits = (0..=MAX_SCALE_BITS)
                    .rev()
                    .find(|&b| fits(b, WIDE_UNREACHABLE))
                    .expect("a path of 2^32 cells needs a grid of more than 2^31 cells");
                let k = f64::from(1u32 << bits);
                (bits, Storage::Wide(quantised(free_values, index.cells.len(), k, WIDE_UNREACHABLE)))
            }
        };
        scratch.clean = true;
        Self { goal, unit_m: grid.resolution() / f64::from(1u32 << bits), move_costs: move_costs(bits), storage }
    }

    pub fn goal(&self) -> Cell {
        self.goal
    }

    /// The stored length of free cell number `i`, in units; `None` when unreachable.
    fn units(&self, i: usize) -> Option<u32> {
        match &self.storage {
            Storage::Narrow(v) => v[i].reachable(),
            Storage::Wide(v) => v[i].reachable(),
        }
    }

    /// Path length L in metres from `c` to the goal; `None` when `c` is blocked or the goal
    /// is unreachable from it. Within [`Self::tolerance_m`] of the exact path cost.
    pub fn distance(&self, index: &FreeIndex, c: Cell) -> Option<f64> {
        self.units(index.get(c)?).map(|u| f64::from(u) * self.unit_m)
    }

    /// The next cell on a shortest path from `c` to the goal: the neighbour minimising
    /// move cost + remaining distance (first in move order on ties). `None` at the goal
    /// or when unreachable. Uses the grid's move table in `index`.
    pub fn next_step(&self, index: &FreeIndex, c: Cell) -> Option<Cell> {
        // Zero stored units only at a goal cell: one cell costs at least one unit per cell.
        if c == self.goal || self.units(index.get(c)?)? == 0 {
            return None;
        }
        self.best_move(index.tables(), c).map(|(n, _, _)| n)
    }

    /// The neighbour of free cell `c` (reachable) minimising move cost + stored remainder
    /// (first in move order on ties), with its move index and stored units
    /// ([`best_move_in`]). (Tried and slower in an earlier session: all eight moves
    /// evaluated with float selects, illegal ones included, 25 % slower on the demo
    /// building; skipping illegal moves is kept.)
    fn best_move(&self, tables: Tables, c: Cell) -> Option<(Cell, usize, u32)> {
        match &self.storage {
            Storage::Narrow(v) => best_move_in(v, self.move_costs, tables, c),
            Storage::Wide(v) => best_move_in(v, self.move_costs, tables, c),
        }
    }

    /// The cells of a shortest path from `start` to the goal, both included.
    pub fn path(&self, grid: &OccupancyGrid, index: &FreeIndex, start: Cell) -> Option<Vec<Cell>> {
        self.distance(index, start)?;
        let mut path = vec![start];
        let mut c = start;
        while let Some(n) = self.next_step(index, c) {
            path.push(n);
            c = n;
            if path.len() > grid.len() {
                unreachable!("stored lengths strictly decrease along a followed path");
            }
        }
        Some(path)
    }

    /// The point reached by following the shortest path from `start` for `lookahead` metres,
    /// or the goal if it comes first (the target of θ_opt, §8). One walk of
    /// [`Self::lookahead_cells`].
    pub fn lookahead_point(
        &self,
        grid: &OccupancyGrid,
        index: &FreeIndex,
        start: Cell,
        lookahead: f64,
    ) -> Option<Point2<f64>> {
        Self::lookahead_cells(&[(self, start)], grid, index, lookahead)[0].map(|c| grid.center(c))
    }

    /// [`Self::lookahead_point`] of each (field, start cell) of `walks`, as the cell
    /// reached (`None` where the field's goal is unreachable from the start, or the start
    /// is not free).
    ///
    /// The hot loop of a belief update. Each step is one scan of the neighbours
    /// (`best_move`); the current cell's stored units are carried from the step
    /// that reached it. The walks are advanced in lockstep, [`LOCKSTEP`] at a time,
    /// and each step prefetches the rows around the cell it reached: by the time the walk
    /// takes its next step, the other walks of the group have run and the lines have
    /// arrived. On a large site every field is megabytes and each step of a lone walk
    /// waits for memory (the realistic case: a new pose per belief, nothing cached);
    /// interleaved, the waits overlap; and while a group walks, the first neighbourhoods
    /// of the next group are prefetched. The walks on 16-bit and on 32-bit fields run
    /// separately, each loop compiled for its type ([`Stored`]). The cells reached do not
    /// depend on the grouping or the order of `walks` (tested against walks one at a time).
    ///
    /// Session 6, scratch A/B on the scale floor (500 regions, 1000 random poses,
    /// alternating binaries): the loop per type, open cells read without an unreachable
    /// test and prefetched without number lookups, then the next group's prefetch: the same
    /// pose 1000 times (all cached) 188–207 → 142–158 ms; new poses 311–327 → 282–284 ms.
    pub fn lookahead_cells(
        walks: &[(&DistanceField, Cell)],
        grid: &OccupancyGrid,
        index: &FreeIndex,
        lookahead: f64,
    ) -> Vec<Option<Cell>> {
        let mut out = vec![None; walks.len()];
        let walker = Walker {
            tables: index.tables(),
            index,
            width: grid.width(),
            steps: [grid.resolution(), grid.resolution() * std::f64::consts::SQRT_2],
            lookahead,
        };
        let (wide, narrow): (Vec<usize>, Vec<usize>) = (0..walks.len()).partition(|&k| walks[k].0.is_wide());
        walker.run::<u16>(walks, &narrow, &mut out);
        walker.run::<u32>(walks, &wide, &mut out);
        out
    }

    /// Largest difference between [`Self::distance`] and the exact shortest path cost,
    /// metres: half a stored unit (see the module docs).
    pub fn tolerance_m(&self) -> f64 {
        self.unit_m / 2.0
    }

    /// Whether this field needed the 32-bit storage (its range does not fit 16 bits).
    pub fn is_wide(&self) -> bool {
        matches!(self.storage, Storage::Wide(_))
    }

    /// Bytes held by this field (for the memory figures of the benchmarks).
    pub fn heap_bytes(&self) -> usize {
        match &self.storage {
            Storage::Narrow(v) => std::mem::size_of_val(&**v),
            Storage::Wide(v) => std::mem::size_of_val(&**v),
        }
    }
}

/// The look-ahead walks of one [`DistanceField::lookahead_cells`] call.
struct Walker<'a> {
    tables: Tables<'a>,
    index: &'a FreeIndex,
    width: usize,
    /// Metres of a straight and of a diagonal move.
    steps: [f64; 2],
    lookahead: f64,
}

impl Walker<'_> {
    /// The walks numbered `which` (all on fields stored as `T`), [`LOCKSTEP`] at a time;
    /// each reached cell goes to `out` at the walk's number.
    fn run<T: Stored>(&self, walks: &[(&DistanceField, Cell)], which: &[usize], out: &mut [Option<Cell>]) {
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
                if let Some(units) = self.index.get(start).and_then(|i| values[i].reachable()) {
                    *w = Walk { units, reachable: true, walking: true, ..*w };
                }
            }
            let group = &mut group[..len];
            loop {
                let mut any = false;
                for w in group.iter_mut().filter(|w| w.walking) {
                    let step = (w.walked_m + 1e-9 < self.lookahead && w.cell != w.goal && w.units != 0)
                        .then(|| best_move_in(w.values, w.costs, self.tables, w.cell))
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

#[cfg(test)]
mod tests {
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

    fn random_grid(w: usize, h: usize, walls: &[bool]) -> OccupancyGrid {
        let states: Vec<CellState> =
            walls.iter().map(|&b| if b { CellState::Occupied } else { CellState::Free }).collect();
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
    fn reference_next_step(grid: &OccupancyGrid, index: &FreeIndex, f: &DistanceField, c: Cell) -> Option<Cell> {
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
    fn one_batch_walks_wide_and_narrow_fields_alike() {
        // A 9000 × 3 corridor: fields whose goal is at an end need 32 bits, the one in
        // the middle fits 16; the middle row is mostly open cells.
        let (w, h) = (9000, 3);
        let grid = random_grid(w, h, &vec![false; w * h]);
        let index = FreeIndex::new(&grid);
        let fields: Vec<DistanceField> =
            [w, w + 4500, 2 * w - 1].iter().map(|&g| DistanceField::compute(&grid, &index, g)).collect();
        assert_eq!(fields.iter().map(DistanceField::is_wide).collect::<Vec<_>>(), [true, false, true]);
        let starts = [w + 10, 2 * w + 3000, 4499, w + 8990];
        let walks: Vec<(&DistanceField, Cell)> =
            starts.iter().flat_map(|&s| fields.iter().map(move |f| (f, s))).collect();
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
                goals_b
                    .iter()
                    .map(|&g| values(&DistanceField::compute(&grid_b, &index_b, g), &index_b, &grid_b))
                    .collect()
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
}
