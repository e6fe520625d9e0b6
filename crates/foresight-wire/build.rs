//! Compiles `proto/foresight/v1/*.proto` (at the workspace root, the contract other
//! programs are written against) with protox: pure Rust, no system `protoc`. Also writes
//! the descriptor set, which recordings and viewers embed as the messages' schema.
use prost::Message;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = "../../proto";
    let files = [
        "foresight/v1/geometry.proto",
        "foresight/v1/sensing.proto",
        "foresight/v1/prediction.proto",
        "foresight/v1/partition.proto",
    ];
    for f in &files {
        println!("cargo:rerun-if-changed={root}/{f}");
    }
    let fds = protox::compile(files, [root])?;
    let out = std::path::PathBuf::from(std::env::var("OUT_DIR")?);
    std::fs::write(out.join("foresight.v1.fds"), fds.encode_to_vec())?;
    prost_build::Config::new().compile_fds(fds)?;
    Ok(())
}
