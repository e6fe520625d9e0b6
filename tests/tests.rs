//! One integration-test binary (one link), ripgrep style: every suite is a module.
mod architecture;
#[cfg(feature = "bench")]
mod bench;
mod bridges;
mod building;
mod cli;
mod day;
mod eval;
mod faults;
mod learning;
mod live_view;
mod node;
mod record;
mod render;
mod rmf;
mod robustness;
mod security;
mod sim_cli;
mod util;
mod walks;
