//! One integration-test binary (one link), ripgrep style: every suite is a module.
mod bench;
mod cli;
mod node;
mod sim_cli;
mod util;
