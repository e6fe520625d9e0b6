//! `[ros2]` in `foresight.toml`: off unless present. Its settings, their keys, defaults and
//! checks, live below the node and this crate ([`foresight_adapter::settings::ros2`]), so
//! that the node's `Config` holds them checked when the file is loaded; here under the
//! names this crate's users know.

pub use foresight_adapter::settings::ros2::{Ros2Config, Ros2ConfigError, Ros2Robot};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::graph::AttachmentFormat;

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
"#,
        )
        .unwrap();
        assert_eq!(c.robots[0].namespace, "/fleet/a");
        assert_eq!(c.robots[0].placement_topic, "/fleet/a/goal_pose");
        assert_eq!(c.robots[0].pose_topic, "/fleet/a/amcl_pose");
        assert_eq!(c.robots[1].available_topic.as_deref(), Some("/b/available"));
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
}
