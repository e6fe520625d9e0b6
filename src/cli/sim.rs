//! `foresight sim --out DIR [--seed N] [--kind office|home|demo]`: writes a synthetic
//! scenario directory (map.yaml, map.pgm, objects.yaml) that loads like a real one.

use anyhow::Context;
use foresight::sim::{demo_building, generate_floor, FloorKind};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Scenario directory to write (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Seed of the generator; the same seed always gives the same files.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Kind of floor; `demo` writes the built-in demo building and ignores the seed.
    #[arg(long, value_enum, default_value_t = Kind::Office)]
    pub kind: Kind,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Office,
    Home,
    Demo,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let floor = match args.kind {
        Kind::Office => generate_floor(FloorKind::Office, args.seed),
        Kind::Home => generate_floor(FloorKind::Home, args.seed),
        Kind::Demo => demo_building(),
    };
    if let Err(problem) = foresight::sim::validate_floor(&floor) {
        tracing::warn!("generated floor fails validation: {problem}");
    }
    foresight::files::writer::write_scenario(&args.out, &floor)
        .with_context(|| format!("writing scenario to {}", args.out.display()))?;
    println!(
        "wrote {}: {} rooms, {:.1} m² inside the walls, {} objects, map {}×{} cells at {} m",
        args.out.display(),
        floor.rooms.len(),
        floor.floor_area(),
        floor.objects.len(),
        floor.width,
        floor.height,
        floor.resolution
    );
    Ok(())
}
