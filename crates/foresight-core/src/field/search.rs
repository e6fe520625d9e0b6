//! The field search: Dijkstra with two FIFO queues, and its per-thread scratch memory.
//!
//! There are only two move costs, 1 and √2 cells. Dijkstra settles cells in
//! non-decreasing distance, so the keys `d + 1` pushed after each settlement are
//! non-decreasing too, and so are the keys `d + √2`: one FIFO queue per move cost is
//! already sorted, and the next cell to settle is the smaller of the two queue fronts.
//! That replaces the binary heap's O(log n) pops (a third of the build time in the
//! profile, see BENCHMARKS.md) by O(1) ones, and the search is still exact Dijkstra.
//! Moves are precomputed once per scenario as an 8-bit mask per cell ([`FreeIndex`]),
//! so the inner loop does no division and no corner test.

use super::index::{FreeIndex, BLOCK_COLS, BLOCK_ROWS};
use crate::grid::Cell;
use crate::grid::MOVES;
use crate::pages::PageBuffer;

/// The search's working memory, kept per thread and reused from one field to the next:
/// allocating (and page-faulting) ~36 MB afresh per field on a 10,000 m² floor cost more
/// than clearing it.
#[derive(Default)]
pub(super) struct Scratch {
    pub(super) dist: PageBuffer<f64>,
    /// Every entry of `dist` is ∞: the gather that ends a search puts ∞ back into every
    /// free cell (the only cells a search writes), so the next search on this thread need
    /// not fill 32 MB first. False until a first fill, and while a search runs.
    pub(super) clean: bool,
    pub(super) straight: Vec<u32>,
    pub(super) diagonal: Vec<u32>,
}

thread_local! {
    pub(super) static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::new(Scratch::default());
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
pub(super) fn dijkstra_cells(index: &FreeIndex, sources: &[Cell], scratch: &mut Scratch) -> f64 {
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
