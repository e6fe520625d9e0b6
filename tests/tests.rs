//! One integration-test binary (one link), ripgrep style: every suite is a module.
mod architecture;
#[cfg(feature = "bench")]
mod bench;
mod cli;
mod eval;
mod node;
mod robustness;
mod security;
mod sim_cli;
mod util;
