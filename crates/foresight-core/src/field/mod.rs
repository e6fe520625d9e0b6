//! Distance fields: one reverse Dijkstra search per region goal cell, computed once on the
//! static map, so that path length L and heading θ_opt (Eq. 6) become lookups (§4, §8).
//!
//! The grid graph is undirected (every move costs the same both ways and the corner rule
//! is symmetric), so the distance *to* the goal from every cell equals the distance *from*
//! the goal: one Dijkstra from the goal answers every start cell. [`super::astar`] is the
//! per-query reference these fields are tested against.
//!
//! # Storage: fixed point in 16 bits, or in a byte against a base per block, checked, with a 32-bit fallback
//!
//! A building-scale site holds hundreds of fields over millions of free cells (10,000 m²
//! at 0.05 m ≈ 3.2 M free cells; 200 regions), so the bytes per free cell per field decide
//! whether the site fits in memory. A field stores, per free cell only, the path length in
//! units of `resolution / K`, `K = 2^k`; `k` is chosen per field as the largest in
//! [`MIN_SCALE_BITS`]..=[`MAX_SCALE_BITS`] for which the field's longest finite path fits
//! below the `u16::MAX` "unreachable" marker. Where that unit is `resolution / 16` or
//! coarser (paths longer than 2,047 cells, 102 m at 0.05 m: the large floors, where memory
//! counts), the units are held in a byte per free cell: the low byte of each cell's units
//! and one 16-bit base per 8 × 8 block of cells (`storage::ByteStorage`), about 1.04 bytes
//! a free cell on the benchmark's floor, every value the one 16 bits would hold (unless
//! that takes more room than 16 bits, on a map of many thin walls). Otherwise they are a
//! `u16` per free cell. A field whose range does not fit even
//! at `K = 2^MIN_SCALE_BITS` (longer than 8191 cells, 409 m at 0.05 m) is stored as `u32`
//! instead: values are never wrapped or clamped.
//! The values are a `PageBuffer`: in transparent huge pages where the kernel gives them,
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
//! # Layout
//! - `index`: the free-cell numbering and move tables ([`FreeIndex`]).
//! - `search`: the two-queue Dijkstra that builds a field.
//! - `storage`: fixed-point storage (16 bits, bytes against block bases, 32 bits) and rounding.
//! - `walk`: following a field, and the lockstep look-ahead walks.

#[cfg(test)]
mod exact_tests;
mod index;
mod search;
mod storage;
#[cfg(test)]
mod tests;
mod walk;

pub use index::FreeIndex;
pub use walk::lookahead_along;

use crate::grid::{Cell, OccupancyGrid};
use crate::pages::PageBuffer;
use index::Tables;
use nalgebra::Point2;
use search::{dijkstra_cells, Scratch, SCRATCH};
use storage::{quantise, quantised, ByteStorage, Storage, BYTE_MAX_BITS, NARROW_UNREACHABLE, WIDE_UNREACHABLE};
use walk::{best_move_in, move_costs, prefetch, Walker};

/// Smallest and largest `k` of the fixed-point unit `resolution / 2^k` (see module docs).
pub const MIN_SCALE_BITS: u32 = 3;
pub const MAX_SCALE_BITS: u32 = 12;

/// Whether fields built from now on may be stored in bytes (the default) or always in
/// 16 bits or more (see the module docs). Process-wide, like
/// [`crate::pages::set_huge_pages`]: for the benchmark that compares the two storages in
/// one run; the values are the same either way.
pub fn set_byte_storage(enabled: bool) {
    BYTE_STORAGE.store(enabled, std::sync::atomic::Ordering::Relaxed);
}

static BYTE_STORAGE: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(true);

/// How many free cells ahead the gather that ends a search prefetches a distance.
const GATHER_AHEAD: usize = 32;

/// How many look-ahead walks [`DistanceField::lookahead_cells`] advances in lockstep:
/// enough that a prefetched line arrives before its walk takes the next step.
pub const LOCKSTEP: usize = 16;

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
        // Read once, and reset to ∞ on the way (see `Scratch::clean`); in free-index
        // order, which jumps between the search's blocks: the distance `GATHER_AHEAD`
        // cells on is prefetched.
        let of_free = &index.search.of_free;
        let free_values = of_free.iter().enumerate().map(|(i, &c)| {
            if let Some(&ahead) = of_free.get(i + GATHER_AHEAD) {
                prefetch(dist, ahead as usize);
            }
            std::mem::replace(&mut dist[c as usize], f64::INFINITY).abs()
        });
        let narrow_bits = (MIN_SCALE_BITS..=MAX_SCALE_BITS).rev().find(|&b| fits(b, u32::from(NARROW_UNREACHABLE)));
        let (bits, storage) = match narrow_bits {
            Some(bits) if bits <= BYTE_MAX_BITS && BYTE_STORAGE.load(std::sync::atomic::Ordering::Relaxed) => {
                let k = f64::from(1u32 << bits);
                let values = free_values.map(|d| quantise(d, k, NARROW_UNREACHABLE));
                let bytes = ByteStorage::new(values, index, &mut scratch.units);
                // A map of thin walls can list so many blocks that the bytes would take more
                // room than 16 bits: then 16 bits (the same values).
                if bytes.heap_bytes() <= 2 * index.cells.len() {
                    (bits, Storage::Byte(bytes))
                } else {
                    let mut narrow = PageBuffer::filled(index.cells.len(), 0u16);
                    narrow.copy_from_slice(&scratch.units);
                    (bits, Storage::Narrow(narrow))
                }
            }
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
    fn units(&self, index: &FreeIndex, i: usize) -> Option<u32> {
        let reachable = |u: u32, unreachable: u32| Some(u).filter(|&u| u != unreachable);
        match &self.storage {
            Storage::Narrow(v) => reachable(u32::from(v[i]), u32::from(NARROW_UNREACHABLE)),
            Storage::Wide(v) => reachable(v[i], WIDE_UNREACHABLE),
            Storage::Byte(v) => v.units(index, i),
        }
    }

    /// Path length L in metres from `c` to the goal; `None` when `c` is blocked or the goal
    /// is unreachable from it. Within [`Self::tolerance_m`] of the exact path cost.
    pub fn distance(&self, index: &FreeIndex, c: Cell) -> Option<f64> {
        self.distance_of_free(index, index.get(c)?)
    }

    /// [`Self::distance`] from free cell number `i` ([`FreeIndex::get`]): for a caller that
    /// reads many fields at one cell and looks its number up once.
    pub(crate) fn distance_of_free(&self, index: &FreeIndex, i: usize) -> Option<f64> {
        self.units(index, i).map(|u| f64::from(u) * self.unit_m)
    }

    /// Hints the CPU to load what [`Self::distance`] at free cell `i` reads: a pass of
    /// these over many fields before reading them keeps all their cache misses in flight
    /// at once (a byte field's read is two: its cell's byte and its block's base).
    pub(crate) fn prefetch_at(&self, index: &FreeIndex, i: usize) {
        match &self.storage {
            Storage::Narrow(v) => prefetch(v, i),
            Storage::Wide(v) => prefetch(v, i),
            Storage::Byte(v) => v.prefetch(index, i),
        }
    }

    /// The next cell on a shortest path from `c` to the goal: the neighbour minimising
    /// move cost + remaining distance (first in move order on ties). `None` at the goal
    /// or when unreachable. Uses the grid's move table in `index`.
    pub fn next_step(&self, index: &FreeIndex, c: Cell) -> Option<Cell> {
        // Zero stored units only at a goal cell: one cell costs at least one unit per cell.
        let here = self.units(index, index.get(c)?)?;
        if c == self.goal || here == 0 {
            return None;
        }
        self.best_move(index.tables(), c, here).map(|(n, _, _)| n)
    }

    /// The neighbour of free cell `c` (reachable, `here` units) minimising move cost +
    /// stored remainder (first in move order on ties), with its move index and stored units
    /// ([`best_move_in`]). Illegal moves are skipped rather than evaluated with float
    /// selects: evaluating all eight is about 25 % slower on the demo building.
    fn best_move(&self, tables: Tables, c: Cell, here: u32) -> Option<(Cell, usize, u32)> {
        match &self.storage {
            Storage::Narrow(v) => best_move_in(v, self.move_costs, tables, c, here),
            Storage::Wide(v) => best_move_in(v, self.move_costs, tables, c, here),
            Storage::Byte(v) => best_move_in(v.low(), self.move_costs, tables, c, here),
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
    /// separately, each loop compiled for its type (`Stored`). The cells reached do not
    /// depend on the grouping or the order of `walks` (tested against walks one at a time).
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
        let of_kind = |kind: fn(&Storage) -> bool| (0..walks.len()).filter(|&k| kind(&walks[k].0.storage)).collect();
        let narrow: Vec<usize> = of_kind(|s| matches!(s, Storage::Narrow(_)));
        let bytes: Vec<usize> = of_kind(|s| matches!(s, Storage::Byte(_)));
        let wide: Vec<usize> = of_kind(|s| matches!(s, Storage::Wide(_)));
        walker.run::<u16>(walks, &narrow, &mut out);
        walker.run::<u8>(walks, &bytes, &mut out);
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

    /// Whether this field is stored in a byte per free cell (its unit is
    /// `resolution / 16` or coarser: module docs).
    pub fn is_byte(&self) -> bool {
        matches!(self.storage, Storage::Byte(_))
    }

    /// Bytes held by this field (for the memory figures of the benchmarks).
    pub fn heap_bytes(&self) -> usize {
        match &self.storage {
            Storage::Narrow(v) => std::mem::size_of_val(&**v),
            Storage::Wide(v) => std::mem::size_of_val(&**v),
            Storage::Byte(v) => v.heap_bytes(),
        }
    }
}
