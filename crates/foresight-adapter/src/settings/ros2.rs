//! `[ros2]`: ROS 2 robots over rmw_zenoh (`foresight-ros2`); off unless present.
//!
//! ```toml
//! [ros2]
//! domain_id = 0
//! robots = ["robot1", "robot2"]        # namespace /ID, the default topics
//! connect = ["tcp/127.0.0.1:7447"]     # the rmw_zenohd router; empty: the node's own session
//! beliefs_topic = "/foresight/beliefs" # foresight_msgs/msg/GoalBelief; "" for none
//! robot_timeout_s = 10.0               # a robot whose pose stops arriving this long is gone
//! attachment = "v1"                    # "legacy" for rmw_zenoh Jazzy 0.2.0-0.2.3 (labelled values)
//!
//! [[ros2.robot]]                        # optional, per robot (also adds robots)
//! id = "robot1"
//! namespace = "/robot1"
//! placement_topic = "/robot1/goal_pose" # default <namespace>/foresight/wait_pose
//! pose_topic = "/robot1/amcl_pose"      # default <namespace>/amcl_pose
//! available_topic = "/robot1/available" # std_msgs/msg/Bool; default none: available while its pose arrives
//! level = "L2"                          # the building level its map is; default: the site's (first) level
//! ```

use serde::Deserialize;

/// What is wrong with a `[ros2]` table; each names the key.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Ros2ConfigError {
    #[error("[ros2]: {0}")]
    Table(String),
    #[error("[ros2] {key}: {reason}")]
    Invalid { key: String, reason: String },
}

/// `[ros2]` as serde reads it, before its values are checked ([`Ros2Config::from_raw`]).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRos2 {
    #[serde(default)]
    domain_id: u32,
    #[serde(default)]
    robots: Vec<String>,
    #[serde(default)]
    robot: Vec<RawRobot>,
    #[serde(default)]
    connect: Vec<String>,
    #[serde(default = "default_beliefs")]
    beliefs_topic: String,
    #[serde(default = "super::default_robot_timeout_s")]
    robot_timeout_s: f64,
    #[serde(default = "default_attachment")]
    attachment: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRobot {
    id: String,
    namespace: Option<String>,
    placement_topic: Option<String>,
    pose_topic: Option<String>,
    available_topic: Option<String>,
    level: Option<String>,
}

fn default_beliefs() -> String {
    "/foresight/beliefs".into()
}
fn default_attachment() -> String {
    "v1".into()
}

/// The layout of the attachment every sample carries, by rmw_zenoh version
/// (`detail/attachment_helpers.cpp`; `[ros2] attachment`, `[rmf] attachment`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AttachmentFormat {
    /// `AttachmentData::serialize_to_zbytes` with zenoh-ext's serializer, values only:
    /// rmw_zenoh from Jazzy 0.2.4, Kilted, Rolling from 0.6.0.
    #[default]
    V1,
    /// Each value after its label (`"sequence_number"`, `"source_timestamp"`,
    /// `"source_gid"`), as `attachment_data_t::serialize_to_zbytes` writes it: Jazzy
    /// 0.2.0–0.2.3, whose subscribers throw on an attachment without the labels.
    Legacy,
}

impl AttachmentFormat {
    /// The `attachment` spelling: `"v1"` or `"legacy"`.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "v1" => Some(AttachmentFormat::V1),
            "legacy" => Some(AttachmentFormat::Legacy),
            _ => None,
        }
    }

    /// [`AttachmentFormat::from_name`], with the reason when `name` is neither.
    pub(crate) fn parse(name: &str) -> Result<Self, String> {
        AttachmentFormat::from_name(name).ok_or_else(|| {
            format!(
                "`{name}` is not an attachment layout: \"v1\" (rmw_zenoh from Jazzy 0.2.4, Kilted, Rolling from \
                 0.6.0) or \"legacy\" (Jazzy 0.2.0-0.2.3)"
            )
        })
    }
}

/// One ROS 2 robot: its foresight id and topics (absolute names).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Ros2Robot {
    pub id: String,
    pub namespace: String,
    pub placement_topic: String,
    pub pose_topic: String,
    pub available_topic: Option<String>,
    /// The building level its poses are on (`amcl_pose` names none), by name; `None`: the
    /// site's level (a one-level site's, a building's first).
    pub level: Option<String>,
}

impl Ros2Robot {
    /// The defaults for robot `id`: namespace `/id`.
    pub(crate) fn with_defaults(id: &str, namespace: Option<&str>) -> Ros2Robot {
        let ns = namespace.map_or_else(|| format!("/{id}"), |n| format!("/{}", n.trim_matches('/')));
        let under = |t: &str| if ns == "/" { format!("/{t}") } else { format!("{ns}/{t}") };
        Ros2Robot {
            id: id.to_owned(),
            placement_topic: under("foresight/wait_pose"),
            pose_topic: under("amcl_pose"),
            namespace: ns,
            available_topic: None,
            level: None,
        }
    }
}

/// The validated `[ros2]` table.
#[derive(Debug, Clone, PartialEq)]
pub struct Ros2Config {
    pub domain_id: u32,
    pub robots: Vec<Ros2Robot>,
    pub connect: Vec<String>,
    /// `None`: beliefs are not published on ROS.
    pub beliefs_topic: Option<String>,
    pub robot_timeout_s: f64,
    /// The attachment layout the robots' rmw_zenoh reads.
    pub attachment: AttachmentFormat,
}

/// `topic` checked as the value of `key`.
fn topic(key: String, topic: &str) -> Result<String, Ros2ConfigError> {
    super::check_topic(topic).map_err(|reason| Ros2ConfigError::Invalid { key, reason })
}

impl Ros2Config {
    /// Reads and checks a `[ros2]` table.
    pub fn from_table(table: toml::Table) -> Result<Self, Ros2ConfigError> {
        Self::from_raw(super::shape(table).map_err(Ros2ConfigError::Table)?)
    }

    /// Checks the values of a `[ros2]` table serde has read.
    pub fn from_raw(raw: RawRos2) -> Result<Self, Ros2ConfigError> {
        let invalid = |key: &'static str| move |reason| Ros2ConfigError::Invalid { key: key.into(), reason };
        super::positive(raw.robot_timeout_s).map_err(invalid("robot_timeout_s"))?;
        let robots = robots(&raw.robots, raw.robot)?;
        let attachment = AttachmentFormat::parse(&raw.attachment).map_err(invalid("attachment"))?;
        let beliefs_topic = match raw.beliefs_topic.as_str() {
            "" => None,
            t => Some(topic("beliefs_topic".into(), t)?),
        };
        Ok(Self {
            domain_id: raw.domain_id,
            robots,
            connect: raw.connect,
            beliefs_topic,
            robot_timeout_s: raw.robot_timeout_s,
            attachment,
        })
    }
}

/// The robots of `robots` (the defaults) and of `[[ros2.robot]]` (which override or add),
/// each listed once, their ids and topics checked.
fn robots(ids: &[String], tables: Vec<RawRobot>) -> Result<Vec<Ros2Robot>, Ros2ConfigError> {
    let invalid = |key: String, reason| Ros2ConfigError::Invalid { key, reason };
    if let Some((i, reason)) = super::unusable_id(ids) {
        return Err(invalid(format!("robots[{i}]"), reason));
    }
    let mut robots: Vec<Ros2Robot> = Vec::new();
    for (i, id) in ids.iter().enumerate() {
        let robot = Ros2Robot::with_defaults(id, None);
        // The topics the id's namespace gives: a key chunk need not be a topic name.
        topic(format!("robots[{i}]"), &robot.placement_topic)?;
        topic(format!("robots[{i}]"), &robot.pose_topic)?;
        if !robots.iter().any(|r| &r.id == id) {
            robots.push(robot);
        }
    }
    for (i, r) in tables.into_iter().enumerate() {
        let key = |field: &str| format!("robot[{i}].{field}");
        if let Some((_, reason)) = super::unusable_id([&r.id]) {
            return Err(invalid(key("id"), reason));
        }
        let mut robot = Ros2Robot::with_defaults(&r.id, r.namespace.as_deref());
        // The namespace's topics, where no explicit topic replaces them.
        let namespace_key = if r.namespace.is_some() { key("namespace") } else { key("id") };
        robot.placement_topic = match r.placement_topic {
            Some(t) => topic(key("placement_topic"), &t)?,
            None => topic(namespace_key.clone(), &robot.placement_topic)?,
        };
        robot.pose_topic = match r.pose_topic {
            Some(t) => topic(key("pose_topic"), &t)?,
            None => topic(namespace_key, &robot.pose_topic)?,
        };
        if let Some(t) = r.available_topic {
            robot.available_topic = Some(topic(key("available_topic"), &t)?);
        }
        if let Some(level) = r.level {
            if !foresight_core::tracking::is_key_chunk(&level) {
                return Err(invalid(key("level"), format!("`{level}` is not a level name (one key chunk, not empty)")));
            }
            robot.level = Some(level);
        }
        match robots.iter_mut().find(|x| x.id == robot.id) {
            Some(existing) => *existing = robot,
            None => robots.push(robot),
        }
    }
    Ok(robots)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Ros2Config, Ros2ConfigError> {
        Ros2Config::from_table(toml::from_str(text).unwrap())
    }

    #[test]
    fn defaults_follow_the_namespace() {
        let c = parse("robots = [\"robot1\"]").unwrap();
        assert_eq!(c.domain_id, 0);
        assert_eq!(
            c.robots,
            vec![Ros2Robot {
                id: "robot1".into(),
                namespace: "/robot1".into(),
                placement_topic: "/robot1/foresight/wait_pose".into(),
                pose_topic: "/robot1/amcl_pose".into(),
                available_topic: None,
                level: None,
            }]
        );
        assert_eq!(c.beliefs_topic.as_deref(), Some("/foresight/beliefs"));
        // A robot listed twice is one robot.
        assert_eq!(parse("robots = [\"a\", \"a\"]").unwrap().robots.len(), 1);
    }

    #[test]
    fn robot_tables_override_and_add() {
        let c = parse(
            r#"
robots = ["a"]
beliefs_topic = ""
[[robot]]
id = "a"
namespace = "/fleet/a/"
placement_topic = "/fleet/a/goal_pose"
[[robot]]
id = "b"
available_topic = "/b/available"
level = "L2"
"#,
        )
        .unwrap();
        assert_eq!(c.robots[0].namespace, "/fleet/a");
        assert_eq!(c.robots[0].placement_topic, "/fleet/a/goal_pose");
        assert_eq!(c.robots[0].pose_topic, "/fleet/a/amcl_pose");
        assert_eq!(c.robots[1].available_topic.as_deref(), Some("/b/available"));
        assert_eq!((c.robots[0].level.as_deref(), c.robots[1].level.as_deref()), (None, Some("L2")));
        assert_eq!(c.beliefs_topic, None);
    }

    #[test]
    fn bad_tables_name_the_key() {
        let e = |t: &str| parse(t).unwrap_err().to_string();
        assert!(e("domain = 1").contains("unknown field `domain`"));
        assert!(e("[[robot]]\nid = \"a\"\npose_topic = \"amcl_pose\"").contains("robot[0].pose_topic"));
        assert!(e("robots = [\"a*\"]").contains("robots[0]"));
        assert!(e("robot_timeout_s = -1").contains("robot_timeout_s"));
        assert!(e("attachment = \"v0\"").contains("[ros2] attachment: `v0`"));
        assert_eq!(parse("attachment = \"legacy\"").unwrap().attachment, AttachmentFormat::Legacy);
        assert_eq!(parse("").unwrap().attachment, AttachmentFormat::V1);
    }

    #[test]
    fn a_bad_robot_is_named_where_the_file_names_it() {
        let e = |text: &str| parse(text).unwrap_err().to_string();
        assert!(e("robots = [\"ok\", \"a/b\"]").contains("[ros2] robots[1]"), "{}", e("robots = [\"ok\", \"a/b\"]"));
        let table = "robots = [\"ok\"]\n[[robot]]\nid = \"a/b\"";
        assert!(e(table).contains("[ros2] robot[0].id"), "{}", e(table));
        let namespace = "robots = [\"ok\"]\n[[robot]]\nid = \"r2\"\nnamespace = \"/bad ns\"";
        assert!(e(namespace).contains("[ros2] robot[0].namespace"), "{}", e(namespace));
        let replaced = "[[robot]]\nid = \"r2\"\nnamespace = \"/bad ns\"\nplacement_topic = \"/p\"\npose_topic = \"/q\"";
        assert!(parse(replaced).is_ok(), "explicit topics replace the namespace's");
        for bad in ["", "L/2", "L*"] {
            let level = format!("[[robot]]\nid = \"r2\"\nlevel = \"{bad}\"");
            assert!(e(&level).contains("[ros2] robot[0].level"), "{}", e(&level));
        }
    }
}
