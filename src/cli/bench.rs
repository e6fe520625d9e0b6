//! `foresight bench [--quick] [--json FILE]`: the performance benchmarks (BENCHMARKS.md).
//!
//! The measuring lives in `foresight::bench`; this file picks the sizes, reads the machine
//! description and resident memory from `/proc`, prints a summary and writes the JSON.

use anyhow::Context;
use foresight::bench::floor::FloorSpec;
use foresight::bench::load::{LoadReport, ScaleLoad};
use foresight::bench::{belief, build, placement, scenario_for, service, BeliefUpdateReport, Probes};
use foresight::core::scenario::{Scenario, Settings};
use serde_json::json;
use std::io::{BufRead, Write};
use std::path::PathBuf;
use std::time::Duration;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Small maps and few repetitions: a smoke run (seconds, also in a debug build).
    #[arg(long)]
    pub quick: bool,
    /// Write the results as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Run only these parts (default: all seven; `pages` only when named).
    #[arg(long, value_enum)]
    pub part: Vec<Part>,
    /// Side of the large square floor in metres (the 10,000 m² is 100).
    #[arg(long, default_value_t = 100.0)]
    pub side: f64,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    Belief,
    Build,
    Placement,
    Latency,
    Ingest,
    Scale,
    /// Part 3's latency with the Foxglove live view off, with a reading viewer, and with
    /// a viewer that never reads.
    View,
    /// Not part of "all": the scale floor built twice (4 KiB and huge pages, ~2 × 3.3 GB)
    /// and the belief update timed on both in one run.
    Pages,
    /// Not part of "all": the scale floor built twice (fields in 16 bits and in bytes,
    /// ~3.3 + 1.7 GB) and the belief update timed on both in one run.
    Storage,
    /// Not part of "all": three levels of part 2's floor joined by two lifts (~4 GB): start-up
    /// to the first building-wide belief, the memory the building adds, a belief across
    /// levels against one on a level.
    Levels,
    /// Not part of "all": two predictors of two floors behind a router, the cost of
    /// handing a person from one to the other.
    Handover,
}

/// Resident set size of this process, from `/proc/self/status` (`VmRSS`).
fn rss_bytes() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmRSS:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// CPU time (user + system, all threads) of this process, from `/proc/self/stat`.
fn cpu_seconds() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the command name (which is in parentheses and may contain spaces).
    let rest = &s[s.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let (utime, stime): (f64, f64) = (f.get(11)?.parse().ok()?, f.get(12)?.parse().ok()?);
    Some((utime + stime) / 100.0) // USER_HZ is 100 on Linux
}

fn probes() -> Probes {
    Probes { rss_bytes: Box::new(rss_bytes), cpu_seconds: Box::new(cpu_seconds) }
}

/// Starts the scale benchmark's load generator as a child process of this binary
/// (`foresight bench-load`), hands it `load` and waits for its `ready`; the returned
/// function waits for its report.
fn start_load_process(load: &ScaleLoad) -> Result<Box<dyn FnOnce() -> Result<LoadReport, String> + Send>, String> {
    let exe = std::env::current_exe().map_err(|e| format!("finding this executable: {e}"))?;
    let mut child = std::process::Command::new(exe)
        .arg("bench-load")
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .map_err(|e| format!("starting `foresight bench-load`: {e}"))?;
    let plan = serde_json::to_vec(load).map_err(|e| e.to_string())?;
    let mut stdin = child.stdin.take().expect("piped stdin");
    stdin.write_all(&plan).map_err(|e| format!("writing its plan: {e}"))?;
    drop(stdin);
    let mut out = std::io::BufReader::new(child.stdout.take().expect("piped stdout"));
    let mut line = String::new();
    out.read_line(&mut line).map_err(|e| format!("reading from it: {e}"))?;
    if line.trim() != "ready" {
        let _ = child.kill();
        return Err(format!("it said {:?} instead of `ready` (its errors are above)", line.trim()));
    }
    Ok(Box::new(move || {
        let mut rest = String::new();
        std::io::Read::read_to_string(&mut out, &mut rest).map_err(|e| format!("reading its report: {e}"))?;
        let status = child.wait().map_err(|e| e.to_string())?;
        if !status.success() {
            return Err(format!("it exited with {status} (its errors are above)"));
        }
        serde_json::from_str(&rest).map_err(|e| format!("its report {rest:?}: {e}"))
    }))
}

/// `foresight bench-load`: the child side of [`start_load_process`].
pub fn run_load_generator() -> anyhow::Result<()> {
    let load: ScaleLoad = serde_json::from_reader(std::io::stdin()).context("reading the load plan from stdin")?;
    let rt = tokio::runtime::Builder::new_multi_thread().enable_all().build()?;
    let report = rt.block_on(foresight::bench::load::run_load(&load, &cpu_seconds, || {
        println!("ready");
        let _ = std::io::stdout().flush();
    }))?;
    println!("{}", serde_json::to_string(&report)?);
    Ok(())
}

fn machine() -> serde_json::Value {
    let cpuinfo = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let model = cpuinfo
        .lines()
        .find(|l| l.starts_with("model name"))
        .and_then(|l| l.split(':').nth(1))
        .map(|s| s.trim().to_string())
        .unwrap_or_else(|| "unknown".into());
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    json!({
        "cores": cores,
        "cpu_model": model,
        "os": std::env::consts::OS,
        "arch": std::env::consts::ARCH,
        "debug_build": cfg!(debug_assertions),
    })
}

struct Sizes {
    /// (name, floor) for part 1.
    belief: Vec<(&'static str, FloorSpec)>,
    /// Poses of part 1: (a) times each once, (b) as many as fit its budget.
    belief_poses: usize,
    astar_budget: Duration,
    build: (&'static str, FloorSpec),
    build_runs: usize,
    placement: (&'static str, FloorSpec),
    placement_people: usize,
    placement_budget: Duration,
    latency_rounds: usize,
    /// People handed over in part 9.
    handovers: usize,
    /// Part 7: measured detections per mode and repetition, the warm-up, the repetitions.
    view_rounds: usize,
    view_warmup: usize,
    view_repetitions: usize,
    ingest_seconds: f64,
    /// Paced rates of part 4 and how long each is offered.
    ingest_rates: &'static [f64],
    ingest_paced_seconds: f64,
    scale: (&'static str, FloorSpec),
    scale_people: usize,
    scale_robots: usize,
    scale_seconds: f64,
}

fn sizes(quick: bool, side: f64) -> Sizes {
    if quick {
        Sizes {
            belief: vec![
                ("demo (config/demo)", FloorSpec::demo_like()),
                ("floor 400 m²", FloorSpec::building(20.0, 12)),
            ],
            belief_poses: 8,
            astar_budget: Duration::from_millis(200),
            build: ("floor 400 m²", FloorSpec::building(20.0, 8)),
            build_runs: 1,
            placement: ("floor 400 m²", FloorSpec::building(20.0, 12)),
            placement_people: 5,
            placement_budget: Duration::from_millis(50),
            latency_rounds: 100,
            handovers: 20,
            view_rounds: 100,
            view_warmup: 30,
            view_repetitions: 1,
            ingest_seconds: 0.5,
            ingest_rates: &[20e3, 40e3],
            ingest_paced_seconds: 0.2,
            scale: ("floor 400 m²", FloorSpec::building(20.0, 12)),
            scale_people: 20,
            scale_robots: 2,
            scale_seconds: 2.0,
        }
    } else {
        let big: &'static str = Box::leak(format!("floor {:.0} m²", side * side).into_boxed_str());
        Sizes {
            belief: vec![
                ("demo (config/demo)", FloorSpec::demo_like()),
                (big, FloorSpec::building(side, 100)),
                (big, FloorSpec::building(side, 500)),
            ],
            belief_poses: 1000,
            astar_budget: Duration::from_secs(20),
            build: (big, FloorSpec::building(side, 200)),
            build_runs: 3,
            placement: (big, FloorSpec::building(side, 100)),
            placement_people: 100,
            placement_budget: Duration::from_secs(3),
            latency_rounds: 2000,
            handovers: 200,
            view_rounds: 1000,
            view_warmup: 500,
            view_repetitions: 2,
            ingest_seconds: 3.0,
            ingest_rates: &service::INGEST_RATES,
            ingest_paced_seconds: 1.0,
            scale: (big, FloorSpec::building(side, 500)),
            scale_people: 1000,
            scale_robots: 100,
            scale_seconds: 10.0,
        }
    }
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let sz = sizes(args.quick, args.side);
    let machine = machine();
    eprintln!("machine: {machine}");
    let want = |p: Part| {
        (args.part.is_empty() && !matches!(p, Part::Pages | Part::Storage | Part::Levels | Part::Handover))
            || args.part.contains(&p)
    };
    let demo = Demo::default();
    let mut doc = json!({ "machine": machine, "quick": args.quick });
    let lengths_agree = core_parts(&sz, &want, &demo, &mut doc)?;
    service_parts(&sz, &want, &demo, &mut doc)?;
    let same_beliefs = large_building_parts(&args, &sz, &mut doc)?;
    doc["rss_mb_peak_end"] = json!(rss_bytes().map(|b| b as f64 / 1e6));
    let text = serde_json::to_string_pretty(&doc)?;
    match &args.json {
        Some(path) => std::fs::write(path, text + "\n").with_context(|| format!("writing {}", path.display()))?,
        None => println!("{text}"),
    }
    if !same_beliefs {
        anyhow::bail!("the beliefs differ between 4 KiB and huge pages, or 16-bit and byte storage (see the JSON)");
    }
    if !lengths_agree {
        anyhow::bail!("distance fields and A* disagree on a path length (see the JSON)");
    }
    Ok(())
}

/// The demo building, built once for the parts that use it (its fields are not free).
#[derive(Default)]
struct Demo(std::cell::OnceCell<std::sync::Arc<Scenario>>);

impl Demo {
    fn get(&self) -> anyhow::Result<std::sync::Arc<Scenario>> {
        if let Some(s) = self.0.get() {
            return Ok(std::sync::Arc::clone(s));
        }
        let s = std::sync::Arc::new(foresight::demo::demo::demo_scenario()?);
        Ok(std::sync::Arc::clone(self.0.get_or_init(|| s)))
    }
}

/// Parts 1, 2 and 6, the core alone: belief updates against A*, the field build,
/// placement rounds. Returns whether every path length agreed with A*.
fn core_parts(
    sz: &Sizes,
    want: &dyn Fn(Part) -> bool,
    demo: &Demo,
    doc: &mut serde_json::Value,
) -> anyhow::Result<bool> {
    let mut belief_rows: Vec<BeliefUpdateReport> = Vec::new();
    for (name, spec) in sz.belief.iter().filter(|_| want(Part::Belief)) {
        let s = if name.starts_with("demo") {
            demo.get()?
        } else {
            std::sync::Arc::new(scenario_for(spec, Settings::default()).with_context(|| format!("building {name}"))?)
        };
        let poses = belief::random_poses(&s, sz.belief_poses, 1);
        let row = belief::bench_belief_update(name, &s, &poses, sz.astar_budget, 3);
        eprintln!(
            "belief update  {name:>18}  {:>4} regions  field {:>12.0} ns  A* {:>14.0} ns  ratio {:>9.1}  lengths agree: {} (max diff {:.2e} m over {} paths)",
            row.regions, row.field_ns, row.astar_ns, row.ratio, row.lengths_agree, row.max_length_diff_m, row.paths_compared
        );
        belief_rows.push(row);
    }

    let (name, spec) = &sz.build;
    let fb =
        if want(Part::Build) { Some(build::bench_field_build(name, spec, sz.build_runs, &probes())?) } else { None };
    if let Some(fb) = &fb {
        eprintln!(
        "field build    {name:>18}  {:>4} regions  {} free cells  {:.2} s (median of {}; CPU {:.2} s)  {:.3} B/free cell/region held, RSS growth {:?} B/free cell/region, {} byte and {} wide fields",
        fb.regions, fb.free_cells, fb.seconds, fb.runs, fb.cpu_seconds.unwrap_or(f64::NAN), fb.bytes_per_free_cell_per_region, fb.rss_bytes_per_free_cell_per_region, fb.byte_fields, fb.wide_fields
    );
    }

    let (name, spec) = &sz.placement;
    let mut rows = Vec::new();
    if want(Part::Placement) {
        let s = scenario_for(spec, Settings::default())?;
        rows = placement::bench_placement(name, &s, sz.placement_people, &[1, 10, 100], sz.placement_budget, 3);
        for people in [sz.placement_people, 10 * sz.placement_people] {
            rows.extend(placement::bench_latency_placement(name, &s, people, &[1, 10, 100], sz.placement_budget, 3));
        }
    }
    for r in &rows {
        eprintln!(
            "placement {:>7} {name:>18}  {:>4} regions  {:>4} people  {:>4} robots  {} candidates  {:.2} ms (median of {})",
            r.objective, r.regions, r.people, r.robots, r.candidates, r.ms, r.runs
        );
    }

    doc["belief_update"] = json!(belief_rows);
    doc["field_build"] = json!(fb);
    doc["placement"] = json!(rows);
    Ok(belief_rows.iter().all(|r| r.lengths_agree))
}

/// Parts 3, 4, 5, 7 and 9, the node over Zenoh: latency (with and without the live view),
/// ingest, a building's scale, and a hand-over between two predictors.
fn service_parts(
    sz: &Sizes,
    want: &dyn Fn(Part) -> bool,
    demo: &Demo,
    doc: &mut serde_json::Value,
) -> anyhow::Result<()> {
    let rt = tokio::runtime::Builder::new_multi_thread().enable_all().build()?;
    let zenoh_latency = if want(Part::Latency) {
        let s = demo.get()?;
        let r = rt.block_on(service::bench_latency("demo (config/demo)", s, sz.latency_rounds))?;
        eprintln!(
            "latency        detection → belief p50 {:.0} µs p99 {:.0} µs max {:.0} µs; zenoh ping→pong p50 {:.0} µs p99 {:.0} µs; ratio p50 {:.2} p99 {:.2}; lost {} (of which came late {})",
            r.ours_p50_us, r.ours_p99_us, r.ours_max_us, r.zenoh_p50_us, r.zenoh_p99_us, r.ratio_p50, r.ratio_p99, r.lost, r.late
        );
        Some(r)
    } else {
        None
    };
    let view = if want(Part::View) {
        let s = demo.get()?;
        let r = rt.block_on(service::bench_view_latency(
            "demo (config/demo)",
            s,
            sz.view_rounds,
            sz.view_warmup,
            sz.view_repetitions,
        ))?;
        for (name, m, ratio) in [
            ("off", &r.off, None),
            ("reading viewer", &r.reading, Some((r.reading_ratio_p50, r.reading_ratio_p99))),
            ("slow viewer", &r.slow, Some((r.slow_ratio_p50, r.slow_ratio_p99))),
        ] {
            eprintln!(
                "live view      {name:>14}: detection → belief p50 {:.0} µs p99 {:.0} µs max {:.0} µs{}; lost {}, view queue dropped {}, {} channels, viewer got {:.2} messages per detection",
                m.p50_us, m.p99_us, m.max_us,
                ratio.map_or(String::new(), |(a, b)| format!(" (×{a:.2} / ×{b:.2} of off)")),
                m.lost, m.view_dropped, m.channels_subscribed, m.viewer_messages_per_detection
            );
        }
        Some(r)
    } else {
        None
    };
    let ingest = if want(Part::Ingest) {
        let s = demo.get()?;
        let rows = rt.block_on(service::bench_ingest(
            s,
            &[1, 100, 1000],
            sz.ingest_seconds,
            sz.ingest_rates,
            sz.ingest_paced_seconds,
        ))?;
        for r in &rows {
            eprintln!(
                "ingest         {:>5} people  flood: node {:>9.0}/s (dropped {}, stale {})  zenoh raw {:>9.0}/s  ratio {:.2}  (uncached route: zenoh {:>9.0}/s, ratio {:.2});  paced, without loss: node {:>7.0}/s  zenoh raw {:>7.0}/s  ratio {:.2}",
                r.people, r.per_second, r.dropped, r.stale, r.zenoh_raw_per_second, r.ratio, r.zenoh_uncached_per_second, r.ratio_uncached, r.sustained_per_second, r.zenoh_raw_sustained_per_second, r.sustained_ratio
            );
        }
        rows
    } else {
        Vec::new()
    };
    let scale = if want(Part::Scale) {
        let (name, spec) = &sz.scale;
        let s = std::sync::Arc::new(scenario_for(spec, Settings::default())?);
        let p = probes();
        let r = rt.block_on(service::bench_scale(
            name,
            s,
            sz.scale_people,
            sz.scale_robots,
            sz.scale_seconds,
            &p,
            &start_load_process,
        ))?;
        eprintln!(
            "scale          {name}  {} people  {} robots  {} regions: node CPU {} of one core (load generator's process: {}), RSS {} MB, beliefs {:.0}/s (received {:.0}/s), placements {:.1}/s (received {:.1}/s), detections {:.0}/s (dropped {}); core alone per round: beliefs {:.1} ms, placement {:.1} ms",
            r.people, r.robots, r.regions,
            r.cpu_share.map_or("n/a".to_string(), |c| format!("{c:.2}")),
            r.load.cpu_share.map_or("n/a".to_string(), |c| format!("{c:.2}")),
            r.rss_mb.map_or("n/a".to_string(), |m| format!("{m:.0}")), r.beliefs_per_second, r.load.beliefs_received_per_second, r.placements_per_second, r.load.placements_received_per_second, r.detections_per_second, r.detections_dropped,
            r.core_beliefs_ms, r.core_placement_ms
        );
        Some(r)
    } else {
        None
    };

    let handover = if want(Part::Handover) {
        let r = rt.block_on(service::bench_handover(demo.get()?, sz.handovers))?;
        eprintln!(
            "handover       two predictors (G; F1) behind a router: detection on the new level → its first belief p50 {:.0} µs p99 {:.0} µs max {:.0} µs; the next detection there p50 {:.0} µs p99 {:.0} µs; hand-off taken {:.0} µs p50 {:.0} µs p99 after the detection by the lift; {} hand-overs, lost {}",
            r.handover_p50_us, r.handover_p99_us, r.handover_max_us, r.same_level_p50_us, r.same_level_p99_us, r.exchange_p50_us, r.exchange_p99_us, r.handovers, r.lost
        );
        Some(r)
    } else {
        None
    };

    doc["zenoh_latency"] = json!(zenoh_latency);
    doc["view_latency"] = json!(view);
    doc["ingest"] = json!(ingest);
    doc["scale"] = json!(scale);
    doc["handover"] = json!(handover);
    Ok(())
}

/// The parts run only when named: huge pages, byte storage, and a building of three
/// levels. Returns whether the beliefs were the same with and without huge pages, and
/// with and without byte storage.
fn large_building_parts(args: &Args, sz: &Sizes, doc: &mut serde_json::Value) -> anyhow::Result<bool> {
    let pages = if args.part.contains(&Part::Pages) {
        let (name, spec) = &sz.scale;
        let r =
            foresight::bench::pages::bench_pages(name, spec, sz.scale_people, 10, |what| eprintln!("pages: {what}"))?;
        eprintln!(
            "pages          {name}  {} regions  {} beliefs per round: 4 KiB pages {:.1} ms, huge pages {:.1} ms (median of {}), ratio {:.2}; builds {:.1} s / {:.1} s; same beliefs: {}",
            r.regions, r.poses, r.small_pages_ms, r.huge_pages_ms, r.rounds, r.ratio, r.small_pages_build_s, r.huge_pages_build_s, r.same_beliefs
        );
        Some(r)
    } else {
        None
    };

    let storage = if args.part.contains(&Part::Storage) {
        // Quick: a floor long enough (220 m: every path from a region's goal to the far end
        // over 110 m) that all its fields are stored in bytes.
        let quick_floor = FloorSpec { height_m: 20.0, ..FloorSpec::building(220.0, 12) };
        let (name, spec) = if args.quick { ("floor 220 m × 20 m", &quick_floor) } else { (sz.scale.0, &sz.scale.1) };
        let r = foresight::bench::pages::bench_storage(name, spec, sz.scale_people, 10, |what| {
            eprintln!("storage: {what}")
        })?;
        eprintln!(
            "storage        {name}  {} regions  {} beliefs per round: 16 bits {:.1} ms, bytes {:.1} ms (median of {}), ratio {:.2}; builds {:.1} s / {:.1} s; {:.3} / {:.3} B per free cell per region ({} byte fields); same beliefs: {}",
            r.regions, r.poses, r.narrow_ms, r.byte_ms, r.rounds, r.ratio, r.narrow_build_s, r.byte_build_s,
            r.narrow_bytes_per_free_cell_per_region, r.byte_bytes_per_free_cell_per_region, r.byte_fields, r.same_beliefs
        );
        Some(r)
    } else {
        None
    };

    let levels = if args.part.contains(&Part::Levels) {
        let (side, regions) = if args.quick { (20.0, 8) } else { (args.side, 200) };
        let r = foresight::bench::levels::bench_levels(side, regions, if args.quick { 50 } else { 1000 }, &probes())?;
        eprintln!(
            "levels         3 × {side} m × {side} m, {} regions, {} lifts: first belief after {:.1} s (lifts {:.2} s); fields {:.0} MB, stops' fields {:.1} MB; belief {:.0} µs across levels vs {:.0} µs on one level (median of {})",
            r.regions, r.portals, r.first_belief_s, r.building_s, r.level_field_bytes as f64 / 1e6, r.stop_field_bytes as f64 / 1e6, r.building_belief_us, r.level_belief_us, r.poses
        );
        eprintln!(
            "levels         the predictor of L1 alone: first belief after {:.1} s, fields {:.0} MB (of the other levels' regions: {} built); same beliefs as the whole building: {}",
            r.partition_first_belief_s, r.partition_field_bytes as f64 / 1e6, r.partition_other_fields_built, r.partition_same_beliefs
        );
        Some(r)
    } else {
        None
    };

    doc["pages"] = json!(pages);
    doc["storage"] = json!(storage);
    doc["levels"] = json!(levels);
    Ok(pages.as_ref().is_none_or(|p| p.same_beliefs)
        && storage.as_ref().is_none_or(|s| s.same_beliefs)
        && levels.as_ref().is_none_or(|l| l.partition_same_beliefs))
}
