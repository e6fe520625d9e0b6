//! A ROS 2 robot's life in the adapter, over real Zenoh sessions on loopback: it appears
//! with its first pose, its availability follows its Bool topic, it stays while a
//! publisher of its pose topic is in the ROS graph, and is gone once that publisher left
//! and no pose came for `robot_timeout_s`.

use foresight_adapter::AdapterInput;
use foresight_core::tracking::Observation;
use foresight_node::{Mode, ZenohSettings};
use foresight_ros2::graph::{self, EntityKind, NodeIdentity, Qos};
use foresight_ros2::msgs::{self, Bool, PoseWithCovarianceStamped, Quaternion};
use foresight_ros2::{typehash, Ros2Adapter, Ros2Config};
use std::time::Duration;
use tokio::sync::mpsc;
use tokio::time::timeout;

async fn next(rx: &mut mpsc::Receiver<AdapterInput>) -> AdapterInput {
    timeout(Duration::from_secs(5), rx.recv()).await.expect("an input within 5 s").expect("the channel is open")
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_ros2_robot_appears_follows_its_availability_and_leaves() {
    let port = foresight_testkit::free_port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let node = zenoh::open(ZenohSettings::loopback(Mode::Peer, vec![endpoint.clone()], vec![]).to_zenoh().unwrap())
        .await
        .unwrap();
    let ros =
        zenoh::open(ZenohSettings::loopback(Mode::Client, vec![], vec![endpoint]).to_zenoh().unwrap()).await.unwrap();
    let table = toml::from_str(
        "robot_timeout_s = 0.5\n[[robot]]\nid = \"r1\"\navailable_topic = \"/r1/available\"\nlevel = \"F1\"\n",
    )
    .unwrap();
    let config = Ros2Config::from_table(table).unwrap();
    let (tx, mut rx) = mpsc::channel(64);
    let adapter = Ros2Adapter::start(&config, &node, tx, None).await.unwrap();
    // Its robot is declared with its lease: the engine decides when its silence ends it.
    assert_eq!(next(&mut rx).await, AdapterInput::RobotLease { robot_id: "r1".into(), lease_s: 0.5 });
    assert_eq!(adapter.tokens()[0], format!("@ros2_lv/0/{}/0/0/NN/%/%/foresight", node.zid()));
    // The pose subscription is transient local, depth 1 (amcl's QoS); the others volatile.
    let qos_of = |topic: &str| {
        let t = adapter.tokens().iter().find(|t| t.contains("/MS/") && t.contains(topic)).expect("a subscriber token");
        t.rsplit('/').next().unwrap().to_owned()
    };
    assert_eq!(qos_of("/%r1%amcl_pose/"), "::,1:,:,:,,");
    assert_eq!(qos_of("/%r1%available/"), ":2:,10:,:,:,,");
    tokio::time::sleep(Duration::from_millis(300)).await;

    let pose_key = graph::data_key(0, "/r1/amcl_pose", &typehash::POSE_WITH_COVARIANCE_STAMPED);
    let bool_key = graph::data_key(0, "/r1/available", &typehash::BOOL);
    let mut pose = PoseWithCovarianceStamped::default();
    pose.pose.pose.position.x = 3.0;
    pose.pose.pose.position.y = -1.0;
    pose.pose.pose.orientation = Quaternion::from_yaw(1.25);
    // amcl's publisher in the ROS graph.
    let amcl = NodeIdentity {
        domain: 0,
        zid: ros.zid().to_string(),
        nid: 0,
        namespace: "/".into(),
        name: "amcl".into(),
        enclave: "/".into(),
    };
    let token = ros
        .liveliness()
        .declare_token(amcl.token(
            1,
            EntityKind::Publisher,
            Some(("/r1/amcl_pose", &typehash::POSE_WITH_COVARIANCE_STAMPED, Qos::ENDPOINT)),
        ))
        .await
        .unwrap();
    ros.put(&pose_key, msgs::encode(&pose)).await.unwrap();
    // amcl's publisher token is the robot's liveliness, its pose a state: by two paths, so
    // in either order.
    let (a, b) = (next(&mut rx).await, next(&mut rx).await);
    let alive = AdapterInput::RobotAlive { robot_id: "r1".into(), alive: true };
    let state = robot_state(if a == alive {
        b
    } else {
        assert_eq!(b, alive);
        a
    });
    assert_eq!(state.robot_id, "r1");
    assert!((state.pose.x - 3.0).abs() < 1e-12 && (state.pose.y + 1.0).abs() < 1e-12);
    assert!((state.pose.theta - 1.25).abs() < 1e-12);
    // Not available until its Bool says so.
    assert!(!state.available);
    ros.put(&bool_key, msgs::encode(&Bool { data: true })).await.unwrap();
    let again = robot_state(next(&mut rx).await);
    assert!(again.available && again.pose == state.pose && again.stamp == state.stamp);
    // amcl leaves the graph: its token goes (the lease, in the engine, still counts).
    drop(token);
    assert_eq!(next(&mut rx).await, AdapterInput::RobotAlive { robot_id: "r1".into(), alive: false });
    // A payload that is not CDR is counted, not taken.
    ros.put(&pose_key, vec![1u8, 2, 3]).await.unwrap();
    let counted = async {
        while adapter.stats().decode_failed == 0 {
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    };
    timeout(Duration::from_secs(10), counted).await.expect("the bad payload is counted");
    assert_eq!(adapter.stats().decode_failed, 1);
    assert!(rx.try_recv().is_err());
}

/// The robot state an adapter input carries, validated as the node validates it; on the
/// robot's configured level (`amcl_pose` names none).
fn robot_state(input: AdapterInput) -> foresight_core::tracking::RobotObs {
    let AdapterInput::Message(message) = input else { panic!("a robot state, got {input:?}") };
    assert_eq!(message.level(), "F1");
    let Ok(Observation::Robot(state)) = message.validate() else { panic!("a valid robot state") };
    state
}
