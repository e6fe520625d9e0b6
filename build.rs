//! Compiles `proto/foresight/v1/*.proto` with protox (pure Rust, no system `protoc`).
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let files = [
        "proto/foresight/v1/geometry.proto",
        "proto/foresight/v1/sensing.proto",
        "proto/foresight/v1/prediction.proto",
    ];
    for f in &files {
        println!("cargo:rerun-if-changed={f}");
    }
    let fds = protox::compile(files, ["proto"])?;
    prost_build::Config::new().compile_fds(fds)?;
    Ok(())
}
