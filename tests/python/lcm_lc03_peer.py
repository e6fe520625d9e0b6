"""The LCM library's side of the LC03 test (run in a network namespace).

Arguments: DIR (lcm-gen's foresight_lcm package) URL. Prints `ready`, waits for one
goal_belief_t on FORESIGHT_T_BELIEFS and prints it as JSON (its payload as received, and
lcm-gen's re-encoding), then publishes a detection_t of about 70 kB on
FORESIGHT_T_DETECTIONS (the library fragments it) and prints its encoding.
"""
import json
import sys
import time

sys.path.insert(0, sys.argv[1])
import lcm  # noqa: E402
import foresight_lcm  # noqa: E402

lc = lcm.LCM(sys.argv[2])
got = []
lc.subscribe("FORESIGHT_T_BELIEFS", lambda channel, data: got.append(data))
print("ready", flush=True)
end = time.time() + 20
while not got and time.time() < end:
    lc.handle_timeout(100)
if not got:
    print("no belief received", file=sys.stderr)
    sys.exit(1)
b = foresight_lcm.goal_belief_t.decode(got[0])
print(json.dumps({"payload": got[0].hex(), "num_regions": b.num_regions, "reencoded": b.encode().hex()}), flush=True)
d = foresight_lcm.detection_t()
d.utime = 123
d.sensor_id = "s" * 70_000
d.sensor_pose = foresight_lcm.pose2d_t()
d.person_id = "p"
d.bearing, d.has_range, d.range, d.has_body_yaw, d.body_yaw, d.confidence = 0.25, True, 2.0, False, 0.0, 0.5
time.sleep(0.3)
lc.publish("FORESIGHT_T_DETECTIONS", d.encode())
print(json.dumps({"sent": d.encode().hex()}), flush=True)
