"""ROS 2 type hashes and CDR by rosbags, for foresight's ROS 2 messages.

Arguments: the repository root. Prints `{"hashes": {...}}` first: RIHS01 of the types
foresight uses, with foresight_msgs/msg/GoalBelief registered from the repository's .msg
file and Open-RMF's messages from the upstream .msg files in tests/fixtures/rmf. Then reads lines `TYPE HEX` (CDR with its encapsulation header) on stdin and prints,
per line, the decoded fields and rosbags' re-serialisation.
"""
import dataclasses
import json
import os
import sys

import numpy as np
from rosbags.typesys import Stores, get_typestore, get_types_from_msg

root = sys.argv[1]
ts = get_typestore(Stores.ROS2_JAZZY)
with open(os.path.join(root, "ros2/foresight_msgs/msg/GoalBelief.msg")) as f:
    ts.register(get_types_from_msg(f.read(), "foresight_msgs/msg/GoalBelief"))
rmf = os.path.join(root, "tests/fixtures/rmf/rmf_internal_msgs")
rmf_types = {}
for package in sorted(os.listdir(rmf)):
    msg_dir = os.path.join(rmf, package, "msg")
    if os.path.isdir(msg_dir):
        for name in sorted(os.listdir(msg_dir)):
            with open(os.path.join(msg_dir, name)) as f:
                rmf_types.update(get_types_from_msg(f.read(), f"{package}/msg/{name[:-4]}"))
ts.register(rmf_types)
names = ["foresight_msgs/msg/GoalBelief", "geometry_msgs/msg/PoseStamped",
         "geometry_msgs/msg/PoseWithCovarianceStamped", "std_msgs/msg/Bool", *sorted(rmf_types)]
print(json.dumps({"hashes": {n: ts.hash_rihs01(n) for n in names}}), flush=True)


def fields(m):
    if dataclasses.is_dataclass(m):
        # Constants (MODE_IDLE, ...) are attributes too; ROS field names are lower case.
        return {f.name: fields(getattr(m, f.name)) for f in dataclasses.fields(m)
                if f.name != "__msgtype__" and not f.name.isupper()}
    if isinstance(m, np.ndarray):
        return m.tolist()
    if isinstance(m, list):
        return [fields(x) for x in m]
    if isinstance(m, (np.integer,)):
        return int(m)
    if isinstance(m, (np.floating,)):
        return float(m)
    return m


for line in sys.stdin:
    name, hexed = line.split()
    raw = bytes.fromhex(hexed)
    m = ts.deserialize_cdr(raw, name)
    print(json.dumps({"type": name, "fields": fields(m), "reserialized": bytes(ts.serialize_cdr(m, name)).hex()}),
          flush=True)
