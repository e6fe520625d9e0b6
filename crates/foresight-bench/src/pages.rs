//! Two ways of holding the same fields, compared for the belief update in one process: 4 KiB
//! against huge pages ([`foresight_core::pages`]), and 16-bit against byte storage
//! ([`foresight_core::field::set_byte_storage`]). The same floor is built twice, once with
//! the setting off, and the same poses' beliefs are timed on both in alternating rounds,
//! so that the machine's noise falls on both.

use super::{median, BenchError};
use foresight_core::field::set_byte_storage;
use foresight_core::pages::set_huge_pages;
use foresight_core::scenario::Scenario;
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

/// `foresight bench --part storage`.
#[derive(Debug, Clone, Serialize)]
pub struct StorageReport {
    pub map: String,
    pub regions: usize,
    /// Beliefs per round (each pose once per round).
    pub poses: usize,
    pub rounds: usize,
    /// Median ms per round of `poses` beliefs, fields in 16 bits ...
    pub narrow_ms: f64,
    /// ... and in bytes where their unit allows.
    pub byte_ms: f64,
    /// byte_ms / narrow_ms.
    pub ratio: f64,
    /// Seconds to build each scenario (all fields; the byte build second, with the first
    /// scenario resident).
    pub narrow_build_s: f64,
    pub byte_build_s: f64,
    /// Bytes the fields hold per free cell per region, each way.
    pub narrow_bytes_per_free_cell_per_region: f64,
    pub byte_bytes_per_free_cell_per_region: f64,
    /// Fields stored in bytes in the second build.
    pub byte_fields: usize,
    /// Both gave the same beliefs (the storage changes no value).
    pub same_beliefs: bool,
}

/// Both scenarios of a comparison, timed.
struct TwoBuilds {
    off: Scenario,
    on: Scenario,
    off_build_s: f64,
    on_build_s: f64,
    poses: usize,
    off_ms: f64,
    on_ms: f64,
    same_beliefs: bool,
}

/// Builds the floor of `spec` with `setting(false)` and then `setting(true)` (left on),
/// and times `poses` beliefs on each, alternately, `rounds` times.
fn two_builds(
    spec: &super::floor::FloorSpec,
    poses: usize,
    rounds: usize,
    setting: fn(bool),
    mut progress: impl FnMut(&str),
) -> Result<TwoBuilds, BenchError> {
    let build = |on: bool| {
        setting(on);
        let t = Instant::now();
        let s = super::scenario_for(spec, Default::default());
        setting(true);
        s.map(|s| (s, t.elapsed().as_secs_f64()))
    };
    progress("building with the setting off");
    let (off, off_build_s) = build(false)?;
    progress("building with the setting on");
    let (on, on_build_s) = build(true)?;
    let poses = super::belief::random_poses(&off, poses, 7);
    let (mut a, mut b) = (Vec::new(), Vec::new());
    let mut same = true;
    for round in 0..rounds {
        progress(&format!("round {} of {rounds}", round + 1));
        let mut beliefs = Vec::new();
        for (scenario, times) in [(&off, &mut a), (&on, &mut b)] {
            let t = Instant::now();
            let out: Vec<_> = poses.iter().map(|p| scenario.belief(p, None)).collect();
            times.push(t.elapsed().as_secs_f64() * 1e3);
            beliefs.push(out);
        }
        same &= beliefs[0].iter().zip(&beliefs[1]).all(|(x, y)| x.probabilities() == y.probabilities());
    }
    let (off_ms, on_ms) = (median(&mut a), median(&mut b));
    Ok(TwoBuilds { off, on, off_build_s, on_build_s, poses: poses.len(), off_ms, on_ms, same_beliefs: same })
}

pub fn bench_pages(
    map: &str,
    spec: &super::floor::FloorSpec,
    poses: usize,
    rounds: usize,
    progress: impl FnMut(&str),
) -> Result<PagesReport, BenchError> {
    let t = two_builds(spec, poses, rounds, set_huge_pages, progress)?;
    Ok(PagesReport {
        map: map.into(),
        regions: t.off.regions.len(),
        poses: t.poses,
        rounds,
        small_pages_ms: t.off_ms,
        huge_pages_ms: t.on_ms,
        ratio: t.off_ms / t.on_ms,
        small_pages_build_s: t.off_build_s,
        huge_pages_build_s: t.on_build_s,
        same_beliefs: t.same_beliefs,
    })
}

pub fn bench_storage(
    map: &str,
    spec: &super::floor::FloorSpec,
    poses: usize,
    rounds: usize,
    progress: impl FnMut(&str),
) -> Result<StorageReport, BenchError> {
    let t = two_builds(spec, poses, rounds, set_byte_storage, progress)?;
    let per_cell =
        |s: &Scenario| super::region_field_bytes(s) as f64 / (s.free_index().free_count() * s.regions.len()) as f64;
    Ok(StorageReport {
        map: map.into(),
        regions: t.off.regions.len(),
        poses: t.poses,
        rounds,
        narrow_ms: t.off_ms,
        byte_ms: t.on_ms,
        ratio: t.on_ms / t.off_ms,
        narrow_build_s: t.off_build_s,
        byte_build_s: t.on_build_s,
        narrow_bytes_per_free_cell_per_region: per_cell(&t.off),
        byte_bytes_per_free_cell_per_region: per_cell(&t.on),
        byte_fields: super::region_fields(&t.on).iter().filter(|f| f.is_byte()).count(),
        same_beliefs: t.same_beliefs,
    })
}
