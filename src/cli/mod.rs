//! One file per subcommand; each exposes `Args` (clap) and `run(args)`.

use clap::{Parser, Subcommand};

#[cfg(feature = "bench")]
pub mod bench;
#[cfg(not(feature = "bench"))]
#[path = "bench_disabled.rs"]
pub mod bench;
mod building;
pub mod certs;
mod common;
pub mod day;
mod day_building;
pub mod demo;
pub mod eval;
mod live;
pub mod model;
pub mod predict;
mod recording;
pub mod regions;
pub mod render;
pub mod replay;
pub mod run;
pub mod sim;

#[derive(Parser)]
#[command(name = "foresight", version, about = "Predicts human navigation goals and places assistance robots")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand)]
pub enum Command {
    /// A development CA, certificates and configs for mutual TLS and access control.
    Certs(certs::Args),
    /// The paper's benchmark: Table 1, the noise sweep (Fig. 8), Fig. 9, the robot lead.
    Eval(eval::Args),
    /// A day in the building: every placement policy on the same days, assistance latency.
    Day(day::Args),
    /// Benchmarks: distance fields vs per-update A*, field build, placement (BENCHMARKS.md).
    Bench(bench::Args),
    /// Everything in one process on the demo building: predictor, synthetic people, two robots.
    Demo(demo::Args),
    /// The activity regions of a scenario.
    Regions(regions::Args),
    /// One belief over the next navigation goal, with per-region details.
    Predict(predict::Args),
    /// A picture (SVG or PNG) of the map, objects, regions and belief; or PNGs of a recording.
    Render(render::Args),
    /// The interaction counts a site has learned online: show, export, reset.
    Model(model::Args),
    /// A recording's inputs through the engine again (MCAP), offline; compares or writes the outputs.
    Replay(replay::Args),
    /// The service: a Zenoh node, until SIGINT/SIGTERM.
    Run(run::Args),
    /// Writes a synthetic scenario directory (office or home floor, or the demo building).
    Sim(sim::Args),
    /// The scale benchmark's load generator, started by `foresight bench` as a child
    /// process: a plan as JSON on stdin, `ready` and then a report as JSON on stdout.
    #[command(hide = true)]
    BenchLoad,
}

/// Lets a report command die quietly when its reader goes away (`foresight regions X | head`),
/// as Unix tools do. Not for the service: a closed socket must never kill the node.
fn die_on_broken_pipe() {
    #[cfg(unix)]
    // SAFETY: restoring the default disposition of SIGPIPE before any thread is started.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

pub fn dispatch(cli: Cli) -> anyhow::Result<()> {
    if matches!(cli.command, Command::Regions(_) | Command::Predict(_) | Command::Render(_)) {
        die_on_broken_pipe();
    }
    match cli.command {
        Command::Certs(a) => certs::run(a),
        Command::Eval(a) => eval::run_cmd(a),
        Command::Day(a) => day::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Demo(a) => demo::run(a),
        Command::Regions(a) => regions::run(a),
        Command::Predict(a) => predict::run(a),
        Command::Render(a) => render::run(a),
        Command::Model(a) => model::run(a),
        Command::Replay(a) => replay::run(a),
        Command::Run(a) => run::run(a),
        Command::Sim(a) => sim::run(a),
        Command::BenchLoad => bench::run_load_generator(),
    }
}
