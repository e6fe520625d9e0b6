//! The simulated fleet around the node, over Zenoh: camera hosts whose people walk between
//! the building's objects ([`synthetic`]), robots that drive to their placements
//! ([`robot_sim`]), and `foresight demo`, the node with both in one process ([`demo`]).
//! Shared by the demo, the examples and the tests; the service itself (`foresight-node`)
//! knows none of it.

pub mod demo;
pub mod robot_sim;
pub mod synthetic;
