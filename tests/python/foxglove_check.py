"""A Foxglove WebSocket client (the `websockets` package, subprotocol foxglove.sdk.v1)
for tests/live_view.rs: connects to a running foresight live view, reads its
advertisements, subscribes to every channel and decodes what arrives with the schemas the
server advertised (google.protobuf, which mcap-protobuf-support brings).

  foxglove_check.py PORT SECONDS      -> the live report below
  foxglove_check.py recorded FILE     -> what a recording (mcap) holds: {placements:
                                         [{robot_id, x, y, stamp}] in file order,
                                         belief_log_times, round_log_times: [ns]}

Prints one JSON report on stdout:
  server: name; channels: [{topic, encoding, schemaName, schemaEncoding}];
  grid: {columns, rows, cell_size, origin, blocked, free, fields} (the first /map message);
  counts: {topic: messages}; belief_sums: [sum of probabilities per belief];
  belief_persons: ids; regions: {entity id: mass} (the last /scene/regions update);
  robot_targets: [{robot_id, x, y, stamp}] (robot entities with a target);
  placements: [{robot_id, x, y, stamp}] (from /foresight/placements);
  people_entities: [{id, lifetime_s, spheres, arrows, lines, texts}];
  deletions: [ids deleted on /scene/people]; stats: the last /foresight/stats object,
  stats_log_time: its log time (ns); stats_messages: how many came.
"""
import asyncio
import base64
import json
import struct
import sys

import websockets
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory


def message_class(schema_name, schema_b64):
    fds = descriptor_pb2.FileDescriptorSet.FromString(base64.b64decode(schema_b64))
    pool = descriptor_pool.DescriptorPool()
    pending = {f.name: f for f in fds.file}
    added = set()

    def add(name):
        if name in added:
            return
        f = pending[name]
        for dep in f.dependency:
            add(dep)
        pool.Add(f)
        added.add(name)

    for name in pending:
        add(name)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(schema_name))


def secs(ts):
    return ts.seconds + ts.nanos * 1e-9 if hasattr(ts, "seconds") else ts.sec + ts.nsec * 1e-9


async def live(port, seconds):
    report = {
        "channels": [], "counts": {}, "belief_sums": [], "belief_persons": [], "regions": {},
        "robot_targets": [], "placements": [], "people_entities": [], "deletions": [],
        "grid": None, "grids": {}, "transforms": None, "object_frames": {}, "stats": None, "stats_log_time": None, "stats_messages": 0, "server": None,
    }
    uri = f"ws://127.0.0.1:{port}"
    async with websockets.connect(uri, subprotocols=["foxglove.sdk.v1"], max_size=64 << 20) as ws:
        assert ws.subprotocol == "foxglove.sdk.v1", ws.subprotocol
        by_sub = {}
        next_sub = 1
        loop = asyncio.get_running_loop()
        end = loop.time() + seconds
        while loop.time() < end:
            try:
                raw = await asyncio.wait_for(ws.recv(), timeout=max(0.05, end - loop.time()))
            except asyncio.TimeoutError:
                break
            if isinstance(raw, str):
                msg = json.loads(raw)
                if msg["op"] == "serverInfo":
                    report["server"] = msg.get("name")
                elif msg["op"] == "advertise":
                    subs = []
                    for ch in msg["channels"]:
                        report["channels"].append({k: ch.get(k) for k in ("topic", "encoding", "schemaName", "schemaEncoding")})
                        decode = None
                        if ch["encoding"] == "protobuf":
                            cls = message_class(ch["schemaName"], ch["schema"])
                            decode = cls.FromString
                        elif ch["encoding"] == "json":
                            decode = lambda b: json.loads(b)
                        by_sub[next_sub] = (ch["topic"], decode)
                        subs.append({"id": next_sub, "channelId": ch["id"]})
                        next_sub += 1
                    await ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))
                continue
            if raw[0] != 1:  # only message data
                continue
            sub, log_time = struct.unpack_from("<IQ", raw, 1)
            topic, decode = by_sub[sub]
            payload = raw[13:]
            report["counts"][topic] = report["counts"].get(topic, 0) + 1
            m = decode(payload)
            if topic.endswith("/map") and topic not in report["grids"]:
                report["grids"][topic] = {
                    "frame_id": m.frame_id, "columns": m.column_count, "origin": [m.pose.position.x, m.pose.position.y],
                }
            if topic == "/tf":
                report["transforms"] = [
                    {"parent": t.parent_frame_id, "child": t.child_frame_id, "x": t.translation.x, "y": t.translation.y}
                    for t in m.transforms
                ]
            if topic.endswith("/scene/building") and topic not in report["object_frames"]:
                report["object_frames"][topic] = sorted({e.frame_id for e in m.entities})
            if topic == "/map" and report["grid"] is None:
                data = bytes(m.data)
                rows = len(data) // m.row_stride
                report["grid"] = {
                    "columns": m.column_count, "rows": rows, "row_stride": m.row_stride,
                    "cell_size": [m.cell_size.x, m.cell_size.y],
                    "origin": [m.pose.position.x, m.pose.position.y],
                    "fields": [(f.name, f.offset, f.type) for f in m.fields],
                    "blocked": sum(1 for b in data if b != 0), "free": sum(1 for b in data if b == 0),
                    "frame_id": m.frame_id,
                }
            elif topic == "/foresight/beliefs":
                report["belief_sums"].append(sum(r.probability for r in m.regions))
                report["belief_persons"].append(m.person_id)
            elif topic == "/foresight/placements":
                report["placements"].append({"robot_id": m.robot_id, "x": m.target.x, "y": m.target.y, "stamp": secs(m.stamp)})
            elif topic == "/scene/regions":
                report["regions"] = {e.id: float({kv.key: kv.value for kv in e.metadata}["mass"]) for e in m.entities}
            elif topic == "/scene/robots":
                for e in m.entities:
                    md = {kv.key: kv.value for kv in e.metadata}
                    if "target_x" in md:
                        sphere = e.spheres[0].pose.position
                        report["robot_targets"].append({
                            "robot_id": md["robot_id"], "x": sphere.x, "y": sphere.y,
                            "meta_x": float(md["target_x"]), "meta_y": float(md["target_y"]),
                            "stamp": float(md["placement_stamp"]),
                        })
            elif topic == "/scene/people":
                for e in m.entities:
                    report["people_entities"].append({
                        "id": e.id, "lifetime_s": secs(e.lifetime), "spheres": len(e.spheres),
                        "arrows": len(e.arrows), "lines": len(e.lines), "texts": [t.text for t in e.texts],
                    })
                report["deletions"] += [d.id for d in m.deletions]
            elif topic == "/foresight/stats":
                report["stats"] = m
                report["stats_log_time"] = log_time
                report["stats_messages"] += 1
    return report


def recorded(path):
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory

    out = {"placements": [], "belief_log_times": [], "round_log_times": []}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, message, m in reader.iter_decoded_messages():
            if schema.name == "foresight.v1.Placement":
                out["placements"].append({"robot_id": m.robot_id, "x": m.target.x, "y": m.target.y, "stamp": secs(m.stamp)})
            elif schema.name == "foresight.v1.GoalBelief":
                out["belief_log_times"].append(message.log_time)
            elif schema.name == "foresight.record.v1.Round":
                out["round_log_times"].append(message.log_time)
    return out


def main():
    port, seconds = int(sys.argv[1]), float(sys.argv[2])
    json.dump(asyncio.run(live(port, seconds)), sys.stdout)


if __name__ == "__main__":
    if sys.argv[1] == "recorded":
        json.dump(recorded(sys.argv[2]), sys.stdout)
    else:
        main()
