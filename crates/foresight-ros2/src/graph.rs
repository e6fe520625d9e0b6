//! rmw_zenoh's naming (`docs/design.md`, `liveliness_utils.cpp`, `attachment_helpers.cpp`):
//! data keys, liveliness tokens for the ROS graph, QoS in tokens, and the attachment every
//! sample carries.

use crate::typehash::TypeDescription;

/// `<domain>/<topic without leading/trailing slash>/<dds type name>/<type hash>`.
pub fn data_key(domain: u32, topic: &str, ty: &TypeDescription) -> String {
    format!("{domain}/{}/{}/{}", topic.trim_matches('/'), ty.dds_name(), ty.type_hash())
}

/// `/` replaced by `%`, as rmw_zenoh's `mangle_name`.
pub(crate) fn mangle(name: &str) -> String {
    name.replace('/', "%")
}

/// The QoS of an endpoint, as far as foresight sets it (deadline, lifespan and liveliness
/// stay at rmw_zenoh's defaults: infinite, infinite, automatic).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Qos {
    /// `RMW_QOS_POLICY_RELIABILITY_*`: 1 reliable, 2 best effort.
    pub reliability: u8,
    /// `RMW_QOS_POLICY_DURABILITY_*`: 1 transient local, 2 volatile.
    pub durability: u8,
    /// `RMW_QOS_POLICY_HISTORY_*`: 1 keep last, 2 keep all.
    pub history: u8,
    pub depth: u32,
}

impl Qos {
    /// rmw_zenoh's default profile (`detail/qos.cpp`: `RMW_ZENOH_DEFAULT_*`): reliable,
    /// transient local, keep last 42, the rest infinite or automatic. `qos_to_keyexpr`
    /// leaves every value equal to it empty, and `keyexpr_to_qos` reads an empty value as
    /// it, so a depth of 10 must be written or the graph shows 42.
    pub(crate) const RMW_ZENOH_DEFAULT: Qos = Qos { reliability: 1, durability: 1, history: 1, depth: 42 };

    /// foresight's publishers and subscribers: reliable, volatile, keep last 10 (rclcpp's
    /// `QoS(10)`, what a `ros2 topic pub`/`echo` uses).
    pub const ENDPOINT: Qos = Qos { reliability: 1, durability: 2, history: 1, depth: 10 };

    /// foresight's robot-pose subscribers: reliable, transient local, keep last 1, the QoS
    /// of Nav2 amcl's `amcl_pose` publisher and of its subscribers. Transient local because
    /// amcl publishes only as the robot moves: a subscriber that joins later (foresight
    /// restarted) gets the latest pose from the publisher's cache, and the graph shows the
    /// subscription as one that does.
    pub const POSE: Qos = Qos { reliability: 1, durability: 1, history: 1, depth: 1 };

    /// The QoS part of a token, as rmw_zenoh's `qos_to_keyexpr` (`detail/liveliness_utils.cpp`)
    /// writes it: `reliability:durability:history,depth:deadline_s,deadline_ns:lifespan_s,
    /// lifespan_ns:liveliness,lease_s,lease_ns`, each value that equals
    /// [`Qos::RMW_ZENOH_DEFAULT`] left empty.
    pub(crate) fn keyexpr(&self) -> String {
        let d = Qos::RMW_ZENOH_DEFAULT;
        let or_empty = |v: u32, default: u32| if v == default { String::new() } else { v.to_string() };
        format!(
            "{}:{}:{},{}:,:,:,,",
            or_empty(self.reliability.into(), d.reliability.into()),
            or_empty(self.durability.into(), d.durability.into()),
            or_empty(self.history.into(), d.history.into()),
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
    /// Node `name` in the root namespace and rcl's default enclave, the first node (id 0)
    /// of session `zid`.
    pub fn root(domain: u32, zid: String, name: &str) -> NodeIdentity {
        NodeIdentity { domain, zid, nid: 0, namespace: "/".into(), name: name.into(), enclave: "/".into() }
    }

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
pub(crate) fn publisher_topic(token: &str) -> Option<String> {
    let parts: Vec<&str> = token.split('/').collect();
    let ok = parts.len() >= 13 && parts[0] == "@ros2_lv" && parts[5] == "MP" && parts.iter().all(|p| !p.is_empty());
    ok.then(|| parts[9].replace('%', "/"))
}

/// An entity's GID as rmw_zenoh derives it (`Entity::Entity` in
/// `detail/liveliness_utils.cpp`): XXH3-128 of the whole liveliness token, its low 64 bits
/// then its high 64 bits, each little endian. It is the GID `ros2 topic info -v` lists and
/// a subscriber's `message_info.publisher_gid` shows.
pub fn gid_of(token: &str) -> [u8; 16] {
    xxhash_rust::xxh3::xxh3_128(token.as_bytes()).to_le_bytes()
}

/// The layout of the attachment every sample carries, by rmw_zenoh version (`[ros2]
/// attachment`): a setting, defined with the rest of `[ros2]`.
pub use foresight_adapter::settings::ros2::AttachmentFormat;

/// The attachment of every sample, in zenoh-ext's serialization: an i64 is 8 bytes little
/// endian; a string or a byte sequence is its length as a LEB128 varint, then its bytes.
/// [`AttachmentFormat::V1`]: the sequence number, the source timestamp (ns since the
/// epoch), the GID (33 bytes); [`AttachmentFormat::Legacy`]: the same, each after its label
/// (77 bytes).
pub fn attachment(format: AttachmentFormat, sequence: i64, timestamp_ns: i64, gid: &[u8; 16]) -> Vec<u8> {
    fn label(out: &mut Vec<u8>, name: &str) {
        // Every label is shorter than 128 bytes: its varint is one byte.
        out.push(name.len() as u8);
        out.extend_from_slice(name.as_bytes());
    }
    let labelled = format == AttachmentFormat::Legacy;
    let mut out = Vec::with_capacity(if labelled { 77 } else { 33 });
    if labelled {
        label(&mut out, "sequence_number");
    }
    out.extend_from_slice(&sequence.to_le_bytes());
    if labelled {
        label(&mut out, "source_timestamp");
    }
    out.extend_from_slice(&timestamp_ns.to_le_bytes());
    if labelled {
        label(&mut out, "source_gid");
    }
    out.push(16);
    out.extend_from_slice(gid);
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
        let t = node.token(1, EntityKind::Publisher, Some(("/r1/foresight/wait_pose", &POSE_STAMPED, Qos::ENDPOINT)));
        assert!(t.starts_with("@ros2_lv/3/abc/0/1/MP/%/%/foresight/%r1%foresight%wait_pose/geometry_msgs"), "{t}");
        assert!(t.ends_with("/:2:,10:,:,:,,"), "{t}");
    }

    /// `qos_to_keyexpr` by hand for a few profiles: each value that differs from reliable,
    /// transient local, keep last 42 is written, the separators always.
    #[test]
    fn qos_is_written_against_rmw_zenohs_default_profile() {
        assert_eq!(Qos::RMW_ZENOH_DEFAULT.keyexpr(), "::,:,:,:,,");
        assert_eq!(Qos::ENDPOINT.keyexpr(), ":2:,10:,:,:,,");
        assert_eq!(Qos::POSE.keyexpr(), "::,1:,:,:,,");
        let sensor = Qos { reliability: 2, durability: 2, history: 1, depth: 5 };
        assert_eq!(sensor.keyexpr(), "2:2:,5:,:,:,,");
        let all = Qos { history: 2, depth: 42, ..Qos::RMW_ZENOH_DEFAULT };
        assert_eq!(all.keyexpr(), "::2,:,:,:,,");
    }

    /// XXH3-128 against the reference implementation's published vectors (xxHash's
    /// `sanity_test_vectors.h`: the empty input, seed 0), and the GID's byte order.
    #[test]
    fn the_gid_is_xxh3_128_low_half_first() {
        let gid = gid_of("");
        let h: u128 = 0x99aa_06d3_0147_98d8_6001_c324_468d_497f;
        assert_eq!(gid[..8], (h as u64).to_le_bytes());
        assert_eq!(gid[8..], ((h >> 64) as u64).to_le_bytes());
        assert_ne!(gid_of("a"), gid_of("b"));
    }

    #[test]
    fn the_attachment_is_33_bytes_in_zenoh_ext_order() {
        let gid = [7u8; 16];
        let a = attachment(AttachmentFormat::V1, 5, -2, &gid);
        assert_eq!(a.len(), 33);
        assert_eq!(&a[..8], &[5, 0, 0, 0, 0, 0, 0, 0]);
        assert_eq!(&a[8..16], &[0xfe, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff]);
        assert_eq!(a[16], 16);
        assert_eq!(&a[17..], &gid);
    }

    /// The labelled layout by hand from `attachment_data_t::serialize_to_zbytes`: label
    /// (length, bytes), value, three times; the GID a 16-byte buffer with its length.
    #[test]
    fn the_legacy_attachment_labels_each_value() {
        let gid: [u8; 16] = std::array::from_fn(|i| i as u8);
        let a = attachment(AttachmentFormat::Legacy, 5, -2, &gid);
        let mut want = vec![15u8];
        want.extend_from_slice(b"sequence_number");
        want.extend_from_slice(&[5, 0, 0, 0, 0, 0, 0, 0]);
        want.push(16);
        want.extend_from_slice(b"source_timestamp");
        want.extend_from_slice(&[0xfe, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff]);
        want.push(10);
        want.extend_from_slice(b"source_gid");
        want.push(16);
        want.extend_from_slice(&gid);
        assert_eq!(a, want);
        assert_eq!(a.len(), 77);
        assert_eq!(AttachmentFormat::from_name("legacy"), Some(AttachmentFormat::Legacy));
        assert_eq!(AttachmentFormat::from_name("v2"), None);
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
        let t = node.token(9, EntityKind::Publisher, Some(("/robot1/amcl_pose", &POSE_STAMPED, Qos::ENDPOINT)));
        assert_eq!(publisher_topic(&t).as_deref(), Some("/robot1/amcl_pose"));
        let s = node.token(9, EntityKind::Subscriber, Some(("/robot1/amcl_pose", &POSE_STAMPED, Qos::ENDPOINT)));
        assert_eq!(publisher_topic(&s), None);
        assert_eq!(publisher_topic(&node.token(2, EntityKind::Node, None)), None);
    }
}
