//! `foresight render DIR [--pose X,Y,THETA] [--last-object ID] --out FILE.svg`.

use super::common::{last_region, parse_pose, ScenarioArgs};
use anyhow::Context;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Draw the belief for a person at X,Y,THETA.
    #[arg(long, allow_hyphen_values = true)]
    pub pose: Option<String>,
    #[arg(long)]
    pub last_object: Option<String>,
    /// Output SVG file.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let loaded = args.scenario.load()?;
    let s = &loaded.scenario;
    let last = last_region(args.last_object.as_deref(), s)?;
    let observation = match &args.pose {
        Some(p) => {
            let pose = parse_pose(p, s)?;
            let belief = s.belief(&pose, last);
            Some((pose, belief))
        }
        None => None,
    };
    let svg = foresight::render::render_svg(s, observation.as_ref().map(|(p, b)| (p, b)));
    std::fs::write(&args.out, svg).with_context(|| format!("{}: cannot write", args.out.display()))?;
    println!("wrote {}", args.out.display());
    Ok(())
}
