//! The field search: Dijkstra with two FIFO queues, and its per-thread scratch memory.
//!
//! There are only two move costs, 1 and √2 cells. Dijkstra settles cells in
//! non-decreasing distance, so the keys `d + 1` pushed after each settlement are
//! non-decreasing too, and so are the keys `d + √2`: one FIFO queue per move cost is
//! already sorted, and the next cell to settle is the smaller of the two queue fronts.
//! That replaces the binary heap's O(log n) pops by O(1) ones, and the search is still
//! exact Dijkstra. Moves are precomputed once per scenario as an 8-bit mask per cell
//! ([`FreeIndex`]), so the inner loop does no division and no corner test.
//!
//! # Prefetching from the queues
//!
//! A search on a building-scale floor is bound by memory latency, not arithmetic: each
//! settlement reads the 3 × 3 neighbourhood of a cell whose lines were last touched when
//! the wavefront was one step back, a whole front's length of settlements ago, and have
//! left the first-level cache since (4 M cells of `f64` are 32 MB). But the queues say
//! which cells settle next, in order: while one cell settles, the cell [`AHEAD`] pops
//! further down its queue has its neighbourhood's lines and its moves prefetched, so
//! they have arrived when its turn comes.
//!
//! The loop keeps its jumps, and the choice of queue is one: it is rarely mispredicted
//! (the fronts alternate in long runs), while as a select it would make every pop wait
//! for the two fronts' distances before the next pop could even read its queue, a chain
//! through memory from one settlement to the next (the prefetch is written into each arm
//! so that the compiler keeps the jump). Written without jumps (selects, the smaller
//! distance stored back on every relaxation), each settlement waits for the stores of
//! the one before, and the search is slower, not faster.

use super::index::{FreeIndex, BLOCK_COLS, BLOCK_ROWS};
use super::walk::prefetch;
use crate::grid::Cell;
use crate::pages::PageBuffer;

/// How many pops ahead of a queue's head its cells are prefetched (module docs): far
/// enough for a line from memory to arrive (16 pops of one queue are some 30
/// settlements), near enough that it is still cached when used (8 was slower, 32 no
/// faster on the benchmark floor).
const AHEAD: usize = 16;

/// The search's working memory, kept per thread and reused from one field to the next:
/// allocating (and page-faulting) its ~70 MB (distances, queues, units) afresh per field
/// on a 10,000 m² floor cost more than clearing it. All of it is `PageBuffer`s, mapped
/// apart from the heap, so that it goes back to the system when the thread ends (in the
/// heap, the ended thread's arena may keep it).
#[derive(Default)]
pub(super) struct Scratch {
    pub(super) dist: PageBuffer<f64>,
    /// Every entry of `dist` is ∞: the gather that ends a search puts ∞ back into every
    /// free cell (the only cells a search writes), so the next search on this thread need
    /// not fill 32 MB first. False until a first fill, and while a search runs.
    pub(super) clean: bool,
    /// The two FIFO queues of [`dijkstra_cells`], one after the other.
    pub(super) queues: PageBuffer<u32>,
    /// A field's units in 16 bits, by free index, on the way to its byte storage.
    pub(super) units: PageBuffer<u16>,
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
///
/// Moves are relaxed in move order and each queue is FIFO by push order (all eight moves of
/// an open cell are tried without walking its mask; the queues live at the tails of one
/// preallocated buffer), so the distances do not depend on how the mask is walked or where
/// the queues are kept, and every stored length is the exact one rounded (tested against
/// exact integer path lengths in `field/tests.rs`).
///
/// It is long because it is the field build's inner loop (BENCHMARKS.md, part 2): the
/// queues, the distances and the block numbering stay in locals the compiler keeps in
/// registers, which a split into functions taking them by reference would give up.
pub(super) fn dijkstra_cells(index: &FreeIndex, sources: &[Cell], scratch: &mut Scratch) -> f64 {
    let layout = &index.search;
    let cells = layout.len;
    // A settled cell's distance is stored negated (−0.0 for a goal): no separate flag array,
    // and `nd < dist[n]` is false for it, so a settled cell is never lowered again. The
    // slot past the cells is the queues' sentinel: +∞ for ever (no move leads to it).
    let sentinel = cells as u32;
    let Scratch { dist, clean, queues, .. } = scratch;
    if dist.len() != cells + 1 {
        *dist = PageBuffer::filled(cells + 1, f64::INFINITY);
    } else if !*clean {
        dist.fill(f64::INFINITY);
    }
    *clean = false;
    let dist: &mut [f64] = dist;
    let moves: &[u8] = &layout.moves;
    // Both queues in one buffer, the straight one in the first `room` slots, written at
    // their tails (no capacity test per push). A cell enters each queue at most once
    // (the keys pushed into one queue do not decrease, so a second push there would not
    // lower its distance): room for every cell once, the sources, and a sentinel. Zeroed
    // pages, committed as far as the queues reach, kept for the next search.
    let room = cells + sources.len() + 1;
    if queues.len() < 2 * room {
        *queues = PageBuffer::filled(2 * room, 0);
    }
    let queues: &mut [u32] = &mut queues[..2 * room];
    let deltas = &layout.deltas;
    // Heads and tails as positions in `queues`: [straight, diagonal].
    let mut heads = [0, room];
    let mut tails = [0, room];
    let mut longest = 0.0;
    for &goal in sources {
        let goal = layout.id(goal);
        dist[goal] = 0.0;
        queues[tails[0]] = goal as u32;
        tails[0] += 1;
    }
    queues[tails[0]] = sentinel;
    queues[tails[1]] = sentinel;
    // The cell a queue gives `AHEAD` pops after `head`: the lines of its 3 × 3
    // neighbourhood (its own and its four diagonal neighbours' cover all nine in 4 × 2
    // blocks) and its moves, loaded while the cells before it settle.
    let ahead = |queues: &[u32], dist: &[f64], head: usize| {
        if let Some(&p) = queues.get(head + AHEAD) {
            let p = p as usize;
            let around = &deltas[p % (BLOCK_COLS * BLOCK_ROWS)];
            prefetch(dist, p);
            for &delta in &around[4..] {
                prefetch(dist, p.wrapping_add_signed(delta));
            }
            prefetch(moves, p);
        }
    };
    loop {
        // The smaller front of the two queues; ties to the straight queue. A queue at
        // its end shows the sentinel, +∞, and both do when the search is done.
        let (a, b) = (queues[heads[0]] as usize, queues[heads[1]] as usize);
        let c = if dist[a] <= dist[b] {
            heads[0] += 1;
            ahead(queues, dist, heads[0]);
            a
        } else {
            heads[1] += 1;
            ahead(queues, dist, heads[1]);
            b
        };
        let d = dist[c];
        if d == f64::INFINITY {
            break;
        }
        if d.is_sign_negative() {
            continue; // queued twice, settled from the other queue
        }
        dist[c] = -d;
        longest = d; // settled in non-decreasing order: the last one is the farthest
        let mask = moves[c];
        let deltas = &deltas[c % (BLOCK_COLS * BLOCK_ROWS)];
        let (ds, dd) = (d + 1.0, d + std::f64::consts::SQRT_2);
        let mut relax = |i: usize, nd: f64| {
            let n = (c as isize + deltas[i]) as usize;
            if nd < dist[n] {
                dist[n] = nd;
                let q = i / 4; // moves 0–3 are straight, 4–7 diagonal
                queues[tails[q]] = n as u32;
                tails[q] += 1;
            }
        };
        if mask == u8::MAX {
            // All eight moves legal (most of a floor): no mask to walk.
            for i in 0..4 {
                relax(i, ds);
            }
            for i in 4..8 {
                relax(i, dd);
            }
        } else {
            let mut mask = mask;
            while mask != 0 {
                let i = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                relax(i, if i < 4 { ds } else { dd });
            }
        }
        queues[tails[0]] = sentinel;
        queues[tails[1]] = sentinel;
    }
    longest
}
