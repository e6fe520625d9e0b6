//! foresight's rmw_zenoh attachments and GIDs against third-party implementations:
//! eclipse-zenoh's `zenoh.ext.z_serialize` (the serializer rmw_zenoh's C++ uses, in its
//! Python binding) for both attachment layouts, and the `xxhash` package's XXH3-128 for
//! the GID of a token.

use foresight_ros2::graph::{attachment, gid_of, AttachmentFormat};
use foresight_testkit::python;
use std::process::Command;

fn hex(b: &[u8]) -> String {
    b.iter().map(|b| format!("{b:02x}")).collect()
}

const SCRIPT: &str = r#"
import sys, xxhash, zenoh
from zenoh.ext import Int64, z_serialize
seq, stamp, gid, token = int(sys.argv[1]), int(sys.argv[2]), bytes.fromhex(sys.argv[3]), sys.argv[4]
# AttachmentData::serialize_to_zbytes (Jazzy >= 0.2.4, Kilted, Rolling >= 0.6.0).
print(z_serialize((Int64(seq), Int64(stamp), gid)).to_bytes().hex())
# attachment_data_t::serialize_to_zbytes (Jazzy 0.2.0-0.2.3): each value after its label.
print(z_serialize(("sequence_number", Int64(seq), "source_timestamp", Int64(stamp), "source_gid", gid)).to_bytes().hex())
# Entity::Entity: the GID is XXH3-128 of the token, low 64 bits first, little endian.
print(xxhash.xxh3_128_intdigest(token.encode()).to_bytes(16, "little").hex())
"#;

#[test]
fn attachments_and_gids_match_zenoh_ext_and_xxhash() {
    let Some(python) = python() else { return };
    let token = "@ros2_lv/0/1f2e3d4c5b6a79880011223344556677/0/3/MP/%/%/foresight/%robot1%foresight%wait_pose/\
                 geometry_msgs::msg::dds_::PoseStamped_/RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8/\
                 :2:,10:,:,:,,";
    let gid = gid_of(token);
    let (seq, stamp) = (41i64, 1_767_225_600_123_456_789i64);
    let out = Command::new(&python)
        .args(["-c", SCRIPT, &seq.to_string(), &stamp.to_string(), &hex(&gid), token])
        .output()
        .expect("python runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let lines: Vec<String> = String::from_utf8(out.stdout).unwrap().lines().map(str::to_owned).collect();
    assert_eq!(lines.len(), 3, "{lines:?}");
    assert_eq!(hex(&attachment(AttachmentFormat::V1, seq, stamp, &gid)), lines[0], "v1 layout");
    assert_eq!(hex(&attachment(AttachmentFormat::Legacy, seq, stamp, &gid)), lines[1], "legacy layout");
    assert_eq!(hex(&gid), lines[2], "GID");
}
