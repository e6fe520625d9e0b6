//! The adapter contract lives in `foresight-adapter`, below the transports; the node
//! re-exports it for embedders that start a node and plug adapters into it.
pub use foresight_adapter::*;
