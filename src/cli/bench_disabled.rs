//! `foresight bench` in a binary built without the performance harness (the `bench`
//! feature, off by default so that the production binary does not carry it).

/// Accepts whatever `foresight bench` would, to say how to get it.
#[derive(clap::Args)]
pub struct Args {
    #[arg(trailing_var_arg = true, allow_hyphen_values = true, hide = true)]
    rest: Vec<String>,
}

const HOW: &str = "this foresight was built without the performance harness; \
                   run `cargo run --release --features bench -- bench ...`";

pub fn run(_: Args) -> anyhow::Result<()> {
    anyhow::bail!(HOW)
}

pub fn run_load_generator() -> anyhow::Result<()> {
    anyhow::bail!(HOW)
}
