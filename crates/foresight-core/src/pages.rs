//! Large arrays in transparent huge pages: the distance fields and the search's working
//! memory.
//!
//! Why: on a building-scale site a belief update reads a few cache lines from each of
//! hundreds of multi-megabyte fields, at a new place every time. With 4 KiB pages nearly
//! every one of those reads also misses the TLB and waits for a page-table walk; with
//! 2 MiB pages the TLB covers gigabytes and only the line itself is fetched. The field
//! search (Dijkstra over a 32 MB distance array, in wavefront order) gains the same way.
//! Measured back to back (BENCHMARKS.md): 1000 beliefs over 500 fields on 6,400 m²
//! ~15 % faster, the 200-field build on 10,000 m² ~7 % faster.
//!
//! Linux gives an anonymous range huge pages only where it is 2 MiB aligned and, in the
//! common `madvise` mode of `/sys/kernel/mm/transparent_hugepage/enabled`, advised with
//! `MADV_HUGEPAGE`. A heap allocation is neither, so a large `PageBuffer` is its own
//! anonymous mapping, 2 MiB larger than needed so that its data can start on a 2 MiB
//! boundary, and only the whole huge pages inside the data are advised: the tail keeps
//! 4 KiB pages, so no resident memory is wasted on a partly used huge page (the extra
//! virtual range is never touched). Small buffers, other systems, and a failed mapping
//! use the heap: the advice is a hint and changes no value.
//!
//! Not I/O: mapping anonymous memory is allocation (the same call the heap uses for large
//! blocks).

use bytemuck::Pod;
use std::ops::{Deref, DerefMut};
use std::sync::atomic::{AtomicBool, Ordering};

/// Whether large buffers made from now on are mapped for huge pages (the default) or
/// taken from the heap. Process-wide, like the choice of an allocator: for the benchmark
/// that compares the two in one run, and for sites that want 4 KiB pages regardless.
pub fn set_huge_pages(enabled: bool) {
    HUGE_PAGES.store(enabled, Ordering::Relaxed);
}

static HUGE_PAGES: AtomicBool = AtomicBool::new(true);

/// Size of a transparent huge page on x86-64 and most aarch64 kernels.
const HUGE_PAGE: usize = 2 << 20;

/// A fixed-length array of `T`, in huge pages when it spans at least one (see the module
/// docs). Derefs to a slice.
pub(crate) struct PageBuffer<T: Pod> {
    backing: Backing<T>,
    len: usize,
}

enum Backing<T> {
    Heap(Box<[T]>),
    /// `offset` bytes into the mapping: where the data starts, on a huge-page boundary.
    Mapped {
        map: memmap2::MmapMut,
        offset: usize,
    },
}

impl<T: Pod> PageBuffer<T> {
    /// `len` copies of `value`.
    pub fn filled(len: usize, value: T) -> Self {
        let bytes = len * size_of::<T>();
        if bytes >= HUGE_PAGE && HUGE_PAGES.load(Ordering::Relaxed) {
            if let Some((map, offset)) = huge_mapping(bytes) {
                let mut buffer = Self { backing: Backing::Mapped { map, offset }, len };
                // A fresh anonymous mapping reads as zeros: only another value is written.
                if bytemuck::bytes_of(&value).iter().any(|&b| b != 0) {
                    buffer.fill(value);
                }
                return buffer;
            }
        }
        Self { backing: Backing::Heap(vec![value; len].into_boxed_slice()), len }
    }

    /// Whether the data lives in a mapping advised for huge pages (the kernel may still
    /// back it with small pages when it has no huge ones free).
    pub(crate) fn is_huge_page_backed(&self) -> bool {
        matches!(self.backing, Backing::Mapped { .. })
    }
}

/// An anonymous mapping with room for `bytes` starting on a huge-page boundary, the whole
/// huge pages of that range advised; `None` when the system refuses the mapping.
fn huge_mapping(bytes: usize) -> Option<(memmap2::MmapMut, usize)> {
    let map = memmap2::MmapOptions::new().len(bytes + HUGE_PAGE).map_anon().ok()?;
    let offset = (HUGE_PAGE - map.as_ptr() as usize % HUGE_PAGE) % HUGE_PAGE;
    #[cfg(target_os = "linux")]
    {
        let whole = bytes / HUGE_PAGE * HUGE_PAGE;
        // A hint: refused (e.g. a kernel without THP) it only leaves small pages.
        let _ = map.advise_range(memmap2::Advice::HugePage, offset, whole);
    }
    Some((map, offset))
}

impl<T: Pod> Deref for PageBuffer<T> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        match &self.backing {
            Backing::Heap(v) => v,
            // Page-aligned data (a mapping starts on a page, `offset` is a page multiple):
            // aligned for any `T` of at most a page, so the cast cannot fail.
            Backing::Mapped { map, offset } => bytemuck::cast_slice(&map[*offset..*offset + self.len * size_of::<T>()]),
        }
    }
}

impl<T: Pod> DerefMut for PageBuffer<T> {
    fn deref_mut(&mut self) -> &mut [T] {
        let len = self.len;
        match &mut self.backing {
            Backing::Heap(v) => v,
            Backing::Mapped { map, offset } => {
                bytemuck::cast_slice_mut(&mut map[*offset..*offset + len * size_of::<T>()])
            }
        }
    }
}

impl<T: Pod> Clone for PageBuffer<T> {
    fn clone(&self) -> Self {
        let mut copy = Self::filled(self.len, T::zeroed());
        copy.copy_from_slice(self);
        copy
    }
}

impl<T: Pod> Default for PageBuffer<T> {
    fn default() -> Self {
        Self { backing: Backing::Heap(Box::default()), len: 0 }
    }
}

impl<T: Pod> std::fmt::Debug for PageBuffer<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PageBuffer").field("len", &self.len).field("huge", &self.is_huge_page_backed()).finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_buffers_live_on_the_heap_and_hold_their_value() {
        let b = PageBuffer::filled(1000, 7u16);
        assert!(!b.is_huge_page_backed());
        assert_eq!(b.len(), 1000);
        assert!(b.iter().all(|&v| v == 7));
    }

    #[test]
    fn large_buffers_are_mapped_aligned_and_read_back_what_was_written() {
        // 3 MiB of u32 and of f64 (a value with non-zero bytes), plus zeros (not written).
        let n = 3 * (1 << 20) / 4 + 5;
        let mut b = PageBuffer::filled(n, u32::MAX);
        assert!(b.is_huge_page_backed());
        assert_eq!(b.as_ptr() as usize % HUGE_PAGE, 0, "data starts on a huge page");
        assert!(b.iter().all(|&v| v == u32::MAX));
        for (i, v) in b.iter_mut().enumerate() {
            *v = i as u32;
        }
        assert!(b.iter().enumerate().all(|(i, &v)| v == i as u32));
        let c = b.clone();
        assert_eq!(&*c, &*b);
        let f = PageBuffer::filled(HUGE_PAGE / 8, f64::INFINITY);
        assert!(f.iter().all(|v| *v == f64::INFINITY));
        let z = PageBuffer::filled(HUGE_PAGE, 0u8);
        assert!(z.is_huge_page_backed() && z.iter().all(|&v| v == 0));
    }

    #[test]
    fn an_empty_buffer_is_empty() {
        assert!(PageBuffer::<u16>::default().is_empty());
        assert!(PageBuffer::filled(0, 1u8).is_empty());
    }
}
