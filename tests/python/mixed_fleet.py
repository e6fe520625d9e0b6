"""One `foresight run` serving a Zenoh robot, a ROS 2 robot (rmw_zenoh) and an LCM robot,
checked with the third-party implementations: eclipse-zenoh (router, ROS-side sessions),
rosbags (CDR, ROS type hashes), lcm (the LCM project's C library and lcm-gen classes).

Run inside a network namespace with a multicast route on lo (LCM). Arguments:
FORESIGHT_BINARY REPO_ROOT WORK_DIR. Prints one JSON line of measurements; exits non-zero
with a message on the first failed check.
"""

import json
import math
import os
import struct
import subprocess
import sys
import threading
import time

import lcm
import xxhash
import zenoh
import zenoh.ext
from rosbags.typesys import Stores, get_typestore, get_types_from_msg

BINARY, ROOT, WORK = sys.argv[1], sys.argv[2], sys.argv[3]
sys.path.insert(0, WORK)  # lcm-gen's classes, generated there by the caller
import foresight_lcm  # noqa: E402

SITE = "lab"
ROUTER = "tcp/127.0.0.1:7447"
LCM_URL = "udpm://239.255.76.67:7667?ttl=0"
POSE_STAMPED_HASH = "RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8"
PWCS_HASH = "RIHS01_26432f9803e43727d3c8f668d1fdb3c630f548af631e2f4e31382371bfea3b6e"
WAIT_POSE_KEY = f"0/rosbot/foresight/wait_pose/geometry_msgs::msg::dds_::PoseStamped_/{POSE_STAMPED_HASH}"
AMCL_KEY = f"0/rosbot/amcl_pose/geometry_msgs::msg::dds_::PoseWithCovarianceStamped_/{PWCS_HASH}"
ROBOTS = {"zbot": (2.0, 5.0), "rosbot": (7.0, 5.0), "lcmbot": (12.0, 5.0)}

measured = {}


def fail(message):
    print(f"FAIL: {message}", file=sys.stderr, flush=True)
    sys.exit(1)


def check(condition, message):
    if not condition:
        fail(message)


# ---- minimal protobuf (the native Zenoh robot and its placements) ----------------------

def varint(v):
    out = bytearray()
    v &= (1 << 64) - 1
    while True:
        b = v & 0x7F
        v >>= 7
        if v:
            out.append(b | 0x80)
        else:
            out.append(b)
            return bytes(out)


def field(num, wt, payload):
    key = varint((num << 3) | wt)
    if wt == 2:
        return key + varint(len(payload)) + payload
    return key + payload


def pb_pose(x, y, theta):
    return b"".join(field(i + 1, 1, struct.pack("<d", v)) for i, v in enumerate((x, y, theta)))


def pb_stamp(t):
    s = int(t)
    return field(1, 0, varint(s)) + field(2, 0, varint(int((t - s) * 1e9)))


def pb_robot_state(robot_id, x, y, theta, available, t):
    return (field(1, 2, pb_stamp(t)) + field(2, 2, robot_id.encode()) + field(3, 2, pb_pose(x, y, theta))
            + field(4, 0, varint(1 if available else 0)))


def pb_parse(buf):
    out, i = {}, 0
    while i < len(buf):
        key, i = read_varint(buf, i)
        num, wt = key >> 3, key & 7
        if wt == 0:
            v, i = read_varint(buf, i)
        elif wt == 1:
            v, i = buf[i:i + 8], i + 8
        elif wt == 2:
            n, i = read_varint(buf, i)
            v, i = buf[i:i + n], i + n
        elif wt == 5:
            v, i = buf[i:i + 4], i + 4
        else:
            fail(f"protobuf wire type {wt}")
        out.setdefault(num, []).append(v)
    return out


def read_varint(buf, i):
    shift = v = 0
    while True:
        b = buf[i]
        i += 1
        v |= (b & 0x7F) << shift
        shift += 7
        if not b & 0x80:
            return v, i


def pb_placement(buf):
    f = pb_parse(buf)
    stamp = pb_parse(f[1][0]) if 1 in f else {}
    target = pb_parse(f[3][0]) if 3 in f else {}
    d = lambda m, n: struct.unpack("<d", m[n][0])[0] if n in m else 0.0  # noqa: E731
    return {
        "stamp": (stamp.get(1, [0])[0], stamp.get(2, [0])[0]),
        "robot_id": f[2][0].decode(),
        "target": (d(target, 1), d(target, 2), d(target, 3)),
        "expected_distance_m": d(f, 4),
        "person_ids": [p.decode() for p in f.get(5, [])],
    }


# ---- rmw_zenoh's liveliness parsing (liveliness_utils.cpp: Entity::make, keyexpr_to_qos) ----

def parse_qos(qos):
    parts = qos.split(":")
    if len(parts) < 6:
        return None
    history = parts[2].split(",")
    deadline, lifespan, liveliness = parts[3].split(","), parts[4].split(","), parts[5].split(",")
    if len(history) < 2 or len(deadline) < 2 or len(lifespan) < 2 or len(liveliness) < 3:
        return None
    known = {"reliability": {"", "0", "1", "2", "3"}, "durability": {"", "0", "1", "2", "3"},
             "history": {"", "0", "1", "2", "3"}, "liveliness": {"", "0", "1", "3", "4", "5"}}
    if parts[0] not in known["reliability"] or parts[1] not in known["durability"]:
        return None
    if history[0] not in known["history"] or liveliness[0] not in known["liveliness"]:
        return None
    for n in (history[1], *deadline, *lifespan, liveliness[1], liveliness[2]):
        if n and not n.isdigit():
            return None
    # keyexpr_to_qos: an empty value is rmw_zenoh's default (qos.cpp: reliable, transient
    # local, keep last 42).
    return {"reliability": int(parts[0] or 1), "durability": int(parts[1] or 1),
            "history": int(history[0] or 1), "depth": int(history[1] or 42)}


def parse_token(key):
    parts = key.split("/")
    if len(parts) < 9 or any(p == "" for p in parts) or parts[0] != "@ros2_lv":
        return None
    kind = parts[5]
    if kind not in ("NN", "MP", "MS", "SS", "SC"):
        return None
    demangle = lambda s: s.replace("%", "/")  # noqa: E731
    entity = {"domain": int(parts[1]), "zid": parts[2], "nid": parts[3], "id": parts[4], "kind": kind,
              "enclave": demangle(parts[6]), "namespace": demangle(parts[7]), "node": demangle(parts[8])}
    if kind != "NN":
        if len(parts) < 13:
            return None
        qos = parse_qos(parts[12])
        if qos is None:
            return None
        entity.update(topic=demangle(parts[9]), type=demangle(parts[10]), hash=demangle(parts[11]), qos=qos)
    return entity


# ---- the service -----------------------------------------------------------------------

def write_config():
    path = os.path.join(WORK, "foresight.toml")
    with open(path, "w") as f:
        f.write(f"""
site = "{SITE}"
[scenario]
dir = "{ROOT}/config/demo"
[model]
file = "{ROOT}/config/interaction_model.csv"
[zenoh]
mode = "client"
connect = ["{ROUTER}"]
listen = []
multicast_scouting = false
[node]
belief_interval_s = 0.5
stats_interval_s = 60
[ros2]
domain_id = 0
robots = ["rosbot"]
robot_timeout_s = 30
[[ros2.robot]]
id = "rosbot2"
available_topic = "/rosbot2/available"
[lcm]
url = "{LCM_URL}"
robots = ["lcmbot"]
robot_timeout_s = 30
""")
    return path


router_conf = zenoh.Config()
router_conf.insert_json5("mode", '"router"')
router_conf.insert_json5("listen/endpoints", json.dumps([ROUTER]))
router_conf.insert_json5("scouting/multicast/enabled", "false")
router = zenoh.open(router_conf)

client_conf = zenoh.Config()
client_conf.insert_json5("mode", '"client"')
client_conf.insert_json5("connect/endpoints", json.dumps([ROUTER]))
client_conf.insert_json5("scouting/multicast/enabled", "false")
ros = zenoh.open(client_conf)

ts = get_typestore(Stores.ROS2_JAZZY)
with open(os.path.join(ROOT, "ros2/foresight_msgs/msg/GoalBelief.msg")) as f:
    ts.register(get_types_from_msg(f.read(), "foresight_msgs/msg/GoalBelief"))
BELIEF_KEY = ("0/foresight/beliefs/foresight_msgs::msg::dds_::GoalBelief_/"
              + ts.hash_rihs01("foresight_msgs/msg/GoalBelief"))
BOOL_KEY = "0/rosbot2/available/std_msgs::msg::dds_::Bool_/" + ts.hash_rihs01("std_msgs/msg/Bool")
AMCL2_KEY = AMCL_KEY.replace("0/rosbot/", "0/rosbot2/")
WAIT_POSE2_KEY = WAIT_POSE_KEY.replace("0/rosbot/", "0/rosbot2/")

lock = threading.Lock()
ros_beliefs = []
wait_poses2 = []
zenoh_placements = []   # (receive time, parsed)
wait_poses = []         # (receive time, key, payload bytes, attachment bytes)
lcm_placements = []     # (receive time, channel, placement_t)
lcm_beliefs = []


def on_placement(sample):
    with lock:
        zenoh_placements.append((time.time(), pb_placement(sample.payload.to_bytes())))


def on_wait_pose(sample):
    att = sample.attachment.to_bytes() if sample.attachment is not None else None
    with lock:
        wait_poses.append((time.time(), str(sample.key_expr), sample.payload.to_bytes(), att))


def on_ros_belief(sample):
    with lock:
        ros_beliefs.append((str(sample.key_expr), sample.payload.to_bytes(), sample.attachment))


def on_wait_pose2(sample):
    with lock:
        wait_poses2.append(sample.payload.to_bytes())


subs = [ros.declare_subscriber(f"foresight/{SITE}/robots/*/placement", on_placement),
        ros.declare_subscriber(WAIT_POSE_KEY, on_wait_pose),
        ros.declare_subscriber(WAIT_POSE2_KEY, on_wait_pose2),
        ros.declare_subscriber(BELIEF_KEY, on_ros_belief)]

lc = lcm.LCM(LCM_URL)


def on_lcm(channel, data):
    now = time.time()
    with lock:
        if channel == f"FORESIGHT_{SITE}_BELIEFS":
            lcm_beliefs.append((now, foresight_lcm.goal_belief_t.decode(data)))
        elif channel.startswith(f"FORESIGHT_{SITE}_PLACEMENT_"):
            lcm_placements.append((now, channel, foresight_lcm.placement_t.decode(data)))


lc.subscribe(f"FORESIGHT_{SITE}_.*", on_lcm)
stop = threading.Event()


def lcm_loop():
    while not stop.is_set():
        lc.handle_timeout(50)


threading.Thread(target=lcm_loop, daemon=True).start()

log = open(os.path.join(WORK, "foresight.log"), "w")
service = subprocess.Popen([BINARY, "run", "--config", write_config()], stdout=log, stderr=subprocess.STDOUT,
                           env={**os.environ, "RUST_LOG": "foresight=info,foresight_node=info,foresight_ros2=debug,foresight_lcm=debug"})


def stats():
    for reply in ros.get(f"foresight/{SITE}/stats/predictor/*", timeout=2.0):
        if reply.ok is not None:
            return json.loads(reply.ok.payload.to_bytes())
    return None


try:
    # The node appears in the ROS graph.
    deadline, tokens = time.time() + 60, []
    while time.time() < deadline and not any(t.endswith("/NN/%/%/foresight") for t in tokens):
        check(service.poll() is None, "foresight exited early (see foresight.log)")
        tokens = [str(r.ok.key_expr) for r in ros.liveliness().get("@ros2_lv/0/**", timeout=1.0) if r.ok]
        time.sleep(0.3)
    entities = [parse_token(t) for t in tokens]
    check(all(e is not None for e in entities), f"a token rmw_zenoh would refuse: {tokens}")
    nodes = [e for e in entities if e["kind"] == "NN"]
    check(len(nodes) == 1 and nodes[0]["node"] == "foresight" and nodes[0]["namespace"] == "/"
          and nodes[0]["enclave"] == "/", f"one node /foresight: {nodes}")
    node = nodes[0]
    endpoints = {(e["kind"], e["topic"]): e for e in entities if e["kind"] != "NN"}
    expect = {("MP", "/rosbot/foresight/wait_pose"): ("geometry_msgs::msg::dds_::PoseStamped_", POSE_STAMPED_HASH),
              ("MS", "/rosbot/amcl_pose"): ("geometry_msgs::msg::dds_::PoseWithCovarianceStamped_", PWCS_HASH),
              ("MP", "/foresight/beliefs"): ("foresight_msgs::msg::dds_::GoalBelief_", None),
              ("MP", "/rosbot2/foresight/wait_pose"): ("geometry_msgs::msg::dds_::PoseStamped_", POSE_STAMPED_HASH),
              ("MS", "/rosbot2/amcl_pose"): ("geometry_msgs::msg::dds_::PoseWithCovarianceStamped_", PWCS_HASH),
              ("MS", "/rosbot2/available"): ("std_msgs::msg::dds_::Bool_", None)}
    check(set(endpoints) == set(expect), f"endpoints {sorted(endpoints)}")
    for k, (ty, h) in expect.items():
        e = endpoints[k]
        check(e["type"] == ty and (h is None or e["hash"] == h), f"{k}: {e}")
        # What `ros2 topic info -v` shows: reliable, volatile, keep last 10; the pose
        # subscriptions as amcl publishes: reliable, transient local, keep last 1.
        want = ({"reliability": 1, "durability": 1, "history": 1, "depth": 1} if k[1].endswith("/amcl_pose")
                else {"reliability": 1, "durability": 2, "history": 1, "depth": 10})
        check(e["qos"] == want, f"{k} QoS: {e['qos']}")
        check(e["zid"] == node["zid"] and e["nid"] == node["nid"], f"{k} is not the node's: {e}")
    # rmw_zenoh's GID of an entity: XXH3-128 of its token, low 64 bits then high, little endian.
    wait_pose_token = next(t for t, e in zip(tokens, entities)
                           if e["kind"] == "MP" and e["topic"] == "/rosbot/foresight/wait_pose")
    wait_pose_gid = xxhash.xxh3_128_intdigest(wait_pose_token.encode()).to_bytes(16, "little")
    ids = [e["id"] for e in entities]
    check(len(set(ids)) == len(ids), f"entity ids are not distinct: {ids}")

    # Phase A: a person walks the corridor (LCM camera host); only the Zenoh robot is there.
    zbot_token = ros.liveliness().declare_token(f"foresight/{SITE}/alive/robot/zbot")
    t_start = time.time()

    def detection(t):
        x = 3.0 + 0.8 * (t - t_start)
        d = foresight_lcm.detection_t()
        d.utime = int(t * 1e6)
        d.sensor_id = "lcm_cam"
        d.sensor_pose = foresight_lcm.pose2d_t()
        d.sensor_pose.x, d.sensor_pose.y, d.sensor_pose.theta = x - 1.0, 5.0, 0.0
        d.person_id = "alice"
        d.bearing, d.has_range, d.range, d.has_body_yaw, d.body_yaw, d.confidence = 0.0, True, 1.0, False, 0.0, 0.9
        return d.encode()

    def robot_state_lcm(available, t):
        s = foresight_lcm.robot_state_t()
        s.utime = int(t * 1e6)
        s.robot_id = "lcmbot"
        s.pose = foresight_lcm.pose2d_t()
        s.pose.x, s.pose.y = ROBOTS["lcmbot"]
        s.available = available
        return s.encode()

    Time, Header = ts.types["builtin_interfaces/msg/Time"], ts.types["std_msgs/msg/Header"]
    Point, Quat, Pose = (ts.types[f"geometry_msgs/msg/{n}"] for n in ("Point", "Quaternion", "Pose"))
    PWC, PWCS = ts.types["geometry_msgs/msg/PoseWithCovariance"], ts.types["geometry_msgs/msg/PoseWithCovarianceStamped"]
    import numpy as np
    amcl_seq = [0]
    amcl_gid = bytes(range(16))

    def amcl(t, robot="rosbot", key=AMCL_KEY, at=None):
        x, y = at or ROBOTS[robot]
        m = PWCS(header=Header(stamp=Time(sec=int(t), nanosec=int((t % 1) * 1e9)), frame_id="map"),
                 pose=PWC(pose=Pose(position=Point(x=x, y=y, z=0.0), orientation=Quat(x=0.0, y=0.0, z=0.0, w=1.0)),
                          covariance=np.zeros(36)))
        amcl_seq[0] += 1
        att = zenoh.ext.z_serialize((zenoh.ext.Int64(amcl_seq[0]), zenoh.ext.Int64(int(t * 1e9)), amcl_gid))
        ros.put(key, bytes(ts.serialize_cdr(m, "geometry_msgs/msg/PoseWithCovarianceStamped")), attachment=att)

    Bool = ts.types["std_msgs/msg/Bool"]

    def phase(seconds, lcm_available=None, rosbot=False, rosbot2=None):
        end = time.time() + seconds
        while time.time() < end:
            t = time.time()
            lc.publish(f"FORESIGHT_{SITE}_DETECTIONS", detection(t))
            x, y = ROBOTS["zbot"]
            ros.put(f"foresight/{SITE}/robots/zbot/state", pb_robot_state("zbot", x, y, 0.0, True, t))
            if lcm_available is not None:
                lc.publish(f"FORESIGHT_{SITE}_ROBOT_STATE", robot_state_lcm(lcm_available, t))
            if rosbot:
                amcl(t)
            if rosbot2 is not None:
                amcl(t, "rosbot2", AMCL2_KEY, (9.5, 5.0))
                ros.put(BOOL_KEY, bytes(ts.serialize_cdr(Bool(data=rosbot2), "std_msgs/msg/Bool")))
            check(service.poll() is None, "foresight exited (see foresight.log)")
            time.sleep(0.1)

    phase(3.0)
    # Phase B: the LCM robot is there but busy.
    phase(2.0, lcm_available=False)
    with lock:
        early = [p for _, p in zenoh_placements if p["robot_id"] != "zbot"]
        zbot_early = [p for _, p in zenoh_placements if p["robot_id"] == "zbot"]
        early_ros, early_lcm = len(wait_poses), len(lcm_placements)
    check(zbot_early, "the Zenoh robot got no placement in 5 s")
    check(not early and early_ros == 0 and early_lcm == 0,
          f"placements before the first pose / while unavailable: {early} ros {early_ros} lcm {early_lcm}")

    # Phase C: the ROS 2 robot reports its pose; the LCM robot becomes available.
    t_ros = time.time()
    first_live3 = None

    def watch_stats():
        nonlocal_first = None
        while time.time() < t_ros + 4 and nonlocal_first is None:
            s = stats()
            if s and s["robots_live"] >= 3:
                nonlocal_first = time.time()
            time.sleep(0.1)
        measured["ros_pose_to_state_s"] = None if nonlocal_first is None else nonlocal_first - t_ros

    watcher = threading.Thread(target=watch_stats)
    watcher.start()
    phase(5.0, lcm_available=True, rosbot=True, rosbot2=False)
    watcher.join()
    with lock:
        check(not wait_poses2 and not [p for _, p in zenoh_placements if p["robot_id"] == "rosbot2"],
              "rosbot2 was placed while its available topic said false")
    check(measured["ros_pose_to_state_s"] is not None and measured["ros_pose_to_state_s"] <= 2.0,
          f"robot states (amcl_pose, robot_state_t) in foresight after {measured['ros_pose_to_state_s']} s")

    with lock:
        placements = [p for _, p in zenoh_placements]
        poses = list(wait_poses)
        lcm_p = list(lcm_placements)
        beliefs = list(lcm_beliefs)
    # Coordinated: one round (one stamp) with all three robots, at different targets.
    by_stamp = {}
    for p in placements:
        by_stamp.setdefault(p["stamp"], {})[p["robot_id"]] = p
    full = [r for r in by_stamp.values() if set(r) == set(ROBOTS)]
    check(full, f"no round placed all three robots: {[sorted(r) for r in by_stamp.values()][-5:]}")
    last = full[-1]
    targets = [tuple(round(v, 6) for v in last[r]["target"][:2]) for r in ROBOTS]
    check(len(set(targets)) == 3, f"targets are not all different: {targets}")
    measured["rounds_with_all_three"] = len(full)

    # ROS 2: key, attachment, header, pose, byte-identical re-serialisation.
    check(poses, "no wait_pose sample")
    sequences, gids = [], set()
    ros_z = {p["stamp"]: p for p in placements if p["robot_id"] == "rosbot"}
    for received, key, payload, att in poses:
        check(key == WAIT_POSE_KEY, f"key {key}")
        check(att is not None, "a wait_pose sample without attachment")
        seq, stamp_ns, gid = zenoh.ext.z_deserialize(tuple[zenoh.ext.Int64, zenoh.ext.Int64, bytes], zenoh.ZBytes(att))
        check(abs(stamp_ns * 1e-9 - received) < 5.0, f"attachment timestamp {stamp_ns} vs now {received}")
        check(len(gid) == 16, f"gid {gid!r}")
        sequences.append(seq)
        gids.add(bytes(gid))
        check(payload[:4] == b"\x00\x01\x00\x00", f"encapsulation {payload[:4]!r}")
        msg = ts.deserialize_cdr(payload, "geometry_msgs/msg/PoseStamped")
        check(bytes(ts.serialize_cdr(msg, "geometry_msgs/msg/PoseStamped")) == payload, "rosbags re-serialises differently")
        check(msg.header.frame_id == "map", f"frame {msg.header.frame_id}")
        z = ros_z.get((msg.header.stamp.sec, msg.header.stamp.nanosec))
        check(z is not None, f"no Zenoh placement with the wait_pose stamp {msg.header.stamp}")
        x, y, theta = z["target"]
        q = msg.pose.orientation
        check(abs(msg.pose.position.x - x) < 1e-9 and abs(msg.pose.position.y - y) < 1e-9
              and msg.pose.position.z == 0.0, f"position {msg.pose.position} vs {z['target']}")
        check(abs(q.x) < 1e-12 and abs(q.y) < 1e-12 and abs(q.z - math.sin(theta / 2)) < 1e-9
              and abs(q.w - math.cos(theta / 2)) < 1e-9, f"orientation {q} vs theta {theta}")
    check(all(b > a for a, b in zip(sequences, sequences[1:])), f"sequence not increasing: {sequences}")
    check(gids == {wait_pose_gid}, f"GID {gids} is not XXH3-128 of the token ({wait_pose_gid.hex()})")
    measured["wait_poses"] = len(poses)

    # LCM: placements identical to the Zenoh ones; beliefs well formed.
    check(lcm_p, "no placement_t")
    lcm_z = {p["stamp"][0] * 1_000_000 + p["stamp"][1] // 1000: p for p in placements if p["robot_id"] == "lcmbot"}
    for _, channel, m in lcm_p:
        check(channel == f"FORESIGHT_{SITE}_PLACEMENT_lcmbot" and m.robot_id == "lcmbot", f"{channel} {m.robot_id}")
        z = lcm_z.get(m.utime)
        check(z is not None, f"no Zenoh placement at utime {m.utime}")
        check((m.target.x, m.target.y, m.target.theta) == z["target"], f"target {m.target} vs {z['target']}")
        check(m.expected_distance_m == z["expected_distance_m"] and list(m.person_ids) == z["person_ids"],
              f"{m.expected_distance_m} {m.person_ids} vs {z}")
    check(beliefs, "no goal_belief_t")
    for _, b in beliefs:
        probs = [r.probability for r in b.regions]
        check(b.person_id == "alice" and b.num_regions == len(b.regions) == 19, f"belief {b.person_id} {b.num_regions}")
        check(all(p >= q for p, q in zip(probs, probs[1:])) and abs(sum(probs) - 1.0) < 1e-6, f"probabilities {probs}")
        check(abs(time.time() - b.utime * 1e-6) < 30, f"utime {b.utime}")
    measured["lcm_placements"], measured["lcm_beliefs"] = len(lcm_p), len(beliefs)

    # ROS 2 beliefs: foresight_msgs/msg/GoalBelief, decoded by rosbags from the repository's .msg.
    check(ros_beliefs, "no GoalBelief on /foresight/beliefs")
    for key, payload, att in ros_beliefs:
        check(att is not None, "a belief without attachment")
        b = ts.deserialize_cdr(payload, "foresight_msgs/msg/GoalBelief")
        probs = list(b.probabilities)
        check(b.person_id == "alice" and len(b.region_ids) == len(probs) == 19 and b.header.frame_id == "map",
              f"ROS belief {b.person_id} {len(b.region_ids)}")
        check(all(p >= q for p, q in zip(probs, probs[1:])) and abs(sum(probs) - 1.0) < 1e-6, f"ROS probabilities {probs}")
    measured["ros_beliefs"] = len(ros_beliefs)

    # rosbot2 becomes available: now it is placed.
    phase(2.0, lcm_available=True, rosbot=True, rosbot2=True)
    with lock:
        check(wait_poses2, "rosbot2 got no wait_pose after its available topic said true")

    # Bad datagrams are counted and dropped; a message fragmented by the LCM library (LC03) is taken.
    import socket
    raw = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    raw.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 0)
    group = ("239.255.76.67", 7667)
    raw.sendto(b"XXXX\0\0\0\x01junk", group)
    raw.sendto(b"LC03\0\0\0\x02\0\0\0\x10\0\0\0\x20\0\0\0\x01", group)  # fragment beyond its message
    s = foresight_lcm.robot_state_t()
    s.robot_id = "lcmbot"
    s.pose = foresight_lcm.pose2d_t()
    wrong = b"\0" * 8 + s.encode()[8:]
    lc.publish(f"FORESIGHT_{SITE}_ROBOT_STATE", wrong)
    big = foresight_lcm.detection_t()
    big.utime = int(time.time() * 1e6)
    big.sensor_id = "c" * 70_000
    big.sensor_pose = foresight_lcm.pose2d_t()
    big.person_id, big.bearing, big.has_range, big.range, big.confidence = "bob", 0.0, True, 1.0, 0.5
    before = stats()["adapters"]["lcm"]
    lc.publish(f"FORESIGHT_{SITE}_DETECTIONS", big.encode())
    time.sleep(1.5)
    after = stats()["adapters"]["lcm"]
    check(after["wire"]["bad_magic"] >= 1 and after["wire"]["malformed"] >= 1, f"wire counters {after['wire']}")
    check(after["wrong_fingerprint"] >= 1, f"fingerprint counter {after}")
    # Its 70,000-byte sensor id is over the 1024-byte bound of every id: reassembled and
    # decoded, it is counted as invalid (other detections may arrive meanwhile, or not).
    taken = lambda c: c["detections"] + c["invalid"]
    check(after["invalid"] >= before["invalid"] + 1 and taken(after) >= taken(before) + 1,
          f"the fragmented detection was not reassembled and decoded: {before} {after}")
    check(service.poll() is None, "foresight exited after bad datagrams")
    measured["lcm_stats"] = after
    print(json.dumps(measured), flush=True)
finally:
    stop.set()
    service.terminate()
    try:
        service.wait(10)
    except subprocess.TimeoutExpired:
        service.kill()
    ros.close()
    router.close()
