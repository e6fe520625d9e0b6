"""A ROS 2 robot as rmw_zenoh makes one, in whatever eclipse-zenoh release runs this: amcl
publishes the robot's pose on /rosbot/amcl_pose, reliable + transient local + keep last 1,
and the robot waits for foresight's placement on /rosbot/foresight/wait_pose.

Arguments: MODE ENDPOINT.
- MODE "router": this process is also the building's router (rmw_zenohd), listening on
  ENDPOINT; the robot's session is a peer connected to it (rmw_zenoh's session config:
  peer, timestamping on).
- MODE "client": the robot's session is a client connecting to ENDPOINT (foresight's own
  listener; rmw_zenoh's client config: timestamping off).

Where zenoh.ext has an AdvancedPublisher (Python eclipse-zenoh from 1.5), amcl is one, as
rmw_zenoh declares a transient-local publisher (`PublisherData::make`: cache of `depth`
samples, publisher detection, sporadic heartbeat for reliable): it publishes ONE pose before
foresight subscribes and is silent afterwards, so foresight sees the robot only from the
cache. Without it, the pose is put every 100 ms (a volatile publisher's live samples).
Where the session has no liveliness (Python 1.0), no ROS graph tokens are declared.

Prints one JSON line when the pose is out ("ready"), then one with the first wait_pose
sample received, decoded by hand (CDR, rmw_zenoh's attachment), and exits 0; exits 1 with
a message if none came within 30 s.
"""

import json
import math
import struct
import sys
import time

import zenoh
import zenoh.ext

MODE, ENDPOINT = sys.argv[1], sys.argv[2]
PWCS_HASH = "RIHS01_26432f9803e43727d3c8f668d1fdb3c630f548af631e2f4e31382371bfea3b6e"
POSE_STAMPED_HASH = "RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8"
PWCS = "geometry_msgs::msg::dds_::PoseWithCovarianceStamped_"
AMCL_KEY = f"0/rosbot/amcl_pose/{PWCS}/{PWCS_HASH}"
WAIT_POSE_KEY = f"0/rosbot/foresight/wait_pose/geometry_msgs::msg::dds_::PoseStamped_/{POSE_STAMPED_HASH}"
# Nav2 amcl's amcl_pose QoS (reliable, transient local, keep last 1) as rmw_zenoh's
# qos_to_keyexpr writes it against its default profile (reliable, transient local, 42).
AMCL_QOS = "::,1:,:,:,,"
POSE = (7.0, 5.0, 0.75)  # x, y, yaw
GID = bytes(range(16))


def fail(message):
    print(f"FAIL: {message}", file=sys.stderr, flush=True)
    sys.exit(1)


def config(mode, listen=None, connect=None, timestamping=False):
    c = zenoh.Config()
    c.insert_json5("mode", json.dumps(mode))
    c.insert_json5("scouting/multicast/enabled", "false")
    c.insert_json5("listen/endpoints", json.dumps(listen or []))
    c.insert_json5("connect/endpoints", json.dumps(connect or []))
    c.insert_json5("timestamping/enabled", "true" if timestamping else "false")
    return c


def pwcs_cdr(x, y, yaw, t):
    """geometry_msgs/msg/PoseWithCovarianceStamped in little-endian CDR, by hand."""
    frame = b"map\0"
    out = b"\x00\x01\x00\x00" + struct.pack("<iI", int(t), int((t % 1) * 1e9))
    out += struct.pack("<I", len(frame)) + frame  # 16 bytes of body: the doubles are aligned
    out += struct.pack("<7d", x, y, 0.0, 0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))
    return out + struct.pack("<36d", *([0.0] * 36))


def attachment(seq, stamp_ns):
    """rmw_zenoh's attachment (v1): zenoh-ext serialization of (i64, i64, 16 bytes)."""
    return struct.pack("<qqB", seq, stamp_ns, 16) + GID


def to_bytes(z):
    return z.to_bytes() if hasattr(z, "to_bytes") else bytes(z)


router = zenoh.open(config("router", listen=[ENDPOINT])) if MODE == "router" else None
if MODE == "router":
    robot = zenoh.open(config("peer", listen=["tcp/127.0.0.1:0"], connect=[ENDPOINT], timestamping=True))
elif MODE == "client":
    robot = zenoh.open(config("client", connect=[ENDPOINT]))
else:
    fail(f"mode {MODE}")

zid = str(robot.zid())
tokens = []
if hasattr(robot, "liveliness"):
    node = f"@ros2_lv/0/{zid}/0/0/NN/%/%/amcl"
    publisher = f"@ros2_lv/0/{zid}/0/10/MP/%/%/amcl/%rosbot%amcl_pose/{PWCS}/{PWCS_HASH}/{AMCL_QOS}"
    tokens = [robot.liveliness().declare_token(node), robot.liveliness().declare_token(publisher)]

received = []
wait_pose_sub = robot.declare_subscriber(WAIT_POSE_KEY, lambda s: received.append(
    (str(s.key_expr), to_bytes(s.payload), None if s.attachment is None else to_bytes(s.attachment))))

advanced = hasattr(zenoh.ext, "declare_advanced_publisher")
seq = 0


def pose_sample():
    global seq
    seq += 1
    t = time.time()
    return pwcs_cdr(*POSE, t), attachment(seq, int(t * 1e9))


if advanced:
    amcl = zenoh.ext.declare_advanced_publisher(
        robot, AMCL_KEY, cache=zenoh.ext.CacheConfig(1), publisher_detection=True,
        sample_miss_detection=zenoh.ext.MissDetectionConfig(sporadic_heartbeat=1.0))
    payload, att = pose_sample()
    amcl.put(payload, attachment=att)
else:
    amcl = robot.declare_publisher(AMCL_KEY)
    payload, att = pose_sample()
    amcl.put(payload, attachment=att)

try:
    import rosbags  # noqa: F401  (only in the reference environment)
    from rosbags.typesys import Stores, get_typestore
    ts = get_typestore(Stores.ROS2_JAZZY)
    m = ts.deserialize_cdr(payload, "geometry_msgs/msg/PoseWithCovarianceStamped")
    if bytes(ts.serialize_cdr(m, "geometry_msgs/msg/PoseWithCovarianceStamped")) != payload:
        fail("rosbags serialises the hand-made amcl_pose differently")
    if (m.pose.pose.position.x, m.pose.pose.position.y) != POSE[:2]:
        fail(f"rosbags reads the hand-made pose as {m.pose.pose.position}")
except ImportError:
    pass

print(json.dumps({"ready": True, "pose": "cached" if advanced else "live", "zid": zid,
                  "tokens": len(tokens)}), flush=True)

deadline = time.time() + 30
while not received:
    if time.time() > deadline:
        fail("no wait_pose within 30 s")
    if not advanced:
        payload, att = pose_sample()
        amcl.put(payload, attachment=att)
    time.sleep(0.1)

key, payload, att = received[0]
if payload[:4] != b"\x00\x01\x00\x00" or len(payload) != 4 + 16 + 56:
    fail(f"wait_pose is not little-endian CDR of a PoseStamped: {payload.hex()}")
sec, nanosec, frame_len = struct.unpack_from("<iII", payload, 4)
frame = payload[16:16 + frame_len]
px, py, pz, qx, qy, qz, qw = struct.unpack_from("<7d", payload, 20)
out = {"key": key, "stamp": [sec, nanosec], "frame_id": frame.rstrip(b"\0").decode(),
       "position": [px, py, pz], "orientation": [qx, qy, qz, qw]}
if att is not None:
    if len(att) != 33 or att[16] != 16:
        fail(f"attachment is not rmw_zenoh's v1 layout: {att.hex()}")
    a_seq, a_stamp = struct.unpack_from("<qq", att, 0)
    out["attachment"] = {"sequence_number": a_seq, "source_timestamp": a_stamp, "source_gid": att[17:].hex()}
print(json.dumps(out), flush=True)
for t in tokens:
    t.undeclare()
wait_pose_sub.undeclare()
robot.close()
if router is not None:
    router.close()
