//! A day in the building: does foresight get robots there first?
//!
//! People follow activity chains drawn from a behaviour table (dwell at an object, walk
//! human-like to an object of the next class); M robots drive along shortest paths and are
//! re-targeted at every placement round. People are observed the way the service observes
//! them (detections and interactions → tracker → engine → beliefs → placements), in
//! simulated time. Eight policies run on the same days ([`sim::Policy`]); every arrival at
//! a goal region is timed ([`sim::Arrival`]) and summarised ([`report`]).
//!
//! Pure and deterministic per seed: no clock, no sleeps, no files, no network. The
//! coordinated policies talk to the service through [`sim::Service`], so the same day can
//! be driven through the Zenoh node elsewhere and must give the same figures.
//!
//! # Layout
//! - [`plan`]: the day (people's segments, robot starts), drawn once per seed.
//! - [`sim`]: one policy on one day.
//! - `route`: robots' shortest paths; a target in another connected component of the
//!   free space costs no search.
//! - [`report`]: statistics, bootstrap intervals, JSON shape, table, SVG.
//! - [`building`]: the day in a building of several levels (lifts and stairs), with the
//!   policies that ask whether robots should ride the lifts.

pub mod building;
pub mod plan;
pub mod report;
mod route;
pub mod sim;

pub use building::{run_building, BuildingDay, BuildingPolicy};
pub use plan::{days, Day, DayError, DaySettings};
pub use report::{DayReport, PolicySummary, Run};
pub use sim::{run, run_service, Arrival, EngineService, Outcome, Policy, Service};

#[cfg(test)]
mod tests;
