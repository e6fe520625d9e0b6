//! The benchmark of the paper's evaluation (Sec. 5, docs/method.md §6–7): Table 1, the
//! false-observation sweep (Fig. 8), the convergence of the belief (Fig. 9) and the
//! robot's arrival lead (Sec. 5.4), for the paper's method and both baselines.
//!
//! Pure: no files, no clocks; scenarios and tables come in, numbers come out, progress
//! goes through [`Progress`]. Deterministic given the seed.
//!
//! # Layout
//! - [`behaviour`]: the true class-to-class behaviour, the training sequences it yields.
//! - `floor`: a scenario prepared for evaluation (per-object fields, distance tables).
//! - [`walk`]: test transitions and the trajectories walked between them.
//! - `trajectory`: timed poses, which of them are predicted on.
//! - [`methods`]: the [`methods::Method`] trait and the five methods of Table 1.
//! - [`fit`]: Eq. 6's and the filter's parameters fitted to a floor's training walks.
//! - [`metrics`]: accuracy, top 5 %, distance; Fig. 9 convergence.
//! - `noise`: false observations; `lead`: the robot simulation.
//! - [`bench`]: the runner; [`report`]: aggregation and the JSON document; [`plot`]: SVG.
pub mod behaviour;
pub mod building;
#[cfg(test)]
mod file_round_trips;
pub mod fit;
mod floor;
mod lead;
pub mod learn;
pub mod methods;
pub mod metrics;
mod noise;
pub mod plot;
pub mod report;
pub mod runner;
pub mod sweep;
#[cfg(test)]
pub(crate) mod testutil;
pub mod walk;

pub use floor::{Floor, GoalKind};
pub use report::Report;
pub use runner::{run, BenchConfig, FloorSource, NoProgress, Progress};
