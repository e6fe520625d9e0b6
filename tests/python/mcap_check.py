"""Reads foresight recordings with the reference MCAP implementation (mcap,
mcap-protobuf-support), for tests/record.rs.

  mcap_check.py check FILE   -> JSON on stdout: channels (topic, schema, encoding),
                                outputs (topic, hex payload) in file order, beliefs
                                (topic, person id, probability sum, hex payload),
                                messages decoded, attachments and metadata names.
  mcap_check.py strip IN OUT -> copies IN to OUT without its belief and placement channels.
"""
import json
import sys

from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer
from mcap_protobuf.decoder import DecoderFactory

OUTPUTS = ("foresight.v1.GoalBelief", "foresight.v1.Placement")


def check(path):
    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        channels = []
        for cid, ch in sorted(summary.channels.items()):
            schema = summary.schemas.get(ch.schema_id)
            channels.append({
                "topic": ch.topic,
                "schema": schema.name if schema else None,
                "schema_encoding": schema.encoding if schema else None,
                "encoding": ch.message_encoding,
            })
        outputs, beliefs, decoded = [], [], 0
        for schema, channel, message, proto in reader.iter_decoded_messages(log_time_order=False):
            decoded += 1
            if proto.DESCRIPTOR.full_name != schema.name:
                raise SystemExit(f"{channel.topic}: decoded as {proto.DESCRIPTOR.full_name}, schema {schema.name}")
            if schema.name in OUTPUTS:
                outputs.append([channel.topic, message.data.hex()])
            if schema.name == "foresight.v1.GoalBelief":
                beliefs.append({
                    "topic": channel.topic,
                    "person_id": proto.person_id,
                    "sum": sum(r.probability for r in proto.regions),
                    "data": message.data.hex(),
                })
        attachments = [a.name for a in reader.iter_attachments()]
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        stats = summary.statistics
    json.dump({
        "channels": channels,
        "outputs": outputs,
        "beliefs": beliefs,
        "decoded": decoded,
        "message_count": stats.message_count if stats else None,
        "chunks": len(summary.chunk_indexes),
        "compression": sorted({c.compression for c in summary.chunk_indexes}),
        "attachments": attachments,
        "metadata": metadata,
    }, sys.stdout)


def strip(src, dst):
    with open(src, "rb") as f, open(dst, "wb") as out:
        reader = make_reader(f, validate_crcs=True)
        summary = reader.get_summary()
        w = Writer(out, compression=CompressionType.ZSTD)
        w.start(profile="foresight", library="mcap_check.py")
        for m in reader.iter_metadata():
            w.add_metadata(m.name, dict(m.metadata))
        for a in reader.iter_attachments():
            w.add_attachment(a.create_time, a.log_time, a.name, a.media_type, a.data)
        schema_ids, channel_ids = {}, {}
        for cid, ch in summary.channels.items():
            schema = summary.schemas[ch.schema_id]
            if schema.name in OUTPUTS:
                continue
            if schema.id not in schema_ids:
                schema_ids[schema.id] = w.register_schema(schema.name, schema.encoding, schema.data)
            channel_ids[cid] = w.register_channel(ch.topic, ch.message_encoding, schema_ids[schema.id])
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            if channel.id in channel_ids:
                w.add_message(channel_ids[channel.id], message.log_time, message.data, message.publish_time,
                              message.sequence)
        w.finish()


if __name__ == "__main__":
    if sys.argv[1] == "check":
        check(sys.argv[2])
    elif sys.argv[1] == "strip":
        strip(sys.argv[2], sys.argv[3])
    else:
        raise SystemExit(f"unknown command {sys.argv[1]}")
