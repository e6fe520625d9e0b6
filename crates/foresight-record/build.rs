//! Compiles the recording's own messages (`proto/foresight/record/v1/record.proto`) and
//! writes one descriptor set with them and the wire contract (`proto/foresight/v1`), the
//! schema every channel of a recording embeds.
use prost::Message;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (wire, own) = ("../../proto", "proto");
    let wire_files = ["foresight/v1/geometry.proto", "foresight/v1/sensing.proto", "foresight/v1/prediction.proto"];
    let own_files = ["foresight/record/v1/record.proto"];
    for f in wire_files {
        println!("cargo:rerun-if-changed={wire}/{f}");
    }
    for f in own_files {
        println!("cargo:rerun-if-changed={own}/{f}");
    }
    let all = protox::compile(wire_files.iter().chain(&own_files), [wire, own])?;
    let out = std::path::PathBuf::from(std::env::var("OUT_DIR")?);
    std::fs::write(out.join("recording.fds"), all.encode_to_vec())?;
    let mine = protox::compile(own_files, [own])?;
    prost_build::Config::new().compile_fds(mine)?;
    Ok(())
}
