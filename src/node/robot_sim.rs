//! Simulated robots.
