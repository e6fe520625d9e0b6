//! One integration-test binary (one link), ripgrep style: every suite is a module.
mod architecture;
mod bridges;
#[cfg(feature = "bench")]
mod bench;
mod cli;
mod eval;
mod node;
mod sim_cli;
mod util;
