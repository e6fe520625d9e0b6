//! foresight's prediction core: map, semantic objects, activity regions, interaction model,
//! distance fields, belief (Eq. 6–8) and the goal filter, placement (Eq. 9), people
//! tracking. Pure: no files, no network, no clocks, no zenoh, tokio or protobuf (the
//! compiler checks it: this crate does not depend on them).
//!
//! The entry point is [`scenario::Scenario`]: built once from a grid, objects, a model and
//! [`scenario::Settings`] (with the thread count the host program chooses), validated, then
//! queried without errors: [`Scenario::belief`](scenario::Scenario::belief),
//! [`Scenario::place`](scenario::Scenario::place). [`tracking::Tracker`] turns
//! observations into one track per person; [`filter::GoalFilter`] is the recursive
//! alternative to the paper's per-pose belief.
pub mod astar;
pub mod belief;
pub mod building;
pub mod components;
pub mod field;
pub mod filter;
pub mod geometry;
pub mod grid;
pub mod habits;
mod heading;
pub mod model;
pub mod objects;
pub mod pages;
pub mod placement;
pub mod prior_choice;
pub mod regions;
pub mod scenario;
pub mod tracking;
pub mod trajectory;
mod travel;
