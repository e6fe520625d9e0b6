//! One file per subcommand; each exposes `Args` (clap) and `run(args)`.

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "foresight", version, about = "Predicts human navigation goals and places assistance robots")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand)]
pub enum Command {}

pub fn dispatch(cli: Cli) -> anyhow::Result<()> {
    match cli.command {}
}
