//! LCM robots and hosts on the foresight service.
//!
//! - [`types`]: the types of `lcm/foresight.lcm` (package `foresight_lcm`), encoded and
//!   decoded as lcm-gen's code does (big-endian, 8-byte fingerprint first), with the
//!   fingerprint computed from the type's fields the way lcm-gen computes it.
//! - [`udpm`]: LCM's UDP multicast protocol: `udpm://` URLs, `LC02` short messages and
//!   `LC03` fragments both ways, and a bounded reassembly that counts every bad datagram.
//! - [`config`]: the `[lcm]` table of `foresight.toml`.
//! - [`adapter`]: the node adapter: robot states, detections, ranges and interactions in;
//!   placements and beliefs out.
//!
//! No maintained Rust LCM crate exists (the `lcm` crate is a binding to an old C
//! library), hence this small pure-Rust transport.
pub mod adapter;
pub mod config;
pub mod types;
pub mod udpm;

pub use adapter::{LcmAdapter, LcmStats};
pub use config::{LcmConfig, LcmConfigError};
