//! One file per subcommand; each exposes `Args` (clap) and `run(args)`.

use clap::{Parser, Subcommand};

pub mod sim;

#[derive(Parser)]
#[command(name = "foresight", version, about = "Predicts human navigation goals and places assistance robots")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand)]
pub enum Command {
    /// Writes a synthetic scenario directory (office or home floor, or the demo building).
    Sim(sim::Args),
}

pub fn dispatch(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Sim(args) => sim::run(args),
    }
}
