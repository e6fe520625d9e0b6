//! Huge pages against 4 KiB pages for the belief update ([`foresight_core::pages`]): the
//! same floor built twice in one process, once with huge pages off, and the same poses'
//! beliefs timed on both in alternating rounds, so that the machine's noise falls on both.

use super::{median, BenchError};
use foresight_core::pages::set_huge_pages;
use serde::Serialize;
use std::time::Instant;

/// `foresight bench --part pages`.
#[derive(Debug, Clone, Serialize)]
pub struct PagesReport {
    pub map: String,
    pub regions: usize,
    /// Beliefs per round (each pose once per round).
    pub poses: usize,
    pub rounds: usize,
    /// Median ms per round of `poses` beliefs, fields in 4 KiB pages ...
    pub small_pages_ms: f64,
    /// ... and in huge pages.
    pub huge_pages_ms: f64,
    /// small_pages_ms / huge_pages_ms.
    pub ratio: f64,
    /// Seconds to build each scenario (all fields; the huge-page build second, with the
    /// first scenario resident: the kernel may have to compact memory for huge pages).
    pub small_pages_build_s: f64,
    pub huge_pages_build_s: f64,
    /// Both gave the same beliefs (the page size changes no value).
    pub same_beliefs: bool,
}

pub fn bench_pages(
    map: &str,
    spec: &super::floor::FloorSpec,
    poses: usize,
    rounds: usize,
    mut progress: impl FnMut(&str),
) -> Result<PagesReport, BenchError> {
    let build = |huge: bool| {
        set_huge_pages(huge);
        let t = Instant::now();
        let s = super::scenario_for(spec, Default::default());
        set_huge_pages(true);
        s.map(|s| (s, t.elapsed().as_secs_f64()))
    };
    progress("building with 4 KiB pages");
    let (small, small_build) = build(false)?;
    progress("building with huge pages");
    let (huge, huge_build) = build(true)?;
    let poses = super::belief::random_poses(&small, poses, 7);
    let (mut a, mut b) = (Vec::new(), Vec::new());
    let mut same = true;
    for round in 0..rounds {
        progress(&format!("round {} of {rounds}", round + 1));
        let mut beliefs = Vec::new();
        for (scenario, times) in [(&small, &mut a), (&huge, &mut b)] {
            let t = Instant::now();
            let out: Vec<_> = poses.iter().map(|p| scenario.belief(p, None)).collect();
            times.push(t.elapsed().as_secs_f64() * 1e3);
            beliefs.push(out);
        }
        same &= beliefs[0].iter().zip(&beliefs[1]).all(|(x, y)| x.probabilities() == y.probabilities());
    }
    let (small_ms, huge_ms) = (median(&mut a), median(&mut b));
    Ok(PagesReport {
        map: map.into(),
        regions: small.regions.len(),
        poses: poses.len(),
        rounds,
        small_pages_ms: small_ms,
        huge_pages_ms: huge_ms,
        ratio: small_ms / huge_ms,
        small_pages_build_s: small_build,
        huge_pages_build_s: huge_build,
        same_beliefs: same,
    })
}
