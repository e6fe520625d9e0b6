//! How a field stores its values: 16-bit fixed point, one byte per cell against a base per
//! block where the field's unit is coarse enough, a 32-bit fallback (module docs of
//! [`super`]), and the rounding into units.

use super::index::{FreeIndex, BLOCK, NOT_FREE};
use super::walk::prefetch;
use crate::pages::PageBuffer;
use bytemuck::Pod;

pub(super) const NARROW_UNREACHABLE: u16 = u16::MAX;
pub(super) const WIDE_UNREACHABLE: u32 = u32::MAX;

/// The finest unit, `resolution / 2^BYTE_MAX_BITS`, at which a field is stored in bytes:
/// an 8 × 8 block of open floor spans at most 7 diagonal moves, 7·√2·16 ≈ 158.4 units
/// (159 after rounding), below the 256 one byte tells apart; at `2^5` it would not be.
pub(super) const BYTE_MAX_BITS: u32 = 4;

/// A [`ByteStorage`] block whose cells are all unreachable.
const BLOCK_UNREACHABLE: u16 = u16::MAX;
/// A [`ByteStorage`] block whose cells' units are listed in full (see there).
const BLOCK_LISTED: u16 = u16::MAX - 1;

/// Per-free-cell lengths in fixed-point units (see the module docs).
#[derive(Debug, Clone)]
pub(super) enum Storage {
    Narrow(PageBuffer<u16>),
    Wide(PageBuffer<u32>),
    Byte(ByteStorage),
}

/// A field's units in one byte per free cell: the low byte of each cell's units, and per
/// block of 8 × 8 grid cells ([`FreeIndex`]'s block numbering) the least units of its
/// cells, the base. A cell's units are the base plus its low byte less the base's, modulo
/// 256: exact whenever the block's units span less than 256, which holds for every block
/// of open floor at units of `resolution / 16` or coarser ([`BYTE_MAX_BITS`]). A block
/// where it does not (a thin wall between cells whose paths part far back, cells of which
/// only some are reachable) is *listed*: it keeps the high byte of each of its 64 cells'
/// units as well, 16 bits a cell as in the narrow storage. A block none of whose cells is
/// reachable is marked so. Every value is the one the 16-bit storage would hold.
///
/// Why not a byte per cell alone: a walk step needs only the difference to the cell it
/// stands on, which a byte holds (a move changes a length by at most `√2·16 + 1` units),
/// but the first lookup of a walk, and a belief's path length, need the value itself.
///
/// The bases come first in the same buffer as the low bytes (2 bytes a block, then a byte
/// a free cell): a belief's first read of a field needs both, and in one mapping they
/// share its huge pages (an array of bases of its own, ~110 KB, would be a heap block in
/// small pages).
#[derive(Debug, Clone)]
pub(super) struct ByteStorage {
    /// The bases (little-endian `u16`, [`Self::base`]), then the low bytes from `low_at`.
    data: PageBuffer<u8>,
    low_at: usize,
    /// The listed blocks' numbers, ascending, and the high bytes of their cells' units by
    /// position in the block (row-major; [`NARROW_UNREACHABLE`]'s where unreachable).
    listed: Vec<u32>,
    high: Vec<[u8; BLOCK * BLOCK]>,
}

impl ByteStorage {
    /// The byte form of a field whose units, in free-index order, are `values` (as the
    /// 16-bit storage holds them): one pass that keeps the low bytes, each block's least
    /// and most units, and the units themselves in `units` (scratch memory, for the listed
    /// blocks' high bytes).
    pub(super) fn new(values: impl Iterator<Item = u16>, index: &FreeIndex, units: &mut PageBuffer<u16>) -> Self {
        let blocks = &index.block_of_free;
        if units.len() != blocks.len() {
            *units = PageBuffer::filled(blocks.len(), 0);
        }
        let low_at = 2 * index.blocks;
        let mut data = PageBuffer::filled(low_at + blocks.len(), 0u8);
        let (base_bytes, low) = data.split_at_mut(low_at);
        let mut least = vec![u16::MAX; index.blocks];
        let mut most = vec![0u16; index.blocks];
        // The block of the cells just read, with their least and most units: consecutive
        // free cells are in one block for up to 8 at a time (a tile's row in a block), so
        // the span is kept in registers and stored once per run, not per cell.
        let mut run = (NOT_FREE, u16::MAX, 0u16);
        let mut flush = |(b, l, m): (u32, u16, u16)| {
            if b != NOT_FREE {
                least[b as usize] = least[b as usize].min(l);
                most[b as usize] = most[b as usize].max(m);
            }
        };
        for (((slot, unit), &b), u) in low.iter_mut().zip(units.iter_mut()).zip(blocks).zip(values) {
            (*slot, *unit) = (u as u8, u);
            if b == run.0 {
                run = (b, run.1.min(u), run.2.max(u));
            } else {
                flush(run);
                run = (b, u, u);
            }
        }
        flush(run);
        let units: &[u16] = units;
        let bases: Vec<u16> = least
            .iter()
            .zip(&most)
            .map(|(&least, &most)| match (least, most) {
                (NARROW_UNREACHABLE, _) => BLOCK_UNREACHABLE,
                // Some cells unreachable, a span a byte cannot hold, or a base that reads as a mark.
                (_, NARROW_UNREACHABLE) => BLOCK_LISTED,
                (least, most) if most - least > u16::from(u8::MAX) || least >= BLOCK_LISTED => BLOCK_LISTED,
                (least, _) => least,
            })
            .collect();
        for (slot, base) in base_bytes.chunks_exact_mut(2).zip(&bases) {
            slot.copy_from_slice(&base.to_le_bytes());
        }
        let listed: Vec<u32> = (0..index.blocks as u32).filter(|&b| bases[b as usize] == BLOCK_LISTED).collect();
        let mut high = vec![[0u8; BLOCK * BLOCK]; listed.len()];
        if !listed.is_empty() {
            for (i, &u) in units.iter().enumerate() {
                if bases[blocks[i] as usize] == BLOCK_LISTED {
                    let k = listed.binary_search(&blocks[i]).expect("listed");
                    high[k][index.position_in_block(i)] = (u >> 8) as u8;
                }
            }
        }
        Self { data, low_at, listed, high }
    }

    /// The base of block `b`.
    #[inline]
    fn base(&self, b: usize) -> u16 {
        u16::from_le_bytes([self.data[2 * b], self.data[2 * b + 1]])
    }

    /// The units of free cell `i`; `None` when unreachable.
    #[inline]
    pub(super) fn units(&self, index: &FreeIndex, i: usize) -> Option<u32> {
        let block = index.block_of_free[i];
        match self.base(block as usize) {
            BLOCK_UNREACHABLE => None,
            BLOCK_LISTED => {
                let k = self.listed.binary_search(&block).expect("a listed block is in the list");
                let u = u16::from_le_bytes([self.low()[i], self.high[k][index.position_in_block(i)]]);
                (u != NARROW_UNREACHABLE).then_some(u32::from(u))
            }
            base => Some(u32::from(base) + u32::from(self.low()[i].wrapping_sub(base as u8))),
        }
    }

    /// Prefetches what [`Self::units`] of free cell `i` reads (outside a listed block).
    #[inline]
    pub(super) fn prefetch(&self, index: &FreeIndex, i: usize) {
        prefetch(&self.data, self.low_at + i);
        prefetch(&self.data, 2 * index.block_of_free[i] as usize);
    }

    pub(super) fn low(&self) -> &[u8] {
        &self.data[self.low_at..]
    }

    /// How many blocks are listed.
    #[cfg(test)]
    pub(super) fn listed_blocks(&self) -> usize {
        self.listed.len()
    }

    pub(super) fn heap_bytes(&self) -> usize {
        self.data.len() + std::mem::size_of_val(&*self.listed) + std::mem::size_of_val(&*self.high)
    }
}

/// A stored value type of a field as a walk reads it: `u16` (narrow), `u32` (wide) or the
/// low bytes of a [`ByteStorage`]. The walk is compiled once per type, so its inner loop
/// reads plain integers instead of matching on the storage at every read.
///
/// A step compares the neighbours of a cell of `here` units by a value of each that
/// orders them as their units do: the units themselves for plain integers, the difference
/// to `here` for bytes ([`Self::relative`]), so that a byte costs one subtraction more than
/// a `u16`, not a decoding.
pub(super) trait Stored: Copy {
    /// The relative value that marks an unreachable cell (never read from a byte).
    const UNREACHABLE: u32;
    /// What [`Self::relative`] needs of the cell a step stands on, `here` units: computed
    /// once per step.
    fn anchor(here: u32) -> u32;
    /// A value of a neighbour of the cell that `anchor` is of (one legal move away),
    /// ordered as the neighbours' units are.
    fn relative(self, anchor: u32) -> u32;
    /// The units of the neighbour whose [`Self::relative`] value is `relative`.
    fn absolute(relative: u32, here: u32) -> u32;
    /// The values of `storage`, if they are of this type.
    fn slice(storage: &Storage) -> Option<&[Self]>;
}

impl Stored for u16 {
    const UNREACHABLE: u32 = NARROW_UNREACHABLE as u32;
    #[inline]
    fn anchor(_here: u32) -> u32 {
        0
    }
    #[inline]
    fn relative(self, _anchor: u32) -> u32 {
        u32::from(self)
    }
    #[inline]
    fn absolute(relative: u32, _here: u32) -> u32 {
        relative
    }
    fn slice(storage: &Storage) -> Option<&[Self]> {
        match storage {
            Storage::Narrow(v) => Some(v),
            _ => None,
        }
    }
}

impl Stored for u32 {
    const UNREACHABLE: u32 = WIDE_UNREACHABLE;
    #[inline]
    fn anchor(_here: u32) -> u32 {
        0
    }
    #[inline]
    fn relative(self, _anchor: u32) -> u32 {
        self
    }
    #[inline]
    fn absolute(relative: u32, _here: u32) -> u32 {
        relative
    }
    fn slice(storage: &Storage) -> Option<&[Self]> {
        match storage {
            Storage::Wide(v) => Some(v),
            _ => None,
        }
    }
}

/// A low byte of a [`ByteStorage`]: a neighbour's units less `here`, plus 128, is its low
/// byte less `here`'s low byte less 128, modulo 256 (the anchor is `here`'s low byte with
/// its top bit flipped, which is the same modulo 256). Exact because a legal move changes a
/// length by at most `√2·16 + 1` < 128 units (the triangle inequality, plus rounding); and
/// a legal move from a reachable cell reaches a reachable one.
impl Stored for u8 {
    const UNREACHABLE: u32 = u32::MAX;
    #[inline]
    fn anchor(here: u32) -> u32 {
        u32::from(here as u8 ^ 0x80)
    }
    #[inline]
    fn relative(self, anchor: u32) -> u32 {
        u32::from(self.wrapping_sub(anchor as u8))
    }
    #[inline]
    fn absolute(relative: u32, here: u32) -> u32 {
        (here + relative) - 128
    }
    fn slice(storage: &Storage) -> Option<&[Self]> {
        match storage {
            Storage::Byte(v) => Some(v.low()),
            _ => None,
        }
    }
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
pub(super) fn rounded(x: f64) -> u64 {
    debug_assert!((0.0..4_503_599_627_370_496.0).contains(&x), "{x} out of range");
    // Through `i64`: one instruction each way, where `u64` conversions need a test for
    // 2^63 and a fix-up (the gather rounds once per free cell of every field).
    let whole = x as i64;
    (whole + i64::from(x - whole as f64 >= 0.5)) as u64
}

/// `values` (metres in cells, ∞ when unreachable; `len` of them) in units of `1 / k`
/// cells, rounded to the nearest ([`rounded`]); ∞ as `unreachable`. The caller has checked that every
/// finite value fits below `unreachable`.
pub(super) fn quantised<T: Pod + TryFrom<u64>>(
    values: impl Iterator<Item = f64>,
    len: usize,
    k: f64,
    unreachable: T,
) -> PageBuffer<T> {
    let mut out = PageBuffer::filled(len, T::zeroed());
    for (slot, d) in out.iter_mut().zip(values) {
        *slot = quantise(d, k, unreachable);
    }
    out
}

/// One value of [`quantised`].
#[inline]
pub(super) fn quantise<T: TryFrom<u64>>(d: f64, k: f64, unreachable: T) -> T {
    if d.is_finite() {
        T::try_from(rounded(d * k)).unwrap_or_else(|_| unreachable!("checked to fit by the caller"))
    } else {
        unreachable
    }
}
