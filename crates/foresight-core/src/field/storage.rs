//! How a field stores its values: 16-bit fixed point with a 32-bit fallback (module docs of
//! [`super`]), and the rounding into units.

use crate::pages::PageBuffer;
use bytemuck::Pod;

pub(super) const NARROW_UNREACHABLE: u16 = u16::MAX;
pub(super) const WIDE_UNREACHABLE: u32 = u32::MAX;

/// Per-free-cell lengths in fixed-point units (see the module docs).
#[derive(Debug, Clone)]
pub(super) enum Storage {
    Narrow(PageBuffer<u16>),
    Wide(PageBuffer<u32>),
}

/// A stored value type of a field: `u16` (narrow) or `u32` (wide). The walk is compiled
/// once per type, so its inner loop reads plain integers instead of matching on the
/// storage at every read.
pub(super) trait Stored: Copy {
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
        *slot = if d.is_finite() {
            T::try_from(rounded(d * k)).unwrap_or_else(|_| unreachable!("checked to fit by the caller"))
        } else {
            unreachable
        };
    }
    out
}
