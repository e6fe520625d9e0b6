//! foresight: predicts where people in a building walk to (Bruckschen et al., "Predicting
//! Human Navigation Goals based on Bayesian Inference and Activity Regions") and tells
//! assistance robots where to wait for them.
//!
//! # Layout
//! - [`core`]: the method, pure (no I/O): geometry, occupancy grid, distance fields and the
//!   reference A*, objects, activity regions, interaction model, belief (Eq. 6–8) and
//!   placement (Eq. 9).
//! - [`proto`]: wire types generated from `proto/foresight/v1/*.proto`.
//! - [`eval`]: the benchmark of the paper's evaluation (Table 1, Fig. 8, Fig. 9, Sec. 5.4),
//!   pure like the core.
//! - [`bench`]: the measuring code of `foresight bench` (issue 5), no I/O.
//! - [`tracking`]: pure people tracking: decoded messages validated into observations,
//!   fusion (X_h, θ_h), one track per person. No Zenoh, no tokio, no clocks.
//! - [`node`]: the Zenoh service, a thin async shell: config, key expressions, codec, the
//!   predictor's event loop, and the simulated camera hosts and robots of the demo.
//! - [`sim`]: generated office and home floors for the benchmark, and the demo building.
//! - [`files`]: the only module doing file I/O: scenario loaders and writers.
//! - `cli`: the `foresight` command line, one file per subcommand (binary edge, anyhow).
pub mod bench;
pub mod core;
pub mod eval;
pub mod files;
pub mod node;
pub mod render;
pub mod sim;
pub mod tracking;

pub mod proto {
    //! Wire types generated from `proto/foresight/v1/*.proto` (package `foresight.v1`).
    //! Core types are not wire types: conversions are written by hand at the boundary.
    include!(concat!(env!("OUT_DIR"), "/foresight.v1.rs"));
}
