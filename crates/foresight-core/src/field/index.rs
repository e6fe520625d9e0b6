//! [`FreeIndex`]: the free cells of a grid numbered densely (tile by tile), their legal
//! moves, which cells are open, and the search's own numbering ([`SearchLayout`]).

use super::super::grid::{Cell, OccupancyGrid, MOVES};
use super::super::pages::PageBuffer;

/// Maps grid cells to dense indices over the free cells only, so fields store nothing
/// for walls and furniture; and holds each free cell's legal moves (bit `i` = `MOVES[i]`,
/// corner rule applied) so that searches need no bounds or corner tests, and which cells
/// are open (`OPEN_OFFSETS`). Shared by all fields of a scenario: computed once, 6 bytes
/// and a bit per grid cell and 12 bytes per free cell (with the search's own numbering,
/// `SearchLayout`, and the blocks of the byte storage).
///
/// Free cells are numbered tile by tile (`TILE` × `TILE` cells, row-major inside a
/// tile and over the tiles), not row by row. A look-ahead walk (the hot loop of a belief
/// update) reads the 3 × 3 neighbourhood of 20 consecutive cells in one field: row-major,
/// a walk heading north or south touches a new cache line and a new memory page on every
/// step; tiled, the same 20 steps stay within a few tiles of 512 bytes. Which order the
/// free cells have changes no value, only where it is stored.
#[derive(Debug, Clone)]
pub struct FreeIndex {
    /// Per grid cell (read at every step of every walk and search, all over the grid:
    /// in huge pages, like the fields).
    pub(super) compact: PageBuffer<u32>,
    /// The inverse of `compact`: the grid cell of each free index.
    pub(super) cells: Vec<u32>,
    pub(super) moves: PageBuffer<u8>,
    /// Grid-index offsets of the eight moves, in [`MOVES`] order.
    pub(super) deltas: [isize; 8],
    /// One bit per grid cell: set where the cell is open ([`OPEN_OFFSETS`]).
    pub(super) open: Vec<u64>,
    /// The field search's own numbering of the cells (see [`SearchLayout`]).
    pub(super) search: SearchLayout,
    /// The block of [`BLOCK`] × [`BLOCK`] grid cells that each free cell is in, by free
    /// index: blocks with a free cell numbered densely, in free-index order (the bases of
    /// the byte storage, `storage::ByteStorage`).
    pub(super) block_of_free: Vec<u32>,
    /// How many blocks hold a free cell.
    pub(super) blocks: usize,
}

/// Side of the square blocks of the byte storage (`storage::ByteStorage`): 8 × 8 cells,
/// whose lengths span less than 256 units of `resolution / 16` on open floor.
pub(super) const BLOCK: usize = 8;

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
pub(super) struct SearchLayout {
    pub(super) width: usize,
    pub(super) blocks_per_row: usize,
    /// Cells in this numbering (padded to whole blocks).
    pub(super) len: usize,
    /// Legal moves of each cell, as in [`FreeIndex`], by search number (0 for padding).
    pub(super) moves: PageBuffer<u8>,
    /// `deltas[id & 7][i]`: the search-number offset of move `i` from a cell at position
    /// `id & 7` of its block.
    pub(super) deltas: [[isize; 8]; 8],
    /// The search number of each free cell, in free-index order.
    pub(super) of_free: Vec<u32>,
}

/// Columns and rows of a [`SearchLayout`] block.
pub(super) const BLOCK_COLS: usize = 4;
pub(super) const BLOCK_ROWS: usize = 2;

impl SearchLayout {
    pub(super) fn new(width: usize, height: usize, grid_moves: &[u8], free_cells: &[u32]) -> Self {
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
    pub(super) fn id(&self, c: Cell) -> usize {
        let (col, row) = (c % self.width, c / self.width);
        ((row / BLOCK_ROWS) * self.blocks_per_row + col / BLOCK_COLS) * BLOCK_COLS * BLOCK_ROWS
            + (row % BLOCK_ROWS) * BLOCK_COLS
            + col % BLOCK_COLS
    }
}

pub(super) const NOT_FREE: u32 = u32::MAX;

/// The [`BLOCK`]-square block of each of `free_cells` (grid cells of a `width` × `height`
/// grid), blocks numbered in order of their first free cell; and how many there are.
fn number_blocks(width: usize, height: usize, free_cells: &[u32]) -> (Vec<u32>, usize) {
    let per_row = width.div_ceil(BLOCK);
    let mut number = vec![NOT_FREE; per_row * height.div_ceil(BLOCK)];
    let mut blocks = 0;
    let of_free = free_cells
        .iter()
        .map(|&c| {
            let (col, row) = (c as usize % width, c as usize / width);
            let slot = &mut number[row / BLOCK * per_row + col / BLOCK];
            if *slot == NOT_FREE {
                *slot = blocks;
                blocks += 1;
            }
            *slot
        })
        .collect();
    (of_free, blocks as usize)
}

/// Free-number offsets of the eight neighbours, in [`MOVES`] order, of a cell whose three
/// rows are free inside one [`TILE`]-wide tile: there the free cells are numbered
/// row-major without gaps, so a neighbour `(dx, dy)` away is `dx + dy·TILE` numbers away.
///
/// A cell is *open* when all eight moves are legal and its neighbours have exactly these
/// numbers (checked cell by cell when the index is built, not inferred). Most of a
/// building's floor is open; there a step of a look-ahead walk reads the eight values at
/// fixed offsets from the cell's own number, with no per-neighbour lookup of the number.
pub(super) const OPEN_OFFSETS: [isize; 8] = {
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
pub(crate) const TILE: usize = 16;

/// Every cell of a `width` × `height` grid once, tile by tile ([`TILE`] × [`TILE`]).
pub(super) fn tiled_order(width: usize, height: usize) -> impl Iterator<Item = Cell> {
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
        let (block_of_free, blocks) = number_blocks(grid.width(), grid.height(), &cells);
        Self { compact, cells, moves, deltas, open, search, block_of_free, blocks }
    }
    pub fn get(&self, c: Cell) -> Option<usize> {
        let i = self.compact[c];
        (i != NOT_FREE).then_some(i as usize)
    }
    pub fn free_count(&self) -> usize {
        self.cells.len()
    }

    /// Where free cell `i` is in its [`BLOCK`]-square block: row-major, 0 to 63.
    pub(super) fn position_in_block(&self, i: usize) -> usize {
        let c = self.cells[i] as usize;
        let (col, row) = (c % self.search.width, c / self.search.width);
        row % BLOCK * BLOCK + col % BLOCK
    }

    /// The tables as plain slices, borrowed once per walk or search rather than per
    /// lookup (each borrow of a [`PageBuffer`] checks its backing).
    pub(super) fn tables(&self) -> Tables<'_> {
        Tables { compact: &self.compact, moves: &self.moves, open: &self.open, deltas: self.deltas }
    }
}

/// [`FreeIndex`]'s per-cell tables, borrowed.
#[derive(Clone, Copy)]
pub(super) struct Tables<'a> {
    pub(super) compact: &'a [u32],
    pub(super) moves: &'a [u8],
    pub(super) open: &'a [u64],
    pub(super) deltas: [isize; 8],
}

impl Tables<'_> {
    /// Whether grid cell `c` is open (see [`OPEN_OFFSETS`]).
    #[inline]
    pub(super) fn is_open(self, c: Cell) -> bool {
        self.open[c / 64] >> (c % 64) & 1 == 1
    }
}
