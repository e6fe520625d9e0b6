//! ROS 2 type hashes (`RIHS01_<sha256>`), computed as `rosidl_generator_type_description`
//! computes them (REP 2011): the SHA-256 of the JSON of the type's description and of
//! every type it references (sorted by name), without default values or comments,
//! serialised as Python's `json.dumps` does with separators `", "` and `": "`.

use sha2::{Digest, Sha256};

/// `type_id`s of `type_description_interfaces/msg/FieldType`.
pub mod id {
    pub(crate) const NESTED: u8 = 1;
    pub(crate) const UINT8: u8 = 3;
    pub(crate) const INT32: u8 = 6;
    pub(crate) const UINT32: u8 = 7;
    pub(crate) const UINT64: u8 = 9;
    pub(crate) const FLOAT: u8 = 10;
    pub(crate) const DOUBLE: u8 = 11;
    pub(crate) const BOOLEAN: u8 = 15;
    pub(crate) const STRING: u8 = 17;
    /// Added to an element's id for a fixed-size array.
    pub(crate) const ARRAY: u8 = 48;
    /// Added to an element's id for an unbounded sequence.
    pub(crate) const SEQUENCE: u8 = 144;
}

/// One field: name, type id, capacity (fixed arrays), nested type name (`pkg/msg/Name`).
#[derive(Debug, Clone, Copy)]
pub struct Field {
    pub name: &'static str,
    pub type_id: u8,
    pub capacity: u64,
    pub nested: &'static str,
}

const fn f(name: &'static str, type_id: u8) -> Field {
    Field { name, type_id, capacity: 0, nested: "" }
}
const fn n(name: &'static str, nested: &'static str) -> Field {
    Field { name, type_id: id::NESTED, capacity: 0, nested }
}
/// An unbounded sequence of a nested type (`Location[] path`).
const fn ns(name: &'static str, nested: &'static str) -> Field {
    Field { name, type_id: id::NESTED + id::SEQUENCE, capacity: 0, nested }
}

/// A message type: its full name (`pkg/msg/Name`) and fields.
#[derive(Debug)]
pub struct TypeDescription {
    pub name: &'static str,
    pub fields: &'static [Field],
}

pub(crate) static TIME: TypeDescription =
    TypeDescription { name: "builtin_interfaces/msg/Time", fields: &[f("sec", id::INT32), f("nanosec", id::UINT32)] };
pub static HEADER: TypeDescription = TypeDescription {
    name: "std_msgs/msg/Header",
    fields: &[n("stamp", "builtin_interfaces/msg/Time"), f("frame_id", id::STRING)],
};
pub static BOOL: TypeDescription = TypeDescription { name: "std_msgs/msg/Bool", fields: &[f("data", id::BOOLEAN)] };
pub(crate) static POINT: TypeDescription = TypeDescription {
    name: "geometry_msgs/msg/Point",
    fields: &[f("x", id::DOUBLE), f("y", id::DOUBLE), f("z", id::DOUBLE)],
};
pub(crate) static QUATERNION: TypeDescription = TypeDescription {
    name: "geometry_msgs/msg/Quaternion",
    fields: &[f("x", id::DOUBLE), f("y", id::DOUBLE), f("z", id::DOUBLE), f("w", id::DOUBLE)],
};
pub static POSE: TypeDescription = TypeDescription {
    name: "geometry_msgs/msg/Pose",
    fields: &[n("position", "geometry_msgs/msg/Point"), n("orientation", "geometry_msgs/msg/Quaternion")],
};
pub(crate) static POSE2D: TypeDescription = TypeDescription {
    name: "geometry_msgs/msg/Pose2D",
    fields: &[f("x", id::DOUBLE), f("y", id::DOUBLE), f("theta", id::DOUBLE)],
};
pub static POSE_STAMPED: TypeDescription = TypeDescription {
    name: "geometry_msgs/msg/PoseStamped",
    fields: &[n("header", "std_msgs/msg/Header"), n("pose", "geometry_msgs/msg/Pose")],
};
pub(crate) static POSE_WITH_COVARIANCE: TypeDescription = TypeDescription {
    name: "geometry_msgs/msg/PoseWithCovariance",
    fields: &[
        n("pose", "geometry_msgs/msg/Pose"),
        Field { name: "covariance", type_id: id::DOUBLE + id::ARRAY, capacity: 36, nested: "" },
    ],
};
pub static POSE_WITH_COVARIANCE_STAMPED: TypeDescription = TypeDescription {
    name: "geometry_msgs/msg/PoseWithCovarianceStamped",
    fields: &[n("header", "std_msgs/msg/Header"), n("pose", "geometry_msgs/msg/PoseWithCovariance")],
};
/// `ros2/foresight_msgs/msg/GoalBelief.msg`.
pub static GOAL_BELIEF: TypeDescription = TypeDescription {
    name: "foresight_msgs/msg/GoalBelief",
    fields: &[
        n("header", "std_msgs/msg/Header"),
        f("person_id", id::STRING),
        n("person_pose", "geometry_msgs/msg/Pose2D"),
        f("has_last_region", id::BOOLEAN),
        f("last_region_id", id::UINT32),
        f("region_ids", id::UINT32 + id::SEQUENCE),
        f("probabilities", id::DOUBLE + id::SEQUENCE),
        f("level", id::STRING),
    ],
};

/// `rmf_fleet_msgs/msg/Location.msg` of open-rmf's `rmf_internal_msgs` (copied, with its
/// licence, in `tests/fixtures/rmf/`).
pub static RMF_LOCATION: TypeDescription = TypeDescription {
    name: "rmf_fleet_msgs/msg/Location",
    fields: &[
        n("t", "builtin_interfaces/msg/Time"),
        f("x", id::FLOAT),
        f("y", id::FLOAT),
        f("yaw", id::FLOAT),
        f("obey_approach_speed_limit", id::BOOLEAN),
        f("approach_speed_limit", id::FLOAT),
        f("level_name", id::STRING),
        f("index", id::UINT64),
    ],
};
/// `rmf_fleet_msgs/msg/RobotMode.msg` (its `MODE_*` constants are not part of the hash).
pub static RMF_ROBOT_MODE: TypeDescription = TypeDescription {
    name: "rmf_fleet_msgs/msg/RobotMode",
    fields: &[f("mode", id::UINT32), f("mode_request_id", id::UINT64), f("performing_action", id::STRING)],
};
/// `rmf_fleet_msgs/msg/RobotState.msg`.
pub static RMF_ROBOT_STATE: TypeDescription = TypeDescription {
    name: "rmf_fleet_msgs/msg/RobotState",
    fields: &[
        f("name", id::STRING),
        f("model", id::STRING),
        f("task_id", id::STRING),
        f("seq", id::UINT64),
        n("mode", "rmf_fleet_msgs/msg/RobotMode"),
        f("battery_percent", id::FLOAT),
        n("location", "rmf_fleet_msgs/msg/Location"),
        ns("path", "rmf_fleet_msgs/msg/Location"),
    ],
};
/// `rmf_fleet_msgs/msg/FleetState.msg`: what every RMF fleet adapter publishes on `/fleet_states`.
pub static RMF_FLEET_STATE: TypeDescription = TypeDescription {
    name: "rmf_fleet_msgs/msg/FleetState",
    fields: &[f("name", id::STRING), ns("robots", "rmf_fleet_msgs/msg/RobotState")],
};
/// `rmf_task_msgs/msg/ApiRequest.msg`: a JSON request of RMF's task API.
pub static RMF_API_REQUEST: TypeDescription = TypeDescription {
    name: "rmf_task_msgs/msg/ApiRequest",
    fields: &[f("json_msg", id::STRING), f("request_id", id::STRING)],
};
/// `rmf_task_msgs/msg/ApiResponse.msg`.
pub static RMF_API_RESPONSE: TypeDescription = TypeDescription {
    name: "rmf_task_msgs/msg/ApiResponse",
    fields: &[f("type", id::UINT8), f("json_msg", id::STRING), f("request_id", id::STRING)],
};

static KNOWN: [&TypeDescription; 17] = [
    &TIME,
    &HEADER,
    &BOOL,
    &POINT,
    &QUATERNION,
    &POSE,
    &POSE2D,
    &POSE_STAMPED,
    &POSE_WITH_COVARIANCE,
    &POSE_WITH_COVARIANCE_STAMPED,
    &GOAL_BELIEF,
    &RMF_LOCATION,
    &RMF_ROBOT_MODE,
    &RMF_ROBOT_STATE,
    &RMF_FLEET_STATE,
    &RMF_API_REQUEST,
    &RMF_API_RESPONSE,
];

fn lookup(name: &str) -> &'static TypeDescription {
    KNOWN.iter().find(|t| t.name == name).unwrap_or_else(|| panic!("{name} is described in KNOWN"))
}

fn json_of(t: &TypeDescription) -> String {
    let fields: Vec<String> = t
        .fields
        .iter()
        .map(|f| {
            format!(
                "{{\"name\": \"{}\", \"type\": {{\"type_id\": {}, \"capacity\": {}, \"string_capacity\": 0, \
                 \"nested_type_name\": \"{}\"}}}}",
                f.name, f.type_id, f.capacity, f.nested
            )
        })
        .collect();
    format!("{{\"type_name\": \"{}\", \"fields\": [{}]}}", t.name, fields.join(", "))
}

impl TypeDescription {
    /// Every type this one references, directly or not, sorted by name.
    fn referenced(&self) -> Vec<&'static TypeDescription> {
        let mut names = std::collections::BTreeSet::new();
        let mut todo: Vec<&TypeDescription> = vec![self];
        while let Some(t) = todo.pop() {
            for field in t.fields.iter().filter(|f| !f.nested.is_empty()) {
                if names.insert(field.nested) {
                    todo.push(lookup(field.nested));
                }
            }
        }
        names.into_iter().map(lookup).collect()
    }

    /// The hashed JSON text.
    pub(crate) fn hashable_json(&self) -> String {
        let referenced: Vec<String> = self.referenced().into_iter().map(json_of).collect();
        format!(
            "{{\"type_description\": {}, \"referenced_type_descriptions\": [{}]}}",
            json_of(self),
            referenced.join(", ")
        )
    }

    /// `RIHS01_<64 hex digits>`.
    pub fn type_hash(&self) -> String {
        let digest = Sha256::digest(self.hashable_json().as_bytes());
        let hex: String = digest.iter().map(|b| format!("{b:02x}")).collect();
        format!("RIHS01_{hex}")
    }

    /// The DDS-style name rmw_zenoh puts in keys: `geometry_msgs::msg::dds_::PoseStamped_`.
    pub(crate) fn dds_name(&self) -> String {
        let mut parts = self.name.split('/');
        let (pkg, kind, name) = (parts.next().unwrap_or(""), parts.next().unwrap_or(""), parts.next().unwrap_or(""));
        format!("{pkg}::{kind}::dds_::{name}_")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hashes_of_the_standard_messages_are_the_published_ones() {
        // As rmw_zenoh puts them in its keys (and rosbags computes them).
        assert_eq!(POSE_STAMPED.type_hash(), "RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8");
        assert_eq!(
            POSE_WITH_COVARIANCE_STAMPED.type_hash(),
            "RIHS01_26432f9803e43727d3c8f668d1fdb3c630f548af631e2f4e31382371bfea3b6e"
        );
        assert_eq!(POSE_STAMPED.dds_name(), "geometry_msgs::msg::dds_::PoseStamped_");
    }

    #[test]
    fn the_goal_beliefs_hash_is_the_one_rosbags_computes_from_the_msg_file() {
        // rosbags 0.11.9 (`hash_rihs01`, Jazzy store) on ros2/foresight_msgs/msg/GoalBelief.msg;
        // `tests/rosbags.rs` computes it again from the file.
        assert_eq!(GOAL_BELIEF.type_hash(), "RIHS01_37f82c548950a1ef0f7267d0ff47ee508ff127438536bc5952f228bdb903b4f2");
    }
}
