"""An Open-RMF fleet adapter as foresight meets one over rmw_zenoh, checked with third-party
implementations: rosbags (CDR and REP 2011 type hashes, from the upstream .msg files of
rmf_internal_msgs), jsonschema (every JSON foresight sends, against the upstream schemas of
rmf_api_msgs and rmf_fleet_adapter, as RMF's fleet adapter validates a request), and
eclipse-zenoh (this process is the building's router, as rmw_zenohd).

Arguments: REPO_ROOT ENDPOINT [two_floors]. Fleet `tinyRobot` (level L1): r1 and r2 idle, r3
busy with a task of another requester, r4 on level L2; fleet `cleaners`: c1 idle. With
`two_floors` (the two-floor demo, config/demo_two_floors): fleet `tinyRobot` with r1 and r2
idle on level G, r1 alone allowed to ride the lift (sent to a waypoint of another level,
RMF takes it there), r2 not (such a request is a violation). Fleet states go out
every 0.2 s. Each robot_task_request is validated, answered as RMF answers it (a booking
id), and the robot's task runs (it reports MOVING on it; it does not move, so no task
ends by itself). Each
cancel_task_request is validated and answered; the robot stops.

Prints one JSON line "ready", then a line per request received. When stdin closes, prints a
summary line and exits: what was asked, what was invalid, what broke RMF's rules.
"""

import json
import math
import os
import struct
import sys
import threading
import time

import jsonschema
import referencing
import zenoh
from rosbags.typesys import Stores, get_typestore, get_types_from_msg

ROOT, ENDPOINT = sys.argv[1], sys.argv[2]
TWO_FLOORS = sys.argv[3:] == ["two_floors"]
FIXTURES = os.path.join(ROOT, "tests/fixtures/rmf")
# The robots drive so slowly that no task ends during the test: every task runs until it is
# cancelled, whatever the machine's speed, so a re-task must cancel the task it replaces.
SPEED = 0.0

ts = get_typestore(Stores.ROS2_JAZZY)
types = {}
for package in ("rmf_fleet_msgs", "rmf_task_msgs"):
    d = os.path.join(FIXTURES, "rmf_internal_msgs", package, "msg")
    for name in sorted(os.listdir(d)):
        with open(os.path.join(d, name)) as f:
            types.update(get_types_from_msg(f.read(), f"{package}/msg/{name[:-4]}"))
ts.register(types)


def key(topic, ty):
    pkg, _, name = ty.split("/")
    return f"0/{topic}/{pkg}::msg::dds_::{name}_/{ts.hash_rihs01(ty)}"


FLEET_KEY = key("fleet_states", "rmf_fleet_msgs/msg/FleetState")
REQUEST_KEY = key("task_api_requests", "rmf_task_msgs/msg/ApiRequest")
RESPONSE_KEY = key("task_api_responses", "rmf_task_msgs/msg/ApiResponse")

resources = []
for sub in ("rmf_api_msgs/schemas", "rmf_fleet_adapter/schemas"):
    d = os.path.join(FIXTURES, sub)
    for name in sorted(os.listdir(d)):
        with open(os.path.join(d, name)) as f:
            schema = json.load(f)
        resources.append((name, schema))
registry = referencing.Registry().with_resources(
    (s["$id"], referencing.Resource.from_contents(s)) for _, s in resources)
SCHEMAS = {name: s for name, s in resources}


def validate(instance, schema):
    jsonschema.Draft202012Validator(SCHEMAS[schema], registry=registry).validate(instance)


WAYPOINTS = {}
with open(os.path.join(FIXTURES, "two_floors_waypoints.csv" if TWO_FLOORS else "demo_waypoints.csv")) as f:
    for line in f.read().splitlines()[1:]:
        if line and not line.startswith("#"):
            name, x, y, level = [p.strip() for p in line.split(",")]
            WAYPOINTS[name] = (float(x), float(y), level)

Mode = ts.types["rmf_fleet_msgs/msg/RobotMode"]
Location = ts.types["rmf_fleet_msgs/msg/Location"]
RobotState = ts.types["rmf_fleet_msgs/msg/RobotState"]
FleetState = ts.types["rmf_fleet_msgs/msg/FleetState"]
Time = ts.types["builtin_interfaces/msg/Time"]
ApiResponse = ts.types["rmf_task_msgs/msg/ApiResponse"]
IDLE, MOVING = 0, 2


class Robot:
    def __init__(self, fleet, name, x, y, level="L1", task_id="", mode=IDLE):
        self.fleet, self.name, self.x, self.y, self.level = fleet, name, x, y, level
        self.task_id, self.mode, self.goal = task_id, mode, None


if TWO_FLOORS:
    robots = [Robot("tinyRobot", "r1", 3.0, 5.0, level="G"), Robot("tinyRobot", "r2", 11.0, 5.0, level="G")]
    LIFT_RIDERS = {"r1"}
else:
    robots = [Robot("tinyRobot", "r1", 3.0, 5.0), Robot("tinyRobot", "r2", 11.0, 5.0),
              Robot("tinyRobot", "r3", 7.0, 5.0, task_id="patrol-1", mode=MOVING),
              Robot("tinyRobot", "r4", 5.0, 5.0, level="L2"), Robot("cleaners", "c1", 9.0, 5.0)]
    LIFT_RIDERS = set()
by_name = {(r.fleet, r.name): r for r in robots}
lock = threading.Lock()
requests, invalid, violations, booked = [], [], [], {}
next_task = [0]


def fail(message):
    print(f"FAIL: {message}", file=sys.stderr, flush=True)
    sys.exit(1)


def conf(mode, listen=None, connect=None):
    c = zenoh.Config()
    c.insert_json5("mode", json.dumps(mode))
    c.insert_json5("scouting/multicast/enabled", "false")
    c.insert_json5("listen/endpoints", json.dumps(listen or []))
    c.insert_json5("connect/endpoints", json.dumps(connect or []))
    c.insert_json5("timestamping/enabled", "true")
    return c


router = zenoh.open(conf("router", listen=[ENDPOINT]))
fleet = zenoh.open(conf("peer", listen=["tcp/127.0.0.1:0"], connect=[ENDPOINT]))


def respond(request_id, body, schema):
    validate(body, schema)  # what this fleet answers is RMF's format too
    m = ApiResponse(type=2, json_msg=json.dumps(body), request_id=request_id)
    fleet.put(RESPONSE_KEY, bytes(ts.serialize_cdr(m, "rmf_task_msgs/msg/ApiResponse")))


def on_request(sample):
    raw = sample.payload.to_bytes()
    att = sample.attachment.to_bytes() if sample.attachment is not None else b""
    m = ts.deserialize_cdr(raw, "rmf_task_msgs/msg/ApiRequest")
    if bytes(ts.serialize_cdr(m, "rmf_task_msgs/msg/ApiRequest")) != raw:
        invalid.append({"request_id": m.request_id, "why": "rosbags re-serialises the CDR differently"})
    # rmw_zenoh's attachment (v1): i64 sequence number, i64 source timestamp, 16-byte GID.
    if len(att) != 33 or att[16] != 16:
        invalid.append({"request_id": m.request_id, "why": f"attachment {att.hex()}"})
    try:
        body = json.loads(m.json_msg)
    except ValueError as e:
        invalid.append({"request_id": m.request_id, "why": f"json: {e}"})
        return
    event = {"request_id": m.request_id, "type": body.get("type"), "t": time.time()}
    with lock:
        try:
            if body.get("type") == "robot_task_request":
                validate(body, "robot_task_request.json")
                description = body["request"]["description"]
                validate(description, "task_description__compose.json")
                for phase in description["phases"]:
                    activity = phase["activity"]
                    if activity["category"] != "go_to_place":
                        raise ValueError(f"activity {activity['category']}")
                    validate(activity["description"], "event_description__go_to_place.json")
                place = description["phases"][0]["activity"]["description"]
                waypoint = place["waypoint"] if isinstance(place, dict) else place
                robot = by_name.get((body["fleet"], body["robot"]))
                event.update(robot=body["robot"], fleet=body["fleet"], waypoint=waypoint,
                             request_ms=body["request"].get("unix_millis_request_time"))
                if robot is None or waypoint not in WAYPOINTS:
                    raise ValueError(f"no robot {body['fleet']}/{body['robot']} or waypoint {waypoint}")
                if robot.task_id and robot.task_id not in booked.values():
                    violations.append(f"{robot.name} tasked while busy with another requester's {robot.task_id}")
                if robot.task_id and booked.get(robot.name) == robot.task_id:
                    violations.append(f"{robot.name} tasked while foresight's {robot.task_id} still runs (no cancel)")
                if robot.level != WAYPOINTS[waypoint][2] and robot.name not in LIFT_RIDERS:
                    violations.append(f"{robot.name} on {robot.level} sent to {waypoint} on {WAYPOINTS[waypoint][2]}")
                next_task[0] += 1
                task_id = f"go_to_place-{next_task[0]}"
                booked[robot.name] = task_id
                robot.task_id, robot.mode, robot.goal = task_id, MOVING, WAYPOINTS[waypoint][:2]
                respond(m.request_id, {"success": True, "state": {"booking": {"id": task_id}}},
                        "robot_task_response.json")
                event["task_id"] = task_id
            elif body.get("type") == "cancel_task_request":
                validate(body, "cancel_task_request.json")
                event["task_id"] = body["task_id"]
                owner = next((r for r in robots if r.task_id == body["task_id"]), None)
                if owner is None or booked.get(owner.name) != body["task_id"]:
                    violations.append(f"cancel of {body['task_id']}, which no robot runs for foresight")
                else:
                    owner.task_id, owner.mode, owner.goal = "", IDLE, None
                respond(m.request_id, {"success": True}, "cancel_task_response.json")
            else:
                raise ValueError(f"request type {body.get('type')}")
        except (jsonschema.ValidationError, ValueError, KeyError) as e:
            invalid.append({"request_id": m.request_id, "why": str(e).splitlines()[0]})
            event["invalid"] = True
        requests.append(event)
    print(json.dumps(event), flush=True)


request_sub = fleet.declare_subscriber(REQUEST_KEY, on_request)
stop = threading.Event()


def fleet_loop():
    last = time.time()
    while not stop.is_set():
        now = time.time()
        dt, last = now - last, now
        with lock:
            states = {}
            for r in robots:
                if r.goal is not None:
                    dx, dy = r.goal[0] - r.x, r.goal[1] - r.y
                    d = math.hypot(dx, dy)
                    step = min(d, SPEED * dt)
                    if d > 1e-9:
                        r.x, r.y = r.x + dx / d * step, r.y + dy / d * step
                    if d - step < 1e-6:
                        r.goal, r.mode, r.task_id = None, IDLE, ""
                t = Time(sec=int(now), nanosec=int((now % 1) * 1e9))
                loc = Location(t=t, x=r.x, y=r.y, yaw=0.0, obey_approach_speed_limit=False,
                               approach_speed_limit=0.0, level_name=r.level, index=0)
                state = RobotState(name=r.name, model="TinyRobot", task_id=r.task_id, seq=0,
                                   mode=Mode(mode=r.mode, mode_request_id=0, performing_action=""),
                                   battery_percent=90.0, location=loc, path=[])
                states.setdefault(r.fleet, []).append(state)
        for name, rs in states.items():
            m = FleetState(name=name, robots=rs)
            fleet.put(FLEET_KEY, bytes(ts.serialize_cdr(m, "rmf_fleet_msgs/msg/FleetState")))
        time.sleep(0.2)


threading.Thread(target=fleet_loop, daemon=True).start()
print(json.dumps({"ready": True, "fleet_states_key": FLEET_KEY, "requests_key": REQUEST_KEY}), flush=True)
sys.stdin.read()
stop.set()
time.sleep(0.3)
with lock:
    print(json.dumps({"summary": True, "requests": requests, "invalid": invalid, "violations": violations}),
          flush=True)
request_sub.undeclare()
fleet.close()
router.close()
