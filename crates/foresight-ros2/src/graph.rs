//! rmw_zenoh's naming (`docs/design.md`, `liveliness_utils.cpp`, `attachment_helpers.cpp`):
//! data keys, liveliness tokens for the ROS graph, QoS in tokens, and the attachment every
//! sample carries.

use crate::typehash::TypeDescription;
use sha2::{Digest, Sha256};

/// `<domain>/<topic without leading/trailing slash>/<dds type name>/<type hash>`.
pub fn data_key(domain: u32, topic: &str, ty: &TypeDescription) -> String {
    format!("{domain}/{}/{}/{}", topic.trim_matches('/'), ty.dds_name(), ty.type_hash())
}

/// `/` replaced by `%`, as rmw_zenoh's `mangle_name`.
pub fn mangle(name: &str) -> String {
    name.replace('/', "%")
}

/// The QoS part of a token, as `qos_to_keyexpr` writes it: every value that differs from
/// the default profile (reliable, volatile, keep last 10, no deadline/lifespan, automatic
/// liveliness) is written, the others left empty. foresight's endpoints use the default
/// profile except for the depth, written explicitly.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Qos {
    /// `RMW_QOS_POLICY_RELIABILITY_*`: 1 reliable, 2 best effort.
    pub reliability: u8,
    /// `RMW_QOS_POLICY_DURABILITY_*`: 1 transient local, 2 volatile.
    pub durability: u8,
    pub depth: u32,
}

impl Qos {
    pub const DEFAULT: Qos = Qos { reliability: 1, durability: 2, depth: 10 };

    pub fn keyexpr(&self) -> String {
        let d = Qos::DEFAULT;
        let or_empty = |v: u32, default: u32| if v == default { String::new() } else { v.to_string() };
        format!(
            "{}:{}:,{}:,:,:,,",
            or_empty(self.reliability.into(), d.reliability.into()),
            or_empty(self.durability.into(), d.durability.into()),
            or_empty(self.depth, d.depth),
        )
    }
}

/// What kind of graph entity a token announces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EntityKind {
    Node,
    Publisher,
    Subscriber,
}

impl EntityKind {
    fn tag(self) -> &'static str {
        match self {
            EntityKind::Node => "NN",
            EntityKind::Publisher => "MP",
            EntityKind::Subscriber => "MS",
        }
    }
}

/// The node foresight shows in the ROS graph.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NodeIdentity {
    pub domain: u32,
    /// The Zenoh session id, as `ZenohId`'s `Display` writes it.
    pub zid: String,
    pub nid: u64,
    /// `/` for the root namespace.
    pub namespace: String,
    pub name: String,
    /// `/` (rcl's default enclave).
    pub enclave: String,
}

impl NodeIdentity {
    /// `@ros2_lv/<domain>/<zid>/<nid>/<id>/<kind>/<enclave>/<namespace>/<node>[/<topic>/<type>/<hash>/<qos>]`.
    pub fn token(&self, id: u64, kind: EntityKind, topic: Option<(&str, &TypeDescription, Qos)>) -> String {
        let mut key = format!(
            "@ros2_lv/{}/{}/{}/{}/{}/{}/{}/{}",
            self.domain,
            self.zid,
            self.nid,
            id,
            kind.tag(),
            mangle(&self.enclave),
            mangle(&self.namespace),
            mangle(&self.name)
        );
        if let Some((name, ty, qos)) = topic {
            key.push_str(&format!("/{}/{}/{}/{}", mangle(name), ty.dds_name(), ty.type_hash(), qos.keyexpr()));
        }
        key
    }
}

/// The topic of a publisher's token (`MP`), demangled; `None` for other tokens. This is
/// how rmw_zenoh's graph cache reads a token (`Entity::make`): at least 13 parts, none
/// empty, the topic name in part 9.
pub fn publisher_topic(token: &str) -> Option<String> {
    let parts: Vec<&str> = token.split('/').collect();
    let ok = parts.len() >= 13 && parts[0] == "@ros2_lv" && parts[5] == "MP" && parts.iter().all(|p| !p.is_empty());
    ok.then(|| parts[9].replace('%', "/"))
}

/// A 16-byte GID derived from an entity's token (rmw_zenoh hashes the token too), so
/// that it is constant per endpoint and differs between endpoints.
pub fn gid_of(token: &str) -> [u8; 16] {
    Sha256::digest(token.as_bytes())[..16].try_into().expect("16 of 32 bytes")
}

/// The attachment of every sample, as rmw_zenoh's `AttachmentData::serialize_to_zbytes`
/// writes it with zenoh-ext's serializer: the sequence number and the source timestamp
/// (ns since the epoch) as i64 little-endian, then the GID as a sequence (its length as a
/// LEB128 varint, 16, then the bytes).
pub fn attachment(sequence: i64, timestamp_ns: i64, gid: &[u8; 16]) -> [u8; 33] {
    let mut out = [0u8; 33];
    out[..8].copy_from_slice(&sequence.to_le_bytes());
    out[8..16].copy_from_slice(&timestamp_ns.to_le_bytes());
    out[16] = 16;
    out[17..].copy_from_slice(gid);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::typehash::POSE_STAMPED;

    #[test]
    fn keys_and_tokens_are_spelled_as_rmw_zenoh_spells_them() {
        assert_eq!(
            data_key(0, "/robot1/goal_pose", &POSE_STAMPED),
            "0/robot1/goal_pose/geometry_msgs::msg::dds_::PoseStamped_/\
             RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8"
        );
        let node = NodeIdentity {
            domain: 3,
            zid: "abc".into(),
            nid: 0,
            namespace: "/".into(),
            name: "foresight".into(),
            enclave: "/".into(),
        };
        assert_eq!(node.token(0, EntityKind::Node, None), "@ros2_lv/3/abc/0/0/NN/%/%/foresight");
        let t = node.token(1, EntityKind::Publisher, Some(("/r1/foresight/wait_pose", &POSE_STAMPED, Qos::DEFAULT)));
        assert!(t.starts_with("@ros2_lv/3/abc/0/1/MP/%/%/foresight/%r1%foresight%wait_pose/geometry_msgs"), "{t}");
        assert!(t.ends_with("/::,:,:,:,,"), "{t}");
        let q = Qos { reliability: 2, durability: 1, depth: 1 };
        assert_eq!(q.keyexpr(), "2:1:,1:,:,:,,");
    }

    #[test]
    fn the_attachment_is_33_bytes_in_zenoh_ext_order() {
        let gid = [7u8; 16];
        let a = attachment(5, -2, &gid);
        assert_eq!(&a[..8], &[5, 0, 0, 0, 0, 0, 0, 0]);
        assert_eq!(&a[8..16], &[0xfe, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff]);
        assert_eq!(a[16], 16);
        assert_eq!(&a[17..], &gid);
        assert_ne!(gid_of("a"), gid_of("b"));
    }

    #[test]
    fn a_publishers_token_names_its_topic() {
        let node = NodeIdentity {
            domain: 0,
            zid: "1f".into(),
            nid: 2,
            namespace: "/".into(),
            name: "amcl".into(),
            enclave: "/".into(),
        };
        let t = node.token(9, EntityKind::Publisher, Some(("/robot1/amcl_pose", &POSE_STAMPED, Qos::DEFAULT)));
        assert_eq!(publisher_topic(&t).as_deref(), Some("/robot1/amcl_pose"));
        let s = node.token(9, EntityKind::Subscriber, Some(("/robot1/amcl_pose", &POSE_STAMPED, Qos::DEFAULT)));
        assert_eq!(publisher_topic(&s), None);
        assert_eq!(publisher_topic(&node.token(2, EntityKind::Node, None)), None);
    }
}
