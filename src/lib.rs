//! foresight: predicts where people in a building walk to (Bruckschen et al., "Predicting
//! Human Navigation Goals based on Bayesian Inference and Activity Regions") and tells
//! assistance robots where to wait for them.
//!
//! This package is the service and the `foresight` command; the work lives in the
//! workspace's crates, re-exported here under short names for programs that want the
//! whole system (ARCHITECTURE.md draws the graph):
//! - [`core`] (`foresight-core`): the method, pure: map, regions, model, fields, belief,
//!   goal filter, placement, people tracking.
//! - [`engine`] (`foresight-engine`): the service's decisions, sans-IO, in explicit time.
//! - [`wire`] (`foresight-wire`): the protobuf contract and its conversions; [`proto`].
//! - [`files`] (`foresight-files`): scenario directories and tables on disk.
//! - [`sim`] (`foresight-sim`): generated floors and the demo building.
//! - [`eval`] (`foresight-eval`): the paper's evaluation.
//! - [`node`] (`foresight-node`): the Zenoh node around the engine.
//! - [`demo`] (`foresight-demo`): the simulated fleet (camera hosts, robots) and `foresight demo`.
//! - [`record`] (`foresight-record`): MCAP recordings of the node and their replay.
//! - [`foxglove`] (`foresight-foxglove`): the live view on a Foxglove WebSocket server.
//! - [`render`]: SVG and PNG pictures of a scenario, beliefs and robots.
//! - [`recorder_tap`]: a recorder plugged into the node.
//! - [`certs`]: development certificates and configs (`foresight certs`).
//!
//! An embedder who only predicts depends on `foresight-core` alone.
pub use foresight_adapter as adapter;
#[cfg(feature = "bench")]
pub use foresight_bench as bench;
pub use foresight_core as core;
pub use foresight_demo as demo;
pub use foresight_engine as engine;
pub use foresight_eval as eval;
pub use foresight_files as files;
pub use foresight_foxglove as foxglove;
pub use foresight_lcm as lcm;
pub use foresight_node as node;
pub use foresight_record as record;
pub use foresight_ros2 as ros2;
pub use foresight_sim as sim;
pub use foresight_wire as wire;
pub use foresight_wire::proto;

pub mod certs;
pub mod recorder_tap;
pub mod render;
