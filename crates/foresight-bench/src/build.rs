//! Part 2: time and memory to build every distance field of a large floor.

use super::floor::{generate, FloorSpec};
use super::{median, scenario_from_floor, BenchError, FieldBuildReport, Probes};
use foresight_core::scenario::Settings;
use std::time::Instant;

/// Builds the scenario of `spec` `runs` times (fields eager, on every core) and reports
/// the median time, the bytes the fields hold, and the growth of resident memory over
/// the first build as read by `probes.rss_bytes`, and the process CPU time the builds
/// took by `probes.cpu_seconds` (the harness reads `/proc`; the library does not).
pub fn bench_field_build(
    map: &str,
    spec: &FloorSpec,
    runs: usize,
    probes: &Probes,
) -> Result<FieldBuildReport, BenchError> {
    let rss_bytes = &probes.rss_bytes;
    let floor = generate(spec)?;
    let mut seconds = Vec::new();
    let mut cpu = Vec::new();
    let mut report = None;
    for run in 0..runs.max(1) {
        let f = floor.clone();
        let before = rss_bytes();
        let cpu0 = (probes.cpu_seconds)();
        let t = Instant::now();
        let s = scenario_from_floor(f, Settings::default())?;
        seconds.push(t.elapsed().as_secs_f64());
        if let (Some(a), Some(b)) = (cpu0, (probes.cpu_seconds)()) {
            cpu.push(b - a);
        }
        if run == 0 {
            let after = rss_bytes();
            let free = s.free_index().free_count();
            let regions = s.regions.len();
            let fields = super::region_fields(&s);
            let bytes: usize = fields.iter().map(|f| f.heap_bytes()).sum();
            let denom = (free * regions) as f64;
            report = Some(FieldBuildReport {
                map: map.to_string(),
                cells: s.grid.len(),
                free_cells: free,
                regions,
                threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
                seconds: 0.0,
                cpu_seconds: None,
                runs: 0,
                bytes_per_free_cell_per_region: bytes as f64 / denom,
                byte_fields: fields.iter().filter(|f| f.is_byte()).count(),
                wide_fields: fields.iter().filter(|f| f.is_wide()).count(),
                rss_bytes_per_free_cell_per_region: before.zip(after).map(|(b, a)| a.saturating_sub(b) as f64 / denom),
                rss_mb_after: after.map(|a| a as f64 / 1e6),
            });
        }
        drop(s);
    }
    let mut report = report.expect("at least one run");
    report.runs = seconds.len();
    report.seconds = median(&mut seconds);
    report.cpu_seconds = (!cpu.is_empty()).then(|| median(&mut cpu));
    Ok(report)
}
