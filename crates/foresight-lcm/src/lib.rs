//! LCM robots and hosts on the foresight service.
//!
//! - [`types`]: the types of `lcm/foresight.lcm` (package `foresight_lcm`), generated
//!   from that file by `build.rs`: structs, lcm-gen's fingerprints, and encoders and
//!   decoders byte for byte as lcm-gen's code (big-endian, 8-byte fingerprint first).
//! - [`udpm`]: LCM's UDP multicast protocol: `udpm://` URLs, `LC02` short messages and
//!   `LC03` fragments both ways, and a bounded reassembly that counts every bad datagram.
//! - `config`: the channels of a site; the `[lcm]` table of `foresight.toml` is
//!   [`LcmConfig`], read and checked with the whole file (`foresight_adapter::settings`).
//! - `adapter`: the node adapter: robot states, detections, ranges and interactions in;
//!   placements and beliefs out.
//!
//! No maintained Rust LCM crate or code generator exists (the `lcm` crate is a binding
//! to an old C library; lcm-gen emits no Rust), hence this small pure-Rust transport and
//! the generator in `build.rs`.
mod adapter;
mod config;
pub mod types;
pub mod udpm;

pub use adapter::{LcmAdapter, LcmStats};
pub use config::{LcmConfig, LcmConfigError};
