//! Everything that touches the file system: scenario loaders and writers. The rest of the
//! library is pure and works on the types these produce.
pub mod writer;
