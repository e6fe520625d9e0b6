//! The prediction core: map, semantic objects, activity regions, interaction model,
//! distance fields, belief and placement. Pure: no files, no network, no clocks.
pub mod astar;
pub mod belief;
pub mod field;
pub mod filter;
pub mod geometry;
pub mod grid;
pub mod model;
pub mod objects;
pub mod pages;
pub mod placement;
pub mod regions;
pub mod scenario;
